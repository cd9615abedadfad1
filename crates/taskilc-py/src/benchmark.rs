//! `taskilc.benchmark`: the open benchmark's grid from Python, with a law of the user's own
//! ranked beside the built-in ones.

use crate::errors;
use pyo3::prelude::*;
use taskilc_experiment::{InputError, Override};
use taskilc_sweep::benchmark as grid;
use taskilc_sweep::benchmark::{Cell, CellMetrics, Selection, catalogue};

/// Runs the benchmark (`taskilc benchmark`): the built-in laws of `laws` on every task of
/// `tasks` in every world of `worlds` (lists of names; default every one), and `law`, a
/// function `law(e_prev, v_prev, context) -> v_next` as `Experiment.run(law=...)` takes, on the
/// same tasks and worlds under the name `name` (default the function's name). Returns the
/// leaderboard as a pandas DataFrame, the rows of `leaderboard.csv`; with `out` a folder, writes
/// the leaderboard's files there as the command does. `laws=[]` runs the user's law alone.
#[pyfunction]
#[pyo3(signature = (law = None, *, name = None, tasks = None, worlds = None, laws = None, trials = None, jobs = None, out = None))]
#[allow(clippy::too_many_arguments)]
pub fn benchmark<'py>(
    py: Python<'py>,
    law: Option<&Bound<'py, PyAny>>,
    name: Option<String>,
    tasks: Option<Vec<String>>,
    worlds: Option<Vec<String>>,
    laws: Option<Vec<String>>,
    trials: Option<i64>,
    jobs: Option<i64>,
    out: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let pandas = crate::result::import_pandas(py, "taskilc.benchmark")?;
    let refuse = |field: &str, value: String, why: &str| {
        errors::input(py, &InputError::new("benchmark", field, value, why))
    };
    let trials = match trials {
        Some(n) if n < 1 => return Err(refuse("trials", n.to_string(), "must be at least 1")),
        n => n.map(|n| n as usize),
    };
    let jobs = match jobs {
        Some(j) if j < 1 => return Err(refuse("jobs", j.to_string(), "must be at least 1")),
        j => j.map(|j| j as usize),
    };
    let joined = |v: &Option<Vec<String>>| v.as_ref().map(|v| v.join(","));
    let only_users = laws.as_ref().is_some_and(Vec::is_empty);
    let builtin = if only_users { None } else { joined(&laws) };
    let mut selection = Selection::parse(
        joined(&tasks).as_deref(),
        joined(&worlds).as_deref(),
        builtin.as_deref(),
        trials,
    )
    .map_err(|e| errors::input(py, &e))?;
    if only_users {
        if law.is_none() {
            return Err(refuse(
                "laws",
                "[]".into(),
                "no law to run: give law= or some built-in laws",
            ));
        }
        selection.laws.clear();
    }
    let name = match (law, name) {
        (None, _) => None,
        (Some(_), Some(n)) => Some(n),
        (Some(f), None) => Some(
            f.getattr("__name__")
                .and_then(|n| n.extract::<String>())
                .unwrap_or_else(|_| "python".into()),
        ),
    };
    if let Some(n) = &name
        && (n.is_empty() || catalogue::LAWS.iter().any(|(l, _)| l == n))
    {
        return Err(refuse(
            "name",
            n.clone(),
            "must be a name of its own, not empty nor a built-in law's",
        ));
    }
    let planned = py.detach(|| grid::plan(&selection));
    // the built-in laws' cells, through the sweep machinery, in `out` or a folder of its own
    let scratch;
    let dir = match &out {
        Some(d) => d.clone(),
        None => {
            scratch = Scratch::new();
            scratch.0.clone()
        }
    };
    let mut cells: Vec<Cell> = Vec::new();
    if !selection.laws.is_empty() {
        py.detach(|| grid::run(&planned, taskilc_sweep::Shard::ALL, &dir, jobs, &|_, _| {}))
            .map_err(pyo3::exceptions::PyRuntimeError::new_err)?;
        cells = grid::collect(&planned, &selection, &dir)
            .map_err(pyo3::exceptions::PyRuntimeError::new_err)?;
    }
    let builtin_laws = selection.laws.clone();
    if let (Some(f), Some(name)) = (law, &name) {
        for p in &planned {
            let Ok((sweep, cal)) = &p.ready else { continue };
            for world in &selection.worlds {
                match catalogue::world_overrides(world, cal).expect("a world of the catalogue") {
                    Ok(mut o) => {
                        o.push(Override::trials(selection.trials));
                        cells.push(users_cell(py, f, (p.task.name, world, name), sweep, &o)?);
                    }
                    Err(why) => cells.push(Cell::not_applicable(p.task.name, world, name, &why)),
                }
            }
        }
    }
    // the leaderboard's heads and benchmark.json name every law, the user's too
    let mut all_laws = builtin_laws;
    if let Some(name) = &name {
        all_laws.push(name.clone());
    }
    selection.laws = all_laws.clone();
    grid::board::sort(&mut cells, &selection.tasks, &selection.worlds, &all_laws);
    grid::board::place(&mut cells);
    if let Some(d) = &out {
        grid::write(&planned, &selection, &cells, d)
            .and_then(|_| {
                taskilc_report::benchmark::write_report(
                    d,
                    &grid::title_line(&selection),
                    &cells,
                    &all_laws,
                )
            })
            .map_err(pyo3::exceptions::PyRuntimeError::new_err)?;
    }
    let csv = grid::board::csv(&cells);
    let text = py.import("io")?.call_method1("StringIO", (csv,))?;
    pandas.call_method1("read_csv", (text,))
}

/// The cell of the user's law `f` on a task in a world (`overrides`): `not-applicable` where the
/// experiment or the law is refused there, `failed` where a trial stops; the law's own error
/// raised as it is.
fn users_cell(
    py: Python<'_>,
    f: &Bound<'_, PyAny>,
    (task, world, name): (&str, &str, &str),
    sweep: &taskilc_sweep::Sweep,
    overrides: &[Override],
) -> PyResult<Cell> {
    let cell = |status: &str, rows: &[[f64; taskilc_sweep::METRICS.len()]], note: String| Cell {
        task: task.into(),
        world: world.into(),
        law: name.into(),
        status: status.into(),
        place: None,
        metrics: CellMetrics::from_rows(rows),
        note,
        rms_m: grid::board::rms_of(rows),
    };
    let loaded = match sweep.base.load(overrides) {
        Ok(l) => l,
        Err(e) => return Ok(cell("not-applicable", &[], e.to_string())),
    };
    let (exp, law_error) = match crate::law::with_law(py, &loaded, f) {
        Ok(x) => x,
        Err(e) if e.is_instance_of::<errors::ExperimentError>(py) => {
            return Ok(cell("not-applicable", &[], e.value(py).to_string()));
        }
        Err(e) => return Err(e),
    };
    // refused as a built-in law's cell is: not applicable, with the reason
    let mut learner = match exp.learner_with(loaded.integration) {
        Ok(l) => l,
        Err(e) => return Ok(cell("not-applicable", &[], e.to_string())),
    };
    let mut rec = learner.new_record();
    let mut rows = Vec::new();
    for _ in 0..exp.trials {
        let ran = learner.run_trial(&mut rec);
        if let Some(e) = law_error.lock().ok().and_then(|mut e| e.take()) {
            return Err(e);
        }
        py.check_signals()?;
        match ran {
            Ok(m) => rows.push(taskilc_sweep::run::row(&m)),
            Err(e) => return Ok(cell("failed", &rows, e.to_string())),
        }
    }
    Ok(cell("ok", &rows, String::new()))
}

/// A folder of its own under the system's temporary one, removed when dropped.
struct Scratch(std::path::PathBuf);

impl Scratch {
    fn new() -> Self {
        let d = std::env::temp_dir().join(format!(
            "taskilc-benchmark-{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |t| t.as_nanos())
        ));
        Self(d)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
