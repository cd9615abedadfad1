//! `taskilc.Experiment`: an experiment file read, overridden, checked and run, exactly as the
//! command line reads, overrides, checks and runs it.

use crate::convert;
use crate::errors;
use crate::learner::Learner;
use crate::result::RunResult;
use crate::robot::Robot;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;
use taskilc_experiment::{Files, InputError, Loaded, Override, Source};

/// An experiment: a robot, a path, gains, a learning law and the world it runs in, read from
/// a file (or text, a dict, a built-in experiment), with overrides by dotted path, checked by
/// the same rules as the command line (a refusal raises ExperimentError with its one-line
/// message). Immutable: with_params returns a new experiment.
#[pyclass(module = "taskilc", frozen)]
pub struct Experiment {
    pub(crate) loaded: Arc<Loaded>,
    source: Source,
    overrides: Vec<Override>,
}

impl Experiment {
    /// Loads `source` with `overrides`, raising the refusal.
    pub(crate) fn build(
        py: Python<'_>,
        source: Source,
        overrides: Vec<Override>,
    ) -> PyResult<Self> {
        let loaded = source.load(&overrides).map_err(|e| errors::input(py, &e))?;
        Ok(Self {
            loaded: Arc::new(loaded),
            source,
            overrides,
        })
    }

    /// This experiment with `more` overrides after its own.
    fn with(&self, py: Python<'_>, more: Vec<Override>) -> PyResult<Self> {
        let mut overrides = self.overrides.clone();
        overrides.extend(more);
        Self::build(py, self.source.clone(), overrides)
    }
}

/// The trial numbers `records` names (None: every one) for a run of `loaded`.
fn records_list(
    py: Python<'_>,
    loaded: &Loaded,
    records: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<usize>> {
    let (text, shown) = match records {
        Some(r) if !r.is_none() => match r.extract::<String>() {
            Ok(s) => (s.clone(), format!("{s:?}")),
            Err(_) => {
                let list: Vec<i64> = r.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(
                        "records must be \"all\", \"none\", \"last\", or a list of trial numbers",
                    )
                })?;
                let items: Vec<String> = list.iter().map(i64::to_string).collect();
                if items.is_empty() {
                    ("none".to_string(), "[]".to_string())
                } else {
                    (items.join(","), format!("[{}]", items.join(", ")))
                }
            }
        },
        _ => ("all".to_string(), String::new()),
    };
    taskilc_output::parse_trials(&text, loaded.experiment.trials)
        .map_err(|why| errors::input(py, &InputError::new(&loaded.source, "records", &shown, why)))
}

/// Most bytes of records a run keeps in memory before it asks for fewer.
const MAX_RECORD_BYTES: usize = 4 << 30;

/// Refuses to keep `kept` records that would take more than [`MAX_RECORD_BYTES`].
fn check_memory(py: Python<'_>, loaded: &Loaded, kept: usize) -> PyResult<()> {
    let exp = &loaded.experiment;
    let per_trial = taskilc::TrialRecord::bytes(exp.samples(), exp.robot.dof());
    if kept.saturating_mul(per_trial) > MAX_RECORD_BYTES {
        return Err(errors::input(
            py,
            &InputError::new(
                &loaded.source,
                "records",
                format!("{kept} trials"),
                format!(
                    "would keep {:.1} GB of records ({:.1} MB per trial); keep fewer, e.g. records=\"last\" or a list of trials (every trial's metrics are kept anyway)",
                    (kept * per_trial) as f64 / 1e9,
                    per_trial as f64 / 1e6
                ),
            ),
        ));
    }
    Ok(())
}

/// `dir` made absolute (against the current folder), as given if that fails.
fn absolute(dir: &std::path::Path) -> std::path::PathBuf {
    std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf())
}

/// The refusal without the "(line N)" of TOML text the user did not write.
fn strip_line(py: Python<'_>, e: PyErr) -> PyErr {
    if !e.is_instance_of::<errors::ExperimentError>(py) {
        return e;
    }
    let message = e.value(py).str().map(|s| s.to_string()).unwrap_or_default();
    let cut = match message.rfind(" (line ") {
        Some(i) if message.ends_with(')') => message[..i].to_string(),
        _ => return e,
    };
    let fresh = errors::ExperimentError::new_err(cut);
    for attr in ["file", "path", "value", "reason"] {
        if let Ok(v) = e.value(py).getattr(attr) {
            let _ = fresh.value(py).setattr(attr, v);
        }
    }
    let _ = fresh.value(py).setattr("line", py.None());
    fresh
}

/// The names of the built-in experiments: the paper's, the studies' and the examples'.
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    taskilc_experiment::presets::all_names()
}

#[pymethods]
impl Experiment {
    /// Reads an experiment file (TOML); files it names (a URDF robot) are found beside it.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let mut source = Source::file(&path).map_err(|e| errors::input(py, &e))?;
        // the files it names stay found after a change of the working folder
        if let Files::Dir(dir) = &source.files {
            source.files = Files::Dir(absolute(dir));
        }
        Self::build(py, source, Vec::new())
    }

    /// Reads experiment text (TOML); `name` names it in messages; files it names (a URDF
    /// robot, an SVG drawing) are found in `base_dir` (default: the current folder).
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>", base_dir = None))]
    fn from_toml(
        py: Python<'_>,
        text: String,
        name: &str,
        base_dir: Option<std::path::PathBuf>,
    ) -> PyResult<Self> {
        let source = Source {
            text,
            name: name.to_string(),
            files: Files::Dir(absolute(&base_dir.unwrap_or_else(|| ".".into()))),
        };
        Self::build(py, source, Vec::new())
    }

    /// An experiment from a dict shaped as the file is (tables as dicts, SI units, angles in
    /// degrees where the file has them), e.g. from tomllib.load or exp.to_dict(); files it
    /// names are found in `base_dir` (default: the current folder).
    #[staticmethod]
    #[pyo3(signature = (d, name = "<dict>", base_dir = None))]
    fn from_dict(
        py: Python<'_>,
        d: &Bound<'_, PyDict>,
        name: &str,
        base_dir: Option<std::path::PathBuf>,
    ) -> PyResult<Self> {
        let table = convert::table(d, name)?;
        let text = toml::to_string(&table).map_err(|e| {
            errors::input(
                py,
                &InputError::about(name, "", format!("cannot be written as TOML: {e}")),
            )
        })?;
        // the line of TOML text the user never saw means nothing
        Self::from_toml(py, text, name, base_dir).map_err(|e| strip_line(py, e))
    }

    /// A built-in experiment by name (taskilc.presets() lists them), e.g. "lissajous".
    #[staticmethod]
    fn preset(py: Python<'_>, name: &str) -> PyResult<Self> {
        let source = Source::preset(name).map_err(|e| errors::input(py, &e))?;
        Self::build(py, source, Vec::new())
    }

    /// A new experiment with parameters set by dotted path, as `--set` does on the command
    /// line: {"learning.phi": 6.0, "initial.q0_deg[2]": 70}. Checked as if written in the file.
    fn with_params(&self, py: Python<'_>, params: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut more = Vec::new();
        for (k, v) in params.iter() {
            let path: String = k.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "with_params: keys must be field paths (str), not {}",
                    k.get_type()
                        .name()
                        .map_or_else(|_| "?".into(), |n| n.to_string())
                ))
            })?;
            let value = convert::to_toml(&v, &path)?;
            let o = Override::parse(&format!("{path}={value}"))
                .ok()
                .filter(|o| o.path == path && !path.is_empty())
                .ok_or_else(|| {
                    errors::input(
                        py,
                        &InputError::new(
                            &self.loaded.source,
                            "with_params",
                            format!("{path:?}"),
                            "is not a field path: keys joined by '.', list positions from 1 in brackets, e.g. \"initial.q0_deg[2]\"",
                        ),
                    )
                })?;
            more.push(o);
        }
        self.with(py, more)
    }

    /// The experiment as TOML text, its overrides applied: Experiment.from_toml reads it back
    /// to the same experiment.
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        let table = self.table(py)?;
        toml::to_string(&table).map_err(|e| {
            errors::input(
                py,
                &InputError::about(&self.loaded.source, "", e.to_string()),
            )
        })
    }

    /// The experiment as a dict shaped as the file is, its overrides applied.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let table = self.table(py)?;
        let json = serde_json::to_value(&table).map_err(|e| {
            errors::input(
                py,
                &InputError::about(&self.loaded.source, "", e.to_string()),
            )
        })?;
        convert::from_json(py, &json)
    }

    /// Checks the experiment again (it was checked when made) and returns the warnings: what
    /// the checks noticed but allowed (a learning gain past the sufficient condition, a path
    /// near the workspace's edge).
    fn validate(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let exp = &self.loaded.experiment;
        let integration = exp
            .check()
            .map_err(|e| errors::argument(py, &self.loaded.source, e))?;
        Ok(exp.warnings_with(&integration))
    }

    /// Runs the trials (all of the experiment's, or `trials`), learning between them, with the
    /// interpreter free for other threads. Ctrl-C (a notebook's interrupt button) stops it
    /// after the current trial and raises taskilc.Interrupted, whose `result` is the Result of
    /// the trials that finished. `progress`: None shows a progress bar in a notebook or a
    /// terminal once the run has taken half a second, True always, False never; a function
    /// `progress(done, total)` is called after each trial instead.
    /// `records`: the trials whose records to keep: "all" (default), "none", "last", or a list
    /// of trial numbers; every trial's metrics are kept. Raises SimulationError if a trial
    /// blows up; its `result` is then the Result of the trials before it (None if there were
    /// none), whose summary says the run stopped ("stopped", the verdict), with the last of
    /// them kept when the last trial was to be.
    /// `law`: a learning law of your own in place of the experiment's, a function
    /// `law(e_prev, v_prev, context) -> v_next` called after each trial with the position
    /// errors Δx at the controller's samples (shape (points, task), m), the v it ran with on the
    /// learned samples (shape (learned, task), N) and a LawContext whose apply_G and apply_GT
    /// apply the lifted model of that trial (the nominal model linearised about its own trial
    /// with v_prev); eq. 27, the Q-filter and forgetting apply as for any law. An exception in
    /// it stops the run after the trial and is raised.
    #[pyo3(signature = (trials = None, records = None, law = None, progress = None))]
    fn run(
        &self,
        py: Python<'_>,
        trials: Option<i64>,
        records: Option<&Bound<'_, PyAny>>,
        law: Option<&Bound<'_, PyAny>>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<RunResult> {
        let loaded = match trials {
            Some(n) if n < 1 => {
                return Err(errors::input(
                    py,
                    &InputError::new(&self.loaded.source, "trials", n, "must be at least 1"),
                ));
            }
            Some(n) => self.with(py, vec![Override::trials(n as usize)])?.loaded,
            None => self.loaded.clone(),
        };
        let (loaded, law_error) = match law {
            Some(f) => {
                let (experiment, error) = crate::law::with_law(py, &loaded, f)?;
                (Arc::new(loaded.with_experiment(experiment)), Some(error))
            }
            None => (loaded, None),
        };
        let keep = records_list(py, &loaded, records)?;
        check_memory(py, &loaded, keep.len())?;
        let planned = loaded.experiment.trials;
        let progress_module = py.import("taskilc._progress")?;
        let bar = progress_module
            .call_method1(
                "bar",
                (planned, loaded.experiment.name.clone(), "trial", progress),
            )?
            .unbind();
        // an error raised in Python between trials (the law's, the progress callback's)
        let raised = std::sync::Mutex::new(None);
        let mut interrupted = false;
        let outcome = py.detach(|| {
            taskilc_output::stream_trials_while(
                &loaded.experiment,
                loaded.integration,
                &|trial| keep.binary_search(&trial).is_ok(),
                |_, m| {
                    // the user's law failed after this trial: the run stops, its error raised
                    if let Some(e) = law_error.as_ref().and_then(|e| e.lock().ok()?.take()) {
                        // the interrupt button pressed while the law ran: an interrupt, not
                        // the law's failure (the law's last update is not applied)
                        if Python::attach(|py| e.is_instance_of::<PyKeyboardInterrupt>(py)) {
                            interrupted = true;
                            return Ok(false);
                        }
                        *raised.lock().expect("not poisoned") = Some(e);
                        return Err("the learning law failed".into());
                    }
                    Python::attach(|py| {
                        let note = format!("rms error {:.3e} m", m.rms_error_m);
                        let signals = bar
                            .bind(py)
                            .call_method1("update", (m.trial, note))
                            .and_then(|_| py.check_signals());
                        match signals {
                            Ok(()) => Ok(true),
                            // the interrupt button: stop here, keeping the trials done
                            Err(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => {
                                interrupted = true;
                                Ok(false)
                            }
                            Err(e) => {
                                let message = e.to_string();
                                *raised.lock().expect("not poisoned") = Some(e);
                                Err(message)
                            }
                        }
                    })
                },
            )
        });
        // a second interrupt while the bar closes is the first one's
        let closed = bar.bind(py).call_method0("close");
        if let Err(e) = closed
            && !e.is_instance_of::<PyKeyboardInterrupt>(py)
        {
            return Err(e);
        }
        let mut outcome = outcome.map_err(|e| match e {
            taskilc_output::StreamError::Run(e) => errors::run(py, &loaded, &e),
            taskilc_output::StreamError::Output(message) => raised
                .lock()
                .expect("not poisoned")
                .take()
                .unwrap_or_else(|| pyo3::exceptions::PyRuntimeError::new_err(message)),
        })?;
        // an interrupt after the last trial: the run is whole
        if interrupted && outcome.metrics.len() < planned {
            let done = outcome.metrics.len();
            outcome.written = taskilc_output::Written {
                trials: outcome.records.iter().map(|r| r.trial).collect(),
                note: None,
            };
            let result = Py::new(py, RunResult::new(py, loaded.clone(), outcome)?)?;
            let message = format!(
                "{}: interrupted after {done} of {planned} trials; the exception's `result` holds \
                 them (in a notebook: sys.last_value.result)",
                loaded.experiment.name
            );
            let err = progress_module
                .getattr("Interrupted")?
                .call1((message, result))?;
            return Err(PyErr::from_value(err));
        }
        let Some(stop) = outcome.stopped.clone() else {
            outcome.written = taskilc_output::Written {
                trials: keep,
                note: None,
            };
            return RunResult::new(py, loaded, outcome);
        };
        // a trial stopped the run: the error carries the trials before it as a Result
        outcome.written = taskilc_output::Written {
            trials: outcome.records.iter().map(|r| r.trial).collect(),
            note: None,
        };
        let err = errors::run(py, &loaded, &taskilc::RunError::Simulation(stop));
        let before = if outcome.metrics.is_empty() {
            None
        } else {
            Some(Py::new(py, RunResult::new(py, loaded, outcome)?)?)
        };
        err.value(py).setattr("result", before)?;
        Err(err)
    }

    /// The learning loop, to step yourself: run_trial() runs the next trial and applies the
    /// experiment's learning law; feedforward (v_n) can be read and replaced between trials.
    fn learner(&self, py: Python<'_>) -> PyResult<Learner> {
        Learner::new(py, self.loaded.clone())
    }

    /// The controller of one trial on a real robot (or a plant you simulate), with the
    /// feedforward `feedforward` (an array of shape (samples, task), a feedforward file's path,
    /// or None: zeros, the first trial) and, with contact, the force correction σ_n
    /// `force_correction_n` (shape (samples,); `force_feedforward` is its deprecated name).
    #[pyo3(signature = (feedforward = None, force_correction_n = None, *, force_feedforward = None))]
    fn controller(
        &self,
        py: Python<'_>,
        feedforward: Option<&Bound<'_, PyAny>>,
        force_correction_n: Option<&Bound<'_, PyAny>>,
        force_feedforward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::controller::Controller> {
        let sigma = crate::controller::force_correction_arg(
            py,
            "Experiment.controller",
            force_correction_n,
            force_feedforward,
        )?;
        crate::controller::Controller::new(py, self.loaded.clone(), feedforward, sigma)
    }

    /// The learning update between trials from what a robot logged: `log` a log file's path
    /// (CSV t, q1.., qdot1.., ...) or a dict of arrays ("t", "q", "qdot", optionally "x",
    /// "xdot", "lambda_n", "u"), one row per grid sample; `feedforward` (and
    /// `force_correction_n`, σ_n; `force_feedforward` is its deprecated name) what that trial
    /// ran with (None: zeros). Returns the next feedforward and the trial's record and
    /// metrics, exactly as `taskilc learn` computes them.
    #[pyo3(signature = (
        log, feedforward = None, force_correction_n = None, trial = 1, *, force_feedforward = None
    ))]
    fn learn(
        &self,
        py: Python<'_>,
        log: &Bound<'_, PyAny>,
        feedforward: Option<&Bound<'_, PyAny>>,
        force_correction_n: Option<&Bound<'_, PyAny>>,
        trial: i64,
        force_feedforward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::controller::Learned> {
        let sigma = crate::controller::force_correction_arg(
            py,
            "Experiment.learn",
            force_correction_n,
            force_feedforward,
        )?;
        crate::controller::learn(py, self.loaded.clone(), log, feedforward, sigma, trial)
    }

    /// The convergence certificate of the learning (what `taskilc certify` computes and writes
    /// to certificate.json): the trial linearised about `about` ("last", the experiment's last
    /// trial; "desired", the trial run with the ideal input v_d; or a trial number from 1), the
    /// trial-to-trial map's spectral radius and 2-norm, the verdict, the `predict` trials after
    /// the reference predicted by the linear model and simulated, the largest gains
    /// (`boundary`) and plant mass scales (`robustness`) that keep it converging. A dict with
    /// the JSON file's keys; the growth direction's signals are numpy arrays. Raises
    /// ExperimentError for what the certificate cannot cover (a pen that lifts, a delayed
    /// sensor, a law that is not linear), SimulationError if a trial blows up first.
    #[pyo3(signature = (about = None, predict = 10, boundary = true, robustness = true))]
    fn certify<'py>(
        &self,
        py: Python<'py>,
        about: Option<&Bound<'py, PyAny>>,
        predict: i64,
        boundary: bool,
        robustness: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        crate::certify::certify(py, &self.loaded, about, predict, boundary, robustness)
    }

    /// The robot's kinematics and dynamics (numpy in and out, radians).
    #[getter]
    fn robot(&self) -> Robot {
        Robot::new(self.loaded.clone())
    }

    /// The experiment's name.
    #[getter]
    fn name(&self) -> String {
        self.loaded.experiment.name.clone()
    }

    /// Its one-line description.
    #[getter]
    fn description(&self) -> String {
        self.loaded.description.clone()
    }

    /// Where it came from: a path, `<built-in NAME>`, `<string>` or `<dict>`.
    #[getter]
    fn source(&self) -> String {
        self.loaded.source.clone()
    }

    /// The number of trials a run makes.
    #[getter]
    fn trials(&self) -> usize {
        self.loaded.experiment.trials
    }

    /// The sample period of the records (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.loaded.experiment.dt
    }

    /// Samples per trial.
    #[getter]
    fn samples(&self) -> usize {
        self.loaded.experiment.samples()
    }

    /// The motion's duration T (s); a trial may run on past it.
    #[getter]
    fn duration(&self) -> f64 {
        self.loaded.experiment.motion.duration()
    }

    /// The overrides applied, as `path=value` text.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.iter().map(|o| o.text.clone()).collect()
    }

    /// What the checks noticed but allowed.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.loaded.warnings.clone()
    }

    /// Every parameter of the file, flattened: a list of dicts with `path`, `value` (TOML text)
    /// and `origin` ("", "derived", "reconstructed" or "override").
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = (self.loaded.parameters.iter())
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("path", &p.path)?;
                d.set_item("value", &p.value)?;
                d.set_item("origin", p.origin)?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// The notebook's display: the name, the source, the parameters with their provenance.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::display::html(slf.py(), "experiment_html", slf.as_any())
    }

    fn __repr__(&self) -> String {
        let e = &self.loaded.experiment;
        format!(
            "<taskilc.Experiment {:?} from {}: {} joints, {} trials of {} samples>",
            e.name,
            self.loaded.source,
            e.robot.dof(),
            e.trials,
            e.samples()
        )
    }
}

impl Experiment {
    /// The file's table, the overrides applied.
    fn table(&self, py: Python<'_>) -> PyResult<toml::Table> {
        let mut table: toml::Table = toml::from_str(&self.source.text).map_err(|e| {
            errors::input(
                py,
                &InputError::about(&self.loaded.source, "", e.to_string()),
            )
        })?;
        for o in &self.overrides {
            o.apply(&mut table).map_err(|e| errors::input(py, &e))?;
        }
        Ok(table)
    }
}
