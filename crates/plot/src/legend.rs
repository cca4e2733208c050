//! The legend, drawn in a strip of its own to the right of the plot: it never covers a curve,
//! whatever the data (plotters' own legend box sits inside the plotting area).

use crate::render::DrawResult;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Width of the legend strip \[px\].
pub(crate) const WIDTH: u32 = 250;

/// How an entry's sample is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Mark {
    Line,
    Dashed,
    Dotted,
    Square,
    Dot,
    Cross,
}

/// One entry: a sample of the series' look and its name.
pub(crate) struct Entry {
    pub name: String,
    pub colour: RGBColor,
    pub mark: Mark,
}

/// The eight colours of the series, in order.
pub(crate) fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(23, 190, 207),
        RGBColor(127, 127, 127),
    ];
    C[i % C.len()]
}

/// Draws the entries top-down in `area`, long names wrapped at a word.
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let font = ("sans-serif", 14).into_font();
    let mut y = 60;
    for e in entries {
        let style = ShapeStyle::from(&e.colour).stroke_width(2);
        let (x0, x1) = (8, 34);
        match e.mark {
            Mark::Line => area
                .draw(&PathElement::new(vec![(x0, y), (x1, y)], style))
                .map_err(|e| e.to_string())?,
            Mark::Dashed | Mark::Dotted => {
                let (dash, gap) = if matches!(e.mark, Mark::Dashed) {
                    (7, 4)
                } else {
                    (2, 3)
                };
                let mut x = x0;
                while x < x1 {
                    area.draw(&PathElement::new(
                        vec![(x, y), ((x + dash).min(x1), y)],
                        style,
                    ))
                    .map_err(|e| e.to_string())?;
                    x += dash + gap;
                }
            }
            Mark::Square => area
                .draw(&Rectangle::new([(x0 + 8, y - 5), (x0 + 18, y + 5)], style))
                .map_err(|e| e.to_string())?,
            Mark::Dot => area
                .draw(&Circle::new((x0 + 13, y), 6, e.colour.filled()))
                .map_err(|e| e.to_string())?,
            Mark::Cross => area
                .draw(&Cross::new((x0 + 13, y), 6, e.colour.stroke_width(3)))
                .map_err(|e| e.to_string())?,
        }
        let lines = wrap(&e.name, 28);
        for (k, line) in lines.iter().enumerate() {
            area.draw(&Text::new(
                line.clone(),
                (x1 + 8, y - 8 + 17 * k as i32),
                font.clone(),
            ))
            .map_err(|e| e.to_string())?;
        }
        y += 24 + 17 * lines.len().saturating_sub(1) as i32;
    }
    Ok(())
}

/// Splits `text` into lines of at most `width` characters at spaces (a longer word stays whole).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(l) if l.chars().count() + 1 + word.chars().count() <= width => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    #[test]
    fn wrap_breaks_at_spaces_within_the_width() {
        assert_eq!(
            super::wrap("E_threshold alpha 3 with a long tail", 20),
            ["E_threshold alpha 3", "with a long tail"]
        );
        assert_eq!(super::wrap("one", 2), ["one"]);
    }
}
