//! What the digital controller measures of the true joint state: encoder quantisation, white
//! noise, a velocity estimated by finite differences, a delay.
//!
//! At each controller sample t_j the reading of joint i is
//!
//! ```text
//! q̃_i = Δ round((q_i + n_q) / Δ),     Δ = 2π / counts_per_rev,  n_q ~ N(0, σ_q²)
//! q̃̇_i = q̇_i + n_v,                    n_v ~ N(0, σ_v²)           (velocity = "exact")
//! q̃̇_i = (q̃_i(t_j) - q̃_i(t_{j-1})) / T_c, low-passed              (velocity = "difference")
//! ```
//!
//! (without an encoder the angle is not rounded; the first difference of a trial is zero, the
//! arm starting at rest). The optional low-pass of the difference is the first-order discrete
//! filter `y_j = y_{j-1} + α (x_j - y_{j-1})`, `α = 1 - exp(-2π f_c T_c)`. The feedback law
//! uses the reading of `delay` samples before; the learning update, which works between trials
//! on the logged readings, uses each reading at its own instant.

use crate::math::random::Rng;
use crate::model::JointVector;

/// How the controller obtains the joint speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VelocityEstimate {
    /// The true speed plus its noise (a tachometer).
    Exact,
    /// The finite difference of successive angle readings, optionally low-passed at
    /// `cutoff_hz`.
    Difference {
        /// Cutoff of the first-order low-pass (Hz); `None`: the raw difference.
        cutoff_hz: Option<f64>,
    },
}

/// The sensor model of the digital controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensing {
    /// Standard deviation of the angle noise (rad).
    pub q_noise_rad: f64,
    /// Standard deviation of the speed noise (rad/s); with [`VelocityEstimate::Exact`] only.
    pub qdot_noise_radps: f64,
    /// Encoder counts per revolution; `None`: no quantisation.
    pub counts_per_rev: Option<u64>,
    /// How q-dot is obtained.
    pub velocity: VelocityEstimate,
    /// Controller samples between a reading and its use by the feedback law.
    pub delay_samples: usize,
}

impl Default for Sensing {
    fn default() -> Self {
        Self {
            q_noise_rad: 0.0,
            qdot_noise_radps: 0.0,
            counts_per_rev: None,
            velocity: VelocityEstimate::Exact,
            delay_samples: 0,
        }
    }
}

/// Longest delay accepted (controller samples).
pub const MAX_DELAY: usize = 16;

impl Sensing {
    /// The quantisation step Δ = 2π / counts (rad), or 0 without an encoder.
    pub fn resolution_rad(&self) -> f64 {
        self.counts_per_rev
            .map_or(0.0, |c| std::f64::consts::TAU / c as f64)
    }
}

/// The sensors' state through one trial: the last reading (for the difference), the filter,
/// the delay line. Preallocated; reading does not allocate.
#[derive(Clone, Debug)]
pub struct Sensor {
    model: Sensing,
    period: f64,
    alpha: f64,
    last_q: JointVector,
    filtered: JointVector,
    line_q: Vec<JointVector>,
    line_qdot: Vec<JointVector>,
    /// Readings taken so far this trial.
    count: usize,
}

impl Sensor {
    /// Sensors of `model` read every `period` seconds, for `dof` joints.
    pub fn new(model: Sensing, period: f64, dof: usize) -> Self {
        let alpha = match model.velocity {
            VelocityEstimate::Difference { cutoff_hz: Some(f) } => {
                1.0 - (-std::f64::consts::TAU * f * period).exp()
            }
            _ => 1.0,
        };
        let z = JointVector::zeros(dof);
        let slots = model.delay_samples.min(MAX_DELAY) + 1;
        Self {
            model,
            period,
            alpha,
            last_q: z,
            filtered: z,
            line_q: vec![z; slots],
            line_qdot: vec![z; slots],
            count: 0,
        }
    }

    /// The sensor model.
    pub fn model(&self) -> &Sensing {
        &self.model
    }

    /// Starts a trial: forgets the last reading, the filter and the delay line.
    pub fn reset(&mut self) {
        self.count = 0;
    }

    /// Takes the reading of the true state (q, q-dot) at the next sample into `(q_out,
    /// qdot_out)`, drawing the angle noise from `rng` and the speed noise from `rng_speed`, and
    /// enters it into the delay line.
    pub fn read(
        &mut self,
        q: &[f64],
        qdot: &[f64],
        (rng, rng_speed): (&mut Rng, &mut Rng),
        q_out: &mut JointVector,
        qdot_out: &mut JointVector,
    ) {
        let m = &self.model;
        let res = m.resolution_rad();
        for i in 0..q.len() {
            let mut a = q[i];
            if m.q_noise_rad > 0.0 {
                a += m.q_noise_rad * rng.normal();
            }
            if res > 0.0 {
                a = res * (a / res).round();
            }
            q_out[i] = a;
        }
        match m.velocity {
            VelocityEstimate::Exact => {
                for i in 0..q.len() {
                    let mut w = qdot[i];
                    if m.qdot_noise_radps > 0.0 {
                        w += m.qdot_noise_radps * rng_speed.normal();
                    }
                    qdot_out[i] = w;
                }
            }
            VelocityEstimate::Difference { .. } => {
                for i in 0..q.len() {
                    let raw = if self.count == 0 {
                        0.0
                    } else {
                        (q_out[i] - self.last_q[i]) / self.period
                    };
                    let y = if self.count == 0 {
                        raw
                    } else {
                        self.filtered[i] + self.alpha * (raw - self.filtered[i])
                    };
                    self.filtered[i] = y;
                    qdot_out[i] = y;
                }
            }
        }
        self.last_q.copy_from_slice(q_out);
        // the delay line: slot count % slots holds this reading; at the trial's start every
        // slot holds the first reading (the arm at rest before the trial)
        let slots = self.line_q.len();
        if self.count == 0 {
            for s in 0..slots {
                self.line_q[s].copy_from_slice(q_out);
                self.line_qdot[s].copy_from_slice(qdot_out);
            }
        } else {
            self.line_q[self.count % slots].copy_from_slice(q_out);
            self.line_qdot[self.count % slots].copy_from_slice(qdot_out);
        }
        self.count += 1;
    }

    /// The reading the feedback law uses now: the one `delay` samples before the last.
    pub fn delayed(&self) -> (&JointVector, &JointVector) {
        let slots = self.line_q.len();
        // reading number count - 1 - delay, or the first while fewer have been taken (slot 0
        // keeps it until reading `slots` overwrites it)
        let back = (self.count.max(1) - 1).saturating_sub(slots - 1) % slots;
        (&self.line_q[back], &self.line_qdot[back])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::random::Stream;

    #[test]
    fn quantisation_error_is_at_most_half_a_count() {
        let s = Sensing {
            counts_per_rev: Some(4096),
            ..Default::default()
        };
        let res = s.resolution_rad();
        let mut sensor = Sensor::new(s, 1e-3, 1);
        let mut rng = Rng::new(1, Stream::Sensing, 1);
        let mut rng2 = Rng::new(1, Stream::SpeedSensing, 1);
        let (mut q, mut w) = (JointVector::zeros(1), JointVector::zeros(1));
        let mut worst: f64 = 0.0;
        for k in 0..10_000 {
            let a = -3.0 + 6.0 * k as f64 / 10_000.0 + 1e-5;
            sensor.read(&[a], &[0.0], (&mut rng, &mut rng2), &mut q, &mut w);
            worst = worst.max((q[0] - a).abs());
            // on the grid of counts
            assert!(((q[0] / res) - (q[0] / res).round()).abs() < 1e-9);
        }
        assert!(
            worst <= 0.5 * res * (1.0 + 1e-12),
            "{worst} against {}",
            0.5 * res
        );
        assert!(
            worst > 0.45 * res,
            "a dense sweep comes close to half a count: {worst}"
        );
    }

    #[test]
    fn noise_has_the_asked_mean_and_variance() {
        let s = Sensing {
            q_noise_rad: 2e-3,
            qdot_noise_radps: 0.05,
            ..Default::default()
        };
        let mut sensor = Sensor::new(s, 1e-3, 2);
        let mut rng = Rng::new(3, Stream::Sensing, 1);
        let mut rng2 = Rng::new(3, Stream::SpeedSensing, 1);
        let (mut q, mut w) = (JointVector::zeros(2), JointVector::zeros(2));
        let n = 100_000;
        let (mut sq, mut sqq, mut sw, mut sww) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            sensor.read(
                &[0.5, -1.0],
                &[0.2, 0.0],
                (&mut rng, &mut rng2),
                &mut q,
                &mut w,
            );
            let (eq, ew) = (q[0] - 0.5, w[0] - 0.2);
            sq += eq;
            sqq += eq * eq;
            sw += ew;
            sww += ew * ew;
        }
        let nf = n as f64;
        // 5 standard errors: sigma / sqrt(n) for the mean, sigma² sqrt(2 / n) for the variance
        assert!((sq / nf).abs() < 5.0 * 2e-3 / nf.sqrt());
        assert!((sqq / nf - 4e-6).abs() < 5.0 * 4e-6 * (2.0 / nf).sqrt());
        assert!((sw / nf).abs() < 5.0 * 0.05 / nf.sqrt());
        assert!((sww / nf - 2.5e-3).abs() < 5.0 * 2.5e-3 * (2.0 / nf).sqrt());
    }

    #[test]
    fn differences_estimate_a_ramp_and_the_delay_line_lags() {
        let s = Sensing {
            velocity: VelocityEstimate::Difference { cutoff_hz: None },
            delay_samples: 2,
            ..Default::default()
        };
        let period = 1e-3;
        let mut sensor = Sensor::new(s, period, 1);
        let mut rng = Rng::new(3, Stream::Sensing, 1);
        let mut rng2 = Rng::new(3, Stream::SpeedSensing, 1);
        let (mut q, mut w) = (JointVector::zeros(1), JointVector::zeros(1));
        for k in 0..6_usize {
            let a = 0.3 * k as f64 * period;
            sensor.read(&[a], &[0.3], (&mut rng, &mut rng2), &mut q, &mut w);
            let expected = if k == 0 { 0.0 } else { 0.3 };
            assert!((w[0] - expected).abs() < 1e-12, "sample {k}: {}", w[0]);
            let (dq, _) = sensor.delayed();
            let lagged = 0.3 * k.saturating_sub(2) as f64 * period;
            assert!(
                (dq[0] - lagged).abs() < 1e-15,
                "sample {k}: {} against {lagged}",
                dq[0]
            );
        }
        // the low-pass: a step in speed approaches its level by 1 - (1 - α)^j
        let f = 20.0;
        let s = Sensing {
            velocity: VelocityEstimate::Difference { cutoff_hz: Some(f) },
            ..Default::default()
        };
        let mut sensor = Sensor::new(s, period, 1);
        let alpha = 1.0 - (-std::f64::consts::TAU * f * period).exp();
        for j in 0..50 {
            sensor.read(
                &[j as f64 * period],
                &[1.0],
                (&mut rng, &mut rng2),
                &mut q,
                &mut w,
            );
            let expected = if j == 0 {
                0.0
            } else {
                1.0 - (1.0 - alpha).powi(j)
            };
            assert!((w[0] - expected).abs() < 1e-9, "sample {j}");
        }
    }

    #[test]
    fn speed_noise_leaves_the_angle_noise_as_it_was() {
        let read = |speed_noise: f64| {
            let s = Sensing {
                q_noise_rad: 1e-3,
                qdot_noise_radps: speed_noise,
                ..Default::default()
            };
            let mut sensor = Sensor::new(s, 1e-3, 2);
            let mut rng = Rng::new(5, Stream::Sensing, 1);
            let mut rng2 = Rng::new(5, Stream::SpeedSensing, 1);
            let (mut q, mut w) = (JointVector::zeros(2), JointVector::zeros(2));
            (0..50)
                .map(|_| {
                    sensor.read(
                        &[0.1, 0.2],
                        &[0.0, 0.0],
                        (&mut rng, &mut rng2),
                        &mut q,
                        &mut w,
                    );
                    q[1]
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(read(0.0), read(0.05));
    }
}
