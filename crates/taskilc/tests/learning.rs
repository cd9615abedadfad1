//! Learning on the paper's Lissajous experiment.

use std::sync::Arc;
use taskilc::{PiType, paper};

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
    let rms = rms_per_trial(&paper::lissajous());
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
    let mut exp = paper::lissajous();
    exp.learning = Arc::new(PiType { phi: 8.0, psi: 4.0 });
    let rms = rms_per_trial(&exp);
    eprintln!("PI-type RMS per trial: {rms:.3?}");
    assert!(rms[9] <= rms[0] / 10.0);
}

#[test]
fn without_learning_the_error_stays() {
    // Φ = 0: every trial repeats the first, so convergence above is the learning law's doing
    let mut exp = paper::lissajous();
    exp.learning = Arc::new(taskilc::DType { phi: 0.0 });
    exp.trials = 3;
    let rms = rms_per_trial(&exp);
    assert_eq!(rms[0], rms[2]);
}

#[test]
fn every_trial_starts_from_the_same_posture_at_rest() {
    let exp = paper::lissajous();
    let records = exp.run(|_, _| {}).unwrap();
    for r in &records {
        assert_eq!(r.q_at(0), &exp.q0[..]);
        assert!(r.qd_at(0).iter().all(|w| *w == 0.0));
    }
}
