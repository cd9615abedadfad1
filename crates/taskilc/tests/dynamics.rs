//! Dynamics checked by closed forms and identities, not against itself.

mod common;

use nalgebra::{Matrix3, Vector2, Vector3};
use std::sync::Arc;
use taskilc::dynamics::{self, bias_torques, inverse_dynamics, kinetic_energy, mass_matrix};
use taskilc::kinematics::{self, RobotData};
use taskilc::{
    FeedbackLaw, Joint, JointVector, Link, Robot, Simulator, SimulatorSetup, TaskGains, TimedPath,
    Timing, TrialRecord,
};

/// A tiny deterministic generator (xorshift) so that the "random" states are reproducible.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn joints(&mut self, n: usize, lo: f64, hi: f64) -> JointVector {
        let v: Vec<f64> = (0..n).map(|_| self.uniform(lo, hi)).collect();
        JointVector::from_slice(&v)
    }
}

const G: f64 = 9.81;
const M: [f64; 2] = [1.3, 0.8];
const L1: f64 = 0.4;
const LC: [f64; 2] = [0.17, 0.21];
const IZ: [f64; 2] = [0.021, 0.013];

/// A two-link arm in the vertical x-y plane, gravity along -y (general, non-planar-fast path).
fn vertical_two_link() -> Robot {
    let joint = |x: f64| Joint {
        origin: Vector3::new(x, 0.0, 0.0),
        rotation: Matrix3::identity(),
        axis: Vector3::z_axis(),
    };
    let link = |i: usize| Link {
        mass: M[i],
        com: Vector3::new(LC[i], 0.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(0.002, IZ[i], IZ[i])),
    };
    Robot::new(
        "two-link",
        vec![joint(0.0), joint(L1)],
        vec![link(0), link(1)],
        Vector3::new(0.35, 0.0, 0.0),
        Vector3::new(0.0, -G, 0.0),
    )
    .unwrap()
}

/// A spatial five-joint chain with skew axes, offsets and full inertia tensors, gravity along -z.
fn spatial_chain(rng: &mut Rng) -> Robot {
    let mut joints = Vec::new();
    let mut links = Vec::new();
    for i in 0..5 {
        let axis = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        let rot = nalgebra::Rotation3::from_euler_angles(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        joints.push(Joint {
            origin: if i == 0 {
                Vector3::zeros()
            } else {
                Vector3::new(rng.uniform(0.1, 0.3), rng.uniform(-0.05, 0.05), 0.02)
            },
            rotation: *rot.matrix(),
            axis: nalgebra::Unit::new_normalize(axis),
        });
        // a rigid body's inertia: point masses about the centre of mass, plus a small sphere
        let mut body = Matrix3::identity() * 1e-3;
        for _ in 0..4 {
            let r = Vector3::new(
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
            );
            body += rng.uniform(0.1, 1.0)
                * (Matrix3::identity() * r.norm_squared() - r * r.transpose());
        }
        links.push(Link {
            mass: rng.uniform(0.2, 2.0),
            com: Vector3::new(
                rng.uniform(0.0, 0.2),
                rng.uniform(-0.03, 0.03),
                rng.uniform(-0.03, 0.03),
            ),
            inertia: body,
        });
    }
    Robot::new(
        "spatial5",
        joints,
        links,
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.0, 0.0, -G),
    )
    .unwrap()
}

#[test]
fn two_link_arm_matches_its_closed_form() {
    let robot = vertical_two_link();
    let mut ws = RobotData::new(&robot);
    let mut rng = Rng(7);
    for _ in 0..20 {
        let q = rng.joints(2, -3.0, 3.0);
        let qdot = rng.joints(2, -4.0, 4.0);
        kinematics::forward_kinematics(&robot, &mut ws, &q);
        mass_matrix(&robot, &mut ws);
        let h = bias_torques(&robot, &mut ws, &qdot);
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let a = M[1] * L1 * LC[1];
        let h11 =
            IZ[0] + IZ[1] + M[0] * LC[0].powi(2) + M[1] * (L1 * L1 + LC[1].powi(2)) + 2.0 * a * c2;
        let h12 = IZ[1] + M[1] * LC[1].powi(2) + a * c2;
        let h22 = IZ[1] + M[1] * LC[1].powi(2);
        let g1 =
            (M[0] * LC[0] + M[1] * L1) * G * q[0].cos() + M[1] * LC[1] * G * (q[0] + q[1]).cos();
        let g2 = M[1] * LC[1] * G * (q[0] + q[1]).cos();
        let b1 = -a * s2 * (2.0 * qdot[0] * qdot[1] + qdot[1] * qdot[1]) + g1;
        let b2 = a * s2 * qdot[0] * qdot[0] + g2;
        let tol = 1e-12;
        assert!((ws.mass_matrix(0, 0) - h11).abs() < tol);
        assert!((ws.mass_matrix(0, 1) - h12).abs() < tol);
        assert!((ws.mass_matrix(1, 0) - h12).abs() < tol);
        assert!((ws.mass_matrix(1, 1) - h22).abs() < tol);
        assert!((h[0] - b1).abs() < 1e-11, "h1 {} vs {b1}", h[0]);
        assert!((h[1] - b2).abs() < 1e-11, "h2 {} vs {b2}", h[1]);
    }
}

#[test]
fn inverse_dynamics_equals_h_qdd_plus_bias_on_a_spatial_chain() {
    let mut rng = Rng(11);
    let robot = spatial_chain(&mut rng);
    let mut ws = RobotData::new(&robot);
    for _ in 0..20 {
        let q = rng.joints(5, -3.0, 3.0);
        let qdot = rng.joints(5, -2.0, 2.0);
        let qddot = rng.joints(5, -5.0, 5.0);
        kinematics::forward_kinematics(&robot, &mut ws, &q);
        mass_matrix(&robot, &mut ws);
        let h = bias_torques(&robot, &mut ws, &qdot);
        let tau = inverse_dynamics(&robot, &mut ws, &qdot, Some(&qddot), true);
        for i in 0..5 {
            let hq: f64 = (0..5).map(|j| ws.mass_matrix(i, j) * qddot[j]).sum();
            assert!((tau[i] - hq - h[i]).abs() < 1e-12 * (1.0 + tau[i].abs()));
        }
        // forward dynamics inverts inverse dynamics
        let back = dynamics::forward_dynamics(&robot, &mut ws, &qdot, &tau).unwrap();
        for i in 0..5 {
            assert!((back[i] - qddot[i]).abs() < 1e-9, "{back:?} vs {qddot:?}");
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = Rng(3);
    for robot in [
        Robot::planar4(),
        spatial_chain(&mut Rng(5)),
        vertical_two_link(),
    ] {
        let n = robot.dof();
        let mut ws = RobotData::new(&robot);
        for _ in 0..50 {
            let q = rng.joints(n, -3.1, 3.1);
            kinematics::forward_kinematics(&robot, &mut ws, &q);
            mass_matrix(&robot, &mut ws);
            let h = nalgebra::DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
            assert!((&h - h.transpose()).amax() < 1e-15 * h.amax());
            let eig = h.symmetric_eigenvalues();
            assert!(eig.min() > 0.0, "{}: eigenvalues {eig}", robot.name);
        }
    }
}

/// ∂H/∂q_k by central differences.
fn dmass(robot: &Robot, q: &JointVector, k: usize) -> nalgebra::DMatrix<f64> {
    let n = robot.dof();
    let eps = 1e-6;
    let mut ws = RobotData::new(robot);
    let mut at = |dq: f64| {
        let mut qq = *q;
        qq[k] += dq;
        kinematics::forward_kinematics(robot, &mut ws, &qq);
        mass_matrix(robot, &mut ws);
        nalgebra::DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j))
    };
    (at(eps) - at(-eps)) / (2.0 * eps)
}

#[test]
fn christoffel_coriolis_matches_rnea_and_hdot_minus_2c_is_skew() {
    let mut rng = Rng(19);
    for robot in [Robot::planar4(), spatial_chain(&mut Rng(23))] {
        let n = robot.dof();
        let mut ws = RobotData::new(&robot);
        for _ in 0..5 {
            let q = rng.joints(n, -2.5, 2.5);
            let qdot = rng.joints(n, -2.0, 2.0);
            let dh: Vec<_> = (0..n).map(|k| dmass(&robot, &q, k)).collect();
            // C_ij = Σ_k 1/2 (∂H_ij/∂q_k + ∂H_ik/∂q_j - ∂H_jk/∂q_i) qd_k (Christoffel symbols)
            let c = nalgebra::DMatrix::from_fn(n, n, |i, j| {
                (0..n)
                    .map(|k| 0.5 * (dh[k][(i, j)] + dh[j][(i, k)] - dh[i][(j, k)]) * qdot[k])
                    .sum::<f64>()
            });
            let hdot = (0..n).fold(nalgebra::DMatrix::zeros(n, n), |acc, k| {
                acc + &dh[k] * qdot[k]
            });
            let s = &hdot - 2.0 * &c;
            let scale = hdot.amax().max(1e-12);
            assert!(
                (&s + s.transpose()).amax() < 1e-7 * scale,
                "H-dot - 2C not skew"
            );
            // the velocity part of the RNEA bias equals C q-dot
            kinematics::forward_kinematics(&robot, &mut ws, &q);
            let h = inverse_dynamics(&robot, &mut ws, &qdot, None, false);
            let cq = &c * nalgebra::DVector::from_column_slice(&qdot);
            for i in 0..n {
                assert!(
                    (h[i] - cq[i]).abs() < 1e-7 * (1.0 + cq.amax()),
                    "{h:?} vs {cq}"
                );
            }
        }
    }
}

#[test]
fn jacobian_and_jdot_qdot_match_finite_differences() {
    let mut rng = Rng(29);
    let robot = spatial_chain(&mut Rng(31));
    let n = robot.dof();
    let mut ws = RobotData::new(&robot);
    let tool_at = |ws: &mut RobotData, q: &JointVector| {
        kinematics::forward_kinematics(&robot, ws, q);
        ws.tool
    };
    for _ in 0..5 {
        let q = rng.joints(n, -2.0, 2.0);
        let qdot = rng.joints(n, -2.0, 2.0);
        let eps = 1e-6;
        kinematics::forward_kinematics(&robot, &mut ws, &q);
        let jac = ws.jac.clone();
        let acc = kinematics::jdot_qdot(&ws, &qdot);
        for k in 0..n {
            let (mut qp, mut qm) = (q, q);
            qp[k] += eps;
            qm[k] -= eps;
            let fd = (tool_at(&mut ws, &qp) - tool_at(&mut ws, &qm)) / (2.0 * eps);
            assert!((fd - jac[k]).norm() < 1e-8);
        }
        // d/dt (J q-dot) along q(t) = q + t qdot
        let vel = |ws: &mut RobotData, s: f64| {
            kinematics::forward_kinematics(&robot, ws, &q.add_scaled(s, &qdot));
            ws.jac
                .iter()
                .zip(qdot.iter())
                .fold(Vector3::zeros(), |a, (c, w)| a + c * *w)
        };
        let fd = (vel(&mut ws, eps) - vel(&mut ws, -eps)) / (2.0 * eps);
        assert!(
            (fd - acc).norm() < 1e-7 * (1.0 + acc.norm()),
            "{fd} vs {acc}"
        );
    }
}

/// Runs `robot` for `horizon` seconds from `(q0, qd0)` under eq. 2 with the given gains (k = 0
/// and zero damping: no torque) and returns the record.
fn free_run(
    robot: &Robot,
    q0: JointVector,
    damping: JointVector,
    dt: f64,
    horizon: f64,
) -> TrialRecord {
    let law = FeedbackLaw {
        gains: TaskGains {
            k: 0.0,
            zeta0: 0.0,
            zeta1: 0.0,
        },
        damping,
        gravity_compensation: false,
    };
    let motion = Arc::new(TimedPath {
        path: taskilc::Lissajous {
            center: Vector3::new(0.0, 0.40, 0.0),
            amplitude: Vector2::new(0.075, 0.10),
            harmonics: Vector2::new(1.0, 2.0),
        },
        timing: Timing::MinJerk,
        duration: 1.0,
    });
    let samples = (horizon / dt).round() as usize + 1;
    let mut sim = Simulator::new(SimulatorSetup {
        max_joint_speed: 1e3,
        ..SimulatorSetup::new(robot.clone(), law, motion, q0, (dt, samples))
    })
    .unwrap();
    let mut rec = TrialRecord::new(samples, robot.dof());
    sim.run_trial(
        1,
        &vec![Vector3::zeros(); samples],
        &vec![0.0; samples],
        &mut rec,
    )
    .unwrap();
    rec
}

fn energy(robot: &Robot, ws: &mut RobotData, q: &[f64], qdot: &[f64]) -> f64 {
    kinematics::forward_kinematics(robot, ws, q);
    mass_matrix(robot, ws);
    kinetic_energy(ws, qdot) + dynamics::potential_energy(robot, ws)
}

#[test]
fn energy_is_conserved_without_torque() {
    // the two-link arm swinging under gravity from rest, 5 s
    let robot = vertical_two_link();
    let mut ws = RobotData::new(&robot);
    let drift = |dt: f64, ws: &mut RobotData| {
        let rec = free_run(
            &robot,
            JointVector::from_slice(&[0.3, 0.5]),
            JointVector::zeros(2),
            dt,
            5.0,
        );
        let e0 = energy(&robot, ws, rec.q_at(0), rec.qdot_at(0));
        let swing = (0..rec.len())
            .map(|k| rec.qdot_at(k)[0].abs())
            .fold(0.0, f64::max);
        assert!(swing > 1.0, "the arm should swing, max speed {swing}");
        (0..rec.len())
            .map(|k| (energy(&robot, ws, rec.q_at(k), rec.qdot_at(k)) - e0).abs())
            .fold(0.0, f64::max)
    };
    // the energy exchanged in the swing is about (m1 lc1 + m2 l1) g * 0.5 m ~ 2.7 J
    let (d1, d2) = (drift(1e-3, &mut ws), drift(5e-4, &mut ws));
    eprintln!("energy drift over 5 s: {d1:.3e} J at dt = 1 ms, {d2:.3e} J at 0.5 ms");
    assert!(d1 < 1e-6, "energy drift {d1:.3e} J at dt = 1 ms");
    // and what drift there is is the integrator's: it falls with dt like dt^4
    assert!(
        d2 < d1 / 8.0,
        "drift {d1:.3e} J at 1 ms, {d2:.3e} J at 0.5 ms"
    );
}

#[test]
fn power_balance_with_joint_damping() {
    // E(t) - E(0) = -∫ Σ c_i qd_i² dt: damping is the only non-conservative force
    let c = JointVector::from_slice(&[0.05, 0.02]);
    power_balance(&vertical_two_link(), c, &c);
}

/// Runs `robot` freely from rest at (0.3, 0.5) rad for 3 s under the law's joint damping
/// `law_damping`, and checks E(t) - E(0) = -∫ Σ c_i qd_i² dt with `c` all the damping there is.
fn power_balance(robot: &Robot, law_damping: JointVector, c: &[f64]) {
    let mut ws = RobotData::new(robot);
    let dt = 1e-3;
    let rec = free_run(
        robot,
        JointVector::from_slice(&[0.3, 0.5]),
        law_damping,
        dt,
        3.0,
    );
    let e0 = energy(robot, &mut ws, rec.q_at(0), rec.qdot_at(0));
    let p = |k: usize| -> f64 { (0..2).map(|i| c[i] * rec.qdot_at(k)[i].powi(2)).sum() };
    // Simpson's rule over pairs of steps, so that quadrature error (~dt^4) stays below the check
    let mut dissipated = 0.0;
    let mut worst = 0.0_f64;
    for k in (2..rec.len()).step_by(2) {
        dissipated += dt / 3.0 * (p(k - 2) + 4.0 * p(k - 1) + p(k));
        let e = energy(robot, &mut ws, rec.q_at(k), rec.qdot_at(k));
        worst = worst.max((e0 - e - dissipated).abs());
    }
    assert!(
        worst < 1e-8,
        "power balance off by {worst:.3e} J (dissipated {dissipated:.4} J)"
    );
    assert!(
        dissipated > 0.1,
        "damping should take out energy: {dissipated}"
    );
}

#[test]
fn the_robots_own_damping_and_armature_close_the_power_balance() {
    // the same balance with the damping in the robot (MuJoCo's joint damping) rather than the
    // controller, and rotor inertia on H's diagonal: E = ½ q̇ᵀ (H + A) q̇ + V
    let (a, c) = ([0.03, 0.01], [0.05, 0.02]);
    let robot = vertical_two_link()
        .with_armature(a)
        .unwrap()
        .with_joint_damping(c)
        .unwrap();
    power_balance(&robot, JointVector::zeros(2), &c);
    let mut ws = RobotData::new(&robot);
    // H gains exactly the armature on its diagonal, nothing elsewhere
    let bare = vertical_two_link();
    let mut wb = RobotData::new(&bare);
    for (r, w) in [(&robot, &mut ws), (&bare, &mut wb)] {
        kinematics::forward_kinematics(r, w, &[0.3, -0.7]);
        mass_matrix(r, w);
    }
    for (i, a_i) in a.iter().enumerate() {
        for j in 0..2 {
            let extra = if i == j { *a_i } else { 0.0 };
            assert_eq!(ws.mass_matrix(i, j), wb.mass_matrix(i, j) + extra);
        }
    }
    // and inverse dynamics includes A q̈ while the bias torques do not include D q̇
    let (qd, qdd) = ([0.4, -1.1], [2.0, 0.5]);
    let t_arm = inverse_dynamics(&robot, &mut ws, &qd, Some(&qdd), true);
    let t_bare = inverse_dynamics(&bare, &mut wb, &qd, Some(&qdd), true);
    for i in 0..2 {
        assert!((t_arm[i] - t_bare[i] - a[i] * qdd[i]).abs() < 1e-14);
    }
    let (h_arm, h_bare) = (
        bias_torques(&robot, &mut ws, &qd),
        bias_torques(&bare, &mut wb, &qd),
    );
    assert_eq!(h_arm[0], h_bare[0]);
}

#[test]
fn a_rotor_on_a_single_joint_slows_it_as_its_inertia_says() {
    // one link about z, no gravity, a constant torque from rest: q = u t² / (2 (I + m r² + a))
    let (m, r, iz, a, u) = (1.5, 0.2, 0.01, 0.04, 0.3);
    let robot = Robot::planar("one", &[0.4], &[r], &[m], &[iz])
        .unwrap()
        .with_armature([a])
        .unwrap();
    let mut ws = RobotData::new(&robot);
    kinematics::forward_kinematics(&robot, &mut ws, &[0.2]);
    let qdd = dynamics::forward_dynamics(&robot, &mut ws, &[0.0], &[u]).unwrap();
    let expected = u / (iz + m * r * r + a);
    assert!(
        (qdd[0] - expected).abs() < 1e-15 * expected,
        "{} vs {expected}",
        qdd[0]
    );
    // refused: a negative or non-finite armature, a list of the wrong length
    let bare = Robot::planar("one", &[0.4], &[r], &[m], &[iz]).unwrap();
    assert!(bare.clone().with_armature([-0.1]).is_err());
    assert!(bare.clone().with_joint_damping([f64::NAN]).is_err());
    assert!(bare.with_armature([0.1, 0.2]).is_err());
}

#[test]
fn rk4_error_falls_sixteen_fold_when_dt_halves() {
    // trial 1 of a Lissajous experiment, state at t = 3 s against a fine reference
    let exp = common::planar_experiment();
    let final_state = |dt: f64| {
        let mut e = exp.clone();
        e.dt = dt;
        let rec = common::nth_trial(&e, 1);
        let k = rec.len() - 1;
        (
            JointVector::from_slice(rec.q_at(k)),
            JointVector::from_slice(rec.qdot_at(k)),
        )
    };
    let reference = final_state(1.0 / 32000.0);
    let err = |dt: f64| {
        let (q, qdot) = final_state(dt);
        (0..4)
            .map(|i| (q[i] - reference.0[i]).abs() + 0.1 * (qdot[i] - reference.1[i]).abs())
            .fold(0.0, f64::max)
    };
    // (dt = 2 ms is beyond RK4's stability limit for the light last link under its damping c_4)
    let (e4, e2, e1) = (err(1e-3), err(5e-4), err(2.5e-4));
    let (r1, r2) = (e4 / e2, e2 / e1);
    eprintln!("RK4 errors {e4:.3e} {e2:.3e} {e1:.3e}, ratios {r1:.2} {r2:.2}");
    assert!(
        (12.0..20.0).contains(&r1) && (12.0..20.0).contains(&r2),
        "ratios {r1:.2} {r2:.2} (errors {e4:.2e} {e2:.2e} {e1:.2e})"
    );
}

#[test]
fn planar_specialisation_agrees_with_the_general_algorithms() {
    let fast = Robot::planar4();
    let general = Robot::planar4().without_planar_specialisation();
    assert!(fast.is_planar_z() && !general.is_planar_z());
    let (mut wf, mut wg) = (RobotData::new(&fast), RobotData::new(&general));
    let mut rng = Rng(37);
    for _ in 0..50 {
        let q = rng.joints(4, -3.1, 3.1);
        let qdot = rng.joints(4, -5.0, 5.0);
        let qddot = rng.joints(4, -20.0, 20.0);
        kinematics::forward_kinematics(&fast, &mut wf, &q);
        kinematics::forward_kinematics(&general, &mut wg, &q);
        assert!((wf.tool - wg.tool).norm() < 1e-15);
        mass_matrix(&fast, &mut wf);
        mass_matrix(&general, &mut wg);
        for k in 0..16 {
            assert!((wf.mass[k] - wg.mass[k]).abs() < 1e-14, "H differs");
        }
        let tf = inverse_dynamics(&fast, &mut wf, &qdot, Some(&qddot), true);
        let tg = inverse_dynamics(&general, &mut wg, &qdot, Some(&qddot), true);
        for i in 0..4 {
            assert!(
                (tf[i] - tg[i]).abs() < 1e-12 * (1.0 + tg[i].abs()),
                "{tf:?} vs {tg:?}"
            );
        }
    }
}

#[test]
fn fused_planar_trial_agrees_with_the_general_path() {
    // the fused planar kernel of the simulator against the spatial algorithms, a whole trial
    let fast = common::planar_experiment();
    let mut general = fast.clone();
    general.robot = Robot::planar4().without_planar_specialisation();
    let auto = taskilc::KernelChoice::Auto;
    let (a, ka) = common::nth_trial_with(&fast, 2, auto);
    let (b, kb) = common::nth_trial_with(&general, 2, auto);
    assert_eq!(ka, taskilc::Kernel::Planar { joints: 4 });
    assert_eq!(kb, taskilc::Kernel::Spatial { joints: 4 });
    let dx =
        a.x.iter()
            .zip(&b.x)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max);
    let du =
        a.u.iter()
            .zip(&b.u)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
    eprintln!("fused planar vs general: |dx| <= {dx:.3e} m, |du| <= {du:.3e} N m over trial 2");
    assert!(dx < 1e-10 && du < 1e-9, "{dx:e} {du:e}");
}
