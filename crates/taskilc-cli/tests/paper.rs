//! `taskilc paper`: every figure, every summary, the report.

use std::path::Path;
use std::process::Command;

#[test]
fn paper_writes_every_figure_summary_and_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let o = Command::new(env!("CARGO_BIN_EXE_taskilc"))
        .args(["paper", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("report.html"), "{stdout}");

    // `run` keeps only the records its figures draw (it streams the rest to disk); its figures
    // are those `paper` draws from every record, byte for byte
    let o = Command::new(env!("CARGO_BIN_EXE_taskilc"))
        .args([
            "run",
            "--quiet",
            "--out",
            dir.path().join("run").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (run, paper) in [
        ("paths", "fig03-lissajous-paths"),
        ("path-panels", "fig04-lissajous-path-panels"),
        ("position", "fig05-lissajous-position"),
        ("velocity", "fig06-lissajous-velocity"),
        ("joints", "fig07-lissajous-joints"),
    ] {
        for ext in ["png", "svg"] {
            assert!(
                std::fs::read(dir.path().join("run").join(format!("{run}.{ext}"))).unwrap()
                    == std::fs::read(out.join(format!("{paper}.{ext}"))).unwrap(),
                "{run}.{ext} differs from {paper}.{ext}"
            );
        }
    }

    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let stems = [
        "fig03-lissajous-paths",
        "fig04-lissajous-path-panels",
        "fig05-lissajous-position",
        "fig06-lissajous-velocity",
        "fig07-lissajous-joints",
        "fig08-lissajous-posture2-paths",
        "fig09-triangle-paths",
        "fig09-triangle-position",
        "fig10-triangle-pi-paths",
        "fig10-triangle-pi-position",
        "fig11-handwriting-circle-top",
        "fig11-handwriting-circle-side",
        "fig12-handwriting-circle-responses",
        "fig13-lissajous-inputs",
        "fig14-lissajous-eigenvalues",
        "convergence",
    ];
    for stem in stems {
        check_png(&out.join(format!("{stem}.png")));
        check_svg(&out.join(format!("{stem}.svg")));
        assert!(
            html.contains(&format!("{stem}.png")) && html.contains(&format!("{stem}.svg")),
            "{stem} not in report"
        );
    }
    assert!(out.join("lissajous/analysis.json").is_file());
    // captions and reconstructed values appear
    assert!(html.contains("Endpoint trajectories and the initial and final postures"));
    assert!(
        html.contains("class=\"rec\""),
        "no reconstructed parameter marked"
    );
    for name in [
        "lissajous",
        "lissajous-posture2",
        "triangle",
        "triangle-pi",
        "handwriting-circle",
    ] {
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(name).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(s["experiment"], name);
        assert_eq!(s["trials"].as_array().unwrap().len(), 10);
        assert!(out.join(name).join("trial-10.csv").is_file());
        assert!(html.contains(&format!("{name}/summary.json")));
        // one player per experiment, in its own folder, in the report
        assert!(out.join(name).join("animation.html").is_file());
        assert!(html.contains(&format!("<iframe src=\"{name}/animation.html\"")));
    }
}

#[test]
fn figures_are_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["a", "b"] {
        let o = Command::new(env!("CARGO_BIN_EXE_taskilc"))
            .args(["run", "--quiet", "--out", sub])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(o.status.success());
    }
    for f in ["paths.png", "paths.svg", "joints.svg"] {
        assert_eq!(
            std::fs::read(dir.path().join("a").join(f)).unwrap(),
            std::fs::read(dir.path().join("b").join(f)).unwrap(),
            "{f} differs between two runs"
        );
    }
}

fn check_png(p: &Path) {
    let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", p.display());
    assert!(
        bytes.len() > 20_000,
        "{} is only {} bytes",
        p.display(),
        bytes.len()
    );
}

fn check_svg(p: &Path) {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert!(
        text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
        "{}",
        p.display()
    );
    // lines were drawn, and text is drawn as outlines: no <text> element depends on a font
    assert!(
        text.matches("<polyline").count() + text.matches("<path").count() > 10,
        "{}",
        p.display()
    );
    assert!(
        !text.contains("<text"),
        "{}: text left as <text>",
        p.display()
    );
    assert!(text.len() > 20_000, "{}", p.display());
}
