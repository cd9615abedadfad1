//! The `[motion]` table as a desired motion: the paper's paths and timings, waypoints, sampled
//! paths, drawings and text.

use super::checks::{finite, positive_reason};
use crate::error::InputError;
use crate::files::Files;
use crate::schema::*;
use nalgebra::Vector3;
use std::sync::Arc;
use taskilc::error::list;
use taskilc::motion::strokes::{Strokes, TimedSpline};
use taskilc::{Circle, DesiredMotion, Lissajous, PathError, Polyline, TimedPath, Timing};

pub(super) fn timing(t: TimingSpec) -> Timing {
    match t {
        TimingSpec::MinJerk => Timing::MinJerk,
        TimingSpec::Cubic => Timing::Cubic,
    }
}

/// A task point given with one entry per task coordinate (`m` of them), as a 3-vector.
pub(super) fn task_point(
    field: &str,
    v: &[f64],
    m: usize,
    source: &str,
) -> Result<Vector3<f64>, InputError> {
    if v.len() != m {
        return Err(InputError::new(
            source,
            field,
            list(v),
            format!("has {} entries, the task has {m} coordinates", v.len()),
        ));
    }
    finite(source, field, v)?;
    Ok(Vector3::from_fn(|i, _| if i < m { v[i] } else { 0.0 }))
}

/// `[motion]` with its path table, for a task of `m` coordinates.
/// `quantum` is the simulation's dt: paths timed by a speed end on its grid.
pub fn motion(
    m: &MotionSpec,
    task: usize,
    source: &str,
    files: &Files,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let timing = timing(m.timing);
    let finite = |field: &str, v: &[f64]| finite(source, field, v);
    Ok(match &m.path {
        PathSpec::Lissajous { duration_s, figure } => {
            let center = task_point("motion.lissajous.center_m", &figure.center_m, task, source)?;
            finite("motion.lissajous.amplitude_m", &figure.amplitude_m)?;
            finite("motion.lissajous.harmonics", &figure.harmonics)?;
            Arc::new(TimedPath {
                path: Lissajous {
                    center,
                    amplitude: figure.amplitude_m.into(),
                    harmonics: figure.harmonics.into(),
                },
                timing,
                duration: *duration_s,
            })
        }
        PathSpec::Circle { duration_s, circle } => {
            let center = task_point("motion.circle.center_m", &circle.center_m, task, source)?;
            Arc::new(TimedPath {
                path: Circle {
                    center,
                    radius: circle.radius_m,
                },
                timing,
                duration: *duration_s,
            })
        }
        PathSpec::Waypoints(w) => waypoints(w, task, source, quantum)?,
        PathSpec::Csv(c) => csv_path(c, task, source, files)?,
        PathSpec::Text(t) => text_path(t, task, source, quantum)?,
        PathSpec::Svg(s) => svg_path(s, source, files, quantum)?,
        PathSpec::Polyline(p) => {
            let vertices = (p.vertices_m.iter().enumerate())
                .map(|(i, v)| {
                    let field = format!("motion.polyline.vertices_m[{}]", i + 1);
                    if v.len() != task {
                        return Err(InputError::new(
                            source,
                            field,
                            list(v),
                            format!("has {} entries, the task has {task} coordinates", v.len()),
                        ));
                    }
                    Ok(Vector3::from_fn(|j, _| if j < task { v[j] } else { 0.0 }))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let polyline =
                Polyline::new(vertices, p.edge_time_s, p.dwell_s, timing).map_err(|e| match e {
                    PathError::TooFewVertices(_) => InputError::new(
                        source,
                        "motion.polyline.vertices_m",
                        format!("{:?}", p.vertices_m),
                        "needs at least two vertices",
                    ),
                    PathError::NonFinite(i) => {
                        let v = &p.vertices_m[i];
                        let j = v.iter().position(|x| !x.is_finite()).unwrap_or(0);
                        InputError::new(
                            source,
                            format!("motion.polyline.vertices_m[{}][{}]", i + 1, j + 1),
                            v[j],
                            "must be finite",
                        )
                    }
                    PathError::Time {
                        field,
                        value,
                        reason,
                    } => InputError::new(
                        source,
                        match field {
                            "edge_time" => "motion.polyline.edge_time_s",
                            _ => "motion.polyline.dwell_s",
                        },
                        value,
                        reason,
                    ),
                })?;
            Arc::new(polyline)
        }
    })
}

/// `[motion.waypoints]`: a clamped spline in time through the points (smooth, `times_s`), one
/// chord-length spline from rest to rest (smooth, `speed_mps`), or a stop at every point (not
/// smooth: each edge from rest to rest, in its time or at the speed).
pub(super) fn waypoints(
    w: &WaypointsSpec,
    task: usize,
    source: &str,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let field = |f: &str| format!("motion.waypoints.{f}");
    let points = (w.points_m.iter().enumerate())
        .map(|(i, p)| {
            task_point(
                &format!("{}[{}]", field("points_m"), i + 1),
                p,
                task,
                source,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    if points.len() < 2 {
        return Err(InputError::new(
            source,
            field("points_m"),
            format!("{} points", points.len()),
            "needs at least two points",
        ));
    }
    match (&w.times_s, w.speed_mps) {
        (Some(times), None) => {
            if times.len() != points.len() {
                return Err(InputError::new(
                    source,
                    field("times_s"),
                    list(times),
                    format!("has {} entries, points_m has {}", times.len(), points.len()),
                ));
            }
            finite(source, &field("times_s"), times)?;
            if times[0] != 0.0 {
                return Err(InputError::new(
                    source,
                    format!("{}[1]", field("times_s")),
                    times[0],
                    "must be 0: the path starts at t = 0",
                ));
            }
            if let Some(i) = (1..times.len()).find(|&i| times[i] <= times[i - 1]) {
                return Err(InputError::new(
                    source,
                    format!("{}[{}]", field("times_s"), i + 1),
                    times[i],
                    format!("must be after the time before it, {}", times[i - 1]),
                ));
            }
            if w.smooth {
                let spline = TimedSpline::new("waypoints", times.clone(), points)
                    .map_err(|e| InputError::new(source, field("points_m"), "", e.to_string()))?;
                Ok(Arc::new(spline))
            } else {
                let edges = (0..points.len() - 1)
                    .map(|i| {
                        (
                            vec![points[i], points[i + 1]],
                            times[i + 1] - times[i],
                            true,
                        )
                    })
                    .collect();
                let path = Strokes::from_pieces("waypoints", edges, false)
                    .map_err(|e| InputError::new(source, field("points_m"), "", e.to_string()))?;
                Ok(Arc::new(path))
            }
        }
        (None, Some(speed)) => {
            if !(speed > 0.0 && speed.is_finite()) {
                return Err(InputError::new(
                    source,
                    field("speed_mps"),
                    speed,
                    positive_reason(speed),
                ));
            }
            let corner = if w.smooth { 360.0 } else { 0.0 };
            let path = Strokes::with_corners("waypoints", &[points], speed, false, corner, quantum)
                .map_err(|e| InputError::new(source, field("points_m"), "", e.to_string()))?;
            Ok(Arc::new(path))
        }
        _ => Err(InputError::about(
            source,
            "motion.waypoints",
            "give either times_s (one per point) or speed_mps, not both",
        )),
    }
}

/// `[motion.csv]`: the file's columns of time and task coordinates, a clamped spline through
/// them. Refused: a missing column, a value that is not a number, a first time other than 0,
/// times that do not increase, fewer than two rows.
pub(super) fn csv_path(
    c: &CsvPathSpec,
    task: usize,
    source: &str,
    files: &Files,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let (text, shown) = files.read(&c.file).map_err(|why| {
        InputError::new(
            source,
            "motion.csv.file",
            format!("{:?}", c.file),
            format!("cannot read the path: {why}"),
        )
    })?;
    let names = ["x", "y", "z"];
    let default: Vec<String> = std::iter::once("t".to_string())
        .chain(names[..task].iter().map(|s| s.to_string()))
        .collect();
    let columns = c.columns.clone().unwrap_or(default);
    if columns.len() != task + 1 {
        return Err(InputError::new(
            source,
            "motion.csv.columns",
            format!("{columns:?}"),
            format!("must name the time and the task's {task} coordinates"),
        ));
    }
    let bad = |row: usize, what: String| InputError::new(&shown, format!("row {row}"), "", what);
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = (reader.headers())
        .map_err(|e| bad(1, format!("not a CSV header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    let index = (columns.iter())
        .map(|name| {
            header.iter().position(|h| h == name).ok_or_else(|| {
                InputError::new(
                    &shown,
                    "header",
                    header.join(","),
                    format!("has no column {name:?} (motion.csv.columns asks for {columns:?})"),
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (mut times, mut points) = (Vec::new(), Vec::new());
    for (r, record) in reader.records().enumerate() {
        let row = r + 2; // the header is row 1
        let record = record.map_err(|e| bad(row, format!("unreadable: {e}")))?;
        let mut values = [0.0; 4];
        for (k, &i) in index.iter().enumerate() {
            let cell = record.get(i).unwrap_or("");
            let v: f64 = cell
                .parse()
                .map_err(|_| bad(row, format!("{} = {cell:?} is not a number", columns[k])))?;
            if !v.is_finite() {
                return Err(bad(row, format!("{} = {cell} is not finite", columns[k])));
            }
            values[k] = v;
        }
        if times.is_empty() && values[0] != 0.0 {
            return Err(bad(
                row,
                format!("t = {} must be 0: the path starts at t = 0", values[0]),
            ));
        }
        if let Some(&last) = times.last()
            && values[0] <= last
        {
            return Err(bad(
                row,
                format!("t = {} is not after the row before it ({last})", values[0]),
            ));
        }
        times.push(values[0]);
        points.push(Vector3::from_fn(
            |i, _| if i < task { values[i + 1] } else { 0.0 },
        ));
    }
    if times.len() < 2 {
        return Err(InputError::new(
            &shown,
            "rows",
            times.len(),
            "a path needs at least two rows after the header",
        ));
    }
    let spline = TimedSpline::new("csv", times, points)
        .map_err(|e| InputError::new(&shown, "rows", "", e.to_string()))?;
    Ok(Arc::new(spline))
}

/// `[motion.text]`: the text's strokes in its font, joined by travel moves, at the speed.
pub(super) fn text_path(
    t: &TextSpec,
    task: usize,
    source: &str,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let field = |f: &str| format!("motion.text.{f}");
    let origin = task_point(&field("origin_m"), &t.origin_m, task, source)?;
    for (f, v) in [("height_m", t.height_m), ("speed_mps", t.speed_mps)] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(InputError::new(source, field(f), v, positive_reason(v)));
        }
    }
    if !(t.slant_deg.is_finite() && t.slant_deg.abs() < 60.0) {
        return Err(InputError::new(
            source,
            field("slant_deg"),
            t.slant_deg,
            "must be between -60 and 60 deg",
        ));
    }
    let refuse = |why: String| InputError::new(source, field("text"), format!("{:?}", t.text), why);
    let strokes = crate::text::strokes(t.font, &t.text, t.height_m, origin, t.slant_deg)
        .map_err(|e| refuse(e.to_string()))?;
    let (corner, pen) = (Strokes::CORNER_DEG, true);
    let path = Strokes::with_corners("text", &strokes, t.speed_mps, pen, corner, quantum)
        .map_err(|e| refuse(e.to_string()))?;
    Ok(Arc::new(path))
}

/// `[motion.svg]`: the drawing's subpaths as strokes in the box, joined by travel moves.
pub(super) fn svg_path(
    s: &SvgSpec,
    source: &str,
    files: &Files,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let field = |f: &str| format!("motion.svg.{f}");
    finite(source, &field("box_m"), &s.box_m)?;
    let [x0, y0, x1, y1] = s.box_m;
    if !(x1 > x0 && y1 > y0) {
        return Err(InputError::new(
            source,
            field("box_m"),
            list(&s.box_m),
            "must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0",
        ));
    }
    finite(source, &field("third_m"), &[s.third_m])?;
    if !(s.speed_mps > 0.0 && s.speed_mps.is_finite()) {
        return Err(InputError::new(
            source,
            field("speed_mps"),
            s.speed_mps,
            positive_reason(s.speed_mps),
        ));
    }
    let (text, shown) = files.read(&s.file).map_err(|why| {
        InputError::new(
            source,
            field("file"),
            format!("{:?}", s.file),
            format!("cannot read the drawing: {why}"),
        )
    })?;
    let sub = crate::svg::subpaths(&text, s.element_id.as_deref())
        .map_err(|why| InputError::about(&shown, "", why))?;
    let strokes = crate::svg::into_box(&sub, s.box_m, s.third_m);
    let path = Strokes::with_corners(
        "svg",
        &strokes,
        s.speed_mps,
        true,
        Strokes::CORNER_DEG,
        quantum,
    )
    .map_err(|e| InputError::about(&shown, "", e.to_string()))?;
    Ok(Arc::new(path))
}
