//! The arguments every experiment command takes.

use clap::Args;
use std::path::PathBuf;

/// The experiment and the overrides applied to it.
#[derive(Args, Clone)]
pub struct ExperimentArgs {
    /// Experiment file (TOML) or built-in experiment name; the built-in Lissajous if omitted.
    pub experiment: Option<PathBuf>,
    /// Override a parameter by its path in the file, e.g. learning.phi=6,
    /// control.zeta1=1.5, initial.q0_deg[2]=70 (list positions count from 1); repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}
