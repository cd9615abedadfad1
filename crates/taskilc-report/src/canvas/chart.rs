//! What the figures of runs draw with: trial colours, tick text, the arm's polyline, the
//! planes of the task, trial paths solid or dashed, the desired path and its travel moves, the
//! key entries of trials and of the desired path, and charts of the plane with equal scales.

use super::figure::DrawResult;
use super::font::FONT_NAME;
use super::frame::{self, Entry};
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use taskilc::{Robot, RobotData, Task, TrialRecord, kinematics};

/// Axis tick text as plotters writes it, except that a tick at zero reads "0.0", never "-0.0"
/// (a key point a rounding error below zero).
pub(crate) fn tick(v: &f64) -> String {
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
    let mut ws = RobotData::new(robot);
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
pub(crate) fn project(p: &Vector3<f64>, plane: (usize, usize)) -> (f64, f64) {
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

pub(crate) fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64, f64) {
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
pub(crate) fn trial_entries(shown: &[usize], records: &[TrialRecord]) -> Vec<Entry> {
    (shown.iter().enumerate())
        .map(|(i, &t)| trial_entry(i, &records[t - 1]))
        .collect()
}

/// The key entry of a shown trial (the i-th drawn).
pub(crate) fn trial_entry(i: usize, rec: &TrialRecord) -> Entry {
    Entry::solid(format!("trial {}", rec.trial), trial_color(i), 2)
}

/// The endpoint path of one trial: solid, and for a pen that lifts between strokes solid where
/// the pen is on the paper and dashed where it flies (each run overlaps the next by a sample).
pub(crate) fn trial_path<'a, DB: DrawingBackend + 'a>(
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
pub(crate) const TRAVEL_SHADE: RGBColor = RGBColor(232, 232, 232);

/// The desired path, dashed black.
pub(crate) fn desired_path<'a, DB: DrawingBackend + 'a>(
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
pub(crate) fn desired_entries(rec: &TrialRecord, width: u32) -> Vec<Entry> {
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

/// A chart of the plane with equal scales on `area`, its text at the sizes of the figures of
/// paths.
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

pub(crate) fn plane_chart<'a, DB: DrawingBackend + 'a>(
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
