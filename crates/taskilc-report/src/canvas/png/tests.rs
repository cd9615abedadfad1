//! The PNG backend's text: as wide as the font says, and thick lines without mitre spikes.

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
    crate::canvas::font::ensure_font();
    let font = FontRef::try_from_slice(crate::canvas::font::FONT_DATA).unwrap();
    for text in ["handwriting-circle", "lissajous", "WAVE Tv, fig. 11"] {
        let size = 24.0;
        let (w, h) = (600usize, 60usize);
        let mut buf = vec![255u8; w * h * 3];
        {
            let backend = OutlinedBitmap::new(
                BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)),
                crate::canvas::font::FONT_DATA,
            );
            let root = backend.into_drawing_area();
            root.draw_text(
                text,
                &(crate::canvas::font::FONT_NAME, size)
                    .into_font()
                    .color(&BLACK),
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
            crate::canvas::font::FONT_DATA,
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
