//! What every figure has around its data: a heading (what the figure shows, and under it the
//! experiment's description), a key drawn beside the panels so that it never covers a curve,
//! and windows with equal scales on both axes for figures of the plane.

use super::figure::DrawResult;
use super::font::FONT_NAME;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;

/// The two lines at the top of a figure.
#[derive(Clone, Debug)]
pub struct Heading {
    /// What the figure shows, e.g. "Endpoint paths and postures".
    pub title: String,
    /// Which experiment: its description (or its name when it has none).
    pub subtitle: String,
}

impl Heading {
    /// A heading of `title` over `subtitle`.
    pub fn new(title: impl Into<String>, subtitle: impl Into<String>) -> Self {
        Heading {
            title: title.into(),
            subtitle: subtitle.into(),
        }
    }

    /// Draws the heading across the top of `area` and returns the area below it.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>, Box<dyn std::error::Error>>
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = area.dim_in_pixel();
        let height = if self.subtitle.is_empty() { 40 } else { 62 };
        let (top, rest) = area.split_vertically(height);
        let grey = RGBColor(90, 90, 90);
        let centre = |size: u32, color: &'static RGBColor| {
            TextStyle::from((FONT_NAME, size).into_font())
                .color(color)
                .pos(Pos::new(HPos::Center, VPos::Top))
        };
        // the title at 24 px, smaller (to 15 px) where it would not fit the width
        let room = f64::from(w.saturating_sub(30));
        let wide = area.estimate_text_size(&self.title, &centre(24, &BLACK))?.0;
        let size = if f64::from(wide) > room {
            ((24.0 * room / f64::from(wide)).floor() as u32).max(15)
        } else {
            24
        };
        top.draw_text(&self.title, &centre(size, &BLACK), (w as i32 / 2, 8))?;
        if !self.subtitle.is_empty() {
            let style = TextStyle::from((FONT_NAME, 16).into_font())
                .color(&grey)
                .pos(Pos::new(HPos::Center, VPos::Top));
            let text = fit(&top, &self.subtitle, &style, w.saturating_sub(40))?;
            top.draw_text(&text, &style, (w as i32 / 2, 38))?;
        }
        Ok(rest)
    }
}

/// `text`, cut at a word and ended with an ellipsis if it is wider than `width` pixels.
fn fit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    width: u32,
) -> Result<String, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let wide = |s: &str| -> Result<bool, Box<dyn std::error::Error>> {
        Ok(area.estimate_text_size(s, style)?.0 > width)
    };
    if !wide(text)? {
        return Ok(text.to_string());
    }
    let mut words: Vec<&str> = text.split(' ').collect();
    while words.len() > 1 {
        words.pop();
        let cut = format!("{} …", words.join(" "));
        if !wide(&cut)? {
            return Ok(cut);
        }
    }
    Ok("…".into())
}

/// How one entry of a key shows its series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
    /// A solid line through a dot.
    Dotted,
}

/// One entry of a key: a sample of the line and its label.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The label.
    pub label: String,
    /// The line's colour.
    pub color: RGBColor,
    /// The line's width (px).
    pub width: u32,
    /// Solid, dashed or dotted.
    pub stroke: Stroke,
}

impl Entry {
    /// A solid line.
    pub fn solid(label: impl Into<String>, color: RGBColor, width: u32) -> Self {
        Entry {
            label: label.into(),
            color,
            width,
            stroke: Stroke::Solid,
        }
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, color: RGBColor, width: u32) -> Self {
        Entry {
            stroke: Stroke::Dashed,
            ..Entry::solid(label, color, width)
        }
    }

    /// A line through a dot.
    pub fn dotted(label: impl Into<String>, color: RGBColor, width: u32) -> Self {
        Entry {
            stroke: Stroke::Dotted,
            ..Entry::solid(label, color, width)
        }
    }
}

/// A key drawn in its own strip, outside every panel: entries left to right, wrapped onto as
/// many centred rows as the width needs.
pub struct Key {
    entries: Vec<Entry>,
    font: u32,
}

/// One row of a key: (entry index, entry width in px) left to right, and the row's width.
type Row = (Vec<(usize, i32)>, i32);

const SAMPLE: i32 = 30;
const GAP: i32 = 8;
const SPACING: i32 = 26;

impl Key {
    /// A key of `entries` in text of `font` px; a repeated entry is shown once.
    pub fn new(entries: Vec<Entry>, font: u32) -> Self {
        let mut unique: Vec<Entry> = Vec::new();
        for e in entries {
            if !unique.contains(&e) {
                unique.push(e);
            }
        }
        Key {
            entries: unique,
            font,
        }
    }

    fn style(&self) -> TextStyle<'static> {
        TextStyle::from((FONT_NAME, self.font).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center))
    }

    /// The rows of entries (indices) and each row's width, for an area `width` px wide.
    fn rows<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        width: i32,
    ) -> Result<Vec<Row>, Box<dyn std::error::Error>>
    where
        DB::ErrorType: 'static,
    {
        let style = self.style();
        let mut rows: Vec<Row> = vec![(Vec::new(), 0)];
        for (i, e) in self.entries.iter().enumerate() {
            let text = area.estimate_text_size(&e.label, &style)?.0 as i32;
            let w = SAMPLE + GAP + text;
            let row = rows.last_mut().expect("one row at least");
            let needed = if row.0.is_empty() {
                w
            } else {
                row.1 + SPACING + w
            };
            if needed > width && !row.0.is_empty() {
                rows.push((vec![(i, w)], w));
            } else {
                row.0.push((i, w));
                row.1 = needed;
            }
        }
        Ok(rows)
    }

    /// Splits a strip for the key off the top of `area`, draws the key in it and returns the
    /// area below. An empty key takes no room.
    pub fn draw_above<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>, Box<dyn std::error::Error>>
    where
        DB::ErrorType: 'static,
    {
        if self.entries.is_empty() {
            return Ok(area.clone());
        }
        let (w, _) = area.dim_in_pixel();
        let rows = self.rows(area, w as i32 - 40)?;
        let line = self.font as i32 + 10;
        let (strip, rest) = area.split_vertically(line * rows.len() as i32 + 8);
        let style = self.style();
        for (r, (row, width)) in rows.iter().enumerate() {
            let mut x = (w as i32 - width) / 2;
            let y = 4 + line * r as i32 + line / 2;
            for &(i, entry_width) in row {
                let e = &self.entries[i];
                draw_sample(&strip, e, (x, y))?;
                strip.draw_text(&e.label, &style, (x + SAMPLE + GAP, y))?;
                x += entry_width + SPACING;
            }
        }
        Ok(rest)
    }
}

/// The line sample of an entry, starting at `(x, y)`.
fn draw_sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    e: &Entry,
    (x, y): (i32, i32),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let style = e.color.stroke_width(e.width);
    match e.stroke {
        Stroke::Solid | Stroke::Dotted => {
            area.draw(&PathElement::new(vec![(x, y), (x + SAMPLE, y)], style))?;
        }
        Stroke::Dashed => {
            for (a, b) in [(0, 8), (12, 20), (24, SAMPLE)] {
                area.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], style))?;
            }
        }
    }
    if e.stroke == Stroke::Dotted {
        area.draw(&Circle::new((x + SAMPLE / 2, y), 4, e.color.filled()))?;
    }
    Ok(())
}

/// Pixel size of the plotting area of a chart built on an area of `area` px with `margin` on
/// every side and label areas of `x_labels` (below) and `y_labels` (left) px.
pub fn plot_pixels(area: (u32, u32), margin: u32, x_labels: u32, y_labels: u32) -> (f64, f64) {
    (
        area.0.saturating_sub(2 * margin + y_labels).max(1) as f64,
        area.1.saturating_sub(2 * margin + x_labels).max(1) as f64,
    )
}

/// A window around `points`, widened by `pad` (relative) and then along one axis so that a
/// metre is as many pixels across as up on a plotting area of `pixels` (equal scales).
pub fn equal_window(
    points: impl Iterator<Item = (f64, f64)>,
    pad: f64,
    pixels: (f64, f64),
) -> (Range<f64>, Range<f64>) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 0.0, 0.0, 0.0);
    }
    let widest = (x1 - x0).max(y1 - y0);
    let (mut w, mut h) = (
        (x1 - x0) + pad * widest + 1e-3,
        (y1 - y0) + pad * widest + 1e-3,
    );
    // metres per pixel, the same on both axes: the larger of the two the data needs
    let per_pixel = (w / pixels.0).max(h / pixels.1);
    w = per_pixel * pixels.0;
    h = per_pixel * pixels.1;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (cx - w / 2.0..cx + w / 2.0, cy - h / 2.0..cy + h / 2.0)
}

#[cfg(test)]
mod tests;
