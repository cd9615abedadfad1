//! The trial in the ideal world, the pen on the paper or free: the closed loop of eq. 1 (or
//! eq. 24) under eq. 2 (or eq. 26) evaluated by the kernel `K` at each RK4 stage, the step and
//! the trial loop compiled once per kernel and size.

use crate::model::{JointVector, State};
use crate::record::TrialRecord;
use crate::sim::grid::learned_at;
use crate::sim::kernels::Evaluate;
use crate::sim::rk4::Stages;
use crate::sim::stage::{ClosedLoop, SimError, SolveError, Stage, TaskSample};
use crate::sim::trial::{Core, project, record_sample};
use nalgebra::Vector3;
use std::marker::PhantomData;

/// RK4's later stages by the kernel `K`: the desired motion and the learned signals at each.
struct KernelStages<'a, K> {
    arm: &'a mut ClosedLoop,
    u: &'a mut JointVector,
    desired: [(Vector3<f64>, Vector3<f64>); 3],
    learned: [(Vector3<f64>, f64); 3],
    kernel: PhantomData<K>,
}

impl<K: Evaluate> Stages<JointVector> for KernelStages<'_, K> {
    type Error = SolveError;
    #[inline(always)]
    fn stage(
        &mut self,
        st: usize,
        q: &JointVector,
        qdot: &JointVector,
        qddot: &mut JointVector,
    ) -> Result<(), SolveError> {
        let stage = Stage {
            desired: self.desired[st],
            q,
            qdot,
            v: self.learned[st].0,
            sigma: self.learned[st].1,
            torque_out: false,
            input: None,
        };
        K::evaluate(self.arm, &stage, self.u, qddot).map(|_| ())
    }
}

impl Core {
    /// One RK4 step of length dt from t with the kernel `K`
    /// ([`Simulator::step`](crate::sim::Simulator::step)): one copy per kernel and size.
    #[inline]
    pub(in crate::sim) fn step_with<K: Evaluate>(
        &mut self,
        t: f64,
        s: &mut State,
        first: (Vector3<f64>, f64),
        last: (Vector3<f64>, f64),
    ) -> Result<TaskSample, SolveError> {
        let (dt, d) = (self.dt, self.desired_step(t, self.dt));
        self.substep_with::<K>(d, dt, s, first, last)
    }

    /// One RK4 step of length `h` from t with the kernel `K` (a substep when `h` is a fraction
    /// of the grid's dt), `desired` the desired motion at t, t + h/2 and t + h, the learned
    /// signals `(v0, σ0)` at t and `(v1, σ1)` at t + h (their means at the half step). k1 is
    /// the sample at t: its task signals are returned and its torque kept in `u_first`.
    #[inline(always)]
    pub(in crate::sim) fn substep_with<K: Evaluate>(
        &mut self,
        desired: [(Vector3<f64>, Vector3<f64>); 3],
        h: f64,
        s: &mut State,
        (v0, sigma0): (Vector3<f64>, f64),
        (v1, sigma1): (Vector3<f64>, f64),
    ) -> Result<TaskSample, SolveError> {
        let n = K::joints(s.dof());
        let (vm, sigma_m) = (0.5 * (v0 + v1), 0.5 * (sigma0 + sigma1));
        let Self {
            arm, scratch: sc, ..
        } = self;
        // k1 at (t, q, qdot), with the applied torque for the record
        let stage = Stage {
            desired: desired[0],
            q: &s.q,
            qdot: &s.qdot,
            v: v0,
            sigma: sigma0,
            torque_out: true,
            input: None,
        };
        let first = K::evaluate(arm, &stage, &mut sc.u_first, sc.rk4.first())?;
        // k2..k4 at t + h/2, t + h/2, t + h
        let mut stages = KernelStages::<K> {
            arm,
            u: &mut sc.u,
            desired: [desired[1], desired[1], desired[2]],
            learned: [(vm, sigma_m), (vm, sigma_m), (v1, sigma1)],
            kernel: PhantomData,
        };
        sc.rk4.step(n, h, (&mut s.q, &mut s.qdot), &mut stages)?;
        let arm = stages.arm;
        let ClosedLoop {
            robot,
            ws,
            contact,
            solve,
            ..
        } = arm;
        if let Some(c) = contact.as_ref().filter(|c| c.project) {
            project(robot, ws, &c.constraint, s, &mut solve.a);
        }
        Ok(first)
    }

    /// One evaluation of the closed loop at `(t, s)` with the kernel `K`, without stepping
    /// ([`Simulator::evaluate`](crate::sim::Simulator::evaluate)); its torque is kept in
    /// `u_first`.
    pub(in crate::sim) fn evaluate_with<K: Evaluate>(
        &mut self,
        t: f64,
        s: &State,
        v: Vector3<f64>,
        sigma: f64,
    ) -> Result<TaskSample, SolveError> {
        let desired = self.desired_at(t);
        let Self {
            arm, scratch: sc, ..
        } = self;
        let stage = Stage {
            desired,
            q: &s.q,
            qdot: &s.qdot,
            v,
            sigma,
            torque_out: true,
            input: None,
        };
        K::evaluate(arm, &stage, &mut sc.u_first, sc.rk4.first())
    }

    /// Grid sample k of a trial with the kernel `K`, as [`run_trial_with`](Self::run_trial_with)
    /// takes it from `s` with the learned signals `now` there and `next` at k + 1: the sample's
    /// task signals, then (unless `last`) `s` integrated to k + 1 by the substeps. For the
    /// linearisation (`sim/linearize.rs`), which steps the trial one sample at a time.
    #[inline(always)]
    pub(in crate::sim) fn sample_with<K: Evaluate>(
        &mut self,
        k: usize,
        s: &mut State,
        now: (Vector3<f64>, f64),
        next: (Vector3<f64>, f64),
        last: bool,
    ) -> Result<TaskSample, SolveError> {
        let t = k as f64 * self.dt;
        if last {
            return self.evaluate_with::<K>(t, s, now.0, now.1);
        }
        if self.substeps == 1 {
            let d = self.desired_grid_step(k);
            return self.substep_with::<K>(d, self.dt, s, now, next);
        }
        // as `learned_at` interpolates between the two samples
        let m = self.substeps;
        let h = self.dt / m as f64;
        let at = |j: usize| {
            if j == 0 {
                now
            } else if j == m {
                next
            } else {
                let a = j as f64 / m as f64;
                (now.0 + (next.0 - now.0) * a, now.1 + (next.1 - now.1) * a)
            }
        };
        let mut sample = None;
        for j in 0..m {
            let d = self.desired_step(t + j as f64 * h, h);
            let step = self.substep_with::<K>(d, h, s, at(j), at(j + 1))?;
            sample.get_or_insert(step);
        }
        Ok(sample.expect("at least one substep"))
    }

    /// A trial ([`Simulator::run_trial`](crate::sim::Simulator::run_trial)) with the kernel `K`,
    /// whose steps are then inlined (into each copy of the loop: the portable one, and for some
    /// kernels one compiled for AVX2).
    #[inline(always)]
    pub(in crate::sim) fn run_trial_with<K: Evaluate>(
        &mut self,
        trial: usize,
        v: &[Vector3<f64>],
        sigma: &[f64],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        let n = self.samples;
        let dof = K::joints(self.arm.robot.dof());
        self.check_learned(v, sigma);
        self.begin_record(rec, trial, dof, self.arm.contact.map(|c| c.lambda_d));
        let mut s = self.start;
        for k in 0..n {
            let t = k as f64 * self.dt;
            // record the state at t_k before stepping past it
            if !rec.q.is_empty() {
                rec.q[k * dof..(k + 1) * dof].copy_from_slice(&s.q.slots()[..dof]);
            }
            rec.qdot[k * dof..(k + 1) * dof].copy_from_slice(&s.qdot.slots()[..dof]);
            let dynamics_error = |source| SimError::Dynamics {
                trial,
                time: t,
                source,
            };
            let sample = if k + 1 < n && self.substeps == 1 {
                let d = self.desired_grid_step(k);
                let (from, to) = ((v[k], sigma[k]), (v[k + 1], sigma[k + 1]));
                let sample = self
                    .substep_with::<K>(d, self.dt, &mut s, from, to)
                    .map_err(dynamics_error)?;
                self.check_joints(dof, trial, t + self.dt, &s)?;
                sample
            } else if k + 1 < n {
                // m substeps of dt / m, v and σ linearly interpolated between the samples
                let m = self.substeps;
                let h = self.dt / m as f64;
                let at = |j: usize| learned_at(v, sigma, k, j, m);
                let mut sample = None;
                for j in 0..m {
                    let tj = t + j as f64 * h;
                    let d = self.desired_step(tj, h);
                    let step = self
                        .substep_with::<K>(d, h, &mut s, at(j), at(j + 1))
                        .map_err(|source| SimError::Dynamics {
                            trial,
                            time: tj,
                            source,
                        })?;
                    if j == 0 {
                        sample = Some(step);
                        self.scratch.u_sample = self.scratch.u_first;
                    } else {
                        // checked after every substep but the first
                        self.check_joints(dof, trial, tj + h, &s)?;
                    }
                }
                self.scratch.u_first = self.scratch.u_sample;
                sample.expect("at least one substep")
            } else {
                // last sample: evaluate only, nothing to integrate
                self.evaluate_with::<K>(t, &s, v[k], sigma[k])
                    .map_err(dynamics_error)?
            };
            record_sample(rec, trial, k, t, &sample, (v[k], sigma[k]))?;
            rec.u[k * dof..(k + 1) * dof].copy_from_slice(&self.scratch.u_first.slots()[..dof]);
        }
        Ok(())
    }
}
