//! The commands: each loads its experiment, runs it with a progress bar, prints a table and
//! writes its folder through the output and report crates.

use crate::{ExperimentArgs, say};
use std::path::Path;
use std::time::Instant;
use taskilc_experiment::{Loaded, Override, Source};
use taskilc_output::{self as output, Outcome, StagedDir};
use taskilc_report::movie::frames::MovieError;
use taskilc_report::{analysis, figures, paper as report};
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
const SET: &str = "--set";

/// A refusal of a run's player or GIF, in the command line's terms: the report crate says what
/// is wrong, this names the options that choose otherwise.
fn movie_message(e: MovieError) -> String {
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
fn shard_message(e: ShardError) -> String {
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
fn shard_run_message(e: ShardRunError) -> String {
    match e {
        ShardRunError::AnotherSweep(what) => format!("{what}: use another --out"),
        ShardRunError::Other(message) => message,
    }
}

/// Loads the experiment with its `--set` overrides, and `--trials` as `learning.trials`; prints
/// the warnings.
fn load(args: &ExperimentArgs, trials: Option<usize>) -> Result<Loaded, String> {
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
        .map_err(|e| e.line_naming_overrides(SET))?;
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
fn out_dir(out: Option<&Path>, name: &str) -> std::path::PathBuf {
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(name))
}

/// A trial that failed numerically (exit code 3, with what to try), or a refused experiment.
fn run_failure(loaded: &Loaded, e: taskilc::RunError) -> Failure {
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
fn progress_bar(exp: &taskilc::Experiment, quiet: bool) -> indicatif::ProgressBar {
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
fn simulate(loaded: &Loaded, quiet: bool) -> Result<Outcome, Failure> {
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

/// Prints the per-trial table.
fn print_table(loaded: &Loaded, out: &Outcome) {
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
fn records_to_write(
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
fn plot_list(trials: &[usize]) -> String {
    let items: Vec<String> = trials.iter().map(|t| t.to_string()).collect();
    match items.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => items.join(""),
    }
}

/// Runs the trials one by one into `dir`: each trial's CSV is written as it finishes (if it is
/// to be), and only the records the figures draw are kept, so memory does not grow with the
/// number of trials.
fn stream(
    loaded: &Loaded,
    dir: &Path,
    written: output::Written,
    quiet: bool,
) -> Result<Outcome, Failure> {
    let exp = &loaded.experiment;
    let progress = progress_bar(exp, quiet);
    let keep = figures::figure_trials(exp.trials, exp.contact.is_some());
    let keep = |trial| keep.contains(&trial);
    let mut outcome = output::stream_trials(exp, loaded.integration, &keep, |rec, m| {
        progress.set_message(format!("rms {:.3e} m", m.rms_error_m));
        progress.inc(1);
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
    for w in &outcome.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    if let Some(note) = &written.note {
        eprintln!("note: {}: {note}", loaded.source);
    }
    outcome.written = written;
    Ok(outcome)
}

/// `taskilc run`.
pub fn run(
    args: &ExperimentArgs,
    trials: Option<usize>,
    records: Option<&str>,
    out: Option<&Path>,
    quiet: bool,
) -> Result<(), Failure> {
    let loaded = load(args, trials)?;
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
    let html = taskilc_report::html::run::report_html(&run, &stems, player);
    let page = staged.path().join("report.html");
    std::fs::write(&page, html).map_err(|e| format!("{}: {e}", page.display()))?;
    let dir = staged.commit()?;
    print_table(&loaded, &outcome);
    if let Some(v) = outcome.verdict() {
        say!("{}", v.describe(&outcome.metrics));
    }
    say!("wrote {}", dir.display());
    Ok(())
}

/// `taskilc animate RUN_DIR [--gif FILE] [--trials LIST]`.
pub fn animate(dir: &Path, gif: Option<&Path>, trials: Option<&str>) -> Result<(), Failure> {
    let done = taskilc_report::animate::animate(dir, gif, trials).map_err(movie_message)?;
    say!("wrote {}", done.player.display());
    if let Some(note) = &done.note {
        say!("note: {note}");
    }
    if let Some((path, frames)) = &done.gif {
        say!(
            "wrote {} ({frames} frames at {} per second)",
            path.display(),
            taskilc_report::movie::gif::GIF_FPS
        );
    }
    Ok(())
}

/// `taskilc paper`.
pub fn paper(out: Option<&Path>, quiet: bool) -> Result<(), Failure> {
    let staged = StagedDir::new(&out_dir(out, "paper"), report::MARKER)?;
    let loaded = taskilc_experiment::presets::NAMES
        .iter()
        .map(|name| taskilc_experiment::preset(name).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let mut outcomes = Vec::new();
    for l in &loaded {
        for w in &l.warnings {
            eprintln!("warning: {}: {w}", l.source);
        }
        outcomes.push(simulate(l, quiet)?);
    }
    let simulate_s: f64 = outcomes.iter().map(|o| o.simulate_s).sum();
    let metadata: Vec<_> = loaded.iter().map(Loaded::metadata).collect();
    let runs: Vec<output::Run> = (loaded.iter().zip(&metadata).zip(&outcomes))
        .map(|((l, metadata), outcome)| output::Run {
            experiment: &l.experiment,
            integration: l.integration,
            metadata,
            outcome,
        })
        .collect();
    let (dir, times) = report::write_paper(staged, &runs)?;
    for (l, o) in loaded.iter().zip(&outcomes) {
        let m = &o.metrics;
        say!(
            "{:20} trial 1 rms {:.3e} m, trial {} rms {:.3e} m",
            l.experiment.name,
            m[0].rms_error_m,
            m.len(),
            m[m.len() - 1].rms_error_m
        );
    }
    say!(
        "simulation {simulate_s:.3} s, data files {:.3} s, figures {:.3} s",
        times.data_s,
        times.figures_s
    );
    say!("report: {}", dir.join("report.html").display());
    Ok(())
}

/// `taskilc studies`: the imperfect-world studies.
pub fn studies(out: Option<&Path>, quiet: bool) -> Result<(), Failure> {
    use taskilc_report::studies;
    let staged = StagedDir::new(&out_dir(out, "studies"), "studies.json")?;
    let started = std::time::Instant::now();
    if !quiet {
        eprintln!(
            "running {} experiments of {} studies on every core ...",
            studies::STUDIES
                .iter()
                .map(|s| s.variants.len())
                .sum::<usize>(),
            studies::STUDIES.len()
        );
    }
    let outcomes = studies::run_all()?;
    let elapsed = started.elapsed().as_secs_f64();
    let dir = studies::write_studies(staged, &outcomes)?;
    for (s, outs) in studies::STUDIES.iter().zip(&outcomes) {
        say!("{}", s.title);
        for o in outs {
            let m = &o.metrics;
            let stopped = o
                .failure
                .as_deref()
                .map_or(String::new(), |f| format!(", stopped: {f}"));
            say!(
                "  {:40} trial 1 {:.3e} m, trial {} {:.3e} m, floor {:.3e} m{stopped}",
                o.variant.label,
                m.first().map_or(f64::NAN, |m| m.rms_error_m),
                m.len(),
                m.last().map_or(f64::NAN, |m| m.rms_error_m),
                if m.is_empty() { f64::NAN } else { o.floor() }
            );
        }
    }
    say!(
        "{elapsed:.2} s; report: {}",
        dir.join("report.html").display()
    );
    Ok(())
}

/// `taskilc sweep FILE`: every case of a sweep, or one shard of it.
pub fn sweep(
    file: Option<&Path>,
    jobs: Option<usize>,
    out: Option<&Path>,
    (shard, shard_count): (Option<&str>, Option<usize>),
    keep_records: Option<&str>,
    quiet: bool,
) -> Result<(), Failure> {
    use taskilc_sweep::{Shard, Sweep};
    let Some(file) = file else {
        return Err(
            "taskilc sweep: give a sweep file (or `taskilc sweep merge DIR`); see --help"
                .to_string()
                .into(),
        );
    };
    if jobs == Some(0) {
        return Err("--jobs = 0: must be at least 1".to_string().into());
    }
    let sweep = Sweep::load(file).map_err(|e| e.to_string())?;
    let shard = match shard {
        Some(s) => Some(Shard::parse(s).map_err(shard_message)?),
        None => Shard::from_env(&|v| std::env::var(v).ok(), shard_count).map_err(shard_message)?,
    };
    let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep");
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(stem));
    let (shard, whole) = match shard {
        Some(s) => (s, s.n == 1),
        None => (Shard::ALL, true),
    };
    let keep: Vec<usize> = match keep_records {
        None => Vec::new(),
        Some(list) => list
            .split(',')
            .map(|t| {
                t.trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&id| id < sweep.cases())
                    .ok_or_else(|| {
                        format!(
                            "--keep-records = {list}: {t:?} is not a case of this sweep (0 to {})",
                            sweep.cases() - 1
                        )
                    })
            })
            .collect::<Result<_, _>>()?,
    };
    let total = shard.cases(sweep.cases()).len();
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(total as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] case {pos}/{len} (eta {eta})")
            .expect("valid template"),
    );
    bar.set_prefix(format!("{stem} shard {}/{}", shard.k, shard.n));
    let started = std::time::Instant::now();
    let ran = taskilc_sweep::run_shard(&sweep, shard, &dir, jobs, &|done, _| {
        bar.set_position(done as u64)
    })
    .map_err(shard_run_message)?;
    bar.finish_and_clear();
    // the kept cases again (a case is deterministic), every trial written
    for &id in keep.iter().filter(|id| *id % shard.n == shard.k) {
        keep_case(&sweep, id, &dir)?;
    }
    let elapsed = started.elapsed().as_secs_f64();
    if whole {
        let cases = taskilc_sweep::merge(&dir, &sweep)?;
        taskilc_report::sweep::write_figures(&dir, &sweep, &cases)?;
        let failed = cases.iter().filter(|c| c.status != "ok").count();
        let converged = cases.iter().filter(|c| c.converged == Some(true)).count();
        say!(
            "{}: {} cases ({ran} run now) in {elapsed:.2} s: {converged} converged, {failed} failed or refused",
            sweep.name,
            cases.len()
        );
        say!("wrote {}", dir.join("results.csv").display());
    } else {
        say!(
            "{}: shard {}/{}: {total} cases ({ran} run now) in {elapsed:.2} s; merge with `taskilc sweep merge {}` once every shard is done",
            sweep.name,
            shard.k,
            shard.n,
            dir.display()
        );
    }
    Ok(())
}

/// Runs case `id` of `sweep` again and writes each trial's CSV into `records/case-ID/` under
/// `dir`.
fn keep_case(sweep: &taskilc_sweep::Sweep, id: usize, dir: &Path) -> Result<(), Failure> {
    let loaded = sweep
        .base
        .load(&sweep.overrides(id))
        .map_err(|e| e.to_string())?;
    let exp = &loaded.experiment;
    let sub = dir.join("records").join(format!("case-{id}"));
    std::fs::create_dir_all(&sub).map_err(|e| format!("{}: {e}", sub.display()))?;
    let mut learner = exp
        .learner_with(loaded.integration)
        .map_err(|e| e.to_string())?;
    let mut rec = learner.new_record();
    for n in 1..=exp.trials {
        if learner.run_trial(&mut rec).is_err() {
            break;
        }
        output::write_trial_csv(&sub.join(format!("trial-{n:02}.csv")), &rec)?;
    }
    Ok(())
}

/// `taskilc sweep merge DIR`.
pub fn sweep_merge(dir: &Path) -> Result<(), Failure> {
    let manifest = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"))
        })
        .ok_or_else(|| {
            format!(
                "{}: no shard manifests (shard-K-of-N.json): nothing to merge",
                dir.display()
            )
        })?;
    let text =
        std::fs::read_to_string(&manifest).map_err(|e| format!("{}: {e}", manifest.display()))?;
    let m: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a shard manifest: {e}", manifest.display()))?;
    let file = m["file"].as_str().ok_or_else(|| {
        format!(
            "{}: not a shard manifest: no sweep file named",
            manifest.display()
        )
    })?;
    let sweep = taskilc_sweep::Sweep::load(Path::new(file)).map_err(|e| e.to_string())?;
    let cases = taskilc_sweep::merge(dir, &sweep)?;
    say!(
        "{}: merged {} cases into {}",
        sweep.name,
        cases.len(),
        dir.join("results.csv").display()
    );
    Ok(())
}

/// `taskilc paths`: the desired path as a figure, before any simulation.
pub fn paths(args: &ExperimentArgs, out: Option<&Path>) -> Result<(), Failure> {
    let loaded = load(args, None)?;
    let exp = &loaded.experiment;
    let staged = StagedDir::new(&out_dir(out, &format!("{}-paths", exp.name)), "paths.png")?;
    let preview = taskilc_report::preview::write_preview(
        staged.path(),
        exp,
        &loaded.metadata().title(&exp.name),
    )?;
    let dir = staged.commit()?;
    let (length, peak, (margin, at)) = preview.figures();
    say!(
        "{}: {} path, {:.4} m long in {:.3} s (then held {:.3} s), peak speed {:.4} m/s, reach margin at least {:.4} m (t = {:.3} s)",
        exp.name,
        exp.motion.kind(),
        length,
        exp.motion.duration(),
        exp.hold,
        peak,
        margin,
        at
    );
    say!("wrote {}", dir.display());
    Ok(())
}

/// `taskilc analyze`.
pub fn analyze(
    args: &ExperimentArgs,
    trials: Option<usize>,
    out: Option<&Path>,
    quiet: bool,
) -> Result<(), Failure> {
    let loaded = load(args, trials)?;
    let staged = StagedDir::new(
        &out_dir(out, &format!("{}-analysis", loaded.experiment.name)),
        "analysis.json",
    )?;
    let metadata = loaded.metadata();
    let ideal = analysis::ideal_of(&loaded.experiment, &metadata)?;
    let outcome = simulate(&loaded, quiet)?;
    let a = analysis::analyze(&loaded.experiment, ideal, &outcome);
    let run = output::Run {
        experiment: &loaded.experiment,
        integration: loaded.integration,
        metadata: &metadata,
        outcome: &outcome,
    };
    for w in &a.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    output::write_json(
        &staged.path().join("analysis.json"),
        &analysis::analysis_json(&run, &a),
    )?;
    analysis::write_figures(
        staged.path(),
        &run,
        &a,
        ("fig13-inputs", "fig14-eigenvalues"),
    )?;
    let dir = staged.commit()?;
    say!(
        "{}: ideal motion reproduces the path to {:.3e} m; rms |v_d| = {:.4} N",
        loaded.experiment.name,
        a.ideal.max_path_error(),
        a.ideal.rms_input()
    );
    say!("trial   rms |v_n - v_d| (N)   min eig (N s/m)   E_dn(end) (J)   dissipation (J)");
    for t in &a.trials {
        say!(
            "{:5}   {:19.4e}   {:15.4}   {:13.3e}   {:15.3e}",
            t.trial,
            t.rms_input_error,
            t.min_eigenvalue.0,
            t.energy_final,
            t.dissipation
        );
    }
    say!("wrote {}", dir.display());
    Ok(())
}

/// `taskilc inspect`.
pub fn inspect(
    args: &ExperimentArgs,
    q: Option<Vec<f64>>,
    qdot: Option<Vec<f64>>,
) -> Result<(), Failure> {
    let loaded = load(args, None)?;
    let exp = &loaded.experiment;
    let given_deg = q.clone();
    let q = match q {
        Some(deg) => deg.iter().map(|d| d.to_radians()).collect(),
        None => exp.q0.to_vec(),
    };
    let qdot = qdot.unwrap_or_else(|| vec![0.0; exp.robot.dof()]);
    let s = exp.state_report(&q, &qdot).map_err(|e| {
        // name the flag (in the file's source), and --q in the degrees it was given
        let flag = format!("--{}", e.path);
        let value = match &given_deg {
            Some(deg) if e.path == "q" => taskilc::error::list(deg),
            Some(deg) if e.path.starts_with("q[") => deg
                .iter()
                .find(|d| !d.is_finite())
                .map_or(e.value.clone(), |d| d.to_string()),
            _ => e.value.clone(),
        };
        format!("{}: {flag} = {value}: {}", loaded.source, e.reason)
    })?;
    let report = output::inspect_json(exp, &loaded.integration, &q, &qdot, &s);
    say!(
        "{}",
        serde_json::to_string_pretty(&report).expect("JSON of numbers")
    );
    Ok(())
}

/// `taskilc learn`.
pub fn learn(
    args: &ExperimentArgs,
    log: &Path,
    feedforward: Option<&Path>,
    out: &Path,
    trial: usize,
) -> Result<(), Failure> {
    let loaded = load(args, None)?;
    let exp = &loaded.experiment;
    if trial == 0 {
        return Err("--trial = 0: trials count from 1".to_string().into());
    }
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    if same(out, log) || feedforward.is_some_and(|f| same(out, f)) {
        return Err(format!(
            "--out = {}: is an input of this command; write the next feedforward to a new file",
            out.display()
        )
        .into());
    }
    let learned = output::logs::learn(exp, log, feedforward, trial).map_err(|e| e.to_string())?;
    let csv = output::logs::feedforward_csv(exp, &learned.v, &learned.sigma);
    output::logs::write_file_atomically(out, &csv)?;
    let m = &learned.metrics;
    say!(
        "{}: trial {} from {}: rms error {:.6e} m, max {:.6e} m, final {:.6e} m, rms velocity error {:.6e} m/s",
        exp.name,
        m.trial,
        log.display(),
        m.rms_error_m,
        m.max_error_m,
        m.final_error_m,
        m.rms_velocity_error_mps
    );
    if let Some(c) = m.contact {
        say!(
            "contact: rms force error {:.6e} N, min lambda {:.4} N",
            c.rms_force_error_n,
            c.min_lambda_n
        );
    }
    say!(
        "wrote {} (the feedforward of trial {}: {} samples, learning law {})",
        out.display(),
        m.trial + 1,
        learned.v.len(),
        exp.learning.name()
    );
    Ok(())
}
