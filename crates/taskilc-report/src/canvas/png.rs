//! A bitmap backend whose text is rasterised from the embedded font's outlines at the font's
//! own advances and kerning, so that PNG text is spaced as the SVG text is.
//!
//! Plotters' bitmap backend places each glyph at a whole pixel, so the rounding of every
//! advance adds up along a word ("handwriting-cirde", "lissa jous"). This wrapper lays the
//! text out as [`super::svg`] does and draws each glyph's coverage at its exact position.

use super::text::{Layout, forward_to_inner};
use ab_glyph::{Font, FontRef, point};
use plotters::prelude::BitMapBackend;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// [`BitMapBackend`] with text rasterised from outlines.
pub struct OutlinedBitmap<'a> {
    inner: BitMapBackend<'a>,
    font: FontRef<'static>,
}

impl<'a> OutlinedBitmap<'a> {
    /// Wraps `inner`; `font` is the TrueType data registered with plotters for text layout.
    pub fn new(inner: BitMapBackend<'a>, font: &'static [u8]) -> Self {
        Self {
            inner,
            font: FontRef::try_from_slice(font).expect("embedded font parses"),
        }
    }
}

type BitmapError<'a> = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

impl<'a> DrawingBackend for OutlinedBitmap<'a> {
    type ErrorType = BitmapError<'a>;

    forward_to_inner!();

    /// A thick polyline drawn a segment at a time, with round joins. Plotters' bitmap backend
    /// mitres the whole polyline, and where a line turns back on itself within a pixel or two
    /// (a force that jumps at a touch-down and settles) the mitre of the inner side shoots
    /// far out of the chart; the SVG backend's polyline is joined by the renderer and has no
    /// such spike.
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let width = style.stroke_width();
        if width <= 1 {
            return self.inner.draw_path(path, style);
        }
        let mut points: Vec<BackendCoord> = path.into_iter().collect();
        points.dedup();
        for pair in points.windows(2) {
            self.inner.draw_path(pair.iter().copied(), style)?;
        }
        if points.len() > 2 {
            for &p in &points[1..points.len() - 1] {
                self.inner.draw_circle(p, width / 2, style, true)?;
            }
        }
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let Some(layout) = Layout::of(&self.font, text, style, pos) else {
            return self.inner.draw_text(text, style, pos);
        };
        let upright = layout.upright();
        for &(id, x_shift) in &layout.glyphs {
            // upright text is rasterised where it lands, to the sub-pixel; rotated text
            // (the y-axis labels) in layout space, then turned by whole pixels
            let origin = if upright {
                let (x, y) = layout.place(x_shift, layout.baseline);
                point(x, y)
            } else {
                point(x_shift, layout.baseline)
            };
            let Some(glyph) = self
                .font
                .outline_glyph(id.with_scale_and_position(layout.size, origin))
            else {
                continue;
            };
            let bounds = glyph.px_bounds();
            let mut pixels = Vec::new();
            glyph.draw(|x, y, coverage| {
                if coverage > 0.0 {
                    let (px, py) = (bounds.min.x + x as f32, bounds.min.y + y as f32);
                    let (px, py) = if upright {
                        (px, py)
                    } else {
                        let (cx, cy) = layout.place(px + 0.5, py + 0.5);
                        (cx - 0.5, cy - 0.5)
                    };
                    pixels.push(((px.round() as i32, py.round() as i32), coverage));
                }
            });
            for (p, coverage) in pixels {
                let c = BackendColor {
                    alpha: color.alpha * f64::from(coverage.min(1.0)),
                    rgb: color.rgb,
                };
                self.inner.draw_pixel(p, c)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
