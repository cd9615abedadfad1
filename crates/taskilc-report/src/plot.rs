//! Figures, each written as PNG and SVG: drawn with plotters and an embedded font (no system
//! font needed; SVG text is drawn as glyph outlines), so that the same input gives the same
//! files on any machine.

use crate::frame::{self, Entry, Heading, Key};
use crate::svgtext;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::Once;
use taskilc::{Robot, Task, TrialRecord, Workspace, kinematics};

static FONT: Once = Once::new();
pub(crate) const FONT_NAME: &str = "sans-serif";
pub(crate) const FONT_DATA: &[u8] = epaint_default_fonts::UBUNTU_LIGHT;

/// Result of drawing.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Registers the embedded font once per process.
pub(crate) fn ensure_font() {
    FONT.call_once(|| {
        // Ubuntu Light, embedded by the epaint_default_fonts crate
        let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT_DATA);
    });
}

/// Something that can draw itself on any plotters backend.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32) {
        (1000, 800)
    }
    /// Draws the whole figure.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// Writes `<stem>.png` and `<stem>.svg` in `dir`.
pub fn write_figure(fig: &impl Figure, dir: &Path, stem: &str) -> Result<(), String> {
    ensure_font();
    let png = dir.join(format!("{stem}.png"));
    {
        let backend =
            crate::pngtext::OutlinedBitmap::new(BitMapBackend::new(&png, fig.size()), FONT_DATA);
        let root = backend.into_drawing_area();
        fig.draw(&root)
            .and_then(|_| root.present().map_err(|e| e.into()))
            .map_err(|e| format!("{}: cannot draw: {e}", png.display()))?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    let mut buf = String::new();
    let texts = svgtext::Texts::default();
    {
        let backend = svgtext::OutlinedSvg::new(&mut buf, fig.size(), FONT_DATA, texts.clone());
        let root = backend.into_drawing_area();
        fig.draw(&root)
            .and_then(|_| root.present().map_err(|e| e.into()))
            .map_err(|e| format!("{}: cannot draw: {e}", svg.display()))?;
    }
    std::fs::write(&svg, svgtext::finish(&buf, &texts))
        .map_err(|e| format!("{}: cannot write: {e}", svg.display()))
}

/// Axis tick text as plotters writes it, except that a tick at zero reads "0.0", never "-0.0"
/// (a key point a rounding error below zero).
fn tick(v: &f64) -> String {
    let text = plotters::data::float::FloatPrettyPrinter {
        allow_scientific: false,
        min_decimal: 1,
        max_decimal: 5,
    }
    .print(*v);
    let unsigned = text.trim_start_matches('-');
    if unsigned.chars().all(|c| c == '0' || c == '.') {
        unsigned.to_string()
    } else {
        text
    }
}

/// The colour of the i-th trial drawn.
pub(crate) fn trial_color(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(140, 140, 0),
    ];
    C[i % C.len()]
}

/// Points of the arm drawn as a polyline, projected on the plane of the task coordinates
/// `plane`: base, every joint, the tool (m).
pub fn arm_points(robot: &Robot, q: &[f64], plane: (usize, usize)) -> Vec<(f64, f64)> {
    let mut ws = Workspace::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    let task = robot.task();
    let (a, b) = (task.coords()[plane.0], task.coords()[plane.1]);
    let mut pts: Vec<(f64, f64)> = ws.p.iter().map(|p| (p[a], p[b])).collect();
    pts.insert(0, (0.0, 0.0));
    pts.push((ws.tool[a], ws.tool[b]));
    pts.dedup();
    pts
}

/// The planes a figure of paths shows, as pairs of task coordinates (indices): the task's own
/// plane for two coordinates; for three, the first two (seen from above, for x, y, z) and the
/// first with the third (seen from the side).
pub fn task_planes(task: Task) -> Vec<(usize, usize)> {
    if task.dim() == 3 {
        vec![(0, 1), (0, 2)]
    } else {
        vec![(0, 1)]
    }
}

/// A task vector's coordinates in a plane of [`task_planes`].
fn project(p: &Vector3<f64>, plane: (usize, usize)) -> (f64, f64) {
    (p[plane.0], p[plane.1])
}

/// Trials 1, 3 and the last (those that exist), as in the paper's figures.
pub fn paper_trials(n: usize) -> Vec<usize> {
    let mut v: Vec<usize> = [1, 3, n]
        .into_iter()
        .filter(|&t| t >= 1 && t <= n)
        .collect();
    v.dedup();
    v
}

fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    (x0, x1, y0, y1)
}

pub(crate) type XyChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The key entries of the shown trials (numbers from 1 into `records`), in drawing order.
fn trial_entries(shown: &[usize], records: &[TrialRecord]) -> Vec<Entry> {
    (shown.iter().enumerate())
        .map(|(i, &t)| trial_entry(i, &records[t - 1]))
        .collect()
}

/// The key entry of a shown trial (the i-th drawn).
fn trial_entry(i: usize, rec: &TrialRecord) -> Entry {
    Entry::solid(format!("trial {}", rec.trial), trial_color(i), 2)
}

/// The endpoint path of one trial: solid, and for a pen that lifts between strokes solid where
/// the pen is on the paper and dashed where it flies (each run overlaps the next by a sample).
fn trial_path<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    rec: &TrialRecord,
    color: RGBColor,
    plane: (usize, usize),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let points = rec.x.iter().map(|p| project(p, plane));
    if rec.contact_phase.is_empty() {
        chart.draw_series(LineSeries::new(points, color.stroke_width(2)))?;
        return Ok(());
    }
    let points: Vec<(f64, f64)> = points.collect();
    for (start, end, on_paper) in runs(&rec.contact_phase) {
        let run = points[start..(end + 1).min(points.len())].iter().copied();
        if on_paper {
            chart.draw_series(LineSeries::new(run, color.stroke_width(2)))?;
        } else {
            chart.draw_series(DashedLineSeries::new(run, 6, 4, color.stroke_width(2)))?;
        }
    }
    Ok(())
}

/// The runs of equal values in `flags`: (first sample, one past the last, value).
pub(crate) fn runs(flags: &[bool]) -> Vec<(usize, usize, bool)> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=flags.len() {
        if k == flags.len() || flags[k] != flags[start] {
            out.push((start, k, flags[start]));
            start = k;
        }
    }
    out
}

/// The travel moves of a record's schedule (pen up), as time intervals (s): empty for a pen
/// that never lifts.
pub fn travel_intervals(rec: &TrialRecord) -> Vec<(f64, f64)> {
    let last = rec.t.len().saturating_sub(1);
    runs(&rec.pen_down)
        .into_iter()
        .filter(|&(_, _, down)| !down)
        .map(|(a, b, _)| (rec.t[a], rec.t[b.min(last)]))
        .collect()
}

/// The colour of the shading of the travel moves in time figures.
const TRAVEL_SHADE: RGBColor = RGBColor(232, 232, 232);

/// The desired path, dashed black.
fn desired_path<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    rec: &TrialRecord,
    width: u32,
    plane: (usize, usize),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let points: Vec<(f64, f64)> = rec.x_d.iter().map(|p| project(p, plane)).collect();
    draw_desired(chart, &points, &rec.pen_down, width)
}

/// A desired path: dashed black, and where `pen_down` (empty: the pen never lifts) says the pen
/// is up, dotted grey; each run overlaps the next by a sample so that they join.
pub(crate) fn draw_desired<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    points: &[(f64, f64)],
    pen_down: &[bool],
    width: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let schedule: Vec<bool> = if pen_down.is_empty() {
        vec![true; points.len()]
    } else {
        pen_down.to_vec()
    };
    for (start, end, down) in runs(&schedule) {
        let run = points[start..(end + 1).min(points.len())].iter().copied();
        let (dash, gap, color) = if down { (8, 5, BLACK) } else { (2, 4, TRAVEL) };
        chart.draw_series(DashedLineSeries::new(
            run,
            dash,
            gap,
            color.stroke_width(width),
        ))?;
    }
    Ok(())
}

/// The colour of the desired path's travel moves (pen up).
pub(crate) const TRAVEL: RGBColor = RGBColor(150, 150, 150);

/// The key entries of the desired path: dashed, and with pen lifts its travel moves dotted.
fn desired_entries(rec: &TrialRecord, width: u32) -> Vec<Entry> {
    let mut out = vec![Entry::dashed("desired x_d", BLACK, width)];
    if rec.pen_down.contains(&false) {
        out.push(Entry::dashed("travel move (pen up)", TRAVEL, width));
    }
    if rec.contact_phase.contains(&false) {
        out.push(Entry::dashed(
            "pen in the air (trials)",
            RGBColor(90, 90, 90),
            2,
        ));
    }
    out
}

/// Margin and label areas (px) of a chart of the plane, and the plotting area they leave on
/// `area`.
const PLANE_MARGIN: u32 = 20;
const PLANE_X_LABELS: u32 = 50;
const PLANE_Y_LABELS: u32 = 70;

/// A chart of the plane with equal scales on `area`, for figures outside this module.
pub(crate) fn plane_chart_on<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    points: impl Iterator<Item = (f64, f64)>,
    pad: f64,
    labels: (&str, &str),
) -> Result<XyChart<'a, DB>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    plane_chart(area, points, pad, (16, 18), labels)
}

fn plane_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    points: impl Iterator<Item = (f64, f64)>,
    pad: f64,
    font: (u32, u32),
    labels: (&str, &str),
) -> Result<XyChart<'a, DB>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let pixels = frame::plot_pixels(
        area.dim_in_pixel(),
        PLANE_MARGIN,
        PLANE_X_LABELS,
        PLANE_Y_LABELS,
    );
    let (xs, ys) = frame::equal_window(points, pad, pixels);
    // about one labelled grid line per 80 px
    let labels_for = |px: f64| ((px / 80.0) as usize).clamp(4, 10);
    let mut chart = ChartBuilder::on(area)
        .margin(PLANE_MARGIN)
        .x_label_area_size(PLANE_X_LABELS)
        .y_label_area_size(PLANE_Y_LABELS)
        .build_cartesian_2d(xs, ys)?;
    chart
        .configure_mesh()
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .x_desc(labels.0)
        .y_desc(labels.1)
        .x_labels(labels_for(pixels.0))
        .y_labels(labels_for(pixels.1))
        .label_style((FONT_NAME, font.0))
        .axis_desc_style((FONT_NAME, font.1))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    Ok(chart)
}

/// Figs. 3, 8, 9, 10: the desired path, endpoint paths of some trials, the arm at its initial
/// and final posture, on equal axes.
pub struct PathFigure<'a> {
    /// Heading.
    pub heading: Heading,
    /// The robot, to draw the arm.
    pub robot: &'a Robot,
    /// All trials of the run.
    pub records: &'a [TrialRecord],
    /// Trial numbers (from 1) whose endpoint paths are drawn.
    pub shown: Vec<usize>,
    /// Draw the arm.
    pub arm: bool,
}

impl Figure for PathFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let panels = task_planes(self.robot.task()).len() as u32;
        (900 * panels - 100 * (panels - 1), 960 - 60 * (panels - 1))
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let first = &self.records[0];
        let last = self.records.last().expect("at least one trial");
        let postures = [
            (
                first.q_at(0),
                RGBColor(150, 150, 150),
                "arm at q(0)".to_string(),
            ),
            (
                last.q_at(last.len() - 1),
                RGBColor(40, 40, 40),
                format!("arm at the end of trial {}", last.trial),
            ),
        ];
        let mut entries: Vec<Entry> = Vec::new();
        if self.arm {
            for (_, color, label) in &postures {
                entries.push(Entry::dotted(label.clone(), *color, 4));
            }
        }
        for (i, &t) in self.shown.iter().enumerate() {
            entries.push(trial_entry(i, &self.records[t - 1]));
        }
        entries.extend(desired_entries(first, 2));
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 16).draw_above(&area)?;
        let planes = task_planes(self.robot.task());
        let names = self.robot.task().names();
        let panels = area.split_evenly((1, planes.len()));
        for (panel, &plane) in panels.iter().zip(&planes) {
            let arms: Vec<(Vec<(f64, f64)>, RGBColor)> = if self.arm {
                (postures.iter())
                    .map(|(q, color, _)| (arm_points(self.robot, q, plane), *color))
                    .collect()
            } else {
                Vec::new()
            };
            let mut pts: Vec<(f64, f64)> = arms.iter().flat_map(|a| a.0.iter().copied()).collect();
            pts.extend(first.x_d.iter().map(|p| project(p, plane)));
            for &t in &self.shown {
                pts.extend(self.records[t - 1].x.iter().map(|p| project(p, plane)));
            }
            let labels = (
                format!("{} (m)", names[plane.0]),
                format!("{} (m)", names[plane.1]),
            );
            let mut chart = plane_chart(
                panel,
                pts.into_iter(),
                0.1,
                (16, 18),
                (&labels.0, &labels.1),
            )?;
            for (pts, color) in &arms {
                chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(4)))?;
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))?;
            }
            for (i, &t) in self.shown.iter().enumerate() {
                trial_path(&mut chart, &self.records[t - 1], trial_color(i), plane)?;
            }
            desired_path(&mut chart, first, 2, plane)?;
        }
        Ok(())
    }
}

/// Fig. 4: the endpoint path of each shown trial in its own panel, against the desired path,
/// all panels on the same equal axes.
pub struct PathPanels<'a> {
    /// Heading.
    pub heading: Heading,
    /// All trials.
    pub records: &'a [TrialRecord],
    /// Trials shown, one panel each.
    pub shown: Vec<usize>,
}

impl Figure for PathPanels<'_> {
    fn size(&self) -> (u32, u32) {
        (420 * self.shown.len() as u32 + 40, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let mut entries = trial_entries(&self.shown, self.records);
        entries.extend(desired_entries(&self.records[0], 1));
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 14).draw_above(&area)?;
        let panels = area.split_evenly((1, self.shown.len()));
        let first = &self.records[0];
        let names = first.task.names();
        let (xl, yl) = (format!("{} (m)", names[0]), format!("{} (m)", names[1]));
        let labels = (xl.as_str(), yl.as_str());
        let mut pts: Vec<(f64, f64)> = first.x_d.iter().map(|p| (p.x, p.y)).collect();
        for &t in &self.shown {
            pts.extend(self.records[t - 1].x.iter().map(|p| (p.x, p.y)));
        }
        let caption = TextStyle::from((FONT_NAME, 20).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for (i, (panel, &t)) in panels.iter().zip(&self.shown).enumerate() {
            let (w, _) = panel.dim_in_pixel();
            let (top, panel) = panel.split_vertically(30);
            top.draw_text(
                &format!("trial {}", self.records[t - 1].trial),
                &caption,
                (w as i32 / 2, 4),
            )?;
            let mut chart = plane_chart(&panel, pts.iter().copied(), 0.1, (14, 16), labels)?;
            trial_path(&mut chart, &self.records[t - 1], trial_color(i), (0, 1))?;
            desired_path(&mut chart, first, 1, (0, 1))?;
        }
        Ok(())
    }
}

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
        let all = self.series.iter().flat_map(|(_, v)| v.iter().copied());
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
        let x_range = 0.5..n as f64 + 0.5;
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
                .map(|(k, &e)| ((k + 1) as f64, e))
                .filter(|&(_, e)| !self.log || e > 0.0)
                .collect();
            chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
            if pts.len() <= 60 {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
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

/// Fig. 11 seen from the side: the arm in its own vertical plane (horizontal distance from the
/// base axis against height) at q(0) and at the end of the first and last trials, with the paper.
pub struct SideFigure<'a> {
    /// Heading.
    pub heading: Heading,
    /// The robot.
    pub robot: &'a Robot,
    /// All trials.
    pub records: &'a [TrialRecord],
}

/// Base, joints and tool in the arm's vertical plane: (signed horizontal distance along the
/// direction of the tool, height) (m).
fn side_points(robot: &Robot, q: &[f64]) -> Vec<(f64, f64)> {
    let mut ws = Workspace::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    let dir = nalgebra::Vector2::new(ws.tool.x, ws.tool.y);
    let dir = if dir.norm() > 1e-12 {
        dir / dir.norm()
    } else {
        nalgebra::Vector2::x()
    };
    let mut pts = vec![(0.0, 0.0)];
    pts.extend(ws.p.iter().map(|p| (p.x * dir.x + p.y * dir.y, p.z)));
    pts.push((ws.tool.x * dir.x + ws.tool.y * dir.y, ws.tool.z));
    pts.dedup();
    pts
}

impl Figure for SideFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 600)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let first = &self.records[0];
        let last = self.records.last().expect("at least one trial");
        let poses = [
            (
                side_points(self.robot, first.q_at(0)),
                RGBColor(150, 150, 150),
                "q(0)".to_string(),
            ),
            (
                side_points(self.robot, first.q_at(first.len() - 1)),
                trial_color(0),
                "end of trial 1".to_string(),
            ),
            (
                side_points(self.robot, last.q_at(last.len() - 1)),
                RGBColor(40, 40, 40),
                format!("end of trial {}", last.trial),
            ),
        ];
        let paper = RGBColor(120, 90, 40);
        let mut entries = vec![Entry::solid("paper", paper, 3)];
        entries.extend(
            (poses.iter()).map(|(_, color, label)| Entry::dotted(label.clone(), *color, 3)),
        );
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 16).draw_above(&area)?;
        let mut pts: Vec<(f64, f64)> = poses.iter().flat_map(|(p, _, _)| p.clone()).collect();
        // a strip of the paper under the arm
        let (x0, x1, _, _) = bounds(pts.iter().copied());
        pts.extend([(x0, -0.02), (x1, -0.02)]);
        let mut chart = plane_chart(
            &area,
            pts.into_iter(),
            0.15,
            (16, 18),
            (
                "horizontal distance from the base axis (m)",
                "height above the paper (m)",
            ),
        )?;
        let (xs, _) = (chart.x_range(), chart.y_range());
        chart.draw_series(LineSeries::new(
            [(xs.start, 0.0), (xs.end, 0.0)],
            paper.stroke_width(3),
        ))?;
        for (pts, color, _) in &poses {
            chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(3)))?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))?;
        }
        Ok(())
    }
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

#[cfg(test)]
mod tests {
    #[test]
    fn runs_split_a_schedule_where_it_switches() {
        use super::runs;
        assert_eq!(runs(&[]), vec![]);
        assert_eq!(runs(&[true, true]), vec![(0, 2, true)]);
        assert_eq!(
            runs(&[true, false, false, true]),
            vec![(0, 1, true), (1, 3, false), (3, 4, true)]
        );
    }

    #[test]
    fn a_tick_at_zero_has_no_sign() {
        assert_eq!(super::tick(&-1e-17), "0.0");
        assert_eq!(super::tick(&-0.0), "0.0");
        assert_eq!(super::tick(&-0.05), "-0.05");
        assert_eq!(super::tick(&0.25), "0.25");
        assert_eq!(super::tick(&-0.15), "-0.15");
    }
}
