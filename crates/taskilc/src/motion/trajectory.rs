//! Desired task-space motions x_d(t) with analytic velocity: timing laws (eqs. 20, 29), paths
//! (eq. 19) and the hold of x_d(T) after the motion ends.

use nalgebra::{Vector2, Vector3};
use std::f64::consts::TAU;

/// A desired endpoint motion: position and velocity at any time (m, m/s).
pub trait DesiredMotion: Send + Sync + std::fmt::Debug {
    /// x_d(t) and x_d-dot(t). For `t >= duration()` the motion holds still at x_d(T).
    fn desired(&self, t: f64) -> (Vector3<f64>, Vector3<f64>);
    /// Length T of the moving part (s).
    fn duration(&self) -> f64;
    /// x_d-ddot(t) (m/s²). The default differentiates the velocity numerically (central
    /// differences); the built-in motions override it with the analytic value.
    fn acceleration(&self, t: f64) -> Vector3<f64> {
        let h = 1e-6 * self.duration().max(1e-3);
        (self.desired(t + h).1 - self.desired(t - h).1) / (2.0 * h)
    }
    /// What kind of path this is, as the experiment file's `[motion.<kind>]` table names it
    /// (`"lissajous"`, `"polyline"`, `"circle"`); `"path"` for other motions. Names the path in
    /// refusals.
    fn kind(&self) -> &'static str {
        "path"
    }
    /// A parameter of the path out of its range: (its name in the `[motion.<kind>]` table, its
    /// value, what it must be); `None` by default.
    fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        None
    }
    /// Whether the pen is down at t, for motions with travel moves between strokes (text,
    /// drawings); `None` (the default) for motions that never lift it.
    fn pen_down(&self, _t: f64) -> Option<bool> {
        None
    }
    /// Points the motion must pass through exactly (a polyline's vertices), checked against the
    /// arm's reach one by one; empty by default.
    fn vertices(&self) -> &[Vector3<f64>] {
        &[]
    }
    /// The travel moves between strokes, as (start, duration) in s, in order; empty for motions
    /// that never lift the pen (the default).
    fn travel_moves(&self) -> Vec<(f64, f64)> {
        Vec::new()
    }
    /// The pen's lift height on travel moves (m), for a motion lifted by
    /// [`PenLift`](crate::motion::pen::PenLift); `None` by default.
    fn lift(&self) -> Option<f64> {
        None
    }
}

/// How the path parameter σ ∈ [0, 1] advances with normalised time s = t/T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Timing {
    /// Minimum jerk, σ = 10 s³ - 15 s⁴ + 6 s⁵ (eq. 20, divided by 2π): zero velocity and
    /// acceleration at both ends.
    MinJerk,
    /// Cubic, σ = 3 s² - 2 s³ (eq. 29, divided by 2π): zero velocity at both ends.
    Cubic,
}

impl Timing {
    /// d²σ/ds², zero outside (0, 1).
    #[inline]
    pub fn second(self, s: f64) -> f64 {
        if s <= 0.0 || s >= 1.0 {
            return 0.0;
        }
        match self {
            Timing::MinJerk => s * (60.0 - 180.0 * s + 120.0 * s * s),
            Timing::Cubic => 6.0 - 12.0 * s,
        }
    }

    /// σ(s) and dσ/ds, with s clamped to [0, 1].
    #[inline]
    pub fn eval(self, s: f64) -> (f64, f64) {
        if s <= 0.0 {
            return (0.0, 0.0);
        }
        if s >= 1.0 {
            return (1.0, 0.0);
        }
        let s2 = s * s;
        match self {
            Timing::MinJerk => (
                s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
                s2 * (30.0 - 60.0 * s + 30.0 * s2),
            ),
            Timing::Cubic => (s2 * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s)),
        }
    }
}

/// A geometric path in the task plane, parametrised by σ ∈ [0, 1].
pub trait Path: Send + Sync + std::fmt::Debug {
    /// Point at σ and its derivative d/dσ (m).
    fn point(&self, sigma: f64) -> (Vector3<f64>, Vector3<f64>);
    /// Second derivative d²/dσ² (m); numerical by default.
    fn second(&self, sigma: f64) -> Vector3<f64> {
        let h = 1e-6;
        (self.point(sigma + h).1 - self.point(sigma - h).1) / (2.0 * h)
    }
    /// The path's kind, as [`DesiredMotion::kind`] reports it.
    fn kind(&self) -> &'static str {
        "path"
    }
    /// A parameter out of its range, as (its name in the `[motion.<kind>]` table, its value,
    /// what it must be); `None` when the path is well-formed.
    fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        None
    }
}

/// The Lissajous figure of eq. 19 with w = 2π σ:
/// `x = c_x + a_x cos(n_x w)`, `y = c_y + a_y sin(n_y w)`, in the plane of the first two task
/// coordinates (a third one, if the task has it, stays at c's).
/// The paper's: c = (0, 0.40) m, a = (0.075, 0.10) m, n = (1, 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lissajous {
    /// Centre (m; the third component is used by 3-coordinate tasks only).
    pub center: Vector3<f64>,
    /// Amplitudes (m).
    pub amplitude: Vector2<f64>,
    /// Harmonic numbers of x and y.
    pub harmonics: Vector2<f64>,
}

impl Path for Lissajous {
    fn kind(&self) -> &'static str {
        "lissajous"
    }
    #[inline]
    fn point(&self, sigma: f64) -> (Vector3<f64>, Vector3<f64>) {
        let w = TAU * sigma;
        let (sx, cx) = (self.harmonics.x * w).sin_cos();
        let (sy, cy) = (self.harmonics.y * w).sin_cos();
        (
            Vector3::new(
                self.center.x + self.amplitude.x * cx,
                self.center.y + self.amplitude.y * sy,
                self.center.z,
            ),
            Vector3::new(
                -self.amplitude.x * self.harmonics.x * TAU * sx,
                self.amplitude.y * self.harmonics.y * TAU * cy,
                0.0,
            ),
        )
    }
    fn second(&self, sigma: f64) -> Vector3<f64> {
        let w = TAU * sigma;
        let (nx, ny) = (self.harmonics.x * TAU, self.harmonics.y * TAU);
        Vector3::new(
            -self.amplitude.x * nx * nx * (self.harmonics.x * w).cos(),
            -self.amplitude.y * ny * ny * (self.harmonics.y * w).sin(),
            0.0,
        )
    }
}

/// The circle of eq. 28 with w = 2π σ: `x = c_x + r sin w`, `y = c_y - r cos w`, starting at the
/// bottom point and running counter-clockwise, in the plane of the first two task coordinates
/// (a third one stays at c's). The paper's: c = (0, 0.23) m, r = 0.05 m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre (m; the third component is used by 3-coordinate tasks only).
    pub center: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

impl Path for Circle {
    fn kind(&self) -> &'static str {
        "circle"
    }
    fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        let r = self.radius;
        (!(r > 0.0 && r.is_finite())).then_some(("radius_m", r, "must be positive"))
    }
    #[inline]
    fn point(&self, sigma: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (s, c) = (TAU * sigma).sin_cos();
        (
            Vector3::new(
                self.center.x + self.radius * s,
                self.center.y - self.radius * c,
                self.center.z,
            ),
            Vector3::new(self.radius * TAU * c, self.radius * TAU * s, 0.0),
        )
    }
    fn second(&self, sigma: f64) -> Vector3<f64> {
        let (s, c) = (TAU * sigma).sin_cos();
        Vector3::new(
            -self.radius * TAU * TAU * s,
            self.radius * TAU * TAU * c,
            0.0,
        )
    }
}

/// A path traversed once in time T with a timing law, then held at its end point.
#[derive(Clone, Debug)]
pub struct TimedPath<P: Path> {
    /// The geometric path.
    pub path: P,
    /// Timing law σ(t/T).
    pub timing: Timing,
    /// Duration T of the motion (s).
    pub duration: f64,
}

impl<P: Path> DesiredMotion for TimedPath<P> {
    fn kind(&self) -> &'static str {
        self.path.kind()
    }
    fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        self.path.invalid()
    }
    #[inline]
    fn desired(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (sigma, dsigma) = self.timing.eval(t / self.duration);
        let (x, dx) = self.path.point(sigma);
        (x, dx * (dsigma / self.duration))
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn acceleration(&self, t: f64) -> Vector3<f64> {
        let s = t / self.duration;
        if s <= 0.0 || s >= 1.0 {
            return Vector3::zeros();
        }
        let (sigma, ds) = self.timing.eval(s);
        let (_, dx) = self.path.point(sigma);
        let t2 = self.duration * self.duration;
        (self.path.second(sigma) * (ds * ds) + dx * self.timing.second(s)) / t2
    }
}

/// Why a piecewise path was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// Fewer than two vertices.
    #[error("a polyline needs at least two vertices, got {0}")]
    TooFewVertices(usize),
    /// A non-finite vertex coordinate.
    #[error("vertex {0} is not finite")]
    NonFinite(usize),
    /// Edge time not positive, or dwell negative.
    #[error("{field} = {value} {reason}")]
    Time {
        /// Which time.
        field: &'static str,
        /// Its value (s).
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
}

/// A piecewise-straight path through vertices, each edge traversed in `edge_time` with a
/// normalised timing law, then a `dwell` at the vertex reached (eq. 22):
///
/// `x_d(t) = x_v(n) + (x_v(n+1) - x_v(n)) σ((t - T_(n)) / T)` for `T_(n) <= t < T_(n) + T`,
/// `x_d(t) = x_v(n+1)` for `T_(n) + T <= t < T_(n+1)`, with `T_(n) = n (T + dwell)`.
///
/// Its [`duration`](DesiredMotion::duration) is `edges × (T + dwell)` = `T_(edges)`, the end of
/// eq. 22's domain; after it the last vertex is held.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    vertices: Vec<Vector3<f64>>,
    edge_time: f64,
    dwell: f64,
    timing: Timing,
}

impl Polyline {
    /// Checks and builds the path: at least two finite vertices, `edge_time > 0`, `dwell >= 0`.
    pub fn new(
        vertices: Vec<Vector3<f64>>,
        edge_time: f64,
        dwell: f64,
        timing: Timing,
    ) -> Result<Self, PathError> {
        if vertices.len() < 2 {
            return Err(PathError::TooFewVertices(vertices.len()));
        }
        if let Some(i) = vertices
            .iter()
            .position(|v| !v.iter().all(|c| c.is_finite()))
        {
            return Err(PathError::NonFinite(i));
        }
        if !(edge_time > 0.0 && edge_time.is_finite()) {
            return Err(PathError::Time {
                field: "edge_time",
                value: edge_time,
                reason: "must be positive",
            });
        }
        if !(dwell >= 0.0 && dwell.is_finite()) {
            return Err(PathError::Time {
                field: "dwell",
                value: dwell,
                reason: "must be zero or positive",
            });
        }
        Ok(Self {
            vertices,
            edge_time,
            dwell,
            timing,
        })
    }

    /// The vertices, in order (m).
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }
    /// Time per edge T (s).
    pub fn edge_time(&self) -> f64 {
        self.edge_time
    }
    /// Rest at each vertex reached (s).
    pub fn dwell(&self) -> f64 {
        self.dwell
    }
}

impl DesiredMotion for Polyline {
    fn kind(&self) -> &'static str {
        "polyline"
    }
    fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }
    fn desired(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let edges = self.vertices.len() - 1;
        if t <= 0.0 {
            return (self.vertices[0], Vector3::zeros());
        }
        let period = self.edge_time + self.dwell;
        let n = (t / period).floor() as usize;
        if n >= edges {
            return (self.vertices[edges], Vector3::zeros());
        }
        let tau = (t - n as f64 * period) / self.edge_time;
        let (a, b) = (self.vertices[n], self.vertices[n + 1]);
        if tau >= 1.0 {
            return (b, Vector3::zeros());
        }
        let (sigma, dsigma) = self.timing.eval(tau);
        (a + (b - a) * sigma, (b - a) * (dsigma / self.edge_time))
    }
    fn duration(&self) -> f64 {
        (self.vertices.len() - 1) as f64 * (self.edge_time + self.dwell)
    }
    fn acceleration(&self, t: f64) -> Vector3<f64> {
        let edges = self.vertices.len() - 1;
        if t <= 0.0 {
            return Vector3::zeros();
        }
        let period = self.edge_time + self.dwell;
        let n = (t / period).floor() as usize;
        if n >= edges {
            return Vector3::zeros();
        }
        let tau = (t - n as f64 * period) / self.edge_time;
        let (a, b) = (self.vertices[n], self.vertices[n + 1]);
        (b - a) * (self.timing.second(tau) / (self.edge_time * self.edge_time))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_acceleration(m: &dyn DesiredMotion) {
        let h = 1e-6;
        for i in 1..200 {
            let t = i as f64 * 0.0123;
            let fd = (m.desired(t + h).1 - m.desired(t - h).1) / (2.0 * h);
            let a = m.acceleration(t);
            assert!(
                (fd - a).norm() < 1e-5 * (1.0 + a.norm()),
                "t = {t}: fd {fd:?} analytic {a:?}"
            );
        }
    }

    fn check_velocity(m: &dyn DesiredMotion) {
        // central differences of x_d against the analytic x_d-dot
        let h = 1e-6;
        for i in 1..200 {
            let t = i as f64 * 0.0123;
            let (xp, _) = m.desired(t + h);
            let (xm, _) = m.desired(t - h);
            let (_, v) = m.desired(t);
            let fd = (xp - xm) / (2.0 * h);
            assert!((fd - v).norm() < 1e-6, "t = {t}: fd {fd:?} analytic {v:?}");
        }
    }

    #[test]
    fn lissajous_velocity_is_the_derivative_of_position() {
        let m = TimedPath {
            path: Lissajous {
                center: Vector3::new(0.0, 0.4, 0.0),
                amplitude: Vector2::new(0.075, 0.1),
                harmonics: Vector2::new(1.0, 2.0),
            },
            timing: Timing::MinJerk,
            duration: 2.0,
        };
        check_velocity(&m);
        check_acceleration(&m);
        let (x0, v0) = m.desired(0.0);
        let (x_t, v_t) = m.desired(2.0);
        assert!((x0 - Vector3::new(0.075, 0.4, 0.0)).norm() < 1e-15);
        assert!((x_t - x0).norm() < 1e-12 && v0.norm() == 0.0 && v_t.norm() == 0.0);
        // held after T
        assert_eq!(m.desired(2.7).0, m.desired(2.0).0);
    }

    #[test]
    fn circle_follows_eqs_28_and_29() {
        let m = TimedPath {
            path: Circle {
                center: Vector3::new(0.0, 0.23, 0.0),
                radius: 0.05,
            },
            timing: Timing::Cubic,
            duration: 2.0,
        };
        check_velocity(&m);
        check_acceleration(&m);
        assert!((m.desired(0.0).0 - Vector3::new(0.0, 0.18, 0.0)).norm() < 1e-15);
        // a quarter of the way round at s with 3 s² - 2 s³ = 1/4
        for i in 0..50 {
            let t = 0.04 * i as f64;
            let r = (m.desired(t).0 - Vector3::new(0.0, 0.23, 0.0)).norm();
            assert!((r - 0.05).abs() < 1e-15);
        }
        assert!((m.desired(1.0).0 - Vector3::new(0.0, 0.28, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn polyline_follows_eq_22() {
        let v = vec![
            Vector3::new(0.10, 0.40, 0.0),
            Vector3::new(0.00, 0.573, 0.0),
            Vector3::new(-0.10, 0.40, 0.0),
            Vector3::new(0.10, 0.40, 0.0),
        ];
        let p = Polyline::new(v.clone(), 2.0, 0.5, Timing::MinJerk).unwrap();
        assert_eq!(p.duration(), 7.5);
        check_velocity(&p);
        check_acceleration(&p);
        // at T_(n) the path is at vertex n, and it dwells there for 0.5 s after each edge
        for n in 0..3 {
            let t0 = n as f64 * 2.5;
            assert!((p.desired(t0).0 - v[n]).norm() < 1e-15);
            assert!((p.desired(t0 + 2.0).0 - v[n + 1]).norm() < 1e-15);
            assert!((p.desired(t0 + 2.25).0 - v[n + 1]).norm() < 1e-15);
            assert_eq!(p.desired(t0 + 2.25).1, Vector3::zeros());
            // halfway along an edge in time is halfway in space (the profile is symmetric)
            let mid = p.desired(t0 + 1.0).0;
            assert!((mid - 0.5 * (v[n] + v[n + 1])).norm() < 1e-15);
        }
        assert_eq!(p.desired(9.0).0, v[3]);
        assert!(Polyline::new(vec![v[0]], 2.0, 0.5, Timing::MinJerk).is_err());
        assert!(Polyline::new(v.clone(), 2.0, -0.5, Timing::MinJerk).is_err());
        assert!(Polyline::new(v, 0.0, 0.5, Timing::MinJerk).is_err());
    }

    #[test]
    fn timing_laws_have_the_right_end_conditions() {
        for timing in [Timing::MinJerk, Timing::Cubic] {
            assert_eq!(timing.eval(0.0), (0.0, 0.0));
            assert_eq!(timing.eval(1.0), (1.0, 0.0));
            let (mid, _) = timing.eval(0.5);
            assert!((mid - 0.5).abs() < 1e-15);
            let h = 1e-7;
            let (a, _) = timing.eval(0.3 + h);
            let (b, _) = timing.eval(0.3 - h);
            assert!(((a - b) / (2.0 * h) - timing.eval(0.3).1).abs() < 1e-7);
        }
        // minimum jerk: zero acceleration at the ends
        let h = 1e-4;
        assert!(Timing::MinJerk.eval(h).1 / h < 1e-2);
    }
}
