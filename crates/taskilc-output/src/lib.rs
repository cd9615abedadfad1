//! # taskilc-output
//!
//! What a run leaves on disk: folders that appear whole or not at all ([`StagedDir`]), one CSV
//! per trial ([`write_trial_csv`], columns in [`trial_columns`]) and the JSON summary
//! ([`summary_json`]) of a [`Run`]: the core's experiment and trials with a small
//! [`Metadata`], so that an experiment built in code writes the same files as one loaded from
//! a file. Shared by the command-line tool and every later front end.
#![warn(missing_docs)]

mod csv;
mod json;
pub mod logs;
pub mod run_dir;
mod staged;
mod trials;

pub use crate::csv::{trial_columns, trial_header, trial_row, write_trial_csv};
pub use json::{chain_json, inspect_json, metrics_json, summary_json, write_json};
pub use staged::StagedDir;
pub use trials::{StreamError, parse_trials, stream_trials, stream_trials_while};

pub use taskilc_experiment::Metadata;

use taskilc::sim::step_size::Integration;
use taskilc::{Experiment, TrialMetrics, TrialRecord};

/// One experiment's run, as its files describe it: the experiment, how it was integrated,
/// what is said of it besides, and what its trials did. What [`write_data`] and
/// [`summary_json`] write, and the figures and reports of `taskilc-report` draw. A loaded file
/// gives the first three (`experiment`, `integration`, [`Loaded::metadata`]); an experiment
/// built in code gives its own, its [`Experiment::check`] and [`Metadata::in_code`].
///
/// [`Loaded::metadata`]: taskilc_experiment::Loaded::metadata
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// The experiment that ran.
    pub experiment: &'a Experiment,
    /// How it was integrated: what [`Experiment::check`] returned.
    pub integration: Integration,
    /// Its source, description, parameters, overrides and warnings.
    pub metadata: &'a Metadata,
    /// What its trials did.
    pub outcome: &'a Outcome,
}

impl Run<'_> {
    /// What its trials say about learning as a whole ([`Outcome::verdict`]).
    pub fn verdict(&self) -> Option<taskilc::Verdict> {
        self.outcome.verdict(self.experiment)
    }
}

/// The recorded trials of one experiment and their figures of merit.
#[derive(Debug)]
pub struct Outcome {
    /// The recorded trials kept, in order: every trial's, or (a run that streams its trials to
    /// disk) only those the figures draw.
    pub records: Vec<TrialRecord>,
    /// Per-trial metrics.
    pub metrics: Vec<TrialMetrics>,
    /// Compute time of simulation and learning (s).
    pub simulate_s: f64,
    /// What the run noticed: a trial that strayed from the path, a pen lifting off.
    pub warnings: Vec<String>,
    /// The trials whose CSV was written, and why only those if not all.
    pub written: Written,
    /// The trial that failed numerically and stopped the run, if one did: `records` and
    /// `metrics` are then those of the trials before it.
    pub stopped: Option<taskilc::SimError>,
}

/// Which trials' CSVs a run wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Written {
    /// Trial numbers, ascending.
    pub trials: Vec<usize>,
    /// Why not every trial's, when so.
    pub note: Option<String>,
}

impl Outcome {
    /// What the trials of `exp` say about learning as a whole ([`taskilc::Verdict`]): the
    /// path's error and, when `exp` learns the force, the force error; and the stop, if a
    /// trial stopped the run. With two trials or more, or one before a stop.
    pub fn verdict(&self, exp: &Experiment) -> Option<taskilc::Verdict> {
        let stop = self.stopped.as_ref().map(taskilc::SimError::stop);
        taskilc::Verdict::of(&self.metrics, exp.learns_force(), stop)
    }

    /// The outcome of `exp`'s trials: each record's metrics, and the warning of every trial
    /// whose contact force turned negative; `simulate_s` is the compute time they took.
    pub fn from_records(
        exp: &taskilc::Experiment,
        records: Vec<TrialRecord>,
        simulate_s: f64,
    ) -> Self {
        let t_end = exp.motion.duration();
        let metrics: Vec<TrialMetrics> = (records.iter())
            .map(|r| {
                let mut m = r.metrics(t_end);
                m.limits = (exp.limits.as_ref()).map(|l| r.limit_metrics(l, exp.dt));
                m
            })
            .collect();
        // a lifting pen's warnings trial by trial, a held pen's pulling on the paper once
        let mut warnings: Vec<String> = (metrics.iter())
            .filter(|m| m.pen.is_some())
            .filter_map(|m| m.lift_off_warning())
            .collect();
        warnings.extend(TrialMetrics::negative_force_summary(&metrics));
        let saturates = exp.limits.as_ref().is_some_and(|l| l.enforce);
        warnings.extend(TrialMetrics::limit_summary(&metrics, saturates));
        Self {
            written: Written {
                trials: records.iter().map(|r| r.trial).collect(),
                note: None,
            },
            records,
            metrics,
            simulate_s,
            warnings,
            stopped: None,
        }
    }
}

/// The file of trial `trial` of `trials`: `trial-01.csv`, with as many digits as the last trial
/// needs (at least two).
pub fn trial_file(trial: usize, trials: usize) -> String {
    let width = trials.to_string().len().max(2);
    format!("trial-{trial:0width$}.csv")
}

/// Writes `summary.json` and one CSV per record of the run's outcome into `dir`.
pub fn write_data(dir: &std::path::Path, run: &Run) -> Result<(), String> {
    let trials = run.outcome.metrics.len();
    for rec in &run.outcome.records {
        write_trial_csv(&dir.join(trial_file(rec.trial, trials)), rec)?;
    }
    write_json(&dir.join("summary.json"), &summary_json(run))
}
