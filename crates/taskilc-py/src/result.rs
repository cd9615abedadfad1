//! `taskilc.Result` and `taskilc.Trial`: a run's records as numpy arrays, its metrics and its
//! summary, the same numbers the command line writes.

use crate::convert::{self, matrix, vectors};
use crate::errors;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use taskilc::{TrialMetrics, TrialRecord};
use taskilc_experiment::Loaded;
use taskilc_output::Outcome;

/// The outcome of Experiment.run: the kept trials' records (`trials`), every trial's metrics
/// (`metrics`), and `summary`, the command line's summary.json as a dict.
#[pyclass(module = "taskilc", frozen, name = "Result")]
pub struct RunResult {
    loaded: Arc<Loaded>,
    outcome: Outcome,
    trials: Vec<Py<Trial>>,
    /// The player's page, made the first time it is asked for (a result does not change).
    player: std::sync::OnceLock<String>,
}

impl RunResult {
    pub(crate) fn new(py: Python<'_>, loaded: Arc<Loaded>, mut outcome: Outcome) -> PyResult<Self> {
        let records = std::mem::take(&mut outcome.records);
        let trials = records
            .into_iter()
            .map(|rec| {
                let metrics = outcome.metrics[rec.trial - 1];
                Py::new(py, Trial { rec, metrics })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Self {
            loaded,
            outcome,
            trials,
            player: std::sync::OnceLock::new(),
        })
    }

    /// The run as the output crate writes it: this experiment with `metadata` (its own) and
    /// `outcome`.
    fn run<'a>(
        &'a self,
        metadata: &'a taskilc_output::Metadata,
        outcome: &'a Outcome,
    ) -> taskilc_output::Run<'a> {
        taskilc_output::Run {
            experiment: &self.loaded.experiment,
            integration: self.loaded.integration,
            metadata,
            outcome,
        }
    }

    /// The outcome with the kept trials' records back in it, as the output crate takes it.
    fn whole_outcome(&self) -> Outcome {
        Outcome {
            records: self.trials.iter().map(|t| t.get().rec.clone()).collect(),
            metrics: self.outcome.metrics.clone(),
            simulate_s: self.outcome.simulate_s,
            warnings: self.outcome.warnings.clone(),
            written: self.outcome.written.clone(),
            stopped: self.outcome.stopped.clone(),
        }
    }

    /// Writes the run's data files into `folder`, created whole or not at all.
    fn write_into(&self, folder: &std::path::Path) -> Result<std::path::PathBuf, String> {
        let staged = taskilc_output::StagedDir::new(folder, "summary.json")?;
        let outcome = self.whole_outcome();
        let metadata = self.loaded.metadata();
        taskilc_output::write_data(staged.path(), &self.run(&metadata, &outcome))?;
        staged.commit()
    }
}

#[pymethods]
impl RunResult {
    /// The kept trials' records, in order (every trial's with records="all").
    #[getter]
    fn trials(&self, py: Python<'_>) -> Vec<Py<Trial>> {
        self.trials.iter().map(|t| t.clone_ref(py)).collect()
    }

    /// The kept record of trial `n` (from 1); KeyError if it was not kept.
    fn trial(&self, py: Python<'_>, n: i64) -> PyResult<Py<Trial>> {
        (self.trials.iter())
            .find(|t| t.get().rec.trial as i64 == n)
            .map(|t| t.clone_ref(py))
            .ok_or_else(|| {
                let kept: Vec<usize> = self.trials.iter().map(|t| t.get().rec.trial).collect();
                pyo3::exceptions::PyKeyError::new_err(format!(
                    "trial {n} was not kept (kept: {kept:?}); run with records=\"all\" or a list that names it"
                ))
            })
    }

    /// Every trial's metrics, a list of dicts as summary.json's "trials".
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let list: Vec<serde_json::Value> = self
            .outcome
            .metrics
            .iter()
            .map(taskilc_output::metrics_json)
            .collect();
        convert::from_json(py, &serde_json::Value::Array(list))
    }

    /// The run's summary: the dict the command line writes as summary.json (experiment,
    /// parameters, computed values, the learning condition, warnings, per-trial metrics,
    /// the verdict, the compute time).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let metadata = self.loaded.metadata();
        convert::from_json(
            py,
            &taskilc_output::summary_json(&self.run(&metadata, &self.outcome)),
        )
    }

    /// What the run noticed: a trial that strayed from the path, a pen lifting off.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.outcome.warnings.clone()
    }

    /// The compute time of the trials and the learning, as the command line reports it (s).
    #[getter]
    fn compute_s(&self) -> f64 {
        self.outcome.simulate_s
    }

    /// The metrics as a pandas DataFrame, one row per trial, the columns of summary.json's
    /// per-trial entries (nested ones, the joint limits', flattened with dots:
    /// `limits.max_position_excess_rad`). Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = import_pandas(py, "Result.to_pandas")?;
        pandas.call_method1("json_normalize", (self.metrics(py)?,))
    }

    /// Writes the command line's files into `folder` (created whole or not at all): one CSV
    /// per kept trial and summary.json. Returns the folder.
    fn write(&self, folder: std::path::PathBuf) -> PyResult<std::path::PathBuf> {
        self.write_into(&folder)
            .map_err(pyo3::exceptions::PyOSError::new_err)
    }

    /// The stems of the figures `taskilc run` draws for this run, the names `figure` takes:
    /// paths, path-panels, position, velocity, joints, (with contact) side and force, and
    /// convergence.
    #[getter]
    fn figures(&self) -> Vec<&'static str> {
        let contact = self.loaded.experiment.contact.is_some();
        taskilc_report::figures::kinds(contact)
            .into_iter()
            .map(|(_, stem)| stem)
            .collect()
    }

    /// One of the run's figures (`figures` names them) as a taskilc.Figure: shown inline as
    /// SVG in a notebook, `save("paths.svg")` or `save("paths.png")` to keep it. The figure
    /// `taskilc run` writes as `<name>.svg`, drawn from the kept trials (1, 3 and the last of
    /// them, as the paper's figures). A name that is not one of them raises ExperimentError.
    fn figure<'py>(slf: &Bound<'py, Self>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.get();
        let outcome = this.whole_outcome();
        let metadata = this.loaded.metadata();
        let run = this.run(&metadata, &outcome);
        let svg = py
            .detach(|| taskilc_report::figures::svg(name, &run))
            .map_err(|e| errors::refusal(py, &this.loaded.source, "figure", name, &e))?;
        let png = py
            .import("functools")?
            .call_method1("partial", (slf.getattr("_figure_png")?, name))?;
        py.import("taskilc._figure")?
            .getattr("Figure")?
            .call1((name, svg, png))
    }

    /// Draws the figure `name` as PNG into `path` (written whole or not at all).
    fn _figure_png(&self, py: Python<'_>, name: &str, path: std::path::PathBuf) -> PyResult<()> {
        let outcome = self.whole_outcome();
        let metadata = self.loaded.metadata();
        let run = self.run(&metadata, &outcome);
        py.detach(|| -> Result<(), String> {
            let dir = tempfile::tempdir().map_err(|e| format!("a temporary folder: {e}"))?;
            taskilc_report::figures::write_one(name, &run, dir.path())?;
            let bytes = std::fs::read(dir.path().join(format!("{name}.png")))
                .map_err(|e| format!("{name}.png: {e}"))?;
            taskilc_output::logs::write_file_atomically(&path, bytes)
        })
        .map_err(pyo3::exceptions::PyOSError::new_err)
    }

    /// The animated player of the kept trials, one self-contained HTML page (no network):
    /// the page `taskilc run` writes as animation.html, drawn from the same files. The
    /// notebook display shows it inline; `open("animation.html", "w").write(...)` keeps it.
    /// A run that kept no records raises ExperimentError.
    fn player_html(&self, py: Python<'_>) -> PyResult<String> {
        if let Some(page) = self.player.get() {
            return Ok(page.clone());
        }
        let page = py
            .detach(|| -> Result<String, String> {
                let dir = tempfile::tempdir().map_err(|e| format!("a temporary folder: {e}"))?;
                let folder = self.write_into(&dir.path().join("run"))?;
                taskilc_report::animate::player_page(&folder).map_err(|e| {
                    match e {
                taskilc_report::movie::frames::MovieError::NoRecords { .. } => {
                    "the run kept no trial records: run it with records=\"all\" (or \"first,last\")"
                        .to_string()
                }
                other => other.to_string(),
            }
                })
            })
            .map_err(|e| errors::refusal(py, &self.loaded.source, "records", "", &e))?;
        Ok(self.player.get_or_init(|| page).clone())
    }

    /// The notebook's display: the verdict, the per-trial table and the player.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::display::html(slf.py(), "result_html", slf.as_any())
    }

    fn __len__(&self) -> usize {
        self.trials.len()
    }

    fn __repr__(&self) -> String {
        let m = &self.outcome.metrics;
        match (m.first(), m.last()) {
            (Some(a), Some(b)) => format!(
                "<taskilc.Result {:?}: {} trials, rms error {:.3e} m -> {:.3e} m, {} records kept>",
                self.loaded.experiment.name,
                m.len(),
                a.rms_error_m,
                b.rms_error_m,
                self.trials.len()
            ),
            _ => format!(
                "<taskilc.Result {:?}: no trials>",
                self.loaded.experiment.name
            ),
        }
    }
}

/// pandas, or an ImportError that says that `caller` needs it (any other failure of the import
/// as it is).
pub fn import_pandas<'py>(py: Python<'py>, caller: &str) -> PyResult<Bound<'py, PyModule>> {
    py.import("pandas").map_err(|e| {
        if e.is_instance_of::<pyo3::exceptions::PyModuleNotFoundError>(py) {
            pyo3::exceptions::PyImportError::new_err(format!(
                "{caller} needs pandas: pip install pandas (or pip install 'taskilc[pandas]')"
            ))
        } else {
            e
        }
    })
}

/// One trial's record: every signal as a numpy float64 array of shape (samples, ...), SI
/// units, q in radians; `metrics` its figures of merit.
#[pyclass(module = "taskilc", frozen)]
pub struct Trial {
    pub(crate) rec: TrialRecord,
    pub(crate) metrics: TrialMetrics,
}

impl Trial {
    fn m(&self) -> usize {
        self.rec.task.dim()
    }

    fn joints<'py>(&self, py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray2<f64>> {
        matrix(py, v.to_vec(), self.rec.dof)
    }

    fn contact<'py>(&self, py: Python<'py>, v: &[f64]) -> Option<Bound<'py, PyArray1<f64>>> {
        self.rec.lambda_d.map(|_| PyArray1::from_slice(py, v))
    }
}

#[pymethods]
impl Trial {
    /// The trial's number, from 1.
    #[getter]
    fn trial(&self) -> usize {
        self.rec.trial
    }

    /// Its metrics, a dict as summary.json's per-trial entry.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::from_json(py, &taskilc_output::metrics_json(&self.metrics))
    }

    /// The task's coordinate names, the columns of x, x_d, xdot, v: e.g. ["x", "y"].
    #[getter]
    fn task(&self) -> Vec<&'static str> {
        self.rec.task.names()
    }

    /// Sample times (s), shape (samples,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.rec.t)
    }

    /// Endpoint position x (m), shape (samples, task).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, &self.rec.x, self.m())
    }

    /// Desired position x_d (m), shape (samples, task).
    #[getter]
    fn x_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, &self.rec.x_d, self.m())
    }

    /// Endpoint velocity x-dot (m/s), shape (samples, task).
    #[getter]
    fn xdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, &self.rec.xdot, self.m())
    }

    /// Desired velocity x_d-dot (m/s), shape (samples, task).
    #[getter]
    fn xdot_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, &self.rec.xdot_d, self.m())
    }

    /// Position error x - x_d (m), shape (samples, task).
    #[getter]
    fn dx<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, &self.rec.dx, self.m())
    }

    /// Velocity error (m/s), shape (samples, task).
    #[getter]
    fn dxdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, &self.rec.dx_dot, self.m())
    }

    /// Joint angles (rad), shape (samples, joints).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.joints(py, &self.rec.q)
    }

    /// Joint velocities (rad/s), shape (samples, joints).
    #[getter]
    fn qdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.joints(py, &self.rec.qdot)
    }

    /// The feedforward v_n this trial used (N, eqs. 2-3), shape (samples, task).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors(py, &self.rec.v, self.m())
    }

    /// Joint torques u of eq. 2 (N m), shape (samples, joints).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.joints(py, &self.rec.u)
    }

    /// The contact force λ (N), shape (samples,), the CSV's `lambda_n`; None without contact.
    #[getter]
    fn lambda_n<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.contact(py, &self.rec.lambda)
    }

    /// The learned force correction σ_n this trial used (N, eq. 27), shape (samples,), the
    /// CSV's `force_correction_n`; None without contact.
    #[getter]
    fn force_correction_n<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.contact(py, &self.rec.sigma)
    }

    /// The pen's height above the paper, the constraint φ(q) (m), shape (samples,), the CSV's
    /// `pen_height_m`; None without contact.
    #[getter]
    fn pen_height_m<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.contact(py, &self.rec.phi)
    }

    /// The desired contact force λ_d (N), the experiment's `contact.lambda_d_n`; None without
    /// contact.
    #[getter]
    fn lambda_d_n(&self) -> Option<f64> {
        self.rec.lambda_d
    }

    /// Deprecated: `lambda_n` (DeprecationWarning).
    #[getter]
    fn lam<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        errors::deprecated(py, "Trial.lam", "Trial.lambda_n")?;
        Ok(self.lambda_n(py))
    }

    /// Deprecated: `force_correction_n` (DeprecationWarning).
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        errors::deprecated(py, "Trial.sigma", "Trial.force_correction_n")?;
        Ok(self.force_correction_n(py))
    }

    /// Deprecated: `pen_height_m` (DeprecationWarning).
    #[getter]
    fn phi<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        errors::deprecated(py, "Trial.phi", "Trial.pen_height_m")?;
        Ok(self.pen_height_m(py))
    }

    /// Deprecated: `lambda_d_n` (DeprecationWarning).
    #[getter]
    fn lam_d(&self, py: Python<'_>) -> PyResult<Option<f64>> {
        errors::deprecated(py, "Trial.lam_d", "Trial.lambda_d_n")?;
        Ok(self.lambda_d_n())
    }

    /// In an imperfect world, the position the controller measured (m), shape (samples,
    /// task); None in the ideal world, where it is x.
    #[getter]
    fn x_meas<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        (!self.rec.dx_meas.is_empty()).then(|| {
            let p: Vec<_> = (self.rec.dx_meas.iter().zip(&self.rec.x_d))
                .map(|(e, d)| e + d)
                .collect();
            vectors(py, &p, self.m())
        })
    }

    /// The velocity the controller measured (m/s); None in the ideal world.
    #[getter]
    fn xdot_meas<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        (!self.rec.dx_dot_meas.is_empty()).then(|| {
            let p: Vec<_> = (self.rec.dx_dot_meas.iter().zip(&self.rec.xdot_d))
                .map(|(e, d)| e + d)
                .collect();
            vectors(py, &p, self.m())
        })
    }

    /// For text and drawings, True on a stroke and False on a travel move, shape (samples,);
    /// None otherwise.
    #[getter]
    fn pen_down<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<bool>>> {
        (!self.rec.pen_down.is_empty()).then(|| PyArray1::from_slice(py, &self.rec.pen_down))
    }

    /// With a pen that lifts between strokes, True where it is on the paper, shape (samples,);
    /// None otherwise.
    #[getter]
    fn contact_phase<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<bool>>> {
        (!self.rec.contact_phase.is_empty())
            .then(|| PyArray1::from_slice(py, &self.rec.contact_phase))
    }

    /// The columns of the command line's trial CSV, in its order (t, x, y, x_d, ...).
    fn columns(&self) -> Vec<String> {
        taskilc_output::trial_header(&self.rec)
    }

    /// The trial as the command line's CSV holds it: a dict from column name to a numpy array
    /// of shape (samples,), the same numbers.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let header = taskilc_output::trial_header(&self.rec);
        let (n, c) = (self.rec.len(), header.len());
        let mut flat = Vec::with_capacity(n * c);
        let mut row = Vec::with_capacity(c);
        for k in 0..n {
            taskilc_output::trial_row(&self.rec, k, &mut row);
            flat.extend_from_slice(&row);
        }
        let d = PyDict::new(py);
        for (j, name) in header.iter().enumerate() {
            let column: Vec<f64> = (0..n).map(|k| flat[k * c + j]).collect();
            d.set_item(name, PyArray1::from_vec(py, column))?;
        }
        Ok(d)
    }

    /// The trial as a pandas DataFrame with the CSV's columns. Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = import_pandas(py, "Trial.to_pandas")?;
        pandas.call_method1("DataFrame", (self.to_dict(py)?,))
    }

    fn __len__(&self) -> usize {
        self.rec.len()
    }

    /// The notebook's display: the trial's metrics and its path against the desired one.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::display::html(slf.py(), "trial_html", slf.as_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "<taskilc.Trial {}: {} samples, rms error {:.3e} m>",
            self.rec.trial,
            self.rec.len(),
            self.metrics.rms_error_m
        )
    }
}
