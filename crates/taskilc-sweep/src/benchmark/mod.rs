//! The open benchmark of learning control on redundant arms: tasks, worlds and laws in a grid
//! of cells run by the sweep machinery, each cell scored by the same metrics and the laws
//! ranked by one rule ([`metrics`]); the catalogue and its rules ([`catalogue`]); the
//! leaderboard ([`board`]).
//!
//! Each task is one sweep of listed cases, a case per world and law
//! ([`Listed`]), run into `tasks/<task>/` of the output folder: on every core,
//! in shards, resumable, its results table the sweep's. The leaderboard is made from the
//! merged results, so it is the same bytes however the cases were split.

pub mod board;
pub mod catalogue;
pub mod metrics;

pub use board::Cell;
pub use catalogue::{Calibration, LAWS, TASKS, Task, VERSION, WORLDS};
pub use metrics::{CellMetrics, places};

use crate::shard::{Shard, merge, run_shard, write_atomically};
use crate::spec::{Listed, Sweep};
use serde_json::json;
use std::path::Path;
use taskilc_experiment::{InputError, Override, Source};

/// The cells to run: tasks, worlds and laws by name (each in the catalogue's order), trials per
/// cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// Task names.
    pub tasks: Vec<String>,
    /// World names.
    pub worlds: Vec<String>,
    /// Law names.
    pub laws: Vec<String>,
    /// Trials per cell.
    pub trials: usize,
}

/// Trials per cell by default.
pub const DEFAULT_TRIALS: usize = 30;

impl Default for Selection {
    /// The whole grid, [`DEFAULT_TRIALS`] trials a cell.
    fn default() -> Self {
        Self {
            tasks: TASKS.iter().map(|t| t.name.to_string()).collect(),
            worlds: WORLDS.iter().map(|(w, _)| w.to_string()).collect(),
            laws: LAWS.iter().map(|(l, _)| l.to_string()).collect(),
            trials: DEFAULT_TRIALS,
        }
    }
}

impl Selection {
    /// The selection from comma-separated lists (`None`: every one) and a trial count.
    pub fn parse(
        tasks: Option<&str>,
        worlds: Option<&str>,
        laws: Option<&str>,
        trials: Option<usize>,
    ) -> Result<Self, InputError> {
        let all = Self::default();
        let pick = |field: &str, given: Option<&str>, known: &[String]| match given {
            None => Ok(known.to_vec()),
            Some(list) => {
                let mut out: Vec<String> = Vec::new();
                for name in list.split(',').map(str::trim) {
                    if name.is_empty() {
                        return Err(InputError::new(
                            "benchmark",
                            field,
                            format!("{list:?}"),
                            "names an empty one: give names separated by commas",
                        ));
                    }
                    if !known.iter().any(|k| k == name) {
                        return Err(InputError::new(
                            "benchmark",
                            field,
                            name,
                            format!(
                                "no such {} (there are {})",
                                &field[..field.len() - 1],
                                known.join(", ")
                            ),
                        ));
                    }
                    if out.iter().any(|o| o == name) {
                        return Err(InputError::new("benchmark", field, name, "named twice"));
                    }
                    out.push(name.to_string());
                }
                // the catalogue's order, whatever the order given
                Ok(known.iter().filter(|k| out.contains(k)).cloned().collect())
            }
        };
        let trials = trials.unwrap_or(DEFAULT_TRIALS);
        if trials == 0 {
            return Err(InputError::new(
                "benchmark",
                "trials",
                0,
                "must be at least 1",
            ));
        }
        Ok(Self {
            tasks: pick("tasks", tasks, &all.tasks)?,
            worlds: pick("worlds", worlds, &all.worlds)?,
            laws: pick("laws", laws, &all.laws)?,
            trials,
        })
    }
}

/// A task of the selection, ready to run, or why it is skipped.
#[derive(Debug)]
pub struct Planned {
    /// The task.
    pub task: Task,
    /// Its sweep of cells and its calibration, or the reason it is skipped.
    pub ready: Result<(Sweep, Calibration), String>,
}

/// The tasks of `selection`, each calibrated and turned into its sweep of cells (the tasks at
/// once, a thread each).
pub fn plan(selection: &Selection) -> Vec<Planned> {
    let tasks: Vec<Task> = TASKS
        .iter()
        .filter(|t| selection.tasks.iter().any(|n| n == t.name))
        .copied()
        .collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = tasks
            .iter()
            .map(|&task| {
                scope.spawn(move || Planned {
                    task,
                    ready: catalogue::source(&task).and_then(|source| {
                        let cal =
                            catalogue::calibrate(&source).map_err(|e| format!("skipped: {e}"))?;
                        let sweep = sweep_of(&task, source, &cal, selection)
                            .map_err(|e| format!("skipped: {e}"))?;
                        Ok((sweep, cal))
                    }),
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a task's plan does not panic"))
            .collect()
    })
}

/// The sweep of a task's cells: for each world, each law, the world's overrides, the law's
/// (from the task in that world) and the trials.
fn sweep_of(
    task: &Task,
    source: Source,
    cal: &Calibration,
    selection: &Selection,
) -> Result<Sweep, InputError> {
    let mut cases = Vec::new();
    let mut text = format!(
        "taskilc benchmark {VERSION}: task {} ({})\n",
        task.name, source.name
    );
    for world in &selection.worlds {
        let Ok(w) = catalogue::world_overrides(world, cal).expect("a world of the catalogue")
        else {
            // not applicable: no cells run (see `unavailable`)
            continue;
        };
        // the laws' rules read the task with the world's controller, not its plant or sensors;
        // a world the task cannot run in (a lifting pen on an imperfect plant) gives cells its
        // load refuses: `not-applicable`, with the reason
        let controller: Vec<Override> = w
            .iter()
            .filter(|o| o.text.starts_with("control."))
            .cloned()
            .collect();
        let exp = source.load(&controller)?.experiment;
        for law in &selection.laws {
            let mut o = w.clone();
            o.extend(catalogue::law_overrides(law, &exp)?);
            o.push(Override::trials(selection.trials));
            let texts: Vec<&str> = o.iter().map(|x| x.text.as_str()).collect();
            text.push_str(&format!("{world} {law}: {}\n", texts.join(" ")));
            cases.push((
                vec![
                    toml::Value::String(world.clone()),
                    toml::Value::String(law.clone()),
                ],
                o,
            ));
        }
    }
    Ok(Sweep {
        name: format!("benchmark {VERSION} {}", task.name),
        text,
        base: source,
        set: Vec::new(),
        grid: Vec::new(),
        random: None,
        certify: false,
        listed: Some(Listed {
            columns: vec!["world".into(), "law".into()],
            cases,
        }),
    })
}

/// The worlds of `selection` that do not apply to a task with `cal`, with the reason.
pub fn unavailable(cal: &Calibration, selection: &Selection) -> Vec<(String, String)> {
    selection
        .worlds
        .iter()
        .filter_map(|w| match catalogue::world_overrides(w, cal) {
            Some(Err(why)) => Some((w.clone(), why)),
            _ => None,
        })
        .collect()
}

/// The folder a task's sweep runs in.
pub fn task_dir(dir: &Path, task: &Task) -> std::path::PathBuf {
    dir.join("tasks").join(task.name)
}

/// The cells of the planned tasks that run.
pub fn cases(planned: &[Planned]) -> usize {
    planned
        .iter()
        .filter_map(|p| p.ready.as_ref().ok())
        .map(|(s, _)| s.cases())
        .sum()
}

/// Runs `shard` of every planned task's cells into `dir` (`tasks/<task>/`), with `progress`
/// told the cells done of those in the shard; the cells run now. With `jobs` threads (every
/// core by default) the tasks run side by side, a thread each, the costliest first (cells ×
/// samples × joints), so that no core idles behind one long task; a task alone gets them all.
pub fn run(
    planned: &[Planned],
    shard: Shard,
    dir: &Path,
    jobs: Option<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<usize, String> {
    let mut ready: Vec<(&Planned, &Sweep, &Calibration)> = planned
        .iter()
        .filter_map(|p| p.ready.as_ref().ok().map(|(s, c)| (p, s, c)))
        .collect();
    ready.sort_by(|a, b| {
        let work = |(_, s, c): &(&Planned, &Sweep, &Calibration)| s.cases() as f64 * c.work;
        work(b).total_cmp(&work(a))
    });
    let total: usize = ready
        .iter()
        .map(|(_, s, _)| shard.cases(s.cases()).len())
        .sum();
    let threads = jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let workers = threads.min(ready.len()).max(1);
    let per_task = Some((threads / workers).max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::Mutex::new(vec![0usize; ready.len()]);
    let outcome = std::sync::Mutex::new(Ok(0usize));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some((p, sweep, _)) = ready.get(i) else {
                        break;
                    };
                    let ran =
                        run_shard(sweep, shard, &task_dir(dir, &p.task), per_task, &|d, _| {
                            let mut all = done.lock().expect("no panics");
                            all[i] = d;
                            progress(all.iter().sum(), total);
                        });
                    let mut o = outcome.lock().expect("no panics");
                    match (ran, &mut *o) {
                        (Ok(n), Ok(sum)) => *sum += n,
                        (Err(crate::ShardRunError::AnotherSweep(what)), Ok(_)) => {
                            *o = Err(format!(
                                "{what}: this folder holds a benchmark of another selection (--tasks, --worlds, --laws, --trials) or version: use another --out"
                            ))
                        }
                        (Err(e), Ok(_)) => *o = Err(e.to_string()),
                        (_, Err(_)) => {}
                    }
                }
            });
        }
    });
    outcome.into_inner().expect("no panics")
}

/// Merges every planned task's shards and writes the leaderboard (`leaderboard.csv`, `.md`,
/// `.parquet` with that feature, and `benchmark.json`) into `dir`; the cells.
pub fn merge_all(
    planned: &[Planned],
    selection: &Selection,
    dir: &Path,
) -> Result<Vec<Cell>, String> {
    let mut cells = collect(planned, selection, dir)?;
    board::place(&mut cells);
    write(planned, selection, &cells, dir)?;
    Ok(cells)
}

/// The cells of every planned task, from its merged shards in `dir`, not yet placed.
pub fn collect(
    planned: &[Planned],
    selection: &Selection,
    dir: &Path,
) -> Result<Vec<Cell>, String> {
    let mut cells = Vec::new();
    for p in planned {
        let Ok((sweep, cal)) = &p.ready else { continue };
        let cases = merge(&task_dir(dir, &p.task), sweep)?;
        cells.extend(board::cells(p.task.name, &cases));
        // the worlds that do not apply to the task, each law's cell with the reason
        for (world, why) in unavailable(cal, selection) {
            for law in &selection.laws {
                cells.push(Cell::not_applicable(p.task.name, &world, law, &why));
            }
        }
    }
    let tasks: Vec<String> = TASKS.iter().map(|t| t.name.to_string()).collect();
    board::sort(&mut cells, &tasks, &selection.worlds, &selection.laws);
    Ok(cells)
}

/// Writes the leaderboard of `cells` (placed; the selection's laws in the summary's order)
/// into `dir`.
pub fn write(
    planned: &[Planned],
    selection: &Selection,
    cells: &[Cell],
    dir: &Path,
) -> Result<(), String> {
    let laws = &selection.laws;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let head = head(planned, selection);
    write_atomically(&dir.join("leaderboard.csv"), board::csv(cells).as_bytes())?;
    write_atomically(
        &dir.join("leaderboard.md"),
        board::markdown(&head, cells, laws).as_bytes(),
    )?;
    #[cfg(feature = "parquet")]
    write_atomically(&dir.join("leaderboard.parquet"), &board::parquet(cells)?)?;
    let described = serde_json::to_string_pretty(&description(planned, selection))
        .expect("JSON of strings and numbers");
    write_atomically(&dir.join("benchmark.json"), described.as_bytes())?;
    Ok(())
}

/// One line on a run of `selection`: its trials, worlds and laws, and the ranking rule.
pub fn title_line(selection: &Selection) -> String {
    format!(
        "{} trials a cell; worlds: {}; laws: {}. Ranked within each task and world by trials to a tenfold fall of the first trial's RMS error, then the RMS error after 30 trials (the last trial's when fewer ran); a failed cell last; `not-applicable`: the law does not apply there. Definitions: docs/benchmark.md.",
        selection.trials,
        selection.worlds.join(", "),
        selection.laws.join(", ")
    )
}

/// The Markdown leaderboard's head: the version, the selection, the tasks skipped.
fn head(planned: &[Planned], selection: &Selection) -> String {
    let mut h = format!(
        "# taskilc benchmark {VERSION}: leaderboard\n\n{}\n",
        title_line(selection)
    );
    for p in planned {
        if let Err(why) = &p.ready {
            h.push_str(&format!("\nTask {}: {why}\n", p.task.name));
        }
    }
    h
}

/// `benchmark.json`: the version, the selection, each task's experiment, fingerprint and
/// calibration (or why it was skipped), the worlds' and laws' rules.
fn description(planned: &[Planned], selection: &Selection) -> serde_json::Value {
    let tasks: Vec<serde_json::Value> = planned
        .iter()
        .map(|p| match &p.ready {
            Ok((sweep, cal)) => json!({
                "name": p.task.name,
                "about": p.task.about,
                "experiment": sweep.base.name,
                "fingerprint": sweep.fingerprint(),
                "calibration": {
                    "joint_damping_nms": cal.damping,
                    "saturation_nm": cal.saturation_nm,
                    "digital": cal.digital.map(|g| json!({
                        "halvings": g.halvings,
                        "k_npm": g.k_npm,
                        "zeta0": g.zeta0,
                        "zeta1": g.zeta1,
                    })),
                },
                "cells": sweep.text,
            }),
            Err(why) => json!({"name": p.task.name, "about": p.task.about, "skipped": why}),
        })
        .collect();
    json!({
        "benchmark": format!("taskilc benchmark {VERSION}"),
        "trials": selection.trials,
        "tasks": tasks,
        "worlds": WORLDS.iter().filter(|(w, _)| selection.worlds.iter().any(|s| s == w))
            .map(|(w, about)| json!({"name": w, "rule": about})).collect::<Vec<_>>(),
        "laws": selection.laws.iter().map(|l| {
            let rule = LAWS.iter().find(|(n, _)| n == l)
                .map_or("a law of the user's own (taskilc.benchmark)", |(_, r)| r);
            json!({"name": l, "rule": rule})
        }).collect::<Vec<_>>(),
    })
}
