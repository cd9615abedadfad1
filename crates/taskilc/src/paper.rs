//! The paper's experiments as built-in presets, with every value traced to its source.
//!
//! Values marked *reconstructed* were lost from the paper's tables and were recovered by the
//! project (see `docs/reconstruction.md`); values marked *derived* follow from the paper's own
//! numbers.

use crate::control::TaskGains;
use crate::experiment::{Damping, Experiment};
use crate::jvec::JointVector;
use crate::learning::DType;
use crate::model::Robot;
use crate::trajectory::{Lissajous, TimedPath, Timing};
use nalgebra::Vector2;
use std::sync::Arc;

/// Start posture of the Lissajous experiment (deg). q_1 = 21.02 deg is printed in Table II;
/// q_2..q_4 are *reconstructed*: the posture that puts the endpoint on x_d(0) = (0.075, 0.40) m
/// and reproduces H(q(0)) of Table III.
pub const LISSAJOUS_Q0_DEG: [f64; 4] = [21.02, 75.4754, 44.1896, 64.8724];

/// Task stiffness k of Table II (N/m).
pub const LISSAJOUS_K: f64 = 10.0;
/// ζ_0 of eq. 21, *derived* from the damping c_i of Table II.
pub const LISSAJOUS_ZETA0: f64 = 0.5;
/// ζ_1 of eq. 2, *reconstructed* (lost from Table II).
pub const LISSAJOUS_ZETA1: f64 = 2.0;
/// Learning gain Φ of eq. 3, *reconstructed* (lost from Table II); inside 0 < Φ < 2 ζ_1 √k.
pub const LISSAJOUS_PHI: f64 = 8.0;
/// Motion time T (s), Table II.
pub const LISSAJOUS_T: f64 = 2.0;
/// Hold after T (s), as in Fig. 7.
pub const LISSAJOUS_HOLD: f64 = 1.0;

/// The Lissajous figure of eq. 19.
pub fn lissajous_path() -> Lissajous {
    Lissajous {
        center: Vector2::new(0.0, 0.40),
        amplitude: Vector2::new(0.075, 0.10),
        harmonics: Vector2::new(1.0, 2.0),
    }
}

/// Section III's first experiment: `planar4` draws the Lissajous figure of eq. 19 with the
/// minimum-jerk timing of eq. 20 under eq. 2 and D-type learning (eq. 3), 10 trials, dt = 1 ms.
pub fn lissajous() -> Experiment {
    Experiment {
        name: "lissajous".into(),
        robot: Robot::planar4(),
        q0: JointVector::from_degrees(&LISSAJOUS_Q0_DEG),
        motion: Arc::new(TimedPath {
            path: lissajous_path(),
            timing: Timing::MinJerk,
            duration: LISSAJOUS_T,
        }),
        hold: LISSAJOUS_HOLD,
        gains: TaskGains {
            k: LISSAJOUS_K,
            zeta0: LISSAJOUS_ZETA0,
            zeta1: LISSAJOUS_ZETA1,
        },
        damping: Damping::FromInertia,
        learning: Arc::new(DType { phi: LISSAJOUS_PHI }),
        trials: 10,
        dt: 1e-3,
        max_joint_speed: 1e3,
    }
}
