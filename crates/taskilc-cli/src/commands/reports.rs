//! The other commands: `animate`, `paper`, `studies`, `paths`, `analyze`, `inspect`, `learn`.

use super::common::{Failure, load, movie_message, out_dir, simulate};
use crate::args::ExperimentArgs;
use crate::print::say;
use std::path::Path;
use taskilc_experiment::Loaded;
use taskilc_output::{self as output, StagedDir};
use taskilc_report::{analysis, paper as report};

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
