//! The real-robot controller and learning from logs, against the simulator: the controller's
//! torque at a sample equals the torque the simulated digital controller held there, and
//! learning from a trial's log gives the learner's next feedforward.

mod common;

use nalgebra::Vector3;
use taskilc::online::controller::{ControlError, SafetyLimits};
use taskilc::online::logs::TrialLog;
use taskilc::{Experiment, JointVector, TrialRecord};
use taskilc_experiment::{Override, Source};

fn with(name: &str, sets: &[&str]) -> Experiment {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Source::preset(name).unwrap().load(&o).unwrap().experiment
}

/// The trial's log as a robot would write it: t, q, q-dot (and λ with contact).
fn log_of(rec: &TrialRecord, contact: bool) -> TrialLog {
    TrialLog {
        t: rec.t.clone(),
        q: rec.q.clone(),
        qdot: rec.qdot.clone(),
        lambda: contact.then(|| rec.lambda.clone()),
        ..TrialLog::default()
    }
}

/// Runs three trials; after each, replays its samples through the controller (given the
/// feedforward the trial used) and learns from its log. Returns the largest torque difference
/// and the largest feedforward difference from the simulator's.
fn replay(exp: &Experiment) -> (f64, f64) {
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    let mut ctrl = exp.controller().unwrap();
    let dof = exp.robot.dof();
    let contact = exp.contact.is_some();
    let (mut du, mut dv) = (0.0_f64, 0.0_f64);
    let mut tau = vec![0.0; dof];
    for trial in 1..=3 {
        let (v, sigma) = (
            learner.feedforward().to_vec(),
            learner.force_correction().to_vec(),
        );
        learner.run_trial(&mut rec).unwrap();
        ctrl.set_feedforward(&v, &sigma).unwrap();
        // the controller's samples (every grid sample without a rate); the simulator holds
        // the torque in between
        let period = (ctrl.period_s() / exp.dt).round() as usize;
        for k in (0..rec.len()).step_by(period) {
            let (q, qdot) = (rec.q_at(k), rec.qdot_at(k));
            ctrl.torque(k as f64 * exp.dt, q, qdot, &mut tau).unwrap();
            for (a, b) in tau.iter().zip(rec.u_at(k)) {
                du = du.max((a - b).abs());
            }
        }
        let learned = exp
            .learn_from_log(&log_of(&rec, contact), &v, &sigma, trial)
            .unwrap();
        for (a, b) in learned.v.iter().zip(learner.feedforward()) {
            dv = dv.max((a - b).norm());
        }
        for (a, b) in learned.sigma.iter().zip(learner.force_correction()) {
            dv = dv.max((a - b).abs());
        }
        assert_eq!(learned.metrics.trial, trial);
        assert!(learned.metrics.max_torque_nm.is_nan());
    }
    (du, dv)
}

#[test]
fn the_controller_is_the_simulated_digital_controller() {
    // a 1 kHz digital controller: the held torque at each sample is the controller's, to the bit
    for (name, sets) in [
        ("rate-1000", &[][..]),
        ("handwriting-circle", &["control.rate_hz=1000"][..]),
        ("arm7-circle", &["control.rate_hz=1000"][..]),
        ("rate-slow-gains", &[][..]),
    ] {
        let exp = with(name, sets);
        let (du, dv) = replay(&exp);
        assert_eq!(du, 0.0, "{name}: torque differs by {du:e} N m");
        assert_eq!(dv, 0.0, "{name}: learned feedforward differs by {dv:e} N");
    }
}

#[test]
fn the_controller_is_eq_2_of_the_continuous_simulation() {
    // the ideal world's torque is evaluated by the fused kernels, in another order
    for name in ["lissajous", "handwriting-circle"] {
        let (du, dv) = replay(&common::paper(name));
        assert!(du < 1e-12, "{name}: torque differs by {du:e} N m");
        assert!(
            dv < 1e-12,
            "{name}: learned feedforward differs by {dv:e} N"
        );
    }
}

#[test]
fn between_grid_samples_and_past_the_end() {
    let exp = with("rate-1000", &[]);
    let mut ctrl = exp.controller().unwrap();
    let samples = ctrl.samples();
    let v: Vec<Vector3<f64>> = (0..samples)
        .map(|k| Vector3::new(k as f64, -2.0 * k as f64, 0.0))
        .collect();
    ctrl.set_feedforward(&v, &[]).unwrap();
    let q = exp.q0.to_vec();
    let z = vec![0.0; 4];
    let (mut a, mut b, mut mid) = (vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]);
    // the torque is affine in v: halfway between two samples it is the mean, x_d aside; at a
    // standstill posture the x_d part differs, so compare with the same x_d by a constant path
    ctrl.torque(0.5, &q, &z, &mut a).unwrap();
    ctrl.torque(0.5 + exp.dt, &q, &z, &mut b).unwrap();
    ctrl.torque(0.5 + 0.5 * exp.dt, &q, &z, &mut mid).unwrap();
    for i in 0..4 {
        let mean = 0.5 * (a[i] + b[i]);
        assert!(
            (mid[i] - mean).abs() < 1e-6 * (1.0 + mean.abs()),
            "joint {i}"
        );
    }
    // past the grid: the last sample's
    let end = (samples - 1) as f64 * exp.dt;
    ctrl.torque(end, &q, &z, &mut a).unwrap();
    ctrl.torque(end + 10.0, &q, &z, &mut b).unwrap();
    assert_eq!(a, b);
    // ticks are periods of the controller
    ctrl.torque_at_tick(1500, &q, &z, &mut a).unwrap();
    ctrl.torque(1.5, &q, &z, &mut b).unwrap();
    assert_eq!(a, b);
}

#[test]
fn bad_readings_give_an_error_and_zero_torque() {
    let exp = common::paper("lissajous");
    let mut ctrl = exp.controller().unwrap();
    let q = exp.q0.to_vec();
    let z = vec![0.0; 4];
    let mut tau = vec![1.0; 4];
    let e = ctrl.torque(0.0, &q[..3], &z, &mut tau).unwrap_err();
    assert_eq!(e.to_string(), "q has 3 entries, the robot has 4 joints");
    assert_eq!((e.code(), tau.clone()), (1, vec![0.0; 4]));
    let mut nan = q.clone();
    nan[2] = f64::NAN;
    tau.fill(1.0);
    let e = ctrl.torque(0.0, &nan, &z, &mut tau).unwrap_err();
    assert_eq!(e.to_string(), "q[3] = NaN is not finite");
    assert_eq!((e.code(), tau.clone()), (2, vec![0.0; 4]));
    let e = ctrl.torque(f64::INFINITY, &q, &z, &mut tau).unwrap_err();
    assert_eq!(e.code(), 2);
    let e = ctrl.torque(-1e-3, &q, &z, &mut tau).unwrap_err();
    assert_eq!(e.code(), 3);
    let mut short = vec![0.0; 3];
    assert_eq!(ctrl.torque(0.0, &q, &z, &mut short).unwrap_err().code(), 1);
    assert_eq!(short, vec![0.0; 3]);
    // huge but finite readings: a torque, no panic
    let big = vec![1e300; 4];
    let _ = ctrl.torque(1e300, &big, &big, &mut tau);
}

#[test]
fn safety_limits_clamp_and_latch() {
    let exp = common::paper("lissajous");
    let mut ctrl = exp.controller().unwrap();
    let z = vec![0.0; 4];
    let mut tau = vec![0.0; 4];
    // far from the path: a large error
    let mut q = exp.q0.to_vec();
    q[0] += 0.3;
    let free = ctrl.torque(0.0, &q, &z, &mut tau).unwrap();
    assert!(!free.clamped && free.error_m > 0.05);
    let unclamped = tau.clone();
    let limit = JointVector::from_slice(&[0.1, 0.1, 0.1, 0.1]);
    ctrl.set_limits(SafetyLimits {
        torque_nm: Some(limit),
        ..SafetyLimits::default()
    })
    .unwrap();
    assert!(ctrl.torque(0.0, &q, &z, &mut tau).unwrap().clamped);
    for (t, u) in tau.iter().zip(&unclamped) {
        assert_eq!(*t, u.clamp(-0.1, 0.1));
    }
    ctrl.set_limits(SafetyLimits {
        tracking_error_m: Some(0.05),
        ..SafetyLimits::default()
    })
    .unwrap();
    let e = ctrl.torque(0.25, &q, &z, &mut tau).unwrap_err();
    assert!(matches!(e, ControlError::Stopped { t: 0.25, .. }), "{e}");
    assert_eq!(tau, vec![0.0; 4]);
    // latched: even on the path it stays stopped until reset
    let on_path = exp.q0.to_vec();
    assert_eq!(ctrl.torque(0.0, &on_path, &z, &mut tau).unwrap_err(), e);
    ctrl.reset();
    assert!(ctrl.torque(0.0, &on_path, &z, &mut tau).is_ok());
    // refused limits
    for bad in [
        SafetyLimits {
            feedforward_n: Some(-1.0),
            ..SafetyLimits::default()
        },
        SafetyLimits {
            tracking_error_m: Some(f64::NAN),
            ..SafetyLimits::default()
        },
        SafetyLimits {
            torque_nm: Some(JointVector::from_slice(&[1.0, 1.0])),
            ..SafetyLimits::default()
        },
    ] {
        assert!(ctrl.set_limits(bad).is_err());
    }
}

#[test]
fn bad_logs_are_refused_by_name() {
    let exp = with("rate-1000", &[]);
    let rec = common::nth_trial(&exp, 1);
    let v = vec![Vector3::zeros(); exp.samples()];
    let good = log_of(&rec, false);
    assert!(exp.learn_from_log(&good, &v, &[], 1).is_ok());
    let refused = |log: TrialLog| {
        exp.learn_from_log(&log, &v, &[], 1)
            .unwrap_err()
            .to_string()
    };
    let mut short = good.clone();
    short.t.truncate(2500);
    assert!(
        refused(short).contains("log.t = 2500 samples: the experiment's grid has 3001 samples")
    );
    let mut off = good.clone();
    off.t[10] += 2e-5;
    let message = refused(off);
    assert!(message.starts_with("log.t[11] = 0.01002: does not match the experiment's grid: sample 11 is at 0.01 s, off by 2.000e-5 s"), "{message}");
    let mut nan = good.clone();
    nan.qdot[4 * 7 + 2] = f64::NAN;
    assert_eq!(refused(nan), "log.qdot3[8] = NaN: must be finite");
    let mut missing = good.clone();
    missing.q.truncate(100);
    assert!(refused(missing).starts_with("log.q = 100 values: must have 4 per sample"));
    // contact needs the force
    let hw = common::paper("handwriting-circle");
    let hw_rec = common::nth_trial(&hw, 1);
    let e = hw
        .learn_from_log(
            &log_of(&hw_rec, false),
            &vec![Vector3::zeros(); hw.samples()],
            &[],
            1,
        )
        .unwrap_err();
    assert!(e.to_string().starts_with("log.lambda_n: missing"), "{e}");
    // a feedforward of the wrong length
    let e = exp.learn_from_log(&good, &v[..10], &[], 1).unwrap_err();
    assert!(e.to_string().starts_with("feedforward = 10 samples"), "{e}");
}

#[test]
fn overflowing_readings_and_the_last_half_sample() {
    let exp = common::paper("lissajous");
    let mut ctrl = exp.controller().unwrap();
    let mut tau = vec![1.0; 4];
    // finite, but the torque overflows: an error and a zero torque, never a NaN
    let e = ctrl
        .torque(0.0, &exp.q0, &[1e308; 4], &mut tau)
        .unwrap_err();
    assert!(
        matches!(e, ControlError::NonFinite { what: "u", .. }),
        "{e}"
    );
    assert_eq!(tau, vec![0.0; 4]);
    // between the last two grid samples v is interpolated, not held
    let samples = ctrl.samples();
    let v: Vec<Vector3<f64>> = (0..samples)
        .map(|k| Vector3::new(k as f64, 0.0, 0.0))
        .collect();
    ctrl.set_feedforward(&v, &[]).unwrap();
    let (q, z) = (exp.q0.to_vec(), vec![0.0; 4]);
    let last = (samples - 1) as f64 * exp.dt;
    let (mut a, mut b, mut mid) = (vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]);
    ctrl.torque(last - exp.dt, &q, &z, &mut a).unwrap();
    ctrl.torque(last, &q, &z, &mut b).unwrap();
    ctrl.torque(last - 0.2 * exp.dt, &q, &z, &mut mid).unwrap();
    // v's part is linear in v; x_d is held still at the end, so the torque is too
    for i in 0..4 {
        let expected = a[i] + 0.8 * (b[i] - a[i]);
        assert!(
            (mid[i] - expected).abs() < 1e-9 * (1.0 + expected.abs()),
            "joint {i}: {} {expected}",
            mid[i]
        );
    }
}
