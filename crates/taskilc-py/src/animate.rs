//! `taskilc.animate`: a run folder's animated player (and GIF), as `taskilc animate` makes it.

use crate::errors::ExperimentError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// Rebuilds the animated player `animation.html` of a run folder (one written by `taskilc run`
/// or `Result.write`) and, with `gif`, writes an animated GIF of the trials `trials` names
/// ("first,last", "1,3,10": as `records=`; default the first and last recorded). Returns the player's path. Refusals (not a run
/// folder, no records kept, a trial not recorded) raise ExperimentError, worded as the report
/// crate words them; nothing is written then.
#[pyfunction]
#[pyo3(signature = (folder, gif = None, trials = None))]
pub fn animate(
    py: Python<'_>,
    folder: PathBuf,
    gif: Option<PathBuf>,
    trials: Option<&str>,
) -> PyResult<PathBuf> {
    let done = py
        .detach(|| taskilc_report::animate::animate(&folder, gif.as_deref(), trials))
        .map_err(|e| ExperimentError::new_err(e.to_string()))?;
    Ok(done.player)
}
