//! The caps that keep an absurd experiment from allocating: trials, samples per trial, and the
//! memory the records of a run take, counted before anything is allocated.

use super::checks::positive;
use crate::error::ExperimentError;
use crate::experiment::Experiment;

/// Most trials an experiment may ask for.
pub const MAX_TRIALS: usize = 1_000_000;

/// Most grid samples one trial may have (5000 s at dt = 1 ms): a trial's record is allocated
/// whole, so this bounds its memory (about 0.3 KB per sample for a four-joint arm).
pub const MAX_SAMPLES: usize = 5_000_000;

/// The number of grid samples `horizon / dt + 1` if `dt` divides `horizon` into whole steps (to
/// a relative 1e-6) and at most [`MAX_SAMPLES`] of them, else the refusal of `simulation.dt_s`.
/// Counts without allocating, so an absurd grid is refused before any memory is taken.
pub fn grid_samples(horizon: f64, dt: f64) -> Result<usize, ExperimentError> {
    positive("simulation.dt_s", dt)?;
    let steps = horizon / dt;
    if !steps.is_finite() || steps > (MAX_SAMPLES - 1) as f64 * (1.0 + 1e-6) {
        return Err(ExperimentError::new(
            "simulation.dt_s",
            dt,
            format!(
                "gives {steps:.3e} steps over the horizon of {horizon} s (the motion and motion.hold_s), more than the limit of {MAX_SAMPLES} samples per trial"
            ),
        ));
    }
    match crate::math::grid::whole_steps(horizon, dt) {
        Some(steps) => Ok(steps + 1),
        None => Err(ExperimentError::new(
            "simulation.dt_s",
            dt,
            format!(
                "does not divide the horizon of {horizon} s (the motion and motion.hold_s) into whole steps"
            ),
        )),
    }
}

/// Most bytes [`Experiment::run`] may hold for the records it returns (8 GiB); beyond, stream
/// the trials through [`Experiment::learner`] instead.
pub const MAX_RECORDED_BYTES: usize = 8 << 30;

/// Refuses a [`Experiment::run`] whose records would not fit [`MAX_RECORDED_BYTES`].
pub(crate) fn recorded_bytes(e: &Experiment) -> Result<usize, ExperimentError> {
    let bytes =
        crate::record::TrialRecord::bytes(e.samples(), e.robot.dof()).saturating_mul(e.trials);
    if bytes > MAX_RECORDED_BYTES {
        return Err(ExperimentError::new(
            "learning.trials",
            e.trials,
            format!(
                "would keep {:.1} GB of trial records (at most {} GB): run fewer trials, or step them with Experiment::learner and keep what you need",
                bytes as f64 / 1e9,
                MAX_RECORDED_BYTES >> 30
            ),
        ));
    }
    Ok(bytes)
}
