//! The paper's experiments as built-in presets, with every value traced to its source.
//!
//! Values marked *reconstructed* were lost from the paper's tables and were recovered by the
//! project (see `docs/reconstruction.md`); values marked *derived* follow from the paper's own
//! numbers.

use crate::constraint::{PointOnPlane, Stabilization};
use crate::control::TaskGains;
use crate::experiment::{ContactSetup, Damping, Experiment};
use crate::jvec::JointVector;
use crate::learning::{DType, PiType};
use crate::model::Robot;
use crate::trajectory::{Circle, Lissajous, Polyline, TimedPath, Timing};
use nalgebra::Vector2;
use std::sync::Arc;

/// Start posture of the Lissajous experiment (deg). q_1 = 21.02 deg is printed in Table II;
/// q_2..q_4 are *derived*: H(q) depends on them alone and Table III fixes them, refined so that
/// the endpoint starts exactly on x_d(0) = (0.075, 0.40) m.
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
        gravity_compensation: false,
        contact: None,
    }
}

/// Second start posture of Fig. 8 (deg), printed in its caption; it also puts the endpoint on
/// x_d(0), which confirms the angle convention.
pub const POSTURE2_Q0_DEG: [f64; 4] = [18.84, 78.83, 38.88, 65.13];

/// Fig. 8: the Lissajous experiment from the second posture, same gains.
pub fn lissajous_posture2() -> Experiment {
    Experiment {
        name: "lissajous-posture2".into(),
        q0: JointVector::from_degrees(&POSTURE2_Q0_DEG),
        ..lissajous()
    }
}

/// Triangle vertices of Table IV (m), closed back to the first.
pub const TRIANGLE_VERTICES: [[f64; 2]; 4] =
    [[0.10, 0.40], [0.00, 0.573], [-0.10, 0.40], [0.10, 0.40]];
/// Time per edge T (s), *reconstructed* (Table V lost). With T = 1 s D-type learning reaches
/// the paper's "accomplishes the desired trajectory" at trial 10 (RMS 20 times below trial 1);
/// with T = 2 s, as for the Lissajous figure, it needs about 16 trials for a tenfold reduction.
pub const TRIANGLE_EDGE_TIME: f64 = 1.0;
/// Rest at each vertex (s): T_(n) = n (T + 0.5) in eq. 22.
pub const TRIANGLE_DWELL: f64 = 0.5;
/// Start posture of the triangle (deg), *reconstructed* (Table V lost): the posture nearest the
/// Lissajous q(0) that puts the endpoint on the first vertex (0.10, 0.40) m.
pub const TRIANGLE_Q0_DEG: [f64; 4] = [18.5751, 74.0200, 44.2837, 65.2093];
/// Ψ of the PI-type law (eq. 23), printed with Fig. 10.
pub const TRIANGLE_PSI: f64 = 4.0;

/// Fig. 9: the triangle of eq. 22 with D-type learning, gains as for the Lissajous figure.
pub fn triangle() -> Experiment {
    let vertices = TRIANGLE_VERTICES
        .iter()
        .map(|v| Vector2::new(v[0], v[1]))
        .collect();
    Experiment {
        name: "triangle".into(),
        q0: JointVector::from_degrees(&TRIANGLE_Q0_DEG),
        motion: Arc::new(
            Polyline::new(
                vertices,
                TRIANGLE_EDGE_TIME,
                TRIANGLE_DWELL,
                Timing::MinJerk,
            )
            .expect("Table IV path is valid"),
        ),
        ..lissajous()
    }
}

/// Fig. 10: the triangle with PI-type learning (eq. 23), Ψ = 4.0.
pub fn triangle_pi() -> Experiment {
    Experiment {
        name: "triangle-pi".into(),
        learning: Arc::new(PiType {
            phi: LISSAJOUS_PHI,
            psi: TRIANGLE_PSI,
        }),
        ..triangle()
    }
}

/// Start posture of the hand-writing robot (deg), *reconstructed* (Table VII lost): column
/// turned to +y (q_1 = 90 deg), pen tip on x_d(0) = (0, 0.18) m with the pen inclined 70 deg
/// below the horizontal (q_2 + q_3 + q_4 = -70 deg), elbow up.
pub const HANDWRITING_Q0_DEG: [f64; 4] = [90.0, 31.823, -110.724, 8.902];
/// Desired pressing force λ_d (N), *reconstructed* (Table VII lost).
pub const HANDWRITING_LAMBDA_D: f64 = 0.5;
/// Force learning gain Λ of eq. 27, *reconstructed* (Table VII lost).
pub const HANDWRITING_FORCE_GAIN: f64 = 0.5;
/// Time T of the circle (s), *reconstructed* (Table VII lost), as for the planar arm.
pub const HANDWRITING_T: f64 = 2.0;

/// The circle of eq. 28: centre (0, 0.23) m, radius 0.05 m.
pub fn handwriting_circle_path() -> Circle {
    Circle {
        center: Vector2::new(0.0, 0.23),
        radius: 0.05,
    }
}

/// Section IV (Figs. 11-12): the hand-writing robot writes the circle of eq. 28 with the cubic
/// timing of eq. 29 while pressing on the paper with λ_d, under eq. 26 with path learning (eq. 3)
/// and force learning (eq. 27). Gains as for the planar arm.
pub fn handwriting_circle() -> Experiment {
    let exact = q0_on_paper(&Robot::handwriting4(), &HANDWRITING_Q0_DEG);
    Experiment {
        name: "handwriting-circle".into(),
        robot: Robot::handwriting4(),
        q0: exact,
        motion: Arc::new(TimedPath {
            path: handwriting_circle_path(),
            timing: Timing::Cubic,
            duration: HANDWRITING_T,
        }),
        gravity_compensation: true,
        contact: Some(handwriting_contact()),
        ..lissajous()
    }
}

/// The pen on the paper z = 0, stabilised at 50 rad/s, pressing with λ_d, learning with Λ.
fn handwriting_contact() -> ContactSetup {
    ContactSetup {
        constraint: PointOnPlane::horizontal(0.0),
        stabilization: Stabilization::default(),
        lambda_d: HANDWRITING_LAMBDA_D,
        force_gain: HANDWRITING_FORCE_GAIN,
        project: false,
    }
}

/// The posture given in degrees, moved onto the paper exactly (the printed digits leave the pen
/// about 1e-6 m off): minimum-norm Newton steps on eq. 25.
fn q0_on_paper(robot: &Robot, q0_deg: &[f64]) -> JointVector {
    let probe = Experiment {
        robot: robot.clone(),
        q0: JointVector::from_degrees(q0_deg),
        contact: Some(handwriting_contact()),
        ..lissajous()
    };
    probe
        .projected_start_posture()
        .expect("the posture is near the paper")
}
