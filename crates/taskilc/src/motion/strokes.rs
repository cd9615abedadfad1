//! Paths drawn as strokes: waypoints passed smoothly or one by one, drawings and written text.
//!
//! A [`Strokes`] motion is a sequence of pieces, each traversed from rest to rest: its points are
//! joined by a C² cubic spline in chord length u ([`CubicSpline`], natural ends), and the motion
//! runs along it as `u = L σ((t - t_0) / T)` with the minimum-jerk timing σ of eq. 20, so that
//! position, velocity and acceleration are continuous everywhere (zero velocity where one piece
//! ends and the next begins). A stroke is cut into pieces at its corners sharper than
//! [`Strokes::CORNER_DEG`], where a pen stops; each piece takes `T = L / speed` (its average
//! speed is `speed`, its peak 1.875 times that) and at least [`Strokes::MIN_PIECE_S`]. Every piece
//! is marked pen down (a stroke) or up (a travel move between strokes).

use crate::motion::spline::{CubicSpline, Ends};
use crate::motion::trajectory::{DesiredMotion, Timing};
use nalgebra::Vector3;

/// One piece: a spline in chord length from rest to rest.
#[derive(Clone, Debug, PartialEq)]
struct Piece {
    spline: CubicSpline,
    length: f64,
    start: f64,
    duration: f64,
    pen_down: bool,
}

/// Why strokes cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StrokesError {
    /// No stroke with two distinct points.
    #[error("has nothing to draw: no stroke of two distinct points")]
    Empty,
    /// A point that is not finite.
    #[error("point {point} of stroke {stroke} is not finite")]
    NotFinite {
        /// The stroke (from 1).
        stroke: usize,
        /// The point (from 1).
        point: usize,
    },
    /// A speed that is not positive.
    #[error("speed {0} m/s must be positive")]
    Speed(f64),
    /// A piece's time that is not positive.
    #[error("piece {piece} takes {value} s: must be positive")]
    Duration {
        /// The piece (from 1).
        piece: usize,
        /// Its time (s).
        value: f64,
    },
}

/// A sampled path x_d(t): a clamped C² spline through points at times from 0 to T (zero velocity
/// at both ends, so the hold after T continues it smoothly), held after T.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedSpline {
    kind: &'static str,
    spline: CubicSpline,
}

impl TimedSpline {
    /// The spline through `points` at `times` (from 0, strictly increasing); `kind` names the
    /// path in refusals.
    pub fn new(
        kind: &'static str,
        times: Vec<f64>,
        points: Vec<Vector3<f64>>,
    ) -> Result<Self, crate::motion::spline::SplineError> {
        Ok(Self {
            kind,
            spline: CubicSpline::new(times, points, Ends::Clamped)?,
        })
    }
}

impl DesiredMotion for TimedSpline {
    fn desired(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (x, v, _) = self.spline.eval(t);
        let end = self.duration();
        (
            x,
            if t >= end || t <= 0.0 {
                Vector3::zeros()
            } else {
                v
            },
        )
    }
    fn duration(&self) -> f64 {
        *self.spline.knots().last().expect("two knots at least")
    }
    fn acceleration(&self, t: f64) -> Vector3<f64> {
        if t >= self.duration() || t <= 0.0 {
            Vector3::zeros()
        } else {
            self.spline.eval(t).2
        }
    }
    fn kind(&self) -> &'static str {
        self.kind
    }
}

/// A path of strokes and travel moves, each piece from rest to rest (see the module).
#[derive(Clone, Debug, PartialEq)]
pub struct Strokes {
    kind: &'static str,
    pieces: Vec<Piece>,
    end: f64,
    pen: bool,
}

impl Strokes {
    /// A stroke turns sharper than this at a point (deg): the pen stops there.
    pub const CORNER_DEG: f64 = 30.0;
    /// The shortest time a piece takes (s).
    pub const MIN_PIECE_S: f64 = 0.1;

    /// The motion through `strokes` (each a list of points, pen down), joined by travel moves
    /// (pen up) from the end of one to the start of the next, at `speed` (m/s on average over
    /// each piece). `kind` names the path in refusals, as the experiment file's table
    /// (`"waypoints"`, `"svg"`, `"text"`); `pen`: the motion has pen lifts to report.
    pub fn new(
        kind: &'static str,
        strokes: &[Vec<Vector3<f64>>],
        speed: f64,
        pen: bool,
    ) -> Result<Self, StrokesError> {
        Self::with_corners(kind, strokes, speed, pen, Self::CORNER_DEG, 0.0)
    }

    /// [`new`](Self::new) with the corner angle `corner_deg` (deg): 0 stops at every point (the
    /// waypoints of eq. 22), 180 or more never within a stroke; each piece's time rounded up to
    /// a whole number of `quantum` s (a simulation's dt, so that the motion ends on its grid;
    /// 0: not rounded).
    pub fn with_corners(
        kind: &'static str,
        strokes: &[Vec<Vector3<f64>>],
        speed: f64,
        pen: bool,
        corner_deg: f64,
        quantum: f64,
    ) -> Result<Self, StrokesError> {
        if !(speed > 0.0 && speed.is_finite()) {
            return Err(StrokesError::Speed(speed));
        }
        for (s, stroke) in strokes.iter().enumerate() {
            if let Some(p) = stroke.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
                return Err(StrokesError::NotFinite {
                    stroke: s + 1,
                    point: p + 1,
                });
            }
        }
        // 0 deg or less: every point is a stop
        let cos_corner = if corner_deg <= 0.0 {
            f64::INFINITY
        } else if corner_deg >= 180.0 {
            f64::NEG_INFINITY // 180 deg or more: never
        } else {
            corner_deg.to_radians().cos()
        };
        let mut runs: Vec<(Vec<Vector3<f64>>, bool)> = Vec::new();
        for stroke in strokes {
            let mut pts: Vec<Vector3<f64>> = Vec::with_capacity(stroke.len());
            for p in stroke {
                if pts
                    .last()
                    .is_none_or(|q: &Vector3<f64>| (p - q).norm() > 1e-12)
                {
                    pts.push(*p);
                }
            }
            if pts.len() < 2 {
                continue;
            }
            // travel from where the last piece ended
            if let Some(last) = runs.last().and_then(|(r, _)| r.last().copied())
                && (pts[0] - last).norm() > 1e-12
            {
                runs.push((vec![last, pts[0]], false));
            }
            // cut at corners
            let mut piece = vec![pts[0]];
            for i in 1..pts.len() {
                piece.push(pts[i]);
                if i + 1 < pts.len() {
                    let (a, b) = (
                        (pts[i] - pts[i - 1]).normalize(),
                        (pts[i + 1] - pts[i]).normalize(),
                    );
                    if a.dot(&b) < cos_corner {
                        runs.push((std::mem::take(&mut piece), true));
                        piece.push(pts[i]);
                    }
                }
            }
            runs.push((piece, true));
        }
        if runs.is_empty() {
            return Err(StrokesError::Empty);
        }
        let runs = runs
            .into_iter()
            .map(|(pts, pen_down)| {
                let length: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
                let mut time = (length / speed).max(Self::MIN_PIECE_S);
                if quantum > 0.0 {
                    time = (time / quantum).ceil() * quantum;
                }
                (pts, time, pen_down)
            })
            .collect();
        Self::from_pieces(kind, runs, pen)
    }

    /// Pieces as given: (points, duration in s, pen down), each from rest to rest along its
    /// chord-length spline; consecutive pieces must meet (the next starts where one ends).
    pub fn from_pieces(
        kind: &'static str,
        runs: Vec<(Vec<Vector3<f64>>, f64, bool)>,
        pen: bool,
    ) -> Result<Self, StrokesError> {
        if runs.is_empty() {
            return Err(StrokesError::Empty);
        }
        let mut pieces = Vec::with_capacity(runs.len());
        let mut start = 0.0;
        for (s, (pts, duration, pen_down)) in runs.into_iter().enumerate() {
            if !(duration > 0.0 && duration.is_finite()) {
                return Err(StrokesError::Duration {
                    piece: s + 1,
                    value: duration,
                });
            }
            if pts.len() < 2 {
                return Err(StrokesError::Empty);
            }
            let mut u = Vec::with_capacity(pts.len());
            let mut length = 0.0;
            for i in 0..pts.len() {
                if i > 0 {
                    length += (pts[i] - pts[i - 1]).norm();
                }
                u.push(length);
            }
            let spline =
                CubicSpline::new(u, pts, Ends::Natural).map_err(|_| StrokesError::NotFinite {
                    stroke: s + 1,
                    point: 1,
                })?;
            pieces.push(Piece {
                spline,
                length,
                start,
                duration,
                pen_down,
            });
            start += duration;
        }
        Ok(Self {
            kind,
            pieces,
            end: start,
            pen,
        })
    }

    /// The number of pieces (strokes cut at corners, and travel moves).
    pub fn pieces(&self) -> usize {
        self.pieces.len()
    }

    /// The piece at time t (the first before the start, the last after the end).
    fn piece(&self, t: f64) -> &Piece {
        let i = self.pieces.partition_point(|p| p.start <= t);
        &self.pieces[i.saturating_sub(1)]
    }

    /// Position, velocity and acceleration at t.
    fn state(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let p = self.piece(t);
        let s = ((t - p.start) / p.duration).clamp(0.0, 1.0);
        let (sigma, ds) = Timing::MinJerk.eval(s);
        let (x, dx, ddx) = p.spline.eval(p.length * sigma);
        let (rate, accel) = (
            p.length * ds / p.duration,
            p.length * Timing::MinJerk.second(s),
        );
        let t2 = p.duration * p.duration;
        (x, dx * rate, ddx * (rate * rate) + dx * (accel / t2))
    }
}

impl DesiredMotion for Strokes {
    fn desired(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (x, v, _) = self.state(t);
        (x, v)
    }
    fn duration(&self) -> f64 {
        self.end
    }
    fn acceleration(&self, t: f64) -> Vector3<f64> {
        self.state(t).2
    }
    fn kind(&self) -> &'static str {
        self.kind
    }
    fn pen_down(&self, t: f64) -> Option<bool> {
        self.pen.then(|| self.piece(t).pen_down)
    }
    fn travel_moves(&self) -> Vec<(f64, f64)> {
        if !self.pen {
            return Vec::new();
        }
        (self.pieces.iter())
            .filter(|p| !p.pen_down)
            .map(|p| (p.start, p.duration))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector3<f64> {
        Vector3::new(x, y, 0.0)
    }

    #[test]
    fn strokes_run_from_rest_to_rest_through_every_point_with_continuous_velocity() {
        // an L (a corner), then a gentle arc, a separate stroke
        let l = vec![v(0.0, 0.04), v(0.0, 0.0), v(0.02, 0.0)];
        let arc: Vec<_> = (0..=8)
            .map(|i| {
                let a = i as f64 * 0.2;
                v(0.05 + 0.01 * a.cos(), 0.01 * a.sin())
            })
            .collect();
        let m = Strokes::new("text", &[l.clone(), arc.clone()], 0.05, true).unwrap();
        // pieces: the L's two legs, a travel move, the arc (no corner sharper than 30 deg)
        assert_eq!(m.pieces(), 4);
        let (x0, v0) = m.desired(0.0);
        assert_eq!(x0, l[0]);
        assert_eq!(v0.norm(), 0.0);
        assert_eq!(m.desired(m.duration()).0, *arc.last().unwrap());
        // the corner is reached exactly and at rest
        let corner = m.pieces[0].start + m.pieces[0].duration;
        let (xc, vc) = m.desired(corner);
        assert!((xc - l[1]).norm() < 1e-15 && vc.norm() < 1e-15);
        // velocity continuous everywhere, and the derivative of position
        let h = 1e-7;
        let mut t = 0.0;
        while t < m.duration() {
            let fd = (m.desired(t + h).0 - m.desired(t - h).0) / (2.0 * h);
            assert!((fd - m.desired(t).1).norm() < 1e-6, "t = {t}");
            let jump = (m.desired(t + 1e-9).1 - m.desired(t - 1e-9).1).norm();
            assert!(jump < 1e-6, "velocity jumps by {jump} at {t}");
            let fda = (m.desired(t + h).1 - m.desired(t - h).1) / (2.0 * h);
            assert!(
                (fda - m.acceleration(t)).norm() < 1e-4 * (1.0 + fda.norm()),
                "t = {t}"
            );
            t += 0.0037;
        }
        // pen up only on the travel move
        let travel = &m.pieces[2];
        assert!(!travel.pen_down);
        assert_eq!(
            m.pen_down(travel.start + 0.5 * travel.duration),
            Some(false)
        );
        assert_eq!(m.pen_down(0.01), Some(true));
        // each piece at the speed asked on average
        for p in &m.pieces {
            assert!((p.duration - (p.length / 0.05).max(Strokes::MIN_PIECE_S)).abs() < 1e-15);
        }
    }

    #[test]
    fn bad_strokes_are_refused() {
        assert_eq!(
            Strokes::new("svg", &[vec![v(0.0, 0.0)]], 0.1, true),
            Err(StrokesError::Empty)
        );
        assert_eq!(
            Strokes::new("svg", &[vec![v(0.0, 0.0), v(f64::NAN, 0.0)]], 0.1, true),
            Err(StrokesError::NotFinite {
                stroke: 1,
                point: 2
            })
        );
        assert_eq!(
            Strokes::new("svg", &[vec![v(0.0, 0.0), v(1.0, 0.0)]], 0.0, true),
            Err(StrokesError::Speed(0.0))
        );
    }
}
