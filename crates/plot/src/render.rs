//! Rendering to SVG text or PNG bytes, so that the caller decides where the bytes go (the
//! reproduction writes both next to each other; `somersault plot` stages one as `NAME.part`).

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Width and height of every picture \[px\].
pub const SIZE: (u32, u32) = (960, 560);

/// An output format, chosen by the file name's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// SVG text (labels stay text).
    Svg,
    /// A PNG image.
    Png,
}

impl Format {
    /// The format of `path` by its extension (`.svg` or `.png`, any case), if either.
    pub fn from_path(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "svg" => Some(Self::Svg),
            "png" => Some(Self::Png),
            _ => None,
        }
    }
}

/// The result of a drawing step.
pub(crate) type DrawResult = Result<(), String>;

/// Renders a picture whose drawing is generic over the backend.
pub(crate) trait Picture {
    /// Canvas size \[px\].
    fn size(&self) -> (u32, u32);
    /// Draws on `root`.
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// The bytes of `picture` in `format`.
pub(crate) fn bytes(picture: &impl Picture, format: Format) -> Result<Vec<u8>, String> {
    crate::font::init_font()?;
    let (w, h) = picture.size();
    match format {
        Format::Svg => {
            let mut text = String::new();
            picture.draw(SVGBackend::with_string(&mut text, (w, h)).into_drawing_area())?;
            Ok(text.into_bytes())
        }
        Format::Png => {
            let mut rgb = vec![0u8; (w * h * 3) as usize];
            picture.draw(BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area())?;
            let image = image::RgbImage::from_raw(w, h, rgb)
                .ok_or_else(|| "the picture's buffer has the wrong size".to_string())?;
            let mut png = std::io::Cursor::new(Vec::new());
            image
                .write_to(&mut png, image::ImageOutputFormat::Png)
                .map_err(|e| format!("PNG encoding: {e}"))?;
            Ok(png.into_inner())
        }
    }
}

/// Writes `<base>.svg` and `<base>.png` from one rendering function.
pub fn write_both(
    base: &Path,
    render: impl Fn(Format) -> Result<Vec<u8>, String>,
) -> Result<(), String> {
    for (format, ext) in [(Format::Svg, "svg"), (Format::Png, "png")] {
        let path = base.with_extension(ext);
        std::fs::write(&path, render(format)?).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}
