//! `taskilc paths`: the desired path before any simulation, as a figure: the path in its plane
//! (travel moves dotted), its speed against time, and how far inside the arm's reach it stays.

use crate::canvas::chart;
use crate::canvas::figure::{DrawResult, Figure, write_figure};
use crate::canvas::font::FONT_NAME;
use crate::canvas::frame::{Entry, Heading, Key};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use taskilc::Experiment;

/// The desired path sampled on the experiment's grid.
pub struct Preview {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// x_d at each sample, in task coordinates (m).
    pub x: Vec<nalgebra::Vector3<f64>>,
    /// |x_d-dot| (m/s).
    pub speed: Vec<f64>,
    /// Reach margin (m; negative outside).
    pub margin: Vec<f64>,
    /// Pen down at each sample, if the path lifts it.
    pub pen: Vec<bool>,
}

impl Preview {
    /// The desired path of `exp` at every grid sample of the motion and its hold.
    pub fn of(exp: &Experiment) -> Self {
        let samples = exp.samples();
        let mut p = Preview {
            t: Vec::with_capacity(samples),
            x: Vec::with_capacity(samples),
            speed: Vec::with_capacity(samples),
            margin: Vec::with_capacity(samples),
            pen: Vec::new(),
        };
        for k in 0..samples {
            let t = k as f64 * exp.dt;
            let (x, v) = exp.motion.desired(t);
            p.t.push(t);
            p.x.push(x);
            p.speed.push(v.norm());
            p.margin
                .push(taskilc::experiment::rules::reach_margin(exp, x));
            if let Some(down) = exp.motion.pen_down(t) {
                p.pen.push(down);
            }
        }
        p
    }

    /// Path length (m), peak speed (m/s) and least reach margin (m) with its time.
    pub fn figures(&self) -> (f64, f64, (f64, f64)) {
        let length = self.x.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let peak = self.speed.iter().copied().fold(0.0, f64::max);
        let least =
            (self.margin.iter().zip(&self.t)).fold((f64::INFINITY, 0.0), |(m, tm), (&v, &t)| {
                if v < m { (v, t) } else { (m, tm) }
            });
        (length, peak, least)
    }
}

/// The preview figure.
pub struct PreviewFigure<'a> {
    /// Heading.
    pub heading: Heading,
    /// The samples.
    pub preview: &'a Preview,
    /// Task coordinate names.
    pub names: Vec<&'static str>,
    /// End of the motion T (s).
    pub motion_end: f64,
}

impl Figure for PreviewFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1400, 700)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let p = self.preview;
        let mut entries = vec![Entry::dashed("desired x_d", BLACK, 2)];
        if p.pen.contains(&false) {
            entries.push(Entry::dashed(
                "travel move (pen up)",
                RGBColor(150, 150, 150),
                2,
            ));
        }
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 16).draw_above(&area)?;
        let (left, right) = area.split_horizontally(700);
        // the path in the plane of the first two task coordinates
        let pts: Vec<(f64, f64)> = p.x.iter().map(|x| (x[0], x[1])).collect();
        let labels = (
            format!("{} (m)", self.names[0]),
            format!("{} (m)", self.names[1]),
        );
        let mut chart =
            chart::plane_chart_on(&left, pts.iter().copied(), 0.15, (&labels.0, &labels.1))?;
        chart::draw_desired(&mut chart, &pts, &p.pen, 2)?;
        chart.draw_series([Circle::new(pts[0], 5, BLACK.filled())])?;
        // speed and reach margin against time
        let panels = right.split_evenly((2, 1));
        let t_end = p.t.last().copied().unwrap_or(1.0).max(1e-9);
        for (panel, (values, label)) in panels.iter().zip([
            (&p.speed, "speed |x_d-dot| (m/s)"),
            (&p.margin, "reach margin (m)"),
        ]) {
            let (lo, hi) = values
                .iter()
                .fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            let (lo, hi) = (lo.min(0.0), hi.max(lo + 1e-6));
            let pad = 0.08 * (hi - lo);
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..t_end, lo - pad..hi + pad)?;
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc(label)
                .label_style((FONT_NAME, 14))
                .axis_desc_style((FONT_NAME, 16))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            chart.draw_series(DashedLineSeries::new(
                [(self.motion_end, lo - pad), (self.motion_end, hi + pad)],
                4,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))?;
            chart.draw_series(LineSeries::new(
                p.t.iter().copied().zip(values.iter().copied()),
                RGBColor(31, 119, 180).stroke_width(2),
            ))?;
        }
        Ok(())
    }
}

/// Writes `paths.png` and `paths.svg` of the experiment's desired path into `dir`.
pub fn write_preview(dir: &Path, exp: &Experiment, subtitle: &str) -> Result<Preview, String> {
    let preview = Preview::of(exp);
    write_figure(
        &PreviewFigure {
            heading: Heading::new("Desired path, speed and reach margin", subtitle),
            preview: &preview,
            names: exp.robot.task().names(),
            motion_end: exp.motion.duration(),
        },
        dir,
        "paths",
    )?;
    Ok(preview)
}
