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
    let text = svg_text(fig).map_err(|e| format!("{}: {e}", svg.display()))?;
    std::fs::write(&svg, text).map_err(|e| format!("{}: cannot write: {e}", svg.display()))
}

/// The figure as SVG text, as [`write_figure`] writes it to `<stem>.svg`.
pub fn svg_text(fig: &impl Figure) -> Result<String, String> {
    ensure_font();
    let mut buf = String::new();
    let texts = Texts::default();
    {
        let backend = OutlinedSvg::new(&mut buf, fig.size(), FONT_DATA, texts.clone());
        let root = backend.into_drawing_area();
        fig.draw(&root)
            .and_then(|_| root.present().map_err(|e| e.into()))
            .map_err(|e| format!("cannot draw: {e}"))?;
    }
    Ok(finish(&buf, &texts))
}

/// Where a drawn figure goes: [`Files`] or [`SvgOnly`].
pub trait Sink {
    /// Takes the figure.
    fn take(&mut self, fig: &impl Figure) -> Result<(), String>;
}

/// `<stem>.png` and `<stem>.svg` in `dir` ([`write_figure`]).
pub struct Files<'a> {
    /// The folder.
    pub dir: &'a Path,
    /// The files' name without extension.
    pub stem: &'a str,
}

impl Sink for Files<'_> {
    fn take(&mut self, fig: &impl Figure) -> Result<(), String> {
        write_figure(fig, self.dir, self.stem)
    }
}

/// The SVG text alone, in memory ([`svg_text`]).
#[derive(Default)]
pub struct SvgOnly(pub String);

impl Sink for SvgOnly {
    fn take(&mut self, fig: &impl Figure) -> Result<(), String> {
        self.0 = svg_text(fig)?;
        Ok(())
    }
}
