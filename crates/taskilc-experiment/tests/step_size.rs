//! Step-size safety: the closed loop's stable RK4 step along the path, the substeps "auto"
//! chooses from it, and the refusal of a step that would blow up.

mod common;

use taskilc::sim::step_size::Substeps;
use taskilc::{Experiment, JointVector, Robot};

/// The learner's substeps for `e`, and the last trial's RMS error after `trials` trials.
fn run(e: &Experiment, trials: usize) -> (usize, f64, f64) {
    let mut learner = e.learner().unwrap();
    let m = learner.simulator().substeps();
    let mut rec = learner.new_record();
    let first = learner.run_trial(&mut rec).unwrap().rms_error_m;
    let mut last = first;
    for _ in 1..trials {
        last = learner.run_trial(&mut rec).unwrap().rms_error_m;
    }
    (m, first, last)
}

#[test]
fn the_papers_arm_is_stable_to_2_05_ms_and_auto_adds_no_substeps_at_1_ms() {
    for name in taskilc_experiment::presets::NAMES {
        let e = common::paper(name);
        let (s, along) = (e.stable_step(&e.q0), e.stable_step_along_path());
        eprintln!(
            "{name}: stable step {:.4} ms at q(0), {:.4} ms along the path, stiffest mode {:.1} 1/s",
            s.limit_s * 1e3,
            along.limit_s * 1e3,
            s.stiffest_per_s
        );
        assert!(
            along.limit_s > 1e-3 / taskilc::sim::step_size::AUTO_MARGIN,
            "{name}"
        );
        // auto is one substep, and the numbers are those of the plain step
        let mut fixed = e.clone();
        fixed.substeps = Substeps::Fixed(1);
        let (a, b) = (common::nth_trial(&e, 2), common::nth_trial(&fixed, 2));
        assert_eq!(e.learner().unwrap().simulator().substeps(), 1, "{name}");
        assert_eq!(a, b, "{name}");
    }
    // 2.05 ms at q(0), below 2 ms on the way: which is why a 2 ms step blows up
    let lissajous = common::paper("lissajous");
    let s = lissajous.stable_step(&lissajous.q0);
    assert!((s.limit_s - 2.05e-3).abs() < 0.01e-3, "{}", s.limit_s);
    assert!(lissajous.stable_step_along_path().limit_s < 2e-3);
}

#[test]
fn the_papers_arm_at_2_ms_converges_with_auto_substeps_and_is_refused_without() {
    let mut e = common::paper("lissajous");
    e.dt = 2e-3;
    let (m, first, last) = run(&e, 10);
    assert_eq!(m, 2);
    eprintln!("dt = 2 ms, 2 substeps: rms {first:.4e} m -> {last:.4e} m");
    assert!(last < first / 10.0, "{first} -> {last}");
    // the same numbers as dt = 1 ms sampled every other step? no: v_n lives on the 2 ms grid;
    // but the error at trial 10 is that of the 1 ms run to within a few per cent
    let (_, _, last_1ms) = run(&common::paper("lissajous"), 10);
    assert!((last / last_1ms - 1.0).abs() < 0.2, "{last} vs {last_1ms}");

    e.substeps = Substeps::Fixed(1);
    let err = e.validate().unwrap_err();
    assert_eq!(err.path, "simulation.substeps");
    let text = err.to_string();
    assert!(
        text.contains("2.0000 ms is beyond the closed loop's stable step of 1.99")
            && text.contains("(here 2)"),
        "{text}"
    );
}

#[test]
fn a_six_link_arm_at_1_ms_converges_with_auto_substeps() {
    // the paper's arm with its forearm split in three light links: the last one stiff
    let robot = Robot::planar(
        "planar6",
        &[0.28, 0.28, 0.06, 0.05, 0.04, 0.035],
        &[0.14, 0.14, 0.03, 0.025, 0.02, 0.0175],
        &[1.407, 1.078, 0.14, 0.10, 0.06, 0.03],
        &[9.758e-3, 7.370e-3, 6e-5, 3e-5, 1.2e-5, 4e-6],
    )
    .unwrap();
    let mut e = common::paper("lissajous");
    e.name = "planar6".into();
    e.robot = robot;
    // start on x_d(0) = (0.075, 0.40): the paper's first two joints, the rest folded a little
    e.q0 = JointVector::from_degrees(&[21.02, 75.4754, 30.0, 20.0, 15.0, 10.0]);
    e.q0 = e.start_on_path().expect("x_d(0) is reachable");
    let s = e.stable_step_along_path();
    eprintln!(
        "planar6: stable step {:.4} ms along the path, stiffest mode {:.1} 1/s",
        s.limit_s * 1e3,
        s.stiffest_per_s
    );
    assert!(s.limit_s < 1e-3, "the test needs an arm unstable at 1 ms");
    let (m, first, last) = run(&e, 10);
    eprintln!("planar6 at 1 ms, {m} substeps: rms {first:.4e} m -> {last:.4e} m");
    assert!(m >= 2);
    assert!(last < first / 5.0, "{first} -> {last}");
    // and with one step per sample it is refused, not run into garbage
    e.substeps = Substeps::Fixed(1);
    assert_eq!(e.validate().unwrap_err().path, "simulation.substeps");
}
