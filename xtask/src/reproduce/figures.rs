//! The figures of the thesis, each a function that declares its runs, then (second pass)
//! writes its CSV and pictures and records the facts the claims table uses.

pub mod dynamics;
pub mod energetics;
pub mod model;
pub mod phase;
pub mod robustness;

use super::context::{Ctx, FigureDoc, selected};
use super::plot::Series;

/// The figure ids `--only` selects from, in report order (fig3_8's other gravity readings are
/// `fig3_8_<reading>`; fig5_2 and fig5_3 are one figure, the pair potentials).
pub const IDS: &[&str] = &[
    "fig2_3",
    "fig2_5",
    "fig2_6",
    "fig3_2",
    "fig3_3",
    "fig3_4",
    "fig3_5",
    "fig3_6",
    "fig3_7",
    "appendix_c",
    "fig3_8",
    "fig3_9a",
    "fig3_9b",
    "extreme_low_y",
    "extreme_high_y",
    "fig_a2",
    "robustness",
    "fig5_2",
    "fig5_3",
    "fig5_readings",
    "fig5_5",
];

/// True when `--only only` selects at least one figure of [`IDS`].
pub fn selects_any(only: &str) -> bool {
    IDS.iter().any(|id| selected(only, id))
}

/// Every figure, in report order.
pub fn all(ctx: &mut Ctx) -> Result<Vec<FigureDoc>, String> {
    let mut docs = Vec::new();
    if !ctx.skip(&["fig2_3"]) {
        docs.push(model::fig2_3(ctx)?);
        ctx.mark("fig2_3");
    }
    if !ctx.skip(&["fig2_5"]) {
        docs.push(model::fig2_5(ctx)?);
        ctx.mark("fig2_5");
    }
    if !ctx.skip(&["fig2_6"]) {
        docs.push(model::fig2_6(ctx)?);
        ctx.mark("fig2_6");
    }
    if !ctx.skip(&["fig3_2"]) {
        docs.push(dynamics::fig3_2(ctx)?);
        ctx.mark("fig3_2");
    }
    if !ctx.skip(&["fig3_3"]) {
        docs.push(dynamics::fig3_3(ctx)?);
        ctx.mark("fig3_3");
    }
    if !ctx.skip(&["fig3_4", "fig3_5", "fig3_7"]) {
        docs.extend(energetics::fig3_4_to_3_7(ctx)?);
        ctx.mark("fig3_4");
    }
    if !ctx.skip(&["fig3_6"]) {
        docs.push(energetics::fig3_6(ctx)?);
        ctx.mark("fig3_6");
    }
    if !ctx.skip(&["appendix_c"]) {
        docs.push(dynamics::appendix_c(ctx)?);
        ctx.mark("appendix_c");
    }
    if !ctx.skip(&["fig3_8", "fig3_9", "extreme"]) {
        docs.extend(phase::all(ctx)?);
    }
    if !ctx.skip(&["fig_a2"]) {
        docs.push(dynamics::fig_a2(ctx)?);
        ctx.mark("fig_a2");
    }
    if !ctx.skip(&["robustness"]) {
        docs.push(robustness::robustness(ctx)?);
        ctx.mark("robustness");
    }
    docs.extend(super::micelle::all(ctx)?);
    ctx.mark("micelle");
    Ok(docs)
}

pub use super::context::write_csv;

/// Formats a number for CSV (empty when missing).
pub fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x}"))
}

/// Formats a number for the report.
pub fn show(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".to_string(), |x| format!("{x:.digits$}"))
}

/// `--set` overrides as Markdown code spans, for the report's text.
pub fn sets_md(sets: &[String]) -> String {
    if sets.is_empty() {
        return "none".into();
    }
    sets.iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Numbers as a comma-separated list, for the report's text.
pub fn list<T: std::fmt::Display>(values: &[T]) -> String {
    values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A path as the report shows it: relative to the repository, `/` separated, so that the
/// text is the same on every machine and in every checkout.
pub fn repo_path(path: &std::path::Path) -> String {
    let root = crate::root();
    let rel = path.strip_prefix(&root).unwrap_or(path);
    let mut parts: Vec<String> = Vec::new();
    for c in rel.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                parts.pop();
            }
            other => parts.push(other.as_os_str().to_string_lossy().into_owned()),
        }
    }
    parts.join("/")
}

/// An energy axis label with its SI equivalent, e.g. `PE [su; 1 su = 2.11e-12 J] (log)`.
pub fn energy_label(ctx: &Ctx, name: &str, log: bool) -> Result<String, String> {
    let j = model::j_per_su(ctx)?;
    Ok(format!(
        "{name} [su; 1 su = {j:.3e} J]{}",
        if log { " (log)" } else { "" }
    ))
}

/// A time axis label in ms with the simulation unit beside it.
pub fn time_label(ctx: &Ctx) -> Result<String, String> {
    Ok(format!("t [ms] (1 su = {:.3} ms)", model::ms_per_su(ctx)?))
}

/// The y range of the drawable points of `series` (positive ones on a log axis).
fn y_range(series: &[Series], log: bool) -> Option<(f64, f64)> {
    let ys = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite() && (!log || *y > 0.0));
    ys.fold(None, |acc, y| match acc {
        None => Some((y, y)),
        Some((a, b)) => Some((a.min(y), b.max(y))),
    })
}

/// The thesis's printed time (or range) `id` as a dotted vertical line (a box for a range)
/// across the y range of `series`, labelled with its value and figure.
pub fn thesis_vline(id: &str, series: &[Series], log: bool) -> Result<Option<Series>, String> {
    let v = super::reference::thesis(id)?;
    Ok(y_range(series, log).map(|(y0, y1)| {
        let points = if v.lo == v.hi {
            vec![(v.lo, y0), (v.lo, y1)]
        } else {
            vec![(v.lo, y0), (v.lo, y1), (v.hi, y1), (v.hi, y0)]
        };
        Series::reference_line(v.label(), points)
    }))
}

/// `series` with the thesis's vertical line `id` added (when there is anything to span).
pub fn with_thesis_vline(
    mut series: Vec<Series>,
    id: &str,
    log: bool,
) -> Result<Vec<Series>, String> {
    if let Some(line) = thesis_vline(id, &series, log)? {
        series.push(line);
    }
    Ok(series)
}
