//! # taskilc-output
//!
//! What a run leaves on disk: folders that appear whole or not at all ([`StagedDir`]), one CSV
//! per trial ([`write_trial_csv`], columns in [`trial_columns`]) and the JSON summary
//! ([`summary_json`]). Shared by the command-line tool and every later front end.
#![warn(missing_docs)]

mod csv;
mod json;
mod staged;

pub use crate::csv::{trial_columns, write_trial_csv};
pub use json::{inspect_json, metrics_json, summary_json, write_json};
pub use staged::StagedDir;

use taskilc::{TrialMetrics, TrialRecord};

/// The recorded trials of one experiment and their figures of merit.
#[derive(Debug)]
pub struct Outcome {
    /// Every trial's signals.
    pub records: Vec<TrialRecord>,
    /// Per-trial metrics.
    pub metrics: Vec<TrialMetrics>,
    /// Compute time of simulation and learning (s).
    pub simulate_s: f64,
    /// What the run noticed: a trial that strayed from the path, a pen lifting off.
    pub warnings: Vec<String>,
}

impl Outcome {
    /// What the trials say about learning as a whole, with two trials or more.
    pub fn verdict(&self) -> Option<taskilc::Verdict> {
        taskilc::Verdict::of(&self.metrics)
    }

    /// The outcome of `exp`'s trials: each record's metrics, and the warning of every trial
    /// whose contact force turned negative; `simulate_s` is the compute time they took.
    pub fn from_records(
        exp: &taskilc::Experiment,
        records: Vec<TrialRecord>,
        simulate_s: f64,
    ) -> Self {
        let t_end = exp.motion.duration();
        let metrics: Vec<TrialMetrics> = records.iter().map(|r| r.metrics(t_end)).collect();
        let warnings = metrics
            .iter()
            .filter_map(|m| m.lift_off_warning())
            .collect();
        Self {
            records,
            metrics,
            simulate_s,
            warnings,
        }
    }
}

/// Writes `summary.json` and `trial-NN.csv` into `dir`.
pub fn write_data(
    dir: &std::path::Path,
    loaded: &taskilc_experiment::Loaded,
    out: &Outcome,
) -> Result<(), String> {
    for rec in &out.records {
        write_trial_csv(&dir.join(format!("trial-{:02}.csv", rec.trial)), rec)?;
    }
    write_json(&dir.join("summary.json"), &summary_json(loaded, out))
}
