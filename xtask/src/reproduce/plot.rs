//! Pictures with plotters: every figure as SVG and PNG, text drawn with an embedded font
//! (Ubuntu Light from the `epaint_default_fonts` crate), so no system font is needed.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Registers the embedded font once as "sans-serif".
pub fn init_font() -> Result<(), String> {
    static ONCE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .map_err(|_| "the embedded font could not be loaded".to_string())
    })
    .clone()
}

/// A named series of (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            dashed: false,
        }
    }
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// Axes of a line chart.
pub struct Axes<'a> {
    pub title: &'a str,
    pub x: &'a str,
    pub y: &'a str,
    pub log_x: bool,
    pub log_y: bool,
}

const W: u32 = 900;
const H: u32 = 560;

fn palette(i: usize) -> RGBColor {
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

fn bounds(series: &[Series], log_x: bool, log_y: bool) -> ((f64, f64), (f64, f64)) {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    let pts = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| ok(p.0, log_x) && ok(p.1, log_y));
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64, log: bool| {
        if log {
            (a / 1.2, b * 1.2)
        } else if (b - a).abs() < 1e-12 {
            (a - 1.0, b + 1.0)
        } else {
            (a - 0.05 * (b - a), b + 0.05 * (b - a))
        }
    };
    (pad(x0, x1, log_x), pad(y0, y1, log_y))
}

macro_rules! draw_lines {
    ($chart:expr, $series:expr, $log_x:expr, $log_y:expr) => {{
        for (i, s) in $series.iter().enumerate() {
            let colour = palette(i);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| {
                    p.0.is_finite()
                        && p.1.is_finite()
                        && (!$log_x || p.0 > 0.0)
                        && (!$log_y || p.1 > 0.0)
                })
                .collect();
            let style = ShapeStyle::from(&colour).stroke_width(2);
            if s.dashed {
                $chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                    .map_err(|e| e.to_string())?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            } else if pts.len() <= 40 {
                $chart
                    .draw_series(LineSeries::new(pts.clone(), style))
                    .map_err(|e| e.to_string())?;
                $chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 3, colour.filled())))
                    .map_err(|e| e.to_string())?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            } else {
                $chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(|e| e.to_string())?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            }
        }
    }};
}

fn line_chart_on<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    axes: &Axes,
    series: &[Series],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let ((x0, x1), (y0, y1)) = bounds(series, axes.log_x, axes.log_y);
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(axes.title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70);
    macro_rules! finish {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(axes.x)
                .y_desc(axes.y)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .draw()
                .map_err(|e| e.to_string())?;
            draw_lines!(chart, series, axes.log_x, axes.log_y);
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }};
    }
    match (axes.log_x, axes.log_y) {
        (false, false) => finish!(
            builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?
        ),
        (false, true) => finish!(
            builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(|e| e.to_string())?
        ),
        (true, false) => finish!(
            builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(|e| e.to_string())?
        ),
        (true, true) => finish!(
            builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(|e| e.to_string())?
        ),
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `<base>.svg` and `<base>.png` of a line chart.
pub fn line_chart(base: &Path, axes: &Axes, series: &[Series]) -> Result<(), String> {
    init_font()?;
    let svg = base.with_extension("svg");
    line_chart_on(
        SVGBackend::new(&svg, (W, H)).into_drawing_area(),
        axes,
        series,
    )?;
    let png = base.with_extension("png");
    line_chart_on(
        BitMapBackend::new(&png, (W, H)).into_drawing_area(),
        axes,
        series,
    )
}

/// A phase diagram: rows of densities, columns of alphas; `ours[row][col]` is Some(stands).
pub struct Phase<'a> {
    pub title: &'a str,
    pub alphas: &'a [f64],
    pub densities: &'a [f64],
    pub ours: &'a [Vec<Option<bool>>],
    /// The thesis's grid on the same cells, if any: drawn as its stand/fail boundary.
    pub reference: Option<&'a [Vec<Option<bool>>]>,
}

fn phase_on<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, p: &Phase) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (nc, nr) = (p.alphas.len(), p.densities.len());
    let mut chart = ChartBuilder::on(&root)
        .caption(p.title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..(nc as f64 - 0.5), -0.5..(nr as f64 - 0.5))
        .map_err(|e| e.to_string())?;
    let alphas = p.alphas.to_vec();
    let densities = p.densities.to_vec();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nc)
        .y_labels(nr)
        .x_label_formatter(&|v| {
            alphas
                .get(v.round() as usize)
                .map_or(String::new(), |a| format!("{a}"))
        })
        .y_label_formatter(&|v| {
            densities
                .get(v.round() as usize)
                .map_or(String::new(), |d| format!("{d}"))
        })
        .x_desc("stiffness ratio alpha")
        .y_desc("density difference [%]")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(|e| e.to_string())?;
    let green = RGBColor(44, 160, 44);
    let red = RGBColor(214, 39, 40);
    for (r, row) in p.ours.iter().enumerate() {
        for (c, cell) in row.iter().enumerate() {
            let (x, y) = (c as f64, r as f64);
            match cell {
                Some(true) => {
                    chart
                        .draw_series(std::iter::once(Circle::new((x, y), 7, green.filled())))
                        .map_err(|e| e.to_string())?;
                }
                Some(false) => {
                    chart
                        .draw_series([
                            PathElement::new(
                                vec![(x - 0.2, y - 0.25), (x + 0.2, y + 0.25)],
                                red.stroke_width(3),
                            ),
                            PathElement::new(
                                vec![(x - 0.2, y + 0.25), (x + 0.2, y - 0.25)],
                                red.stroke_width(3),
                            ),
                        ])
                        .map_err(|e| e.to_string())?;
                }
                None => {}
            }
        }
    }
    if let Some(reference) = p.reference {
        // the thesis boundary: in each column, above the highest density where it stands
        let mut line = Vec::new();
        for c in 0..nc {
            let top = (0..nr).rev().find(|&r| {
                reference
                    .get(r)
                    .and_then(|row| row.get(c))
                    .copied()
                    .flatten()
                    == Some(true)
            });
            let y = top.map_or(-0.5, |r| r as f64 + 0.5);
            line.push((c as f64 - 0.5, y));
            line.push((c as f64 + 0.5, y));
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                line,
                BLACK.stroke_width(3),
            )))
            .map_err(|e| e.to_string())?
            .label("thesis boundary (fig. 3.8)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `<base>.svg` and `<base>.png` of a phase diagram.
pub fn phase(base: &Path, p: &Phase) -> Result<(), String> {
    init_font()?;
    let h = (140 + 32 * p.densities.len()).max(300) as u32;
    phase_on(
        SVGBackend::new(&base.with_extension("svg"), (W, h)).into_drawing_area(),
        p,
    )?;
    phase_on(
        BitMapBackend::new(&base.with_extension("png"), (W, h)).into_drawing_area(),
        p,
    )
}
