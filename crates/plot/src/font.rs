//! The embedded font (Ubuntu Light from the `epaint_default_fonts` crate), registered once as
//! "sans-serif": the pictures look the same on every machine, fonts installed or not.

use plotters::style::FontStyle;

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
