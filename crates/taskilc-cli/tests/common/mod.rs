//! Helpers shared by the end-to-end test binaries.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The built-in default experiment file.
pub const EXPERIMENT: &str = include_str!("../../../../experiments/lissajous.toml");

/// Runs the `taskilc` binary in `cwd`.
pub fn taskilc(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskilc"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run taskilc")
}

/// A JSON file, parsed.
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A run's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Writes `text` as an experiment file, runs it, and checks the refusal: exit code 2, one
/// line naming the file and every `expect`ed fragment, no panic, nothing written.
pub fn refused(name: &str, text: &str, expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let o = taskilc(&["run", file.to_str().unwrap(), "--out", "res"], dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{name}: not one line: {err}"
    );
    assert!(
        err.contains(&format!("{name}.toml")),
        "{name}: file not named: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{name}: {e:?} not in: {err}");
    }
    assert!(
        !dir.path().join("res").exists(),
        "{name}: output left behind"
    );
    let left: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(left, vec![file], "{name}: stray files");
}

pub fn edit(from: &str, to: &str) -> String {
    assert!(EXPERIMENT.contains(from), "fixture line {from:?} not found");
    EXPERIMENT.replacen(from, to, 1)
}
