//! `taskilc.Robot`: the experiment's robot model, its kinematics and dynamics at a state given
//! as numpy arrays (radians), computed by the same code the simulator runs and `taskilc
//! inspect` prints.

use crate::errors;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::sync::Arc;
use taskilc::experiment::StateReport;
use taskilc_experiment::Loaded;

/// The robot of an experiment: n joints, a task of m coordinates. Angles in radians, SI units;
/// q and qdot are arrays (or sequences) of n numbers.
#[pyclass(module = "taskilc", frozen)]
pub struct Robot {
    loaded: Arc<Loaded>,
}

impl Robot {
    pub(crate) fn new(loaded: Arc<Loaded>) -> Self {
        Self { loaded }
    }

    fn report(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        qdot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<StateReport> {
        let (source, n) = (&self.loaded.source, self.loaded.experiment.robot.dof());
        let q = crate::arrays::vector(py, source, "q", q, n)?;
        let qdot = match qdot {
            Some(v) => crate::arrays::vector(py, source, "qdot", v, n)?,
            None => vec![0.0; q.len()],
        };
        self.loaded
            .experiment
            .state_report(&q, &qdot)
            .map_err(|e| errors::argument(py, &self.loaded.source, e))
    }
}

fn rows<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(PyArray2::from_vec2(py, rows)?)
}

#[pymethods]
impl Robot {
    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.loaded.experiment.robot.name.clone()
    }

    /// The number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.loaded.experiment.robot.dof()
    }

    /// The task's coordinate names (m of them), e.g. ["x", "y"].
    #[getter]
    fn task(&self) -> Vec<&'static str> {
        self.loaded.experiment.robot.task().names()
    }

    /// The total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.loaded.experiment.robot.total_mass()
    }

    /// The experiment's initial posture q0 (rad), shape (n,).
    #[getter]
    fn q0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.loaded.experiment.q0.to_vec())
    }

    /// The inertia matrix H(q) (kg m²), shape (n, n).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.report(py, q, None)?.mass_matrix)
    }

    /// The bias torques h(q, q-dot) of H q-ddot + h = u: Coriolis, centrifugal and gravity
    /// (N m), shape (n,).
    fn bias_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(
            py,
            self.report(py, q, Some(qdot))?.bias_torque,
        ))
    }

    /// The gravity torques g(q) = h(q, 0) (N m), shape (n,).
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(
            py,
            self.report(py, q, None)?.bias_torque,
        ))
    }

    /// The task Jacobian J(q) = ∂x/∂q (m/rad), shape (m, n).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.report(py, q, None)?.jacobian)
    }

    /// The tool's task coordinates x(q) (m), shape (m,).
    fn tool_position<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.loaded.experiment.robot.task().dim();
        let x = self.report(py, q, None)?.x;
        Ok(PyArray1::from_slice(py, &x.as_slice()[..m]))
    }

    /// The tool's task velocity J(q) q-dot (m/s), shape (m,).
    fn tool_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.loaded.experiment.robot.task().dim();
        let v = self.report(py, q, Some(qdot))?.xdot;
        Ok(PyArray1::from_slice(py, &v.as_slice()[..m]))
    }

    /// With contact: the constraint φ(q), the pen's height above the paper (m), and its
    /// gradient ∂φ/∂q (m/rad, shape (n,)); None without contact.
    fn constraint<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Option<(f64, Bound<'py, PyArray1<f64>>)>> {
        let report = self.report(py, q, None)?;
        Ok(report
            .contact
            .map(|(phi, grad)| (phi, PyArray1::from_vec(py, grad))))
    }

    fn __repr__(&self) -> String {
        let r = &self.loaded.experiment.robot;
        format!(
            "<taskilc.Robot {:?}: {} joints, task {}>",
            r.name,
            r.dof(),
            r.task().names().join(", ")
        )
    }
}
