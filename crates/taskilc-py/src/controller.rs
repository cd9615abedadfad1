//! `taskilc.Controller` and `Experiment.learn`: the real-robot pieces from Python, a torque
//! loop ticked by the user's driver (or a MuJoCo plant) and the learning update between trials
//! from what it logged.

use crate::arrays;
use crate::errors;
use crate::result::Trial;
use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use taskilc::online::controller::SafetyLimits;
use taskilc::online::logs::TrialLog;
use taskilc_experiment::{InputError, Loaded};

use taskilc::learning::task_vectors as rows;

/// A feedforward argument: None (zeros), a feedforward file's path, or an array of shape
/// (samples, task); and σ_n (`force_correction_n`): None (zeros, or the file's) or an array of
/// shape (samples,).
pub fn feedforward_arg(
    py: Python<'_>,
    loaded: &Loaded,
    v: Option<&Bound<'_, PyAny>>,
    sigma: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Vec<Vector3<f64>>, Vec<f64>)> {
    let exp = &loaded.experiment;
    let (samples, m) = (exp.samples(), exp.robot.task().dim());
    let (mut v_out, mut sigma_out) = (vec![Vector3::zeros(); samples], Vec::new());
    if let Some(v) = v.filter(|v| !v.is_none()) {
        if let Ok(path) = v.extract::<std::path::PathBuf>() {
            let (a, b) = taskilc_output::logs::read_feedforward(&path, exp)
                .map_err(|e| errors::input(py, &e))?;
            (v_out, sigma_out) = (a, b);
        } else {
            let flat = arrays::matrix(
                py,
                &loaded.source,
                "feedforward",
                v,
                (samples, m),
                "one value per sample and task coordinate",
            )?;
            v_out = rows(&flat, m);
        }
    }
    if let Some(s) = sigma.filter(|s| !s.is_none()) {
        sigma_out = arrays::vector(py, &loaded.source, "force_correction_n", s, samples)?;
    }
    let core = |e: taskilc::learning::FeedforwardError| errors::argument(py, &loaded.source, e);
    taskilc::learning::check_feedforward(&v_out, samples, m).map_err(core)?;
    taskilc::learning::check_force_correction(&sigma_out, samples, exp.contact.is_some())
        .map_err(|e| errors::argument(py, &loaded.source, e))?;
    Ok((v_out, sigma_out))
}

/// The force correction argument, `force_correction_n`, or given by its deprecated name
/// `force_feedforward` (a DeprecationWarning); both at once is a TypeError.
pub fn force_correction_arg<'a, 'py>(
    py: Python<'py>,
    function: &str,
    force_correction_n: Option<&'a Bound<'py, PyAny>>,
    force_feedforward: Option<&'a Bound<'py, PyAny>>,
) -> PyResult<Option<&'a Bound<'py, PyAny>>> {
    match (force_correction_n, force_feedforward) {
        (Some(_), Some(_)) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{function}() got force_correction_n and force_feedforward, its deprecated name: \
             give force_correction_n alone"
        ))),
        (None, Some(old)) => {
            errors::deprecated(
                py,
                &format!("{function}(force_feedforward=...)"),
                &format!("{function}(force_correction_n=...)"),
            )?;
            Ok(Some(old))
        }
        (new, None) => Ok(new),
    }
}

/// The controller of one trial on a real robot: eq. 2 (eq. 26 with contact) at the robot's own
/// rate from its measured q and qdot, with the feedforward learned so far. torque() refuses a
/// reading that is not finite or of the wrong length with ControlError (a real driver applies
/// zero torque then); safety limits clamp the torque and the feedforward and stop the
/// controller, latched until reset(), when the task error passes a threshold.
#[pyclass(module = "taskilc")]
pub struct Controller {
    loaded: Arc<Loaded>,
    inner: taskilc::online::controller::Controller,
    u: Vec<f64>,
}

impl Controller {
    pub(crate) fn new(
        py: Python<'_>,
        loaded: Arc<Loaded>,
        v: Option<&Bound<'_, PyAny>>,
        sigma: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut inner = loaded
            .experiment
            .controller()
            .map_err(|e| errors::argument(py, &loaded.source, e))?;
        let (v, sigma) = feedforward_arg(py, &loaded, v, sigma)?;
        inner
            .set_feedforward(&v, &sigma)
            .map_err(|e| errors::argument(py, &loaded.source, e))?;
        let u = vec![0.0; inner.dof()];
        Ok(Self { loaded, inner, u })
    }

    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.dof();
        let q = arrays::vector(py, &self.loaded.source, "q", q, n)?;
        let qdot = arrays::vector(py, &self.loaded.source, "qdot", qdot, n)?;
        match self.inner.torque(t, &q, &qdot, &mut self.u) {
            Ok(_) => Ok(PyArray1::from_slice(py, &self.u)),
            Err(e) => Err(errors::control(py, &e)),
        }
    }
}

#[pymethods]
impl Controller {
    /// The joint torques (N m, shape (joints,)) at time t (s since the trial's start) for the
    /// reading q (rad) and qdot (rad/s). Raises ControlError (code and message as the C ABI's)
    /// for a reading that is not finite or of the wrong length, a negative time, or a stop.
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.tick(py, t, q, qdot)
    }

    /// The torques at tick `tick` of the controller's period (t = tick × period_s).
    fn torque_at_tick<'py>(
        &mut self,
        py: Python<'py>,
        tick: u64,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = tick as f64 * self.inner.period_s();
        self.tick(py, t, q, qdot)
    }

    /// Replaces the feedforward: an array of shape (samples, task) or a feedforward file's path
    /// (as `taskilc learn` writes), and with contact the force correction σ_n,
    /// `force_correction_n`, shape (samples,) (None: zeros or the file's). `force_feedforward`
    /// is its deprecated name.
    #[pyo3(signature = (feedforward, force_correction_n = None, *, force_feedforward = None))]
    fn set_feedforward(
        &mut self,
        py: Python<'_>,
        feedforward: &Bound<'_, PyAny>,
        force_correction_n: Option<&Bound<'_, PyAny>>,
        force_feedforward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let sigma = force_correction_arg(
            py,
            "Controller.set_feedforward",
            force_correction_n,
            force_feedforward,
        )?;
        let (v, sigma) = feedforward_arg(py, &self.loaded, Some(feedforward), sigma)?;
        self.inner
            .set_feedforward(&v, &sigma)
            .map_err(|e| errors::argument(py, &self.loaded.source, e))
    }

    /// Sets the safety limits: a torque clamp per joint (N m), a clamp on each component of
    /// the feedforward (N), and the task error (m) past which the controller stops; None for
    /// none.
    #[pyo3(signature = (torque_nm = None, feedforward_n = None, tracking_error_m = None))]
    fn set_limits(
        &mut self,
        py: Python<'_>,
        torque_nm: Option<&Bound<'_, PyAny>>,
        feedforward_n: Option<f64>,
        tracking_error_m: Option<f64>,
    ) -> PyResult<()> {
        let n = self.inner.dof();
        let torque_nm = match torque_nm {
            Some(t) if !t.is_none() => Some(taskilc::JointVector::from_slice(&arrays::vector(
                py,
                &self.loaded.source,
                "limits.torque_nm",
                t,
                n,
            )?)),
            _ => None,
        };
        self.inner
            .set_limits(SafetyLimits {
                torque_nm,
                feedforward_n,
                tracking_error_m,
            })
            .map_err(|e| errors::argument(py, &self.loaded.source, e))
    }

    /// Starts a new trial: clears a latched stop.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Whether the tracking-error limit has stopped the controller.
    #[getter]
    fn stopped(&self) -> bool {
        self.inner.stopped().is_some()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Samples of the experiment's grid (the rows of a feedforward).
    #[getter]
    fn samples(&self) -> usize {
        self.inner.samples()
    }

    /// The grid's step (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// The controller's period (s): the experiment's control.rate_hz, else the grid's step.
    #[getter]
    fn period_s(&self) -> f64 {
        self.inner.period_s()
    }

    fn __repr__(&self) -> String {
        format!(
            "<taskilc.Controller {:?}: {} joints, period {} s>",
            self.loaded.experiment.name,
            self.inner.dof(),
            self.inner.period_s()
        )
    }
}

/// What Experiment.learn gives: the next trial's feedforward, and the logged trial as a record
/// with its metrics.
#[pyclass(module = "taskilc", frozen)]
pub struct Learned {
    loaded: Arc<Loaded>,
    v: Vec<Vector3<f64>>,
    sigma: Vec<f64>,
    trial: Py<Trial>,
}

#[pymethods]
impl Learned {
    /// The next trial's feedforward v (N), shape (samples, task).
    #[getter]
    fn feedforward<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        crate::convert::vectors(py, &self.v, self.loaded.experiment.robot.task().dim())
    }

    /// The next trial's force correction σ_n (N, eq. 27), shape (samples,), the feedforward
    /// file's `force_correction_n`; None without contact.
    #[getter]
    fn force_correction_n<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        (self.loaded.experiment.contact.is_some()).then(|| PyArray1::from_slice(py, &self.sigma))
    }

    /// Deprecated: `force_correction_n` (DeprecationWarning).
    #[getter]
    fn force_feedforward<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        errors::deprecated(
            py,
            "Learned.force_feedforward",
            "Learned.force_correction_n",
        )?;
        Ok(self.force_correction_n(py))
    }

    /// The logged trial as a record (x, x_d, the errors, the feedforward it ran with).
    #[getter]
    fn trial(&self, py: Python<'_>) -> Py<Trial> {
        self.trial.clone_ref(py)
    }

    /// The logged trial's metrics.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.trial.bind(py).getattr("metrics")
    }

    /// Writes the feedforward as `taskilc learn` does (CSV t, v_x.., force_correction_n), whole
    /// or not at all: the file a C or C++ controller loads.
    fn write(&self, path: std::path::PathBuf) -> PyResult<std::path::PathBuf> {
        let csv =
            taskilc_output::logs::feedforward_csv(&self.loaded.experiment, &self.v, &self.sigma);
        taskilc_output::logs::write_file_atomically(&path, &csv)
            .map_err(pyo3::exceptions::PyOSError::new_err)?;
        Ok(path)
    }
}

/// A log argument: a log file's path, or a dict of arrays (`t` (samples,), `q` and `qdot`
/// (samples, joints), optionally `x`, `xdot` (samples, task), `lambda_n` (samples,; its
/// deprecated key `lambda` warns), `u`).
fn log_arg(py: Python<'_>, loaded: &Loaded, log: &Bound<'_, PyAny>) -> PyResult<TrialLog> {
    let exp = &loaded.experiment;
    if let Ok(d) = log.cast::<PyDict>() {
        let (samples, n, m) = (exp.samples(), exp.robot.dof(), exp.robot.task().dim());
        let src = &loaded.source;
        // the log file's column names where they differ: lambda_n for the force (`lambda`
        // its deprecated key)
        const KEYS: [&str; 8] = ["t", "q", "qdot", "x", "xdot", "lambda", "lambda_n", "u"];
        for (k, _) in d.iter() {
            let key: String = k.extract().unwrap_or_default();
            if !KEYS.contains(&key.as_str()) {
                return Err(errors::input(
                    py,
                    &InputError::new(
                        src,
                        "log",
                        format!("{key:?}"),
                        "is not a log's key (t, q, qdot, and optionally x, xdot, lambda_n, u)",
                    ),
                ));
            }
        }
        let get = |key: &str| d.get_item(key).ok().flatten();
        let need = |key: &str| {
            get(key).ok_or_else(|| {
                errors::input(
                    py,
                    &InputError::about(
                        src,
                        format!("log.{key}"),
                        "missing (a log has t, q and qdot)",
                    ),
                )
            })
        };
        let t = arrays::vector(py, src, "log.t", &need("t")?, samples)?;
        let rows_of = |key: &str, cols: usize, what: &str| -> PyResult<Option<Vec<f64>>> {
            match get(key) {
                Some(a) if !a.is_none() => Ok(Some(arrays::matrix(
                    py,
                    src,
                    &format!("log.{key}"),
                    &a,
                    (t.len(), cols),
                    what,
                )?)),
                _ => Ok(None),
            }
        };
        let q = rows_of("q", n, "one row per sample, one column per joint")?.ok_or_else(|| {
            errors::input(
                py,
                &InputError::about(src, "log.q", "missing (a log has t, q and qdot)"),
            )
        })?;
        let qdot =
            rows_of("qdot", n, "one row per sample, one column per joint")?.ok_or_else(|| {
                errors::input(
                    py,
                    &InputError::about(src, "log.qdot", "missing (a log has t, q and qdot)"),
                )
            })?;
        let task = |key: &str| -> PyResult<Option<Vec<Vector3<f64>>>> {
            Ok(
                rows_of(key, m, "one row per sample, one column per task coordinate")?
                    .map(|f| rows(&f, m)),
            )
        };
        let lambda = match (get("lambda_n"), get("lambda")) {
            (Some(_), Some(_)) => {
                return Err(errors::input(
                    py,
                    &InputError::about(
                        src,
                        "log.lambda",
                        "the contact force twice: lambda_n and its deprecated key lambda \
                         (give lambda_n alone)",
                    ),
                ));
            }
            (None, Some(a)) => {
                errors::deprecated(py, "the log's key \"lambda\"", "\"lambda_n\"")?;
                Some(a)
            }
            (a, None) => a,
        };
        let lambda = match lambda {
            Some(a) if !a.is_none() => Some(arrays::vector(py, src, "log.lambda_n", &a, samples)?),
            _ => None,
        };
        return Ok(TrialLog {
            x: task("x")?,
            xdot: task("xdot")?,
            lambda,
            u: rows_of("u", n, "one row per sample, one column per joint")?,
            t,
            q,
            qdot,
        });
    }
    let path: std::path::PathBuf = log.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "log must be a log file's path or a dict of arrays (t, q, qdot, ...)",
        )
    })?;
    taskilc_output::logs::read_log(&path, exp).map_err(|e| errors::input(py, &e))
}

/// Experiment.learn: the learning update from a logged trial.
pub fn learn(
    py: Python<'_>,
    loaded: Arc<Loaded>,
    log: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
    sigma: Option<&Bound<'_, PyAny>>,
    trial: i64,
) -> PyResult<Learned> {
    if trial < 1 {
        return Err(errors::input(
            py,
            &InputError::new(&loaded.source, "trial", trial, "trials count from 1"),
        ));
    }
    let trial_log = log_arg(py, &loaded, log)?;
    let (v, sigma) = feedforward_arg(py, &loaded, v, sigma)?;
    let learned = loaded
        .experiment
        .learn_from_log(&trial_log, &v, &sigma, trial as usize)
        .map_err(|e| errors::argument(py, &loaded.source, e))?;
    let trial = Py::new(
        py,
        Trial {
            rec: learned.record,
            metrics: learned.metrics,
        },
    )?;
    Ok(Learned {
        loaded,
        v: learned.v,
        sigma: learned.sigma,
        trial,
    })
}
