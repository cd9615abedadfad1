//! The stable RK4 step with the pen held on the paper: the scan linearises the loop the
//! simulator integrates, eq. 24 under eq. 26 (the contact force, Baumgarte's stabilisation, the
//! projection after each step), not the free arm. Checked here against numbers computed apart
//! from the scan: the finite-difference Jacobian of the constrained accelerations, the
//! simulator's own RK4 step, and trials run with the refusal bypassed.

use nalgebra::{Complex, DMatrix, Vector3};
use std::sync::Arc;
use taskilc::control::{self, FeedbackLaw};
use taskilc::dynamics;
use taskilc::dynamics::constraint::{self, PointOnPlane, Stabilization};
use taskilc::experiment::ContactSetup;
use taskilc::kinematics::{self, RobotData};
use taskilc::motion::trajectory::DesiredMotion;
use taskilc::sim::step_size::{Integration, StableStep, Substeps};
use taskilc::sim::{Contact, Simulator, SimulatorSetup};
use taskilc::{Experiment, State, TrialRecord};
use taskilc_experiment::Override;

const CIRCLE: &str = include_str!("../../../experiments/handwriting-circle.toml");

/// The hand-writing circle with `sets` applied, validated as `taskilc run` validates it.
fn circle(sets: &[&str]) -> Result<taskilc_experiment::Loaded, taskilc_experiment::InputError> {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    taskilc_experiment::parse_with(CIRCLE, "handwriting-circle.toml", &o)
}

/// The reproduction of the report: gains that make the free arm's pen link stiff.
const STIFF_GAINS: [&str; 2] = ["control.k_npm=20", "control.zeta1=3"];

fn contact_of(e: &Experiment) -> ContactSetup {
    e.contact.expect("a constrained experiment")
}

/// The closed loop's accelerations q̈ at (q, q̇), computed from the library's pieces as the
/// modular kernel computes them (independently of the scan's matrices): eq. 2's torque toward
/// `target` at rest (v_n = 0, σ_n = 0), eq. 26's pressing force and g(q), the free dynamics and
/// eq. 24's constraint force with Baumgarte's terms.
fn accelerations(e: &Experiment, target: Vector3<f64>, q: &[f64], qdot: &[f64]) -> Vec<f64> {
    let c = contact_of(e);
    let robot = &e.robot;
    let n = robot.dof();
    let law: FeedbackLaw = e.feedback_law();
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    let (x, xdot) = (ws.task_position(), ws.task_velocity(qdot));
    let mut u = vec![0.0; n];
    law.torque(&ws, qdot, x - target, xdot, Vector3::zeros(), &mut u);
    let mut a = vec![0.0; n];
    c.constraint.gradient(&ws, &mut a);
    control::add_force_terms(&mut u, &a, c.lambda_d, 0.0);
    if law.gravity_compensation {
        let g = dynamics::gravity_torques(robot, &mut ws);
        for (u, g) in u.iter_mut().zip(g.iter()) {
            *u += g;
        }
    }
    let mut qddot = vec![0.0; n];
    dynamics::forward_dynamics_into(robot, &mut ws, qdot, &u, &mut qddot).unwrap();
    let mut y = vec![0.0; n];
    constraint::constrained_accelerations(
        &c.constraint,
        &c.stabilization,
        &ws,
        qdot,
        &mut qddot,
        &mut a,
        &mut y,
    )
    .unwrap();
    qddot
}

/// The central-difference Jacobian (2n × 2n) of the state derivative (q̇, q̈) at rest at `q`
/// on the paper, the arm held at x(q).
fn jacobian_at_rest(e: &Experiment, q: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    let mut ws = RobotData::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, q);
    let target = ws.task_position();
    let eps = 1e-6;
    let mut jac = DMatrix::zeros(2 * n, 2 * n);
    for col in 0..2 * n {
        let eval = |sign: f64| {
            let (mut qq, mut w) = (q.to_vec(), vec![0.0; n]);
            if col < n {
                qq[col] += sign * eps;
            } else {
                w[col - n] += sign * eps;
            }
            let acc = accelerations(e, target, &qq, &w);
            [w, acc].concat()
        };
        let (plus, minus) = (eval(1.0), eval(-1.0));
        for row in 0..2 * n {
            jac[(row, col)] = (plus[row] - minus[row]) / (2.0 * eps);
        }
    }
    jac
}

/// An orthonormal basis of the joint motions that keep the pen on the paper at q (n × (n-1)):
/// the unit eigenvectors of the projector I - Aᵀ A / |A|² (computed apart from the scan's).
fn paper_basis(e: &Experiment, q: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    let mut ws = RobotData::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, q);
    let mut a = vec![0.0; n];
    contact_of(e).constraint.gradient(&ws, &mut a);
    let a = DMatrix::from_row_slice(1, n, &a);
    let projector = DMatrix::identity(n, n) - a.transpose() * &a / a.norm_squared();
    let eig = projector.symmetric_eigen();
    let keep: Vec<usize> = (0..n).filter(|&i| eig.eigenvalues[i] > 0.5).collect();
    assert_eq!(keep.len(), n - 1);
    DMatrix::from_fn(n, n - 1, |r, c| eig.eigenvectors[(r, keep[c])])
}

/// The modes of the linearised loop on the paper alone: the Jacobian restricted to the motions
/// with A δq = 0 and A δq̇ = 0 (which it maps into themselves, the state at rest).
fn on_paper(jac: &DMatrix<f64>, basis: &DMatrix<f64>) -> DMatrix<f64> {
    let (n, m) = basis.shape();
    let mut t = DMatrix::zeros(2 * n, 2 * m);
    t.view_mut((0, 0), (n, m)).copy_from(basis);
    t.view_mut((n, m), (n, m)).copy_from(basis);
    t.transpose() * jac * t
}

fn eigenvalues(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    m.clone().complex_eigenvalues().iter().copied().collect()
}

/// |R(z)| for classical RK4, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24.
fn rk4_gain(z: Complex<f64>) -> f64 {
    (1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0).norm()
}

/// The stable step of the modes `eig` and the stiffest |λ|, by a dense scan of |R(λ h)| and a
/// bisection (the self-motion's zero modes, below 1e-6 of the stiffest, left out).
fn rk4_limit(eig: &[Complex<f64>]) -> StableStep {
    let stiffest = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut limit = f64::INFINITY;
    for l in eig.iter().filter(|l| l.norm() > 1e-6 * stiffest) {
        let top = 3.0 / l.norm();
        let Some(k) = (1..=20_000).find(|&k| rk4_gain(l * (top * k as f64 / 20_000.0)) > 1.0)
        else {
            continue;
        };
        let (mut lo, mut hi) = (top * (k - 1) as f64 / 20_000.0, top * k as f64 / 20_000.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if rk4_gain(l * mid) > 1.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        limit = limit.min(lo);
    }
    StableStep {
        limit_s: limit,
        stiffest_per_s: stiffest,
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// The scan at q against the finite-difference Jacobian: all of it without the projection after
/// each step (Baumgarte's modes included), its part on the paper with it.
fn check_against_jacobian(e: &Experiment, q: &[f64], what: &str) {
    let jac = jacobian_at_rest(e, q);
    let mut e = e.clone();
    for project in [false, true] {
        e.contact.as_mut().unwrap().project = project;
        let scan = e.stable_step(q);
        let modes = if project {
            eigenvalues(&on_paper(&jac, &paper_basis(&e, q)))
        } else {
            eigenvalues(&jac)
        };
        let fd = rk4_limit(&modes);
        eprintln!(
            "{what}, project {project}: scan {:.6} ms / {:.3} 1/s, Jacobian {:.6} ms / {:.3} 1/s",
            scan.limit_s * 1e3,
            scan.stiffest_per_s,
            fd.limit_s * 1e3,
            fd.stiffest_per_s
        );
        assert!(
            close(scan.limit_s, fd.limit_s, 1e-5),
            "{what}: {scan:?} vs {fd:?}"
        );
        assert!(
            close(scan.stiffest_per_s, fd.stiffest_per_s, 1e-5),
            "{what}: {scan:?} vs {fd:?}"
        );
    }
}

#[test]
fn the_scan_is_the_constrained_loops_jacobian_on_the_hand_writing_robot() {
    let e = circle(&STIFF_GAINS).unwrap().experiment;
    // q(0) and postures the first trial passes through, on the paper to 1e-11 m
    let record = trials(&e, 1).remove(0);
    let n = e.robot.dof();
    let mut postures = vec![e.q0.to_vec()];
    for k in [400, 900, 1500] {
        postures.push(record.q[k * n..(k + 1) * n].to_vec());
    }
    for (i, q) in postures.iter().enumerate() {
        check_against_jacobian(&e, q, &format!("k = 20, zeta1 = 3, posture {i}"));
    }
    // Baumgarte stiffer than the arm, underdamped and overdamped: its modes count without the
    // projection, and not with it
    for (omega, zeta) in [(2000.0, 0.5), (900.0, 3.0)] {
        let mut e = e.clone();
        e.contact.as_mut().unwrap().stabilization = Stabilization { omega, zeta };
        check_against_jacobian(&e, &postures[1], &format!("omega {omega}, zeta {zeta}"));
    }
}

#[test]
fn the_scan_is_the_constrained_loops_jacobian_on_a_seven_joint_arm_and_a_tilted_plane() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/arm7-circle.toml"
    );
    let mut e = taskilc_experiment::load(Some(std::path::Path::new(path)), &[])
        .unwrap()
        .experiment;
    // a plane tilted from the horizontal through the tool at q(0), pressed with 2 N
    let mut ws = RobotData::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, &e.q0);
    let normal = Vector3::new(0.3, -0.4, 1.0).normalize();
    e.contact = Some(ContactSetup {
        constraint: PointOnPlane {
            normal,
            offset: normal.dot(&ws.tool),
        },
        stabilization: Stabilization {
            omega: 300.0,
            zeta: 1.0,
        },
        lambda_d: 2.0,
        force_gain: 0.0,
        project: false,
        lift: None,
    });
    check_against_jacobian(&e, &e.q0, "arm7, tilted plane");
    e.contact.as_mut().unwrap().stabilization = Stabilization {
        omega: 5000.0,
        zeta: 0.2,
    };
    check_against_jacobian(&e, &e.q0, "arm7, omega 5000");
}

/// The records of the first `n` trials of `e` (learning between them), integrated as
/// `integration` says (unchecked: a refused step is run all the same).
fn trials_with(
    e: &Experiment,
    integration: Integration,
    n: usize,
) -> Result<Vec<TrialRecord>, taskilc::SimError> {
    let mut learner = e.learner_with(integration).unwrap();
    assert_eq!(learner.simulator().substeps(), integration.substeps);
    let mut rec = learner.new_record();
    (0..n)
        .map(|_| learner.run_trial(&mut rec).map(|_| rec.clone()))
        .collect()
}

/// [`trials_with`] as the experiment's check integrates it.
fn trials(e: &Experiment, n: usize) -> Vec<TrialRecord> {
    trials_with(e, e.check().unwrap(), n).unwrap()
}

/// `e` integrated by exactly `substeps` RK4 steps per sample, its check bypassed: the
/// integration "auto" finds, with the count replaced.
fn forced(e: &Experiment, substeps: usize) -> Integration {
    let mut auto = e.clone();
    auto.substeps = Substeps::Auto;
    Integration {
        substeps,
        ..auto.check().unwrap()
    }
}

/// The largest differences between two runs' trials: endpoint (m), joint angles (rad), contact
/// force (N), and the relative difference of their RMS errors.
fn differences(a: &[TrialRecord], b: &[TrialRecord], duration: f64) -> [f64; 4] {
    let most = |it: &mut dyn Iterator<Item = f64>| it.fold(0.0, f64::max);
    let mut worst = [0.0_f64; 4];
    for (a, b) in a.iter().zip(b) {
        assert_eq!(a.t.len(), b.t.len());
        let x = most(&mut a.x.iter().zip(&b.x).map(|(a, b)| (a - b).norm()));
        let q = most(&mut a.q.iter().zip(&b.q).map(|(a, b)| (a - b).abs()));
        let lambda = most(&mut a.lambda.iter().zip(&b.lambda).map(|(a, b)| (a - b).abs()));
        let (ra, rb) = (
            a.metrics(duration).rms_error_m,
            b.metrics(duration).rms_error_m,
        );
        let rms = ((ra - rb) / rb).abs();
        for (w, d) in worst.iter_mut().zip([x, q, lambda, rms]) {
            *w = w.max(d);
        }
    }
    worst
}

#[test]
fn the_stiffer_circle_runs_at_one_step_per_sample_and_agrees_with_two() {
    let sets = |m: &'static str| [STIFF_GAINS[0], STIFF_GAINS[1], m];
    let one = circle(&sets("simulation.substeps=1")).expect("accepted at one substep");
    let two = circle(&sets("simulation.substeps=2")).unwrap();
    let stable = one.integration.stable;
    // the free arm, the pen link pressing into the paper, would need 2 substeps
    let mut free = one.experiment.clone();
    free.contact = None;
    let free = free.stable_step_along_path();
    eprintln!(
        "k = 20, zeta1 = 3: stable step {:.4} ms (stiffest mode {:.1} 1/s) on the paper, {:.4} ms ({:.1} 1/s) for the free arm",
        stable.limit_s * 1e3,
        stable.stiffest_per_s,
        free.limit_s * 1e3,
        free.stiffest_per_s
    );
    assert!(free.limit_s < 1e-3 && stable.limit_s > 2e-3);
    assert_eq!(one.integration.substeps, 1);
    let mut auto = one.experiment.clone();
    auto.substeps = Substeps::Auto;
    assert_eq!(auto.check().unwrap().substeps, 1);
    let (a, b) = (trials(&one.experiment, 10), trials(&two.experiment, 10));
    let [x, q, lambda, rms] = differences(&a, &b, one.experiment.motion.duration());
    eprintln!(
        "one substep against two over 10 trials: endpoint {x:.2e} m, joints {q:.2e} rad, contact force {lambda:.2e} N, RMS error {rms:.2e} (relative)"
    );
    assert!(
        x < 1e-7 && q < 1e-6 && lambda < 1e-4 && rms < 1e-6,
        "{x} {q} {lambda} {rms}"
    );
}

#[test]
fn a_stiff_baumgarte_is_refused_and_blows_up_unless_every_step_is_projected() {
    let mut e = circle(&[]).unwrap().experiment;
    e.contact.as_mut().unwrap().stabilization = Stabilization {
        omega: 3000.0,
        zeta: 1.0,
    };
    e.substeps = Substeps::Fixed(1);
    // the error φ decays at -3000 1/s twice over: beyond RK4's 2.785 / 3000 = 0.93 ms
    let err = e.validate().unwrap_err();
    assert_eq!(err.path, "simulation.substeps");
    assert!(
        err.to_string().contains("stiffest mode 3000.0 1/s"),
        "{err}"
    );
    assert_eq!(forced(&e, 1).substeps, 1);
    let blown = trials_with(&e, forced(&e, 1), 1);
    eprintln!("omega = 3000 1/s at one substep, forced: {blown:?}");
    assert!(blown.is_err());
    // "auto" takes 2, which runs
    assert_eq!(forced(&e, 2).substeps, 2);
    let mut auto = e.clone();
    auto.substeps = Substeps::Auto;
    assert_eq!(auto.check().unwrap().substeps, 2);
    let rec = trials(&auto, 1).remove(0);
    let drift = rec.phi.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
    eprintln!("omega = 3000 1/s at two substeps: max |phi| {drift:.2e} m");
    assert!(drift < 1e-8, "{drift}");
    // projected after every step, the constraint error never lives through a step: accepted,
    // and stable: it runs, and converges to the trial of more substeps at fourth order (the
    // Baumgarte terms of the stages cost accuracy at ω h = 3, not stability)
    e.contact.as_mut().unwrap().project = true;
    let stable = e.check().expect("accepted when projected").stable;
    assert!(stable.limit_s > 2e-3, "{stable:?}");
    let substeps = |m: usize| {
        let mut e = e.clone();
        e.substeps = Substeps::Fixed(m);
        trials(&e, 1)
    };
    let (one, two, four) = (substeps(1), substeps(2), substeps(4));
    let duration = e.motion.duration();
    let [x1, ..] = differences(&one, &four, duration);
    let [x2, ..] = differences(&two, &four, duration);
    eprintln!(
        "omega = 3000 1/s projected: endpoint {x1:.2e} m from 4 substeps at 1 substep, {x2:.2e} m at 2"
    );
    assert!(x1 < 1e-4 && x1 > 8.0 * x2, "{x1} {x2}");
    assert!(one[0].phi.iter().all(|p| p.abs() < 1e-12));
}

#[test]
fn a_step_beyond_the_constrained_limit_is_refused_and_blows_up() {
    let stable = circle(&[]).unwrap().integration.stable;
    eprintln!(
        "the circle on the paper: stable step {:.4} ms, stiffest mode {:.1} 1/s",
        stable.limit_s * 1e3,
        stable.stiffest_per_s
    );
    // 3.75 ms, 800 samples over the 3 s: beyond it
    let err = circle(&["simulation.dt_s=0.00375", "simulation.substeps=1"]).unwrap_err();
    assert!(
        err.to_string().contains("simulation.substeps") && err.to_string().contains("blow up"),
        "{err}"
    );
    let mut e = circle(&["simulation.dt_s=0.00375"]).unwrap().experiment;
    e.substeps = Substeps::Fixed(1);
    let blown = trials_with(&e, forced(&e, 1), 1);
    eprintln!("dt = 3.75 ms at one substep, forced: {blown:?}");
    assert!(blown.is_err());
    // 3 ms, within it, runs and learns
    let ok = circle(&["simulation.dt_s=0.003", "simulation.substeps=1"]).expect("accepted");
    let recs = trials(&ok.experiment, 10);
    let rms = |r: &TrialRecord| r.metrics(2.0).rms_error_m;
    assert!(rms(&recs[9]) < rms(&recs[0]) / 10.0);
}

/// A desired motion that holds still at one point.
#[derive(Debug)]
struct Still(Vector3<f64>);

impl DesiredMotion for Still {
    fn desired(&self, _t: f64) -> (Vector3<f64>, Vector3<f64>) {
        (self.0, Vector3::zeros())
    }
    fn duration(&self) -> f64 {
        1.0
    }
}

/// The spectral radius of the simulator's RK4 step of length `h` (one step, projected after it
/// as the experiment says), linearised by central differences at rest at q(0), the arm held there.
fn step_radius(e: &Experiment, h: f64) -> f64 {
    let c = contact_of(e);
    let n = e.robot.dof();
    let mut ws = RobotData::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, &e.q0);
    let setup = SimulatorSetup {
        contact: Some(Contact {
            constraint: c.constraint,
            stabilization: c.stabilization,
            lambda_d: c.lambda_d,
            project: c.project,
        }),
        ..SimulatorSetup::new(
            e.robot.clone(),
            e.feedback_law(),
            Arc::new(Still(ws.task_position())),
            e.q0,
            (h, 8),
        )
    };
    let mut sim = Simulator::new(setup).unwrap();
    let eps = 1e-7;
    let mut map = DMatrix::zeros(2 * n, 2 * n);
    for col in 0..2 * n {
        let mut step = |sign: f64| {
            let mut s = State::at_rest(e.q0);
            if col < n {
                s.q[col] += sign * eps;
            } else {
                s.qdot[col - n] += sign * eps;
            }
            sim.step(
                0.0,
                &mut s,
                (Vector3::zeros(), 0.0),
                (Vector3::zeros(), 0.0),
            )
            .unwrap();
            [s.q.to_vec(), s.qdot.to_vec()].concat()
        };
        let (plus, minus) = (step(1.0), step(-1.0));
        for row in 0..2 * n {
            map[(row, col)] = (plus[row] - minus[row]) / (2.0 * eps);
        }
    }
    eigenvalues(&map)
        .iter()
        .map(|m| m.norm())
        .fold(0.0, f64::max)
}

#[test]
fn the_simulators_step_is_stable_to_the_scans_limit_and_not_beyond() {
    let base = circle(&STIFF_GAINS).unwrap().experiment;
    let baumgarte = Stabilization {
        omega: 2000.0,
        zeta: 0.5,
    };
    for (stabilization, project) in [
        (None, false),
        (Some(baumgarte), false),
        (Some(baumgarte), true),
    ] {
        let mut e = base.clone();
        let c = e.contact.as_mut().unwrap();
        c.stabilization = stabilization.unwrap_or(c.stabilization);
        c.project = project;
        let h = e.stable_step(&e.q0).limit_s;
        let (inside, beyond) = (step_radius(&e, 0.99 * h), step_radius(&e, 1.01 * h));
        eprintln!(
            "{:?}, project {project}: scan {:.4} ms; the step's spectral radius {inside:.8} at 0.99 of it, {beyond:.6} at 1.01",
            contact_of(&e).stabilization,
            h * 1e3
        );
        assert!(inside <= 1.0 + 1e-6 && beyond > 1.0 + 1e-3);
    }
}

#[test]
fn a_pen_that_lifts_counts_the_paper_on_its_strokes_and_the_free_arm_in_flight() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/handwriting-word.toml"
    );
    let word = |sets: &[&str]| {
        let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        taskilc_experiment::load(Some(std::path::Path::new(path)), &o)
    };
    // as written: the free arm in flight is the stiffest, as before
    let e = word(&[]).unwrap().experiment;
    let along = e.stable_step_along_path();
    let mut free = e.clone();
    free.contact = None;
    assert_eq!(along, free.stable_step_along_path());
    // Baumgarte at 3000 1/s on the strokes: refused at one substep (the free arm's scan let it
    // run into a runaway), and it does blow up; "auto" takes two
    let stiff = [
        "contact.stabilization_omega_radps=3000",
        "simulation.substeps=1",
    ];
    let err = word(&stiff).unwrap_err().to_string();
    assert!(err.contains("stiffest mode 3000.0 1/s"), "{err}");
    let mut e = word(&stiff[..1]).unwrap().experiment;
    e.substeps = Substeps::Fixed(1);
    assert!(trials_with(&e, forced(&e, 1), 1).is_err());
    e.substeps = Substeps::Auto;
    assert_eq!(e.check().unwrap().substeps, 2);
}
