//! `taskilc.Learner`: the learning loop stepped from Python, so that a learning law written in
//! Python can replace or be compared with the experiment's (eq. 3, eq. 23, eq. 27).

use crate::errors;
use crate::result::Trial;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::sync::Arc;
use taskilc::TrialRecord;
use taskilc_experiment::Loaded;

/// The learning loop of an experiment. run_trial() runs the next trial with the current
/// feedforward v_n and then applies the experiment's learning law to it (and eq. 27 to σ_n,
/// `force_correction_n`, with contact); `feedforward` can be read and replaced between trials (shape (samples,
/// task), N), so a user's own law can take the place of the experiment's. One thread at a
/// time: reading it from another thread while run_trial runs raises RuntimeError.
#[pyclass(module = "taskilc")]
pub struct Learner {
    loaded: Arc<Loaded>,
    inner: taskilc::Learner,
    rec: TrialRecord,
}

impl Learner {
    pub(crate) fn new(py: Python<'_>, loaded: Arc<Loaded>) -> PyResult<Self> {
        let inner = (loaded.experiment)
            .learner_with(loaded.integration)
            .map_err(|e| errors::argument(py, &loaded.source, e))?;
        let rec = inner.new_record();
        Ok(Self { loaded, inner, rec })
    }

    fn m(&self) -> usize {
        self.loaded.experiment.robot.task().dim()
    }
}

#[pymethods]
impl Learner {
    /// Runs the next trial (the interpreter free meanwhile), applies the learning law, and
    /// returns the trial's record. Raises SimulationError if the trial blows up.
    fn run_trial(&mut self, py: Python<'_>) -> PyResult<Trial> {
        let (inner, rec) = (&mut self.inner, &mut self.rec);
        let metrics = py
            .detach(|| inner.run_trial(rec))
            .map_err(|e| errors::run(py, &self.loaded, &e.into()))?;
        Ok(Trial {
            rec: self.rec.clone(),
            metrics,
        })
    }

    /// The feedforward v_n the next trial will use (N), shape (samples, task). Set it to any
    /// finite array of that shape (a list of lists too).
    #[getter]
    fn get_feedforward<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        crate::convert::vectors(py, self.inner.feedforward(), self.m())
    }

    #[setter]
    fn set_feedforward(&mut self, py: Python<'_>, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let (samples, m) = (self.loaded.experiment.samples(), self.m());
        let flat = crate::arrays::matrix(
            py,
            &self.loaded.source,
            "feedforward",
            v,
            (samples, m),
            "one value per sample and task coordinate",
        )?;
        let rows = taskilc::learning::task_vectors(&flat, m);
        self.inner
            .set_feedforward(&rows)
            .map_err(|e| errors::argument(py, &self.loaded.source, e))
    }

    /// The learned force correction σ_n the next trial will use (N, eq. 27), shape (samples,),
    /// what that trial's `force_correction_n` will be; None without contact.
    #[getter]
    fn force_correction_n<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        (self.loaded.experiment.contact.is_some())
            .then(|| PyArray1::from_slice(py, self.inner.force_correction()))
    }

    /// Deprecated: `force_correction_n` (DeprecationWarning).
    #[getter]
    fn force_feedforward<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        errors::deprecated(
            py,
            "Learner.force_feedforward",
            "Learner.force_correction_n",
        )?;
        Ok(self.force_correction_n(py))
    }

    /// Trials run so far.
    #[getter]
    fn trials_done(&self) -> usize {
        self.inner.trials_done()
    }

    /// The sample times of a trial (s), shape (samples,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let dt = self.loaded.experiment.dt;
        let samples = self.loaded.experiment.samples();
        PyArray1::from_vec(py, (0..samples).map(|k| k as f64 * dt).collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "<taskilc.Learner {:?}: {} trials done>",
            self.loaded.experiment.name,
            self.inner.trials_done()
        )
    }
}
