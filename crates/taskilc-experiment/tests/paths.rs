//! Paths of one's own: waypoints and sampled paths from CSV files, built from experiment files.

use taskilc_experiment::{Files, InputError, Loaded, parse_in};

const LISSAJOUS: &str = include_str!("../../../experiments/lissajous.toml");

/// The Lissajous experiment with its `[motion]` replaced by `motion`, files in `dir`.
fn with_motion(motion: &str, dir: &std::path::Path) -> Result<Loaded, InputError> {
    let start = LISSAJOUS.find("[motion]").unwrap();
    let end = LISSAJOUS.find("[control]").unwrap();
    let text = format!("{}{motion}\n\n{}", &LISSAJOUS[..start], &LISSAJOUS[end..]);
    parse_in(&text, "paths.toml", &[], &Files::Dir(dir.into()))
}

#[test]
fn a_run_s_desired_path_read_back_from_csv_is_the_same_path() {
    let dir = tempfile::tempdir().unwrap();
    let lissajous = taskilc_experiment::preset("lissajous").unwrap().experiment;
    let mut learner = lissajous.learner().unwrap();
    let mut rec = learner.new_record();
    learner.run_trial(&mut rec).unwrap();
    // written as a run writes it: the shortest text that reads back to the same number
    let mut csv = String::from("t,x,y,x_d,y_d\n");
    for k in 0..rec.len() {
        let (x, xd) = (rec.x[k], rec.x_d[k]);
        csv.push_str(&format!(
            "{:?},{:?},{:?},{:?},{:?}\n",
            rec.t[k], x.x, x.y, xd.x, xd.y
        ));
    }
    std::fs::write(dir.path().join("run.csv"), csv).unwrap();
    let l = with_motion(
        "[motion]\nhold_s = 0.0\n\n[motion.csv]\nfile = \"run.csv\"\ncolumns = [\"t\", \"x_d\", \"y_d\"]",
        dir.path(),
    )
    .unwrap();
    let m = &l.experiment.motion;
    assert_eq!(m.duration(), *rec.t.last().unwrap());
    let mut worst: f64 = 0.0;
    for k in 0..rec.len() {
        worst = worst.max((m.desired(rec.t[k]).0 - rec.x_d[k]).amax());
    }
    assert!(worst <= 1e-12, "{worst:e}");
    // and it learns like the original
    let mut learner = l.experiment.learner().unwrap();
    let mut again = learner.new_record();
    let first = learner.run_trial(&mut again).unwrap().rms_error_m;
    assert!(
        (first - rec.metrics(2.0).rms_error_m).abs() < 1e-6,
        "{first}"
    );
}

#[test]
fn smooth_waypoints_pass_every_point_from_rest_to_rest() {
    let dir = tempfile::tempdir().unwrap();
    let l = with_motion(
        "[motion]\nhold_s = 1.0\n\n[motion.waypoints]\npoints_m = [[0.075, 0.40], [0.0, 0.45], [-0.06, 0.38], [0.0, 0.32]]\ntimes_s = [0.0, 0.8, 1.5, 2.5]",
        dir.path(),
    )
    .unwrap();
    let m = &l.experiment.motion;
    let pts = [[0.075, 0.40], [0.0, 0.45], [-0.06, 0.38], [0.0, 0.32]];
    for (t, p) in [0.0, 0.8, 1.5, 2.5].iter().zip(pts) {
        let (x, _) = m.desired(*t);
        assert!(
            (x.x - p[0]).abs() < 1e-15 && (x.y - p[1]).abs() < 1e-15,
            "{t}"
        );
    }
    assert_eq!(m.desired(0.0).1.norm(), 0.0);
    assert_eq!(m.desired(2.5).1.norm(), 0.0);
    assert!(m.desired(0.8).1.norm() > 0.01, "passes without stopping");
    // stopping at each instead: at rest at every point
    let l = with_motion(
        "[motion]\nhold_s = 1.0\n\n[motion.waypoints]\npoints_m = [[0.075, 0.40], [0.0, 0.45], [-0.06, 0.38], [0.0, 0.32]]\ntimes_s = [0.0, 0.8, 1.5, 2.5]\nsmooth = false",
        dir.path(),
    )
    .unwrap();
    for t in [0.8, 1.5] {
        assert!(l.experiment.motion.desired(t).1.norm() < 1e-15);
    }
    // the shipped experiment converges
    let l = parse_in(
        include_str!("../../../experiments/waypoints.toml"),
        "waypoints.toml",
        &[],
        &Files::BuiltIn,
    )
    .unwrap();
    let mut learner = l.experiment.learner().unwrap();
    let mut rec = learner.new_record();
    let rms: Vec<f64> = (0..10)
        .map(|_| learner.run_trial(&mut rec).unwrap().rms_error_m)
        .collect();
    eprintln!("waypoints RMS error per trial (m): {rms:?}");
    assert!(rms[9] < rms[0] / 20.0, "{rms:?}");
}

#[test]
fn bad_paths_are_refused_on_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
    write("late.csv", "t,x,y\n0.5,0.075,0.4\n1.0,0.07,0.41\n");
    write(
        "back.csv",
        "t,x,y\n0.0,0.075,0.4\n1.0,0.07,0.41\n0.9,0.07,0.42\n",
    );
    write("nan.csv", "t,x,y\n0.0,0.075,0.4\n1.0,NaN,0.41\n");
    write("noy.csv", "t,x,yy\n0.0,0.075,0.4\n1.0,0.07,0.41\n");
    let csv = |f: &str| format!("[motion]\nhold_s = 1.0\n\n[motion.csv]\nfile = \"{f}\"");
    let wp = |body: &str| format!("[motion]\nhold_s = 1.0\n\n[motion.waypoints]\n{body}");
    let cases = [
        (csv("late.csv"), "late.csv: row 2: t = 0.5 must be 0"),
        (
            csv("back.csv"),
            "back.csv: row 4: t = 0.9 is not after the row before it (1)",
        ),
        (csv("nan.csv"), "nan.csv: row 3: x = NaN is not finite"),
        (
            csv("noy.csv"),
            "noy.csv: header = t,x,yy: has no column \"y\"",
        ),
        (
            csv("none.csv"),
            "paths.toml: motion.csv.file = \"none.csv\": cannot read the path: no such file",
        ),
        (
            wp("points_m = [[0.075, 0.40], [0.0, 0.45]]"),
            "give either times_s (one per point) or speed_mps, not both",
        ),
        (
            wp("points_m = [[0.075, 0.40], [0.0, 0.45]]\ntimes_s = [0.0, 0.0]"),
            "motion.waypoints.times_s[2] = 0: must be after the time before it, 0",
        ),
        (
            wp("points_m = [[0.075, 0.40], [0.0, 0.45, 0.1]]\nspeed_mps = 0.1"),
            "motion.waypoints.points_m[2] = [0, 0.45, 0.1]: has 3 entries, the task has 2 coordinates",
        ),
        (
            wp("points_m = [[0.075, 0.40], [0.9, 0.45]]\nspeed_mps = 0.1"),
            "outside the arm's reach",
        ),
    ];
    for (motion, want) in cases {
        let e = with_motion(&motion, dir.path()).unwrap_err().to_string();
        assert!(e.contains(want), "{e}\n  wanted: {want}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

#[test]
fn the_arm_learns_to_write_ilc_and_unknown_characters_are_named() {
    let l = parse_in(
        include_str!("../../../experiments/write-ilc.toml"),
        "write-ilc.toml",
        &[],
        &Files::BuiltIn,
    )
    .unwrap();
    let motion = &l.experiment.motion;
    assert_eq!(motion.kind(), "text");
    // pen down on the strokes, up on the travel moves between them
    let samples: Vec<Option<bool>> = (0..=100)
        .map(|i| motion.pen_down(motion.duration() * i as f64 / 100.0))
        .collect();
    assert!(samples.contains(&Some(true)) && samples.contains(&Some(false)));
    let mut learner = l.experiment.learner().unwrap();
    let mut rec = learner.new_record();
    let rms: Vec<f64> = (0..30)
        .map(|_| learner.run_trial(&mut rec).unwrap().rms_error_m)
        .collect();
    eprintln!(
        "write-ilc RMS error, trials 1, 10, 20, 30 (m): {:?}",
        [rms[0], rms[9], rms[19], rms[29]]
    );
    assert!(rms[29] < 1e-3 && rms[29] < rms[0] / 100.0, "{rms:?}");
    let dir = tempfile::tempdir().unwrap();
    let e = with_motion(
        "[motion]\nhold_s = 1.0\n\n[motion.text]\ntext = \"Größe\"\nheight_m = 0.02\norigin_m = [0.05, 0.38]\nspeed_mps = 0.04",
        dir.path(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("motion.text.text = \"Größe\": the font has no glyph for 'ö', 'ß'"),
        "{e}"
    );
}

#[test]
fn the_handwriting_robot_writes_a_word_with_the_pen_on_the_paper() {
    let l = parse_in(
        include_str!("../../../experiments/handwriting-text.toml"),
        "handwriting-text.toml",
        &[],
        &Files::BuiltIn,
    )
    .unwrap();
    assert!(l.experiment.contact.is_some());
    let mut learner = l.experiment.learner().unwrap();
    let mut rec = learner.new_record();
    let m: Vec<taskilc::TrialMetrics> = (0..20)
        .map(|_| learner.run_trial(&mut rec).unwrap())
        .collect();
    let (first, last) = (&m[0], &m[19]);
    eprintln!(
        "handwriting-text RMS error {:.3e} -> {:.3e} m, force error {:.3e} -> {:.3e} N",
        first.rms_error_m,
        last.rms_error_m,
        first.contact.unwrap().rms_force_error_n,
        last.contact.unwrap().rms_force_error_n
    );
    assert!(last.rms_error_m < first.rms_error_m / 100.0);
    assert!(last.contact.unwrap().max_constraint_violation_m < 1e-9);
    assert!(
        last.contact.unwrap().min_lambda_n > 0.0,
        "the pen stays pressed"
    );
}

#[test]
fn the_arm_draws_a_leaf_from_an_svg_file() {
    let l = taskilc_experiment::preset("svg-drawing").unwrap();
    assert_eq!(l.experiment.motion.kind(), "svg");
    let mut learner = l.experiment.learner().unwrap();
    let mut rec = learner.new_record();
    let rms: Vec<f64> = (0..30)
        .map(|_| learner.run_trial(&mut rec).unwrap().rms_error_m)
        .collect();
    eprintln!(
        "svg-drawing RMS error, trials 1, 10, 30 (m): {:?}",
        [rms[0], rms[9], rms[29]]
    );
    assert!(rms[29] < 1e-3 && rms[29] < rms[0] / 100.0, "{rms:?}");
    // the drawing fills its box's height (taller than wide), centred across
    let (lo, hi) = rec.x_d.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
        (lo.min(p.y), hi.max(p.y))
    });
    assert!(
        (lo - 0.34).abs() < 1e-9 && (hi - 0.42).abs() < 1e-9,
        "{lo} {hi}"
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("empty.svg"),
        "<svg xmlns=\"http://www.w3.org/2000/svg\"/>",
    )
    .unwrap();
    let e = with_motion(
        "[motion]\nhold_s = 1.0\n\n[motion.svg]\nfile = \"empty.svg\"\nbox_m = [0.03, 0.34, 0.11, 0.42]\nspeed_mps = 0.04",
        dir.path(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.ends_with("empty.svg: has no path to draw"), "{e}");
}
