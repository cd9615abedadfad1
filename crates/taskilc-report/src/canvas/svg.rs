//! An SVG backend whose text is drawn as glyph outlines from the embedded font, so that an SVG
//! looks the same on every machine, with or without the font installed.
//!
//! Plotters' SVG backend writes `<text>` elements that a viewer renders with whatever font it
//! has. This wrapper hands the inner backend a numbered placeholder instead of each string,
//! remembers the outline path of the real string, and [`finish`] swaps every placeholder
//! element for its `<path>`.

use super::text::{Layout, forward_to_inner};
use ab_glyph::{Font, FontRef, OutlineCurve, ScaleFont};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};
use plotters_svg::SVGBackend;
use std::cell::RefCell;
use std::fmt::Write;
use std::rc::Rc;

/// Marks a placeholder string: a private-use character, then the index of the text.
const MARK: char = '\u{E000}';

/// The outline paths of the texts drawn so far, by placeholder index.
pub type Texts = Rc<RefCell<Vec<String>>>;

/// [`SVGBackend`] with text drawn as outlines.
pub struct OutlinedSvg<'a> {
    inner: SVGBackend<'a>,
    font: FontRef<'static>,
    texts: Texts,
}

impl<'a> OutlinedSvg<'a> {
    /// Draws into `buf`; `font` is the TrueType data registered with plotters for text layout.
    pub fn new(buf: &'a mut String, size: (u32, u32), font: &'static [u8], texts: Texts) -> Self {
        Self {
            inner: SVGBackend::with_string(buf, size),
            font: FontRef::try_from_slice(font).expect("embedded font parses"),
            texts,
        }
    }

    /// The outline of `text` as SVG path data, laid out as plotters lays out text.
    fn outline<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Option<String> {
        let layout = Layout::of(&self.font, text, style, pos)?;
        let scaled = self.font.as_scaled(layout.size);
        let s = scaled.h_scale_factor();
        let mut d = String::new();
        for &(id, x_shift) in &layout.glyphs {
            if let Some(outline) = self.font.outline(id) {
                let pt =
                    |p: ab_glyph::Point| layout.place(x_shift + p.x * s, layout.baseline - p.y * s);
                let mut last: Option<ab_glyph::Point> = None;
                for curve in &outline.curves {
                    let (start, end) = match curve {
                        OutlineCurve::Line(a, b) => (*a, *b),
                        OutlineCurve::Quad(a, _, b) => (*a, *b),
                        OutlineCurve::Cubic(a, _, _, b) => (*a, *b),
                    };
                    if last != Some(start) {
                        if last.is_some() {
                            d.push('Z');
                        }
                        let (x, y) = pt(start);
                        let _ = write!(d, "M{x:.2} {y:.2}");
                    }
                    match curve {
                        OutlineCurve::Line(_, b) => {
                            let (x, y) = pt(*b);
                            let _ = write!(d, "L{x:.2} {y:.2}");
                        }
                        OutlineCurve::Quad(_, c, b) => {
                            let ((cx, cy), (x, y)) = (pt(*c), pt(*b));
                            let _ = write!(d, "Q{cx:.2} {cy:.2} {x:.2} {y:.2}");
                        }
                        OutlineCurve::Cubic(_, c1, c2, b) => {
                            let ((ax, ay), (bx, by), (x, y)) = (pt(*c1), pt(*c2), pt(*b));
                            let _ = write!(d, "C{ax:.2} {ay:.2} {bx:.2} {by:.2} {x:.2} {y:.2}");
                        }
                    }
                    last = Some(end);
                }
                if last.is_some() {
                    d.push('Z');
                }
            }
        }
        Some(d)
    }
}

fn svg_color(c: BackendColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.rgb.0, c.rgb.1, c.rgb.2)
}

impl DrawingBackend for OutlinedSvg<'_> {
    type ErrorType = <SVGBackend<'static> as DrawingBackend>::ErrorType;

    forward_to_inner!();

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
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
        match self.outline(text, style, pos) {
            Some(d) => {
                let element = format!(
                    "<path d=\"{d}\" fill=\"{}\" opacity=\"{}\"/>",
                    svg_color(color),
                    color.alpha
                );
                let index = {
                    let mut texts = self.texts.borrow_mut();
                    texts.push(element);
                    texts.len() - 1
                };
                self.inner.draw_text(&format!("{MARK}{index}"), style, pos)
            }
            None => self.inner.draw_text(text, style, pos),
        }
    }
}

/// Replaces every placeholder `<text>` element in `svg` with its outline path.
pub fn finish(svg: &str, texts: &Texts) -> String {
    let texts = texts.borrow();
    let mut out = String::with_capacity(svg.len() + texts.iter().map(String::len).sum::<usize>());
    let mut rest = svg;
    while let Some(open) = rest.find("<text") {
        let Some(close_rel) = rest[open..].find("</text>") else {
            break;
        };
        let close = open + close_rel + "</text>".len();
        let element = &rest[open..close];
        let replaced = element
            .find(MARK)
            .and_then(|m| {
                let digits: String = element[m + MARK.len_utf8()..]
                    .chars()
                    .take_while(char::is_ascii_digit)
                    .collect();
                digits.parse::<usize>().ok()
            })
            .and_then(|i| texts.get(i));
        out.push_str(&rest[..open]);
        match replaced {
            Some(path) => out.push_str(path),
            None => out.push_str(element),
        }
        rest = &rest[close..];
    }
    out.push_str(rest);
    out
}
