//! `taskilc`: run iterative-learning experiments on redundant arms and write their reports.
//!
//! A thin front end of clap commands: experiment files come from `taskilc-experiment`, the
//! physics and learning from `taskilc`, files from `taskilc-output`, figures and reports from
//! `taskilc-report`. This crate adds the terminal: arguments, progress bars, tables, exit codes.
//! Every failure the user can fix is one line on stderr and exit code 2.
// The argument docs below are clap's help text, written for a terminal, not for rustdoc.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

mod args;
mod commands;
mod print;

use args::ExperimentArgs;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "taskilc",
    version,
    about = "Iterative learning control of redundant arms in task space",
    long_about = "Iterative learning control of redundant arms in task space, after Arimoto, \
                  Sekimoto and Kawamura. EXPERIMENT is a TOML file or the name of a built-in \
                  experiment (lissajous, lissajous-posture2, triangle, triangle-pi, \
                  handwriting-circle); with none, commands use the built-in Lissajous experiment \
                  (experiments/lissajous.toml).\n\nExit codes: 0 the run finished (converged or \
                  not: the verdict is printed and in summary.json); 2 bad input (the file, an \
                  override, an argument, the output folder); 3 a trial that failed numerically \
                  (its state blew up). Failures print one line on stderr and write nothing, \
                  but a run whose trial blows up after others finished writes and prints those, \
                  marked as stopped."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `taskilc sweep`'s subcommands.
#[derive(Subcommand)]
enum SweepAction {
    /// Merge the shards in DIR into results.csv, results.parquet, cases.json and the figures (the same bytes an unsharded run writes)
    Merge {
        /// The folder the shards wrote
        dir: PathBuf,
    },
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment's trials and write summary.json, one CSV per trial, figures, report.html and the animated player animation.html.
    Run {
        #[command(flatten)]
        experiment: ExperimentArgs,
        /// Number of trials (default: the experiment's learning.trials).
        #[arg(long, allow_negative_numbers = true)]
        trials: Option<usize>,
        /// Trials whose CSV is written: all, none, or trial numbers (1,3,10; first, last).
        /// Default: all while they take up to 500 MB, else 1, 3 and the last, said in a note.
        /// Trials are streamed to disk as they finish: memory does not grow with their number.
        #[arg(long, value_name = "all|none|LIST")]
        records: Option<String>,
        /// Output folder (default: out/<experiment name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not show the progress bar.
        #[arg(long)]
        quiet: bool,
        /// Also certify the learning about the last trial (as `taskilc certify` does, 5 trials
        /// predicted): certificate.json, its figures and its verdict in report.html
        #[arg(long)]
        certify: bool,
    },
    /// Will the learning converge, and how fast? Linearise the trial (about the last one run, a given one, or the desired motion), and compute the trial-to-trial map's spectral radius and 2-norm, the predicted errors of the next trials against simulated ones, the largest gains and plant mass errors that keep it converging: certificate.json and figures
    Certify {
        #[command(flatten)]
        experiment: ExperimentArgs,
        /// The motion linearised about: last (the experiment's last trial), desired (the trial run with the ideal input v_d), or trial N
        #[arg(long, num_args = 1..=2, value_names = ["last|desired|trial", "N"], default_value = "last")]
        about: Vec<String>,
        /// Trials after the reference to predict and simulate
        #[arg(long, default_value_t = 10)]
        predict: usize,
        /// Skip the gain boundaries (the bisections on Phi and the force gain)
        #[arg(long)]
        no_boundary: bool,
        /// Skip the plant's mass-scale range
        #[arg(long)]
        no_robustness: bool,
        /// Number of trials (default: the experiment's learning.trials; --about last takes the last)
        #[arg(long, allow_negative_numbers = true)]
        trials: Option<usize>,
        /// Output folder (default: out/<experiment name>-certificate)
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Compare the learned input with the ideal one (eqs. 30-31), check eigenvalues and energy.
    Analyze {
        #[command(flatten)]
        experiment: ExperimentArgs,
        /// Number of trials (default: the experiment's learning.trials).
        #[arg(long, allow_negative_numbers = true)]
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
    /// The open benchmark (taskilc benchmark v1): every task in every world learned by every law, scored by the same metrics and ranked; leaderboard.csv, leaderboard.parquet, leaderboard.md, benchmark.json and each task's results under tasks/ (definitions: docs/benchmark.md)
    Benchmark {
        /// Tasks, comma-separated (default: every one): lissajous, triangle, pen-circle, pen-word, write-ilc, arm7-circle, panda-circle
        #[arg(long)]
        tasks: Option<String>,
        /// Worlds, comma-separated (default: every one): ideal, noise, mismatch, digital-250, reset, saturation
        #[arg(long)]
        worlds: Option<String>,
        /// Laws, comma-separated (default: every one): D, PI, P, PD, norm-optimal, gradient, inverse
        #[arg(long)]
        laws: Option<String>,
        /// Trials per cell (default 30)
        #[arg(long, allow_negative_numbers = true)]
        trials: Option<usize>,
        /// Worker threads (default: every core)
        #[arg(long)]
        jobs: Option<usize>,
        /// Output folder (default: out/benchmark)
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run one slice K/N of every task's cells (0-based); default from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT, else all
        #[arg(long)]
        shard: Option<String>,
        /// Only merge the shards already run in --out (the same --tasks, --worlds, --laws and --trials) into the leaderboard
        #[arg(long)]
        merge: bool,
        /// Do not show the progress bar
        #[arg(long)]
        quiet: bool,
    },
    /// Sweep parameters of an experiment (a full-factorial grid and a seeded Monte Carlo) on every core or in shards of a cluster's job array: results.csv and results.parquet (one row per case and trial), cases.json and figures; `taskilc sweep merge DIR` merges the shards
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        #[command(subcommand)]
        action: Option<SweepAction>,
        /// The sweep file (TOML)
        file: Option<PathBuf>,
        /// Worker threads (default: every core)
        #[arg(long)]
        jobs: Option<usize>,
        /// Output folder (default: out/<sweep file name>)
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run one slice K/N of the cases (0-based); default: K from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX, N from --shard-count, else from the shard files already in --out, else (Slurm) SLURM_ARRAY_TASK_COUNT; else all. An N that contradicts --out's shard files is refused
        #[arg(long)]
        shard: Option<String>,
        /// The number of shards of a job array: a Kubernetes Indexed Job's completions, or a Slurm array's (give it when rerunning some tasks alone, e.g. `sbatch --array=2`)
        #[arg(long)]
        shard_count: Option<usize>,
        /// Cases whose trials are also written as CSVs (records/case-N/trial-XX.csv): case numbers from 0, comma-separated
        #[arg(long, value_name = "LIST")]
        keep_records: Option<String>,
        /// Do not show the progress bar
        #[arg(long)]
        quiet: bool,
    },
    /// Run the studies: five of an imperfect world (sensor noise with and without a Q-filter, a heavier robot with friction, digital controllers at 1000, 250 and 100 Hz, reset errors, torque saturation) and three of the learning laws (on the Lissajous figure, on the hand-writing circle, the inverse law where the model is wrong): their figures, studies.json and an HTML report
    Studies {
        /// Output folder (default: out/studies).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not show progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Preview the desired path before any simulation: a figure of the path, its speed and its
    /// reach margin (paths.png, paths.svg), and its length, duration and peak speed.
    Paths {
        #[command(flatten)]
        experiment: ExperimentArgs,
        /// Output folder (default: out/<experiment name>-paths).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Learn between trials on a real robot: apply the experiment's learning law (eq. 3 or eq. 23, eq. 27 with contact, its Q-filter and options) to a trial's log and write the next trial's feedforward (CSV t, v_x.., force_correction_n); prints the trial's errors
    Learn {
        #[command(flatten)]
        experiment: ExperimentArgs,
        /// The trial's log (CSV: t, q1.., qdot1..; optionally the task position x, y.., its velocity xdot, ydot.., lambda_n, u1..), one row per grid sample
        #[arg(long)]
        log: PathBuf,
        /// The feedforward the trial ran with (a file this command wrote); default zeros, the first trial
        #[arg(long)]
        feedforward: Option<PathBuf>,
        /// Where to write the next feedforward
        #[arg(long)]
        out: PathBuf,
        /// The trial's number, for the report (default 1)
        #[arg(long, default_value_t = 1)]
        trial: usize,
    },
    /// Rebuild a run's animated player (RUN_DIR/animation.html) from its files; optionally write an animated GIF of chosen trials
    Animate {
        /// The run's output folder (what `taskilc run` wrote)
        run_dir: PathBuf,
        /// Also write an animated GIF of the trials --trials names
        #[arg(long)]
        gif: Option<PathBuf>,
        /// Trials in the GIF: numbers and first/last joined by commas (default: the first and the last recorded)
        #[arg(long)]
        trials: Option<String>,
    },
    /// Print, as JSON, the robot, the gains and the dynamics at q(0) or at a given state.
    Inspect {
        #[command(flatten)]
        experiment: ExperimentArgs,
        /// Joint angles in degrees, comma-separated (default: the experiment's q(0)).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q: Option<Vec<f64>>,
        /// Joint velocities in rad/s, comma-separated (default: at rest); --qd is the same.
        #[arg(long, alias = "qd", value_delimiter = ',', allow_hyphen_values = true)]
        qdot: Option<Vec<f64>>,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let result = match cli.command {
        Command::Run {
            experiment,
            trials,
            records,
            out,
            quiet,
            certify,
        } => commands::run(
            &experiment,
            trials,
            records.as_deref(),
            out.as_deref(),
            (quiet, certify),
        ),
        Command::Paper { out, quiet } => commands::paper(out.as_deref(), quiet),
        Command::Studies { out, quiet } => commands::studies(out.as_deref(), quiet),
        Command::Benchmark {
            tasks,
            worlds,
            laws,
            trials,
            jobs,
            out,
            shard,
            merge,
            quiet,
        } => commands::benchmark(
            (tasks.as_deref(), worlds.as_deref(), laws.as_deref(), trials),
            jobs,
            out.as_deref(),
            shard.as_deref(),
            (merge, quiet),
        ),
        Command::Sweep {
            action: Some(SweepAction::Merge { dir }),
            ..
        } => commands::sweep_merge(&dir),
        Command::Sweep {
            action: None,
            file,
            jobs,
            out,
            shard,
            shard_count,
            keep_records,
            quiet,
        } => commands::sweep(
            file.as_deref(),
            jobs,
            out.as_deref(),
            (shard.as_deref(), shard_count),
            keep_records.as_deref(),
            quiet,
        ),
        Command::Analyze {
            experiment,
            trials,
            out,
            quiet,
        } => commands::analyze(&experiment, trials, out.as_deref(), quiet),
        Command::Inspect {
            experiment,
            q,
            qdot,
        } => commands::inspect(&experiment, q, qdot),
        Command::Certify {
            experiment,
            about,
            predict,
            no_boundary,
            no_robustness,
            trials,
            out,
        } => commands::parse_about(&about)
            .map_err(Into::into)
            .and_then(|about| {
                commands::certify(
                    &experiment,
                    trials,
                    about,
                    (predict, !no_boundary, !no_robustness),
                    out.as_deref(),
                )
            }),
        Command::Paths { experiment, out } => commands::paths(&experiment, out.as_deref()),
        Command::Animate {
            run_dir,
            gif,
            trials,
        } => commands::animate(&run_dir, gif.as_deref(), trials.as_deref()),
        Command::Learn {
            experiment,
            log,
            feedforward,
            out,
            trial,
        } => commands::learn(&experiment, &log, feedforward.as_deref(), &out, trial),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            // whatever piece of input a message echoes, no control byte reaches the terminal
            eprintln!("error: {}", taskilc::error::one_line(&f.message));
            ExitCode::from(f.code)
        }
    }
}

/// Help and version as clap prints them; a usage error as its first line and a pointer to the
/// help, exit code 2.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    let text = e.render().to_string();
    let first = text
        .lines()
        .next()
        .unwrap_or("error: bad arguments")
        .trim_end();
    eprintln!("{first} (see taskilc --help)");
    ExitCode::from(commands::BAD_INPUT)
}
