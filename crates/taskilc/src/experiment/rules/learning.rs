//! The rules of the learning options: the Q-filter, forgetting and the learning window.

use super::checks::{below_nyquist, positive};
use crate::error::ExperimentError;
use crate::experiment::Experiment;

/// Most samples of padded signal the Q-filter may need (32 MB of scratch).
pub const MAX_Q_FILTER_SAMPLES: usize = 4_000_000;

/// `learning.q_filter`, `learning.forgetting`, and the same for the force learning.
pub(super) fn learning_options(e: &Experiment) -> Result<(), ExperimentError> {
    let o = &e.learning_options;
    let f = o.forgetting;
    if !(0.0..1.0).contains(&f) {
        return Err(ExperimentError::new(
            "learning.forgetting",
            f,
            "must be at least 0 and below 1",
        ));
    }
    if let Some(q) = &o.q_filter {
        if !(1..=crate::learning::filter::MAX_ORDER).contains(&q.order) {
            return Err(ExperimentError::new(
                "learning.q_filter.order",
                q.order,
                format!("must be 1 to {}", crate::learning::filter::MAX_ORDER),
            ));
        }
        positive("learning.q_filter.cutoff_hz", q.cutoff_hz)?;
        let period = e.realities.controller_period(e.dt).unwrap_or(1);
        below_nyquist(
            "learning.q_filter.cutoff_hz",
            q.cutoff_hz,
            0.5 / (period as f64 * e.dt),
        )?;
        // the mirrored padding must let the slowest pole settle: bounded memory
        let rate = 1.0 / (period as f64 * e.dt);
        if let Ok(f) = crate::learning::filter::ZeroPhase::butterworth(q.order, q.cutoff_hz, rate) {
            let points = (e.samples().max(1) - 1) / period + 1;
            let need = f.scratch_len(points);
            if need > MAX_Q_FILTER_SAMPLES {
                return Err(ExperimentError::new(
                    "learning.q_filter.cutoff_hz",
                    q.cutoff_hz,
                    format!(
                        "makes the order-{} filter settle so slowly that it needs {need} samples of padded signal (at most {MAX_Q_FILTER_SAMPLES}): choose a cutoff farther from 0 Hz and from Nyquist, or a lower order",
                        q.order
                    ),
                ));
            }
        }
    }
    Ok(())
}
