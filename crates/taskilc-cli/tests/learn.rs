//! `taskilc learn`: learning between trials from logs, end to end. A simulated run's trial CSVs
//! are logs; learning from them trial by trial gives, bit for bit, the feedforward the run's
//! learner used in the next trial. Bad logs are refused on one line, exit code 2, no file.

mod common;

use common::{stderr, taskilc};
use std::path::Path;

/// The columns `names` of a CSV, as rows of text.
fn columns(path: &Path, names: &[&str]) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at: Vec<usize> = (names.iter())
        .map(|n| {
            header
                .iter()
                .position(|h| h == n)
                .unwrap_or_else(|| panic!("{n}"))
        })
        .collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            at.iter().map(|&j| cells[j].to_string()).collect()
        })
        .collect()
}

fn learn_chain(experiment: &str, extra: &[&str], v: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec![
        "run", experiment, "--quiet", "--trials", "3", "--out", "sim",
    ];
    args.extend(extra);
    assert!(taskilc(&args, d).status.success());
    let mut previous: Option<String> = None;
    for trial in 1..=2 {
        let out = format!("ff-{:02}.csv", trial + 1);
        let log = format!("sim/trial-{trial:02}.csv");
        let trial_text = trial.to_string();
        let mut args = vec![
            "learn",
            experiment,
            "--log",
            &log,
            "--out",
            &out,
            "--trial",
            &trial_text,
        ];
        args.extend(extra);
        if let Some(ff) = &previous {
            args.extend(["--feedforward", ff]);
        }
        let o = taskilc(&args, d);
        assert!(o.status.success(), "{}", stderr(&o));
        let said = String::from_utf8_lossy(&o.stdout);
        assert!(
            said.contains(&format!("trial {trial} from {log}: rms error")),
            "{said}"
        );
        // the learned v is the one the run used in the next trial, to the last digit
        let next = format!("sim/trial-{:02}.csv", trial + 1);
        let mut ff_names = vec!["t"];
        ff_names.extend(v.iter().copied());
        assert_eq!(
            columns(&d.join(&out), &ff_names),
            columns(&d.join(&next), &ff_names)
        );
        previous = Some(out);
    }
}

#[test]
fn learning_from_logs_is_the_runs_learning() {
    // a 1 kHz digital controller: the learning uses what it measured (x_meas) with its lead
    learn_chain("rate-1000", &[], &["v_x", "v_y"]);
    // the ideal world, PI-type learning (eq. 23)
    learn_chain("triangle-pi", &[], &["v_x", "v_y"]);
    // with a Q-filter and noisy sensors
    learn_chain("noise-qfilter", &[], &["v_x", "v_y"]);
}

#[test]
fn force_learning_from_logs() {
    // the hand-writing robot: lambda_n logged, σ_n learned by eq. 27
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = [
        "run",
        "handwriting-circle",
        "--quiet",
        "--trials",
        "2",
        "--out",
        "sim",
    ];
    assert!(taskilc(&run, d).status.success());
    let o = taskilc(
        &[
            "learn",
            "handwriting-circle",
            "--log",
            "sim/trial-01.csv",
            "--out",
            "ff.csv",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("rms force error"));
    // the file's force_correction_n is the force correction the second trial used
    assert_eq!(
        columns(&d.join("ff.csv"), &["force_correction_n"]),
        columns(&d.join("sim/trial-02.csv"), &["force_correction_n"])
    );
    // a feedforward written before the column took the trial CSV's name (`sigma`) is read as
    // the same feedforward
    let text = std::fs::read_to_string(d.join("ff.csv")).unwrap();
    let old = text.replacen("force_correction_n\n", "sigma\n", 1);
    assert_ne!(old, text);
    std::fs::write(d.join("ff-old.csv"), old).unwrap();
    for ff in ["ff.csv", "ff-old.csv"] {
        let out = format!("next-{ff}");
        let args = [
            "learn",
            "handwriting-circle",
            "--log",
            "sim/trial-02.csv",
            "--feedforward",
            ff,
            "--trial",
            "2",
            "--out",
            &out,
        ];
        let o = taskilc(&args, d);
        assert!(o.status.success(), "{ff}: {}", stderr(&o));
    }
    assert_eq!(
        std::fs::read(d.join("next-ff.csv")).unwrap(),
        std::fs::read(d.join("next-ff-old.csv")).unwrap()
    );
}

#[test]
fn bad_logs_are_refused_on_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(
        taskilc(
            &[
                "run",
                "lissajous",
                "--quiet",
                "--trials",
                "1",
                "--out",
                "sim"
            ],
            d
        )
        .status
        .success()
    );
    let good = std::fs::read_to_string(d.join("sim/trial-01.csv")).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "no-q3.csv",
            good.replace(",q3,", ",angle3,"),
            "no-q3.csv: log.q3: missing column (the log needs t, q1..q4, qdot1..qdot4",
        ),
        (
            "short.csv",
            lines[..2001].join("\n"),
            "short.csv: log.t = 2000 samples: the experiment's grid has 3001 samples",
        ),
        (
            "shifted.csv",
            good.replacen("\n0.005,", "\n0.00505,", 1),
            "shifted.csv: log.t[6] = 0.00505: does not match the experiment's grid: sample 6 is at 0.005 s, off by 5.000e-5 s",
        ),
        (
            "nan.csv",
            {
                let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
                let mut cells: Vec<String> = l[11].split(',').map(String::from).collect();
                cells[9] = "NaN".into(); // q3 of sample 11
                l[11] = cells.join(",");
                l.join("\n")
            },
            "nan.csv: log.q3[11] = NaN: must be finite",
        ),
        (
            "text.csv",
            good.replacen("\n0.003,", "\nabc,", 1),
            "text.csv: t[4] = \"abc\": is not a number (line 5)",
        ),
    ];
    let cases = cases.into_iter().chain([
        (
            "dup.csv",
            good.replacen(",q2,", ",q1,", 1),
            "dup.csv: trial log header = \"q1\": names a column twice",
        ),
        (
            "five.csv",
            good.replacen(",u4", ",q5", 1),
            "five.csv: log.q5: the experiment's robot has 4 joints: is this another robot's log?",
        ),
    ]);
    for (name, text, expected) in cases {
        std::fs::write(d.join(name), text).unwrap();
        let o = taskilc(&["learn", "lissajous", "--log", name, "--out", "ff.csv"], d);
        assert_eq!(o.status.code(), Some(2), "{name}");
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!("error: {expected}")),
            "{name}: {err}"
        );
        assert!(!d.join("ff.csv").exists(), "{name}: wrote a feedforward");
    }
    // a feedforward of another experiment's grid
    std::fs::write(
        d.join("ff-short.csv"),
        "t,v_x,v_y,sigma\n0.0,0,0,0\n0.001,0,0,0\n",
    )
    .unwrap();
    let o = taskilc(
        &[
            "learn",
            "lissajous",
            "--log",
            "sim/trial-01.csv",
            "--feedforward",
            "ff-short.csv",
            "--out",
            "ff.csv",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with(
            "error: ff-short.csv: feedforward.t = 2 samples: the experiment's grid has 3001"
        ),
        "{}",
        stderr(&o)
    );
    let o = taskilc(
        &[
            "learn",
            "lissajous",
            "--log",
            "sim/trial-01.csv",
            "--out",
            "sim/trial-01.csv",
        ],
        d,
    );
    assert!(
        stderr(&o).starts_with("error: --out = sim/trial-01.csv: is an input of this command"),
        "{}",
        stderr(&o)
    );
    let o = taskilc(
        &[
            "learn",
            "lissajous",
            "--log",
            "missing.csv",
            "--out",
            "ff.csv",
        ],
        d,
    );
    assert!(
        stderr(&o).starts_with("error: missing.csv: cannot read the trial log: no such file"),
        "{}",
        stderr(&o)
    );
}
