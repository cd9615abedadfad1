//! `taskilc run`: the trials streamed to their folder, the records kept as asked, the table.

use super::certify::certify_failure;
use super::common::{Failure, load, movie_message, out_dir, progress_bar, run_failure};
use crate::args::ExperimentArgs;
use crate::print::say;
use std::path::Path;
use taskilc::analysis::certificate;
use taskilc_experiment::Loaded;
use taskilc_output::{self as output, Outcome, StagedDir};
use taskilc_report::figures;

/// Prints the per-trial table.
pub(super) fn print_table(loaded: &Loaded, out: &Outcome) {
    // milliseconds below a second, so that a short run's time can be compared
    let compute = if out.simulate_s < 1.0 {
        format!("{:.1} ms", 1e3 * out.simulate_s)
    } else {
        format!("{:.3} s", out.simulate_s)
    };
    say!(
        "{}: {} trials, {compute} of compute",
        loaded.experiment.name,
        out.metrics.len(),
    );
    let contact = out.metrics.first().is_some_and(|m| m.contact.is_some());
    let measured = out.metrics.first().is_some_and(|m| m.measured.is_some());
    if measured && !contact {
        say!(
            "trial   rms error (m)   measured rms (m)   final error (m)   max torque (N m)   joint speed after T (rad/s)"
        );
        for m in &out.metrics {
            say!(
                "{:5}   {:13.6e}   {:16.6e}   {:15.6e}   {:16.4e}   {:27.3e}",
                m.trial,
                m.rms_error_m,
                m.measured.map_or(f64::NAN, |e| e.rms_error_m),
                m.final_error_m,
                m.max_torque_nm,
                m.max_joint_speed_after_t_radps
            );
        }
        return;
    }
    if out.metrics.first().is_some_and(|m| m.pen.is_some()) {
        // a pen that lifts between strokes: the force on the strokes, the pen's events
        say!(
            "trial   rms error on strokes (m)   rms force error on strokes (N)   min lambda on strokes (N)   max |phi| on paper (m)   touch-downs   late (s)   lift-offs in strokes"
        );
        for m in &out.metrics {
            let (Some(c), Some(p)) = (m.contact, m.pen) else {
                continue;
            };
            say!(
                "{:5}   {:24.6e}   {:30.6e}   {:25.4}   {:22.3e}   {:11}   {:8.3}   {:20}",
                m.trial,
                p.rms_stroke_error_m,
                c.rms_force_error_n,
                c.min_lambda_n,
                c.max_constraint_violation_m,
                p.touch_downs,
                p.max_delay_s,
                p.unplanned_lift_offs
            );
        }
        return;
    }
    if contact {
        say!(
            "trial   rms error (m)   max error (m)   rms force error (N)   min lambda (N)   max |phi| (m)   min joint height (m)"
        );
    } else {
        say!(
            "trial   rms error (m)   max error (m)   final error (m)   joint speed after T (rad/s)"
        );
    }
    for m in &out.metrics {
        match m.contact {
            Some(c) => say!(
                "{:5}   {:13.6e}   {:13.6e}   {:19.6e}   {:14.4}   {:13.3e}   {:20.4}",
                m.trial,
                m.rms_error_m,
                m.max_error_m,
                c.rms_force_error_n,
                c.min_lambda_n,
                c.max_constraint_violation_m,
                c.min_joint_height_m
            ),
            None => say!(
                "{:5}   {:13.6e}   {:13.6e}   {:15.6e}   {:27.3e}",
                m.trial,
                m.rms_error_m,
                m.max_error_m,
                m.final_error_m,
                m.max_joint_speed_after_t_radps
            ),
        }
    }
}

/// Most bytes of trial CSVs `run` writes by default before it keeps to the figure trials.
const DEFAULT_CSV_BYTES: f64 = 500e6;

/// The trials whose CSV `run` writes, from `--records` (or the default) for `trials` trials.
pub(super) fn records_to_write(
    arg: Option<&str>,
    loaded: &Loaded,
    trials: usize,
) -> Result<output::Written, Failure> {
    let exp = &loaded.experiment;
    let figures = figures::figure_trials(trials, exp.contact.is_some());
    let bad = |what: &str, why: String| Failure::from(format!("--records = {what}: {why}"));
    let all = || (1..=trials).collect::<Vec<_>>();
    let list = match arg {
        None => {
            // about 20 bytes per number in the CSV
            let columns = output::trial_columns(
                exp.robot.dof(),
                &exp.robot.task().names(),
                exp.contact.is_some(),
            )
            .len();
            let bytes = (trials * exp.samples() * columns) as f64 * 20.0;
            if bytes <= DEFAULT_CSV_BYTES {
                return Ok(output::Written {
                    trials: all(),
                    note: None,
                });
            }
            let list = plot_list(&figures);
            return Ok(output::Written {
                note: Some(format!(
                    "wrote the CSVs of trials {list} only: all {trials} would take about {:.1} GB; --records all writes every one",
                    bytes / 1e9
                )),
                trials: figures,
            });
        }
        Some(text) => output::parse_trials(text, trials).map_err(|why| bad(text, why))?,
    };
    Ok(output::Written {
        trials: list,
        note: None,
    })
}

/// `1, 3 and 10`.
pub(super) fn plot_list(trials: &[usize]) -> String {
    let items: Vec<String> = trials.iter().map(|t| t.to_string()).collect();
    match items.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => items.join(""),
    }
}

/// Runs the trials one by one into `dir`: each trial's CSV is written as it finishes (if it is
/// to be), and only the records the figures draw are kept, so memory does not grow with the
/// number of trials. A learned quantity that starts to grow is noted on stderr as it happens.
/// A trial that fails numerically stops the run: with no trial before it that is the failure,
/// else the outcome of the trials before it, marked as stopped, their CSVs named as a run of
/// that many trials names them.
pub(super) fn stream(
    loaded: &Loaded,
    dir: &Path,
    written: output::Written,
    quiet: bool,
) -> Result<Outcome, Failure> {
    let exp = &loaded.experiment;
    let progress = progress_bar(exp, quiet);
    let keep = figures::figure_trials(exp.trials, exp.contact.is_some());
    let keep = |trial| keep.contains(&trial);
    let mut watch = taskilc::record::Watch::new(exp.learns_force());
    let mut outcome = output::stream_trials(exp, loaded.integration, &keep, |rec, m| {
        progress.set_message(format!("rms {:.3e} m", m.rms_error_m));
        progress.inc(1);
        for note in watch.push(m) {
            progress.suspend(|| eprintln!("note: {}: {note}", loaded.source));
        }
        if written.trials.binary_search(&m.trial).is_ok() {
            output::write_trial_csv(&dir.join(output::trial_file(m.trial, exp.trials)), rec)?;
        }
        Ok(())
    })
    .map_err(|e| match e {
        output::StreamError::Run(e) => run_failure(loaded, e),
        output::StreamError::Output(message) => Failure::from(message),
    })?;
    progress.finish_and_clear();
    if let (Some(e), true) = (&outcome.stopped, outcome.metrics.is_empty()) {
        return Err(run_failure(
            loaded,
            taskilc::RunError::Simulation(e.clone()),
        ));
    }
    for w in &outcome.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    outcome.written = if outcome.stopped.is_some() {
        stopped_files(loaded, dir, written, outcome.metrics.len())?
    } else {
        written
    };
    if let Some(note) = &outcome.written.note {
        eprintln!("note: {}: {note}", loaded.source);
    }
    Ok(outcome)
}

/// The CSVs of a run stopped after `done` trials: those of the trials it ran, renamed as a run
/// of `done` trials names them (`trial-001.csv` of 100 planned is `trial-01.csv` of 12), which
/// is how the run's folder is read back; the note, if only some were written, says which.
fn stopped_files(
    loaded: &Loaded,
    dir: &Path,
    written: output::Written,
    done: usize,
) -> Result<output::Written, Failure> {
    let planned = loaded.experiment.trials;
    let trials: Vec<usize> = written.trials.into_iter().filter(|&t| t <= done).collect();
    for &t in &trials {
        let (from, to) = (output::trial_file(t, planned), output::trial_file(t, done));
        if from != to {
            std::fs::rename(dir.join(&from), dir.join(&to))
                .map_err(|e| format!("{}: {e}", dir.join(&from).display()))?;
        }
    }
    let note = written.note.map(|_| {
        format!(
            "wrote the CSVs of trials {} only (the figures' trials): --records all writes every one",
            plot_list(&trials)
        )
    });
    Ok(output::Written { trials, note })
}

/// `taskilc run`: a run that a trial stopped writes and prints the trials before it, then
/// fails with exit code 3.
pub fn run(
    args: &ExperimentArgs,
    trials: Option<usize>,
    records: Option<&str>,
    out: Option<&Path>,
    (quiet, certify): (bool, bool),
) -> Result<(), Failure> {
    let loaded = load(args, trials)?;
    if certify {
        // refused before anything runs
        certificate::certifiable(&loaded.experiment).map_err(|e| certify_failure(&loaded, e))?;
    }
    let written = records_to_write(records, &loaded, loaded.experiment.trials)?;
    // the output folder is checked (and staged) before anything is simulated
    let staged = StagedDir::new(&out_dir(out, &loaded.experiment.name), "summary.json")?;
    let outcome = stream(&loaded, staged.path(), written, quiet)?;
    let metadata = loaded.metadata();
    let run = output::Run {
        experiment: &loaded.experiment,
        integration: loaded.integration,
        metadata: &metadata,
        outcome: &outcome,
    };
    // files first, then the table: a closed terminal loses no output
    output::write_json(
        &staged.path().join("summary.json"),
        &output::summary_json(&run),
    )?;
    let stems = figures::write_figures(staged.path(), &run)?;
    // the player, from the files just written (a run that kept no records has none)
    let player = !outcome.written.trials.is_empty();
    if player {
        taskilc_report::animate::write_player(staged.path()).map_err(movie_message)?;
    } else {
        eprintln!("note: no animation.html: the run kept no trial records (--records none)");
    }
    // the certificate about the last trial, of a run that finished
    let cert = match (certify, &outcome.stopped) {
        (true, None) => {
            let options = certificate::CertifyOptions {
                predict: 5,
                ..Default::default()
            };
            let c = certificate::certify(&loaded.experiment, &options)
                .map_err(|e| certify_failure(&loaded, e))?;
            output::write_json(
                &staged.path().join("certificate.json"),
                &taskilc_report::certificate::certificate_json(&loaded.experiment, &metadata, &c),
            )?;
            taskilc_report::certificate::write_certificate_figures(
                staged.path(),
                &loaded.experiment,
                &metadata,
                &c,
            )?;
            Some(c)
        }
        (true, Some(_)) => {
            eprintln!("note: {}: no certificate: the run stopped", loaded.source);
            None
        }
        _ => None,
    };
    let html = taskilc_report::html::run::report_html(&run, &stems, player, cert.as_ref());
    let page = staged.path().join("report.html");
    std::fs::write(&page, html).map_err(|e| format!("{}: {e}", page.display()))?;
    let dir = staged.commit()?;
    print_table(&loaded, &outcome);
    if let Some(v) = run.verdict() {
        say!("{}", v.describe());
    }
    if let Some(c) = &cert {
        say!("certificate about trial {}: {}", c.trial, c.verdict());
    }
    say!("wrote {}", dir.display());
    match outcome.stopped {
        Some(e) => Err(run_failure(&loaded, taskilc::RunError::Simulation(e))),
        None => Ok(()),
    }
}
