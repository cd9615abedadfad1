//! End-to-end tests of the `taskilc` binary: the default run, inspect, and bad input.

mod common;

use common::{EXPERIMENT, json, stderr, taskilc};
use std::path::{Path, PathBuf};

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
fn inspect_reports_the_start_posture() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["inspect"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["dof"], 4);
    let q0: Vec<f64> = serde_json::from_value(j["q0_rad"].clone()).unwrap();
    assert!((q0[0] - 21.02f64.to_radians()).abs() < 1e-12);
    let x0: Vec<f64> = serde_json::from_value(j["x0_m"].clone()).unwrap();
    assert!((x0[0] - 0.075).abs() < 1e-5 && (x0[1] - 0.40).abs() < 1e-5);
    let h: Vec<Vec<f64>> = serde_json::from_value(j["mass_matrix"].clone()).unwrap();
    assert!((h[0][0] - 0.2260).abs() < 1e-3 && (h[0][1] - h[1][0]).abs() < 1e-15);
    let jac: Vec<Vec<f64>> = serde_json::from_value(j["jacobian"].clone()).unwrap();
    assert_eq!((jac.len(), jac[0].len()), (2, 4));
    let bias: Vec<f64> = serde_json::from_value(j["bias_torque"].clone()).unwrap();
    assert!(
        bias.iter().all(|b| *b == 0.0),
        "at rest, no gravity: {bias:?}"
    );
    let c: Vec<f64> = serde_json::from_value(j["damping"].clone()).unwrap();
    assert!((c[0] - 0.862).abs() < 1e-3);
    assert_eq!(j["k"], 10.0);
    assert_eq!(j["zeta0"], 0.5);
    assert_eq!(j["zeta1"], 2.0);
    assert_eq!(j["phi"], 8.0);
    assert!((j["phi_bound"].as_f64().unwrap() - 4.0 * 10f64.sqrt()).abs() < 1e-12);
    assert_eq!(j["condition_holds"], true);
}

#[test]
fn inspect_at_a_given_state() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &["inspect", "--q", "0,90,0,0", "--qdot", "1,0,0,0"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let x0: Vec<f64> = serde_json::from_value(j["x0_m"].clone()).unwrap();
    // links 2-4 straight up from the tip of link 1
    assert!((x0[0] - 0.28).abs() < 1e-12 && (x0[1] - (0.28 + 0.095 + 0.09)).abs() < 1e-12);
    let bias: Vec<f64> = serde_json::from_value(j["bias_torque"].clone()).unwrap();
    assert!(
        bias[1].abs() > 1e-3,
        "centrifugal torque on joint 2 expected: {bias:?}"
    );
    let o = taskilc(&["inspect", "--q", "1,2,3"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).trim_end(),
        "error: <built-in lissajous>: --q = [1, 2, 3]: has 3 entries, the robot has 4 joints"
    );
    let o = taskilc(&["inspect", "--qdot", "0,nan,0,0"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).trim_end(),
        "error: <built-in lissajous>: --qdot[2] = NaN: must be finite"
    );
    // --qd is --qdot, and a usage error is one line
    let o = taskilc(&["inspect", "--qd", "0,1,0,0"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = taskilc(&["run", "--trials", "-1"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("invalid value '-1' for '--trials"),
        "{}",
        stderr(&o)
    );
}

/// Writes `text` as an experiment file, runs it, and checks the refusal: exit code 2, one
/// line naming the file and every `expect`ed fragment, no panic, nothing written.
fn refused(name: &str, text: &str, expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let o = taskilc(&["run", file.to_str().unwrap(), "--out", "res"], dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{name}: not one line: {err}"
    );
    assert!(
        err.contains(&format!("{name}.toml")),
        "{name}: file not named: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{name}: {e:?} not in: {err}");
    }
    assert!(
        !dir.path().join("res").exists(),
        "{name}: output left behind"
    );
    let left: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(left, vec![file], "{name}: stray files");
}

fn edit(from: &str, to: &str) -> String {
    assert!(EXPERIMENT.contains(from), "fixture line {from:?} not found");
    EXPERIMENT.replacen(from, to, 1)
}

#[test]
fn unknown_key_is_refused() {
    refused(
        "unknown-key",
        &edit("zeta0 = 0.5", "zeta0 = 0.5\nstiffnes = 3.0"),
        &["control", "stiffnes"],
    );
}

#[test]
fn missing_field_is_refused() {
    refused(
        "missing-field",
        &edit("zeta1 = 2.0", ""),
        &["control", "zeta1", "missing"],
    );
}

#[test]
fn wrong_type_is_refused() {
    refused(
        "wrong-type",
        &edit("k_npm = 10.0", "k_npm = \"ten\""),
        &["control.k_npm", "\"ten\""],
    );
}

#[test]
fn non_positive_mass_is_refused() {
    refused(
        "negative-mass",
        &edit("masses_kg = [1.407, 1.078,", "masses_kg = [1.407, -1.078,"),
        &["robot.masses_kg[2]", "-1.078", "positive"],
    );
}

#[test]
fn non_positive_length_is_refused() {
    refused(
        "zero-length",
        &edit("lengths_m = [0.28, 0.28,", "lengths_m = [0.28, 0.0,"),
        &["robot.lengths_m[2]", "= 0", "positive"],
    );
}

#[test]
fn non_positive_dt_is_refused() {
    refused(
        "zero-dt",
        &edit("dt_s = 0.001", "dt_s = 0.0"),
        &["simulation.dt_s", "= 0", "positive"],
    );
}

#[test]
fn non_positive_gain_is_refused() {
    refused(
        "negative-k",
        &edit("k_npm = 10.0", "k_npm = -10.0"),
        &["control.k_npm", "-10", "positive"],
    );
    refused(
        "zero-zeta1",
        &edit("zeta1 = 2.0", "zeta1 = 0.0"),
        &["control.zeta1", "positive"],
    );
}

#[test]
fn dt_that_does_not_divide_the_horizon_is_refused() {
    refused(
        "odd-dt",
        &edit("dt_s = 0.001", "dt_s = 0.0007"),
        &["simulation.dt_s", "0.0007", "divide"],
    );
}

#[test]
fn q0_of_the_wrong_length_is_refused() {
    refused(
        "short-q0",
        &edit(
            "q0_deg = [21.02, 75.4754, 44.1896, 64.8724]",
            "q0_deg = [21.02, 75.4754, 44.1896]",
        ),
        &["initial.q0_deg", "3 entries", "4 joints"],
    );
}

#[test]
fn unreachable_path_is_refused() {
    refused(
        "far-path",
        &edit("center_m = [0.0, 0.40]", "center_m = [0.0, 0.90]"),
        &["motion.lissajous", "reach"],
    );
}

#[test]
fn polyline_with_one_vertex_is_refused() {
    let tri = include_str!("../../../experiments/triangle.toml");
    let text = tri.replace(
        "vertices_m = [[0.10, 0.40], [0.00, 0.573], [-0.10, 0.40], [0.10, 0.40]]",
        "vertices_m = [[0.10, 0.40]]",
    );
    assert_ne!(text, tri);
    refused(
        "one-vertex",
        &text,
        &["motion.polyline.vertices_m", "at least two"],
    );
}

#[test]
fn negative_dwell_is_refused() {
    let tri = include_str!("../../../experiments/triangle.toml");
    let text = tri.replace("dwell_s = 0.5", "dwell_s = -0.5");
    assert_ne!(text, tri);
    refused(
        "negative-dwell",
        &text,
        &["motion.polyline.dwell_s", "-0.5"],
    );
}

#[test]
fn vertex_out_of_reach_is_refused_before_simulating() {
    let tri = include_str!("../../../experiments/triangle.toml");
    let text = tri.replace("[0.00, 0.573]", "[0.00, 0.80]");
    assert_ne!(text, tri);
    refused(
        "far-vertex",
        &text,
        &["motion.polyline.vertices_m[2]", "reach"],
    );
}

#[test]
fn provenance_naming_no_parameter_is_refused() {
    refused(
        "bad-provenance",
        &edit(
            "reconstructed = [\"control.zeta1\"",
            "reconstructed = [\"control.zeta9\"",
        ),
        &["provenance.reconstructed[1]", "control.zeta9"],
    );
}

#[test]
fn malformed_toml_is_refused() {
    refused("malformed", &edit("[control]", "[control"), &["line"]);
}

#[test]
fn missing_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["run", "nonexistent.toml", "--out", "res"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("nonexistent.toml") && err.trim_end().lines().count() == 1,
        "{err}"
    );
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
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

#[test]
fn a_mistyped_experiment_name_lists_the_built_in_ones() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["run", "lisajous"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("lisajous: cannot read the experiment file: no such file, nor a built-in experiment (lissajous, "), "{err}");
}

#[test]
fn a_file_error_keeps_its_line_under_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, edit("k_npm = 10.0", "k_npm = \"ten\"")).unwrap();
    let o = taskilc(
        &["run", file.to_str().unwrap(), "--set", "learning.phi=6"],
        dir.path(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("control.k_npm = \"ten\"") && err.contains("(line "),
        "{err}"
    );
}

#[test]
fn bad_overrides_are_refused_like_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    for (args, expect) in [
        (&["--set", "learning.phi=abc"][..], "learning.phi = \"abc\""),
        (&["--set", "learning.phi"][..], "PATH=VALUE"),
        (&["--set", "initial.q0_deg[9]=1"][..], "has 4 entries"),
        (
            &["--set", "control.stiffness=3"][..],
            "unknown field `stiffness`",
        ),
        (
            &["--set", "simulation.dt_s=1e-9"][..],
            "simulation.dt_s = 0.000000001",
        ),
        (
            &["--set", "learning.trials=1000000000000"][..],
            "limit of 1000000 trials",
        ),
        (
            &["--set", "initial.q0_deg[2]=nan"][..],
            "initial.q0_deg[2] = NaN: must be finite",
        ),
        (
            &["--trials", "0"][..],
            "learning.trials = 0: must be at least 1",
        ),
    ] {
        let mut all = vec!["run", "--quiet", "--out", "res"];
        all.extend_from_slice(args);
        let o = taskilc(&all, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {expect:?} not in {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!dir.path().join("res").exists());
    }
}

const HANDWRITING: &str = include_str!("../../../experiments/handwriting-circle.toml");

fn edit_hw(from: &str, to: &str) -> String {
    assert!(
        HANDWRITING.contains(from),
        "fixture line {from:?} not found"
    );
    HANDWRITING.replacen(from, to, 1)
}

#[test]
fn handwriting_run_reports_contact_fields_and_lift_off() {
    let dir = tempfile::tempdir().unwrap();
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/handwriting-circle.toml");
    let o = taskilc(
        &["run", file.to_str().unwrap(), "--quiet", "--out", "hw"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("trial 1") && err.contains("lift off"),
        "no lift-off warning: {err}"
    );
    let s = json(&dir.path().join("hw/summary.json"));
    let trials = s["trials"].as_array().unwrap();
    for t in trials {
        for key in [
            "rms_force_error_n",
            "max_constraint_violation_m",
            "min_joint_height_m",
            "min_lambda_n",
        ] {
            assert!(t[key].as_f64().is_some(), "{key} missing");
        }
        assert!(t["max_constraint_violation_m"].as_f64().unwrap() < 1e-8);
        assert!(t["min_joint_height_m"].as_f64().unwrap() > 0.0);
    }
    let f = |i: usize| trials[i]["rms_force_error_n"].as_f64().unwrap();
    assert!(f(9) * 5.0 <= f(0));
    assert!(
        s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("lift off"))
    );
    // run's report: the description as title, the verdict, the lift-off warning, Section IV's
    // columns, every figure, on a page that fits a phone
    let html = std::fs::read_to_string(dir.path().join("hw/report.html")).unwrap();
    for fragment in [
        "<title>Hand-writing robot, circle on the paper",
        "name=\"viewport\"",
        "learning converged",
        "a real pen would lift off the paper",
        "<th>RMS force error (N)</th><th>min λ (N)</th><th>max |φ| (m)</th>",
        "<div class=\"scroll\"><table>",
    ] {
        assert!(html.contains(fragment), "{fragment} not in report.html");
    }
    for stem in [
        "paths",
        "path-panels",
        "position",
        "velocity",
        "joints",
        "side",
        "force",
        "convergence",
    ] {
        assert!(
            html.contains(&format!("<img src=\"{stem}.png\"")),
            "{stem} not in report.html"
        );
        assert!(dir.path().join(format!("hw/{stem}.png")).is_file());
    }
    let csv = std::fs::read_to_string(dir.path().join("hw/trial-01.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with("u4,lambda_n,force_correction_n,pen_height_m")
    );
    for stem in ["paths", "side", "force"] {
        assert!(
            dir.path().join(format!("hw/{stem}.png")).is_file()
                && dir.path().join(format!("hw/{stem}.svg")).is_file()
        );
    }
}

#[test]
fn the_word_run_reports_the_pen_on_its_strokes_and_draws_its_flights() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["run", "handwriting-word", "--out", "word"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("rms error on strokes (m)") && stdout.contains("lift-offs in strokes"),
        "{stdout}"
    );
    let s = json(&dir.path().join("word/summary.json"));
    let trials = s["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 20);
    let pen = |i: usize, key: &str| trials[i]["pen"][key].as_f64().unwrap();
    // the path error on the strokes alone falls tenfold, the last trial lifts only as planned
    assert!(pen(19, "rms_stroke_error_m") * 10.0 < pen(0, "rms_stroke_error_m"));
    assert!(pen(0, "rms_travel_error_m") > 0.0);
    assert_eq!(pen(19, "unplanned_lift_offs"), 0.0);
    assert!(pen(19, "touch_downs") >= 2.0);
    // each sample's phase in the CSV: on the paper at the start, in the air mid-travel
    let csv = std::fs::read_to_string(dir.path().join("word/trial-20.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert!(header.ends_with(&["pen_height_m", "pen_down", "contact_phase"]));
    let phase: Vec<f64> = lines
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(phase[0], 1.0);
    assert!(phase.contains(&0.0));
    // the report's table has the pen's columns, and the figures are there
    let html = std::fs::read_to_string(dir.path().join("word/report.html")).unwrap();
    assert!(html.contains("<th>RMS error on strokes (m)</th><th>touch-downs</th>"));
    for stem in ["paths", "path-panels", "side", "force"] {
        assert!(dir.path().join(format!("word/{stem}.png")).is_file());
        assert!(html.contains(&format!("<img src=\"{stem}.png\"")));
    }
}

#[test]
fn posture_off_the_paper_is_refused_with_an_offer() {
    refused(
        "off-paper",
        &edit_hw(
            "q0_deg = [90.0, 31.823, -110.724, 8.902]\nproject_q0 = true",
            "q0_deg = [90.0, 33.0, -110.724, 8.902]",
        ),
        &[
            "initial.q0_deg",
            "above the paper",
            "project_q0 = true",
            "q0_deg = [",
        ],
    );
}

#[test]
fn posture_off_the_paper_can_be_projected() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("lifted.toml");
    std::fs::write(
        &file,
        edit_hw(
            "q0_deg = [90.0, 31.823, -110.724, 8.902]",
            "q0_deg = [90.0, 32.0, -110.724, 8.902]",
        )
        .replace("trials = 10", "trials = 2"),
    )
    .unwrap();
    let o = taskilc(
        &["run", file.to_str().unwrap(), "--quiet", "--out", "res"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn circle_out_of_reach_is_refused() {
    refused(
        "far-circle",
        &edit_hw("center_m = [0.0, 0.23]", "center_m = [0.0, 0.40]"),
        &["motion.circle", "reach"],
    );
}

#[test]
fn non_positive_lambda_d_is_refused() {
    refused(
        "zero-force",
        &edit_hw("lambda_d_n = 0.5", "lambda_d_n = 0.0"),
        &["contact.lambda_d_n", "positive"],
    );
    refused(
        "pulling-pen",
        &edit_hw("lambda_d_n = 0.5", "lambda_d_n = -0.5"),
        &["contact.lambda_d_n", "-0.5"],
    );
}

#[test]
fn serial_robot_errors_name_the_joint() {
    refused(
        "zero-axis",
        &edit_hw("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, 0.0]"),
        &["robot.joints[1].axis", "zero"],
    );
    refused(
        "negative-joint-mass",
        &edit_hw("mass_kg = 0.15", "mass_kg = -0.15"),
        &["robot.joints[2].mass_kg", "-0.15"],
    );
}

#[test]
fn imperfect_world_refusals_are_one_line_with_exit_2() {
    refused(
        "negative-noise",
        &format!("{EXPERIMENT}\n[sensing]\nq_noise_deg = -0.5\n"),
        &["sensing.q_noise_deg = -0.5", "zero or positive"],
    );
    refused(
        "cutoff-above-nyquist",
        &format!("{EXPERIMENT}\n[learning.q_filter]\norder = 2\ncutoff_hz = 600.0\n"),
        &[
            "learning.q_filter.cutoff_hz = 600",
            "Nyquist frequency 500 Hz",
        ],
    );
    refused(
        "rate-off-the-grid",
        &edit("zeta0 = 0.5", "zeta0 = 0.5\nrate_hz = 300.0"),
        &["control.rate_hz = 300", "whole number"],
    );
}

#[test]
fn studies_write_figures_numbers_and_a_report() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["studies", "--out", "st", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("st");
    for f in [
        "report.html",
        "studies.json",
        "noise.png",
        "noise-roughness.svg",
        "mismatch.png",
        "rate.png",
        "reset.png",
        "saturation.png",
        "saturation-saturated.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let j = json(&out.join("studies.json"));
    let studies = j["studies"].as_array().unwrap();
    assert_eq!(studies.len(), 5);
    let variant = |s: usize, v: usize| &studies[s]["variants"][v];
    // the noise floor lies far above the noiseless run's, and the Q-filter keeps v smooth
    let floor = |s, v| variant(s, v)["floor_rms_error_m"].as_f64().unwrap();
    assert!(floor(0, 1) > 100.0 * floor(0, 0));
    let rough = |v: usize| {
        let r = variant(0, v)["v_roughness_n"].as_array().unwrap();
        r.last().unwrap().as_f64().unwrap()
    };
    assert!(rough(1) > 10.0 * rough(2), "{} {}", rough(1), rough(2));
    // the paper's gains at 250 Hz run away in trial 1; a reset error sets a floor
    assert_eq!(variant(2, 1)["trials_run"], 0);
    assert!(
        variant(2, 1)["failure"]
            .as_str()
            .unwrap()
            .contains("runaway")
    );
    assert!(floor(3, 2) > 10.0 * floor(3, 0));
    // saturation holds the error far above the unlimited run's
    assert!(floor(4, 1) > 100.0 * floor(4, 0));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("report:"), "{stdout}");
}
