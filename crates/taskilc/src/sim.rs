//! Trial simulator: the closed loop of eq. 1 with the feedback law of eq. 2, integrated by
//! classical fourth-order Runge-Kutta on the trial's fixed time grid.
//!
//! Each step reads as the pipeline: kinematics (x, J) -> desired motion -> feedback law u ->
//! dynamics (H, h) -> q-ddot. The feedforward v_n is given on the grid; at the half step it is
//! the mean of its two neighbours (linear interpolation). The step does not allocate.

use crate::control::FeedbackLaw;
use crate::dynamics::{self, DynamicsError};
use crate::jvec::{JointVector, State};
use crate::kinematics::{self, Workspace};
use crate::model::Robot;
use crate::record::TrialRecord;
use crate::trajectory::DesiredMotion;
use nalgebra::Vector2;
use std::sync::Arc;

/// A trial that had to stop: the state left the physically meaningful range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A state or acceleration entry became NaN or infinite.
    #[error("trial {trial}, t = {time:.4} s: {quantity} is not finite ({value})")]
    NonFinite {
        /// Trial number, from 1.
        trial: usize,
        /// Time within the trial (s).
        time: f64,
        /// Which quantity, with its joint.
        quantity: String,
        /// The value.
        value: f64,
    },
    /// A joint speed exceeded the runaway limit.
    #[error(
        "trial {trial}, t = {time:.4} s: {quantity} = {value:.4e} rad/s exceeds the runaway limit {limit:.4e} rad/s"
    )]
    Runaway {
        /// Trial number, from 1.
        trial: usize,
        /// Time within the trial (s).
        time: f64,
        /// Which quantity, with its joint.
        quantity: String,
        /// The value (rad/s).
        value: f64,
        /// The limit (rad/s).
        limit: f64,
    },
    /// The dynamics could not be solved.
    #[error("trial {trial}, t = {time:.4} s: {source}")]
    Dynamics {
        /// Trial number, from 1.
        trial: usize,
        /// Time within the trial (s).
        time: f64,
        /// The failure.
        source: DynamicsError,
    },
}

/// What one evaluation of the closed loop yields.
#[derive(Clone, Copy, Debug)]
pub struct StageOutput {
    /// Joint accelerations q-ddot (rad/s²).
    pub qdd: JointVector,
    /// Torques u of eq. 2 (N m).
    pub u: JointVector,
    /// Endpoint position (m).
    pub x: Vector2<f64>,
    /// Endpoint velocity (m/s).
    pub xdot: Vector2<f64>,
    /// Desired position (m).
    pub xd: Vector2<f64>,
    /// Desired velocity (m/s).
    pub xd_dot: Vector2<f64>,
}

/// Integrates trials of one experiment. Owns its robot copy and workspace.
#[derive(Debug)]
pub struct Simulator {
    robot: Robot,
    ws: Workspace,
    law: FeedbackLaw,
    motion: Arc<dyn DesiredMotion>,
    start: State,
    dt: f64,
    samples: usize,
    max_joint_speed: f64,
}

impl Simulator {
    /// A simulator on the grid `t_k = k dt`, `k = 0..samples-1`, every trial starting at rest
    /// at `q0`. `max_joint_speed` (rad/s) is the runaway limit.
    pub fn new(
        robot: Robot,
        law: FeedbackLaw,
        motion: Arc<dyn DesiredMotion>,
        q0: JointVector,
        dt: f64,
        samples: usize,
        max_joint_speed: f64,
    ) -> Self {
        let ws = Workspace::new(&robot);
        Self {
            robot,
            ws,
            law,
            motion,
            start: State::at_rest(q0),
            dt,
            samples,
            max_joint_speed,
        }
    }

    /// Number of grid samples N per trial.
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// Step size (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    /// The feedback law.
    pub fn feedback(&self) -> &FeedbackLaw {
        &self.law
    }
    /// The start state of every trial.
    pub fn start(&self) -> State {
        self.start
    }

    /// One evaluation of the closed loop at time `t`, state `s` and feedforward `v`.
    #[inline]
    pub fn stage(
        &mut self,
        t: f64,
        s: &State,
        v: Vector2<f64>,
    ) -> Result<StageOutput, DynamicsError> {
        // kinematics: x, J, x-dot = J q-dot
        kinematics::forward_kinematics(&self.robot, &mut self.ws, &s.q);
        let x = self.ws.task_position();
        let xdot = self.ws.task_velocity(&s.qd);
        // desired motion and feedback law (eq. 2)
        let (xd, xd_dot) = self.motion.desired(t);
        let u = self.law.torque(&self.ws, &s.qd, x - xd, xdot - xd_dot, v);
        // dynamics (eq. 1)
        let qdd = dynamics::forward_dynamics(&self.robot, &mut self.ws, &s.qd, &u)?;
        Ok(StageOutput {
            qdd,
            u,
            x,
            xdot,
            xd,
            xd_dot,
        })
    }

    /// One classical RK4 step of length dt from `(t, s)`, with feedforward `v0` at t and `v1`
    /// at t + dt. Returns the new state and the stage evaluated at `(t, s)`.
    #[inline]
    pub fn step(
        &mut self,
        t: f64,
        s: &State,
        v0: Vector2<f64>,
        v1: Vector2<f64>,
    ) -> Result<(State, StageOutput), DynamicsError> {
        let dt = self.dt;
        let vm = 0.5 * (v0 + v1);
        let k1 = self.stage(t, s, v0)?;
        let s2 = State {
            q: s.q.add_scaled(0.5 * dt, &s.qd),
            qd: s.qd.add_scaled(0.5 * dt, &k1.qdd),
        };
        let k2 = self.stage(t + 0.5 * dt, &s2, vm)?;
        let s3 = State {
            q: s.q.add_scaled(0.5 * dt, &s2.qd),
            qd: s.qd.add_scaled(0.5 * dt, &k2.qdd),
        };
        let k3 = self.stage(t + 0.5 * dt, &s3, vm)?;
        let s4 = State {
            q: s.q.add_scaled(dt, &s3.qd),
            qd: s.qd.add_scaled(dt, &k3.qdd),
        };
        let k4 = self.stage(t + dt, &s4, v1)?;
        let mut next = *s;
        let w = dt / 6.0;
        for i in 0..s.dof() {
            next.q[i] += w * (s.qd[i] + 2.0 * s2.qd[i] + 2.0 * s3.qd[i] + s4.qd[i]);
            next.qd[i] += w * (k1.qdd[i] + 2.0 * k2.qdd[i] + 2.0 * k3.qdd[i] + k4.qdd[i]);
        }
        Ok((next, k1))
    }

    /// Runs trial number `trial` with feedforward `v` (one value per grid sample, N) from the
    /// start state, writing every sample into `rec` (which must have N samples and the robot's
    /// number of joints). Stops with an error at the first non-finite or runaway state.
    pub fn run_trial(
        &mut self,
        trial: usize,
        v: &[Vector2<f64>],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        let n = self.samples;
        let dof = self.robot.dof();
        assert_eq!(
            v.len(),
            n,
            "feedforward has {} samples, the grid {n}",
            v.len()
        );
        assert!(
            rec.len() == n && rec.dof == dof,
            "record does not fit the grid"
        );
        rec.trial = trial;
        let mut s = self.start;
        for k in 0..n {
            let t = k as f64 * self.dt;
            let out = if k + 1 < n {
                let (next, out) =
                    self.step(t, &s, v[k], v[k + 1])
                        .map_err(|source| SimError::Dynamics {
                            trial,
                            time: t,
                            source,
                        })?;
                self.check(trial, t + self.dt, &next)?;
                Some((next, out))
            } else {
                None
            };
            let stage = match &out {
                Some((_, o)) => *o,
                None => self
                    .stage(t, &s, v[k])
                    .map_err(|source| SimError::Dynamics {
                        trial,
                        time: t,
                        source,
                    })?,
            };
            // record the sample at t_k
            rec.t[k] = t;
            rec.x[k] = stage.x;
            rec.xd[k] = stage.xd;
            rec.xdot[k] = stage.xdot;
            rec.xd_dot[k] = stage.xd_dot;
            rec.dx[k] = stage.x - stage.xd;
            rec.dx_dot[k] = stage.xdot - stage.xd_dot;
            rec.v[k] = v[k];
            rec.q[k * dof..(k + 1) * dof].copy_from_slice(&s.q);
            rec.qd[k * dof..(k + 1) * dof].copy_from_slice(&s.qd);
            rec.u[k * dof..(k + 1) * dof].copy_from_slice(&stage.u);
            if let Some((next, _)) = out {
                s = next;
            }
        }
        Ok(())
    }

    /// Stops a trial whose state is not finite or whose joints run away.
    fn check(&self, trial: usize, time: f64, s: &State) -> Result<(), SimError> {
        for i in 0..s.dof() {
            for (name, value) in [("q", s.q[i]), ("q-dot", s.qd[i])] {
                if !value.is_finite() {
                    return Err(SimError::NonFinite {
                        trial,
                        time,
                        quantity: format!("{name} of joint {}", i + 1),
                        value,
                    });
                }
            }
            if s.qd[i].abs() > self.max_joint_speed {
                return Err(SimError::Runaway {
                    trial,
                    time,
                    quantity: format!("q-dot of joint {}", i + 1),
                    value: s.qd[i],
                    limit: self.max_joint_speed,
                });
            }
        }
        Ok(())
    }
}
