//! The verdict over a run's trials, on made-up courses of the errors: every learned quantity
//! judged (the path, and with force learning the force error), a floor told from a growth, a
//! stopped run, the watch that notices a growth as it happens, and the held pen's one warning
//! about pulling on the paper. The shipped experiments that show each are run end to end in
//! `crates/taskilc-cli/tests/verdict.rs`.

use taskilc::record::{ContactMetrics, Watch};
use taskilc::{Stop, TrialMetrics, Verdict};

/// Trials with these path errors (m), and with these force errors (N) if any.
fn trials(path: &[f64], force: Option<&[f64]>) -> Vec<TrialMetrics> {
    (path.iter().enumerate())
        .map(|(i, &e)| TrialMetrics {
            trial: i + 1,
            rms_error_m: e,
            max_error_m: e,
            final_error_m: e,
            rms_velocity_error_mps: e,
            max_joint_speed_after_t_radps: 0.0,
            max_torque_nm: 0.0,
            saturation_s: None,
            measured: None,
            contact: force.map(|f| contact(f[i], 0.5)),
            limits: None,
            pen: None,
        })
        .collect()
}

fn contact(force_error: f64, min_lambda: f64) -> ContactMetrics {
    ContactMetrics {
        rms_force_error_n: force_error,
        max_constraint_violation_m: 0.0,
        min_joint_height_m: 0.03,
        min_lambda_n: min_lambda,
        min_lambda_t_s: 0.7,
        first_lift_off_t_s: (min_lambda < 0.0).then_some(0.6),
    }
}

/// `n` values from `from`, each `factor` times the one before.
fn geometric(from: f64, factor: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| from * factor.powi(i as i32)).collect()
}

#[test]
fn a_run_that_falls_to_the_last_trial_reads_as_before() {
    let m = trials(&geometric(2.316e-2, 0.7, 10), None);
    let v = Verdict::of(&m, false, None).unwrap();
    assert!(v.converged && v.path.converged && v.path.floor.is_none());
    assert_eq!((v.path.best_trial, v.path.growing_trials), (10, 0));
    // the wording of the verdict before floors and forces, to the byte
    assert_eq!(
        v.describe(),
        "learning converged: RMS error 2.316e-2 m at trial 1, 9.346e-4 m at trial 10 (24.8 times lower)"
    );
    // one trial says nothing about learning
    assert!(Verdict::of(&m[..1], false, None).is_none());
}

#[test]
fn a_fall_to_a_floor_held_to_parts_in_a_million_is_converged() {
    // 519-fold down to 4.458e-5 m by trial 28, then drifting up by 2e-6 a trial for 72
    // trials, each above the one before (as lissajous at dt = 10 ms does)
    let fall = (4.4578e-5_f64 / 2.313e-2).powf(1.0 / 27.0);
    let mut e = geometric(2.313e-2, fall, 28);
    e.extend(geometric(4.4578e-5 * 1.000_002, 1.000_002, 72));
    let m = trials(&e, None);
    let v = Verdict::of(&m, false, None).unwrap();
    assert!(!v.path.converged, "growing at the end: not the fall rule");
    let f = v.path.floor.expect("a floor");
    assert!(v.converged);
    assert_eq!(v.path.growing_trials, 72);
    assert!((f.value - e[27]).abs() < 1e-18 && f.trial == 28, "{f:?}");
    assert!((f.fall - e[0] / e[27]).abs() < 1e-9 && f.fall > 500.0);
    let text = v.describe();
    assert!(
        text.starts_with("learning converged to a floor: RMS error 2.313e-2 m at trial 1, floor 4.458e-5 m from trial 28 on ("),
        "{text}"
    );
    assert!(
        text.ends_with("4.458e-5 m at trial 100 (1.00 times the floor)"),
        "{text}"
    );
}

#[test]
fn a_run_that_grows_after_its_fall_has_no_floor() {
    // falls 34 000-fold for 68 trials, then grows 2.4-fold a trial
    let mut e = geometric(2.3e-2, 0.86, 68);
    let low = *e.last().unwrap();
    e.extend(geometric(low * 2.4, 2.4, 12));
    let v = Verdict::of(&trials(&e, None), false, None).unwrap();
    assert!(!v.converged && v.path.floor.is_none());
    assert_eq!((v.path.best_trial, v.path.growing_trials), (68, 12));
    assert!((v.path.growth_per_trial - 2.4).abs() < 1e-9);
    assert!(
        v.describe()
            .starts_with("learning did not converge: RMS error 2.300e-2 m at trial 1, least "),
        "{}",
        v.describe()
    );
    assert!(v.describe().ends_with(", growing over the last 12 trials)"));
}

#[test]
fn a_floor_needs_a_fall_a_narrow_band_and_no_sustained_growth() {
    let floor = |e: &[f64]| {
        Verdict::of(&trials(e, None), false, None)
            .unwrap()
            .path
            .floor
    };
    // the reference: a 100-fold fall, then five trials within 1 % of the least
    let mut held = geometric(1e-2, 0.6, 8);
    held.push(1e-4);
    held.extend([1.002e-4, 1.001e-4, 1.003e-4, 1.004e-4, 1.005e-4]);
    assert!(floor(&held).is_some());
    // a fall of only 5 times is no floor
    let mut shallow = vec![5e-4];
    shallow.extend([1e-4, 1.002e-4, 1.001e-4, 1.003e-4, 1.004e-4, 1.005e-4]);
    assert!(floor(&shallow).is_none());
    // leaving the band of 1.2 times the least
    let mut out = held.clone();
    out.push(1.25e-4);
    assert!(floor(&out).is_none());
    // inside the band but growing 4 % a trial: the last five grow 1.17-fold
    let mut drifting = geometric(1e-2, 0.6, 8);
    drifting.push(1e-4);
    drifting.extend(geometric(1.0e-4 * 1.04, 1.04, 4));
    assert!(drifting[8..].iter().all(|&x| x <= 1.2e-4));
    assert!(floor(&drifting).is_none());
    // fewer than five trials in the band (and growing, so that the fall rule fails)
    let mut short = geometric(1e-2, 0.6, 8);
    short.extend([1e-4, 1.001e-4, 1.002e-4, 1.003e-4]);
    let v = Verdict::of(&trials(&short, None), false, None).unwrap();
    assert!(!v.path.converged && v.path.floor.is_none());
    short.push(1.004e-4);
    assert!(floor(&short).is_some());
}

#[test]
fn with_force_learning_a_growing_force_error_is_not_converged() {
    // the path 1e5-fold lower while the force error grows 1.1-fold a trial
    let path = geometric(1.68e-2, 0.74, 40);
    let mut force = vec![0.2513, 0.2006];
    force.extend(geometric(0.2006 * 1.1, 1.1, 38));
    let m = trials(&path, Some(&force));
    let v = Verdict::of(&m, true, None).unwrap();
    assert!(v.path.converged && !v.converged);
    let f = v.unsettled_force().expect("the force error judged");
    assert_eq!((f.best_trial, f.growing_trials), (2, 38));
    assert!((f.growth_per_trial - 1.1).abs() < 1e-9);
    let text = v.describe();
    assert!(
        text.starts_with("learning did not converge: the force error grows: RMS force error 2.513e-1 N at trial 1, least 2.006e-1 N at trial 2, "),
        "{text}"
    );
    assert!(text.contains("growing 1.10-fold a trial over the last 38 trials); the path's RMS error 1.680e-2 m at trial 1, "), "{text}");
    // without force learning (Λ = 0) the force error is not a learned quantity
    let v = Verdict::of(&m, false, None).unwrap();
    assert!(v.converged && v.force.is_none());
    assert!(v.describe().starts_with("learning converged: "));
    // a force error that falls with the path leaves the verdict as the path's alone
    let falling = geometric(0.25, 0.7, 40);
    let v = Verdict::of(&trials(&path, Some(&falling)), true, None).unwrap();
    assert!(v.converged && v.unsettled_force().is_none());
    assert_eq!(
        v.describe(),
        Verdict::of(&trials(&path, None), false, None)
            .unwrap()
            .describe()
    );
}

#[test]
fn a_stopped_run_says_where_and_why_and_is_not_converged() {
    let stop = Stop {
        trial: 13,
        time_s: 0.559,
        reason: "q-dot of joint 4 = 1.2157e3 rad/s exceeds the runaway limit 1.0000e3 rad/s".into(),
    };
    let e = geometric(1e-2, 0.5, 12);
    let v = Verdict::of(&trials(&e, None), false, Some(stop.clone())).unwrap();
    assert!(!v.converged && v.path.converged);
    assert!(
        v.describe().starts_with("learning stopped in trial 13 at t = 0.5590 s: q-dot of joint 4 = 1.2157e3 rad/s exceeds the runaway limit 1.0000e3 rad/s; before it, RMS error 1.000e-2 m at trial 1, "),
        "{}",
        v.describe()
    );
    // one trial before the stop is enough to say so; none is not
    let v = Verdict::of(&trials(&e[..1], None), false, Some(stop.clone())).unwrap();
    assert!(
        v.describe()
            .ends_with("; before it, RMS error 1.000e-2 m in trial 1")
    );
    assert!(Verdict::of(&[], false, Some(stop)).is_none());
}

#[test]
fn the_watch_speaks_once_when_a_fallen_error_has_grown_three_trials_running() {
    let said = |path: &[f64], force: Option<&[f64]>| -> Vec<(usize, String)> {
        let mut w = Watch::new(force.is_some());
        (trials(path, force).iter())
            .flat_map(|m| w.push(m).into_iter().map(move |s| (m.trial, s)))
            .collect()
    };
    // falls for 68 trials, then grows 2.4-fold a trial: said in trial 71, once
    let mut e = geometric(2.3e-2, 0.86, 68);
    let low = *e.last().unwrap();
    e.extend(geometric(low * 2.4, 2.4, 12));
    let notes = said(&e, None);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert_eq!(notes[0].0, 71);
    assert!(
        notes[0]
            .1
            .starts_with("the RMS error has grown 3 trials running, 13.82-fold, to "),
        "{}",
        notes[0].1
    );
    // a floor that drifts up by parts in a million, or a run that never fell, says nothing
    let mut floor = geometric(2.3e-2, 0.8, 28);
    floor.extend(geometric(4.4578e-5, 1.000_002, 72));
    assert!(said(&floor, None).is_empty());
    assert!(said(&geometric(1e-2, 1.5, 10), None).is_empty());
    // noise: up three trials by less than twice
    let noisy = [1e-2, 1e-3, 0.9e-3, 1.1e-3, 1.3e-3, 1.5e-3, 0.8e-3, 1e-3];
    assert!(said(&noisy, None).is_empty());
    // the force error, watched with force learning
    let path = geometric(1.68e-2, 0.74, 12);
    let mut force = vec![0.2513, 0.2006];
    force.extend(geometric(0.2006 * 1.1, 1.1, 10));
    let notes = said(&path, Some(&force));
    assert_eq!(notes.len(), 1);
    assert_eq!(notes[0].0, 10, "{notes:?}");
    assert!(
        notes[0]
            .1
            .starts_with("the RMS force error has grown 8 trials running")
    );
}

#[test]
fn a_held_pen_pulling_on_the_paper_is_warned_about_once() {
    let mut m = trials(&geometric(1e-2, 0.5, 6), Some(&[0.3; 6]));
    assert!(TrialMetrics::negative_force_summary(&m).is_none());
    // one trial: its own warning, as before
    m[1].contact = Some(contact(0.3, -0.043));
    let one = TrialMetrics::negative_force_summary(&m).unwrap();
    assert_eq!(one, m[1].lift_off_warning().unwrap());
    assert!(
        one.starts_with(
            "trial 2: the contact force turns negative at t = 0.600 s (lowest -0.0430 N"
        )
    );
    // several: the first, how many, the lowest of all
    m[3].contact = Some(contact(0.3, -11.9207));
    m[4].contact = Some(contact(0.3, -2.5));
    let all = TrialMetrics::negative_force_summary(&m).unwrap();
    assert!(all.starts_with(&one), "{all}");
    assert!(
        all.ends_with("; it turns negative in 3 of 6 trials, lowest -11.9207 N in trial 4 at t = 0.700 s: a pen cannot pull the paper, so the held contact of eq. 25 is not physical there"),
        "{all}"
    );
}
