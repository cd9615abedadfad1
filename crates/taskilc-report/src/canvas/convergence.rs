//! The convergence figure ([`ConvergenceFigure`]): a per-trial quantity against trial, one
//! line per experiment, on a log scale or a linear one.

use super::chart::{tick, trial_color};
use super::figure::{DrawResult, Figure};
use super::font::FONT_NAME;
use super::frame::{Entry, Heading, Key};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A per-trial quantity against trial, one line per experiment: the RMS endpoint error on a
/// log scale, or another.
pub struct ConvergenceFigure {
    /// Heading.
    pub heading: Heading,
    /// (experiment name, the quantity per trial).
    pub series: Vec<(String, Vec<f64>)>,
    /// The y axis' label, e.g. `"RMS endpoint error (m)"`.
    pub quantity: &'static str,
    /// A log scale.
    pub log: bool,
    /// The number of the first trial of every series (1 for a run's).
    pub first_trial: usize,
}

impl Figure for ConvergenceFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let entries = (self.series.iter().enumerate())
            .map(|(i, (name, _))| Entry::dotted(name.clone(), trial_color(i), 2))
            .collect();
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 16).draw_above(&area)?;
        let n = self.series.iter().map(|(_, v)| v.len()).max().unwrap_or(1);
        let all = (self.series.iter())
            .flat_map(|(_, v)| v.iter().copied())
            .filter(|v| v.is_finite());
        let (lo, hi) = if self.log {
            // a log scale shows the positive values only
            let lo = (all.clone().filter(|v| *v > 0.0))
                .fold(f64::MAX, f64::min)
                .max(1e-12);
            (lo / 2.0, 2.0 * all.fold(f64::MIN, f64::max).max(lo * 10.0))
        } else {
            let hi = all.fold(0.0, f64::max);
            (0.0, if hi > 0.0 { 1.1 * hi } else { 1.0 })
        };
        let builder = |area| {
            let mut b = ChartBuilder::on(area);
            b.margin(20).x_label_area_size(50).y_label_area_size(90);
            b
        };
        let first = self.first_trial as f64;
        let x_range = first - 0.5..first + n as f64 - 0.5;
        if self.log {
            let mut chart = builder(&area).build_cartesian_2d(x_range, (lo..hi).log_scale())?;
            self.mesh(&mut chart, n, &|y| format!("{y:.0e}"))?;
            self.lines(&mut chart)
        } else {
            let mut chart = builder(&area).build_cartesian_2d(x_range, lo..hi)?;
            self.mesh(&mut chart, n, &|y| tick(y))?;
            self.lines(&mut chart)
        }
    }
}

impl ConvergenceFigure {
    fn mesh<
        DB: DrawingBackend,
        Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    >(
        &self,
        chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, Y>>,
        n: usize,
        y_format: &dyn Fn(&f64) -> String,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        chart
            .configure_mesh()
            .x_desc("trial")
            .y_desc(self.quantity)
            .x_labels(n.min(20))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(y_format)
            .label_style((FONT_NAME, 16))
            .axis_desc_style((FONT_NAME, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        Ok(())
    }

    fn lines<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
        &self,
        chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, Y>>,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        for (i, (_, values)) in self.series.iter().enumerate() {
            let color = trial_color(i);
            let pts: Vec<(f64, f64)> = values
                .iter()
                .enumerate()
                .map(|(k, &e)| ((k + self.first_trial) as f64, e))
                .filter(|&(_, e)| e.is_finite() && (!self.log || e > 0.0))
                .collect();
            chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
            if pts.len() <= 60 {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
            }
        }
        Ok(())
    }
}
