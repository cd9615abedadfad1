//! Recorder: the sampled signals of one trial and the figures of merit computed from them.

use crate::model::JointVector;
use crate::model::Task;
use crate::model::limits::JointLimits;
use nalgebra::Vector3;

/// Length of the final window of the hold over which self-motion is measured (s).
pub const SELF_MOTION_WINDOW_S: f64 = 0.5;

/// Every signal of one trial on its time grid `t_k = k dt`, k = 0..N-1 (SI units).
///
/// Preallocated by [`TrialRecord::new`] (every signal) or [`TrialRecord::for_metrics`] (what the
/// learning update and the metrics read, the other fields empty); the simulator writes by index
/// and never grows it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRecord {
    /// Trial number, from 1.
    pub trial: usize,
    /// Number of joints.
    pub dof: usize,
    /// The task: which tool coordinates x holds (its first m components; the others are zero).
    pub task: Task,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Endpoint position x (m).
    pub x: Vec<Vector3<f64>>,
    /// Desired position x_d (m).
    pub x_d: Vec<Vector3<f64>>,
    /// Endpoint velocity x-dot (m/s).
    pub xdot: Vec<Vector3<f64>>,
    /// Desired velocity x_d-dot (m/s).
    pub xdot_d: Vec<Vector3<f64>>,
    /// Joint angles, sample-major (`q[k * dof + i]`, rad).
    pub q: Vec<f64>,
    /// Joint velocities, sample-major (rad/s).
    pub qdot: Vec<f64>,
    /// Feedforward v_n used in this trial (N).
    pub v: Vec<Vector3<f64>>,
    /// Joint torques u of eq. 2, sample-major (N m).
    pub u: Vec<f64>,
    /// Position error Δx = x - x_d (m).
    pub dx: Vec<Vector3<f64>>,
    /// Velocity error Δx-dot (m/s).
    pub dx_dot: Vec<Vector3<f64>>,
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
    /// Whether the desired motion has the pen down at each sample (text and drawings: travel
    /// moves between strokes are pen up); empty for motions that never lift it.
    pub pen_down: Vec<bool>,
    /// With a pen that lifts between strokes, whether it is on the paper at each sample (the
    /// constraint active); empty otherwise.
    pub contact_phase: Vec<bool>,
    /// In an imperfect world, the task position error as the controller sees it: its nominal
    /// kinematics at its sensors' reading less x_d (m); between a digital controller's samples
    /// the reading is held, so `dx_meas + x_d` is constant there. What the learning update uses
    /// (at the controller's samples); empty in the ideal world, where it is `dx` (see
    /// [`learning_errors`](Self::learning_errors)).
    pub dx_meas: Vec<Vector3<f64>>,
    /// The velocity error as the controller sees it (m/s); empty in the ideal world.
    pub dx_dot_meas: Vec<Vector3<f64>>,
}

impl TrialRecord {
    /// A record for `samples` grid points and `dof` joints, zero-filled: [`bytes`](Self::bytes)
    /// of memory, unchecked (an experiment's grid is capped by its validation).
    /// Its task is x and y until a simulator fills it.
    pub fn new(samples: usize, dof: usize) -> Self {
        let z2 = vec![Vector3::zeros(); samples];
        Self {
            trial: 0,
            dof,
            task: Task::XY,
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
            pen_down: Vec::new(),
            contact_phase: Vec::new(),
            dx_meas: Vec::new(),
            dx_dot_meas: Vec::new(),
        }
    }

    /// A record of only what the learning update and [`metrics`](Self::metrics) read: t, Δx,
    /// Δx-dot, q-dot, u, λ, φ, the joints' height (and q when `with_q`, for joint-limit
    /// metrics); x, x_d, their rates, v, σ and (without `with_q`) q are left empty and are not
    /// written. For runs that keep nothing but metrics, such as sweeps: about half the memory
    /// and the writes of [`new`](Self::new). Only the ideal world's simulators fill it (see
    /// [`Learner::new_metrics_record`](crate::Learner::new_metrics_record)).
    pub fn for_metrics(samples: usize, dof: usize, with_q: bool) -> Self {
        let mut rec = Self::new(0, dof);
        let z2 = vec![Vector3::zeros(); samples];
        rec.t = vec![0.0; samples];
        rec.dx = z2.clone();
        rec.dx_dot = z2;
        rec.qdot = vec![0.0; samples * dof];
        rec.u = vec![0.0; samples * dof];
        rec.lambda = vec![0.0; samples];
        rec.phi = vec![0.0; samples];
        rec.min_joint_height = vec![f64::INFINITY; samples];
        if with_q {
            rec.q = vec![0.0; samples * dof];
        }
        rec
    }

    /// Whether this record holds every signal, as [`new`](Self::new) makes it, rather than
    /// only the metrics' ([`for_metrics`](Self::for_metrics)).
    pub fn is_full(&self) -> bool {
        self.x.len() == self.t.len()
    }

    /// The errors the learning update reads: the controller's view in an imperfect world, the
    /// true errors in the ideal one.
    pub fn learning_errors(&self) -> (&[Vector3<f64>], &[Vector3<f64>]) {
        if self.dx_meas.is_empty() {
            (&self.dx, &self.dx_dot)
        } else {
            (&self.dx_meas, &self.dx_dot_meas)
        }
    }

    /// Heap bytes of a record of `samples` grid points and `dof` joints.
    pub fn bytes(samples: usize, dof: usize) -> usize {
        // t, x, x_d, xdot, xdot_d, v, dx, dx_dot, lambda, sigma, phi, min_joint_height; q, qdot, u
        let per_sample = 8 * (1 + 7 * 3 + 4) + 8 * 3 * dof;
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

impl TrialMetrics {
    /// A contact force that turned negative means a real pen would lift off the paper: the
    /// warning for this trial, if it did.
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
