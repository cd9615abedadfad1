//! The animated player of a run (issue 18): one self-contained HTML file, `animation.html`,
//! that draws the arm at each frame from the run's joint angles, the desired path, the
//! endpoint's trace and (with contact) the pen force, with play, pause, a time slider, speeds,
//! a trial selector and the convergence plot; and an animated GIF of chosen trials.
//!
//! The player is rebuilt from a run's files alone (`summary.json`, whose `robot.chain` is the
//! kinematic chain, and the trial CSVs), so that `taskilc run` and `taskilc animate RUN_DIR`
//! make the same page. The data are decimated to [`FPS`] frames per simulated second and
//! embedded as little-endian float32 in base64; the page's script draws the arm with its own
//! forward kinematics of the chain (`player/core.js`, checked against [`chain_points`]).

use base64::Engine;
use nalgebra::{Matrix3, Unit, Vector3};
use serde_json::{Value, json};
use std::path::Path;
use taskilc::{Joint, Link, Robot, Task, Workspace, kinematics};
use taskilc_output::run_dir::{RunFolder, read_rows};

/// Frames per simulated second in the player: what the eye needs.
pub const FPS: f64 = 60.0;
/// The most trials one player embeds; beyond it the first, the last and trials evenly between.
pub const MAX_TRIALS: usize = 50;

/// The player's page: the style, the pure functions and the player, inlined.
const CSS: &str = include_str!("../player/player.css");
const CORE_JS: &str = include_str!("../player/core.js");
const UI_JS: &str = include_str!("../player/ui.js");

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

/// The chain of a run's `summary.json` (`robot.chain`) as a robot with unit links.
fn chain_robot(summary: &Value, shown: &str) -> Result<Robot, String> {
    let missing = || {
        format!(
            "{shown}: robot.chain missing or malformed (written by an older taskilc? run the experiment again)"
        )
    };
    let chain = summary.pointer("/robot/chain").ok_or_else(missing)?;
    let vec3 = |v: &Value| -> Option<Vector3<f64>> {
        let a = v.as_array()?;
        (a.len() == 3).then_some(())?;
        Some(Vector3::new(a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?))
    };
    let mut joints = Vec::new();
    for j in chain["joints"].as_array().ok_or_else(missing)? {
        let rows = j["rotation"].as_array().filter(|r| r.len() == 3);
        let rows: Vec<Vector3<f64>> = rows
            .ok_or_else(missing)?
            .iter()
            .map(vec3)
            .collect::<Option<_>>()
            .ok_or_else(missing)?;
        joints.push(Joint {
            origin: vec3(&j["origin_m"]).ok_or_else(missing)?,
            rotation: Matrix3::from_rows(&[
                rows[0].transpose(),
                rows[1].transpose(),
                rows[2].transpose(),
            ]),
            axis: Unit::new_normalize(vec3(&j["axis"]).ok_or_else(missing)?),
        });
    }
    let tool = vec3(&chain["tool_m"]).ok_or_else(missing)?;
    let links = vec![
        Link {
            mass: 1.0,
            com: Vector3::zeros(),
            inertia: Matrix3::identity(),
        };
        joints.len()
    ];
    Robot::new("chain", joints, links, tool, Vector3::zeros())
        .map_err(|e| format!("{shown}: robot.chain: {e}"))
}

/// The base, every joint and the tool of `robot` at `q`, in the world (m): the points the
/// player draws, computed by the core's kinematics.
pub fn chain_points(robot: &Robot, q: &[f64]) -> Vec<[f64; 3]> {
    let mut ws = Workspace::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    let mut out = vec![[0.0; 3]];
    out.extend(ws.p.iter().map(|p| [p.x, p.y, p.z]));
    out.push([ws.tool.x, ws.tool.y, ws.tool.z]);
    out
}

/// The chain as the page's script takes it: `{joints: [{origin, rotation (9, row-major),
/// axis}], tool}`.
pub fn chain_data(robot: &Robot) -> Value {
    let joints: Vec<Value> = (robot.joints().iter())
        .map(|j| {
            let r = &j.rotation;
            json!({
                "origin": [j.origin.x, j.origin.y, j.origin.z],
                "rotation": (0..9).map(|k| r[(k / 3, k % 3)]).collect::<Vec<_>>(),
                "axis": [j.axis.x, j.axis.y, j.axis.z],
            })
        })
        .collect();
    let tool = robot.tool();
    json!({ "joints": joints, "tool": [tool.x, tool.y, tool.z] })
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
    pub fn from_run(run: &RunFolder, only: Option<&[usize]>) -> Result<Movie, String> {
        let dir = run.dir.display().to_string();
        let summary_path = run.dir.join("summary.json").display().to_string();
        let s = &run.summary;
        let recorded: Vec<usize> = run.trials.iter().map(|(n, _)| *n).collect();
        if recorded.is_empty() {
            return Err(format!(
                "{dir}: the run kept no trial records (--records none); run it again with --records all"
            ));
        }
        let chosen: Vec<usize> = match only {
            Some(list) => {
                for n in list {
                    if !recorded.contains(n) {
                        return Err(format!(
                            "{dir}: trial {n} is not one of the recorded trials ({})",
                            list_text(&recorded)
                        ));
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
            return Err(format!(
                "{summary_path}: parameters.simulation.dt_s = {dt}: must be positive"
            ));
        }
        if !((1.0..=1e9).contains(&samples) && samples.fract() == 0.0) {
            return Err(format!(
                "{summary_path}: computed.samples_per_trial = {samples}: not a number of samples"
            ));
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

    /// The data the page's script reads (`player/ui.js`), arrays as base64 float32.
    pub fn data_json(&self) -> Value {
        let vectors = |v: &[Vector3<f64>]| f32_base64(v.iter().flat_map(|p| p.iter().copied()));
        json!({
            "version": 1,
            "title": self.title,
            "subtitle": self.subtitle,
            "note": self.note,
            "recorded": self.recorded,
            "dof": self.robot.dof(),
            "task": self.task,
            "planar": self.planar,
            "chain": chain_data(&self.robot),
            "paper_height_m": self.paper_height_m,
            "lambda_d_n": self.lambda_d_n,
            "t_end_s": self.times.last().copied().unwrap_or(0.0),
            "motion_end_s": self.motion_end_s,
            "frames": self.times.len(),
            "times": f32_base64(self.times.iter().copied()),
            "desired": vectors(&self.desired),
            "pen_down": self.pen_down.as_ref().map(|p| base64_of(p)),
            "trials": self.trials.iter().map(|t| json!({
                "trial": t.trial,
                "rms_error_m": t.rms_error_m,
                "q": f32_base64(t.q.iter().copied()),
                "x": vectors(&t.x),
                "lambda": t.lambda.as_ref().map(|l| f32_base64(l.iter().copied())),
                "contact": t.contact.as_ref().map(|c| base64_of(c)),
            })).collect::<Vec<_>>(),
            "convergence": self.convergence.iter()
                .map(|(trial, e)| json!({"trial": trial, "rms_error_m": e}))
                .collect::<Vec<_>>(),
        })
    }

    /// The player: one HTML file, its data, style and script inlined; no network.
    pub fn html(&self) -> String {
        // no "<" in the script element's text: "</script>" or "<!--" would end or hide it
        let data = self.data_json().to_string().replace('<', "\\u003c");
        format!(
            "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
             <title>{title}</title><style>{CSS}</style></head>\n<body><div id=\"taskilc-player\"></div>\n\
             <script type=\"application/json\" id=\"taskilc-data\">{data}</script>\n\
             <script>{CORE_JS}</script>\n<script>{UI_JS}</script></body></html>\n",
            title = crate::paper::esc(&format!("{} (player)", self.title)),
        )
    }
}

/// Trial numbers as a person reads them: "1, 3, 10".
fn list_text(trials: &[usize]) -> String {
    let v: Vec<String> = trials.iter().map(usize::to_string).collect();
    v.join(", ")
}

/// Little-endian float32 of `values`, base64.
pub fn f32_base64(values: impl Iterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values.flat_map(|v| (v as f32).to_le_bytes()).collect();
    base64_of(&bytes)
}

fn base64_of(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// The player file of a run folder.
pub const PLAYER_FILE: &str = "animation.html";

/// Writes `animation.html` into the run folder `dir` from its own files (atomically: a failed
/// write leaves no half file). Returns the movie it drew.
pub fn write_player(dir: &Path) -> Result<Movie, String> {
    write_player_of(&taskilc_output::run_dir::open_run(dir)?)
}

/// [`write_player`] of a run folder already open.
fn write_player_of(run: &RunFolder) -> Result<Movie, String> {
    let movie = Movie::from_run(run, None)?;
    taskilc_output::logs::write_file_atomically(&run.dir.join(PLAYER_FILE), movie.html())?;
    Ok(movie)
}

/// What [`animate`] wrote.
#[derive(Clone, Debug)]
pub struct Animated {
    /// The player.
    pub player: std::path::PathBuf,
    /// Said when the player leaves trials out.
    pub note: Option<String>,
    /// The GIF and its number of frames, if one was asked for.
    pub gif: Option<(std::path::PathBuf, usize)>,
}

/// `taskilc animate`: rebuilds the player of the run folder `dir` and, with `gif`, writes an
/// animated GIF of the trials `trials` names (`first,last`, numbers: as `--records`). Every
/// request is checked before anything is written; refusals are one line.
pub fn animate(dir: &Path, gif: Option<&Path>, trials: Option<&str>) -> Result<Animated, String> {
    let run = taskilc_output::run_dir::open_run(dir)?;
    let gif_movie = match gif {
        Some(path) => {
            let shown = path.display();
            if path.is_dir() {
                return Err(format!("{shown}: is a folder, not a file"));
            }
            let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
            if parent.is_some_and(|p| !p.is_dir()) {
                return Err(format!("{shown}: its folder does not exist"));
            }
            let last = run.summary["trials"].as_array().map_or(0, Vec::len);
            let chosen = match trials {
                Some(list) => {
                    let chosen = taskilc_output::parse_trials(list, last)
                        .map_err(|e| format!("--trials {list}: {e}"))?;
                    if chosen.is_empty() {
                        return Err(format!("--trials {list}: names no trial for the GIF"));
                    }
                    chosen
                }
                // the first and the last trial the run recorded
                None => {
                    let recorded: Vec<usize> = run.trials.iter().map(|(n, _)| *n).collect();
                    let mut ends: Vec<usize> = recorded
                        .first()
                        .into_iter()
                        .chain(recorded.last())
                        .copied()
                        .collect();
                    ends.dedup();
                    ends
                }
            };
            Some(Movie::from_run(&run, Some(&chosen))?)
        }
        None if trials.is_some() => {
            return Err("--trials chooses the GIF's trials: give --gif FILE too".into());
        }
        None => None,
    };
    let movie = write_player_of(&run)?;
    let gif = match (gif, gif_movie) {
        (Some(path), Some(m)) => Some((path.to_path_buf(), crate::gif::write_gif(&m, path)?)),
        _ => None,
    };
    Ok(Animated {
        player: dir.join(PLAYER_FILE),
        note: movie.note,
        gif,
    })
}
