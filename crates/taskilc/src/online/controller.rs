//! The controller of one trial on a real robot: eq. 2 (eq. 26 with contact) evaluated at the
//! robot's own rate from its measured (q, q-dot), with the feedforward v_n (and σ_n) learned so
//! far, for a torque loop that gives user code a few hundred microseconds per tick.
//!
//! [`Controller::torque`] does not allocate, lock or panic for any input; it runs in bounded
//! time (forward kinematics, the Jacobian-transpose product, g(q) with gravity compensation,
//! and the desired motion at t). A reading that is not finite, or of the wrong length, is
//! refused with an error and a zero torque. Optional [`SafetyLimits`] clamp the torque and the
//! feedforward and trip a latched stop when the task error grows past a threshold.
//!
//! Time: `t` is seconds since the trial's start. On the experiment's grid (t = k dt) the
//! feedforward is the learned sample v_n\[k\] and the desired motion the simulator's; between
//! samples v_n is interpolated linearly and x_d evaluated at t; past the grid both hold their
//! last value. The simulator's digital controller computes exactly this torque at its samples
//! (tested to the bit).

use crate::control::{self, FeedbackLaw};
use crate::dynamics::constraint::PointOnPlane;
use crate::error::ExperimentError;
use crate::experiment::Experiment;
use crate::kinematics::RobotData;
use crate::learning::FeedforwardError;
use crate::model::JointVector;
use crate::model::Robot;
use crate::motion::trajectory::DesiredMotion;
use nalgebra::Vector3;
use std::sync::Arc;

/// Optional limits a controller enforces on every tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SafetyLimits {
    /// Joint torque clamp |u_i| ≤ limit_i (N m), after the experiment's own saturation.
    pub torque_nm: Option<JointVector>,
    /// Feedforward clamp: each task component of v_n(t) within ±this (N).
    pub feedforward_n: Option<f64>,
    /// Tracking-error threshold (m): when |x - x_d| exceeds it the controller stops, latched
    /// until [`Controller::reset`]: every later tick returns [`ControlError::Stopped`] and a
    /// zero torque.
    pub tracking_error_m: Option<f64>,
}

/// What one tick did, when it succeeded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// The task position error |x - x_d| at the reading (m).
    pub error_m: f64,
    /// Whether a safety limit clamped the torque or the feedforward on this tick.
    pub clamped: bool,
}

/// Why a tick gave a zero torque. Allocation-free: its message is formatted on display.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// `q`, `qdot` or `u` does not have one entry per joint.
    #[error("{what} has {got} entries, the robot has {dof} joints")]
    JointCount {
        /// Which argument.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The robot's joints.
        dof: usize,
    },
    /// A reading (or the time) is NaN or infinite, or the torque overflowed to it.
    #[error("{what}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which argument: `q`, `qdot` or `t`, or `u` for a torque that overflowed.
        what: &'static str,
        /// Its entry, from 1 (1 for `t`).
        index: usize,
        /// The value.
        value: f64,
    },
    /// The time is before the trial's start.
    #[error("t = {t} s is before the trial's start (t >= 0)")]
    NegativeTime {
        /// The time given (s).
        t: f64,
    },
    /// The tracking error passed the safety threshold: the controller has stopped.
    #[error(
        "stopped at t = {t:.4} s: the task error {error_m:.4e} m exceeded the limit {limit_m:.4e} m (reset() to start a new trial)"
    )]
    Stopped {
        /// When it tripped (s).
        t: f64,
        /// The error then (m).
        error_m: f64,
        /// The threshold (m).
        limit_m: f64,
    },
}

impl ControlError {
    /// A stable code for C callers: 1 wrong joint count, 2 not finite, 3 negative time, 4
    /// stopped (see `taskilc.h`).
    pub fn code(&self) -> i32 {
        match self {
            Self::JointCount { .. } => 1,
            Self::NonFinite { .. } => 2,
            Self::NegativeTime { .. } => 3,
            Self::Stopped { .. } => 4,
        }
    }
}

/// One trial's controller: the experiment's nominal robot, gains, desired motion and grid, and
/// the feedforward to apply. Built once (this allocates); then [`torque`](Self::torque) every
/// tick.
#[derive(Debug)]
pub struct Controller {
    robot: Robot,
    ws: RobotData,
    law: FeedbackLaw,
    contact: Option<(PointOnPlane, f64)>,
    effort: Option<JointVector>,
    motion: Arc<dyn DesiredMotion>,
    /// x_d and x_d-dot at each grid sample, as the simulator evaluates them.
    desired: Vec<(Vector3<f64>, Vector3<f64>)>,
    dt: f64,
    period_s: f64,
    v: Vec<Vector3<f64>>,
    sigma: Vec<f64>,
    limits: SafetyLimits,
    stopped: Option<ControlError>,
    a: JointVector,
    gravity: JointVector,
}

impl Controller {
    /// The controller of `exp` with a zero feedforward (the first trial's), after checking the
    /// experiment as a run would.
    pub fn new(exp: &Experiment) -> Result<Self, SetupError> {
        exp.validate()?;
        refuse_lifting_pen(exp)?;
        let samples = exp.samples();
        let dt = exp.dt;
        let n = exp.robot.dof();
        let desired = (0..samples)
            .map(|k| exp.motion.desired(k as f64 * dt))
            .collect();
        let period = exp.realities.controller_period(dt).unwrap_or(1);
        Ok(Self {
            robot: exp.robot.clone(),
            ws: RobotData::new(&exp.robot),
            law: exp.feedback_law(),
            contact: exp.contact.map(|c| (c.constraint, c.lambda_d)),
            effort: exp.saturation(),
            motion: exp.motion.clone(),
            desired,
            dt,
            period_s: period as f64 * dt,
            v: vec![Vector3::zeros(); samples],
            sigma: vec![0.0; samples],
            limits: SafetyLimits::default(),
            stopped: None,
            a: JointVector::zeros(n),
            gravity: JointVector::zeros(n),
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Task coordinates m.
    pub fn task_dim(&self) -> usize {
        self.robot.task().dim()
    }

    /// Samples of the experiment's grid, the length of a feedforward.
    pub fn samples(&self) -> usize {
        self.v.len()
    }

    /// The grid's step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The controller's period (s): the experiment's `control.rate_hz`, else the grid's step.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// The feedforward v_n in use (N, one value per grid sample).
    pub fn feedforward(&self) -> &[Vector3<f64>] {
        &self.v
    }

    /// The force correction σ_n in use (N, eq. 27; zeros without contact).
    pub fn force_correction(&self) -> &[f64] {
        &self.sigma
    }

    /// The former name of [`force_correction`](Self::force_correction).
    #[deprecated(note = "renamed `force_correction`, after the force correction sigma_n")]
    pub fn force_feedforward(&self) -> &[f64] {
        self.force_correction()
    }

    /// Replaces the feedforward v_n and, with contact, σ_n (`sigma` empty: zeros): one finite
    /// value per grid sample, v zero beyond the task's coordinates; refused otherwise, and the
    /// feedforward in use kept.
    pub fn set_feedforward(
        &mut self,
        v: &[Vector3<f64>],
        sigma: &[f64],
    ) -> Result<(), FeedforwardError> {
        crate::learning::check_feedforward(v, self.v.len(), self.task_dim())?;
        crate::learning::check_force_correction(sigma, self.v.len(), self.contact.is_some())?;
        self.v.copy_from_slice(v);
        if sigma.is_empty() {
            self.sigma.fill(0.0);
        } else {
            self.sigma.copy_from_slice(sigma);
        }
        Ok(())
    }

    /// Sets the safety limits (refused: a torque limit of the wrong length, or a limit that is
    /// not positive and finite).
    pub fn set_limits(&mut self, limits: SafetyLimits) -> Result<(), SetupError> {
        let positive = |limit: String, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(SetupError::Limit { limit, value })
            }
        };
        if let Some(t) = &limits.torque_nm {
            if t.len() != self.dof() {
                return Err(SetupError::TorqueLimits {
                    given: t.to_vec(),
                    joints: self.dof(),
                });
            }
            for (i, &x) in t.iter().enumerate() {
                positive(format!("limits.torque_nm[{}]", i + 1), x)?;
            }
        }
        if let Some(f) = limits.feedforward_n {
            positive("limits.feedforward_n".into(), f)?;
        }
        if let Some(e) = limits.tracking_error_m {
            positive("limits.tracking_error_m".into(), e)?;
        }
        self.limits = limits;
        Ok(())
    }

    /// Starts a new trial: clears a latched stop.
    pub fn reset(&mut self) {
        self.stopped = None;
    }

    /// Whether the controller has stopped (the tracking-error threshold tripped).
    pub fn stopped(&self) -> Option<ControlError> {
        self.stopped
    }

    /// The torque at tick `tick` of the controller's period: [`torque`](Self::torque) at
    /// t = tick × period.
    pub fn torque_at_tick(
        &mut self,
        tick: u64,
        q: &[f64],
        qdot: &[f64],
        u: &mut [f64],
    ) -> Result<Tick, ControlError> {
        self.torque(tick as f64 * self.period_s, q, qdot, u)
    }

    /// The joint torques (N m) into `u` at time `t` (s since the trial's start) for the
    /// reading (q, q-dot) (rad, rad/s): eq. 2, with contact eq. 26, then the saturation and the
    /// safety limits. On an error `u` is zeroed (where it has one entry per joint) and the
    /// error says why. No allocation, no lock, no panic.
    pub fn torque(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        u: &mut [f64],
    ) -> Result<Tick, ControlError> {
        let result = self.command(t, q, qdot, u);
        if result.is_err() {
            u.fill(0.0);
        }
        result
    }

    fn command(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        u: &mut [f64],
    ) -> Result<Tick, ControlError> {
        let dof = self.robot.dof();
        for (what, len) in [("q", q.len()), ("qdot", qdot.len()), ("u", u.len())] {
            if len != dof {
                return Err(ControlError::JointCount {
                    what,
                    got: len,
                    dof,
                });
            }
        }
        if !t.is_finite() {
            return Err(ControlError::NonFinite {
                what: "t",
                index: 1,
                value: t,
            });
        }
        if t < 0.0 {
            return Err(ControlError::NegativeTime { t });
        }
        for (what, v) in [("q", q), ("qdot", qdot)] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(ControlError::NonFinite {
                    what,
                    index: i + 1,
                    value: v[i],
                });
            }
        }
        if let Some(stop) = self.stopped {
            return Err(stop);
        }
        let (desired, mut v, sigma) = self.at(t);
        let mut clamped = false;
        if let Some(max) = self.limits.feedforward_n {
            for c in v.iter_mut() {
                let limited = c.clamp(-max, max);
                clamped |= limited != *c;
                *c = limited;
            }
        }
        let contact = self.contact.as_ref().map(|(p, l)| (p, *l));
        let (x, _) = control::command(
            &self.robot,
            &mut self.ws,
            &self.law,
            contact,
            self.effort.as_ref(),
            desired,
            (q, qdot),
            (v, sigma),
            (&mut self.a, &mut self.gravity),
            u,
        );
        // finite readings can still overflow (1e308 rad/s): never send a non-finite torque
        if let Some(i) = u.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFinite {
                what: "u",
                index: i + 1,
                value: u[i],
            });
        }
        let error_m = (x - desired.0).norm();
        if let Some(limit_m) = self.limits.tracking_error_m
            && error_m > limit_m
        {
            let stop = ControlError::Stopped {
                t,
                error_m,
                limit_m,
            };
            self.stopped = Some(stop);
            return Err(stop);
        }
        if let Some(limit) = &self.limits.torque_nm {
            for (ui, l) in u.iter_mut().zip(limit.iter()) {
                let limited = ui.clamp(-l, *l);
                clamped |= limited != *ui;
                *ui = limited;
            }
        }
        Ok(Tick { error_m, clamped })
    }

    /// x_d, x_d-dot, v_n and σ_n at t ≥ 0: the grid's samples on the grid, linear in between,
    /// the last sample's past the grid.
    #[inline]
    fn at(&self, t: f64) -> ((Vector3<f64>, Vector3<f64>), Vector3<f64>, f64) {
        let last = self.v.len() - 1;
        let s = t / self.dt;
        let k = s.round();
        if (s - k).abs() < 1e-9 || s >= last as f64 {
            let k = (k as usize).min(last);
            return (self.desired[k], self.v[k], self.sigma[k]);
        }
        let k0 = s.floor() as usize;
        let w = s - k0 as f64;
        let (v0, v1) = (self.v[k0], self.v[k0 + 1]);
        let (s0, s1) = (self.sigma[k0], self.sigma[k0 + 1]);
        (
            self.motion.desired(t),
            v0 + (v1 - v0) * w,
            s0 + (s1 - s0) * w,
        )
    }
}

/// A pen that lifts between strokes is not yet taken to a real robot: its phase (on the paper
/// or in the air) would have to come from the robot's own sensing, which neither the controller
/// nor the learning from logs has. Refused on `contact.lift_m`.
pub(crate) fn refuse_lifting_pen(exp: &Experiment) -> Result<(), SetupError> {
    match exp.contact.as_ref().and_then(|c| c.lift) {
        Some(lift_m) => Err(SetupError::LiftingPen { lift_m }),
        None => Ok(()),
    }
}

/// Why a controller was not built ([`Controller::new`]) or its safety limits were refused
/// ([`Controller::set_limits`]). Its text is an [`ExperimentError`]'s, which it converts to.
#[derive(Clone, Debug, PartialEq)]
pub enum SetupError {
    /// The experiment is refused by its rules ([`Experiment::validate`]).
    Experiment(ExperimentError),
    /// A pen that lifts between strokes (`contact.lift_m`, m): simulated only, since the
    /// controller and the learning from logs would need the pen's contact phase, which they do
    /// not measure yet.
    LiftingPen {
        /// The lift (m).
        lift_m: f64,
    },
    /// A torque limit per joint of the wrong length.
    TorqueLimits {
        /// The limits given (N m).
        given: Vec<f64>,
        /// The robot's joints.
        joints: usize,
    },
    /// A safety limit that is not positive and finite.
    Limit {
        /// Which: `limits.torque_nm[2]`, `limits.feedforward_n`, `limits.tracking_error_m`.
        limit: String,
        /// Its value.
        value: f64,
    },
}

impl From<ExperimentError> for SetupError {
    fn from(e: ExperimentError) -> Self {
        Self::Experiment(e)
    }
}

impl From<SetupError> for ExperimentError {
    fn from(e: SetupError) -> Self {
        match e {
            SetupError::Experiment(e) => e,
            SetupError::LiftingPen { lift_m } => ExperimentError::new(
                "contact.lift_m",
                lift_m,
                "a pen that lifts between strokes is simulated only: the real-robot controller and learning from logs need the pen's contact phase, which they do not measure yet",
            ),
            SetupError::TorqueLimits { given, joints } => ExperimentError::new(
                "limits.torque_nm",
                crate::error::list(&given),
                format!("has {} entries, the robot has {joints} joints", given.len()),
            ),
            SetupError::Limit { limit, value } => {
                ExperimentError::new(limit, value, "must be positive and finite")
            }
        }
    }
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&ExperimentError::from(self.clone()).line())
    }
}

impl std::error::Error for SetupError {}

impl Experiment {
    /// The controller of one trial on a real robot ([`Controller`]),
    /// with a zero feedforward.
    pub fn controller(&self) -> Result<Controller, SetupError> {
        Controller::new(self)
    }
}
