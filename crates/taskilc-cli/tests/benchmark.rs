//! `taskilc benchmark` end to end on a small selection: the same bytes from one job, two jobs
//! and two shards merged; resumed without rerunning; cells that do not apply marked so; places
//! by the stated rule; bad selections refused on one line.

mod common;

use common::{stderr, taskilc};
use std::path::Path;

const SELECTION: [&str; 7] = [
    "--tasks",
    "pen-word,lissajous",
    "--worlds",
    "noise,ideal",
    "--laws",
    "D,norm-optimal,P",
    "--trials",
];

fn bench(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["benchmark"];
    args.extend(SELECTION);
    args.extend(["4", "--quiet", "--out", out]);
    args.extend(extra);
    let o = taskilc(&args, dir);
    assert_eq!(o.status.code(), Some(0), "{out}: {}", stderr(&o));
    o
}

const FILES: [&str; 6] = [
    "leaderboard.csv",
    "leaderboard.md",
    "leaderboard.parquet",
    "benchmark.json",
    "benchmark.html",
    "figures/convergence-lissajous.png",
];

#[test]
fn one_job_two_jobs_and_two_shards_give_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    bench(d, "one", &["--jobs", "1"]);
    bench(d, "two", &["--jobs", "2"]);
    bench(d, "shards", &["--shard", "1/2"]);
    bench(d, "shards", &["--shard", "0/2"]);
    bench(d, "shards", &["--merge"]);
    for f in FILES {
        let one = std::fs::read(d.join("one").join(f)).unwrap();
        for other in ["two", "shards"] {
            assert!(
                one == std::fs::read(d.join(other).join(f)).unwrap(),
                "{f}: {other} differs"
            );
        }
    }
    // resumed: nothing runs again, nothing changes
    let again = bench(d, "one", &[]);
    let said = String::from_utf8_lossy(&again.stdout).into_owned();
    assert!(said.contains("(0 run now)"), "{said}");
    let csv = std::fs::read_to_string(d.join("one/leaderboard.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // the catalogue's order, whatever the order given: lissajous before pen-word, ideal first
    let keys: Vec<String> = rows
        .iter()
        .map(|r| format!("{} {} {}", r[0], r[1], r[2]))
        .collect();
    assert_eq!(
        keys,
        [
            "lissajous ideal D",
            "lissajous ideal P",
            "lissajous ideal norm-optimal",
            "lissajous noise D",
            "lissajous noise P",
            "lissajous noise norm-optimal",
            "pen-word ideal D",
            "pen-word ideal P",
            "pen-word ideal norm-optimal",
            "pen-word noise D",
            "pen-word noise P",
            "pen-word noise norm-optimal",
        ]
    );
    let status = |k: &str| rows[keys.iter().position(|x| x == k).unwrap()][4];
    let place = |k: &str| rows[keys.iter().position(|x| x == k).unwrap()][3];
    // a lifting pen is not linearised, nor run on an imperfect plant: not applicable, no place
    for k in [
        "pen-word ideal norm-optimal",
        "pen-word noise D",
        "pen-word noise P",
        "pen-word noise norm-optimal",
    ] {
        assert_eq!(status(k), "not-applicable", "{k}");
        assert_eq!(place(k), "", "{k}");
    }
    assert_eq!(status("pen-word ideal D"), "ok");
    // places by trials to tenfold then the error: the model-based law first, P (whose error
    // does not fall tenfold in four trials) last
    assert_eq!(place("lissajous ideal norm-optimal"), "1");
    assert_eq!(place("lissajous ideal P"), "3");
    let md = std::fs::read_to_string(d.join("one/leaderboard.md")).unwrap();
    assert!(md.starts_with("# taskilc benchmark v1"), "{md}");
    assert!(md.contains("### lissajous in the noise world"), "{md}");
    let html = std::fs::read_to_string(d.join("one/benchmark.html")).unwrap();
    assert!(html.contains("<h2>Places</h2>") && html.contains("convergence-pen-word.png"));
}

#[test]
fn a_bad_selection_is_refused_on_one_line() {
    let dir = tempfile::tempdir().unwrap();
    for (args, expect) in [
        (
            vec!["--tasks", "lissajous,nope"],
            vec!["--tasks", "nope", "no such task"],
        ),
        (
            vec!["--worlds", "ideal,ideal"],
            vec!["--worlds", "ideal", "twice"],
        ),
        (vec!["--laws", "Q"], vec!["--laws", "Q", "norm-optimal"]),
        (vec!["--trials", "0"], vec!["--trials", "0"]),
        (vec!["--jobs", "0"], vec!["--jobs"]),
        (vec!["--shard", "3/2"], vec!["--shard", "3/2"]),
    ] {
        let mut all = vec!["benchmark", "--out", "res"];
        all.extend(&args);
        let o = taskilc(&all, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        for e in expect {
            assert!(err.contains(e), "{args:?}: {e:?} not in {err}");
        }
        assert!(!dir.path().join("res").exists(), "{args:?}: output left");
    }
}

#[test]
fn a_task_whose_robot_is_not_installed_is_skipped_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_taskilc"))
        .args([
            "benchmark",
            "--tasks",
            "panda-circle,lissajous",
            "--worlds",
            "ideal",
            "--laws",
            "D",
            "--trials",
            "2",
            "--quiet",
            "--out",
            "res",
        ])
        .env("TASKILC_PANDA_URDF", dir.path().join("no-such.urdf"))
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        said.contains("panda-circle: skipped") && said.contains("example-robot-data"),
        "{said}"
    );
    let csv = std::fs::read_to_string(dir.path().join("res/leaderboard.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
    let md = std::fs::read_to_string(dir.path().join("res/leaderboard.md")).unwrap();
    assert!(md.contains("Task panda-circle: skipped"), "{md}");
}
