//! What the commands share: a failure and its exit code, the command line's wording of the
//! libraries' refusals, loading an experiment with its overrides, the output folder, the
//! progress bar and the simulation of its trials.

use crate::args::ExperimentArgs;
use std::path::Path;
use std::time::Instant;
use taskilc_experiment::{Loaded, Override, Source};
use taskilc_output::Outcome;
use taskilc_report::movie::frames::MovieError;
use taskilc_sweep::{JobArray, ShardError, ShardRunError};

/// Why a command stopped: the message (one line) and the exit code.
#[derive(Debug)]
pub struct Failure {
    /// Exit code: [`BAD_INPUT`] or [`NUMERICAL`].
    pub code: u8,
    /// One line for stderr.
    pub message: String,
}

/// Exit code of a refused input: a file, an override, an argument.
pub const BAD_INPUT: u8 = 2;

/// Exit code of a run that failed numerically: a trial whose state blew up.
pub const NUMERICAL: u8 = 3;

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Self {
            code: BAD_INPUT,
            message,
        }
    }
}

/// The command line's option for the overrides the experiment crate reads: its refusals name
/// them so ([`taskilc_experiment::InputError::line_naming_overrides`]).
pub(super) const SET: &str = "--set";

/// A refusal of a run's player or GIF, in the command line's terms: the report crate says what
/// is wrong, this names the options that choose otherwise.
pub(super) fn movie_message(e: MovieError) -> String {
    match e {
        MovieError::NoRecords { dir } => format!(
            "{dir}: the run kept no trial records (--records none); run it again with --records all"
        ),
        MovieError::Trials { list, why } => format!("--trials {list}: {why}"),
        MovieError::TrialsWithoutGif => {
            "--trials chooses the GIF's trials: give --gif FILE too".into()
        }
        MovieError::Other(message) => message,
    }
}

/// A refused shard, in the command line's terms: `--shard` and `--shard-count` named.
pub(super) fn shard_message(e: ShardError) -> String {
    match e {
        ShardError::NotKOfN { text, from } => {
            let from = match from {
                Some(JobArray::Slurm) => " (from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT)",
                Some(JobArray::Kubernetes) => " (from JOB_COMPLETION_INDEX and --shard-count)",
                None => "",
            };
            format!("--shard = {text}: must be K/N with 0 <= K < N, e.g. 0/4{from}")
        }
        ShardError::NoJobCount => {
            "JOB_COMPLETION_INDEX is set: give the Job's completions with --shard-count".into()
        }
        other => other.to_string(),
    }
}

/// A shard that did not run, in the command line's terms: another sweep's folder is fixed by
/// another `--out`.
pub(super) fn shard_run_message(e: ShardRunError) -> String {
    match e {
        ShardRunError::AnotherSweep(what) => format!("{what}: use another --out"),
        ShardRunError::Other(message) => message,
    }
}

/// Loads the experiment with its `--set` overrides, and `--trials` as `learning.trials`; prints
/// the warnings.
pub(super) fn load(args: &ExperimentArgs, trials: Option<usize>) -> Result<Loaded, String> {
    let mut overrides = args
        .set
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.line_naming_overrides(SET))?;
    if let Some(n) = trials {
        overrides.push(Override::trials(n));
    }
    let loaded = Source::resolve(args.experiment.as_deref())
        .and_then(|s| s.load(&overrides))
        .map_err(|e| match trials {
            // the count the user typed as --trials, named so
            Some(n) if e.path == "learning.trials" => format!("--trials = {n}: {}", e.reason),
            _ => e.line_naming_overrides(SET),
        })?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    let taskilc::sim::step_size::Integration {
        substeps, stable, ..
    } = loaded.integration;
    if substeps > 1 && stable.limit_s.is_finite() {
        eprintln!(
            "note: {}: {substeps} RK4 substeps per sample of {} s: the closed loop's stable step along the path is {:.4} ms",
            loaded.source,
            loaded.experiment.dt,
            stable.limit_s * 1e3
        );
    }
    Ok(loaded)
}

/// `--out`, or `out/<name>`.
pub(super) fn out_dir(out: Option<&Path>, name: &str) -> std::path::PathBuf {
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(name))
}

/// A trial that failed numerically (exit code 3, with what to try), or a refused experiment.
pub(super) fn run_failure(loaded: &Loaded, e: taskilc::RunError) -> Failure {
    let code = match e {
        taskilc::RunError::Simulation(_) => NUMERICAL,
        _ => BAD_INPUT,
    };
    Failure {
        code,
        message: loaded.run_error_message(&e),
    }
}

/// A progress bar over the trials on stderr (hidden if `quiet`).
pub(super) fn progress_bar(exp: &taskilc::Experiment, quiet: bool) -> indicatif::ProgressBar {
    let progress = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(exp.trials as u64)
    };
    progress.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] trial {pos}/{len} {msg} (eta {eta})",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    progress.set_prefix(exp.name.clone());
    progress
}

/// Runs every trial, keeping every record, with a progress bar on stderr (unless `quiet`).
pub(super) fn simulate(loaded: &Loaded, quiet: bool) -> Result<Outcome, Failure> {
    let exp = &loaded.experiment;
    let progress = progress_bar(exp, quiet);
    let started = Instant::now();
    let records = exp
        .run_with(loaded.integration, |_, m| {
            progress.set_message(format!("rms {:.3e} m", m.rms_error_m));
            progress.inc(1);
        })
        .map_err(|e| run_failure(loaded, e))?;
    let simulate_s = started.elapsed().as_secs_f64();
    progress.finish_and_clear();
    let outcome = Outcome::from_records(exp, records, simulate_s);
    for w in &outcome.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    Ok(outcome)
}
