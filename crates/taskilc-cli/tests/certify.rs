//! `taskilc certify` end to end: the verdict, certificate.json and its figures; refusals on one
//! line with exit code 2 and nothing written; a sweep that certifies every case.

mod common;

use common::{json, stderr, taskilc};
use std::path::Path;

fn repo() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn certify_writes_the_certificate_and_its_figures() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &[
            "certify",
            "lissajous",
            "--about",
            "trial",
            "2",
            "--predict",
            "3",
            "--no-robustness",
            "--out",
            "c",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.starts_with("lissajous: converges, not monotonically in l2"),
        "{out}"
    );
    for f in [
        "certificate.json",
        "certificate-prediction.png",
        "certificate-prediction.svg",
        "certificate-growth.png",
    ] {
        assert!(dir.path().join("c").join(f).exists(), "{f}");
    }
    let c = json(&dir.path().join("c/certificate.json"));
    assert_eq!(c["trial"], 2);
    assert_eq!(c["about"], "trial 2");
    assert_eq!(c["predicted"].as_array().unwrap().len(), 3);
    assert_eq!(c["predicted"][0]["trial"], 3);
    assert!(c["norm"].as_f64().unwrap() > 1.0);
    assert!(c["spectral_radius"].as_f64().unwrap() < 1.0);
    assert!(
        c["phi"]["largest_asymptotic"].as_f64().unwrap() > c["appendix_a_bound"].as_f64().unwrap()
    );
    assert_eq!(c["robustness"], serde_json::Value::Null);
}

#[test]
fn the_urdf_arm_and_the_digital_controller_are_certified() {
    for (file, set) in [
        ("experiments/lissajous-urdf.toml", None),
        (
            "experiments/rate-slow-gains.toml",
            Some("learning.trials=3"),
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let path = repo().join(file);
        let mut args = vec![
            "certify",
            path.to_str().unwrap(),
            "--predict",
            "2",
            "--no-robustness",
            "--out",
            "c",
        ];
        if let Some(s) = set {
            args.extend(["--set", s]);
        }
        let o = taskilc(&args, dir.path());
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        let c = json(&dir.path().join("c/certificate.json"));
        assert!(c["spectral_radius"].as_f64().unwrap().is_finite(), "{file}");
        assert!(c["replay_error_m"].as_f64().unwrap() < 1e-9, "{file}");
    }
}

#[test]
fn bad_references_and_uncertifiable_worlds_are_refused_on_one_line() {
    let word = repo().join("experiments/handwriting-word.toml");
    for (args, expect) in [
        (vec!["certify", "--about", "0"], "--about 0"),
        (vec!["certify", "--about", "trial", "x"], "--about trial x"),
        (vec!["certify", "--about", "first"], "--about first"),
        (
            vec!["certify", word.to_str().unwrap(), "--predict", "0"],
            "contact.lift",
        ),
        (
            vec!["certify", "--set", "sensing.delay_samples=2"],
            "sensing.delay_samples = 2",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut a = args.clone();
        a.extend(["--out", "c"]);
        let o = taskilc(&a, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        // warnings may come first; the refusal is one line
        let errors: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
        assert_eq!(errors.len(), 1, "{args:?}: {err}");
        assert!(
            err.contains(expect) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
        assert!(
            !dir.path().join("c").exists(),
            "{args:?}: output left behind"
        );
    }
}

#[test]
fn a_sweep_certifies_every_case() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(
        &file,
        "base = \"lissajous\"\ntrials = 4\ncertify = true\n[grid]\n\"learning.phi\" = [4.0, 300.0]\n\"control.zeta1\" = [1.0, 2.0]\n",
    )
    .unwrap();
    let o = taskilc(
        &["sweep", file.to_str().unwrap(), "--out", "s", "--quiet"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cases = json(&dir.path().join("s/cases.json"));
    for c in cases["cases"].as_array().unwrap() {
        let cert = &c["certificate"];
        assert_eq!(cert["predicted_rms_m"].as_array().unwrap().len(), 4, "{c}");
        // the simulated verdict and the linear model's agree on these four
        assert_eq!(cert["predicts_convergence"], c["converged"], "{c}");
    }
    assert!(dir.path().join("s/map.png").exists());
    // the resumed run reads the certificates back from its shard: the same bytes
    let before = std::fs::read(dir.path().join("s/cases.json")).unwrap();
    let o = taskilc(
        &["sweep", file.to_str().unwrap(), "--out", "s", "--quiet"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("s/cases.json")).unwrap(),
        before
    );
    // a certify that is not a boolean is refused
    std::fs::write(
        &file,
        "base = \"lissajous\"\ncertify = \"yes\"\n[grid]\n\"learning.phi\" = [4.0]\n",
    )
    .unwrap();
    let o = taskilc(
        &["sweep", file.to_str().unwrap(), "--out", "t", "--quiet"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("certify"), "{}", stderr(&o));
}

#[test]
fn run_certify_adds_the_verdict_to_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &[
            "run",
            "lissajous",
            "--trials",
            "3",
            "--certify",
            "--quiet",
            "--out",
            "r",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("certificate about trial 3: converges, not monotonically in l2"),
        "{out}"
    );
    let r = dir.path().join("r");
    let c = json(&r.join("certificate.json"));
    assert_eq!(c["trial"], 3);
    assert_eq!(c["predicted"].as_array().unwrap().len(), 5);
    let html = std::fs::read_to_string(r.join("report.html")).unwrap();
    assert!(html.contains("<h2>Convergence certificate</h2>"));
    assert!(html.contains("certificate-prediction.png"));
    assert!(r.join("certificate-prediction.png").exists());
    // without --certify, none of it
    let o = taskilc(
        &[
            "run",
            "lissajous",
            "--trials",
            "2",
            "--quiet",
            "--out",
            "plain",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.path().join("plain/certificate.json").exists());
    let html = std::fs::read_to_string(dir.path().join("plain/report.html")).unwrap();
    assert!(!html.contains("Convergence certificate"));
}

#[test]
fn run_certify_refuses_a_lifting_pen_before_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &[
            "run",
            "handwriting-word",
            "--certify",
            "--quiet",
            "--out",
            "w",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("contact.lift"), "{err}");
    assert!(!dir.path().join("w").exists());
}
