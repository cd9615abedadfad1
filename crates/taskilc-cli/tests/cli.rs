//! End-to-end tests of the `taskilc` binary: the default run, inspect, and bad input.

mod common;

use common::{edit, json, stderr, taskilc};
use std::path::Path;

#[test]
fn run_of_the_default_writes_summary_csvs_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    let o = taskilc(&["run", "--out", out.to_str().unwrap()], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("trial") && stdout.contains("rms error"),
        "{stdout}"
    );

    let s = json(&out.join("summary.json"));
    assert_eq!(s["experiment"], "lissajous");
    let trials = s["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 10);
    for (i, t) in trials.iter().enumerate() {
        assert_eq!(t["trial"], i + 1);
        for key in [
            "rms_error_m",
            "max_error_m",
            "final_error_m",
            "rms_velocity_error_mps",
            "max_joint_speed_after_T_radps",
        ] {
            let v = t[key].as_f64().unwrap_or_else(|| panic!("{key} missing"));
            assert!(v.is_finite() && v >= 0.0, "{key} = {v}");
        }
        assert!(t["max_error_m"].as_f64() >= t["rms_error_m"].as_f64());
    }
    let rms = |i: usize| trials[i]["rms_error_m"].as_f64().unwrap();
    assert!(
        rms(9) <= rms(0) / 10.0,
        "trial 1 {} trial 10 {}",
        rms(0),
        rms(9)
    );
    assert!(s["timing"]["simulate_s"].as_f64().unwrap() > 0.0);
    assert_eq!(s["condition"]["holds"], true);

    // one CSV per trial with the contract's columns and one row per grid sample
    for trial in 1..=10 {
        let text = std::fs::read_to_string(out.join(format!("trial-{trial:02}.csv"))).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "t,x,y,x_d,y_d,xdot,ydot,q1,q2,q3,q4,qdot1,qdot2,qdot3,qdot4,v_x,v_y,u1,u2,u3,u4"
        );
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 3001);
        let last: Vec<f64> = rows[3000].split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(last.len(), 21);
        assert!((last[0] - 3.0).abs() < 1e-12);
        // the CSV's own columns agree with the summary: final error from x, y, x_d, y_d
        let fe = ((last[1] - last[3]).powi(2) + (last[2] - last[4]).powi(2)).sqrt();
        let summary_fe = trials[trial - 1]["final_error_m"].as_f64().unwrap();
        assert!((fe - summary_fe).abs() < 1e-12 * (1.0 + summary_fe));
    }
    // the figures are real PNGs and SVGs of some size
    for stem in [
        "paths",
        "path-panels",
        "position",
        "velocity",
        "joints",
        "convergence",
    ] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert!(png.len() > 20_000, "{stem}.png only {} bytes", png.len());
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg"
        );
    }
    // nothing else left beside the output
    let siblings: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(siblings.len(), 1);
}

#[test]
fn a_task_with_z_writes_z_columns_and_two_projections() {
    let dir = tempfile::tempdir().unwrap();
    let out = taskilc(
        &["run", "arm7-circle", "--trials", "2", "--out", "o"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.path().join("o/trial-01.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,x,y,z,x_d,y_d,z_d,xdot,ydot,zdot,q1,"),
        "{header}"
    );
    assert!(header.contains(",qdot7,v_x,v_y,v_z,u1,"), "{header}");
    let summary = json(&dir.path().join("o/summary.json"));
    assert_eq!(summary["computed"]["q0_deg"].as_array().unwrap().len(), 7);
    let inspect = taskilc(&["inspect", "arm7-circle"], dir.path());
    let report: serde_json::Value = serde_json::from_slice(&inspect.stdout).unwrap();
    assert_eq!(report["task"], serde_json::json!(["x", "y", "z"]));
    assert_eq!(report["x0_m"].as_array().unwrap().len(), 3);
    assert_eq!(report["jacobian"].as_array().unwrap().len(), 3);
}

#[test]
fn a_broken_urdf_robot_is_refused_on_one_line_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let exp = include_str!("../../../experiments/arm7-circle.toml");
    std::fs::write(dir.path().join("arm.toml"), exp).unwrap();
    // no robots/ folder yet: the file is missing
    let out = taskilc(&["run", "arm.toml"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.starts_with("error: arm.toml: robot.file = \"robots/arm7.urdf\": cannot read the URDF file: no such file"),
        "{e}"
    );
    // a zero axis on a movable joint: the URDF file, the joint and the value
    std::fs::create_dir(dir.path().join("robots")).unwrap();
    let urdf = include_str!("../../../experiments/robots/arm7.urdf").replacen(
        "<axis xyz=\"0 1 0\"/>",
        "<axis xyz=\"0 0 0\"/>",
        1,
    );
    std::fs::write(dir.path().join("robots/arm7.urdf"), urdf).unwrap();
    let out = taskilc(&["run", "arm.toml", "--out", "o"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out).trim_end(),
        "error: robots/arm7.urdf: joint \"joint2\" = 0 0 0: a movable joint needs a non-zero axis"
    );
    assert!(!dir.path().join("o").exists());
}

#[test]
fn paths_previews_a_path_before_any_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let out = taskilc(&["paths", "write-ilc", "--out", "p"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        said.starts_with("write-ilc: text path, 0.2874 m long in 7.174 s"),
        "{said}"
    );
    for f in ["paths.png", "paths.svg"] {
        assert!(dir.path().join("p").join(f).exists(), "{f}");
    }
    // a path out of reach is refused before anything is drawn
    let out = taskilc(
        &[
            "paths",
            "waypoints",
            "--set",
            "motion.waypoints.points_m[3]=[0.9, 0.4]",
            "--out",
            "q",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("outside the arm's reach"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("q").exists());
}

#[test]
fn the_built_in_default_is_the_experiment_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/lissajous.toml");
    let a = taskilc(&["run", "--quiet", "--out", "a"], dir.path());
    let b = taskilc(
        &["run", file.to_str().unwrap(), "--quiet", "--out", "b"],
        dir.path(),
    );
    assert!(a.status.success() && b.status.success());
    let (sa, sb) = (
        json(&dir.path().join("a/summary.json")),
        json(&dir.path().join("b/summary.json")),
    );
    assert_eq!(sa["trials"], sb["trials"]);
    assert_eq!(sa["parameters"], sb["parameters"]);
    // and the CSVs are bit-identical: runs are reproducible
    for f in ["trial-01.csv", "trial-10.csv"] {
        assert_eq!(
            std::fs::read(dir.path().join("a").join(f)).unwrap(),
            std::fs::read(dir.path().join("b").join(f)).unwrap()
        );
    }
}

#[test]
fn default_output_folder_is_out_slash_name() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["run", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("out/lissajous/summary.json").is_file());
    // a second run replaces the first
    let o = taskilc(&["run", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let names: Vec<_> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("lissajous")]);
}

#[test]
fn a_state_that_blows_up_stops_the_run_with_trial_time_and_quantity() {
    // a runaway limit the motion itself exceeds: the trial stops where the joint passes it
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("unstable.toml");
    std::fs::write(
        &file,
        edit(
            "max_joint_speed_radps = 1000.0",
            "max_joint_speed_radps = 0.2",
        ),
    )
    .unwrap();
    let o = taskilc(&["run", file.to_str().unwrap(), "--out", "res"], dir.path());
    let err = stderr(&o);
    // exit code 3: a run that failed numerically, not bad input
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("unstable.toml") && err.contains("trial 1") && err.contains("t = "),
        "{err}"
    );
    assert!(err.contains("joint"), "{err}");
    assert!(!dir.path().join("res").exists());
}

#[test]
fn phi_outside_its_bound_is_warned_about_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("big-phi.toml");
    std::fs::write(
        &file,
        edit("phi = 8.0", "phi = 13.0").replace("trials = 10", "trials = 3"),
    )
    .unwrap();
    let o = taskilc(
        &["run", file.to_str().unwrap(), "--quiet", "--out", "res"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning") && err.contains("learning.phi = 13"),
        "{err}"
    );
    let s = json(&dir.path().join("res/summary.json"));
    assert_eq!(s["condition"]["holds"], false);
    assert!(s["warnings"][0].as_str().unwrap().contains("phi"));
}

#[test]
fn refuses_to_overwrite_a_folder_that_is_not_its_own() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("precious")).unwrap();
    std::fs::write(dir.path().join("precious/thesis.tex"), "x").unwrap();
    let o = taskilc(&["run", "--quiet", "--out", "precious"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(dir.path().join("precious/thesis.tex").is_file());
}

#[test]
fn built_in_experiments_are_the_experiment_files() {
    // `taskilc run NAME` runs the built-in experiment, which is the shipped file
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments");
    for name in ["triangle-pi", "handwriting-circle"] {
        let file = root.join(format!("{name}.toml"));
        let a = taskilc(
            &["run", name, "--quiet", "--trials", "2", "--out", "a"],
            dir.path(),
        );
        let b = taskilc(
            &[
                "run",
                file.to_str().unwrap(),
                "--quiet",
                "--trials",
                "2",
                "--out",
                "b",
            ],
            dir.path(),
        );
        assert!(a.status.success() && b.status.success(), "{}", stderr(&a));
        let (sa, sb) = (
            json(&dir.path().join("a/summary.json")),
            json(&dir.path().join("b/summary.json")),
        );
        assert_eq!(sa["trials"], sb["trials"], "{name}");
        assert_eq!(sa["trials"].as_array().unwrap().len(), 2);
        assert_eq!(sa["source"], format!("<built-in {name}>"));
    }
}

#[test]
fn overrides_change_the_run_and_are_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--trials",
            "3",
            "--set",
            "learning.phi=6",
            "--set",
            "control.zeta1=1.5",
            "--out",
            "res",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json(&dir.path().join("res/summary.json"));
    assert_eq!(s["trials"].as_array().unwrap().len(), 3);
    assert_eq!(s["condition"]["phi"], 6.0);
    assert_eq!(s["parameters"]["control.zeta1"], 1.5);
    assert_eq!(s["parameters"]["learning.trials"], 3);
    assert_eq!(
        s["overrides"],
        serde_json::json!(["learning.phi=6", "control.zeta1=1.5", "learning.trials=3"])
    );
    // an overridden value that is reconstructed in the paper is no longer marked so
    let reconstructed: Vec<&str> = s["reconstructed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        !reconstructed.contains(&"learning.phi"),
        "{reconstructed:?}"
    );
    assert!(!reconstructed.contains(&"control.zeta1"));
}

#[test]
fn learning_ends_with_a_verdict_and_the_gain_is_warned_about_by_its_sign() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["run", "--quiet", "--out", "good"], dir.path());
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("learning converged: RMS error"));
    let v = &json(&dir.path().join("good/summary.json"))["verdict"];
    assert_eq!(v["converged"], true);
    assert_eq!(v["best_trial"], 10);
    assert_eq!(v["growth"], 1.0);

    // anti-learning: the run finishes (exit 0) with a verdict that says so
    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--out",
            "anti",
            "--set",
            "learning.phi=-4",
            "--trials",
            "4",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("learning.phi = -4 is negative: anti-learning"),
        "{err}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("learning did not converge"), "{stdout}");
    let s = json(&dir.path().join("anti/summary.json"));
    assert_eq!(s["verdict"]["converged"], false);
    assert_eq!(s["verdict"]["best_trial"], 1);
    assert_eq!(s["verdict"]["growing_trials"], 3);
    assert!(s["warnings"][0].as_str().unwrap().contains("anti-learning"));

    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--out",
            "none",
            "--set",
            "learning.phi=0",
            "--trials",
            "2",
        ],
        dir.path(),
    );
    assert!(
        stderr(&o).contains("learning.phi = 0: no learning"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn output_goes_to_files_before_the_terminal_and_a_closed_stdout_is_quiet() {
    // `taskilc run | head -1`: stdout closed after the first line
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_taskilc"))
        .args(["run", "--quiet", "--out", "res"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before anything is printed
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(dir.path().join("res/summary.json").is_file());
    assert!(dir.path().join("res/trial-10.csv").is_file());

    // a folder that is not ours is refused before anything is simulated: this run would stop
    // (exit code 3) if it were simulated first
    std::fs::create_dir(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/notes.txt"), "x").unwrap();
    let o = taskilc(
        &[
            "run",
            "--out",
            "mine",
            "--set",
            "simulation.max_joint_speed_radps=0.2",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mine: exists and is not an earlier taskilc output"));
}

#[test]
fn a_step_beyond_the_stable_one_is_refused_and_auto_substeps_make_it_stable() {
    // dt = 4 ms: RK4 is unstable for the light last link under its damping c_4
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &[
            "run",
            "--set",
            "simulation.dt_s=0.004",
            "--set",
            "simulation.substeps=1",
        ],
        dir.path(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("simulation.substeps = 1: an RK4 step of dt / substeps = 4.0000 ms is beyond the closed loop's stable step of 1.99")
            && err.contains("use substeps = \"auto\" (here 3)"),
        "{err}"
    );
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
    // "auto" (the default) integrates each 4 ms sample in 3 steps, and learning converges
    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--set",
            "simulation.dt_s=0.004",
            "--out",
            "res",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json(&dir.path().join("res/summary.json"));
    assert_eq!(s["computed"]["substeps"], 3);
    assert_eq!(s["verdict"]["converged"], true);
    assert!(
        stderr(&o).contains("3 RK4 substeps per sample"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn records_are_streamed_and_chosen_with_records() {
    let dir = tempfile::tempdir().unwrap();
    let csvs = |sub: &str| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir.path().join(sub))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".csv"))
            .collect();
        v.sort();
        v
    };
    // 400 trials' CSVs would take about 0.5 GB: by default only the figure trials are written
    let o = taskilc(
        &["run", "--quiet", "--trials", "400", "--out", "many"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("wrote the CSVs of trials 1, 3 and 400 only"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        csvs("many"),
        ["trial-001.csv", "trial-003.csv", "trial-400.csv"]
    );
    let s = json(&dir.path().join("many/summary.json"));
    assert_eq!(s["trials"].as_array().unwrap().len(), 400);
    assert_eq!(s["records"]["written"], serde_json::json!([1, 3, 400]));
    assert!(
        s["records"]["note"]
            .as_str()
            .unwrap()
            .contains("--records all")
    );

    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--trials",
            "5",
            "--records",
            "2,last",
            "--out",
            "some",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(csvs("some"), ["trial-02.csv", "trial-05.csv"]);
    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--trials",
            "2",
            "--records",
            "none",
            "--out",
            "none",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(csvs("none").is_empty());
    assert!(dir.path().join("none/paths.png").is_file());
    for (bad, expect) in [
        ("0", "--records = 0: trial 0 is not one of the 10 trials"),
        ("1,x", "\"x\" is not a trial number"),
    ] {
        let o = taskilc(&["run", "--records", bad, "--out", "bad"], dir.path());
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains(expect), "{}", stderr(&o));
        assert!(!dir.path().join("bad").exists());
    }
}
