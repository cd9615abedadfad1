//! The hand-writing robot (Section IV): the pen held on the paper by eq. 25, constrained
//! dynamics (eq. 24), the control law of eq. 26 and force learning (eq. 27).

use nalgebra::{Matrix3, Unit, Vector3};
use taskilc::dynamics::constraint::{self, PointOnPlane, Stabilization};
use taskilc::dynamics::{self, kinetic_energy, mass_matrix, potential_energy};
use taskilc::kinematics::{self, RobotData};
use taskilc::sim::Contact;
use taskilc::{
    FeedbackLaw, Joint, JointVector, Kernel, KernelChoice, Link, Robot, Simulator, SimulatorSetup,
    TrialRecord,
};

mod common;

fn trial(exp: &taskilc::Experiment) -> TrialRecord {
    common::nth_trial(exp, 1)
}

#[test]
fn eq_25_is_the_pen_height_of_handwriting4() {
    let robot = Robot::handwriting4();
    let mut ws = RobotData::new(&robot);
    let (l1, l2, l3, l4) = (0.10, 0.16, 0.14, 0.05);
    for q in [
        [0.3, 0.5, -1.2, 0.4],
        [1.9, 0.1, -0.7, -0.9],
        [-2.0, 1.0, -2.0, 0.5],
    ] {
        kinematics::forward_kinematics(&robot, &mut ws, &q);
        let phi = l1 + l2 * q[1].sin() + l3 * (q[1] + q[2]).sin() + l4 * (q[1] + q[2] + q[3]).sin();
        let r = l2 * q[1].cos() + l3 * (q[1] + q[2]).cos() + l4 * (q[1] + q[2] + q[3]).cos();
        let c = PointOnPlane::horizontal(0.0);
        assert!((c.phi(&ws) - phi).abs() < 1e-15);
        assert!(
            (ws.tool.x - r * q[0].cos()).abs() < 1e-15
                && (ws.tool.y - r * q[0].sin()).abs() < 1e-15
        );
    }
}

#[test]
fn constraint_holds_to_1e_8_m_over_a_trial() {
    let rec = trial(&common::paper("handwriting-circle"));
    let worst = rec.phi.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
    eprintln!("max |phi| over trial 1: {worst:.3e} m");
    assert!(worst < 1e-8);
    // and the pen does press: the contact force is of the order of lambda_d
    let mean: f64 = rec.lambda.iter().sum::<f64>() / rec.lambda.len() as f64;
    assert!(mean > 0.2 && mean < 1.0, "mean lambda {mean}");
}

/// Runs trial 1 of the hand-writing experiment from a posture lifted `lift` m off the paper,
/// with the given stabilisation, and returns |phi| over time.
fn drift(omega: f64, lift: f64) -> Vec<f64> {
    let exp = common::paper("handwriting-circle");
    let mut q0 = exp.q0;
    // raise the pen by turning joint 2: d phi / d q2 = r-ish, a small angle suffices
    let mut ws = RobotData::new(&exp.robot);
    kinematics::forward_kinematics(&exp.robot, &mut ws, &q0);
    let c = PointOnPlane::horizontal(0.0);
    let mut a = JointVector::zeros(4);
    c.gradient(&ws, &mut a);
    q0 = q0.add_scaled(lift / a.dot(&a), &a);
    let law = FeedbackLaw {
        gains: exp.gains,
        damping: exp.damping_values(),
        gravity_compensation: true,
    };
    let contact = Contact {
        constraint: c,
        stabilization: Stabilization { omega, zeta: 1.0 },
        lambda_d: 0.5,
        project: false,
    };
    let n = exp.samples();
    let mut sim = Simulator::new(SimulatorSetup {
        contact: Some(contact),
        max_joint_speed: 1e3,
        ..SimulatorSetup::new(exp.robot.clone(), law, exp.motion.clone(), q0, (exp.dt, n))
    })
    .unwrap();
    let mut rec = TrialRecord::new(n, 4);
    sim.run_trial(1, &vec![Vector3::zeros(); n], &vec![0.0; n], &mut rec)
        .unwrap();
    rec.phi.iter().map(|p| p.abs()).collect()
}

#[test]
fn without_stabilisation_drift_shows_and_with_it_not() {
    // from an exact start: integration error alone
    let (free, held) = (drift(0.0, 0.0), drift(50.0, 0.0));
    let (f_end, h_end) = (*free.last().unwrap(), *held.last().unwrap());
    eprintln!("|phi| at t = 3 s: {f_end:.3e} m without, {h_end:.3e} m with stabilisation");
    assert!(f_end > 100.0 * h_end, "{f_end:e} vs {h_end:e}");
    assert!(f_end > free[1000], "drift grows without stabilisation");
    // from a start 1e-5 m above the paper: stabilisation pulls the pen back within 0.3 s
    let (free, held) = (drift(0.0, 1e-5), drift(50.0, 1e-5));
    eprintln!(
        "lifted 1e-5 m: |phi| at 0.3 s {:.3e} m without, {:.3e} m with",
        free[300], held[300]
    );
    assert!(free[300] > 0.5e-5, "without stabilisation the offset stays");
    assert!(
        held[300] < 1e-9,
        "with it the offset decays: {:e}",
        held[300]
    );
}

#[test]
fn projection_keeps_the_constraint_at_round_off() {
    let mut exp = common::paper("handwriting-circle");
    let mut c = exp.contact.unwrap();
    c.project = true;
    exp.contact = Some(c);
    let rec = trial(&exp);
    let worst = rec.phi.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
    assert!(worst < 1e-15, "{worst:e}");
}

#[test]
fn statics_match_a_hand_calculation() {
    // a two-link arm in the vertical x-z plane, joint 1 at height h0, the tip of link 2 resting
    // on the floor z = 0, joint 2 free (u2 = 0): the moments about joint 2 of link 2's weight
    // and of the floor's push balance, so lambda = m2 g lc2 / l2 whatever the posture
    let (h0, l1, l2, lc1, lc2, m1, m2, g) = (0.2, 0.3, 0.5, 0.12, 0.2, 1.1, 0.8, 9.81);
    let axis = Unit::new_normalize(Vector3::new(0.0, -1.0, 0.0));
    let joint = |o: Vector3<f64>| Joint {
        origin: o,
        rotation: Matrix3::identity(),
        axis,
    };
    let link = |m: f64, lc: f64, l: f64| Link {
        mass: m,
        com: Vector3::new(lc, 0.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(0.0, m * l * l / 12.0, m * l * l / 12.0)),
    };
    let robot = Robot::new(
        "leaning-arm",
        vec![
            joint(Vector3::new(0.0, 0.0, h0)),
            joint(Vector3::new(l1, 0.0, 0.0)),
        ],
        vec![link(m1, lc1, l1), link(m2, lc2, l2)],
        Vector3::new(l2, 0.0, 0.0),
        Vector3::new(0.0, 0.0, -g),
    )
    .unwrap();
    for q1 in [30f64.to_radians(), -10f64.to_radians(), 60f64.to_radians()] {
        // the tip on the floor: h0 + l1 sin q1 + l2 sin(q1 + q2) = 0
        let th2 = (-(h0 + l1 * q1.sin()) / l2).asin();
        let q = JointVector::from_slice(&[q1, th2 - q1]);
        let lambda_hand = m2 * g * lc2 / l2;
        // joint 1 holds the rest: weight moments less the floor's push, about joint 1
        let u1 = m1 * g * lc1 * q1.cos() + m2 * g * (l1 * q1.cos() + lc2 * th2.cos())
            - lambda_hand * (l1 * q1.cos() + l2 * th2.cos());
        let u = JointVector::from_slice(&[u1, 0.0]);
        let mut ws = RobotData::new(&robot);
        kinematics::forward_kinematics(&robot, &mut ws, &q);
        let zero = JointVector::zeros(2);
        let mut qddot = JointVector::zeros(2);
        dynamics::forward_dynamics_into(&robot, &mut ws, &zero, &u, &mut qddot).unwrap();
        let (mut a, mut y) = (JointVector::zeros(2), JointVector::zeros(2));
        let c = constraint::constrained_accelerations(
            &PointOnPlane::horizontal(0.0),
            &Stabilization::default(),
            &ws,
            &zero,
            &mut qddot,
            &mut a,
            &mut y,
        )
        .unwrap();
        assert!(
            (c.lambda - lambda_hand).abs() < 1e-12,
            "lambda {} vs {lambda_hand}",
            c.lambda
        );
        assert!(qddot.max_abs() < 1e-10, "not in equilibrium: {qddot:?}");
    }
}

#[test]
fn pressing_at_rest_gives_lambda_d() {
    // eq. 26 at rest on the path start with v = sigma = 0: u = g(q) - A^T lambda_d, so the
    // paper pushes back with exactly lambda_d and nothing moves
    let exp = common::paper("handwriting-circle");
    let mut learner = exp.learner().unwrap();
    let sim = learner.simulator();
    let s = sim.start();
    let sample = sim.evaluate(0.0, &s, Vector3::zeros(), 0.0).unwrap();
    let c = sample.contact.unwrap();
    // q(0) is given to 1e-3 deg, so the pen starts within a few micrometres of x_d(0) and the
    // feedback k dx adds a few micronewtons
    let dx = (sample.x - sample.x_d).norm();
    assert!(dx < 5e-6, "dx {dx:e}");
    let tol = 10.0 * 10.0 * dx + 1e-12;
    assert!(
        (c.lambda - 0.5).abs() < tol,
        "lambda {} (tolerance {tol:e})",
        c.lambda
    );
    // pressing harder by sigma = -0.3 N (eq. 26 subtracts sigma) gives 0.8 N
    let sample = sim.evaluate(0.0, &s, Vector3::zeros(), -0.3).unwrap();
    assert!((sample.contact.unwrap().lambda - 0.8).abs() < tol);
}

#[test]
fn the_constraint_force_does_no_work() {
    // E(t) - E(0) = ∫ u · q-dot dt: the actuators' work alone, the contact force adds none
    let exp = common::paper("handwriting-circle");
    let rec = trial(&exp);
    let robot = &exp.robot;
    let mut ws = RobotData::new(robot);
    let energy = |ws: &mut RobotData, k: usize| {
        kinematics::forward_kinematics(robot, ws, rec.q_at(k));
        mass_matrix(robot, ws);
        kinetic_energy(ws, rec.qdot_at(k)) + potential_energy(robot, ws)
    };
    let power = |k: usize| -> f64 {
        rec.u_at(k)
            .iter()
            .zip(rec.qdot_at(k))
            .map(|(u, w)| u * w)
            .sum()
    };
    let e0 = energy(&mut ws, 0);
    let dt = exp.dt;
    let (mut work, mut worst, mut scale) = (0.0, 0.0_f64, 0.0_f64);
    for k in (2..rec.len()).step_by(2) {
        work += dt / 3.0 * (power(k - 2) + 4.0 * power(k - 1) + power(k));
        let e = energy(&mut ws, k);
        worst = worst.max((e - e0 - work).abs());
        scale = scale.max(work.abs());
    }
    eprintln!("energy balance off by {worst:.3e} J; largest actuator work {scale:.3e} J");
    assert!(scale > 1e-3);
    assert!(worst < 1e-6 * scale.max(1e-3) + 1e-9, "{worst:e}");
}

#[test]
fn ten_trials_learn_path_and_force() {
    let exp = common::paper("handwriting-circle");
    let t = exp.motion.duration();
    let recs = exp.run(|_, _| {}).unwrap();
    let m: Vec<_> = recs.iter().map(|r| r.metrics(t)).collect();
    let c: Vec<_> = m.iter().map(|m| m.contact.unwrap()).collect();
    for (m, c) in m.iter().zip(&c) {
        eprintln!(
            "trial {:2}: path {:.3e} m, force {:.3e} N, min lambda {:.3} N, min joint height {:.4} m",
            m.trial, m.rms_error_m, c.rms_force_error_n, c.min_lambda_n, c.min_joint_height_m
        );
    }
    assert!(m[9].rms_error_m * 5.0 <= m[0].rms_error_m);
    assert!(c[9].rms_force_error_n * 5.0 <= c[0].rms_force_error_n);
    assert!(
        c.iter().all(|c| c.min_joint_height_m > 0.0),
        "a joint touched the paper"
    );
    // the reconstruction's trial 1: the pen would lift off briefly, later trials press throughout
    assert!(c[0].first_lift_off_t_s.is_some() && c[9].first_lift_off_t_s.is_none());
}

#[test]
fn force_learning_is_what_fixes_the_force() {
    // with Lambda = 0 the force error does not shrink five-fold: eq. 27 does the work
    let mut exp = common::paper("handwriting-circle");
    let mut c = exp.contact.unwrap();
    c.force_gain = 0.0;
    exp.contact = Some(c);
    let t = exp.motion.duration();
    let recs = exp.run(|_, _| {}).unwrap();
    let f: Vec<f64> = recs
        .iter()
        .map(|r| r.metrics(t).contact.unwrap().rms_force_error_n)
        .collect();
    eprintln!(
        "force error without force learning: {:.3e} -> {:.3e} N",
        f[0], f[9]
    );
    assert!(f[9] * 5.0 > f[0]);
}

#[test]
fn turntable_kernel_agrees_with_the_modular_path() {
    // the simulator's fused kernel against kinematics + dynamics + constraint, over trial 2
    let exp = common::paper("handwriting-circle");
    let (a, fast) = common::nth_trial_with(&exp, 2, KernelChoice::Auto);
    let (b, modular) = common::nth_trial_with(&exp, 2, KernelChoice::Modular);
    assert_eq!(fast, Kernel::Turntable { joints: 4 });
    assert_eq!(modular, Kernel::Modular { joints: 4 });
    let dx =
        a.x.iter()
            .zip(&b.x)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max);
    let dl = a
        .lambda
        .iter()
        .zip(&b.lambda)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    let du =
        a.u.iter()
            .zip(&b.u)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
    let dh = a
        .min_joint_height
        .iter()
        .zip(&b.min_joint_height)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "turntable vs modular: |dx| {dx:.2e} m, |dlambda| {dl:.2e} N, |du| {du:.2e} N m, |dh| {dh:.2e} m"
    );
    assert!(
        dx < 1e-10 && dl < 1e-8 && du < 1e-9 && dh < 1e-12,
        "{dx:e} {dl:e} {du:e} {dh:e}"
    );
}

/// A turntable arm unlike the hand-writing robot: offsets along z, both axis signs, full
/// diagonal inertias with I_xx != I_zz, a column with an off-axis centre of mass.
fn odd_turntable() -> Robot {
    let y = |s: f64| Unit::new_normalize(Vector3::new(0.0, s, 0.0));
    let joint = |o: [f64; 3], axis: Unit<Vector3<f64>>| Joint {
        origin: o.into(),
        rotation: Matrix3::identity(),
        axis,
    };
    let link = |m: f64, c: [f64; 3], d: [f64; 3]| Link {
        mass: m,
        com: c.into(),
        inertia: Matrix3::from_diagonal(&d.into()),
    };
    Robot::new(
        "odd-turntable",
        vec![
            joint([0.0, 0.0, 0.05], Vector3::z_axis()),
            joint([0.0, 0.0, 0.1], y(1.0)),
            joint([0.2, 0.0, 0.02], y(-1.0)),
            joint([0.15, 0.0, -0.01], y(1.0)),
        ],
        vec![
            link(0.4, [0.01, -0.02, 0.05], [2e-3, 3e-3, 1.5e-3]),
            link(0.3, [0.09, 0.0, 0.01], [2.5e-4, 9e-4, 7e-4]),
            link(0.2, [0.07, 0.0, -0.005], [1.2e-4, 4e-4, 3e-4]),
            link(0.1, [0.03, 0.0, 0.004], [3.5e-5, 6e-5, 9e-5]),
        ],
        Vector3::new(0.06, 0.0, 0.01),
        Vector3::new(0.0, 0.0, -9.81),
    )
    .unwrap()
}

#[test]
fn turntable_kernel_agrees_with_the_spatial_ones_at_random_states() {
    // one RK4 step from random states through the turntable kernel, the fused spatial kernel
    // and the modular functions, free and pressing on a plane, with and without gravity
    // compensation
    let base = odd_turntable();
    assert!(base.is_turntable() && Robot::handwriting4().is_turntable());
    let variants = [
        (KernelChoice::Turntable, Kernel::Turntable { joints: 4 }),
        (KernelChoice::Spatial, Kernel::Spatial { joints: 4 }),
        (KernelChoice::Modular, Kernel::Modular { joints: 4 }),
    ];
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut rnd = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    for case in 0..40 {
        let q = JointVector::from_slice(&[
            rnd(-3.0, 3.0),
            rnd(-1.0, 1.0),
            rnd(-1.5, 1.5),
            rnd(-1.5, 1.5),
        ]);
        let qdot = JointVector::from_slice(&[
            rnd(-2.0, 2.0),
            rnd(-2.0, 2.0),
            rnd(-2.0, 2.0),
            rnd(-2.0, 2.0),
        ]);
        let contact = (case % 2 == 0).then(|| Contact {
            constraint: PointOnPlane::horizontal(rnd(-0.05, 0.05)),
            stabilization: Stabilization::default(),
            lambda_d: 0.4,
            project: false,
        });
        let law = FeedbackLaw {
            gains: taskilc::TaskGains {
                k: 10.0,
                zeta0: 0.5,
                zeta1: 2.0,
            },
            damping: JointVector::from_slice(&[0.1, 0.08, 0.05, 0.02]),
            gravity_compensation: case % 4 < 2,
        };
        let motion = common::paper("handwriting-circle").motion;
        let mut results = Vec::new();
        for &(choice, kernel) in &variants {
            let mut sim = Simulator::new(SimulatorSetup {
                contact,
                max_joint_speed: 1e6,
                ..SimulatorSetup::new(base.clone(), law, motion.clone(), q, (1e-3, 10))
            })
            .unwrap()
            .with_kernel(choice)
            .unwrap();
            assert_eq!(sim.kernel(), kernel);
            let mut s = taskilc::State { q, qdot };
            let v = (Vector3::new(0.3, -0.2, 0.0), 0.05);
            let sample = sim.step(0.37, &mut s, v, v).unwrap();
            results.push((s, sample, sim.last_torque().to_vec()));
        }
        for (i, (s, sample, u)) in results.iter().enumerate().skip(1) {
            let (s0, sample0, u0) = &results[0];
            let dq = (0..4)
                .map(|k| (s.q[k] - s0.q[k]).abs() + (s.qdot[k] - s0.qdot[k]).abs())
                .fold(0.0, f64::max);
            let du = (0..4).map(|k| (u[k] - u0[k]).abs()).fold(0.0, f64::max);
            let dx = (sample.x - sample0.x).norm() + (sample.xdot - sample0.xdot).norm();
            let dl = match (sample.contact, sample0.contact) {
                (Some(a), Some(b)) => (a.lambda - b.lambda).abs() + (a.phi - b.phi).abs(),
                (None, None) => 0.0,
                _ => f64::INFINITY,
            };
            let dh = (sample.min_joint_height - sample0.min_joint_height).abs();
            assert!(
                dq < 1e-11
                    && du < 1e-11
                    && dx < 1e-12
                    && dl < 1e-10
                    && (dh < 1e-12 || sample0.min_joint_height.is_infinite()),
                "case {case}, variant {i}: dq {dq:e} du {du:e} dx {dx:e} dlambda {dl:e} dh {dh:e}"
            );
        }
    }
}
