//! The figures of merit of a trial: its errors, self-motion after T, contact, joint limits and
//! the pen's strokes ([`TrialMetrics`]), and the warnings they call for.

use crate::model::JointVector;
use crate::model::limits::JointLimits;
use crate::record::{SELF_MOTION_WINDOW_S, TrialRecord};
use nalgebra::Vector3;

impl TrialRecord {
    /// Time (s) during which some joint's torque was at its saturation limit `limit` (to a
    /// relative 1e-12), counting each sample as the interval `dt` around it.
    pub fn saturation_time(&self, limit: &[f64], dt: f64) -> f64 {
        let saturated = (0..self.len())
            .filter(|&k| {
                self.u_at(k)
                    .iter()
                    .zip(limit)
                    .any(|(u, l)| l.is_finite() && u.abs() >= l * (1.0 - 1e-12))
            })
            .count();
        saturated as f64 * dt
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
        // with a pen that lifts between strokes, the force counts where the schedule has it
        // write, the constraint where it is on the paper
        let hybrid = !self.contact_phase.is_empty();
        let writing = |k: usize| !hybrid || self.pen_down.get(k).copied().unwrap_or(true);
        let on_paper = |k: usize| !hybrid || self.contact_phase[k];
        let contact = self.lambda_d.map(|lambda_d| {
            let strokes = (0..self.len()).filter(|&k| writing(k));
            let (sf, count) = strokes.clone().fold((0.0, 0usize), |(s, c), k| {
                (s + (self.lambda[k] - lambda_d).powi(2), c + 1)
            });
            let (min_lambda, at) = strokes.clone().fold((f64::INFINITY, 0.0), |(m, tm), k| {
                if self.lambda[k] < m {
                    (self.lambda[k], self.t[k])
                } else {
                    (m, tm)
                }
            });
            ContactMetrics {
                rms_force_error_n: (sf / count.max(1) as f64).sqrt(),
                max_constraint_violation_m: (0..self.len())
                    .filter(|&k| on_paper(k))
                    .fold(0.0, |m, k| m.max(self.phi[k].abs())),
                min_joint_height_m: self
                    .min_joint_height
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min),
                min_lambda_n: min_lambda,
                min_lambda_t_s: at,
                first_lift_off_t_s: strokes
                    .clone()
                    .find(|&k| self.lambda[k] < 0.0)
                    .map(|k| self.t[k]),
            }
        });
        TrialMetrics {
            trial: self.trial,
            rms_error_m: (ss / n).sqrt(),
            max_error_m: mx,
            final_error_m: self.dx.last().map_or(0.0, |e| e.norm()),
            rms_velocity_error_mps: (ssv / n).sqrt(),
            max_joint_speed_after_t_radps: max_speed,
            max_torque_nm: self.u.iter().fold(0.0, |m, u| m.max(u.abs())),
            saturation_s: None,
            measured: (!self.dx_meas.is_empty()).then(|| {
                let ss: f64 = self.dx_meas.iter().map(|e| e.norm_squared()).sum();
                MeasuredMetrics {
                    rms_error_m: (ss / n).sqrt(),
                    final_error_m: self.dx_meas.last().map_or(0.0, |e| e.norm()),
                }
            }),
            contact,
            limits: None,
            pen: None,
        }
    }
}

/// The errors as the controller saw them, in an imperfect world: its nominal kinematics at its
/// sensors' readings against x_d. With noise these include it; with a mismatched length they
/// differ from the true error by the kinematic error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredMetrics {
    /// RMS over all samples of the measured |x - x_d| (m).
    pub rms_error_m: f64,
    /// The measured |x - x_d| at the last sample (m).
    pub final_error_m: f64,
}

/// How a trial kept to its joint limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitMetrics {
    /// The first sample at which a joint was outside its range: (joint from 1, t in s, by how
    /// much in rad).
    pub first_position_violation: Option<(usize, f64, f64)>,
    /// The largest excess beyond any joint's range over the trial (rad); zero if none.
    pub max_position_excess_rad: f64,
    /// Each joint's time at its effort limit (saturated, when enforced) or beyond it (s).
    pub torque_limit_s: JointVector,
}

impl TrialRecord {
    /// The trial against `limits`; `dt` is the sample spacing (s). Allocation-free.
    pub fn limit_metrics(&self, limits: &JointLimits, dt: f64) -> LimitMetrics {
        let mut first = None;
        let mut worst = 0.0_f64;
        let mut torque = JointVector::zeros(self.dof);
        for k in 0..self.len() {
            for (i, (&q, range)) in self.q_at(k).iter().zip(&limits.position).enumerate() {
                if let Some((lo, hi)) = range {
                    let excess = (lo - q).max(q - hi);
                    if excess > 0.0 {
                        worst = worst.max(excess);
                        if first.is_none() {
                            first = Some((i + 1, self.t[k], excess));
                        }
                    }
                }
            }
            // time at the limit by the trapezoid rule over the grid intervals: a sample at the
            // limit counts half an interval on each side
            let weight = if k == 0 || k + 1 == self.len() {
                0.5
            } else {
                1.0
            };
            for (i, (&u, effort)) in self.u_at(k).iter().zip(&limits.effort).enumerate() {
                if let Some(e) = effort
                    && u.abs() >= e * (1.0 - 1e-12)
                {
                    torque[i] += weight * dt;
                }
            }
        }
        LimitMetrics {
            first_position_violation: first,
            max_position_excess_rad: worst,
            torque_limit_s: torque,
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
#[derive(Clone, Copy, Debug, Default, PartialEq)]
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
    /// Largest |u_i| applied over the trial, any joint (N m).
    pub max_torque_nm: f64,
    /// Time any actuator spent at its saturation torque (s), for saturating experiments.
    pub saturation_s: Option<f64>,
    /// The error as the controller measured it, in an imperfect world.
    pub measured: Option<MeasuredMetrics>,
    /// Contact figures, for constrained experiments.
    pub contact: Option<ContactMetrics>,
    /// Joint-limit figures, for experiments with limits.
    pub limits: Option<LimitMetrics>,
    /// What the pen did, for a pen that lifts between strokes (`contact.lift_m`).
    pub pen: Option<PenMetrics>,
}

/// A lifting pen's trial: the path error where it writes, its touch-downs and lift-offs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PenMetrics {
    /// RMS of |x - x_d| over the samples the schedule writes (the strokes) (m).
    pub rms_stroke_error_m: f64,
    /// RMS of |x - x_d| over the travel moves (pen up), 3-D with the lift (m; 0 without any).
    pub rms_travel_error_m: f64,
    /// Touch-downs on the paper.
    pub touch_downs: usize,
    /// Kinetic energy the touch-downs' plastic impacts took, in all (J).
    pub impact_loss_j: f64,
    /// The latest a pen reached the paper after its stroke began (s; 0 if never late).
    pub max_delay_s: f64,
    /// Lift-offs inside a stroke (the contact force turned negative where the pen writes).
    pub unplanned_lift_offs: usize,
    /// When the first of those was (s).
    pub first_unplanned_lift_off_t_s: Option<f64>,
    /// In which stroke (from 1, in the schedule's order).
    pub first_unplanned_lift_off_stroke: Option<usize>,
    /// Strokes the pen never reached the paper in (written in the air).
    pub missed_strokes: usize,
}

impl TrialRecord {
    /// The strokes of the schedule (`pen_down`) in which the pen never touched the paper
    /// (`contact_phase`), for a pen that lifts.
    pub fn missed_strokes(&self) -> usize {
        let mut missed = 0;
        let mut k = 0;
        while k < self.pen_down.len() {
            if !self.pen_down[k] {
                k += 1;
                continue;
            }
            let mut touched = false;
            while k < self.pen_down.len() && self.pen_down[k] {
                touched |= self.contact_phase.get(k).copied().unwrap_or(true);
                k += 1;
            }
            missed += usize::from(!touched);
        }
        missed
    }

    /// RMS of |x - x_d| over the samples where `pen_down` is `writing` (m; 0 if there are none).
    pub fn rms_error_where(&self, writing: bool) -> f64 {
        let (ss, n) = (self.dx.iter().enumerate())
            .filter(|&(k, _)| self.pen_down.get(k).copied().unwrap_or(true) == writing)
            .fold((0.0, 0usize), |(s, n), (_, e)| {
                (s + e.norm_squared(), n + 1)
            });
        if n == 0 { 0.0 } else { (ss / n as f64).sqrt() }
    }

    /// The size of the desired path over the trial: the diagonal of the box around x_d (m); 0
    /// for a [`for_metrics`](Self::for_metrics) record, which keeps no x_d.
    pub fn path_size(&self) -> f64 {
        let (lo, hi) = self.x_d.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        if self.x_d.is_empty() {
            0.0
        } else {
            (hi - lo).norm()
        }
    }

    /// A trial whose endpoint strayed from the path by more than the path's own size is not
    /// tracking at all: the warning, with the time of the largest error, if it did.
    pub fn stray_warning(&self) -> Option<String> {
        let size = self.path_size();
        let (k, e) =
            self.dx
                .iter()
                .map(|d| d.norm())
                .enumerate()
                .fold(
                    (0, 0.0),
                    |(km, em), (k, e)| if e > em { (k, e) } else { (km, em) },
                );
        (size > 0.0 && e > size).then(|| {
            format!(
                "trial {}: the endpoint strayed {e:.3} m from the desired path at t = {:.3} s, more than the path's own size of {size:.3} m: the closed loop is not following it (a start far from the path, gains, or a step dt too long)",
                self.trial, self.t[k]
            )
        })
    }
}

impl TrialMetrics {
    /// A trial that left a joint's range or met an effort limit: the warning, naming the
    /// joint, the time and the excess, or the time at the limit.
    pub fn limit_warning(&self, saturates: bool) -> Option<String> {
        let l = self.limits?;
        let mut parts = Vec::new();
        if let Some((joint, t, by)) = l.first_position_violation {
            parts.push(format!(
                "joint {joint} leaves its range at t = {t:.3} s (by {:.3} deg; at most {:.3} deg beyond a limit over the trial)",
                by.to_degrees(),
                l.max_position_excess_rad.to_degrees()
            ));
        }
        let torque: Vec<String> = (l.torque_limit_s.iter().enumerate())
            .filter(|(_, s)| **s > 0.0)
            .map(|(i, s)| format!("joint {} for {s:.3} s", i + 1))
            .collect();
        if !torque.is_empty() {
            parts.push(format!(
                "the torque {} its effort limit: {}",
                if saturates { "saturates at" } else { "exceeds" },
                torque.join(", ")
            ));
        }
        (!parts.is_empty()).then(|| format!("trial {}: {}", self.trial, parts.join("; ")))
    }

    /// The joint-limit warning of a whole run, one line: how many trials broke a limit, and
    /// the first and the last of them as [`limit_warning`](Self::limit_warning) says.
    pub fn limit_summary(metrics: &[TrialMetrics], saturates: bool) -> Option<String> {
        let broke: Vec<String> = (metrics.iter())
            .filter_map(|m| m.limit_warning(saturates))
            .collect();
        let (first, last) = (broke.first()?, broke.last()?);
        let count = format!(
            "{} of {} trials met a joint limit",
            broke.len(),
            metrics.len()
        );
        Some(if broke.len() == 1 {
            format!("{count}: {first}")
        } else {
            format!("{count}; first {first}; last {last}")
        })
    }

    /// The one warning of a run whose pen is held on the paper (no lift between strokes) and
    /// met a contact force λ < 0 in some trial: the first such trial's
    /// [`lift_off_warning`](Self::lift_off_warning) (its time and least λ), and when later
    /// trials did so too, how many and the lowest λ of all, for a pen cannot pull the paper:
    /// the held (holonomic) contact of eq. 25 is then not physical.
    pub fn negative_force_summary(metrics: &[TrialMetrics]) -> Option<String> {
        let pulled: Vec<(usize, ContactMetrics)> = (metrics.iter())
            .filter(|m| m.pen.is_none())
            .filter_map(|m| {
                (m.contact)
                    .filter(|c| c.first_lift_off_t_s.is_some())
                    .map(|c| (m.trial, c))
            })
            .collect();
        let (first, _) = pulled.first()?;
        let first = metrics
            .iter()
            .find(|m| m.trial == *first)?
            .lift_off_warning()?;
        if pulled.len() == 1 {
            return Some(first);
        }
        let (worst, c) =
            (pulled.iter()).min_by(|a, b| a.1.min_lambda_n.total_cmp(&b.1.min_lambda_n))?;
        Some(format!(
            "{first}; it turns negative in {} of {} trials, lowest {:.4} N in trial {worst} at t = {:.3} s: a pen cannot pull the paper, so the held contact of eq. 25 is not physical there",
            pulled.len(),
            metrics.len(),
            c.min_lambda_n,
            c.min_lambda_t_s
        ))
    }

    /// A trial whose pen lifted off the paper: the warning, with the time.
    pub fn lift_off_warning(&self) -> Option<String> {
        if let Some(p) = self.pen {
            let mut said = Vec::new();
            if let Some(t) = p.first_unplanned_lift_off_t_s {
                let stroke = p
                    .first_unplanned_lift_off_stroke
                    .map_or(String::new(), |s| format!(" in stroke {s}"));
                said.push(format!(
                    "the pen lifted off inside a stroke {} time(s), first at t = {t:.3} s{stroke} (the contact force turned negative)",
                    p.unplanned_lift_offs
                ));
            }
            if p.missed_strokes > 0 {
                said.push(format!(
                    "{} stroke(s) written in the air (the pen never reached the paper)",
                    p.missed_strokes
                ));
            }
            return (!said.is_empty())
                .then(|| format!("trial {}: {}", self.trial, said.join("; ")));
        }
        let c = self.contact?;
        let t = c.first_lift_off_t_s?;
        Some(format!(
            "trial {}: the contact force turns negative at t = {t:.3} s (lowest {:.4} N at t = {:.3} s): a real pen would lift off the paper",
            self.trial, c.min_lambda_n, c.min_lambda_t_s
        ))
    }
}
