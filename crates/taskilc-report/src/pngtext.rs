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

    /// Rows of the topmost and lowest ink in an RGB buffer of `width` on white.
    fn ink_rows(buf: &[u8], width: usize) -> (usize, usize) {
        let rows: Vec<usize> = buf
            .chunks(3)
            .enumerate()
            .filter(|(_, p)| p.iter().any(|c| *c < 200))
            .map(|(i, _)| i / width)
            .collect();
        (*rows.iter().min().unwrap(), *rows.iter().max().unwrap())
    }

    #[test]
    fn a_thick_line_that_turns_back_stays_where_its_points_are() {
        // a force that jumps up at a touch-down and settles a pixel lower: the polyline turns
        // back on itself, where plotters' mitre shot some hundred pixels down the figure
        let (w, h) = (200usize, 400usize);
        let path = [
            (50, 200),
            (60, 200),
            (61, 100),
            (61, 101),
            (62, 102),
            (80, 101),
        ];
        let mut buf = vec![255u8; w * h * 3];
        {
            let mut backend = OutlinedBitmap::new(
                BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)),
                crate::plot::FONT_DATA,
            );
            backend
                .draw_path(path, &Color::stroke_width(&RGBColor(0, 0, 0), 2))
                .unwrap();
            backend.present().unwrap();
        }
        let (top, bottom) = ink_rows(&buf, w);
        assert!(
            (98..=100).contains(&top) && (200..=202).contains(&bottom),
            "ink from row {top} to row {bottom}, the points from 100 to 200"
        );
        let (left, right) = ink(&buf, w);
        assert!(
            (48..=51).contains(&left) && (78..=82).contains(&right),
            "ink from column {left} to {right}, the points from 50 to 80"
        );
    }
}
