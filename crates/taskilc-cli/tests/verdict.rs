//! The verdict a run prints and writes, on the shipped experiments: a force error that grows
//! while the path converges, a run at its numerical floor, a run that grows after its fall,
//! and a run that a blow-up stops, whose trials before it are still printed and written.

mod common;

use common::{json, stderr, taskilc};
use std::path::{Path, PathBuf};
use std::process::Output;

fn experiment(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../experiments/{name}.toml"))
}

/// `taskilc run <experiment> --quiet --out <out> <args>` in `dir`.
fn run(dir: &Path, name: &str, out: &str, args: &[&str]) -> Output {
    let file = experiment(name);
    let mut all = vec!["run", file.to_str().unwrap(), "--quiet", "--out", out];
    all.extend_from_slice(args);
    taskilc(&all, dir)
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The line of `text` that starts with `start`.
fn line<'a>(text: &'a str, start: &str) -> &'a str {
    (text.lines())
        .find(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("no line starting {start:?} in:\n{text}"))
}

#[test]
fn a_force_error_that_grows_is_not_converged_and_the_pen_pulling_is_warned_once() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        dir.path(),
        "handwriting-circle",
        "hw",
        &["--set", "contact.force_gain=2.1", "--trials", "40"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (out, err) = (stdout(&o), stderr(&o));
    // the path fell 1e5-fold; the force error grew 1.1-fold a trial from trial 2
    assert_eq!(
        line(&out, "learning "),
        "learning did not converge: the force error grows: RMS force error 2.513e-1 N at trial 1, least 2.006e-1 N at trial 2, 8.393e0 N at trial 40 (41.83 times the least, growing 1.10-fold a trial over the last 38 trials); the path's RMS error 1.682e-2 m at trial 1, 1.578e-7 m at trial 40 (106582.5 times lower)"
    );
    let s = json(&dir.path().join("hw/summary.json"));
    let v = &s["verdict"];
    assert_eq!(v["converged"], false);
    assert_eq!(v["best_trial"], 40, "the path's best, as before");
    assert_eq!(v["force"]["best_trial"], 2);
    assert_eq!(v["force"]["growing_trials"], 38);
    let rate = v["force"]["growth_per_trial"].as_f64().unwrap();
    assert!((rate - 1.103).abs() < 1e-3, "{rate}");
    let last = s["trials"][39]["rms_force_error_n"].as_f64().unwrap();
    assert_eq!(v["force"]["last_rms_force_error_n"].as_f64(), Some(last));
    // λ < 0 in 37 of the 40 trials: one warning, naming the first and the lowest
    let pulls: Vec<&str> = (err.lines())
        .filter(|l| l.contains("contact force turns negative"))
        .collect();
    assert_eq!(pulls.len(), 1, "{err}");
    assert!(
        pulls[0].contains("trial 1: the contact force turns negative at t = 0.587 s (lowest -0.0430 N at t = 0.680 s)"),
        "{}",
        pulls[0]
    );
    assert!(
        pulls[0].ends_with("it turns negative in 37 of 40 trials, lowest -16.3579 N in trial 39 at t = 0.709 s: a pen cannot pull the paper, so the held contact of eq. 25 is not physical there"),
        "{}",
        pulls[0]
    );
    let warnings = s["warnings"].as_array().unwrap();
    assert_eq!(
        (warnings.iter())
            .filter(|w| w.as_str().unwrap().contains("turns negative"))
            .count(),
        1
    );
    // the growth noticed as it happened, once
    let note = line(&err, "note: ");
    assert!(
        note.contains("the RMS force error has grown 7 trials running")
            && note.contains("in trial 9"),
        "{note}"
    );
    let html = std::fs::read_to_string(dir.path().join("hw/report.html")).unwrap();
    assert!(html.contains("learning did not converge: the force error grows"));

    // the shipped experiment's force error falls with its path: converged, as before
    let o = run(dir.path(), "handwriting-circle", "ok", &[]);
    assert!(o.status.success());
    assert_eq!(
        line(&stdout(&o), "learning "),
        "learning converged: RMS error 1.682e-2 m at trial 1, 4.335e-4 m at trial 10 (38.8 times lower)"
    );
    let s = json(&dir.path().join("ok/summary.json"));
    assert!(s["verdict"].get("force").is_none());
    assert_eq!(s["warnings"].as_array().unwrap().len(), 1);
}

#[test]
fn a_run_at_its_floor_is_converged_and_one_that_grows_after_its_fall_is_not() {
    let dir = tempfile::tempdir().unwrap();
    // 519-fold down by trial 28, then held to 1.00 times, creeping up by parts in a million
    let o = run(
        dir.path(),
        "lissajous",
        "floor",
        &["--set", "simulation.dt_s=0.01", "--trials", "100"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        line(&stdout(&o), "learning "),
        "learning converged to a floor: RMS error 2.313e-2 m at trial 1, floor 4.458e-5 m from trial 28 on (518.8 times lower), 4.458e-5 m at trial 100 (1.00 times the floor)"
    );
    assert!(!stderr(&o).contains("grown"), "{}", stderr(&o));
    let v = &json(&dir.path().join("floor/summary.json"))["verdict"];
    assert_eq!(v["converged"], true);
    assert_eq!(v["best_trial"], 86);
    assert_eq!(v["growing_trials"], 14);
    assert_eq!(v["floor"]["trial"], 28);
    let fall = v["floor"]["fall"].as_f64().unwrap();
    assert!((fall - 518.8).abs() < 0.1, "{fall}");
    assert_eq!(v["floor"]["rms_error_m"], v["best_rms_error_m"]);

    // rate-1000 at Φ = 12 falls for 68 trials, then grows about 2.3-fold a trial
    let o = run(
        dir.path(),
        "rate-1000",
        "grows",
        &["--set", "learning.phi=12", "--trials", "75"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let verdict = line(&out, "learning ");
    assert!(
        verdict.starts_with("learning did not converge: RMS error 2.315e-2 m at trial 1, least 6.833e-7 m at trial 68, 1.568e-4 m at trial 75 (")
            && verdict.ends_with(" times the least, growing over the last 7 trials)"),
        "{verdict}"
    );
    let v = &json(&dir.path().join("grows/summary.json"))["verdict"];
    assert_eq!(v["converged"], false);
    assert!(v.get("floor").is_none());
    // said as it happened: three trials of growth after the fall
    let err = stderr(&o);
    assert!(
        line(&err, "note: ").contains(
            "the RMS error has grown 3 trials running, 6.43-fold, to 4.392e-6 m in trial 71"
        ),
        "{err}"
    );
    // run on, it blows up in trial 81
    let o = run(
        dir.path(),
        "rate-1000",
        "blows",
        &["--set", "learning.phi=12", "--trials", "90"],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let out = stdout(&o);
    let verdict = line(&out, "learning ");
    assert!(
        verdict.starts_with("learning stopped in trial 81 at t = 1.1610 s: q-dot of joint 4 = ")
            && verdict.ends_with(", growing 2.25-fold a trial over the last 12 trials)"),
        "{verdict}"
    );
}

#[test]
fn a_run_that_blows_up_keeps_the_trials_before_it() {
    let dir = tempfile::tempdir().unwrap();
    let set = [
        "--set",
        "control.k_npm=4",
        "--set",
        "control.zeta1=0.8",
        "--set",
        "learning.phi=12.8",
    ];
    let o = run(
        dir.path(),
        "lissajous",
        "stopped",
        &[&set[..], &["--trials", "100"]].concat(),
    );
    let (out, err) = (stdout(&o), stderr(&o));
    // exit code 3, the error last, as a failed trial always had
    assert_eq!(o.status.code(), Some(3), "{err}");
    let last = err.trim_end().lines().last().unwrap();
    assert!(
        last.starts_with("error: ")
            && last.contains("trial 13, t = 0.5590 s: q-dot of joint 4 = 1.2157e3 rad/s"),
        "{last}"
    );
    // ... but the twelve trials before it printed, with their warnings and the verdict
    assert!(out.contains("lissajous: 12 trials, "), "{out}");
    assert!(out.contains("\n   12     4.488373e-1 "), "{out}");
    assert!(!out.contains("\n   13 "), "{out}");
    assert_eq!(
        line(&out, "learning "),
        "learning stopped in trial 13 at t = 0.5590 s: q-dot of joint 4 = 1.2157e3 rad/s exceeds the runaway limit 1.0000e3 rad/s; before it, RMS error 4.257e-2 m at trial 1, least 4.257e-2 m at trial 1, 4.488e-1 m at trial 12 (10.54 times the least)"
    );
    assert_eq!(err.matches("warning: ").count(), 11, "{err}");
    let s = json(&dir.path().join("stopped/summary.json"));
    assert_eq!(s["trials"].as_array().unwrap().len(), 12);
    assert_eq!(s["stopped"]["trial"], 13);
    assert_eq!(s["stopped"]["completed_trials"], 12);
    assert_eq!(s["stopped"]["t_s"], 0.559);
    assert!(
        (s["stopped"]["reason"].as_str().unwrap())
            .starts_with("q-dot of joint 4 = 1.2157e3 rad/s exceeds the runaway limit")
    );
    assert_eq!(s["verdict"]["converged"], false);
    assert!(
        std::fs::read_to_string(dir.path().join("stopped/report.html"))
            .unwrap()
            .contains("<p class=\"warn\"><b>learning stopped in trial 13 at t = 0.5590 s")
    );

    // the files are those of a run of the twelve trials: the CSVs (named as such a run names
    // them), the figures, the player, byte for byte; no CSV of the trial that failed
    let o = run(
        dir.path(),
        "lissajous",
        "twelve",
        &[&set[..], &["--trials", "12"]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let names = |d: &str| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir.path().join(d))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names("stopped"), names("twelve"));
    assert!(names("stopped").contains(&"trial-12.csv".to_string()));
    for f in names("twelve") {
        if f == "summary.json" || f == "report.html" {
            continue;
        }
        let read = |d: &str| std::fs::read(dir.path().join(d).join(&f)).unwrap();
        assert!(read("stopped") == read("twelve"), "{f} differs");
    }
    // no staging folder left beside them
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(left.iter().all(|n| !n.starts_with('.')), "{left:?}");
}
