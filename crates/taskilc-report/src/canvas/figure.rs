//! What a figure is and how it is written: a [`Figure`] draws itself on any plotters backend,
//! and [`write_figure`] draws it twice, as PNG and as SVG, each with text from the embedded
//! font's outlines.

use super::font::{FONT_DATA, ensure_font};
use super::png::OutlinedBitmap;
use super::svg::{OutlinedSvg, Texts, finish};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Result of drawing.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Something that can draw itself on any plotters backend.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32) {
        (1000, 800)
    }
    /// Draws the whole figure.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// Writes `<stem>.png` and `<stem>.svg` in `dir`.
pub fn write_figure(fig: &impl Figure, dir: &Path, stem: &str) -> Result<(), String> {
    ensure_font();
    let png = dir.join(format!("{stem}.png"));
    {
        let backend = OutlinedBitmap::new(BitMapBackend::new(&png, fig.size()), FONT_DATA);
        let root = backend.into_drawing_area();
        fig.draw(&root)
            .and_then(|_| root.present().map_err(|e| e.into()))
            .map_err(|e| format!("{}: cannot draw: {e}", png.display()))?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    let mut buf = String::new();
    let texts = Texts::default();
    {
        let backend = OutlinedSvg::new(&mut buf, fig.size(), FONT_DATA, texts.clone());
        let root = backend.into_drawing_area();
        fig.draw(&root)
            .and_then(|_| root.present().map_err(|e| e.into()))
            .map_err(|e| format!("{}: cannot draw: {e}", svg.display()))?;
    }
    std::fs::write(&svg, finish(&buf, &texts))
        .map_err(|e| format!("{}: cannot write: {e}", svg.display()))
}
