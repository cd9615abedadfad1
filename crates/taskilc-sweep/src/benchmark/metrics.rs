//! The benchmark's metrics of one cell (a task in a world learned by a law), from its trials'
//! metrics, and the ranking of the laws: each defined once, here.
//!
//! With e_n the true RMS endpoint error of trial n (m, against the desired path, whatever the
//! sensors read), N the trials run:
//!
//! ```text
//! rms_at_10, rms_at_30    e_10, e_30                      (none if fewer trials ran)
//! final_rms               e_N
//! trials_to_tenfold       the least n with e_n ≤ e_1 / 10 (none if never)
//! rises                   #{n ≥ 2 : e_n > e_{n-1}}        (monotonicity violations)
//! peak_transient          max_n e_n / e_1                 (1 when no trial is worse than the first)
//! self_motion             the largest joint speed over the hold after T, last trial (rad/s)
//! max_torque              the largest |u_i| over every trial (N m)
//! force_rms               the contact force's RMS error, last trial (N; contact tasks)
//! lift_offs               unplanned lift-offs over every trial (contact tasks; a pen held on
//!                         the paper counts each trial in which it left it)
//! measured_rms            the error the noisy sensors saw, last trial (m; imperfect worlds)
//! ```

use crate::run::{METRICS, row};
use taskilc::TrialMetrics;

/// The metrics of one cell; see the [module documentation](self).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellMetrics {
    /// Trials run (fewer than asked when one failed).
    pub trials_run: usize,
    /// e_1 (m).
    pub first_rms_m: Option<f64>,
    /// e_10 (m).
    pub rms_at_10_m: Option<f64>,
    /// e_30 (m).
    pub rms_at_30_m: Option<f64>,
    /// e_N (m).
    pub final_rms_m: Option<f64>,
    /// The least n with e_n ≤ e_1 / 10.
    pub trials_to_tenfold: Option<usize>,
    /// Trials whose error rose over the trial before.
    pub rises: usize,
    /// max_n e_n / e_1.
    pub peak_transient: Option<f64>,
    /// The last trial's largest joint speed over the hold after T (rad/s).
    pub self_motion_radps: Option<f64>,
    /// The largest |u_i| over every trial (N m).
    pub max_torque_nm: Option<f64>,
    /// The last trial's RMS contact-force error (N), for contact tasks.
    pub force_rms_n: Option<f64>,
    /// Unplanned lift-offs over every trial, for contact tasks: a lifting pen's counted
    /// lift-offs, or for a pen held on the paper each trial in which it left the paper.
    pub lift_offs: Option<usize>,
    /// The last trial's RMS error as the sensors measured it (m), for imperfect worlds.
    pub measured_rms_m: Option<f64>,
}

impl CellMetrics {
    /// The metrics of a cell whose trials, in order from trial 1, had `trials`.
    pub fn of(trials: &[TrialMetrics]) -> Self {
        let rows: Vec<_> = trials.iter().map(row).collect();
        Self::from_rows(&rows)
    }

    /// The metrics of a cell from its trials' rows of the sweep's [`METRICS`] (a sweep's
    /// [`CaseResult::trials`](crate::CaseResult::trials)).
    pub fn from_rows(rows: &[[f64; METRICS.len()]]) -> Self {
        let col = |name: &str| {
            METRICS
                .iter()
                .position(|m| *m == name)
                .expect("a metric of the sweep")
        };
        let applies = |x: f64| (!x.is_nan()).then_some(x);
        let last = |name: &str| rows.last().and_then(|r| applies(r[col(name)]));
        let e: Vec<f64> = rows.iter().map(|r| r[col("rms_error_m")]).collect();
        let first = e.first().copied();
        let at = |n: usize| e.get(n - 1).copied();
        let lifts = col("lift_offs");
        let contact = rows.iter().any(|r| !r[lifts].is_nan());
        Self {
            trials_run: e.len(),
            first_rms_m: first,
            rms_at_10_m: at(10),
            rms_at_30_m: at(30),
            final_rms_m: e.last().copied(),
            trials_to_tenfold: first
                .and_then(|e1| e.iter().position(|&x| x <= e1 / 10.0))
                .map(|i| i + 1),
            // a NaN error (never expected of a trial that finished) counts as a rise and as
            // the peak, not as nothing
            rises: e
                .windows(2)
                .filter(|w| w[1] > w[0] || w[1].is_nan())
                .count(),
            peak_transient: first.map(|e1| e.iter().fold(0.0_f64, |a, &x| nan_max(a, x)) / e1),
            self_motion_radps: rows.last().map(|r| r[col("max_joint_speed_after_T_radps")]),
            max_torque_nm: rows.iter().map(|r| r[col("max_torque_nm")]).reduce(nan_max),
            force_rms_n: last("rms_force_error_n"),
            lift_offs: contact.then(|| {
                rows.iter()
                    .map(|r| applies(r[lifts]).map_or(0, |x| x as usize))
                    .sum()
            }),
            measured_rms_m: last("measured_rms_error_m"),
        }
    }

    /// The key a cell's law is ranked by among the laws of its task and world, lower first:
    /// trials to a tenfold reduction (never: after every count), then the error after 30
    /// trials (or the last trial's, for a cell that ran fewer), a cell that failed last.
    pub fn rank_key(&self, failed: bool) -> (bool, usize, f64) {
        let rms = self
            .rms_at_30_m
            .or(self.final_rms_m)
            .unwrap_or(f64::INFINITY);
        (
            failed,
            self.trials_to_tenfold.unwrap_or(usize::MAX),
            if rms.is_nan() { f64::INFINITY } else { rms },
        )
    }
}

/// The larger of `a` and `x`, NaN if either is.
fn nan_max(a: f64, x: f64) -> f64 {
    if a.is_nan() || x.is_nan() {
        f64::NAN
    } else {
        a.max(x)
    }
}

/// The places (1 the best) of the entries of one task and world, by [`CellMetrics::rank_key`];
/// equal keys share the better place.
pub fn places(keys: &[(bool, usize, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&a, &b| {
        let (ka, kb) = (keys[a], keys[b]);
        (ka.0, ka.1).cmp(&(kb.0, kb.1)).then(ka.2.total_cmp(&kb.2))
    });
    let mut place = vec![0; keys.len()];
    for (rank, &i) in order.iter().enumerate() {
        place[i] = match rank {
            0 => 1,
            _ if keys[order[rank - 1]] == keys[i] => place[order[rank - 1]],
            _ => rank + 1,
        };
    }
    place
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(n: usize, e: f64) -> TrialMetrics {
        TrialMetrics {
            trial: n,
            rms_error_m: e,
            max_joint_speed_after_t_radps: 0.01 * n as f64,
            max_torque_nm: [1.0, 3.0, 2.0, 2.5][(n - 1) % 4],
            ..Default::default()
        }
    }

    /// A made-up run, every metric by hand: errors 0.1, 0.05, 0.06, 0.009, 0.012, 0.008.
    #[test]
    fn every_metric_is_its_hand_computation() {
        let e = [0.1, 0.05, 0.06, 0.009, 0.012, 0.008];
        let trials: Vec<TrialMetrics> = e
            .iter()
            .enumerate()
            .map(|(i, &x)| trial(i + 1, x))
            .collect();
        let m = CellMetrics::of(&trials);
        assert_eq!(m.trials_run, 6);
        assert_eq!(m.first_rms_m, Some(0.1));
        assert_eq!(m.rms_at_10_m, None);
        assert_eq!(m.final_rms_m, Some(0.008));
        // 0.009 ≤ 0.1 / 10 = 0.01 at trial 4
        assert_eq!(m.trials_to_tenfold, Some(4));
        // 0.05 → 0.06 and 0.009 → 0.012 rose
        assert_eq!(m.rises, 2);
        // no trial above the first
        assert_eq!(m.peak_transient, Some(1.0));
        assert_eq!(m.self_motion_radps, Some(0.06));
        assert_eq!(m.max_torque_nm, Some(3.0));
        assert_eq!(m.force_rms_n, None);
        assert_eq!(m.lift_offs, None);
        assert_eq!(m.measured_rms_m, None);
    }

    #[test]
    fn a_transient_a_run_that_never_falls_tenfold_and_ten_trials() {
        let e = [
            0.02, 0.05, 0.03, 0.025, 0.021, 0.02, 0.019, 0.018, 0.017, 0.016,
        ];
        let trials: Vec<TrialMetrics> = e
            .iter()
            .enumerate()
            .map(|(i, &x)| trial(i + 1, x))
            .collect();
        let m = CellMetrics::of(&trials);
        assert_eq!(m.trials_to_tenfold, None);
        assert_eq!(m.rises, 1);
        assert!((m.peak_transient.unwrap() - 2.5).abs() < 1e-15);
        assert_eq!(m.rms_at_10_m, Some(0.016));
        assert_eq!(m.rank_key(false), (false, usize::MAX, 0.016));
        assert_eq!(CellMetrics::of(&[]).trials_run, 0);
    }

    #[test]
    fn places_rank_by_trials_to_tenfold_then_error_a_failure_last() {
        let keys = [
            (false, 5, 1e-4),
            (false, 3, 1e-3),
            (true, 1, 1e-9),
            (false, 5, 1e-5),
            (false, usize::MAX, 1e-6),
            (false, 3, 1e-3),
        ];
        assert_eq!(places(&keys), vec![4, 1, 6, 3, 5, 1]);
    }

    /// Contact: the last trial's force error; lift-offs counted over every trial (a held pen's
    /// trial that left the paper counts one, a lifting pen's counted lift-offs as they are);
    /// the measured error of the last trial.
    #[test]
    fn contact_and_measured_metrics_by_hand() {
        use taskilc::record::{ContactMetrics, MeasuredMetrics, PenMetrics};
        let contact = |force: f64, lift: Option<f64>| ContactMetrics {
            rms_force_error_n: force,
            max_constraint_violation_m: 0.0,
            min_joint_height_m: 0.1,
            min_lambda_n: 0.5,
            min_lambda_t_s: 0.0,
            first_lift_off_t_s: lift,
        };
        let held: Vec<TrialMetrics> = [(0.3, Some(0.2)), (0.2, None), (0.1, Some(1.5))]
            .iter()
            .enumerate()
            .map(|(i, &(f, lift))| TrialMetrics {
                contact: Some(contact(f, lift)),
                measured: Some(MeasuredMetrics {
                    rms_error_m: 0.01 / (i + 1) as f64,
                    final_error_m: 0.0,
                }),
                ..trial(i + 1, 0.01)
            })
            .collect();
        let m = CellMetrics::of(&held);
        assert_eq!(m.force_rms_n, Some(0.1));
        assert_eq!(m.lift_offs, Some(2));
        assert_eq!(m.measured_rms_m, Some(0.01 / 3.0));
        let lifting: Vec<TrialMetrics> = [3, 0, 1]
            .iter()
            .enumerate()
            .map(|(i, &n)| TrialMetrics {
                pen: Some(PenMetrics {
                    unplanned_lift_offs: n,
                    ..Default::default()
                }),
                ..trial(i + 1, 0.01)
            })
            .collect();
        assert_eq!(CellMetrics::of(&lifting).lift_offs, Some(4));
    }
}
