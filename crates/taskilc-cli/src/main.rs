//! `taskilc`: run iterative-learning experiments on redundant arms and write their reports.
//!
//! A thin front end: it reads experiment files ([`config`]), drives the library's learning loop,
//! and writes CSV, JSON and figures ([`output`], [`plot`]). Every failure the user can fix is one
//! line on stderr and exit code 2.

mod analysis;
mod config;
mod output;
mod plot;
mod report;
mod run;
mod svgtext;

use clap::{Parser, Subcommand};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use taskilc::{JointVector, Workspace, dynamics, kinematics};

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
    /// Run an experiment's trials and write summary.json, one CSV per trial and figures.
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
    /// Compare the learned input with the ideal one (eqs. 30-31), check eigenvalues and energy.
    Analyze {
        /// Experiment file (TOML); the built-in Lissajous experiment if omitted.
        experiment: Option<PathBuf>,
        /// Number of trials (default: the experiment's).
        #[arg(long)]
        trials: Option<usize>,
        /// Output folder (default: out/<experiment name>-analysis).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not show the progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Run every experiment of the paper and write its figures and an HTML report.
    Paper {
        /// Output folder (default: out/paper).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not show progress bars.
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
        Command::Paper { out, quiet } => report::paper(out.as_deref(), quiet),
        Command::Analyze {
            experiment,
            trials,
            out,
            quiet,
        } => analysis::command(experiment.as_deref(), trials, out.as_deref(), quiet),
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

fn run(path: Option<&Path>, out: Option<&Path>, quiet: bool) -> Result<(), String> {
    let loaded = config::load(path).map_err(|e| e.0)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(&loaded.experiment.name));
    let outcome = run::simulate(&loaded, quiet)?;
    run::print_table(&loaded, &outcome);
    // write everything into a staging folder, then move it into place
    let staged = output::StagedDir::new(&out_dir, "summary.json")?;
    run::write_data(staged.path(), &loaded, &outcome)?;
    run::write_figures(staged.path(), &loaded, &outcome)?;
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
    let mut report = report;
    if let (Some(c), Some(obj)) = (exp.contact, report.as_object_mut()) {
        let mut a = JointVector::zeros(n);
        c.constraint.gradient(&ws, &mut a);
        obj.insert(
            "contact".into(),
            json!({
                "phi_m": c.constraint.phi(&ws),
                "constraint_gradient": a.to_vec(),
                "lambda_d_n": c.lambda_d,
                "force_gain": c.force_gain,
            }),
        );
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&report).expect("JSON of numbers")
    );
    Ok(())
}
