//! What the two backends with outlined text ([`super::png`], [`super::svg`]) share: where the
//! glyphs of a text go, laid out as plotters lays text out but at the font's own advances and
//! kerning, unrounded; and the drawing methods they hand to their inner backend unchanged.

use ab_glyph::{Font, FontRef, ScaleFont};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendCoord, BackendTextStyle, FontTransform};

/// The [`DrawingBackend`] methods a text-drawing wrapper hands to its `inner` backend unchanged:
/// everything but `draw_text` and `draw_path`.
macro_rules! forward_to_inner {
    () => {
        fn get_size(&self) -> (u32, u32) {
            self.inner.get_size()
        }
        fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.inner.ensure_prepared()
        }
        fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.inner.present()
        }
        fn draw_pixel(
            &mut self,
            point: BackendCoord,
            color: BackendColor,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.inner.draw_pixel(point, color)
        }
        fn draw_line<S: BackendStyle>(
            &mut self,
            from: BackendCoord,
            to: BackendCoord,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.inner.draw_line(from, to, style)
        }
        fn draw_rect<S: BackendStyle>(
            &mut self,
            a: BackendCoord,
            b: BackendCoord,
            style: &S,
            fill: bool,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.inner.draw_rect(a, b, style, fill)
        }
        fn draw_circle<S: BackendStyle>(
            &mut self,
            c: BackendCoord,
            r: u32,
            style: &S,
            fill: bool,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.inner.draw_circle(c, r, style, fill)
        }
        fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            vert: I,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.inner.fill_polygon(vert, style)
        }
        fn estimate_text_size<S: BackendTextStyle>(
            &self,
            text: &str,
            style: &S,
        ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
            self.inner.estimate_text_size(text, style)
        }
    };
}
pub(crate) use forward_to_inner;

/// Where the glyphs of a text go, laid out as plotters lays it out (its box, anchor and
/// rotation) but with the font's own advances and kerning, unrounded.
pub(crate) struct Layout {
    /// Font size (px).
    pub size: f32,
    /// The baseline's height in layout space (y down).
    pub baseline: f32,
    /// Each glyph and the x of its origin in layout space.
    pub glyphs: Vec<(ab_glyph::GlyphId, f32)>,
    dx: f32,
    dy: f32,
    min: (f32, f32),
    transform: FontTransform,
    pos: BackendCoord,
}

impl Layout {
    /// The layout of `text` in `style` at `pos`, or `None` if plotters cannot size it.
    pub fn of<S: BackendTextStyle>(
        font: &FontRef<'static>,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Option<Self> {
        let size = style.size() as f32;
        let scaled = font.as_scaled(size);
        let ((min_x, min_y), (max_x, max_y)) = style.layout_box(text).ok()?;
        let (width, height) = ((max_x - min_x) as f32, (max_y - min_y) as f32);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Right => -width,
            HPos::Center => -width / 2.0,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.0,
            VPos::Center => -height / 2.0,
            VPos::Bottom => -height,
        };
        let mut glyphs = Vec::with_capacity(text.len());
        let mut x_shift = 0.0f32;
        let mut prev = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = prev {
                x_shift += scaled.kern(p, id);
            }
            prev = Some(id);
            glyphs.push((id, x_shift));
            x_shift += scaled.h_advance(id);
        }
        Some(Self {
            size,
            baseline: size / 2.0,
            glyphs,
            dx,
            dy,
            min: (min_x as f32, min_y as f32),
            transform: style.transform(),
            pos,
        })
    }

    /// A point of layout space (y down) in device pixels.
    pub fn place(&self, x: f32, y: f32) -> (f32, f32) {
        let (x, y) = (x + self.dx - self.min.0, y + self.dy - self.min.1);
        let (x, y) = match self.transform {
            FontTransform::Rotate90 => (-y, x),
            FontTransform::Rotate180 => (-x, -y),
            FontTransform::Rotate270 => (y, -x),
            _ => (x, y),
        };
        (self.pos.0 as f32 + x, self.pos.1 as f32 + y)
    }

    /// Whether the text is drawn unrotated.
    pub fn upright(&self) -> bool {
        !matches!(
            self.transform,
            FontTransform::Rotate90 | FontTransform::Rotate180 | FontTransform::Rotate270
        )
    }
}
