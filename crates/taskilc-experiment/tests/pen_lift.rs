//! The hand-writing robot writes a word with pen lifts (issue 17): the unilateral
//! contact switches on the path's schedule, touch-downs are plastic, the force is learned only
//! where the pen writes, and the word is learned.

mod common;

use taskilc::sim::PenEvent;

#[test]
fn the_word_is_learned_with_pen_lifts() {
    let exp = common::paper("handwriting-word");
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    let (mut first, mut last) = (None, None);
    let mut events = Vec::new();
    for trial in 1..=exp.trials {
        let m = learner.run_trial(&mut rec).unwrap();
        if trial == 1 {
            first = Some(m);
        }
        last = Some(m);
        events = learner.pen_events().to_vec();
        // the phases: on the paper where the schedule writes (once the pen is down), in flight
        // mid-travel, with no force there and the constraint held on the paper
        for k in 0..rec.len() {
            if rec.contact_phase[k] {
                assert!(
                    rec.phi[k].abs() < 1e-8,
                    "trial {trial}, sample {k}: drift {:e} m",
                    rec.phi[k]
                );
            } else {
                assert_eq!(rec.lambda[k], 0.0);
            }
        }
    }
    let (first, last) = (first.unwrap(), last.unwrap());
    let (c1, cn) = (first.contact.unwrap(), last.contact.unwrap());
    assert!(
        last.rms_error_m * 10.0 < first.rms_error_m,
        "{first:?} {last:?}"
    );
    assert!(
        cn.rms_force_error_n * 10.0 < c1.rms_force_error_n,
        "{c1:?} {cn:?}"
    );
    // the last trial: every lift-off planned, the force positive wherever the pen writes
    assert!(cn.min_lambda_n > 0.0 && cn.first_lift_off_t_s.is_none());
    let pen = last.pen.expect("a lifting pen's metrics");
    let pen1 = first.pen.unwrap();
    assert!(
        pen.rms_stroke_error_m * 10.0 < pen1.rms_stroke_error_m,
        "on the strokes: {pen1:?} {pen:?}"
    );
    assert_eq!(pen.unplanned_lift_offs, 0);
    assert!(pen.touch_downs >= exp.motion.travel_moves().len() && pen.impact_loss_j >= 0.0);
    assert!(
        first.pen.unwrap().max_delay_s > 0.1,
        "in trial 1 the pen is late for its strokes"
    );
    let touch_downs: Vec<_> = events
        .iter()
        .filter_map(|e| match e {
            PenEvent::TouchDown {
                energy_loss_j,
                delay_s,
                ..
            } => Some((*energy_loss_j, *delay_s)),
            _ => None,
        })
        .collect();
    let lift_offs: Vec<bool> = events
        .iter()
        .filter_map(|e| match e {
            PenEvent::LiftOff { planned, .. } => Some(*planned),
            _ => None,
        })
        .collect();
    let travels = exp.motion.travel_moves();
    assert!(
        lift_offs.iter().all(|p| *p),
        "an unplanned lift-off: {events:?}"
    );
    assert!(
        lift_offs.len() >= travels.len() && touch_downs.len() >= travels.len(),
        "{events:?}"
    );
    for (loss, _) in touch_downs {
        assert!(loss >= 0.0, "{loss} J");
    }
    // every stroke after a travel move has the pen on the paper within 50 ms of its start
    for (start, duration) in &travels {
        let k = ((start + duration + 0.05) / exp.dt).round() as usize;
        assert!(
            rec.contact_phase[k],
            "the pen is not down at t = {} s",
            k as f64 * exp.dt
        );
    }
    // mid-travel the pen is in the air at about the lift height
    let (start, duration) = exp.motion.travel_moves()[0];
    let k = ((start + 0.5 * duration) / exp.dt).round() as usize;
    assert!(!rec.contact_phase[k]);
    assert!((rec.phi[k] - 0.01).abs() < 2e-3, "{} m", rec.phi[k]);
}

#[test]
fn bad_lifts_are_refused() {
    let text = include_str!("../../../experiments/handwriting-word.toml");
    for (set, expected) in [
        (
            "contact.lift_m=0",
            "contact.lift_m = 0: must be positive and finite (m)",
        ),
        (
            "contact.lift_m=-0.01",
            "contact.lift_m = -0.01: must be positive and finite (m)",
        ),
        (
            "contact.lambda_d_n=0",
            "contact.lambda_d_n = 0: must be positive",
        ),
        (
            "motion.text.origin_m[3]=0.002",
            "motion = a stroke at t = 0 s: lies 2.000e-3 m above the paper",
        ),
        (
            "motion.text.origin_m[3]=-0.01",
            "motion = a stroke at t = 0 s: lies 1.000e-2 m below the paper",
        ),
        (
            "plant.mass_scale=1.1",
            "contact.lift_m = 0.01: cannot yet be combined with an imperfect world",
        ),
    ] {
        let o = taskilc_experiment::Override::parse(set).unwrap();
        let err = taskilc_experiment::parse_with(text, "word.toml", &[o])
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with(&format!("word.toml: {expected}")),
            "{set}: {err}"
        );
    }
    let no_z = text
        .replace(
            "coordinates = [\"x\", \"y\", \"z\"]",
            "coordinates = [\"x\", \"y\"]",
        )
        .replace(
            "origin_m = [-0.035, 0.17, 0.0]",
            "origin_m = [-0.035, 0.17]",
        );
    let err = taskilc_experiment::parse(&no_z, "word.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("word.toml: contact.lift_m = 0.01: needs z among the task's coordinates"),
        "{err}"
    );
}

#[test]
fn a_lifting_pen_is_not_taken_to_a_real_robot_yet() {
    // the controller and learning from logs would need the pen's contact phase
    let exp = common::paper("handwriting-word");
    let err = exp.controller().unwrap_err().to_string();
    assert!(
        err.starts_with(
            "contact.lift_m = 0.01: a pen that lifts between strokes is simulated only"
        ),
        "{err}"
    );
}
