//! Figures against time ([`TimeFigure`], Figs. 5-7, 12-14): signals of some trials, one panel
//! per [`Channel`], the end of the motion marked and a pen's travel moves shaded; and the
//! channels the paper's figures draw.

use super::chart::{TRAVEL_SHADE, tick, trial_color, trial_entries};
use super::figure::{DrawResult, Figure};
use super::font::FONT_NAME;
use super::frame::{Entry, Heading, Key};
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use taskilc::TrialRecord;

/// A signal of a trial at sample k.
pub type Signal<'a> = Box<dyn Fn(&TrialRecord, usize) -> f64 + 'a>;

/// One channel of a time-response figure.
pub struct Channel<'a> {
    /// Axis label with unit, e.g. "x (m)".
    pub label: String,
    /// The signal of a trial at sample k.
    pub value: Signal<'a>,
    /// The desired signal, if any.
    pub desired: Option<Signal<'a>>,
    /// Convert for display (e.g. rad to deg).
    pub scale: f64,
    /// Legend label of this panel's dashed reference, if not the figure's.
    pub reference: Option<&'static str>,
}

/// Figs. 5, 6, 7, 12: signals against time for some trials, one panel per channel, the end of
/// the motion T marked.
pub struct TimeFigure<'a> {
    /// Heading.
    pub heading: Heading,
    /// All trials.
    pub records: &'a [TrialRecord],
    /// Trials drawn.
    pub shown: Vec<usize>,
    /// Panels, top to bottom.
    pub channels: Vec<Channel<'a>>,
    /// End of the motion T (s), marked by a vertical line.
    pub motion_end: f64,
    /// Legend label of the dashed reference signal.
    pub reference: &'a str,
    /// Time intervals shaded in every panel (s): the travel moves of a pen that lifts.
    pub shade: Vec<(f64, f64)>,
}

impl Figure for TimeFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 100 + 280 * self.channels.len() as u32)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let mut entries = trial_entries(&self.shown, self.records);
        for ch in self.channels.iter().filter(|c| c.desired.is_some()) {
            entries.push(Entry::dashed(
                ch.reference.unwrap_or(self.reference),
                BLACK,
                2,
            ));
        }
        if !self.shade.is_empty() {
            entries.push(Entry::solid("travel move (pen up)", TRAVEL_SHADE, 10));
        }
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 15).draw_above(&area)?;
        let panels = area.split_evenly((self.channels.len(), 1));
        let t_end = self.records[0].t.last().copied().unwrap_or(1.0);
        // thin the samples for drawing: at most about 1500 points per line
        let n = self.records[0].len();
        let stride = (n / 1500).max(1);
        let ks: Vec<usize> = (0..n)
            .step_by(stride)
            .chain(std::iter::once(n - 1))
            .collect();
        for (panel, ch) in panels.iter().zip(&self.channels) {
            let mut lo = f64::MAX;
            let mut hi = f64::MIN;
            for &t in &self.shown {
                for &k in &ks {
                    let v = (ch.value)(&self.records[t - 1], k) * ch.scale;
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            if let Some(d) = &ch.desired {
                for &k in &ks {
                    let v = d(&self.records[0], k) * ch.scale;
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            if lo > hi {
                // nothing finite to draw
                (lo, hi) = (0.0, 1.0);
            }
            let pad = ((hi - lo) * 0.08).max(1e-9);
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..t_end, lo - pad..hi + pad)?;
            chart
                .configure_mesh()
                .x_label_formatter(&tick)
                .y_label_formatter(&tick)
                .x_desc("t (s)")
                .y_desc(ch.label.as_str())
                .label_style((FONT_NAME, 14))
                .axis_desc_style((FONT_NAME, 16))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            chart.draw_series(self.shade.iter().map(|&(a, b)| {
                Rectangle::new([(a, lo - pad), (b, hi + pad)], TRAVEL_SHADE.filled())
            }))?;
            chart.draw_series(DashedLineSeries::new(
                [(self.motion_end, lo - pad), (self.motion_end, hi + pad)],
                4,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))?;
            for (i, &t) in self.shown.iter().enumerate() {
                let color = trial_color(i);
                let rec = &self.records[t - 1];
                chart.draw_series(LineSeries::new(
                    ks.iter()
                        .map(|&k| (rec.t[k], (ch.value)(rec, k) * ch.scale))
                        // eigenvalues are NaN where J J^T is singular: leave a gap
                        .filter(|(_, y)| y.is_finite()),
                    color.stroke_width(2),
                ))?;
            }
            if let Some(d) = &ch.desired {
                let rec = &self.records[0];
                chart.draw_series(DashedLineSeries::new(
                    ks.iter().map(|&k| (rec.t[k], d(rec, k) * ch.scale)),
                    8,
                    5,
                    BLACK.stroke_width(2),
                ))?;
            }
        }
        Ok(())
    }
}

/// Fig. 12: x, y and the contact force λ against t, λ_d dashed.
pub fn contact_channels<'a>(names: &[&str]) -> Vec<Channel<'a>> {
    let mut ch = position_channels(names);
    ch.push(Channel {
        label: "contact force λ (N)".into(),
        value: Box::new(|r, k| r.lambda[k]),
        desired: Some(Box::new(|r, _| r.lambda_d.unwrap_or(0.0))),
        scale: 1.0,
        reference: Some("desired force λ_d"),
    });
    ch
}

/// A pen that lifts between strokes: its height above the paper (the side view against time,
/// the lift's profile dashed) and the contact force, zero in flight.
pub fn pen_channels<'a>() -> Vec<Channel<'a>> {
    vec![
        Channel {
            label: "pen height above the paper (m)".into(),
            value: Box::new(|r, k| r.phi[k]),
            // the height the lift asks for: φ less the error along the task's z
            desired: Some(Box::new(|r, k| {
                let z = r.task.coords().iter().position(|&c| c == 2);
                r.phi[k] - z.map_or(0.0, |i| r.dx[k][i])
            })),
            scale: 1.0,
            reference: Some("desired height (the lift)"),
        },
        contact_channels(&[]).pop().expect("the force channel"),
    ]
}

/// A recorded task-space signal of a trial (x, x-dot, ...), one task vector per sample.
type TaskSignal = fn(&TrialRecord) -> &[Vector3<f64>];

/// One panel per task coordinate, a task-space signal against its desired one.
fn task_channels<'a>(
    names: &[&str],
    suffix: &str,
    unit: &str,
    actual: TaskSignal,
    desired: TaskSignal,
) -> Vec<Channel<'a>> {
    (0..names.len())
        .map(|i| Channel {
            label: format!("{}{suffix} ({unit})", names[i]),
            value: Box::new(move |r: &TrialRecord, k| actual(r)[k][i]),
            desired: Some(Box::new(move |r: &TrialRecord, k| desired(r)[k][i])),
            scale: 1.0,
            reference: None,
        })
        .collect()
}

/// Fig. 5: the task coordinates (named, e.g. x and y) against t.
pub fn position_channels<'a>(names: &[&str]) -> Vec<Channel<'a>> {
    task_channels(names, "", "m", |r| &r.x, |r| &r.x_d)
}

/// Fig. 6: their velocities against t.
pub fn velocity_channels<'a>(names: &[&str]) -> Vec<Channel<'a>> {
    task_channels(names, "-dot", "m/s", |r| &r.xdot, |r| &r.xdot_d)
}

/// Fig. 7: joint angles against t, in degrees.
pub fn joint_channels<'a>(dof: usize) -> Vec<Channel<'a>> {
    (0..dof)
        .map(|i| Channel {
            label: format!("q{} (deg)", i + 1),
            value: Box::new(move |r: &TrialRecord, k| r.q_at(k)[i]),
            desired: None,
            scale: 180.0 / std::f64::consts::PI,
            reference: None,
        })
        .collect()
}
