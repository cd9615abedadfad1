//! What the trials of a run say about learning as a whole ([`Verdict`]).

use crate::record::metrics::TrialMetrics;

/// What the trials of a run say about learning as a whole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// The RMS error fell from the first trial to the last and is not growing at the end.
    pub converged: bool,
    /// The trial of least RMS error.
    pub best_trial: usize,
    /// Its RMS error (m).
    pub best_rms_error_m: f64,
    /// Last trial's RMS error over the least: 1 when the last trial is the best.
    pub growth: f64,
    /// How many trials at the end each had a larger RMS error than the one before.
    pub growing_trials: usize,
}

impl Verdict {
    /// The verdict on trials' metrics, in order; `None` for fewer than two trials.
    pub fn of(metrics: &[TrialMetrics]) -> Option<Self> {
        let (first, last) = (metrics.first()?, metrics.last()?);
        if metrics.len() < 2 {
            return None;
        }
        let best = metrics.iter().fold(
            first,
            |b, m| if m.rms_error_m < b.rms_error_m { m } else { b },
        );
        let growing_trials = metrics
            .windows(2)
            .rev()
            .take_while(|w| w[1].rms_error_m > w[0].rms_error_m)
            .count();
        let growth = last.rms_error_m / best.rms_error_m;
        Some(Self {
            converged: last.rms_error_m < first.rms_error_m && growing_trials < 2 && growth < 2.0,
            best_trial: best.trial,
            best_rms_error_m: best.rms_error_m,
            growth,
            growing_trials,
        })
    }

    /// One line for people: `learning converged: ...` or `learning did not converge: ...`.
    pub fn describe(&self, metrics: &[TrialMetrics]) -> String {
        let (first, last) = (&metrics[0], &metrics[metrics.len() - 1]);
        if self.converged {
            format!(
                "learning converged: RMS error {:.3e} m at trial 1, {:.3e} m at trial {} ({:.1} times lower)",
                first.rms_error_m,
                last.rms_error_m,
                last.trial,
                first.rms_error_m / last.rms_error_m
            )
        } else {
            format!(
                "learning did not converge: RMS error {:.3e} m at trial 1, least {:.3e} m at trial {}, {:.3e} m at trial {} ({:.2} times the least{})",
                first.rms_error_m,
                self.best_rms_error_m,
                self.best_trial,
                last.rms_error_m,
                last.trial,
                self.growth,
                if self.growing_trials > 0 {
                    format!(", growing over the last {} trials", self.growing_trials)
                } else {
                    String::new()
                }
            )
        }
    }
}
