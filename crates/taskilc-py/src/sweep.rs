//! `taskilc.sweep`'s compiled part: a sweep as a self-contained payload that any process can
//! rebuild it from, its cases run chunk by chunk (on this machine's threads, or on a worker of
//! a cluster), and [`SweepCases`], the cases that came back, which writes the command line's
//! results.csv, cases.json, results.parquet and figures, byte for byte. The scheduling (Dask,
//! an executor, progress bars) is Python's: `python/taskilc/_sweep.py`.

use crate::convert;
use crate::errors;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use taskilc_experiment::InputError;
use taskilc_sweep::run::CaseResult;
use taskilc_sweep::{Integrations, Sweep};

mod cases;
pub use cases::SweepCases;

/// The payload's format, so that a worker with another build of taskilc refuses it plainly.
const FORMAT: u64 = 1;

/// Registers the sweep functions and [`SweepCases`] in the compiled module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SweepCases>()?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_payload, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_chunk, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_cases, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_local, m)?)?;
    Ok(())
}

/// A sweep file's path or a dict shaped as the file is, loaded and checked as `taskilc sweep`
/// loads it (a file is named by its path as given, its base found next to it).
fn load(py: Python<'_>, sweep: &Bound<'_, PyAny>) -> PyResult<Sweep> {
    match sweep.cast::<PyDict>() {
        Ok(d) => {
            let text = toml::to_string(&convert::table(d, "")?)
                .map_err(|e| errors::input(py, &InputError::about("<dict>", "", e.to_string())))?;
            Sweep::parse(&text, "<dict>", Path::new("."))
        }
        Err(_) => {
            let path: PathBuf = sweep.extract()?;
            Sweep::load(&path)
        }
    }
    .map_err(|e| errors::input(py, &e))
}

/// `jobs` as a thread count: at least 1, `None` for every core.
fn threads(py: Python<'_>, name: &str, jobs: Option<i64>) -> PyResult<Option<usize>> {
    match jobs {
        Some(j) if j < 1 => Err(errors::input(
            py,
            &InputError::new(name, "jobs", j, "must be at least 1"),
        )),
        j => Ok(j.map(|j| j as usize)),
    }
}

/// The payload of a loaded sweep: its text, its name, the folder its base is found in
/// (absolute, so that a worker in another folder finds it), the base's name as it was loaded
/// (cases.json and the messages name it so) and the fingerprint the rebuilt sweep must have.
fn payload_of(sweep: &Sweep) -> String {
    let dir = match Path::new(&sweep.name).parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let dir = std::path::absolute(&dir).unwrap_or(dir);
    serde_json::json!({
        "taskilc_sweep": FORMAT,
        "name": sweep.name,
        "text": sweep.text,
        "dir": dir.display().to_string(),
        "base_name": sweep.base.name,
        "fingerprint": sweep.fingerprint(),
        "taskilc": env!("CARGO_PKG_VERSION"),
        "cases": sweep.cases(),
        "columns": sweep.columns(),
    })
    .to_string()
}

/// Rebuilds the sweep of a payload: the same cases, names and fingerprint as where it was
/// made, or a refusal saying why not (another format, a base file that differs here).
fn rebuild(py: Python<'_>, payload: &str) -> PyResult<Sweep> {
    let bad = |why: String| PyValueError::new_err(format!("sweep payload: {why}"));
    let v: serde_json::Value =
        serde_json::from_str(payload).map_err(|e| bad(format!("not JSON: {e}")))?;
    if v["taskilc_sweep"].as_u64() != Some(FORMAT) {
        return Err(bad(format!(
            "taskilc_sweep = {}: not a payload of this taskilc ({}, format {FORMAT})",
            v["taskilc_sweep"],
            env!("CARGO_PKG_VERSION")
        )));
    }
    let field = |k: &str| {
        v[k].as_str()
            .ok_or_else(|| bad(format!("{k}: missing or not a string")))
    };
    // another build may compute other bytes: the workers' taskilc must be this one
    if v["taskilc"].as_str() != Some(env!("CARGO_PKG_VERSION")) {
        return Err(bad(format!(
            "made by taskilc {}, this worker has taskilc {}: install the same on every worker",
            v["taskilc"],
            env!("CARGO_PKG_VERSION")
        )));
    }
    let (name, text, dir) = (field("name")?, field("text")?, field("dir")?);
    let mut sweep = Sweep::parse(text, name, Path::new(dir)).map_err(|e| errors::input(py, &e))?;
    sweep.base.name = field("base_name")?.to_string();
    let expected = field("fingerprint")?;
    if sweep.fingerprint() != expected {
        return Err(bad(format!(
            "{name}: its base {} differs here from where the sweep was made (fingerprint {} here, {expected} there): the same files must be on every worker",
            sweep.base.name,
            sweep.fingerprint()
        )));
    }
    Ok(sweep)
}

/// The sweep this process last made a payload of or rebuilt, with its integrations: the
/// chunks of one sweep that come to a worker, and the calls of one `taskilc.sweep`, share one
/// parse (a tenth of a second: each axis value is checked against the base) and one set of
/// stable-step estimates.
type Cached = (String, Arc<Sweep>, Arc<Integrations>);
static CACHE: Mutex<Option<Cached>> = Mutex::new(None);

/// The sweep of `payload`, from the cache or rebuilt (and cached).
fn cached(py: Python<'_>, payload: &str) -> PyResult<(Arc<Sweep>, Arc<Integrations>)> {
    if let Some((p, s, i)) = CACHE.lock().unwrap_or_else(|p| p.into_inner()).as_ref()
        && p == payload
    {
        return Ok((s.clone(), i.clone()));
    }
    let sweep = Arc::new(rebuild(py, payload)?);
    Ok(remember(payload, sweep))
}

/// Caches `sweep` as the sweep of `payload`, with a fresh set of integrations.
fn remember(payload: &str, sweep: Arc<Sweep>) -> (Arc<Sweep>, Arc<Integrations>) {
    let integrations = Arc::new(Integrations::default());
    *CACHE.lock().unwrap_or_else(|p| p.into_inner()) =
        Some((payload.to_string(), sweep.clone(), integrations.clone()));
    (sweep, integrations)
}

/// Runs every case of a sweep (file or dict) on `jobs` threads (default: every core), the
/// interpreter free meanwhile; returns the results table as a pandas DataFrame, the rows of
/// `taskilc sweep`'s results.csv. `taskilc.sweep` (Python) adds clusters, executors,
/// progress and interruption around the same runs.
#[pyfunction]
#[pyo3(signature = (sweep, jobs = None))]
pub fn sweep<'py>(
    py: Python<'py>,
    sweep: &Bound<'py, PyAny>,
    jobs: Option<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let pandas = crate::result::import_pandas(py, "taskilc.sweep")?;
    let spec = load(py, sweep)?;
    let jobs = threads(py, &spec.name, jobs)?;
    let payload = payload_of(&spec);
    let integrations = Integrations::default();
    let cases = run_local(py, Arc::new(spec), &integrations, payload, jobs, None)?;
    let text = py
        .import("io")?
        .call_method1("StringIO", (cases.results_csv(),))?;
    pandas.call_method1("read_csv", (text,))
}

/// The payload of a sweep (file or dict): a JSON text from which any process with the same
/// files (a Dask worker, a process of a pool) rebuilds the identical sweep. The sweep is
/// checked here (a refusal raises ExperimentError, as `taskilc sweep` words it), and `jobs`
/// with it.
#[pyfunction]
#[pyo3(name = "_sweep_payload", signature = (sweep, jobs = None))]
pub fn sweep_payload(
    py: Python<'_>,
    sweep: &Bound<'_, PyAny>,
    jobs: Option<i64>,
) -> PyResult<String> {
    let spec = load(py, sweep)?;
    threads(py, &spec.name, jobs)?;
    let payload = payload_of(&spec);
    // the run that follows in this process rebuilds nothing
    remember(&payload, Arc::new(spec));
    Ok(payload)
}

/// Runs the cases `ids` of a payload's sweep on `jobs` threads, the interpreter free
/// meanwhile; returns their JSON lines (a shard file's lines) in the order of `ids`. What a
/// worker of a cluster runs.
#[pyfunction]
#[pyo3(name = "_sweep_chunk", signature = (payload, ids, jobs = 1))]
pub fn sweep_chunk(
    py: Python<'_>,
    payload: &str,
    ids: Vec<i64>,
    jobs: i64,
) -> PyResult<Vec<String>> {
    let (spec, integrations) = cached(py, payload)?;
    let jobs = threads(py, &spec.name, Some(jobs))?;
    let n = spec.cases();
    let ids = ids
        .iter()
        .map(|&id| {
            usize::try_from(id).ok().filter(|&i| i < n).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "{}: case {id} is not a case of this sweep (0 to {})",
                    spec.name,
                    n - 1
                ))
            })
        })
        .collect::<PyResult<Vec<usize>>>()?;
    let results = Mutex::new(Vec::with_capacity(ids.len()));
    py.detach(|| {
        taskilc_sweep::run_cases_sharing(&spec, &ids, jobs, &integrations, &|c| {
            results.lock().unwrap_or_else(|p| p.into_inner()).push(c)
        })
    })
    .map_err(PyRuntimeError::new_err)?;
    let mut cases = results.into_inner().unwrap_or_else(|p| p.into_inner());
    let at: std::collections::HashMap<usize, usize> =
        ids.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    cases.sort_by_key(|c| at.get(&c.id).copied());
    Ok(cases.iter().map(|c| c.to_json().to_string()).collect())
}

/// The cases of a payload's sweep from their JSON lines (as `_sweep_chunk` returns them):
/// a case twice, a line that is no case, or (when `complete`) a case missing is refused.
#[pyfunction]
#[pyo3(name = "_sweep_cases", signature = (payload, lines, complete = true))]
pub fn sweep_cases(
    py: Python<'_>,
    payload: &str,
    lines: Vec<String>,
    complete: bool,
) -> PyResult<SweepCases> {
    let (spec, _) = cached(py, payload)?;
    let n = spec.cases();
    let mut cases = Vec::with_capacity(lines.len());
    for (i, line) in lines.iter().enumerate() {
        let case = serde_json::from_str(line)
            .ok()
            .as_ref()
            .and_then(CaseResult::from_json)
            .filter(|c| c.id < n && c.values.len() == spec.columns().len())
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "{}: line {} is not a case of this sweep: {:.80}",
                    spec.name,
                    i + 1,
                    line
                ))
            })?;
        cases.push(case);
    }
    cases.sort_by_key(|c| c.id);
    if let Some(w) = cases.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(PyValueError::new_err(format!(
            "{}: case {} came back twice",
            spec.name, w[0].id
        )));
    }
    if complete && cases.len() != n {
        let mut have = cases.iter().map(|c| c.id).peekable();
        let missing: Vec<usize> = (0..n)
            .filter(|&id| {
                let there = have.peek() == Some(&id);
                if there {
                    have.next();
                }
                !there
            })
            .collect();
        let shown: Vec<String> = missing.iter().take(10).map(usize::to_string).collect();
        return Err(PyValueError::new_err(format!(
            "{}: {} of {n} cases missing (cases {}{}): the sweep is not complete",
            spec.name,
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        )));
    }
    Ok(SweepCases::new(spec, payload.into(), cases, complete))
}

/// Runs every case of a payload's sweep on this machine's threads, in chunks, the interpreter
/// free meanwhile: every 0.1 s `progress.update(done)` (an object of `taskilc._progress.bar`,
/// or None) and a check for Ctrl-C (the kernel's interrupt button). Interrupted, it lets the
/// chunk running finish and raises `taskilc._progress.Interrupted` whose `result` holds the
/// cases done (a SweepCases, not complete).
#[pyfunction]
#[pyo3(name = "_sweep_local", signature = (payload, jobs = None, progress = None))]
pub fn sweep_local(
    py: Python<'_>,
    payload: &str,
    jobs: Option<i64>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<SweepCases> {
    let (spec, integrations) = cached(py, payload)?;
    let jobs = threads(py, &spec.name, jobs)?;
    run_local(
        py,
        spec,
        &integrations,
        payload.into(),
        jobs,
        progress.as_ref(),
    )
}

/// The local run of [`sweep_local`].
fn run_local(
    py: Python<'_>,
    spec: Arc<Sweep>,
    integrations: &Integrations,
    payload: String,
    jobs: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<SweepCases> {
    let ids: Vec<usize> = (0..spec.cases()).collect();
    let threads = jobs
        .unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
        })
        .max(1);
    // packs of LANES cases in lockstep where there are enough to keep every thread busy, else
    // one by one: the packs of `run_cases` (and of the command line), so the same bytes; the
    // threads take the next pack as they come free, so an interrupt waits for one pack each
    let lanes = taskilc::math::lanes::LANES;
    let packs: Vec<&[usize]> = ids
        .chunks(if ids.len() >= lanes * threads {
            lanes
        } else {
            1
        })
        .collect();
    let results = Mutex::new(Vec::with_capacity(ids.len()));
    let (stop, next, done) = (
        AtomicBool::new(false),
        AtomicUsize::new(0),
        AtomicUsize::new(0),
    );
    let running = AtomicUsize::new(0);
    let mut stopped: Option<PyErr> = None;
    let run = std::thread::scope(|s| {
        let work = || {
            // counted down however the thread ends, so the loop below cannot wait forever
            struct Leaving<'a>(&'a AtomicUsize);
            impl Drop for Leaving<'_> {
                fn drop(&mut self) {
                    self.0.fetch_sub(1, Ordering::AcqRel);
                }
            }
            let _leaving = Leaving(&running);
            while !stop.load(Ordering::Relaxed) {
                let Some(pack) = packs.get(next.fetch_add(1, Ordering::Relaxed)) else {
                    break;
                };
                for c in taskilc_sweep::run::run_sharing(&spec, pack, true, integrations) {
                    results.lock().unwrap_or_else(|p| p.into_inner()).push(c);
                    done.fetch_add(1, Ordering::Relaxed);
                }
            }
        };
        let mut workers = Vec::new();
        for _ in 0..threads.min(packs.len()) {
            running.fetch_add(1, Ordering::AcqRel);
            match std::thread::Builder::new().spawn_scoped(s, work) {
                Ok(w) => workers.push(w),
                Err(e) => {
                    running.fetch_sub(1, Ordering::AcqRel);
                    stop.store(true, Ordering::Relaxed);
                    stopped = Some(PyRuntimeError::new_err(format!(
                        "cannot start the worker threads: {e}"
                    )));
                    break;
                }
            }
        }
        while running.load(Ordering::Acquire) > 0 {
            py.detach(|| {
                for _ in 0..10 {
                    if running.load(Ordering::Acquire) == 0 {
                        break;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(10));
                }
            });
            if stopped.is_some() {
                continue;
            }
            let step = match progress {
                Some(p) => p
                    .call_method1("update", (done.load(Ordering::Relaxed),))
                    .map(|_| ()),
                None => Ok(()),
            }
            .and_then(|_| py.check_signals());
            if let Err(e) = step {
                stop.store(true, Ordering::Relaxed);
                stopped = Some(e);
            }
        }
        // every thread joined, then looked at (one that panicked does not leave the others)
        let joined: Vec<bool> = workers.into_iter().map(|w| w.join().is_err()).collect();
        if joined.contains(&true) {
            Err("a worker thread panicked".to_string())
        } else {
            Ok(())
        }
    });
    run.map_err(PyRuntimeError::new_err)?;
    let mut cases = results.into_inner().unwrap_or_else(|p| p.into_inner());
    cases.sort_by_key(|c| c.id);
    let total = ids.len();
    match stopped {
        None => {
            if let Some(p) = progress {
                p.call_method1("update", (total,))?;
            }
            Ok(SweepCases::new(spec, payload, cases, true))
        }
        Some(e) if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => {
            let n = cases.len();
            let partial = Py::new(py, SweepCases::new(spec, payload, cases, n == total))?;
            let message = format!(
                "interrupted after {n} of {total} cases: the cases done are this exception's .result"
            );
            let kwargs = PyDict::new(py);
            kwargs.set_item("result", partial)?;
            let err = py
                .import("taskilc._progress")?
                .getattr("Interrupted")?
                .call((message,), Some(&kwargs))?;
            Err(PyErr::from_value(err))
        }
        Some(e) => Err(e),
    }
}
