//! The pen between strokes: a written motion whose travel moves lift the pen off the paper.
//!
//! On a stroke the pen is held on the paper (eq. 25) and pressed with eq. 26's force; on a travel
//! move it flies, commanded through the task's coordinate normal to the paper: [`PenLift`] adds
//! to x_d along that coordinate the bump
//!
//! ```text
//! z_lift(t) = h · 64 s³ (1 - s)³,   s = (t - t_start) / duration ∈ [0, 1],
//! ```
//!
//! which rises from the paper to the lift height h at mid-travel and comes back down, with zero
//! velocity and acceleration where the travel begins and ends (so x_d stays C² across the
//! phase switches). The phase schedule is the motion's `pen_down`, the same every trial.

use crate::motion::trajectory::DesiredMotion;
use nalgebra::Vector3;
use std::sync::Arc;

/// A motion with strokes and travel moves, its pen lifted by `lift` on every travel move along
/// task coordinate `axis`.
#[derive(Clone, Debug)]
pub struct PenLift {
    inner: Arc<dyn DesiredMotion>,
    axis: usize,
    lift: f64,
    travel: Vec<(f64, f64)>,
}

/// Why a motion cannot be lifted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PenLiftError {
    /// The lift height is not positive and finite.
    #[error("must be positive and finite (m)")]
    Height,
    /// The motion has no travel moves: nothing to lift.
    #[error(
        "the path has no travel moves between strokes (a [motion.text] or [motion.svg] path has them)"
    )]
    NoTravel,
}

/// The bump b(s) = 64 s³ (1 - s)³ and its first two derivatives in s.
fn bump(s: f64) -> (f64, f64, f64) {
    let (a, c) = (s, 1.0 - s);
    (
        64.0 * a.powi(3) * c.powi(3),
        192.0 * a * a * c * c * (c - a),
        384.0 * a * c * (a * a - 3.0 * a * c + c * c),
    )
}

impl PenLift {
    /// `inner` lifted by `lift` (m) along task coordinate `axis` on its travel moves.
    pub fn new(
        inner: Arc<dyn DesiredMotion>,
        axis: usize,
        lift: f64,
    ) -> Result<Self, PenLiftError> {
        if !(lift > 0.0 && lift.is_finite()) {
            return Err(PenLiftError::Height);
        }
        let travel = inner.travel_moves();
        if travel.is_empty() {
            return Err(PenLiftError::NoTravel);
        }
        Ok(Self {
            inner,
            axis,
            lift,
            travel,
        })
    }

    /// The lift height (m).
    pub fn lift(&self) -> f64 {
        self.lift
    }

    /// The lift and its first two time derivatives at t (zero off the travel moves).
    fn offset(&self, t: f64) -> (f64, f64, f64) {
        let i = self.travel.partition_point(|(start, _)| *start <= t);
        let Some(&(start, duration)) = i.checked_sub(1).map(|i| &self.travel[i]) else {
            return (0.0, 0.0, 0.0);
        };
        let s = (t - start) / duration;
        if !(0.0..=1.0).contains(&s) {
            return (0.0, 0.0, 0.0);
        }
        let (b, db, ddb) = bump(s);
        (
            self.lift * b,
            self.lift * db / duration,
            self.lift * ddb / (duration * duration),
        )
    }
}

impl DesiredMotion for PenLift {
    fn desired(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (mut x, mut v) = self.inner.desired(t);
        let (z, dz, _) = self.offset(t);
        x[self.axis] += z;
        v[self.axis] += dz;
        (x, v)
    }
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    fn acceleration(&self, t: f64) -> Vector3<f64> {
        let mut a = self.inner.acceleration(t);
        a[self.axis] += self.offset(t).2;
        a
    }
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        self.inner.invalid()
    }
    fn pen_down(&self, t: f64) -> Option<bool> {
        self.inner.pen_down(t)
    }
    fn vertices(&self) -> &[Vector3<f64>] {
        self.inner.vertices()
    }
    fn travel_moves(&self) -> Vec<(f64, f64)> {
        self.travel.clone()
    }
    fn lift(&self) -> Option<f64> {
        Some(self.lift)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::strokes::Strokes;

    fn word() -> Arc<dyn DesiredMotion> {
        let v = |x: f64, y: f64| Vector3::new(x, y, 0.0);
        let strokes = vec![
            vec![v(0.0, 0.0), v(0.0, 0.02)],
            vec![v(0.01, 0.0), v(0.01, 0.02)],
        ];
        Arc::new(Strokes::with_corners("text", &strokes, 0.02, true, 30.0, 1e-3).unwrap())
    }

    #[test]
    fn the_bump_is_smooth_and_peaks_at_the_lift() {
        // b(0) = b(1) = 0 with zero first and second derivatives; b(1/2) = 1
        for s in [0.0, 1.0] {
            let (b, db, ddb) = bump(s);
            assert!(
                b.abs() < 1e-15 && db.abs() < 1e-15 && ddb.abs() < 1e-12,
                "{s}"
            );
        }
        assert!((bump(0.5).0 - 1.0).abs() < 1e-15);
        // the derivatives are those of b, by central differences
        for s in [0.1, 0.3, 0.5, 0.77] {
            let h = 1e-6;
            let fd1 = (bump(s + h).0 - bump(s - h).0) / (2.0 * h);
            let fd2 = (bump(s + h).1 - bump(s - h).1) / (2.0 * h);
            assert!((fd1 - bump(s).1).abs() < 1e-8, "{s}");
            assert!((fd2 - bump(s).2).abs() < 1e-6, "{s}: {fd2} {}", bump(s).2);
        }
    }

    #[test]
    fn travel_moves_rise_to_the_lift_and_strokes_stay_on_the_paper() {
        let inner = word();
        let lifted = PenLift::new(inner.clone(), 2, 0.01).unwrap();
        let travel = inner.travel_moves();
        assert_eq!(travel.len(), 1);
        let (start, duration) = travel[0];
        let mid = start + 0.5 * duration;
        assert_eq!(lifted.pen_down(mid), Some(false));
        assert!((lifted.desired(mid).0.z - 0.01).abs() < 1e-15);
        for t in [0.0, start, start + duration, lifted.duration(), 0.3 * start] {
            let (x, v) = lifted.desired(t);
            assert!(x.z.abs() < 1e-15 && v.z.abs() < 1e-15, "t = {t}");
            assert_eq!(x.xy(), inner.desired(t).0.xy());
        }
        // velocity and acceleration are the derivatives of the position
        for t in [start + 0.1 * duration, mid, start + 0.8 * duration] {
            let h = 1e-6;
            let dz = (lifted.desired(t + h).0.z - lifted.desired(t - h).0.z) / (2.0 * h);
            let ddz = (lifted.desired(t + h).1.z - lifted.desired(t - h).1.z) / (2.0 * h);
            assert!((dz - lifted.desired(t).1.z).abs() < 1e-8);
            assert!((ddz - lifted.acceleration(t).z).abs() < 1e-5);
        }
    }

    #[test]
    fn refusals() {
        assert_eq!(
            PenLift::new(word(), 2, 0.0).unwrap_err(),
            PenLiftError::Height
        );
        assert_eq!(
            PenLift::new(word(), 2, f64::NAN).unwrap_err(),
            PenLiftError::Height
        );
        let v = |x: f64, y: f64| Vector3::new(x, y, 0.0);
        let strokes = vec![
            vec![v(0.0, 0.0), v(0.0, 0.02)],
            vec![v(0.01, 0.0), v(0.01, 0.02)],
        ];
        // waypoints: the pen never lifts
        let path: Arc<dyn DesiredMotion> = Arc::new(
            Strokes::with_corners("waypoints", &strokes, 0.02, false, 30.0, 1e-3).unwrap(),
        );
        assert_eq!(
            PenLift::new(path, 2, 0.01).unwrap_err(),
            PenLiftError::NoTravel
        );
    }
}
