//! A bitmap backend whose text is rasterised from the embedded font's outlines at the font's
//! own advances and kerning, so that PNG text is spaced as the SVG text is.
//!
//! Plotters' bitmap backend places each glyph at a whole pixel, so the rounding of every
//! advance adds up along a word ("handwriting-cirde", "lissa jous"). This wrapper lays the
//! text out as [`crate::svgtext`] does and draws each glyph's coverage at its exact position.

use crate::svgtext::{Layout, forward_to_inner};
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
mod tests {
    use super::*;
    use ab_glyph::ScaleFont;
    use plotters::prelude::*;

    /// Columns of the leftmost and rightmost ink in an RGB buffer of `width` on white.
    fn ink(buf: &[u8], width: usize) -> (usize, usize) {
        let cols: Vec<usize> = buf
            .chunks(3)
            .enumerate()
            .filter(|(_, p)| p.iter().any(|c| *c < 200))
            .map(|(i, _)| i % width)
            .collect();
        (*cols.iter().min().unwrap(), *cols.iter().max().unwrap())
    }

    #[test]
    fn png_text_is_as_wide_as_the_font_says() {
        crate::plot::ensure_font();
        let font = FontRef::try_from_slice(crate::plot::FONT_DATA).unwrap();
        for text in ["handwriting-circle", "lissajous", "WAVE Tv, fig. 11"] {
            let size = 24.0;
            let (w, h) = (600usize, 60usize);
            let mut buf = vec![255u8; w * h * 3];
            {
                let backend = OutlinedBitmap::new(
                    BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)),
                    crate::plot::FONT_DATA,
                );
                let root = backend.into_drawing_area();
                root.draw_text(
                    text,
                    &(crate::plot::FONT_NAME, size).into_font().color(&BLACK),
                    (20, 10),
                )
                .unwrap();
                root.present().unwrap();
            }
            let (left, right) = ink(&buf, w);
            // the font's own metrics: advances and kerning from the first glyph's left edge
            // to the last glyph's right edge
            let scaled = font.as_scaled(size as f32);
            let (mut x, mut prev, mut first, mut last) = (0.0f32, None, None, 0.0f32);
            for c in text.chars() {
                let id = scaled.glyph_id(c);
                if let Some(p) = prev {
                    x += scaled.kern(p, id);
                }
                prev = Some(id);
                let g = id.with_scale_and_position(size as f32, point(x, 0.0));
                if let Some(o) = font.outline_glyph(g) {
                    let b = o.px_bounds();
                    first.get_or_insert(b.min.x);
                    last = b.max.x;
                }
                x += scaled.h_advance(id);
            }
            let expected = last - first.unwrap();
            let measured = (right - left + 1) as f32;
            assert!(
                (measured - expected).abs() <= 2.0,
                "{text:?}: ink {measured} px wide, the font's metrics {expected} px"
            );
        }
    }
}
