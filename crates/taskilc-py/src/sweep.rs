//! `taskilc.sweep`: a sweep file (or dict) run on every core, its results table as pandas,
//! the same rows `taskilc sweep` writes to results.csv.

use crate::convert;
use crate::errors;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use taskilc_experiment::InputError;
use taskilc_sweep::Sweep;

/// Runs every case of a sweep, given as a sweep file's path or a dict shaped as the file is
/// ({"base": "lissajous", "trials": 10, "grid": {"learning.phi": [1, 2, 4]}}), on `jobs`
/// threads (default: every core), the interpreter free meanwhile. Returns the results table
/// as a pandas DataFrame: one row per case and trial, the swept columns, the status, the
/// metrics, the verdict; the same rows `taskilc sweep` writes to results.csv. A case that is
/// refused or fails is a row with its message; the sweep goes on.
#[pyfunction]
#[pyo3(signature = (sweep, jobs = None))]
pub fn sweep<'py>(
    py: Python<'py>,
    sweep: &Bound<'py, PyAny>,
    jobs: Option<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let pandas = crate::result::import_pandas(py, "taskilc.sweep")?;
    let spec = match sweep.cast::<PyDict>() {
        Ok(d) => {
            let text = toml::to_string(&convert::table(d, "")?)
                .map_err(|e| errors::input(py, &InputError::about("<dict>", "", e.to_string())))?;
            Sweep::parse(&text, "<dict>", std::path::Path::new("."))
        }
        Err(_) => {
            let path: std::path::PathBuf = sweep.extract()?;
            Sweep::load(&path)
        }
    }
    .map_err(|e| errors::input(py, &e))?;
    let jobs = match jobs {
        Some(j) if j < 1 => {
            return Err(errors::input(
                py,
                &InputError::new(&spec.name, "jobs", j, "must be at least 1"),
            ));
        }
        j => j.map(|j| j as usize),
    };
    let ids: Vec<usize> = (0..spec.cases()).collect();
    let results = std::sync::Mutex::new(Vec::with_capacity(ids.len()));
    // in chunks of a few cases per thread, Ctrl-C checked between them
    let threads = jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    // one set of integrations for every chunk: cases that differ in their learning alone
    // share a stable-step estimate across chunks too
    let integrations = taskilc_sweep::Integrations::default();
    for chunk in ids.chunks(8 * threads.max(1)) {
        py.detach(|| {
            taskilc_sweep::run_cases_sharing(&spec, chunk, jobs, &integrations, &|c| {
                results.lock().expect("not poisoned").push(c)
            })
        })
        .map_err(pyo3::exceptions::PyRuntimeError::new_err)?;
        py.check_signals()?;
    }
    let mut cases = results.into_inner().expect("not poisoned");
    cases.sort_by_key(|c| c.id);
    let csv = taskilc_sweep::shard::results_csv(&spec, &cases);
    let text = py.import("io")?.call_method1("StringIO", (csv,))?;
    pandas.call_method1("read_csv", (text,))
}
