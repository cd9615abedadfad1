//! Cubic splines through task points: C² (position, velocity and acceleration continuous at
//! every knot), with either zero end velocities (clamped) or zero end accelerations (natural).
//! The desired motions built from waypoints, sampled paths, drawings and text are made of them.

use nalgebra::Vector3;

/// How a spline ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ends {
    /// Zero first derivative at both ends (a motion that starts and stops at rest).
    Clamped,
    /// Zero second derivative at both ends.
    Natural,
}

/// Why a spline cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// Fewer than two knots.
    #[error("needs at least two points, got {0}")]
    TooFew(usize),
    /// The knots do not increase strictly.
    #[error("knot {index} ({value}) is not after the one before it")]
    NotIncreasing {
        /// Its position (from 1).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A knot or a point is not finite.
    #[error("point {0} is not finite")]
    NotFinite(usize),
}

/// A C² cubic spline s(u) through points `p_i` at knots `u_i` (strictly increasing), as
/// values and second derivatives at the knots (the classic tridiagonal form).
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    u: Vec<f64>,
    p: Vec<Vector3<f64>>,
    /// s''(u_i).
    m: Vec<Vector3<f64>>,
}

impl CubicSpline {
    /// The spline through `p` at `u` with the given ends.
    pub fn new(u: Vec<f64>, p: Vec<Vector3<f64>>, ends: Ends) -> Result<Self, SplineError> {
        let n = u.len();
        if n < 2 || p.len() != n {
            return Err(SplineError::TooFew(n.min(p.len())));
        }
        for i in 0..n {
            if !u[i].is_finite() || !p[i].iter().all(|c| c.is_finite()) {
                return Err(SplineError::NotFinite(i + 1));
            }
            if i > 0 && u[i] <= u[i - 1] {
                return Err(SplineError::NotIncreasing {
                    index: i + 1,
                    value: u[i],
                });
            }
        }
        let du: Vec<f64> = (0..n - 1).map(|i| u[i + 1] - u[i]).collect();
        let slope = |i: usize| (p[i + 1] - p[i]) / du[i];
        // tridiagonal system a_i m_{i-1} + b_i m_i + c_i m_{i+1} = r_i
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut r = vec![Vector3::zeros(); n];
        for i in 1..n - 1 {
            a[i] = du[i - 1];
            b[i] = 2.0 * (du[i - 1] + du[i]);
            c[i] = du[i];
            r[i] = (slope(i) - slope(i - 1)) * 6.0;
        }
        match ends {
            Ends::Natural => {
                b[0] = 1.0;
                b[n - 1] = 1.0;
            }
            Ends::Clamped => {
                // s'(u_0) = 0 and s'(u_n) = 0
                b[0] = 2.0 * du[0];
                c[0] = du[0];
                r[0] = slope(0) * 6.0;
                a[n - 1] = du[n - 2];
                b[n - 1] = 2.0 * du[n - 2];
                r[n - 1] = -slope(n - 2) * 6.0;
            }
        }
        // Thomas algorithm (diagonally dominant: stable without pivoting)
        for i in 1..n {
            let w = a[i] / b[i - 1];
            b[i] -= w * c[i - 1];
            let prev = r[i - 1];
            r[i] -= prev * w;
        }
        let mut m = vec![Vector3::zeros(); n];
        m[n - 1] = r[n - 1] / b[n - 1];
        for i in (0..n - 1).rev() {
            m[i] = (r[i] - m[i + 1] * c[i]) / b[i];
        }
        Ok(Self { u, p, m })
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.u
    }

    /// The points at the knots.
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.p
    }

    /// The segment holding u (the first for u below the knots, the last above).
    fn segment(&self, u: f64) -> usize {
        let n = self.u.len();
        match self.u.binary_search_by(|k| k.total_cmp(&u)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i.clamp(1, n - 1) - 1,
        }
    }

    /// s(u), s'(u) and s''(u), u clamped to the knots' range.
    pub fn eval(&self, u: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let u = u.clamp(self.u[0], self.u[self.u.len() - 1]);
        let i = self.segment(u);
        let du = self.u[i + 1] - self.u[i];
        let (a, b) = (self.u[i + 1] - u, u - self.u[i]);
        let (m0, m1, p0, p1) = (self.m[i], self.m[i + 1], self.p[i], self.p[i + 1]);
        // at a knot (b = 0) the value is p0 exactly
        let value = p0 * (a / du)
            + p1 * (b / du)
            + (m0 * (a * a * a / du - du * a) + m1 * (b * b * b / du - du * b)) / 6.0;
        let first =
            (p1 - p0) / du + (m1 * (3.0 * b * b / du - du) - m0 * (3.0 * a * a / du - du)) / 6.0;
        let second = (m0 * a + m1 * b) / du;
        (value, first, second)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wobbly() -> (Vec<f64>, Vec<Vector3<f64>>) {
        let u = vec![0.0, 0.3, 0.7, 1.6, 2.0, 3.1];
        let p = u
            .iter()
            .map(|&t: &f64| Vector3::new(t.sin(), (2.0 * t).cos(), 0.1 * t * t))
            .collect();
        (u, p)
    }

    #[test]
    fn a_spline_passes_its_points_and_is_c2_at_every_knot() {
        let (u, p) = wobbly();
        for ends in [Ends::Clamped, Ends::Natural] {
            let s = CubicSpline::new(u.clone(), p.clone(), ends).unwrap();
            for i in 0..u.len() {
                assert_eq!(s.eval(u[i]).0, p[i], "{ends:?} knot {i}");
            }
            // continuity of value, first and second derivative across each inner knot
            let e = 1e-9;
            for &k in &u[1..u.len() - 1] {
                let (l, r) = (s.eval(k - e), s.eval(k + e));
                assert!((l.0 - r.0).norm() < 1e-8, "{ends:?} value at {k}");
                assert!((l.1 - r.1).norm() < 1e-7, "{ends:?} slope at {k}");
                assert!((l.2 - r.2).norm() < 1e-6, "{ends:?} curvature at {k}");
            }
            let (n, last) = (u.len(), u[u.len() - 1]);
            match ends {
                Ends::Clamped => {
                    assert!(s.eval(u[0]).1.norm() < 1e-12 && s.eval(last).1.norm() < 1e-12);
                }
                Ends::Natural => {
                    assert!(s.eval(u[0]).2.norm() < 1e-12 && s.eval(u[n - 1]).2.norm() < 1e-12);
                }
            }
            // the derivatives are those of the value
            for i in 0..60 {
                let t = 0.05 * i as f64 + 0.013;
                let h = 1e-6;
                let fd = (s.eval(t + h).0 - s.eval(t - h).0) / (2.0 * h);
                let fd2 = (s.eval(t + h).1 - s.eval(t - h).1) / (2.0 * h);
                assert!((fd - s.eval(t).1).norm() < 1e-7, "{ends:?} at {t}");
                assert!((fd2 - s.eval(t).2).norm() < 1e-5, "{ends:?} at {t}");
            }
        }
    }

    #[test]
    fn a_cubic_is_reproduced_exactly_by_a_natural_spline_of_its_samples_only_if_linear() {
        // straight lines are splines of themselves
        let u = vec![0.0, 1.0, 2.5, 4.0];
        let p: Vec<Vector3<f64>> = u
            .iter()
            .map(|&t| Vector3::new(2.0 * t + 1.0, -t, 0.0))
            .collect();
        let s = CubicSpline::new(u, p, Ends::Natural).unwrap();
        for i in 0..40 {
            let t = 0.1 * i as f64;
            let want = Vector3::new(2.0 * t + 1.0, -t, 0.0);
            assert!((s.eval(t).0 - want).norm() < 1e-14);
            assert!((s.eval(t).1 - Vector3::new(2.0, -1.0, 0.0)).norm() < 1e-13);
        }
    }

    #[test]
    fn bad_knots_are_refused() {
        let p = vec![Vector3::zeros(); 3];
        assert_eq!(
            CubicSpline::new(vec![0.0, 1.0], p.clone(), Ends::Natural),
            Err(SplineError::TooFew(2))
        );
        assert_eq!(
            CubicSpline::new(vec![0.0, 1.0, 1.0], p.clone(), Ends::Natural),
            Err(SplineError::NotIncreasing {
                index: 3,
                value: 1.0
            })
        );
        assert_eq!(
            CubicSpline::new(vec![0.0, f64::NAN, 2.0], p, Ends::Natural),
            Err(SplineError::NotFinite(2))
        );
    }
}
