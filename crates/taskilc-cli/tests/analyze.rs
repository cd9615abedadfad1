//! `taskilc analyze`: analysis.json, Figs. 13-14, and postures near or at a singularity.

mod common;

use common::{EXPERIMENT, stderr, taskilc};
use std::path::Path;

#[test]
fn analyze_writes_analysis_json_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &["analyze", "--quiet", "--trials", "20", "--out", "an"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let a: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("an/analysis.json")).unwrap(),
    )
    .unwrap();
    assert!(a["ideal_input"]["max_path_error_m"].as_f64().unwrap() < 1e-6);
    let trials = a["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 20);
    for t in trials {
        for key in [
            "rms_input_error",
            "min_eigenvalue",
            "energy_final",
            "dissipation",
        ] {
            assert!(t[key].as_f64().unwrap().is_finite(), "{key}");
        }
        assert!(t["min_eigenvalue"].as_f64().unwrap() > 0.0);
    }
    let dv = |i: usize| trials[i]["rms_input_error"].as_f64().unwrap();
    assert!(dv(19) * 10.0 <= dv(0));
    assert_eq!(a["condition"]["holds"], true);
    assert!((a["condition"]["phi_bound"].as_f64().unwrap() - 4.0 * 10f64.sqrt()).abs() < 1e-12);
    for stem in ["fig13-inputs", "fig14-eigenvalues"] {
        let png = std::fs::read(dir.path().join(format!("an/{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG") && png.len() > 20_000);
        let svg = std::fs::read_to_string(dir.path().join(format!("an/{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && !svg.contains("<text"));
    }
}

fn with(text: &str, name: &str, dir: &Path) -> String {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn a_singular_start_stops_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let file = with(
        &EXPERIMENT.replace(
            "q0_deg = [21.02, 75.4754, 44.1896, 64.8724]",
            "q0_deg = [60.0, 0.0, 0.0, 0.0]",
        ),
        "straight.toml",
        dir.path(),
    );
    let o = taskilc(&["analyze", &file, "--quiet", "--out", "an"], dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("straight.toml") && err.contains("singular") && err.contains("t = 0.0000 s"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    assert!(!dir.path().join("an").exists());
}

#[test]
fn a_near_singular_posture_is_reported_and_the_analysis_goes_on() {
    // the arm starts almost straight (0.05 deg at joint 2) and draws a small figure inward
    let dir = tempfile::tempdir().unwrap();
    let (l, d) = ([0.28, 0.28, 0.095, 0.09], 0.05f64.to_radians());
    let x: f64 = l[0] + l[1..].iter().map(|li| li * d.cos()).sum::<f64>();
    let y: f64 = l[1..].iter().map(|li| li * d.sin()).sum::<f64>();
    let text = EXPERIMENT
        .replace(
            "q0_deg = [21.02, 75.4754, 44.1896, 64.8724]",
            "q0_deg = [0.0, 0.05, 0.0, 0.0]",
        )
        .replace(
            "center_m = [0.0, 0.40]",
            &format!("center_m = [{:?}, {:?}]", x - 0.075, y),
        )
        .replace("amplitude_m = [0.075, 0.10]", "amplitude_m = [0.075, 0.02]")
        .replace("trials = 10", "trials = 2");
    let file = with(&text, "near.toml", dir.path());
    let o = taskilc(&["analyze", &file, "--quiet", "--out", "an"], dir.path());
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("near a singular posture at t = ") && err.contains("condition number"),
        "{err}"
    );
    let a: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("an/analysis.json")).unwrap(),
    )
    .unwrap();
    assert!(a["ideal_input"]["worst_condition_jjt"].as_f64().unwrap() > 1e6);
    assert!(
        a["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("singular"))
    );
}

#[test]
fn constrained_experiments_and_zero_trials_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let hw =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/handwriting-circle.toml");
    let o = taskilc(
        &["analyze", hw.to_str().unwrap(), "--quiet", "--out", "an"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("free endpoint"), "{}", stderr(&o));
    let o = taskilc(&["analyze", "--trials", "0", "--out", "an"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.path().join("an").exists());
}
