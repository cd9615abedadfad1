//! A run made into frames ([`Movie`]): its recorded trials read back from the run folder's
//! files and decimated to [`FPS`] frames per simulated second, with the desired path, the
//! contact force and the convergence of every trial. What the player and the GIF draw.

use super::chain::{chain_points, chain_robot};
use nalgebra::Vector3;
use serde_json::Value;
use taskilc::{Robot, Task};
use taskilc_output::run_dir::{RunFolder, read_rows};

/// Frames per simulated second in the player: what the eye needs.
pub const FPS: f64 = 60.0;
/// The most trials one player embeds; beyond it the first, the last and trials evenly between.
pub const MAX_TRIALS: usize = 50;

/// Why a run folder could not be made into a movie (its player, or a GIF of chosen trials),
/// in this crate's terms; a front end words the first three in its own (the command line
/// names its options).
#[derive(Clone, Debug, PartialEq)]
pub enum MovieError {
    /// The run kept no trial's records (no trial CSV): there is nothing to draw. `dir` is the
    /// run folder as shown.
    NoRecords {
        /// The run folder.
        dir: String,
    },
    /// The list of trials chosen for the GIF is refused.
    Trials {
        /// The list as given.
        list: String,
        /// Why it is refused.
        why: String,
    },
    /// Trials were chosen for a GIF, but no GIF was asked for.
    TrialsWithoutGif,
    /// Anything else, on one line: a missing or malformed file, a trial that was not recorded.
    Other(String),
}

impl std::fmt::Display for MovieError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MovieError::NoRecords { dir } => write!(
                f,
                "{dir}: the run kept no trial records; run it again keeping every trial's records"
            ),
            MovieError::Trials { list, why } => write!(f, "trials {list}: {why}"),
            MovieError::TrialsWithoutGif => {
                write!(f, "trials were chosen for a GIF, but no GIF was asked for")
            }
            MovieError::Other(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for MovieError {}

impl From<String> for MovieError {
    fn from(message: String) -> Self {
        MovieError::Other(message)
    }
}

impl From<MovieError> for String {
    fn from(e: MovieError) -> Self {
        e.to_string()
    }
}

/// One recorded trial, decimated to the movie's frames.
#[derive(Clone, Debug)]
pub struct MovieTrial {
    /// Trial number, from 1.
    pub trial: usize,
    /// Its RMS endpoint error (m).
    pub rms_error_m: f64,
    /// Joint angles, frames × dof, row-major (rad).
    pub q: Vec<f64>,
    /// The tool in the world at each frame (m), from the chain's kinematics.
    pub x: Vec<Vector3<f64>>,
    /// The contact force at each frame (N), with contact.
    pub lambda: Option<Vec<f64>>,
    /// With a pen that lifts: 1 on the paper, 0 in the air, at each frame.
    pub contact: Option<Vec<u8>>,
}

/// A run made into frames: what the player and the GIF draw.
#[derive(Clone, Debug)]
pub struct Movie {
    /// The experiment's description (or name).
    pub title: String,
    /// The experiment's name and number of trials.
    pub subtitle: String,
    /// The kinematic chain (unit links: only its kinematics are used).
    pub robot: Robot,
    /// Task coordinate names.
    pub task: Vec<String>,
    /// The chain moves in the x-y plane.
    pub planar: bool,
    /// With contact, the paper's plane z = this (m).
    pub paper_height_m: Option<f64>,
    /// With contact, the desired pressing force (N).
    pub lambda_d_n: Option<f64>,
    /// The end of the motion T (s).
    pub motion_end_s: f64,
    /// The frames' times (s): samples of the run's grid nearest to k / [`FPS`], and the last.
    pub times: Vec<f64>,
    /// The desired tool position in the world at each frame (m); coordinates outside the task
    /// are the first recorded trial's.
    pub desired: Vec<Vector3<f64>>,
    /// For text and drawings, 1 on a stroke and 0 on a travel move, at each frame.
    pub pen_down: Option<Vec<u8>>,
    /// The recorded trials, ascending.
    pub trials: Vec<MovieTrial>,
    /// Every trial of the run: (trial, RMS endpoint error in m).
    pub convergence: Vec<(usize, f64)>,
    /// Said when trials were left out of the movie.
    pub note: Option<String>,
    /// How many trials the run recorded (the movie may hold fewer).
    pub recorded: usize,
}

/// A number of the summary, or why not.
fn number(summary: &Value, pointer: &str, shown: &str) -> Result<f64, String> {
    summary
        .pointer(pointer)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("{shown}: {} missing", pointer.trim_start_matches('/')))
}

/// The trials of `all` a movie embeds: every one up to [`MAX_TRIALS`], else the first, the last
/// and trials evenly between.
fn embedded(all: &[usize]) -> Vec<usize> {
    if all.len() <= MAX_TRIALS {
        return all.to_vec();
    }
    let n = all.len() - 1;
    let mut out: Vec<usize> = (0..MAX_TRIALS)
        .map(|i| all[(i * n + (MAX_TRIALS - 1) / 2) / (MAX_TRIALS - 1)])
        .collect();
    out.dedup();
    out
}

impl Movie {
    /// The movie of a run folder: its trials with a CSV (`only`: those of them), decimated to
    /// [`FPS`]. Refused, on one line, for a run that kept no records or a trial asked for that
    /// it did not keep.
    pub fn from_run(run: &RunFolder, only: Option<&[usize]>) -> Result<Movie, MovieError> {
        let dir = run.dir.display().to_string();
        let summary_path = run.dir.join("summary.json").display().to_string();
        let s = &run.summary;
        let recorded: Vec<usize> = run.trials.iter().map(|(n, _)| *n).collect();
        if recorded.is_empty() {
            return Err(MovieError::NoRecords { dir });
        }
        let chosen: Vec<usize> = match only {
            Some(list) => {
                for n in list {
                    if !recorded.contains(n) {
                        return Err(MovieError::Other(format!(
                            "{dir}: trial {n} is not one of the recorded trials ({})",
                            list_text(&recorded)
                        )));
                    }
                }
                list.to_vec()
            }
            None => embedded(&recorded),
        };
        let note = (chosen.len() < recorded.len() && only.is_none()).then(|| {
            format!(
                "the player shows {} of the {} recorded trials",
                chosen.len(),
                recorded.len()
            )
        });
        let robot = chain_robot(s, &summary_path)?;
        let dof = robot.dof();
        let dt = number(s, "/parameters/simulation.dt_s", &summary_path)?;
        let samples = number(s, "/computed/samples_per_trial", &summary_path)?;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(MovieError::Other(format!(
                "{summary_path}: parameters.simulation.dt_s = {dt}: must be positive"
            )));
        }
        if !((1.0..=1e9).contains(&samples) && samples.fract() == 0.0) {
            return Err(MovieError::Other(format!(
                "{summary_path}: computed.samples_per_trial = {samples}: not a number of samples"
            )));
        }
        let samples = samples as usize;
        let motion_end_s = number(s, "/computed/motion_duration_s", &summary_path)?;
        let task: Vec<String> = (s.pointer("/computed/task").and_then(Value::as_array))
            .map(|a| {
                a.iter()
                    .filter_map(|v| v.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_else(|| vec!["x".into(), "y".into()]);
        let coords: Vec<usize> = task
            .iter()
            .filter_map(|n| ["x", "y", "z"].iter().position(|c| c == n))
            .collect();
        let task_sel = Task::new(&coords).ok_or_else(|| {
            format!("{summary_path}: computed.task = {task:?}: not a task of x, y, z")
        })?;
        let paper_height_m = s
            .pointer("/parameters/contact.plane_height_m")
            .and_then(Value::as_f64);
        let lambda_d_n = s
            .pointer("/parameters/contact.lambda_d_n")
            .and_then(Value::as_f64);
        // frames: the grid's samples nearest to k / FPS, and the last sample
        let last = samples.saturating_sub(1);
        let mut rows: Vec<usize> = (0..)
            .map(|k| ((k as f64 / FPS) / dt).round() as usize)
            .take_while(|&r| r <= last)
            .collect();
        rows.dedup();
        if rows.last() != Some(&last) {
            rows.push(last);
        }
        let times: Vec<f64> = rows.iter().map(|&r| r as f64 * dt).collect();
        let rms: Vec<(usize, f64)> = (s["trials"].as_array().into_iter().flatten())
            .filter_map(|t| Some((t["trial"].as_u64()? as usize, t["rms_error_m"].as_f64()?)))
            .collect();
        let mut trials = Vec::new();
        let (mut desired, mut pen_down) = (Vec::new(), None);
        for n in &chosen {
            let path = &run.trials.iter().find(|(m, _)| m == n).expect("recorded").1;
            let shown = path.display().to_string();
            let table = read_rows(path, &rows)?;
            let col = |name: &str| {
                table
                    .column(name)
                    .ok_or_else(|| format!("{shown}: no column {name}"))
            };
            let q_cols: Vec<usize> = (1..=dof)
                .map(|i| col(&format!("q{i}")))
                .collect::<Result<_, _>>()?;
            let mut q = Vec::with_capacity(rows.len() * dof);
            let mut x = Vec::with_capacity(rows.len());
            for row in &table.rows {
                let angles: Vec<f64> = q_cols.iter().map(|&c| row[c]).collect();
                let tool = chain_points(&robot, &angles).pop().expect("the tool");
                x.push(Vector3::from(tool));
                q.extend(angles);
            }
            let optional = |name: &str| table.column(name);
            let lambda = optional("lambda_n").map(|c| table.rows.iter().map(|r| r[c]).collect());
            let contact = optional("contact_phase")
                .map(|c| table.rows.iter().map(|r| u8::from(r[c] != 0.0)).collect());
            if desired.is_empty() {
                let d_cols: Vec<usize> = task
                    .iter()
                    .map(|n| col(&format!("{n}_d")))
                    .collect::<Result<_, _>>()?;
                desired = (table.rows.iter().zip(&x))
                    .map(|(row, tool)| {
                        let mut t = Vector3::zeros();
                        for (i, &c) in d_cols.iter().enumerate() {
                            t[i] = row[c];
                        }
                        // the task's coordinates, the others where the tool was
                        let mut w = *tool;
                        let world = task_sel.to_world(&t);
                        for &c in task_sel.coords() {
                            w[c] = world[c];
                        }
                        w
                    })
                    .collect();
                pen_down = optional("pen_down")
                    .map(|c| table.rows.iter().map(|r| u8::from(r[c] != 0.0)).collect());
            }
            trials.push(MovieTrial {
                trial: *n,
                rms_error_m: rms
                    .iter()
                    .find(|(m, _)| m == n)
                    .map_or(f64::NAN, |(_, e)| *e),
                q,
                x,
                lambda,
                contact,
            });
        }
        let name = s["experiment"].as_str().unwrap_or("run").to_string();
        let description = s["description"].as_str().unwrap_or("");
        Ok(Movie {
            title: if description.is_empty() {
                name.clone()
            } else {
                description.to_string()
            },
            subtitle: format!("{name}: {} trials", rms.len()),
            planar: robot.is_planar_z(),
            robot,
            task,
            paper_height_m,
            lambda_d_n,
            motion_end_s,
            times,
            desired,
            pen_down,
            trials,
            convergence: rms,
            note,
            recorded: recorded.len(),
        })
    }
}

/// Trial numbers as a person reads them: "1, 3, 10".
fn list_text(trials: &[usize]) -> String {
    let v: Vec<String> = trials.iter().map(usize::to_string).collect();
    v.join(", ")
}
