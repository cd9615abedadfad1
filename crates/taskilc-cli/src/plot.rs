//! Figures: drawn with plotters and an embedded font (no system font needed), so that the same
//! input gives the same image on any machine.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;
use taskilc::{Robot, TrialRecord, Workspace, kinematics};

static FONT: Once = Once::new();
const FONT_NAME: &str = "sans-serif";

/// Registers the embedded font once per process.
fn ensure_font() {
    FONT.call_once(|| {
        // Ubuntu Light, embedded by the epaint_default_fonts crate
        let _ = plotters::style::register_font(
            FONT_NAME,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// The colour of trial `i` among `n` drawn trials.
fn trial_color(i: usize) -> RGBColor {
    const C: [RGBColor; 6] = [
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

/// Points of the arm drawn as a polyline: base, every joint, the tool (m).
pub fn arm_points(robot: &Robot, q: &[f64]) -> Vec<(f64, f64)> {
    let mut ws = Workspace::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    let mut pts: Vec<(f64, f64)> = ws.p.iter().map(|p| (p.x, p.y)).collect();
    pts.insert(0, (0.0, 0.0));
    pts.push((ws.tool.x, ws.tool.y));
    pts.dedup();
    pts
}

/// What Fig. 3 (and Fig. 8) show: the desired path, endpoint paths of some trials, the arm at
/// its initial and final posture.
pub struct PathFigure<'a> {
    /// Title line.
    pub title: String,
    /// The robot, to draw the arm.
    pub robot: &'a Robot,
    /// All trials of the run; `shown` picks which paths to draw.
    pub records: &'a [TrialRecord],
    /// Trial numbers (from 1) whose endpoint paths are drawn.
    pub shown: Vec<usize>,
}

/// Trials 1, 3 and the last (those that exist), as in Fig. 3.
pub fn fig3_trials(n: usize) -> Vec<usize> {
    let mut v: Vec<usize> = [1, 3, n]
        .into_iter()
        .filter(|&t| t >= 1 && t <= n)
        .collect();
    v.dedup();
    v
}

/// Writes the figure as a PNG.
pub fn write_path_png(path: &Path, fig: &PathFigure) -> Result<(), String> {
    ensure_font();
    let root = BitMapBackend::new(path, (900, 900)).into_drawing_area();
    draw_paths(&root, fig).map_err(|e| format!("{}: cannot draw: {e}", path.display()))?;
    root.present()
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

fn draw_paths<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &PathFigure,
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let first = &fig.records[0];
    let last = fig.records.last().expect("at least one trial");
    let arm0 = arm_points(fig.robot, first.q_at(0));
    let arm1 = arm_points(fig.robot, last.q_at(last.len() - 1));
    // a square window around everything drawn, so that the arm keeps its shape
    let mut pts: Vec<(f64, f64)> = arm0.iter().chain(&arm1).copied().collect();
    pts.extend(first.xd.iter().map(|p| (p.x, p.y)));
    for &t in &fig.shown {
        pts.extend(fig.records[t - 1].x.iter().map(|p| (p.x, p.y)));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in &pts {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    let span = (x1 - x0).max(y1 - y0) * 1.08 + 1e-3;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, (FONT_NAME, 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(65)
        .build_cartesian_2d(
            cx - span / 2.0..cx + span / 2.0,
            cy - span / 2.0..cy + span / 2.0,
        )?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FONT_NAME, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    // the arm at its initial and final posture
    for (pts, color, label) in [
        (&arm0, RGBColor(150, 150, 150), "arm at q(0)"),
        (
            &arm1,
            RGBColor(40, 40, 40),
            "arm at the end of the last trial",
        ),
    ] {
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(4)))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(4))
            });
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))?;
    }
    for (i, &t) in fig.shown.iter().enumerate() {
        let color = trial_color(i);
        chart
            .draw_series(LineSeries::new(
                fig.records[t - 1].x.iter().map(|p| (p.x, p.y)),
                color.stroke_width(2),
            ))?
            .label(format!("trial {t}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
            });
    }
    // desired path, on top
    chart
        .draw_series(DashedLineSeries::new(
            first.xd.iter().map(|p| (p.x, p.y)),
            8,
            5,
            BLACK.stroke_width(2),
        ))?
        .label("desired x_d")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .label_font((FONT_NAME, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    Ok(())
}
