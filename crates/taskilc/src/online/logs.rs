//! Learning between trials from what a real robot logged: the trial's joint angles and
//! velocities on the experiment's grid (and, where the robot measures them, its task position,
//! velocity and contact force) become a [`TrialRecord`], and the experiment's learning update
//! (eq. 3 or eq. 23 for v, eq. 27 for σ, with its Q-filter, forgetting, window and digital
//! lead) gives the next trial's feedforward, exactly as the simulator's learner would from the
//! same data.
//!
//! Where the log has no task position, x = x(q) and x-dot = J(q) q-dot by the experiment's
//! nominal kinematics: what the controller itself computes from its readings.

use crate::error::ExperimentError;
use crate::experiment::Experiment;
use crate::kinematics::{self, RobotData};
use crate::learning::FeedforwardError;
use crate::online::controller::SetupError;
use crate::record::{TrialMetrics, TrialRecord};
use nalgebra::Vector3;

/// One trial as a robot's driver logged it, at the experiment's grid samples t_k = k dt.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialLog {
    /// Sample times (s), one per grid sample.
    pub t: Vec<f64>,
    /// Joint angles, sample-major (`q[k * dof + i]`, rad).
    pub q: Vec<f64>,
    /// Joint velocities, sample-major (rad/s).
    pub qdot: Vec<f64>,
    /// Measured task position (m), the task's coordinates first; `None`: x(q).
    pub x: Option<Vec<Vector3<f64>>>,
    /// Measured task velocity (m/s); `None`: J(q) q-dot.
    pub xdot: Option<Vec<Vector3<f64>>>,
    /// Measured contact force λ (N), needed with contact (eq. 27).
    pub lambda: Option<Vec<f64>>,
    /// Joint torques applied, sample-major (N m), when logged (for the metrics only).
    pub u: Option<Vec<f64>>,
}

/// The next trial's feedforward and what the logged trial did.
#[derive(Clone, Debug)]
pub struct Learned {
    /// v_{n+1} (N), one value per grid sample.
    pub v: Vec<Vector3<f64>>,
    /// σ_{n+1} (N, eq. 27), zeros without contact.
    pub sigma: Vec<f64>,
    /// The logged trial as a record (x_d, the errors, the feedforward it used).
    pub record: TrialRecord,
    /// Its metrics; `max_torque_nm` is NaN when the torques were not logged.
    pub metrics: TrialMetrics,
}

/// How far a logged time may be from its grid point, as a fraction of dt.
pub const TIME_TOLERANCE: f64 = 1e-3;

impl Experiment {
    /// Applies the experiment's learning update to a logged trial (number `trial`) that ran
    /// with the feedforward `v` and `sigma` (empty: zeros); returns the next feedforward. The
    /// log must have one row per grid sample at t_k = k dt (within [`TIME_TOLERANCE`] dt),
    /// finite values, and with contact the force λ; refusals name the column and sample
    /// (`log.t[12]`, `log.q3[40]`, from 1) and say by how much a time is off.
    pub fn learn_from_log(
        &self,
        log: &TrialLog,
        v: &[Vector3<f64>],
        sigma: &[f64],
        trial: usize,
    ) -> Result<Learned, LogError> {
        self.validate().map_err(SetupError::from)?;
        crate::online::controller::refuse_lifting_pen(self)?;
        let (samples, dof, dt) = (self.samples(), self.robot.dof(), self.dt);
        let m = self.robot.task().dim();
        crate::learning::check_feedforward(v, samples, m)?;
        crate::learning::check_force_correction(sigma, samples, self.contact.is_some())?;
        check_log(
            log,
            samples,
            dof,
            dt,
            self.motion.duration(),
            self.contact.is_some(),
        )?;

        let mut rec = TrialRecord::new(samples, dof);
        rec.trial = trial;
        rec.task = self.robot.task();
        rec.lambda_d = self.contact.map(|c| c.lambda_d);
        let mut ws = RobotData::new(&self.robot);
        for k in 0..samples {
            let (q, qdot) = (
                &log.q[k * dof..(k + 1) * dof],
                &log.qdot[k * dof..(k + 1) * dof],
            );
            kinematics::forward_kinematics(&self.robot, &mut ws, q);
            let x = log.x.as_ref().map_or_else(|| ws.task_position(), |x| x[k]);
            let xdot = log
                .xdot
                .as_ref()
                .map_or_else(|| ws.task_velocity(qdot), |x| x[k]);
            let (x_d, xdot_d) = self.motion.desired(k as f64 * dt);
            rec.t[k] = log.t[k];
            rec.q[k * dof..(k + 1) * dof].copy_from_slice(q);
            rec.qdot[k * dof..(k + 1) * dof].copy_from_slice(qdot);
            (rec.x[k], rec.xdot[k], rec.x_d[k], rec.xdot_d[k]) = (x, xdot, x_d, xdot_d);
            rec.dx[k] = x - x_d;
            rec.dx_dot[k] = xdot - xdot_d;
            rec.v[k] = v[k];
            if let Some(c) = &self.contact {
                rec.phi[k] = c.constraint.phi(&ws);
                rec.sigma[k] = sigma.get(k).copied().unwrap_or(0.0);
            }
        }
        if let Some(lambda) = &log.lambda {
            rec.lambda.copy_from_slice(lambda);
        }
        match &log.u {
            Some(u) => rec.u.copy_from_slice(u),
            None => rec.u.fill(f64::NAN),
        }
        let mut metrics = rec.metrics(self.motion.duration());
        if log.u.is_none() {
            metrics.max_torque_nm = f64::NAN;
        }
        let mut next_v = v.to_vec();
        let mut next_sigma = if sigma.is_empty() {
            vec![0.0; samples]
        } else {
            sigma.to_vec()
        };
        let mut updater = self.updater().map_err(SetupError::from)?;
        if self.learning.model_based().is_some() {
            let plant = self.model_plant(trial, (v, &next_sigma)).map_err(|e| {
                let e = match e {
                    crate::RunError::Experiment(e) => e,
                    crate::RunError::Simulation(e) => ExperimentError::about(
                        "learning.law",
                        format!("the model's trial for the update: {e}"),
                    ),
                };
                LogError::Setup(SetupError::Experiment(e))
            })?;
            updater.update_with_model(
                self.learning.as_ref(),
                self.force_learning().as_ref(),
                &plant,
                &mut next_v,
                &mut next_sigma,
                (&rec.dx, &rec.dx_dot),
                &rec.lambda,
            );
        } else {
            updater.update(
                self.learning.as_ref(),
                self.force_learning().as_ref(),
                &mut next_v,
                &mut next_sigma,
                &rec.dx,
                &rec.dx_dot,
                &rec.lambda,
            );
        }
        Ok(Learned {
            v: next_v,
            sigma: next_sigma,
            record: rec,
            metrics,
        })
    }
}

impl Experiment {
    /// Checks a logged time base against the grid: one time per sample, t_k = k dt within
    /// [`TIME_TOLERANCE`] dt; the refusal names `log.t` or `log.t[k]` and says by how much.
    pub fn check_log_times(&self, t: &[f64]) -> Result<(), LogError> {
        log_times(t, self.samples(), self.dt, self.motion.duration())
    }
}

/// The log's shape, time base and values against the experiment's grid.
fn check_log(
    log: &TrialLog,
    samples: usize,
    dof: usize,
    dt: f64,
    duration: f64,
    contact: bool,
) -> Result<(), LogError> {
    log_times(&log.t, samples, dt, duration)?;
    let joints = |column: &'static str, v: &[f64]| -> Result<(), LogError> {
        if v.len() != samples * dof {
            return Err(LogError::JointColumn {
                column,
                given: v.len(),
                samples,
                joints: dof,
            });
        }
        if let Some(j) = v.iter().position(|x| !x.is_finite()) {
            return Err(LogError::NotFinite {
                column: format!("{column}{}", j % dof + 1),
                sample: j / dof + 1,
                value: v[j].to_string(),
            });
        }
        Ok(())
    };
    joints("q", &log.q)?;
    joints("qdot", &log.qdot)?;
    if let Some(u) = &log.u {
        joints("u", u)?;
    }
    for (column, x) in [("x", &log.x), ("xdot", &log.xdot)] {
        if let Some(x) = x {
            if x.len() != samples {
                return Err(LogError::Column {
                    column,
                    given: x.len(),
                    samples,
                });
            }
            if let Some(k) = x.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
                return Err(LogError::NotFinite {
                    column: column.into(),
                    sample: k + 1,
                    value: format!("({}, {}, {})", x[k][0], x[k][1], x[k][2]),
                });
            }
        }
    }
    match (&log.lambda, contact) {
        (None, true) => Err(LogError::MissingForce),
        (Some(l), _) if l.len() != samples => Err(LogError::Column {
            column: "lambda_n",
            given: l.len(),
            samples,
        }),
        (Some(l), _) => match l.iter().position(|x| !x.is_finite()) {
            Some(k) => Err(LogError::NotFinite {
                column: "lambda_n".into(),
                sample: k + 1,
                value: l[k].to_string(),
            }),
            None => Ok(()),
        },
        (None, false) => Ok(()),
    }
}

/// The log's times against the grid of `samples` samples of `dt`.
fn log_times(t: &[f64], samples: usize, dt: f64, duration: f64) -> Result<(), LogError> {
    if t.len() != samples {
        return Err(LogError::Times {
            given: t.len(),
            samples,
            dt,
            duration,
        });
    }
    for (k, &t) in t.iter().enumerate() {
        let grid = k as f64 * dt;
        let off = t - grid;
        if off.is_nan() || off.abs() > TIME_TOLERANCE * dt {
            return Err(LogError::OffGrid {
                sample: k + 1,
                t,
                dt,
            });
        }
    }
    Ok(())
}

/// Why a trial's log was refused, or the learning from it. Its text names the column and the
/// sample (from 1) as [`ExperimentError`] words a parameter (`log.q3[40]`), which it converts to.
#[derive(Clone, Debug, PartialEq)]
pub enum LogError {
    /// The experiment cannot be taken to a robot ([`SetupError`]).
    Setup(SetupError),
    /// The feedforward the trial ran with does not fit.
    Feedforward(FeedforwardError),
    /// Not one time per grid sample.
    Times {
        /// The times logged.
        given: usize,
        /// The grid's samples.
        samples: usize,
        /// The grid step (s).
        dt: f64,
        /// The motion's duration T (s).
        duration: f64,
    },
    /// A time off the grid t_k = k dt by more than [`TIME_TOLERANCE`] dt.
    OffGrid {
        /// The sample, from 1.
        sample: usize,
        /// Its time (s).
        t: f64,
        /// The grid step (s).
        dt: f64,
    },
    /// A joint-space column (`q`, `qdot`, `u`) without one value per joint and sample.
    JointColumn {
        /// The column.
        column: &'static str,
        /// The values logged.
        given: usize,
        /// The grid's samples.
        samples: usize,
        /// The robot's joints.
        joints: usize,
    },
    /// A task-space or force column (`x`, `xdot`, `lambda_n`) without one value per sample.
    Column {
        /// The column.
        column: &'static str,
        /// The values logged.
        given: usize,
        /// The grid's samples.
        samples: usize,
    },
    /// A logged value that is not finite.
    NotFinite {
        /// The column, with its joint: `q3`, `x`, `lambda_n`.
        column: String,
        /// The sample, from 1.
        sample: usize,
        /// The value as logged.
        value: String,
    },
    /// With contact, no contact force: the force learning of eq. 27 needs it.
    MissingForce,
}

impl From<SetupError> for LogError {
    fn from(e: SetupError) -> Self {
        Self::Setup(e)
    }
}

impl From<FeedforwardError> for LogError {
    fn from(e: FeedforwardError) -> Self {
        Self::Feedforward(e)
    }
}

impl From<LogError> for ExperimentError {
    fn from(e: LogError) -> Self {
        match e {
            LogError::Setup(e) => e.into(),
            LogError::Feedforward(e) => e.into(),
            LogError::Times {
                given,
                samples,
                dt,
                duration,
            } => {
                let span = (samples - 1) as f64 * dt;
                ExperimentError::new(
                    "log.t",
                    format!("{given} samples"),
                    format!(
                        "the experiment's grid has {samples} samples (0 to {span} s in steps of {dt} s: the motion's {duration} s and its hold)"
                    ),
                )
            }
            LogError::OffGrid { sample, t, dt } => {
                let grid = (sample - 1) as f64 * dt;
                let off = t - grid;
                ExperimentError::new(
                    format!("log.t[{sample}]"),
                    t,
                    format!(
                        "does not match the experiment's grid: sample {sample} is at {grid} s, off by {off:.3e} s (more than {:.1e} s = {TIME_TOLERANCE} dt); log at t = k dt, dt = {dt} s",
                        TIME_TOLERANCE * dt
                    ),
                )
            }
            LogError::JointColumn {
                column,
                given,
                samples,
                joints,
            } => ExperimentError::new(
                format!("log.{column}"),
                format!("{given} values"),
                format!("must have {joints} per sample ({samples} samples x {joints} joints)"),
            ),
            LogError::Column {
                column,
                given,
                samples,
            } => ExperimentError::new(
                format!("log.{column}"),
                format!("{given} samples"),
                format!("must have one per grid sample, {samples}"),
            ),
            LogError::NotFinite {
                column,
                sample,
                value,
            } => ExperimentError::new(format!("log.{column}[{sample}]"), value, "must be finite"),
            LogError::MissingForce => ExperimentError::about(
                "log.lambda_n",
                "missing: with contact the force learning of eq. 27 needs the measured contact force",
            ),
        }
    }
}

impl std::fmt::Display for LogError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&ExperimentError::from(self.clone()).line())
    }
}

impl std::error::Error for LogError {}
