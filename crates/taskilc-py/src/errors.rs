//! The module's exceptions: `ExperimentError` (a `ValueError`) for an experiment, override,
//! argument or array refused, with the fields of the command line's one-line message as
//! attributes; `SimulationError` (a `RuntimeError`) for a trial that failed numerically.

use pyo3::create_exception;
use pyo3::prelude::*;

create_exception!(
    taskilc,
    ExperimentError,
    pyo3::exceptions::PyValueError,
    "An experiment, override, argument or array refused: the message is the command line's one line (file: field path = value: reason); the attributes `file`, `path`, `value`, `reason` and `line` hold its parts."
);
create_exception!(
    taskilc,
    SimulationError,
    pyo3::exceptions::PyRuntimeError,
    "A trial that failed numerically (a state that blew up): the message is the command line's, with the trial, the time and what to try; `trial` and `time` are attributes, and from Experiment.run `result` is the Result of the trials before it (None if none)."
);

create_exception!(
    taskilc,
    ControlError,
    pyo3::exceptions::PyRuntimeError,
    "A controller tick refused (a reading that is not finite or of the wrong length, a negative time, or a tripped stop): the message and `code` are the C ABI's; a driver applies zero torque."
);

/// A refused tick.
pub fn control(py: Python<'_>, e: &taskilc::online::controller::ControlError) -> PyErr {
    let err = ControlError::new_err(e.to_string());
    let _ = err.value(py).setattr("code", e.code());
    err
}

/// A refusal from the experiment crate, as the command line words it (overrides named as its
/// `--set`, which `Experiment.with_params` stands for), so that the two messages are one.
pub fn input(py: Python<'_>, e: &taskilc_experiment::InputError) -> PyErr {
    let err = ExperimentError::new_err(e.line_naming_overrides("--set"));
    let v = err.value(py);
    // setting attributes on a fresh exception instance does not fail
    let _ = v.setattr("file", &e.file);
    let _ = v.setattr("path", &e.path);
    let _ = v.setattr("value", &e.value);
    let _ = v.setattr("reason", &e.reason);
    let _ = v.setattr("line", e.line);
    err
}

/// A refusal of the argument `path` = `value` of a call from `source`, for `reason`.
pub fn refusal(py: Python<'_>, source: &str, path: &str, value: &str, reason: &str) -> PyErr {
    input(
        py,
        &taskilc_experiment::InputError::new(source, path, value, reason),
    )
}

/// A refusal of an argument of a call (`records`, `q`, a feedforward), named by its path.
pub fn argument(py: Python<'_>, source: &str, e: impl Into<taskilc::ExperimentError>) -> PyErr {
    input(py, &taskilc_experiment::InputError::from_core(source, e))
}

/// A run that stopped: a refused experiment, or a trial that failed numerically.
pub fn run(py: Python<'_>, loaded: &taskilc_experiment::Loaded, e: &taskilc::RunError) -> PyErr {
    match e {
        taskilc::RunError::Experiment(core) => argument(py, &loaded.source, core.clone()),
        taskilc::RunError::Simulation(sim) => {
            let err = SimulationError::new_err(loaded.run_error_message(e));
            let v = err.value(py);
            let _ = v.setattr("trial", sim.trial());
            let _ = v.setattr("time", sim.time());
            // Experiment.run sets the trials before the stop
            let _ = v.setattr("result", py.None());
            err
        }
    }
}

/// Warns that the Python name `old` (e.g. `Trial.lam`) is deprecated in favour of `new`, the
/// name of the trial CSV's column (or the experiment file's key, the feedforward file's column)
/// for the same quantity: a DeprecationWarning through
/// `warnings.warn`, so the usual filters apply (under `-W error` it raises). Called from a
/// method of the compiled module, whose call pushes no Python frame, stacklevel 1 is the
/// caller's line (what stacklevel=2 is in a property written in Python).
pub fn deprecated(py: Python<'_>, old: &str, new: &str) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyDeprecationWarning>();
    let message = format!(
        "{old} is deprecated: use {new}, the name the CSVs and the experiment files use \
         ({old} will be removed in the next release)"
    );
    py.import("warnings")?
        .call_method1("warn", (message, category, 1))?;
    Ok(())
}
