//! The hand-writing robot from the command line: its contact fields, files and refusals.

mod common;

use common::{EXPERIMENT, edit, json, refused, stderr, taskilc};
use std::path::Path;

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
        "laws.png",
        "laws-pen.svg",
        "inverse.png",
        "inverse-roughness.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let j = json(&out.join("studies.json"));
    let studies = j["studies"].as_array().unwrap();
    assert_eq!(studies.len(), 8);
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
    // the laws: norm-optimal and the inverse far below the D-type law in 10 trials, on the
    // Lissajous figure and on the hand-writing circle; the gradient law never rises
    let errors = |s: usize, v: usize| -> Vec<f64> {
        let m = variant(s, v)["rms_error_m"].as_array().unwrap();
        m.iter().map(|x| x.as_f64().unwrap()).collect()
    };
    for (s, d, fast) in [(5, 0, [2, 4, 5]), (6, 0, [1, 3, 3])] {
        for v in fast {
            assert!(floor(s, v) < 0.1 * floor(s, d), "study {s}, law {v}");
        }
    }
    for s in [5, 6] {
        let g = errors(s, if s == 5 { 3 } else { 2 });
        assert!(g.windows(2).all(|w| w[1] <= w[0]), "{g:?}");
    }
    // the inverse law: noise makes its v rough, regularisation smooths it; on a plant lighter
    // than its model it runs away where the D-type law and the regularised inverse converge
    let rough = |s: usize, v: usize| {
        let r = variant(s, v)["v_roughness_n"].as_array().unwrap();
        r.last().unwrap().as_f64().unwrap()
    };
    assert!(
        rough(7, 1) > 5.0 * rough(7, 2),
        "{} {}",
        rough(7, 1),
        rough(7, 2)
    );
    assert!(floor(7, 3) < 1e-6, "{}", floor(7, 3));
    assert!(floor(7, 5) > 10.0 * errors(7, 5)[0], "{}", floor(7, 5));
    assert!(floor(7, 4) < 1e-5 && floor(7, 6) < 1e-4);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("report:"), "{stdout}");
}
