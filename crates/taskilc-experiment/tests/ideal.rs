//! The ideal motion and input of Section II (eqs. 5-13, 30-31) and the convergence quantities.

mod common;

use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use std::sync::Arc;
use taskilc::analysis::ideal::{analyze_trial, ideal_motion};
use taskilc::kinematics::{self, RobotData};
use taskilc::{
    DesiredMotion, Experiment, JointVector, Lissajous, Robot, TimedPath, Timing, dynamics,
};

const L: [f64; 2] = [0.30, 0.25];
const LC: [f64; 2] = [0.15, 0.12];
const M: [f64; 2] = [1.0, 0.7];
const IZ: [f64; 2] = [0.01, 0.005];

/// Closed-form inverse kinematics of the two-link arm, elbow with q2 > 0.
fn ik(x: Vector3<f64>) -> [f64; 2] {
    let x = x.xy();
    let c2 = (x.norm_squared() - L[0] * L[0] - L[1] * L[1]) / (2.0 * L[0] * L[1]);
    let q2 = c2.acos();
    let q1 = x.y.atan2(x.x) - (L[1] * q2.sin()).atan2(L[0] + L[1] * q2.cos());
    [q1, q2]
}

/// Closed-form J, H and h of the two-link arm.
fn two_link(q: [f64; 2], qdot: [f64; 2]) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let j = DMatrix::from_row_slice(
        2,
        2,
        &[
            -L[0] * s1 - L[1] * s12,
            -L[1] * s12,
            L[0] * c1 + L[1] * c12,
            L[1] * c12,
        ],
    );
    let a = M[1] * L[0] * LC[1];
    let (s2, c2) = q[1].sin_cos();
    let h11 =
        IZ[0] + IZ[1] + M[0] * LC[0] * LC[0] + M[1] * (L[0] * L[0] + LC[1] * LC[1]) + 2.0 * a * c2;
    let h12 = IZ[1] + M[1] * LC[1] * LC[1] + a * c2;
    let h22 = IZ[1] + M[1] * LC[1] * LC[1];
    let h = DMatrix::from_row_slice(2, 2, &[h11, h12, h12, h22]);
    let bias = DVector::from_column_slice(&[
        -a * s2 * (2.0 * qdot[0] * qdot[1] + qdot[1] * qdot[1]),
        a * s2 * qdot[0] * qdot[0],
    ]);
    (j, h, bias)
}

#[test]
fn without_redundancy_v_d_is_the_computed_torque_feedforward() {
    // two joints, two task coordinates: no null space, so v_d = J^-T (H q_d-ddot + h + C q_d-dot)
    // along the inverse-kinematics solution, computed here in closed form
    let motion = Arc::new(TimedPath {
        path: Lissajous {
            center: Vector3::new(0.20, 0.25, 0.0),
            amplitude: Vector2::new(0.04, 0.03),
            harmonics: Vector2::new(1.0, 2.0),
        },
        timing: Timing::MinJerk,
        duration: 2.0,
    });
    let q0 = ik(motion.desired(0.0).0);
    let exp = Experiment {
        name: "two-link".into(),
        robot: Robot::planar("two-link", &L, &LC, &M, &IZ).unwrap(),
        q0: JointVector::from_slice(&q0),
        motion: motion.clone(),
        ..common::paper("lissajous")
    };
    let ideal = ideal_motion(&exp).unwrap();
    let c = exp.damping_values();
    let ideal_at = |t: f64| {
        let (x, xdot) = motion.desired(t);
        let q = ik(x);
        let (j, _, _) = two_link(q, [0.0, 0.0]);
        let w = j
            .lu()
            .solve(&DVector::from_column_slice(&xdot.as_slice()[..2]))
            .unwrap();
        (q, [w[0], w[1]])
    };
    let mut worst = 0.0_f64;
    let mut scale = 0.0_f64;
    for k in (1..ideal.t.len() - 1).step_by(37) {
        let t = ideal.t[k];
        let (q, qdot) = ideal_at(t);
        let h = 1e-5;
        let (qdd0, qdd1) = (
            (ideal_at(t + h).1[0] - ideal_at(t - h).1[0]) / (2.0 * h),
            (ideal_at(t + h).1[1] - ideal_at(t - h).1[1]) / (2.0 * h),
        );
        let (j, hm, bias) = two_link(q, qdot);
        let tau = &hm * DVector::from_column_slice(&[qdd0, qdd1])
            + bias
            + DVector::from_column_slice(&[c[0] * qdot[0], c[1] * qdot[1]]);
        let v = j.transpose().lu().solve(&tau).unwrap();
        worst = worst.max((Vector3::new(v[0], v[1], 0.0) - ideal.v[k]).norm());
        scale = scale.max(v.norm());
        // the ideal joint motion is the inverse-kinematics solution
        assert!((ideal.q[k][0] - q[0]).abs() < 1e-8 && (ideal.q[k][1] - q[1]).abs() < 1e-8);
    }
    eprintln!("two-link: |v_d - computed torque| <= {worst:.3e} N (|v| up to {scale:.3} N)");
    assert!(worst < 1e-5 * scale, "{worst:e}");
}

#[test]
fn ideal_joint_motion_reproduces_the_lissajous_path() {
    let ideal = ideal_motion(&common::paper("lissajous")).unwrap();
    eprintln!(
        "max |x(q_d) - x_d| = {:.3e} m, worst cond(J J^T) = {:.2} at t = {:.3} s, basis margin {:.3}",
        ideal.max_path_error(),
        ideal.worst_condition.0,
        ideal.worst_condition.1,
        ideal.basis_margin
    );
    assert!(ideal.max_path_error() < 1e-6);
    assert!(!ideal.near_singular());
    // the null-space velocity starts at zero (eq. 30-31 initial condition) and the motion is real
    assert!(ideal.ydot_d[0].iter().all(|y| *y == 0.0));
    assert!(ideal.v.iter().map(|v| v.norm()).fold(0.0, f64::max) > 0.5);
}

/// The same ideal motion computed without P: joint space, H q-ddot + h + C q-dot = J^T v with
/// J q-ddot + J-dot q-dot = x_d-ddot, by RK4 on (q, q-dot).
fn ideal_in_joint_space(exp: &Experiment) -> (Vec<JointVector>, Vec<Vector3<f64>>) {
    let robot = &exp.robot;
    let n = robot.dof();
    let c = exp.damping_values();
    let mut ws = RobotData::new(robot);
    let mut f = |t: f64, q: &DVector<f64>, qdot: &DVector<f64>| {
        kinematics::forward_kinematics(robot, &mut ws, q.as_slice());
        let j = DMatrix::from_fn(2, n, |r, cc| ws.task_jacobian(r, cc));
        let jdqd = kinematics::jdot_qdot(&ws, qdot.as_slice());
        dynamics::mass_matrix(robot, &mut ws);
        let hm = DMatrix::from_fn(n, n, |a, b| ws.mass_matrix(a, b));
        let h = dynamics::bias_torques(robot, &mut ws, qdot.as_slice());
        let nl = DVector::from_fn(n, |i, _| h[i] + c[i] * qdot[i]);
        let hinv = hm.try_inverse().unwrap();
        let xdd = exp.motion.acceleration(t);
        let s = &j * &hinv * j.transpose();
        let rhs = DVector::from_column_slice(&[xdd.x - jdqd.x, xdd.y - jdqd.y]) + &j * &hinv * &nl;
        let v = s.lu().solve(&rhs).unwrap();
        let qddot = &hinv * (j.transpose() * &v - nl);
        (qddot, Vector3::new(v[0], v[1], 0.0))
    };
    let (mut q, mut qdot) = (DVector::from_column_slice(&exp.q0), DVector::zeros(n));
    let dt = exp.dt;
    let (mut qs, mut vs) = (Vec::new(), Vec::new());
    for k in 0..exp.samples() {
        let t = k as f64 * dt;
        let (a1, v) = f(t, &q, &qdot);
        qs.push(JointVector::from_slice(q.as_slice()));
        vs.push(v);
        let (a2, _) = f(
            t + dt / 2.0,
            &(&q + &qdot * (dt / 2.0)),
            &(&qdot + &a1 * (dt / 2.0)),
        );
        let qd2 = &qdot + &a1 * (dt / 2.0);
        let (a3, _) = f(
            t + dt / 2.0,
            &(&q + &qd2 * (dt / 2.0)),
            &(&qdot + &a2 * (dt / 2.0)),
        );
        let qd3 = &qdot + &a2 * (dt / 2.0);
        let (a4, _) = f(t + dt, &(&q + &qd3 * dt), &(&qdot + &a3 * dt));
        let qd4 = &qdot + &a3 * dt;
        q += (&qdot + &qd2 * 2.0 + &qd3 * 2.0 + &qd4) * (dt / 6.0);
        qdot += (&a1 + &a2 * 2.0 + &a3 * 2.0 + &a4) * (dt / 6.0);
    }
    (qs, vs)
}

#[test]
fn the_null_space_formulation_agrees_with_joint_space() {
    let exp = common::paper("lissajous");
    let ideal = ideal_motion(&exp).unwrap();
    let (q, v) = ideal_in_joint_space(&exp);
    let mut dq = 0.0_f64;
    let mut dv = 0.0_f64;
    for k in 0..q.len() {
        dq = dq.max(
            (0..4)
                .map(|i| (q[k][i] - ideal.q[k][i]).abs())
                .fold(0.0, f64::max),
        );
        dv = dv.max((v[k] - ideal.v[k]).norm());
    }
    eprintln!("eqs. 30-31 against joint space: |dq| <= {dq:.3e} rad, |dv| <= {dv:.3e} N");
    assert!(dq < 1e-7 && dv < 1e-5, "{dq:e} {dv:e}");
}

#[test]
fn learned_input_approaches_the_ideal_one() {
    // Fig. 13: v_n -> v_d. The tenfold reduction of |v_n - v_d| takes 16 trials here (2.04 N to
    // 0.191 N); 20 are run
    let mut exp = common::paper("lissajous");
    exp.trials = 20;
    let ideal = ideal_motion(&exp).unwrap();
    let recs = exp.run(|_, _| {}).unwrap();
    let a: Vec<_> = recs
        .iter()
        .map(|r| analyze_trial(&exp, &ideal, r))
        .collect();
    let dv: Vec<f64> = a.iter().map(|a| a.rms_input_error).collect();
    eprintln!("rms |v_n - v_d| per trial: {dv:.4?}");
    assert!(dv[19] * 10.0 <= dv[0], "{} vs {}", dv[19], dv[0]);
    // trial 1 has v_1 = 0, so its input error is the size of v_d itself
    let rms_vd =
        (ideal.v.iter().map(|v| v.norm_squared()).sum::<f64>() / ideal.v.len() as f64).sqrt();
    assert!((dv[0] - rms_vd).abs() < 1e-12);
    // E_dn and the dissipation fall with the trials too
    assert!(a[19].energy_final < a[0].energy_final && a[19].dissipation < a[0].dissipation / 100.0);
}

#[test]
fn the_eigenvalue_assumption_holds_on_the_papers_experiments() {
    for exp in [
        common::paper("lissajous"),
        common::paper("lissajous-posture2"),
        common::paper("triangle"),
        common::paper("triangle-pi"),
    ] {
        let ideal = ideal_motion(&exp).unwrap();
        let recs = exp.run(|_, _| {}).unwrap();
        let min = recs
            .iter()
            .map(|r| analyze_trial(&exp, &ideal, r).min_eigenvalue.0)
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{}: smallest eigenvalue of (J^+)^T C J^+ over 10 trials: {min:.4} N s/m",
            exp.name
        );
        assert!(min > 0.0, "{}", exp.name);
    }
}

#[test]
fn a_singular_posture_is_reported_not_a_crash() {
    // the arm stretched straight: J J^T is singular at q(0)
    let mut exp = common::paper("lissajous");
    exp.q0 = JointVector::from_slice(&[1.0, 0.0, 0.0, 0.0]);
    let err = ideal_motion(&exp).unwrap_err();
    assert!(
        matches!(err, taskilc::analysis::ideal::IdealError::Singular { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("singular"));
    // and a constrained experiment is refused with a reason
    assert!(ideal_motion(&common::paper("handwriting-circle")).is_err());
}
