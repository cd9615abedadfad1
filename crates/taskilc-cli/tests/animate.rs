//! The animated player (issue 18): `run` writes `animation.html`, `animate` rebuilds it and
//! writes a GIF; the page's pure functions are checked with node against the core's numbers,
//! and the page itself in headless Chromium where one is installed.

mod common;

use common::{stderr, taskilc};
use std::path::{Path, PathBuf};
use std::process::Command;
use taskilc_report::movie::chain::{chain_data, chain_points};
use taskilc_report::movie::data::f32_base64;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A program on the PATH, if there is one.
fn program(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    names.iter().find_map(|name| {
        std::env::split_paths(&path)
            .map(|d| d.join(name))
            .find(|p| p.is_file())
    })
}

#[test]
fn run_writes_a_self_contained_player_that_animate_rebuilds() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["run", "--quiet", "--out", "liss"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let page_path = dir.path().join("liss/animation.html");
    let page = std::fs::read_to_string(&page_path).unwrap();
    // self-contained and small: no network, no external file
    assert!(
        page.len() < 2_000_000,
        "the 10-trial Lissajous player is {} bytes",
        page.len()
    );
    for banned in [
        "http://",
        "https://",
        "fetch(",
        "XMLHttpRequest",
        "<link ",
        " src=\"",
    ] {
        assert!(!page.contains(banned), "the player holds {banned:?}");
    }
    // the data: 60 frames per simulated second, every trial
    let start = page.find("id=\"taskilc-data\">").unwrap() + "id=\"taskilc-data\">".len();
    let end = start + page[start..].find("</script>").unwrap();
    let data: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
    assert_eq!(data["frames"], 181);
    assert_eq!(data["trials"].as_array().unwrap().len(), 10);
    assert_eq!(data["convergence"].as_array().unwrap().len(), 10);
    assert_eq!(data["planar"], true);
    // the report embeds it
    let report = std::fs::read_to_string(dir.path().join("liss/report.html")).unwrap();
    assert!(report.contains("<iframe src=\"animation.html\""));
    // animate rebuilds the same page from the run's files
    std::fs::remove_file(&page_path).unwrap();
    let o = taskilc(&["animate", "liss"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&page_path).unwrap(), page);
    // and a GIF of the first and last trials
    let o = taskilc(&["animate", "liss", "--gif", "learn.gif"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let gif = std::fs::read(dir.path().join("learn.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    let frames = String::from_utf8_lossy(&o.stdout);
    assert!(frames.contains("(122 frames"), "{frames}");
}

#[test]
fn animate_refuses_what_it_cannot_draw_on_one_line_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    let o = taskilc(
        &["run", "--quiet", "--trials", "3", "--out", "liss"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--trials",
            "2",
            "--records",
            "none",
            "--out",
            "bare",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("no animation.html"), "{}", stderr(&o));
    assert!(!dir.path().join("bare/animation.html").exists());
    for (args, expected) in [
        (
            vec!["animate", "empty"],
            "empty: not a run folder (no summary.json",
        ),
        (vec!["animate", "nowhere"], "nowhere: no such folder"),
        (
            vec!["animate", "liss/summary.json"],
            "liss/summary.json: is a file, not a run folder",
        ),
        (
            vec!["animate", "liss", "--trials", "1"],
            "--trials chooses the GIF's trials: give --gif FILE too",
        ),
        (
            vec!["animate", "liss", "--gif", "no/such/x.gif"],
            "no/such/x.gif: its folder does not exist",
        ),
        (
            vec!["animate", "bare"],
            "bare: the run kept no trial records (--records none)",
        ),
        (
            vec!["animate", "liss", "--gif", "x.gif", "--trials", "7"],
            "--trials 7: trial 7 is not one of the 3 trials",
        ),
        (
            vec!["animate", "liss", "--gif", "x.gif", "--trials", "one"],
            "--trials one: \"one\" is not a trial number",
        ),
    ] {
        let o = taskilc(&args, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!dir.path().join("x.gif").exists());
    }
    // a run that kept only some trials: the GIF asks for one it did not keep
    let o = taskilc(
        &[
            "run",
            "--quiet",
            "--trials",
            "3",
            "--records",
            "1,3",
            "--out",
            "some",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = taskilc(
        &["animate", "some", "--gif", "x.gif", "--trials", "2"],
        dir.path(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("trial 2 is not one of the recorded trials (1, 3)"),
        "{err}"
    );
    assert!(!dir.path().join("x.gif").exists());
    // a sample that is not a finite number is refused with its file, line and column
    let csv = dir.path().join("some/trial-01.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
    cells[7] = "NaN".into();
    lines[1] = cells.join(",");
    std::fs::write(&csv, lines.join("\n") + "\n").unwrap();
    let o = taskilc(&["animate", "some"], dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("trial-01.csv: line 2: q1 = NaN is not a finite number"),
        "{err}"
    );
}

/// The cases the page's pure functions are checked on, computed by the core: forward
/// kinematics of four chains at random postures (the seven-joint arm from its URDF and its
/// MJCF file), float32 decoding, frame lookup.
fn fixture() -> serde_json::Value {
    let mut rng = taskilc::math::random::Rng::from_state([18, 1, 2, 3]);
    let arm7 = taskilc_experiment::load(Some(&repo().join("experiments/arm7-circle.toml")), &[])
        .unwrap()
        .experiment
        .robot;
    let arm7_mjcf =
        taskilc_experiment::load(Some(&repo().join("experiments/arm7-mjcf-circle.toml")), &[])
            .unwrap()
            .experiment
            .robot;
    let robots = [
        taskilc::Robot::planar4(),
        taskilc::Robot::handwriting4(),
        arm7,
        arm7_mjcf,
    ];
    let mut fk = Vec::new();
    for robot in &robots {
        for _ in 0..5 {
            let q: Vec<f64> = (0..robot.dof())
                .map(|_| 3.0 * rng.uniform() - 1.5)
                .collect();
            fk.push(serde_json::json!({
                "chain": chain_data(robot),
                "q": q,
                "points": chain_points(robot, &q),
            }));
        }
    }
    let values = [
        0.0,
        1.5,
        -2.25,
        1e-3f32 as f64,
        3.0e5,
        f32::MIN_POSITIVE as f64,
    ];
    let times: Vec<f64> = (0..=180).map(|k| k as f64 / 60.0).collect();
    let b64 = f32_base64(times.iter().copied());
    let frames: Vec<serde_json::Value> = [
        (1.25, 75, 0.0),
        (0.01, 0, 0.6),
        (-1.0, 0, 0.0),
        (9.0, 180, 0.0),
    ]
    .iter()
    .map(|&(t, i, frac)| {
        // the exact fraction between the float32 frame times
        let frac = if i < 180 && frac > 0.0 {
            let (a, b) = (times[i] as f32 as f64, times[i + 1] as f32 as f64);
            (t - a) / (b - a)
        } else {
            frac
        };
        serde_json::json!({"times_b64": b64, "t": t, "i": i, "frac": frac})
    })
    .collect();
    serde_json::json!({
        "fk": fk,
        "f32": [{"b64": f32_base64(values.iter().copied()), "values": values}],
        "frames": frames,
    })
}

#[test]
fn the_players_functions_agree_with_the_core_under_node() {
    let Some(node) = program(&["node", "nodejs"]) else {
        eprintln!("skipped: node is not installed (Debian: apt-get install nodejs)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fixture.json");
    std::fs::write(&path, fixture().to_string()).unwrap();
    let tests = repo().join("crates/taskilc-report/player/test");
    let o = Command::new(node)
        .arg("--test")
        .arg(&tests)
        .env("TASKILC_PLAYER_FIXTURE", &path)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    assert!(
        out.contains("# fail 0") && out.contains("# skipped 0"),
        "{out}"
    );
}

/// The page as headless Chromium leaves it at `url`: the dumped DOM.
fn dump_dom(browser: &Path, url: &str) -> String {
    let o = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--allow-file-access-from-files",
            "--virtual-time-budget=2000",
            "--enable-logging=stderr",
            "--v=0",
            "--dump-dom",
            url,
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // the page's console: no script error (Chromium logs console messages as CONSOLE lines)
    let console: Vec<String> = stderr(&o)
        .lines()
        .filter(|l| l.contains("CONSOLE") && (l.contains("Uncaught") || l.contains("Error")))
        .map(String::from)
        .collect();
    assert!(console.is_empty(), "{url}: {console:?}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn attribute<'a>(dom: &'a str, element: &str, name: &str) -> Option<&'a str> {
    let at = dom.find(element)?;
    let tag = &dom[at..at + dom[at..].find('>')?];
    let key = format!("{name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

#[test]
fn the_player_seeks_from_the_url_in_a_headless_browser() {
    let Some(browser) = program(&["chromium", "chromium-browser", "google-chrome"]) else {
        eprintln!(
            "skipped: no Chromium (Debian: apt-get install chromium; the test then loads the player at two seek positions)"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for (name, out) in [("lissajous", "liss"), ("handwriting-word", "word")] {
        let o = taskilc(
            &["run", name, "--quiet", "--trials", "3", "--out", out],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let page = dir.path().join(out).join("animation.html");
        let url = |hash: &str| format!("file://{}{hash}", page.display());
        let a = dump_dom(&browser, &url("#trial=1&t=0.5"));
        let b = dump_dom(&browser, &url("#trial=3&t=1.25"));
        for (dom, trial, t) in [(&a, "1", "0.500"), (&b, "3", "1.250")] {
            assert_eq!(attribute(dom, "<body", "data-trial"), Some(trial), "{name}");
            assert_eq!(attribute(dom, "<body", "data-t"), Some(t), "{name}");
            assert!(
                dom.contains(&format!("trial {trial} · t = {t} s")),
                "{name}: no status for trial {trial} at {t} s"
            );
            // the error box's text (after its tag), empty: no error caught by the page
            let errors = dom.find("id=\"taskilc-errors\"").map(|i| {
                let rest = &dom[i..];
                let open = rest.find('>').map_or(0, |o| o + 1);
                &rest[open..rest.find("</pre>").unwrap_or(open).max(open)]
            });
            assert!(
                errors.is_none_or(|e| e.trim().is_empty()),
                "{name}: {errors:?}"
            );
        }
        let digest = |dom: &str| attribute(dom, "data-digest", "data-digest").map(String::from);
        assert!(digest(&a).is_some(), "{name}: the canvas has no digest");
        assert_ne!(
            digest(&a),
            digest(&b),
            "{name}: the two frames look the same"
        );
    }
}
