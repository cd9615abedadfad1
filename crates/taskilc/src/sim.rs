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
    /// Task-space signals at the evaluation.
    pub task: TaskSample,
}

/// Endpoint and desired motion at one evaluation (m, m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskSample {
    /// Endpoint position x.
    pub x: Vector2<f64>,
    /// Endpoint velocity x-dot.
    pub xdot: Vector2<f64>,
    /// Desired position x_d.
    pub xd: Vector2<f64>,
    /// Desired velocity x_d-dot.
    pub xd_dot: Vector2<f64>,
}

/// Preallocated RK4 stage storage: stage states 2-4, the four accelerations, the torques.
#[derive(Clone, Debug)]
struct Scratch {
    q: [JointVector; 3],
    qd: [JointVector; 3],
    qdd: [JointVector; 4],
    u: JointVector,
    u_first: JointVector,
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
    scratch: Scratch,
}

/// One evaluation of the closed loop: kinematics (x, J) -> desired motion -> feedback law
/// (eq. 2) -> forward dynamics (eq. 1). Writes u and q-ddot; allocation-free.
#[allow(clippy::too_many_arguments)]
#[inline]
fn evaluate(
    robot: &Robot,
    ws: &mut Workspace,
    law: &FeedbackLaw,
    motion: &dyn DesiredMotion,
    t: f64,
    q: &[f64],
    qd: &[f64],
    v: Vector2<f64>,
    u: &mut [f64],
    qdd: &mut [f64],
) -> Result<TaskSample, DynamicsError> {
    // kinematics: x, J, x-dot = J q-dot
    kinematics::forward_kinematics(robot, ws, q);
    let x = ws.task_position();
    let xdot = ws.task_velocity(qd);
    // desired motion and feedback law (eq. 2)
    let (xd, xd_dot) = motion.desired(t);
    law.torque_into(ws, qd, x - xd, xdot - xd_dot, v, u);
    // dynamics (eq. 1)
    dynamics::forward_dynamics_into(robot, ws, qd, u, qdd)?;
    Ok(TaskSample {
        x,
        xdot,
        xd,
        xd_dot,
    })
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
        let z = JointVector::zeros(robot.dof());
        Self {
            robot,
            ws,
            law,
            motion,
            start: State::at_rest(q0),
            dt,
            samples,
            max_joint_speed,
            scratch: Scratch {
                q: [z; 3],
                qd: [z; 3],
                qdd: [z; 4],
                u: z,
                u_first: z,
            },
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
    pub fn stage(
        &mut self,
        t: f64,
        s: &State,
        v: Vector2<f64>,
    ) -> Result<StageOutput, DynamicsError> {
        let n = self.robot.dof();
        let mut out = StageOutput {
            qdd: JointVector::zeros(n),
            u: JointVector::zeros(n),
            task: TaskSample {
                x: Vector2::zeros(),
                xdot: Vector2::zeros(),
                xd: Vector2::zeros(),
                xd_dot: Vector2::zeros(),
            },
        };
        out.task = evaluate(
            &self.robot,
            &mut self.ws,
            &self.law,
            self.motion.as_ref(),
            t,
            &s.q,
            &s.qd,
            v,
            &mut out.u,
            &mut out.qdd,
        )?;
        Ok(out)
    }

    /// One classical RK4 step of length dt, advancing `s` from t to t + dt in place, with
    /// feedforward `v0` at t, `v1` at t + dt and their mean at the half step. Returns the
    /// task signals at `(t, s)`; the torques there are then [`last_torque`](Self::last_torque).
    /// Allocation-free.
    #[inline]
    pub fn step(
        &mut self,
        t: f64,
        s: &mut State,
        v0: Vector2<f64>,
        v1: Vector2<f64>,
    ) -> Result<TaskSample, DynamicsError> {
        let n = s.dof();
        let dt = self.dt;
        let vm = 0.5 * (v0 + v1);
        let Self {
            robot,
            ws,
            law,
            motion,
            scratch: sc,
            ..
        } = self;
        let motion = motion.as_ref();
        // k1 at (t, q, qd)
        let first = evaluate(
            robot,
            ws,
            law,
            motion,
            t,
            &s.q,
            &s.qd,
            v0,
            &mut sc.u_first,
            &mut sc.qdd[0],
        )?;
        // stages 2..4: state = start + h * (derivative of the previous stage)
        let times = [t + 0.5 * dt, t + 0.5 * dt, t + dt];
        let vs = [vm, vm, v1];
        let hs = [0.5 * dt, 0.5 * dt, dt];
        for st in 0..3 {
            for i in 0..n {
                let (qd_prev, qdd_prev) = if st == 0 {
                    (s.qd[i], sc.qdd[0][i])
                } else {
                    (sc.qd[st - 1][i], sc.qdd[st][i])
                };
                sc.q[st][i] = s.q[i] + hs[st] * qd_prev;
                sc.qd[st][i] = s.qd[i] + hs[st] * qdd_prev;
            }
            let (q_st, qd_st) = (&sc.q[st], &sc.qd[st]);
            evaluate(
                robot,
                ws,
                law,
                motion,
                times[st],
                q_st,
                qd_st,
                vs[st],
                &mut sc.u,
                &mut sc.qdd[st + 1],
            )?;
        }
        // combine
        let w = dt / 6.0;
        for i in 0..n {
            s.q[i] += w * (s.qd[i] + 2.0 * sc.qd[0][i] + 2.0 * sc.qd[1][i] + sc.qd[2][i]);
            s.qd[i] += w * (sc.qdd[0][i] + 2.0 * sc.qdd[1][i] + 2.0 * sc.qdd[2][i] + sc.qdd[3][i]);
        }
        Ok(first)
    }

    /// Torques u of eq. 2 at the start of the last [`step`](Self::step) (N m).
    pub fn last_torque(&self) -> &[f64] {
        &self.scratch.u_first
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
            // record the state at t_k before stepping past it
            rec.q[k * dof..(k + 1) * dof].copy_from_slice(&s.q);
            rec.qd[k * dof..(k + 1) * dof].copy_from_slice(&s.qd);
            let dynamics_error = |source| SimError::Dynamics {
                trial,
                time: t,
                source,
            };
            let task = if k + 1 < n {
                let task = self
                    .step(t, &mut s, v[k], v[k + 1])
                    .map_err(dynamics_error)?;
                self.check(trial, t + self.dt, &s)?;
                task
            } else {
                // last sample: evaluate only, nothing to integrate
                let Self {
                    robot,
                    ws,
                    law,
                    motion,
                    scratch: sc,
                    ..
                } = self;
                evaluate(
                    robot,
                    ws,
                    law,
                    motion.as_ref(),
                    t,
                    &s.q,
                    &s.qd,
                    v[k],
                    &mut sc.u_first,
                    &mut sc.qdd[0],
                )
                .map_err(dynamics_error)?
            };
            rec.t[k] = t;
            rec.x[k] = task.x;
            rec.xd[k] = task.xd;
            rec.xdot[k] = task.xdot;
            rec.xd_dot[k] = task.xd_dot;
            rec.dx[k] = task.x - task.xd;
            rec.dx_dot[k] = task.xdot - task.xd_dot;
            rec.v[k] = v[k];
            rec.u[k * dof..(k + 1) * dof].copy_from_slice(&self.scratch.u_first);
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
