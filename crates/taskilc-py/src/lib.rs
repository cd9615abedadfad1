//! # taskilc-py
//!
//! The Python module `taskilc`: the experiment files, runs, learners, robot models and sweeps
//! of the Rust crates, numpy in and out, the same checks and messages as the command line.
//! Built with maturin (`pip install ./crates/taskilc-py`); the Python package around it is in
//! `python/taskilc/`, its tests in `tests/`.

use pyo3::prelude::*;

mod animate;
mod arrays;
mod benchmark;
mod certify;
mod controller;
mod convert;
mod display;
mod errors;
mod experiment;
mod law;
mod learner;
mod result;
mod robot;
mod sweep;

/// The compiled part of the `taskilc` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<experiment::Experiment>()?;
    m.add_class::<result::RunResult>()?;
    m.add_class::<result::Trial>()?;
    m.add_class::<learner::Learner>()?;
    m.add_class::<law::LawContext>()?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::Learned>()?;
    m.add("ControlError", py.get_type::<errors::ControlError>())?;
    m.add("ExperimentError", py.get_type::<errors::ExperimentError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add_function(wrap_pyfunction!(animate::animate, m)?)?;
    m.add_function(wrap_pyfunction!(benchmark::benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::presets, m)?)?;
    sweep::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "__all__",
        [
            "ControlError",
            "Controller",
            "Experiment",
            "ExperimentError",
            "LawContext",
            "Learned",
            "Learner",
            "Result",
            "Robot",
            "SimulationError",
            "Trial",
            "__version__",
            "animate",
            "benchmark",
            "presets",
            "sweep",
        ],
    )?;
    Ok(())
}
