//! Running an experiment's trials one by one, keeping only the records asked for: what `run`
//! does on the command line and `Experiment.run` in Python, so both give the same outcome.

use crate::{Outcome, Written};
use std::time::Instant;
use taskilc::sim::step_size::Integration;
use taskilc::{Experiment, RunError, TrialMetrics, TrialRecord};

/// Why [`stream_trials`] gave no outcome: the experiment refused, or what the caller did with
/// a trial failed. A trial that fails numerically does not: it stops the run, whose outcome
/// says so ([`Outcome::stopped`]).
#[derive(Debug)]
pub enum StreamError {
    /// The experiment was refused.
    Run(RunError),
    /// The caller's handling of a trial failed (a file that could not be written).
    Output(String),
}

/// Runs every trial of the experiment into one reused record, calls `each` after each trial,
/// and keeps the records of the trials `keep` accepts (by number, from 1), so memory grows
/// only with what is kept. The experiment is not checked again: `integration` is what its
/// check returned ([`Experiment::check`], or a load's `Loaded::integration`; an experiment
/// changed since must be checked again).
/// The outcome's `simulate_s` counts the compute alone (the learner, its record and the
/// trials, as the criterion bench `lissajous/10-trial learning run, checked at load` times
/// them), not the time spent in `each`; its warnings are those of the trials (a stray from the
/// path, a pen lifting off or, held on the paper, pulling it, the joint limits); `written` is
/// left empty for the caller.
///
/// A trial that fails numerically stops the run: the outcome holds the trials before it, the
/// failure in `stopped`, and (when `keep` accepts the planned last trial, as the figures'
/// choice does) the record of the last trial that finished, which stands in for it.
pub fn stream_trials(
    exp: &Experiment,
    integration: Integration,
    keep: &dyn Fn(usize) -> bool,
    mut each: impl FnMut(&TrialRecord, &TrialMetrics) -> Result<(), String>,
) -> Result<Outcome, StreamError> {
    stream_trials_while(exp, integration, keep, |rec, m| each(rec, m).map(|()| true))
}

/// [`stream_trials`] whose `each` may also end the run after a trial, keeping it and every
/// trial before: `Ok(false)` stops (an interrupt that leaves what finished), `Ok(true)` goes
/// on. The outcome then holds fewer trials than the experiment's.
pub fn stream_trials_while(
    exp: &Experiment,
    integration: Integration,
    keep: &dyn Fn(usize) -> bool,
    mut each: impl FnMut(&TrialRecord, &TrialMetrics) -> Result<bool, String>,
) -> Result<Outcome, StreamError> {
    let started = Instant::now();
    let mut learner = exp
        .learner_with(integration)
        .map_err(|e| StreamError::Run(RunError::from(e)))?;
    // two records, taken in turn: a trial that fails leaves the one before it whole
    let (mut rec, mut done) = (learner.new_record(), learner.new_record());
    let mut simulate_s = started.elapsed().as_secs_f64();
    let (mut records, mut metrics, mut warnings) = (Vec::new(), Vec::new(), Vec::new());
    // where the warning of a held pen pulling on the paper goes: at its first trial
    let mut pulled_at = None;
    let mut stopped = None;
    let mut ended_early = false;
    for _ in 0..exp.trials {
        let started = Instant::now();
        let m = learner.run_trial(&mut rec);
        simulate_s += started.elapsed().as_secs_f64();
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                stopped = Some(e);
                break;
            }
        };
        std::mem::swap(&mut rec, &mut done);
        let go_on = each(&done, &m).map_err(StreamError::Output)?;
        warnings.extend(done.stray_warning());
        match (m.pen, m.lift_off_warning()) {
            (Some(_), w) => warnings.extend(w),
            (None, Some(_)) if pulled_at.is_none() => pulled_at = Some(warnings.len()),
            _ => {}
        }
        if keep(m.trial) {
            records.push(done.clone());
        }
        metrics.push(m);
        if !go_on {
            ended_early = true;
            break;
        }
    }
    let last = metrics.last().map(|m| m.trial);
    let kept_last = records.last().map(|r| r.trial) == last;
    if (stopped.is_some() || ended_early) && last.is_some() && !kept_last && keep(exp.trials) {
        records.push(done);
    }
    if let (Some(at), Some(w)) = (pulled_at, TrialMetrics::negative_force_summary(&metrics)) {
        warnings.insert(at, w);
    }
    let saturates = exp.limits.as_ref().is_some_and(|l| l.enforce);
    warnings.extend(TrialMetrics::limit_summary(&metrics, saturates));
    Ok(Outcome {
        records,
        metrics,
        simulate_s,
        warnings,
        written: Written::default(),
        stopped,
    })
}

/// Reads a list of trials of a run of `trials` trials, as the command line's and Python's
/// choice of records takes it: `all`, `none`, or numbers and `first`/`last` joined by commas (`1,3,last`); returns
/// the trial numbers ascending without repeats, or why the text is refused.
pub fn parse_trials(text: &str, trials: usize) -> Result<Vec<usize>, String> {
    match text.trim() {
        "all" => return Ok((1..=trials).collect()),
        "none" => return Ok(Vec::new()),
        _ => {}
    }
    let mut list = Vec::new();
    for item in text.split(',').map(str::trim) {
        let n = match item {
            "first" => 1,
            "last" => trials,
            _ => item.parse::<usize>().map_err(|_| {
                format!("{item:?} is not a trial number (all, none, or numbers like 1,3,10)")
            })?,
        };
        if n == 0 || n > trials {
            return Err(format!("trial {n} is not one of the {trials} trials"));
        }
        list.push(n);
    }
    list.sort_unstable();
    list.dedup();
    Ok(list)
}

#[cfg(test)]
mod tests {
    use super::parse_trials;

    #[test]
    fn trial_lists() {
        assert_eq!(parse_trials("all", 3).unwrap(), vec![1, 2, 3]);
        assert_eq!(parse_trials(" none ", 3).unwrap(), Vec::<usize>::new());
        assert_eq!(parse_trials("last, 1,first", 10).unwrap(), vec![1, 10]);
        assert!(
            parse_trials("0", 3)
                .unwrap_err()
                .contains("not one of the 3")
        );
        assert!(
            parse_trials("4", 3)
                .unwrap_err()
                .contains("not one of the 3")
        );
        assert!(
            parse_trials("two", 3)
                .unwrap_err()
                .contains("\"two\" is not a trial")
        );
    }
}
