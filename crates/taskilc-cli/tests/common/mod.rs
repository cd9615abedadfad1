//! Helpers shared by the end-to-end test binaries.
#![allow(dead_code)]

use std::path::Path;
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
