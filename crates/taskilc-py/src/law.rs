//! `Experiment.run(law=...)`: a learning law written in Python, called between trials with the
//! lifted model of the trial just run, so that it can be compared with the built-in laws on the
//! same terms.

use crate::errors;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};
use taskilc::learning::LearningLaw;
use taskilc::learning::model_based::{ModelLaw, ModelStep, TrialModel};

/// A user's law: `law(e_prev, v_prev, context) -> v_next`. The first exception it raises (or a
/// result of the wrong shape) is kept and stops the run after the trial.
#[derive(Debug)]
pub struct PythonLaw {
    /// The function.
    pub function: Py<PyAny>,
    /// Its first failure.
    pub error: Arc<Mutex<Option<PyErr>>>,
    /// The experiment's source, for the refusals' text.
    pub source: String,
    /// Trials updated so far.
    pub calls: Mutex<usize>,
}

impl LearningLaw for PythonLaw {
    fn name(&self) -> &'static str {
        "python"
    }
    fn phi(&self) -> f64 {
        0.0
    }
    fn appendix_a(&self) -> bool {
        false
    }
    fn gains(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
    fn update(
        &self,
        _: &mut [nalgebra::Vector3<f64>],
        _: &[nalgebra::Vector3<f64>],
        _: &[nalgebra::Vector3<f64>],
    ) {
    }
    fn model_based(&self) -> Option<&dyn ModelLaw> {
        Some(self)
    }
}

impl ModelLaw for PythonLaw {
    fn step(&self, model: &mut TrialModel, e: &[f64], v: &mut [f64]) -> ModelStep {
        let trial = {
            let mut calls = self.calls.lock().expect("not poisoned");
            *calls += 1;
            *calls
        };
        Python::attach(|py| {
            if self.error.lock().expect("not poisoned").is_some() {
                return;
            }
            if let Err(err) = self.call(py, model, trial, e, v) {
                *self.error.lock().expect("not poisoned") = Some(err);
            }
        });
        ModelStep {
            solve: None,
            beta: None,
            model_norm: None,
        }
    }
}

impl PythonLaw {
    fn call(
        &self,
        py: Python<'_>,
        model: &TrialModel,
        trial: usize,
        e: &[f64],
        v: &mut [f64],
    ) -> PyResult<()> {
        let dim = model.dim();
        let (points, learned) = (model.outputs() / dim, model.inputs() / dim);
        let e_arr = PyArray1::from_slice(py, e).reshape([points, dim])?;
        let v_arr = PyArray1::from_slice(py, v).reshape([learned, dim])?;
        let context = Py::new(
            py,
            LawContext {
                model: model.clone(),
                dim,
                learned,
                trial,
            },
        )?;
        let out = self.function.call1(py, (e_arr, v_arr, context))?;
        let values = crate::arrays::matrix(
            py,
            &self.source,
            "law(...)",
            out.bind(py),
            (learned, dim),
            "v_next, one row per learned sample, one column per task coordinate",
        )?;
        if let Some(bad) = values.iter().find(|x| !x.is_finite()) {
            return Err(errors::argument(
                py,
                &self.source,
                taskilc::ExperimentError::new(
                    "law(...)",
                    bad,
                    format!("returned a v_next that is not finite in trial {trial}"),
                ),
            ));
        }
        v.copy_from_slice(&values);
        Ok(())
    }
}

/// What a Python learning law is given besides the errors and v: the lifted model G of the
/// trial just run (the nominal model linearised about its own trial with v_prev), applied by
/// its forward and adjoint passes, on the controller's samples.
#[pyclass(module = "taskilc", name = "LawContext")]
pub struct LawContext {
    model: TrialModel,
    dim: usize,
    learned: usize,
    trial: usize,
}

#[pymethods]
impl LawContext {
    /// The trial just run, from 1.
    #[getter]
    fn trial(&self) -> usize {
        self.trial
    }

    /// Controller samples of the errors: the rows of e_prev and of apply_G's result.
    #[getter]
    fn points(&self) -> usize {
        self.model.points()
    }

    /// Samples whose v learns: the rows of v_prev and of apply_GT's result (fewer than points
    /// with learn_until = "T").
    #[getter]
    fn learned(&self) -> usize {
        self.learned
    }

    /// G dv: the change of the position error (m, shape (points, task)) that a change dv of v
    /// (N, shape (learned, task)) makes, by the forward pass.
    #[allow(non_snake_case)]
    fn apply_G<'py>(&self, py: Python<'py>, dv: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let x = crate::arrays::matrix(
            py,
            "LawContext",
            "dv",
            dv,
            (self.learned, self.dim),
            "a change of v on the learned samples",
        )?;
        let mut y = vec![0.0; self.model.outputs()];
        self.model.forward(&x, &mut y);
        Ok(PyArray1::from_vec(py, y)
            .reshape([self.model.points(), self.dim])?
            .into_any())
    }

    /// Gᵀ w: the adjoint pass, from an array of the errors' shape (points, task) to one of v's
    /// (learned, task).
    #[allow(non_snake_case)]
    fn apply_GT<'py>(&self, py: Python<'py>, w: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let y = crate::arrays::matrix(
            py,
            "LawContext",
            "w",
            w,
            (self.model.points(), self.dim),
            "a signal on the errors' samples",
        )?;
        let mut x = vec![0.0; self.model.inputs()];
        self.model.adjoint(&y, &mut x);
        Ok(PyArray1::from_vec(py, x)
            .reshape([self.learned, self.dim])?
            .into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "LawContext(trial {}: the lifted model on {} controller samples, {} learned, {} task coordinates)",
            self.trial,
            self.model.points(),
            self.learned,
            self.dim
        )
    }
}

/// The experiment with `function` as its learning law.
pub fn with_law(
    py: Python<'_>,
    loaded: &taskilc_experiment::Loaded,
    function: &Bound<'_, PyAny>,
) -> PyResult<(taskilc::Experiment, Arc<Mutex<Option<PyErr>>>)> {
    if !function.is_callable() {
        return Err(errors::argument(
            py,
            &loaded.source,
            taskilc::ExperimentError::new(
                "law",
                function.repr().map_or("?".into(), |r| r.to_string()),
                "must be a function law(e_prev, v_prev, context) -> v_next",
            ),
        ));
    }
    let error = Arc::new(Mutex::new(None));
    let mut exp = loaded.experiment.clone();
    exp.learning = Arc::new(PythonLaw {
        function: function.clone().unbind(),
        error: error.clone(),
        source: loaded.source.clone(),
        calls: Mutex::new(0),
    });
    // the rules a law has a part in (a model-based law needs a linearisable world)
    exp.check_reusing(loaded.integration)
        .map_err(|e| errors::argument(py, &loaded.source, e))?;
    Ok((exp, error))
}
