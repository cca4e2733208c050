//! Pictures with plotters, shared by `cargo xtask reproduce` and `somersault plot`: line charts
//! ([`line`](mod@line)) and stand/fall phase diagrams ([`phase`]) rendered to SVG text or PNG bytes
//! ([`Format`]), with the legend in a strip beside the plot so that it never hides data, and
//! text drawn with an embedded font ([`font`]) so that no system font is needed.
//!
//! The crate knows series, axes and labels only; what a curve means is the caller's.

pub mod font;
mod legend;
pub mod line;
pub mod phase;
mod render;
pub mod series;

pub use line::{line_chart, panels};
pub use phase::{Phase, PhasePoint, phase_diagram};
pub use render::{Format, write_both};
pub use series::{Axes, Series, Style};
