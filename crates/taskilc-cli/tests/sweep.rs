//! `taskilc sweep`: a grid and a Monte Carlo end to end, three array tasks of a cluster simulated
//! through their environment variables and merged into the unsharded run's bytes, resuming,
//! failures recorded, bad input refused on one line.

mod common;

use common::{stderr, taskilc};
use std::path::Path;
use std::process::Command;

const SWEEP: &str = r#"
base = "lissajous"
trials = 4
[grid]
"learning.phi" = { from = 2.0, to = 300.0, steps = 3 }
"control.zeta1" = [1.0, 2.0]
[random]
samples = 2
seed = 7
"initial.q0_deg[1]" = { uniform = [20.5, 21.5] }
"#;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn slurm(args: &[&str], cwd: &Path, task: usize, count: usize) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_taskilc"))
        .args(args)
        .current_dir(cwd)
        .env("SLURM_ARRAY_TASK_ID", task.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", count.to_string())
        .output()
        .unwrap()
}

#[test]
fn shards_merge_into_the_unsharded_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "s.toml", SWEEP);
    let o = taskilc(&["sweep", &file, "--out", "whole", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let whole = std::fs::read(dir.path().join("whole/results.csv")).unwrap();
    let whole_cases = std::fs::read(dir.path().join("whole/cases.json")).unwrap();
    let text = String::from_utf8(whole.clone()).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with(
            "case,control.zeta1,learning.phi,initial.q0_deg[1],trial,status,rms_error_m"
        ),
        "{header}"
    );
    // 3 x 2 grid points x 2 samples, 4 trials each (Phi = 300 runs away: its rows say so)
    let cases: std::collections::BTreeSet<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(cases.len(), 12);
    assert!(text.contains(",failed,"), "Phi = 300 fails");
    // three array tasks, as Slurm starts them, then the merge
    for task in 0..3 {
        let o = slurm(
            &["sweep", &file, "--out", "sharded", "--quiet"],
            dir.path(),
            task,
            3,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            dir.path()
                .join(format!("sharded/shard-{task}-of-3.json"))
                .exists()
        );
    }
    assert!(
        !dir.path().join("sharded/results.csv").exists(),
        "a shard does not merge"
    );
    let o = taskilc(&["sweep", "merge", "sharded"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("sharded/results.csv")).unwrap(),
        whole
    );
    assert_eq!(
        std::fs::read(dir.path().join("sharded/cases.json")).unwrap(),
        whole_cases
    );
}

#[test]
fn a_missing_shard_is_named_and_a_stopped_run_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "s.toml", SWEEP);
    for task in [0, 2] {
        let o = taskilc(
            &[
                "sweep",
                &file,
                "--out",
                "part",
                "--shard",
                &format!("{task}/3"),
                "--quiet",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = taskilc(&["sweep", "merge", "part"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("shards 1 of 3 are missing"), "{err}");
    // a run stopped half-way: keep the header, two finished lines and a line cut short, then
    // run again
    let lines = dir.path().join("part/shard-0-of-3.jsonl");
    let text = std::fs::read_to_string(&lines).unwrap();
    let kept: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(&lines, format!("{}\n{{\"case\": 3, \"val", kept.join("\n"))).unwrap();
    std::fs::remove_file(dir.path().join("part/shard-0-of-3.json")).unwrap();
    let o = taskilc(
        &["sweep", &file, "--out", "part", "--shard", "0/3"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("4 cases (2 run now)"), "{out}");
    // an edited sweep does not resume another's cases
    let edited = write(dir.path(), "s.toml", &SWEEP.replace("seed = 7", "seed = 8"));
    let o = taskilc(
        &["sweep", &edited, "--out", "part", "--shard", "0/3"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another sweep"), "{}", stderr(&o));
}

#[test]
fn bad_sweeps_are_refused_on_one_line() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, expect) in [
        (
            "unknown-path",
            SWEEP.replace("learning.phi", "learning.phii"),
            "learning.phii",
        ),
        (
            "wrong-type",
            SWEEP.replace("[1.0, 2.0]", "[\"fast\", 2.0]"),
            "control.zeta1",
        ),
        (
            "zero-steps",
            SWEEP.replace("steps = 3", "steps = 0"),
            "steps",
        ),
        (
            "bad-spread",
            SWEEP.replace("uniform = [20.5, 21.5]", "normal = [21.0, -1.0]"),
            "standard deviation",
        ),
        (
            "no-base",
            SWEEP.replace("base = \"lissajous\"", "base = \"nowhere.toml\""),
            "base",
        ),
    ] {
        let file = write(dir.path(), &format!("{name}.toml"), &text);
        let o = taskilc(&["sweep", &file, "--out", "o"], dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(expect), "{name}: {expect:?} not in {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(!dir.path().join("o").exists(), "{name}: output left behind");
    }
    let file = write(dir.path(), "s.toml", SWEEP);
    let o = taskilc(&["sweep", &file, "--shard", "3/3"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--shard = 3/3"), "{}", stderr(&o));
}

#[test]
fn kubernetes_indexed_jobs_shard_by_their_completion_index() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "s.toml", SWEEP);
    let o = taskilc(
        &[
            "sweep",
            &file,
            "--out",
            "whole",
            "--keep-records",
            "1",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // the kept case's trials as CSVs, the others' not
    assert!(
        dir.path()
            .join("whole/records/case-1/trial-04.csv")
            .exists()
    );
    assert!(!dir.path().join("whole/records/case-0").exists());
    for figure in ["band.png", "histogram.png"] {
        assert!(dir.path().join("whole").join(figure).exists(), "{figure}");
    }
    for index in 0..2 {
        let o = Command::new(env!("CARGO_BIN_EXE_taskilc"))
            .args([
                "sweep",
                &file,
                "--out",
                "k8s",
                "--shard-count",
                "2",
                "--quiet",
            ])
            .current_dir(dir.path())
            .env("JOB_COMPLETION_INDEX", index.to_string())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = taskilc(&["sweep", "merge", "k8s"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("k8s/results.csv")).unwrap(),
        std::fs::read(dir.path().join("whole/results.csv")).unwrap()
    );
    // without --shard-count the index alone is refused
    let o = Command::new(env!("CARGO_BIN_EXE_taskilc"))
        .args(["sweep", &file, "--out", "k8s2"])
        .current_dir(dir.path())
        .env("JOB_COMPLETION_INDEX", "0")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--shard-count"), "{}", stderr(&o));
}
