//! The reproduction's pictures: every figure as SVG and PNG side by side under `figures/`,
//! drawn by the `plot` crate (shared with `somersault plot`).

use std::path::Path;

pub use ::plot::{Axes, Phase, PhasePoint, Series};

/// Writes `<base>.svg` and `<base>.png` of a line chart.
pub fn line_chart(base: &Path, axes: &Axes, series: &[Series]) -> Result<(), String> {
    ::plot::write_both(base, |format| ::plot::line_chart(axes, series, format))
}

/// Writes `<base>.svg` and `<base>.png` of a phase diagram.
pub fn phase(base: &Path, p: &Phase) -> Result<(), String> {
    ::plot::write_both(base, |format| ::plot::phase_diagram(p, format))
}
