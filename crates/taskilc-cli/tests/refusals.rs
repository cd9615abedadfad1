//! Bad input on the command line: broken experiment files, overrides and names, each refused on
//! one line with exit code 2, no panic and nothing written.

mod common;

use common::{edit, refused, stderr, taskilc};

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
        (&["--trials", "0"][..], "--trials = 0: must be at least 1"),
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

#[test]
fn a_trial_count_given_as_a_flag_is_named_as_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for command in ["run", "analyze", "certify"] {
        for (n, reason) in [("0", "must be at least 1"), ("1000000000000", "more than")] {
            let o = taskilc(&[command, "lissajous", "--trials", n], dir.path());
            let line = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{command} --trials {n}: {line}");
            assert!(
                line.starts_with(&format!("error: --trials = {n}: {reason}")),
                "{command} --trials {n}: {line}"
            );
            assert!(!line.contains("learning.trials"), "{line}");
            assert_eq!(line.lines().count(), 1, "{line}");
        }
    }
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
}
