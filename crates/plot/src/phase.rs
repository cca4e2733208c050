//! Stand/fall phase diagrams on true axes: α on a log axis and Δρ on a linear one at the values
//! that were run (not evenly spaced categories, which move where a boundary seems to fall), with
//! the thesis's boundary drawn from its own grid.

use crate::legend::{self, Entry, Mark};
use crate::render::{self, DrawResult, Format, Picture};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One cell of a diagram: stiffness ratio, density difference \[%\] and whether it stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhasePoint {
    /// Stiffness ratio α.
    pub alpha: f64,
    /// Density difference Δρ \[%\].
    pub density: f64,
    /// Whether the body stands inverted there.
    pub stands: bool,
}

/// A phase diagram: the measured cells and, if given, a reference grid drawn as its
/// stand/fall boundary.
pub struct Phase<'a> {
    /// The caption.
    pub title: &'a str,
    /// The measured cells.
    pub ours: &'a [PhasePoint],
    /// The reference grid (e.g. the thesis's fig. 3.8) and its legend label.
    pub reference: Option<(&'a [PhasePoint], &'a str)>,
}

/// A tick label: integers without a decimal point; only the α values a reader looks for
/// (1–6, 10, 15, 20, 30 and decades) so that a log axis does not crowd its labels.
fn tick(v: f64) -> String {
    let r = v.round();
    let wanted = [
        1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0,
    ];
    if (v - r).abs() < 1e-9 && wanted.contains(&r) {
        format!("{r}")
    } else {
        String::new()
    }
}

/// The bytes of a phase diagram in `format`.
pub fn phase_diagram(p: &Phase, format: Format) -> Result<Vec<u8>, String> {
    render::bytes(p, format)
}

fn sorted_unique(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The boundary of a grid as a step line: over each α column (edges at the geometric midpoints
/// between neighbouring α), half a density step above the highest density that stands, or
/// half a step below the lowest when none does.
pub fn boundary(grid: &[PhasePoint]) -> Vec<(f64, f64)> {
    let alphas = sorted_unique(grid.iter().map(|p| p.alpha).filter(|a| *a > 0.0));
    let densities = sorted_unique(grid.iter().map(|p| p.density));
    let step = |i: usize| {
        densities
            .get(i + 1)
            .zip(densities.get(i))
            .map_or(1.0, |(b, a)| b - a)
    };
    let mut line = Vec::new();
    for (k, &a) in alphas.iter().enumerate() {
        let lo = if k == 0 {
            alphas.get(1).map_or(a / 1.5, |b| a / (b / a).sqrt())
        } else {
            (alphas[k - 1] * a).sqrt()
        };
        let hi = if k + 1 == alphas.len() {
            k.checked_sub(1)
                .map_or(a * 1.5, |j| a * (a / alphas[j]).sqrt())
        } else {
            (alphas[k + 1] * a).sqrt()
        };
        let top = densities
            .iter()
            .enumerate()
            .rev()
            .find(|(_, d)| {
                grid.iter()
                    .any(|p| p.alpha == a && p.density == **d && p.stands)
            })
            .map(|(i, d)| d + 0.5 * step(i));
        let y = top.unwrap_or_else(|| densities.first().map_or(0.0, |d| d - 0.5 * step(0)));
        line.push((lo, y));
        line.push((hi, y));
    }
    line
}

impl Picture for Phase<'_> {
    fn size(&self) -> (u32, u32) {
        render::SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (w, _) = root.dim_in_pixel();
        let (plot_area, legend_area) = root.split_horizontally(w.saturating_sub(legend::WIDTH));
        let reference = self.reference.map(|r| r.0).unwrap_or(&[]);
        let everything = || self.ours.iter().chain(reference);
        let alphas = sorted_unique(everything().map(|p| p.alpha).filter(|a| *a > 0.0));
        let densities = sorted_unique(everything().map(|p| p.density));
        let (a0, a1) = (
            alphas.first().copied().unwrap_or(1.0) / 1.4,
            alphas.last().copied().unwrap_or(10.0) * 1.4,
        );
        let (d0, d1) = (
            densities.first().copied().unwrap_or(0.0) - 1.0,
            densities.last().copied().unwrap_or(1.0) + 1.0,
        );
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(self.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d((a0..a1).log_scale(), d0..d1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_labels(12)
            .x_label_formatter(&|v| tick(*v))
            .light_line_style(WHITE)
            .x_desc("stiffness ratio alpha (log axis)")
            .y_desc("density difference [%]")
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        let green = RGBColor(44, 160, 44);
        let red = RGBColor(214, 39, 40);
        let mut entries = Vec::new();
        if let Some((grid, label)) = self.reference {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    boundary(grid),
                    BLACK.stroke_width(3),
                )))
                .map_err(err)?;
            entries.push(Entry {
                name: label.to_string(),
                colour: BLACK,
                mark: Mark::Line,
            });
        }
        chart
            .draw_series(
                self.ours
                    .iter()
                    .filter(|p| p.stands)
                    .map(|p| Circle::new((p.alpha, p.density), 6, green.filled())),
            )
            .map_err(err)?;
        chart
            .draw_series(
                self.ours
                    .iter()
                    .filter(|p| !p.stands)
                    .map(|p| Cross::new((p.alpha, p.density), 6, red.stroke_width(3))),
            )
            .map_err(err)?;
        entries.push(Entry {
            name: "stands inverted (this run)".into(),
            colour: green,
            mark: Mark::Dot,
        });
        entries.push(Entry {
            name: "does not stand (this run)".into(),
            colour: red,
            mark: Mark::Cross,
        });
        legend::draw(&legend_area, &entries)?;
        root.present().map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(alpha: f64, density: f64, stands: bool) -> PhasePoint {
        PhasePoint {
            alpha,
            density,
            stands,
        }
    }

    #[test]
    fn the_boundary_steps_above_the_highest_standing_density_of_each_column() {
        let grid = [
            cell(1.0, 1.0, true),
            cell(1.0, 2.0, false),
            cell(4.0, 1.0, true),
            cell(4.0, 2.0, true),
        ];
        let line = boundary(&grid);
        assert_eq!(line.len(), 4);
        // α 1 and 4 meet at their geometric mean 2
        assert!((line[1].0 - 2.0).abs() < 1e-12 && (line[2].0 - 2.0).abs() < 1e-12);
        assert_eq!((line[0].1, line[2].1), (1.5, 2.5));
    }

    #[test]
    fn a_column_where_nothing_stands_puts_the_boundary_below_the_grid() {
        let line = boundary(&[cell(1.0, 1.0, false), cell(1.0, 2.0, false)]);
        assert_eq!(line[0].1, 0.5);
    }
}
