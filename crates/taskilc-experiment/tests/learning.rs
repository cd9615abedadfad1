//! Learning on the paper's Lissajous experiment; metrics-only records against full ones.

mod common;

use std::sync::Arc;
use taskilc::PiType;

fn rms_per_trial(exp: &taskilc::Experiment) -> Vec<f64> {
    let t = exp.motion.duration();
    exp.run(|_, _| {})
        .unwrap()
        .iter()
        .map(|r| r.metrics(t).rms_error_m)
        .collect()
}

#[test]
fn d_type_learning_cuts_the_error_tenfold_in_ten_trials() {
    let rms = rms_per_trial(&common::paper("lissajous"));
    eprintln!("D-type RMS per trial: {rms:.3?}");
    assert_eq!(rms.len(), 10);
    assert!(
        rms[9] <= rms[0] / 10.0,
        "trial 1 {:.3e} m, trial 10 {:.3e} m",
        rms[0],
        rms[9]
    );
    // trial 1 is pure feedback: its error is several millimetres, not a numerical accident
    assert!(rms[0] > 5e-3);
}

#[test]
fn pi_type_learning_converges_too() {
    let mut exp = common::paper("lissajous");
    exp.learning = Arc::new(PiType { phi: 8.0, psi: 4.0 });
    let rms = rms_per_trial(&exp);
    eprintln!("PI-type RMS per trial: {rms:.3?}");
    assert!(rms[9] <= rms[0] / 10.0);
}

#[test]
fn without_learning_the_error_stays() {
    // Φ = 0: every trial repeats the first, so convergence above is the learning law's doing
    let mut exp = common::paper("lissajous");
    exp.learning = Arc::new(taskilc::DType { phi: 0.0 });
    exp.trials = 3;
    let rms = rms_per_trial(&exp);
    assert_eq!(rms[0], rms[2]);
}

#[test]
fn every_trial_starts_from_the_same_posture_at_rest() {
    let exp = common::paper("lissajous");
    let records = exp.run(|_, _| {}).unwrap();
    for r in &records {
        assert_eq!(r.q_at(0), &exp.q0[..]);
        assert!(r.qdot_at(0).iter().all(|w| *w == 0.0));
    }
}

fn metrics(exp: &taskilc::Experiment) -> Vec<taskilc::TrialMetrics> {
    let t = exp.motion.duration();
    exp.run(|_, _| {})
        .unwrap()
        .iter()
        .map(|r| r.metrics(t))
        .collect()
}

#[test]
fn every_section_iii_experiment_converges_tenfold() {
    for exp in [
        common::paper("lissajous"),
        common::paper("lissajous-posture2"),
        common::paper("triangle"),
        common::paper("triangle-pi"),
    ] {
        let m = metrics(&exp);
        eprintln!(
            "{}: trial 1 {:.3e} m, trial 10 {:.3e} m ({:.1}x)",
            exp.name,
            m[0].rms_error_m,
            m[9].rms_error_m,
            m[0].rms_error_m / m[9].rms_error_m
        );
        assert!(m[9].rms_error_m <= m[0].rms_error_m / 10.0, "{}", exp.name);
    }
}

#[test]
fn pi_type_approaches_faster_than_d_type_on_the_triangle() {
    // Fig. 10 against Fig. 9: the same first trial, a smaller error by trial 3
    let (d, pi) = (
        metrics(&common::paper("triangle")),
        metrics(&common::paper("triangle-pi")),
    );
    eprintln!(
        "trial 3: D {:.3e} m, PI {:.3e} m",
        d[2].rms_error_m, pi[2].rms_error_m
    );
    assert_eq!(
        d[0].rms_error_m, pi[0].rms_error_m,
        "trial 1 is feedback only in both"
    );
    assert!(pi[2].rms_error_m < 0.75 * d[2].rms_error_m);
    assert!(pi[9].rms_error_m < d[9].rms_error_m);
}

/// Joints slower than this over the last 0.5 s of the hold count as at rest: 0.01 rad/s turns a
/// joint by 0.29 deg in that half second, which moves the endpoint by at most
/// 0.01 rad/s x 0.5 s x 0.745 m (the arm's reach) = 3.7 mm, while the joints move at over
/// 1 rad/s during the motion.
const AT_REST_RADPS: f64 = 0.01;

#[test]
fn no_self_motion_after_learning() {
    // Section III, Fig. 7: the joints still move after T at trials 1 and 3 (the endpoint is
    // still off and the feedback pulls it), and are at rest by trial 10
    let exp = common::paper("lissajous");
    let m = metrics(&exp);
    let speeds: Vec<f64> = m.iter().map(|m| m.max_joint_speed_after_t_radps).collect();
    eprintln!("lissajous, joint speed in the last 0.5 s: {speeds:.4?}");
    assert!(
        speeds[9] < AT_REST_RADPS,
        "trial 10: {:.3e} rad/s",
        speeds[9]
    );
    assert!(speeds[9] < speeds[0] && speeds[9] < speeds[2]);
    // and the joints do move during the motion, so the threshold is not trivially met
    let recs = exp.run(|_, _| {}).unwrap();
    let peak = (0..recs[9].len())
        .flat_map(|k| recs[9].qdot_at(k).to_vec())
        .fold(0.0_f64, |a, w| a.max(w.abs()));
    assert!(peak > 1.0, "peak joint speed {peak}");
}

// Metrics-only records (`Learner::new_metrics_record`, what sweeps write) against full ones: the
// same trials, metrics and learned signals, and the same kept signals, for a free planar arm,
// the hand-writing robot on its paper (λ, φ kept) and a URDF arm with joint limits (q kept); a
// full record where the simulator reads the record back (an imperfect world, a pen that
// lifts), and a metrics-only record refused there.

/// Runs `trials` trials of the preset `name` into a full record and into the learner's
/// metrics record, asserting the same results; returns whether the latter was metrics-only.
fn same_as_full(name: &str, trials: usize) -> bool {
    let exp = common::paper(name);
    let (mut full, mut lean) = (exp.learner().unwrap(), exp.learner().unwrap());
    let (mut a, mut b) = (full.new_record(), lean.new_metrics_record());
    for t in 1..=trials {
        let (ma, mb) = (
            full.run_trial(&mut a).unwrap(),
            lean.run_trial(&mut b).unwrap(),
        );
        assert_eq!(ma, mb, "{name}, trial {t}: metrics");
        assert!(
            full.feedforward() == lean.feedforward(),
            "{name}, trial {t}: v"
        );
        assert!(
            full.force_correction() == lean.force_correction(),
            "{name}, trial {t}: σ"
        );
        if b.is_full() {
            assert!(a == b, "{name}, trial {t}: records");
            continue;
        }
        let errors = a.t == b.t && a.dx == b.dx && a.dx_dot == b.dx_dot;
        let joints = a.qdot == b.qdot && a.u == b.u;
        let contact = a.lambda == b.lambda && a.phi == b.phi;
        let rest = a.min_joint_height == b.min_joint_height && a.pen_down == b.pen_down;
        let header = (a.trial, a.task, a.lambda_d) == (b.trial, b.task, b.lambda_d);
        assert!(
            errors && joints && contact && rest && header,
            "{name}, trial {t}: kept signals"
        );
        assert_eq!(
            b.q.is_empty(),
            exp.limits.is_none(),
            "{name}: q kept for limits"
        );
        assert!(b.q.is_empty() || a.q == b.q, "{name}, trial {t}: q");
        assert!(b.x.is_empty() && b.xdot_d.is_empty() && b.v.is_empty() && b.sigma.is_empty());
    }
    !b.is_full()
}

#[test]
fn metrics_only_records_learn_and_measure_as_full_ones() {
    assert!(same_as_full("lissajous", 3));
    assert!(same_as_full("handwriting-circle", 3));
    assert!(same_as_full("arm7-circle", 2));
    assert!(
        !same_as_full("noise", 2),
        "an imperfect world keeps every signal"
    );
    assert!(
        !same_as_full("handwriting-word", 2),
        "a lifting pen keeps every signal"
    );
}

#[test]
#[should_panic(expected = "metrics-only record")]
fn a_metrics_only_record_is_refused_in_an_imperfect_world() {
    let mut learner = common::paper("noise").learner().unwrap();
    let samples = learner.feedforward().len();
    let mut rec = taskilc::TrialRecord::for_metrics(samples, 4, false);
    let _ = learner.run_trial(&mut rec);
}
