//! What every trial loop shares: the simulator's core ([`Core`]: the closed loop, the desired
//! motion on the grid, the start, the step, the runaway limit, the RK4 storage), the start of a
//! trial's record, the recording of a sample, the runaway check and the projection onto the
//! paper.

use crate::dynamics::constraint::PointOnPlane;
use crate::kinematics::RobotData;
use crate::model::{JointVector, Robot, State};
use crate::motion::trajectory::DesiredMotion;
use crate::record::TrialRecord;
use crate::sim::grid::{desired_at, half_step_index};
use crate::sim::rk4::Rk4;
use crate::sim::stage::{ClosedLoop, SimError, TaskSample};
use nalgebra::Vector3;
use std::sync::Arc;

/// Preallocated step storage: RK4's, the torques at the stages and at the sample.
#[derive(Clone, Debug)]
pub(in crate::sim) struct Scratch {
    pub(in crate::sim) rk4: Rk4<JointVector>,
    pub(in crate::sim) u: JointVector,
    pub(in crate::sim) u_first: JointVector,
    /// The torque at a sample, kept while its later substeps overwrite `u_first`.
    pub(in crate::sim) u_sample: JointVector,
}

/// The simulator's core, read by every trial loop: the closed loop the kernels evaluate, the
/// desired motion (and its half-step table), the start state, the grid, the runaway limit, the
/// substeps and the scratch. Its methods live with the loop they serve: the shared ones here,
/// the ideal world's step and trial in `ideal_world.rs` (`step_with`, `substep_with`,
/// `evaluate_with`, `run_trial_with`), the imperfect world's in `imperfect_world.rs`, the
/// lifting pen's in `hybrid.rs`.
#[derive(Debug)]
pub(in crate::sim) struct Core {
    /// Robot, robot data, feedback law, contact: what the kernel evaluates.
    pub(in crate::sim) arm: ClosedLoop,
    pub(in crate::sim) motion: Arc<dyn DesiredMotion>,
    /// x_d and x_d-dot at every half step `i dt / 2`, i = 0..2N-2: the same in every trial, so
    /// computed once (and shared by simulators of one motion and grid,
    /// [`DesiredTable`](crate::sim::DesiredTable)).
    pub(in crate::sim) desired: Arc<[(Vector3<f64>, Vector3<f64>)]>,
    pub(in crate::sim) start: State,
    pub(in crate::sim) dt: f64,
    pub(in crate::sim) samples: usize,
    pub(in crate::sim) max_joint_speed: f64,
    pub(in crate::sim) scratch: Scratch,
    /// RK4 steps per grid interval dt (1: one step of dt).
    pub(in crate::sim) substeps: usize,
}

impl Core {
    /// The start of trial number `trial`'s record: checks that it fits the grid and `dof`
    /// joints, and writes the trial's number, task and commanded contact force.
    #[inline(always)]
    pub(in crate::sim) fn begin_record(
        &self,
        rec: &mut TrialRecord,
        trial: usize,
        dof: usize,
        lambda_d: Option<f64>,
    ) {
        assert!(
            rec.len() == self.samples && rec.dof == dof,
            "record does not fit the grid"
        );
        rec.trial = trial;
        rec.task = self.arm.robot.task();
        rec.lambda_d = lambda_d;
    }

    /// Checks the learned signals: one value per grid sample.
    #[inline(always)]
    pub(in crate::sim) fn check_learned(&self, v: &[Vector3<f64>], sigma: &[f64]) {
        let n = self.samples;
        assert_eq!(
            v.len(),
            n,
            "feedforward has {} samples, the grid {n}",
            v.len()
        );
        assert_eq!(
            sigma.len(),
            n,
            "force correction has {} samples, the grid {n}",
            sigma.len()
        );
    }

    /// x_d and x_d-dot at t.
    #[inline]
    pub(in crate::sim) fn desired_at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        desired_at(&self.desired, self.motion.as_ref(), self.dt, t)
    }

    /// x_d and x_d-dot at t, t + h/2 and t + h (the RK4 stages' times).
    #[inline]
    pub(in crate::sim) fn desired_step(&self, t: f64, h: f64) -> [(Vector3<f64>, Vector3<f64>); 3] {
        [
            self.desired_at(t),
            self.desired_at(t + 0.5 * h),
            self.desired_at(t + h),
        ]
    }

    /// x_d and x_d-dot at grid sample k, half a step later and at sample k + 1: the half-step
    /// table's entries 2k, 2k + 1, 2k + 2 (what [`desired_step`](Self::desired_step) finds).
    #[inline(always)]
    pub(in crate::sim) fn desired_grid_step(&self, k: usize) -> [(Vector3<f64>, Vector3<f64>); 3] {
        debug_assert_eq!(
            half_step_index(self.desired.len(), self.dt, (k as f64 + 0.5) * self.dt),
            Some(2 * k + 1)
        );
        [
            self.desired[2 * k],
            self.desired[2 * k + 1],
            self.desired[2 * k + 2],
        ]
    }

    /// Stops a trial whose state is not finite or whose joints run away.
    pub(in crate::sim) fn check(&self, trial: usize, time: f64, s: &State) -> Result<(), SimError> {
        self.check_joints(s.dof(), trial, time, s)
    }

    /// [`check`](Self::check) of a state of `n` joints (a constant in a fused kernel's trial
    /// loop).
    #[inline(always)]
    pub(in crate::sim) fn check_joints(
        &self,
        n: usize,
        trial: usize,
        time: f64,
        s: &State,
    ) -> Result<(), SimError> {
        for i in 0..n {
            let (q, qdot) = (s.q.slots()[i], s.qdot.slots()[i]);
            // `>`, so that a NaN limit stops nothing
            let too_fast = qdot.abs() > self.max_joint_speed;
            if q.is_finite() && qdot.is_finite() && !too_fast {
                continue;
            }
            return Err(self.stopped(i, trial, time, s));
        }
        Ok(())
    }

    /// Why [`check`](Self::check) stopped the trial at joint `i`, the first that fails it: its q
    /// or q-dot not finite (q named first), else its q-dot beyond the limit.
    #[cold]
    #[inline(never)]
    fn stopped(&self, i: usize, trial: usize, time: f64, s: &State) -> SimError {
        for (name, value) in [("q", s.q[i]), ("q-dot", s.qdot[i])] {
            if !value.is_finite() {
                return SimError::NonFinite {
                    trial,
                    time,
                    quantity: format!("{name} of joint {}", i + 1),
                    value,
                };
            }
        }
        SimError::Runaway {
            trial,
            time,
            quantity: format!("q-dot of joint {}", i + 1),
            value: s.qdot[i],
            limit: self.max_joint_speed,
        }
    }
}

/// Writes the task signals of `sample` at grid sample `k` (time `t`) into `rec`, with the
/// learned signals `(v, σ)` used there; a non-finite contact force stops the trial. Inlined
/// into each trial loop, so that the sample is read from registers, not from the stack it was
/// just written to in pieces (which stalled the lockstep loop's reads).
#[inline(always)]
pub(in crate::sim) fn record_sample(
    rec: &mut TrialRecord,
    trial: usize,
    k: usize,
    t: f64,
    sample: &TaskSample,
    (v, sigma): (Vector3<f64>, f64),
) -> Result<(), SimError> {
    rec.t[k] = t;
    if rec.is_full() {
        rec.x[k] = sample.x;
        rec.x_d[k] = sample.x_d;
        rec.xdot[k] = sample.xdot;
        rec.xdot_d[k] = sample.xdot_d;
        rec.v[k] = v;
        rec.sigma[k] = sigma;
    }
    rec.dx[k] = sample.x - sample.x_d;
    rec.dx_dot[k] = sample.xdot - sample.xdot_d;
    rec.min_joint_height[k] = sample.min_joint_height;
    if let Some(c) = sample.contact {
        if !c.lambda.is_finite() {
            return Err(SimError::NonFinite {
                trial,
                time: t,
                quantity: "contact force lambda".into(),
                value: c.lambda,
            });
        }
        rec.lambda[k] = c.lambda;
        rec.phi[k] = c.phi;
    }
    Ok(())
}

/// Projects q onto φ(q) = 0 (Newton steps along the gradient, minimum norm) and then q-dot onto
/// A q-dot = 0. Allocation-free; `a` is scratch.
pub(in crate::sim) fn project(
    robot: &Robot,
    ws: &mut RobotData,
    c: &PointOnPlane,
    s: &mut State,
    a: &mut [f64],
) {
    // up to three Newton steps, stopping once the pen is within 1e-16 m of the paper
    c.project_positions(robot, ws, &mut s.q, a, 3, 1e-16);
    c.project_velocities(ws, &mut s.qdot, a);
}
