//! Recorder: the sampled signals of one trial and the figures of merit computed from them.

use nalgebra::Vector2;

/// Length of the final window of the hold over which self-motion is measured (s).
pub const SELF_MOTION_WINDOW_S: f64 = 0.5;

/// Every signal of one trial on its time grid `t_k = k dt`, k = 0..N-1 (SI units).
///
/// Preallocated by [`TrialRecord::new`]; the simulator writes by index and never grows it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRecord {
    /// Trial number, from 1.
    pub trial: usize,
    /// Number of joints.
    pub dof: usize,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Endpoint position x (m).
    pub x: Vec<Vector2<f64>>,
    /// Desired position x_d (m).
    pub x_d: Vec<Vector2<f64>>,
    /// Endpoint velocity x-dot (m/s).
    pub xdot: Vec<Vector2<f64>>,
    /// Desired velocity x_d-dot (m/s).
    pub xdot_d: Vec<Vector2<f64>>,
    /// Joint angles, sample-major (`q[k * dof + i]`, rad).
    pub q: Vec<f64>,
    /// Joint velocities, sample-major (rad/s).
    pub qdot: Vec<f64>,
    /// Feedforward v_n used in this trial (N).
    pub v: Vec<Vector2<f64>>,
    /// Joint torques u of eq. 2, sample-major (N m).
    pub u: Vec<f64>,
    /// Position error Δx = x - x_d (m).
    pub dx: Vec<Vector2<f64>>,
    /// Velocity error Δx-dot (m/s).
    pub dx_dot: Vec<Vector2<f64>>,
    /// Desired contact force λ_d (N), for constrained experiments.
    pub lambda_d: Option<f64>,
    /// Contact force λ (N), zero without contact.
    pub lambda: Vec<f64>,
    /// Learned force correction σ_n used in this trial (N, eq. 27).
    pub sigma: Vec<f64>,
    /// Constraint value φ (m): the pen's height above the paper.
    pub phi: Vec<f64>,
    /// Lowest height above the paper of joints 2..n (m); infinite without contact.
    pub min_joint_height: Vec<f64>,
}

impl TrialRecord {
    /// A record for `samples` grid points and `dof` joints, zero-filled: [`bytes`](Self::bytes)
    /// of memory, unchecked (an experiment's grid is capped by its validation).
    pub fn new(samples: usize, dof: usize) -> Self {
        let z2 = vec![Vector2::zeros(); samples];
        Self {
            trial: 0,
            dof,
            t: vec![0.0; samples],
            x: z2.clone(),
            x_d: z2.clone(),
            xdot: z2.clone(),
            xdot_d: z2.clone(),
            q: vec![0.0; samples * dof],
            qdot: vec![0.0; samples * dof],
            v: z2.clone(),
            u: vec![0.0; samples * dof],
            dx: z2.clone(),
            dx_dot: z2,
            lambda_d: None,
            lambda: vec![0.0; samples],
            sigma: vec![0.0; samples],
            phi: vec![0.0; samples],
            min_joint_height: vec![f64::INFINITY; samples],
        }
    }

    /// Heap bytes of a record of `samples` grid points and `dof` joints.
    pub fn bytes(samples: usize, dof: usize) -> usize {
        // t, x, x_d, xdot, xdot_d, v, dx, dx_dot, lambda, sigma, phi, min_joint_height; q, qdot, u
        let per_sample = 8 * (1 + 7 * 2 + 4) + 8 * 3 * dof;
        samples.saturating_mul(per_sample)
    }

    /// Number of samples N.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Joint angles at sample k.
    pub fn q_at(&self, k: usize) -> &[f64] {
        &self.q[k * self.dof..(k + 1) * self.dof]
    }

    /// Joint velocities at sample k.
    pub fn qdot_at(&self, k: usize) -> &[f64] {
        &self.qdot[k * self.dof..(k + 1) * self.dof]
    }

    /// Torques at sample k.
    pub fn u_at(&self, k: usize) -> &[f64] {
        &self.u[k * self.dof..(k + 1) * self.dof]
    }

    /// Figures of merit of this trial; `motion_end` is T (s), the start of the hold.
    pub fn metrics(&self, motion_end: f64) -> TrialMetrics {
        let n = self.len().max(1) as f64;
        let (mut ss, mut mx, mut ssv) = (0.0, 0.0_f64, 0.0);
        for (e, ev) in self.dx.iter().zip(&self.dx_dot) {
            let en = e.norm();
            ss += en * en;
            mx = mx.max(en);
            ssv += ev.norm_squared();
        }
        let t_end = self.t.last().copied().unwrap_or(0.0);
        let window_start = (t_end - SELF_MOTION_WINDOW_S).max(motion_end);
        let mut max_speed = 0.0_f64;
        for k in 0..self.len() {
            if self.t[k] >= window_start - 1e-12 {
                for w in self.qdot_at(k) {
                    max_speed = max_speed.max(w.abs());
                }
            }
        }
        let contact =
            self.lambda_d.map(|lambda_d| {
                let sf: f64 = self.lambda.iter().map(|l| (l - lambda_d).powi(2)).sum();
                let (min_lambda, at) = self.lambda.iter().zip(&self.t).fold(
                    (f64::INFINITY, 0.0),
                    |(m, tm), (&l, &t)| if l < m { (l, t) } else { (m, tm) },
                );
                ContactMetrics {
                    rms_force_error_n: (sf / n).sqrt(),
                    max_constraint_violation_m: self.phi.iter().fold(0.0, |m, p| m.max(p.abs())),
                    min_joint_height_m: self
                        .min_joint_height
                        .iter()
                        .copied()
                        .fold(f64::INFINITY, f64::min),
                    min_lambda_n: min_lambda,
                    min_lambda_t_s: at,
                    first_lift_off_t_s: self
                        .lambda
                        .iter()
                        .zip(&self.t)
                        .find(|(l, _)| **l < 0.0)
                        .map(|(_, t)| *t),
                }
            });
        TrialMetrics {
            trial: self.trial,
            rms_error_m: (ss / n).sqrt(),
            max_error_m: mx,
            final_error_m: self.dx.last().map_or(0.0, |e| e.norm()),
            rms_velocity_error_mps: (ssv / n).sqrt(),
            max_joint_speed_after_t_radps: max_speed,
            contact,
        }
    }
}

/// Figures of merit of a trial with the pen on the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactMetrics {
    /// RMS over all samples of λ - λ_d (N).
    pub rms_force_error_n: f64,
    /// Largest |φ|: how far the pen left the paper's plane numerically (m).
    pub max_constraint_violation_m: f64,
    /// Lowest height above the paper of any joint but the tip (joint 1 stands at the base) (m).
    pub min_joint_height_m: f64,
    /// Smallest contact force (N); negative means a real pen would lift off.
    pub min_lambda_n: f64,
    /// When the smallest contact force occurred (s).
    pub min_lambda_t_s: f64,
    /// First time λ < 0, if it happened (s).
    pub first_lift_off_t_s: Option<f64>,
}

/// Figures of merit of one trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialMetrics {
    /// Trial number, from 1.
    pub trial: usize,
    /// RMS over all samples of |x - x_d| (m).
    pub rms_error_m: f64,
    /// Largest |x - x_d| (m).
    pub max_error_m: f64,
    /// |x - x_d| at the last sample (m).
    pub final_error_m: f64,
    /// RMS over all samples of |x-dot - x_d-dot| (m/s).
    pub rms_velocity_error_mps: f64,
    /// Largest |q-dot_i| over the last [`SELF_MOTION_WINDOW_S`] of the hold after T (rad/s):
    /// self-motion of the redundant joints while the endpoint is meant to rest.
    pub max_joint_speed_after_t_radps: f64,
    /// Contact figures, for constrained experiments.
    pub contact: Option<ContactMetrics>,
}

impl TrialMetrics {
    /// A contact force that turned negative means a real pen would lift off the paper: the
    /// warning for this trial, if it did.
    pub fn lift_off_warning(&self) -> Option<String> {
        let c = self.contact?;
        let t = c.first_lift_off_t_s?;
        Some(format!(
            "trial {}: the contact force turns negative at t = {t:.3} s (lowest {:.4} N at t = {:.3} s): a real pen would lift off the paper",
            self.trial, c.min_lambda_n, c.min_lambda_t_s
        ))
    }
}
