//! Learning on the paper's Lissajous experiment.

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
