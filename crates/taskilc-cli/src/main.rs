//! `taskilc`: run iterative-learning experiments on redundant arms and write their reports.
//!
//! A thin front end: it reads experiment files ([`config`]), drives the library's learning loop,
//! and writes CSV, JSON and figures ([`output`], [`plot`]). Every failure the user can fix is one
//! line on stderr and exit code 2.

mod config;
mod output;
mod plot;

use clap::{Parser, Subcommand};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use taskilc::{JointVector, TrialMetrics, Workspace, dynamics, kinematics};

#[derive(Parser)]
#[command(
    name = "taskilc",
    version,
    about = "Iterative learning control of redundant arms in task space",
    long_about = "Iterative learning control of redundant arms in task space, after Arimoto, \
                  Sekimoto and Kawamura. With no experiment file, commands use the built-in \
                  Lissajous experiment (experiments/lissajous.toml)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment's trials and write summary.json, one CSV per trial and a figure.
    Run {
        /// Experiment file (TOML); the built-in Lissajous experiment if omitted.
        experiment: Option<PathBuf>,
        /// Output folder (default: out/<experiment name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not show the progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Print, as JSON, the robot, the gains and the dynamics at q(0) or at a given state.
    Inspect {
        /// Experiment file (TOML); the built-in Lissajous experiment if omitted.
        experiment: Option<PathBuf>,
        /// Joint angles in degrees, comma-separated (default: the experiment's q(0)).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q: Option<Vec<f64>>,
        /// Joint velocities in rad/s, comma-separated (default: at rest).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        qd: Option<Vec<f64>>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            experiment,
            out,
            quiet,
        } => run(experiment.as_deref(), out.as_deref(), quiet),
        Command::Inspect { experiment, q, qd } => inspect(experiment.as_deref(), q, qd),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}

fn metrics_json(m: &TrialMetrics) -> serde_json::Value {
    json!({
        "trial": m.trial,
        "rms_error_m": m.rms_error_m,
        "max_error_m": m.max_error_m,
        "final_error_m": m.final_error_m,
        "rms_velocity_error_mps": m.rms_velocity_error_mps,
        "max_joint_speed_after_T_radps": m.max_joint_speed_after_t_radps,
    })
}

fn run(path: Option<&Path>, out: Option<&Path>, quiet: bool) -> Result<(), String> {
    let loaded = config::load(path).map_err(|e| e.0)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    let exp = &loaded.experiment;
    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(&exp.name));

    // simulate and learn, files excluded from the timing
    let progress = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(exp.trials as u64)
    };
    progress.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] trial {pos}/{len} {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    progress.set_prefix(exp.name.clone());
    let started = Instant::now();
    let records = exp
        .run(|_, m| {
            progress.set_message(format!("rms {:.3e} m", m.rms_error_m));
            progress.inc(1);
        })
        .map_err(|e| {
            let hint = match e {
                taskilc::RunError::Simulation(_) => {
                    " (the closed loop is unstable: try a smaller simulation.dt_s or gentler gains)"
                }
                _ => "",
            };
            format!("{}: {e}{hint}", loaded.source)
        })?;
    let simulate_s = started.elapsed().as_secs_f64();
    progress.finish_and_clear();

    let t_end = exp.motion.duration();
    let metrics: Vec<TrialMetrics> = records.iter().map(|r| r.metrics(t_end)).collect();
    println!(
        "{}: {} trials, {:.3} s simulated compute",
        exp.name,
        metrics.len(),
        simulate_s
    );
    println!("trial   rms error (m)   max error (m)   final error (m)");
    for m in &metrics {
        println!(
            "{:5}   {:13.6e}   {:13.6e}   {:15.6e}",
            m.trial, m.rms_error_m, m.max_error_m, m.final_error_m
        );
    }

    // write everything into a staging folder, then move it into place
    let staged = output::StagedDir::new(&out_dir, "summary.json")?;
    for rec in &records {
        output::write_trial_csv(&staged.file(&format!("trial-{:02}.csv", rec.trial)), rec)?;
    }
    let fig = plot::PathFigure {
        title: format!("{}: endpoint paths (Fig. 3)", exp.name),
        robot: &exp.robot,
        records: &records,
        shown: plot::fig3_trials(records.len()),
    };
    plot::write_path_png(&staged.file("fig03-paths.png"), &fig)?;
    let summary = json!({
        "experiment": exp.name,
        "description": loaded.description,
        "source": loaded.source,
        "robot": { "name": exp.robot.name, "dof": exp.robot.dof() },
        "parameters": {
            "q0_deg": exp.q0.iter().map(|q| q.to_degrees()).collect::<Vec<_>>(),
            "duration_s": exp.motion.duration(),
            "hold_s": exp.hold,
            "k_npm": exp.gains.k,
            "zeta0": exp.gains.zeta0,
            "zeta1": exp.gains.zeta1,
            "damping_nms": exp.damping_values().to_vec(),
            "learning_law": exp.learning.name(),
            "phi": exp.learning.phi(),
            "trials": exp.trials,
            "dt_s": exp.dt,
            "samples_per_trial": exp.samples(),
        },
        "condition": {
            "phi": exp.learning.phi(),
            "phi_bound": exp.gains.phi_bound(),
            "holds": exp.condition_holds(),
        },
        "warnings": loaded.warnings,
        "trials": metrics.iter().map(metrics_json).collect::<Vec<_>>(),
        "timing": { "simulate_s": simulate_s },
    });
    output::write_json(&staged.file("summary.json"), &summary)?;
    let dir = staged.commit()?;
    println!("wrote {}", dir.display());
    Ok(())
}

fn inspect(path: Option<&Path>, q: Option<Vec<f64>>, qd: Option<Vec<f64>>) -> Result<(), String> {
    let loaded = config::load(path).map_err(|e| e.0)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    let exp = &loaded.experiment;
    let n = exp.robot.dof();
    let check = |name: &str, v: &[f64]| -> Result<(), String> {
        if v.len() != n {
            return Err(format!(
                "--{name}: {} values given, the robot has {n} joints",
                v.len()
            ));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(format!("--{name}: {x} is not a finite number"));
        }
        Ok(())
    };
    let q = match q {
        Some(v) => {
            check("q", &v)?;
            JointVector::from_degrees(&v)
        }
        None => exp.q0,
    };
    let qd = match qd {
        Some(v) => {
            check("qd", &v)?;
            JointVector::from_slice(&v)
        }
        None => JointVector::zeros(n),
    };
    let mut ws = Workspace::new(&exp.robot);
    kinematics::forward_kinematics(&exp.robot, &mut ws, &q);
    dynamics::mass_matrix(&exp.robot, &mut ws);
    let h = dynamics::bias_torques(&exp.robot, &mut ws, &qd);
    let x = ws.task_position();
    let xdot = ws.task_velocity(&qd);
    let mass: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| ws.mass_matrix(i, j)).collect())
        .collect();
    let jac: Vec<Vec<f64>> = (0..2)
        .map(|r| (0..n).map(|c| ws.task_jacobian(r, c)).collect())
        .collect();
    let report = json!({
        "experiment": exp.name,
        "robot": exp.robot.name,
        "dof": n,
        "q0_rad": exp.q0.to_vec(),
        "q_rad": q.to_vec(),
        "qd_radps": qd.to_vec(),
        "x0_m": [x.x, x.y],
        "xdot_mps": [xdot.x, xdot.y],
        "mass_matrix": mass,
        "bias_torque": h.to_vec(),
        "jacobian": jac,
        "damping": exp.damping_values().to_vec(),
        "k": exp.gains.k,
        "zeta0": exp.gains.zeta0,
        "zeta1": exp.gains.zeta1,
        "phi": exp.learning.phi(),
        "phi_bound": exp.gains.phi_bound(),
        "condition_holds": exp.condition_holds(),
        "learning_law": exp.learning.name(),
    });
    println!(
        "{}",
        serde_json::to_string_pretty(&report).expect("JSON of numbers")
    );
    Ok(())
}
