//! Signals against time ([`SignalFigure`]): a few named series of (t, value) points on one
//! chart, as the certificate draws the input deviation its map stretches most.

use super::chart::{tick, trial_color};
use super::figure::{DrawResult, Figure};
use super::font::FONT_NAME;
use super::frame::{Entry, Heading, Key};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Named series of (t, value) points against time, on a linear scale.
pub struct SignalFigure {
    /// Heading.
    pub heading: Heading,
    /// (name, points).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// The y axis' label.
    pub quantity: String,
    /// A vertical line and its label: the end of the motion, say.
    pub marker: Option<(f64, String)>,
}

impl Figure for SignalFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 600)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let mut entries: Vec<Entry> = (self.series.iter().enumerate())
            .map(|(i, (name, _))| Entry::solid(name.clone(), trial_color(i), 2))
            .collect();
        if let Some((_, label)) = &self.marker {
            entries.push(Entry::dashed(label.clone(), RGBColor(120, 120, 120), 1));
        }
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 16).draw_above(&area)?;
        let points = || {
            (self.series.iter())
                .flat_map(|(_, p)| p.iter().copied())
                .filter(|(t, v)| t.is_finite() && v.is_finite())
        };
        let (t0, t1) = points().fold((f64::MAX, f64::MIN), |(a, b), (t, _)| (a.min(t), b.max(t)));
        let (t0, t1) = if t0 < t1 { (t0, t1) } else { (0.0, 1.0) };
        let (lo, hi) = points().fold((0.0_f64, 0.0_f64), |(a, b), (_, v)| (a.min(v), b.max(v)));
        let pad = 0.05 * (hi - lo).max(1e-300);
        let mut chart = ChartBuilder::on(&area)
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(self.quantity.as_str())
            .x_label_formatter(&|x| tick(x))
            .y_label_formatter(&|y| tick(y))
            .label_style((FONT_NAME, 16))
            .axis_desc_style((FONT_NAME, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (i, (_, pts)) in self.series.iter().enumerate() {
            let pts: Vec<(f64, f64)> = (pts.iter().copied())
                .filter(|(t, v)| t.is_finite() && v.is_finite())
                .collect();
            chart.draw_series(LineSeries::new(pts, trial_color(i).stroke_width(2)))?;
        }
        if let Some((t, _)) = &self.marker {
            let grey = RGBColor(120, 120, 120);
            chart.draw_series(DashedLineSeries::new(
                vec![(*t, lo - pad), (*t, hi + pad)],
                6,
                4,
                grey.stroke_width(1),
            ))?;
        }
        Ok(())
    }
}
