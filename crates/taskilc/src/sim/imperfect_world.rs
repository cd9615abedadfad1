//! The trial in an imperfect world ([`Realities`]): the controller works on the nominal robot,
//! the plant is the true one with friction and disturbances, and a digital controller reads
//! its sensors at its own rate and holds its torque in between.
//!
//! Per grid interval [t_k, t_k+1]:
//!
//! - **continuous controller**: every RK4 stage evaluates eq. 2 (eq. 26) on the nominal model at
//!   the stage's exact state, then the true robot's dynamics with that torque;
//! - **digital controller** (period T_c = r dt): at t_k with k a multiple of r the sensors are
//!   read ([`Sensor`]), eq. 2 (eq. 26) is evaluated on the nominal model at the (delayed)
//!   reading, and the torque u_j is held until the next sample (zero-order hold); the RK4
//!   stages evaluate the true robot's dynamics only.
//!
//! In both, the plant's torque is `u + τ_f(q̇) + τ_d(t_k)` (friction of the stage's speed, the
//! disturbance held over the grid interval), with saturation applied to u. The record holds the
//! true endpoint (x, Δx) and, for the learning, the controller's view of the task error: the
//! nominal kinematics at the reading (at the exact state for a continuous controller).
//!
//! Every trial starts at rest at q(0) plus the reset error (with contact, moved onto the true
//! paper, where a real pen rests). Allocation-free after construction.

use crate::control::{self, FeedbackLaw};
use crate::kinematics;
use crate::math::random::{Rng, Stream};
use crate::model::{JointVector, State};
use crate::model::{ModelError, Robot};
use crate::record::TrialRecord;
use crate::sim::dispatch::{self, StageFn};
use crate::sim::grid::desired_at;
use crate::sim::kernels::{Kernel, KernelChoice, KernelError};
use crate::sim::rk4::Rk4;
use crate::sim::stage::{ClosedLoop, SimError, SolveError, Stage, TaskSample};
use crate::sim::trial::{Core, record_sample};
use crate::world::Realities;
use crate::world::plant::{Disturbance, Friction};
use crate::world::sensing::Sensor;
use nalgebra::Vector3;

/// The true robot and everything the imperfect world adds, with its preallocated scratch.
#[derive(Debug)]
pub(in crate::sim) struct ImperfectWorld {
    /// The true robot, its robot data and the contact, driven by a given torque.
    plant: ClosedLoop,
    /// The kernel that evaluates it, chosen once.
    kernel: Kernel,
    stage: StageFn,
    friction: Option<Friction>,
    sensor: Option<Sensor>,
    /// Grid steps per controller sample, for a digital controller.
    period: Option<usize>,
    reset_error: f64,
    seed: u64,
    disturbance: Option<Disturbance>,
    /// This trial's disturbance, sample-major.
    table: Vec<f64>,
    held: JointVector,
    tau: JointVector,
    tau_f: JointVector,
    a: JointVector,
    q_read: JointVector,
    qdot_read: JointVector,
    rk4: Rk4<JointVector>,
    u_stage: JointVector,
    u_kernel: JointVector,
}

impl ImperfectWorld {
    /// The imperfect world of `realities` around the `nominal` closed loop, for a grid of `samples`
    /// steps of `dt`. The rate must already be checked ([`Realities::controller_period`]).
    pub(in crate::sim) fn new(
        nominal: &ClosedLoop,
        realities: &Realities,
        dt: f64,
        samples: usize,
    ) -> Result<Self, ModelError> {
        let true_robot = realities.mismatch.apply(&nominal.robot)?;
        let n = true_robot.dof();
        let period = realities.controller_period(dt);
        let z = JointVector::zeros(n);
        // the law is not evaluated (the torque is given); without gravity compensation the
        // kernels keep gravity in the dynamics
        let law = FeedbackLaw {
            gravity_compensation: false,
            ..nominal.law
        };
        let plant = ClosedLoop::new(true_robot, law, nominal.contact);
        let (kernel, dispatch) = dispatch::auto(&plant);
        Ok(Self {
            plant,
            kernel,
            stage: dispatch.stage,
            friction: realities.friction.clone(),
            sensor: period
                .map(|r| Sensor::new(realities.sensing.unwrap_or_default(), r as f64 * dt, n)),
            period,
            reset_error: realities.reset_error_rad,
            seed: realities.seed,
            disturbance: realities.disturbance.clone(),
            table: if realities.disturbance.is_some() {
                vec![0.0; n * samples]
            } else {
                Vec::new()
            },
            held: z,
            tau: z,
            tau_f: z,
            a: z,
            q_read: z,
            qdot_read: z,
            rk4: Rk4::new(z),
            u_stage: z,
            u_kernel: z,
        })
    }

    /// The digital controller's sensor model and its period in grid steps (`None`: a
    /// continuous controller).
    pub(in crate::sim) fn digital(&self) -> Option<(&crate::world::sensing::Sensing, usize)> {
        Some((self.sensor.as_ref()?.model(), self.period?))
    }

    /// The true robot.
    pub(in crate::sim) fn robot(&self) -> &Robot {
        &self.plant.robot
    }

    /// The kernel that evaluates the true robot.
    pub(in crate::sim) fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Evaluates the true robot with the kernel `choice` instead.
    pub(in crate::sim) fn set_kernel(
        &mut self,
        choice: KernelChoice,
    ) -> Result<Kernel, KernelError> {
        let (kernel, dispatch) = dispatch::select(choice, &self.plant)?;
        (self.kernel, self.stage) = (kernel, dispatch.stage);
        Ok(kernel)
    }
}

/// The controller: eq. 2 (with eq. 26's terms under contact, + g(q) with gravity compensation)
/// on the nominal model at the state it is given, saturated. Returns the nominal x and x-dot.
#[allow(clippy::too_many_arguments)]
fn control(
    nominal: &mut ClosedLoop,
    desired: (Vector3<f64>, Vector3<f64>),
    q: &[f64],
    qdot: &[f64],
    v: Vector3<f64>,
    sigma: f64,
    u: &mut [f64],
) -> (Vector3<f64>, Vector3<f64>) {
    let ClosedLoop {
        robot,
        ws,
        law,
        contact,
        solve,
        effort,
        ..
    } = nominal;
    control::command(
        robot,
        ws,
        law,
        contact.as_ref().map(|c| (&c.constraint, c.lambda_d)),
        effort.as_ref(),
        desired,
        (q, qdot),
        (v, sigma),
        (&mut solve.a, &mut solve.gravity),
        u,
    )
}

/// The nominal task position and velocity at a reading (the learning's view).
fn view(nominal: &mut ClosedLoop, q: &[f64], qdot: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    kinematics::forward_kinematics(&nominal.robot, &mut nominal.ws, q);
    (nominal.ws.task_position(), nominal.ws.task_velocity(qdot))
}

/// The disturbance torques of grid sample k (n joints) from a sample-major table; none when the
/// world has no disturbance (an empty table).
fn disturbance_at(table: &[f64], k: usize, n: usize) -> &[f64] {
    if table.is_empty() {
        &[]
    } else {
        &table[k * n..(k + 1) * n]
    }
}

/// The true robot's accelerations under the torque `u + dist + τ_f(q̇)`, with the constraint
/// force under contact, by the plant's kernel.
#[allow(clippy::too_many_arguments)]
fn plant_accel(
    plant: &mut ClosedLoop,
    stage: StageFn,
    friction: Option<&Friction>,
    (tau, tau_f, u_kernel): (&mut JointVector, &mut JointVector, &mut JointVector),
    q: &[f64],
    qdot: &[f64],
    u: &[f64],
    dist: &[f64],
    qddot: &mut [f64],
    sample: bool,
) -> Result<TaskSample, SolveError> {
    tau.copy_from_slice(u);
    if !dist.is_empty() {
        for (t, d) in tau.iter_mut().zip(dist) {
            *t += d;
        }
    }
    if let Some(f) = friction {
        f.torque(qdot, tau_f);
        for (t, f) in tau.iter_mut().zip(tau_f.iter()) {
            *t += f;
        }
    }
    let st = Stage {
        desired: (Vector3::zeros(), Vector3::zeros()),
        q,
        qdot,
        v: Vector3::zeros(),
        sigma: 0.0,
        torque_out: sample,
        input: Some(tau),
    };
    stage(plant, &st, u_kernel, qddot)
}

impl Core {
    /// A trial in the imperfect world of `world`: see the module's documentation.
    pub(in crate::sim) fn run_trial_imperfect(
        &mut self,
        world: &mut ImperfectWorld,
        trial: usize,
        v: &[Vector3<f64>],
        sigma: &[f64],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        let (n, dof, dt) = (self.samples, self.arm.robot.dof(), self.dt);
        self.check_learned(v, sigma);
        self.begin_record(rec, trial, dof, self.arm.contact.map(|c| c.lambda_d));
        if rec.dx_meas.len() != n {
            rec.dx_meas = vec![Vector3::zeros(); n];
            rec.dx_dot_meas = vec![Vector3::zeros(); n];
        }
        // the start: q(0) plus the reset error, at rest, on the true paper
        let mut s = self.start;
        if world.reset_error > 0.0 {
            let mut rng = Rng::new(world.seed, Stream::Reset, trial as u64);
            for i in 0..dof {
                s.q[i] += world.reset_error * rng.normal();
            }
        }
        if let Some(c) = &self.arm.contact {
            c.constraint.project_positions(
                &world.plant.robot,
                &mut world.plant.ws,
                &mut s.q,
                &mut world.a,
                50,
                1e-14,
            );
        }
        if let Some(d) = &world.disturbance {
            d.fill(world.seed, trial, dt, &mut world.table);
        }
        let mut rng = Rng::new(world.seed, Stream::Sensing, trial as u64);
        let mut rng_speed = Rng::new(world.seed, Stream::SpeedSensing, trial as u64);
        if let Some(sensor) = &mut world.sensor {
            sensor.reset();
        }
        let m = self.substeps;
        let h = dt / m as f64;
        for k in 0..n {
            let t = k as f64 * dt;
            rec.q[k * dof..(k + 1) * dof].copy_from_slice(&s.q);
            rec.qdot[k * dof..(k + 1) * dof].copy_from_slice(&s.qdot);
            let desired = self.desired_at(t);
            // the digital controller's sample: read, learn's view, torque to hold
            if let Some(r) = world.period
                && k % r == 0
            {
                let sensor = world
                    .sensor
                    .as_mut()
                    .expect("a digital controller has sensors");
                sensor.read(
                    &s.q,
                    &s.qdot,
                    (&mut rng, &mut rng_speed),
                    &mut world.q_read,
                    &mut world.qdot_read,
                );
                let delayed = sensor.model().delay_samples > 0;
                let (qc, qdc) = sensor.delayed();
                let (qc, qdc) = (*qc, *qdc);
                let (xc, xdc) = control(
                    &mut self.arm,
                    desired,
                    &qc,
                    &qdc,
                    v[k],
                    sigma[k],
                    &mut world.held,
                );
                // the learning's view: this reading (the one the law used, without a delay)
                let (xm, xdm) = if delayed {
                    view(&mut self.arm, &world.q_read, &world.qdot_read)
                } else {
                    (xc, xdc)
                };
                (rec.dx_meas[k], rec.dx_dot_meas[k]) = (xm - desired.0, xdm - desired.1);
            } else if world.period.is_some() {
                // the reading is held, not its error: x_meas = dx_meas + x_d stays constant
                rec.dx_meas[k] = rec.dx_meas[k - 1] + rec.x_d[k - 1] - desired.0;
                rec.dx_dot_meas[k] = rec.dx_dot_meas[k - 1] + rec.xdot_d[k - 1] - desired.1;
            }
            let dist = disturbance_at(&world.table, k, dof);
            // the sample itself: the controller (continuous) and the plant at (t_k, s); the
            // learned signals at substep j interpolated here, not by `grid::learned_at`: at j = m
            // this computes v_k + (v_k+1 - v_k) 1, not v_k+1, and the imperfect world's numbers
            // were made so (one home would change them by a rounding step with substeps)
            let at = |j: usize| {
                let a = j as f64 / m as f64;
                if k + 1 < n {
                    (
                        v[k] + (v[k + 1] - v[k]) * a,
                        sigma[k] + (sigma[k + 1] - sigma[k]) * a,
                    )
                } else {
                    (v[k], sigma[k])
                }
            };
            let dynamics_error = |time, source| SimError::Dynamics {
                trial,
                time,
                source,
            };
            let sample = {
                let ImperfectWorld {
                    plant,
                    stage,
                    friction,
                    period,
                    held,
                    tau,
                    tau_f,
                    rk4,
                    u_stage,
                    u_kernel,
                    ..
                } = world;
                let u: &[f64] = if period.is_some() {
                    held
                } else {
                    let (xm, xdm) = control(
                        &mut self.arm,
                        desired,
                        &s.q,
                        &s.qdot,
                        v[k],
                        sigma[k],
                        u_stage,
                    );
                    (rec.dx_meas[k], rec.dx_dot_meas[k]) = (xm - desired.0, xdm - desired.1);
                    u_stage
                };
                rec.u[k * dof..(k + 1) * dof].copy_from_slice(u);
                plant_accel(
                    plant,
                    *stage,
                    friction.as_ref(),
                    (tau, tau_f, u_kernel),
                    &s.q,
                    &s.qdot,
                    u,
                    dist,
                    rk4.first(),
                    true,
                )
                .map_err(|e| dynamics_error(t, e))?
            };
            // the plant's kernel knows no desired motion: the sample's is this instant's
            let sample = TaskSample {
                x_d: desired.0,
                xdot_d: desired.1,
                ..sample
            };
            record_sample(rec, trial, k, t, &sample, (v[k], sigma[k]))?;
            if k + 1 == n {
                break;
            }
            // integrate to t_k+1 in m RK4 steps of h
            for j in 0..m {
                let tj = t + j as f64 * h;
                self.imperfect_step(world, &mut s, tj, h, (at(j), at(j + 1)), k, j == 0)
                    .map_err(|e| dynamics_error(tj, e))?;
                self.check(trial, tj + h, &s)?;
            }
        }
        Ok(())
    }

    /// One controller sample of the imperfect world from `s`, at controller sample `j` (grid
    /// sample `j r`), as the linearisation sees it (`sim/linearize.rs`): the learning's view of
    /// the error there and the pen's force into `y` = (Δx, Δx-dot, λ) (`dim` coordinates each,
    /// λ with contact), then, unless the trial ends there, the plant integrated to the next
    /// controller sample with the learned signals `now` here and `next` there (interpolated
    /// between by a continuous controller, held by a digital one). The readings are exact: no
    /// noise, quantisation or delay; the disturbance is the table's as filled.
    #[allow(clippy::too_many_arguments)]
    pub(in crate::sim) fn controller_step(
        &mut self,
        world: &mut ImperfectWorld,
        j: usize,
        s: &mut State,
        now: (Vector3<f64>, f64),
        next: (Vector3<f64>, f64),
        y: &mut [f64],
        dim: usize,
    ) -> Result<(), SolveError> {
        let (n, dt, m) = (self.samples, self.dt, self.substeps);
        let dof = s.dof();
        let digital = world.period.is_some();
        let r = world.period.unwrap_or(1);
        let k0 = j * r;
        let desired = self.desired_at(k0 as f64 * dt);
        let out = if digital {
            &mut world.held
        } else {
            &mut world.u_stage
        };
        let (x, xdot) = control(&mut self.arm, desired, &s.q, &s.qdot, now.0, now.1, out);
        for c in 0..dim {
            y[c] = x[c] - desired.0[c];
            y[dim + c] = xdot[c] - desired.1[c];
        }
        if self.arm.contact.is_some() {
            let ImperfectWorld {
                plant,
                stage,
                friction,
                held,
                tau,
                tau_f,
                rk4,
                u_stage,
                u_kernel,
                table,
                ..
            } = world;
            let dist = disturbance_at(table, k0, dof);
            let u: &[f64] = if digital { held } else { u_stage };
            let sample = plant_accel(
                plant,
                *stage,
                friction.as_ref(),
                (tau, tau_f, u_kernel),
                &s.q,
                &s.qdot,
                u,
                dist,
                rk4.first(),
                true,
            )?;
            y[2 * dim] = sample.contact.map_or(0.0, |c| c.lambda);
        }
        let h = dt / m as f64;
        let at = |i: usize| {
            if digital {
                return now;
            }
            let a = i as f64 / m as f64;
            (now.0 + (next.0 - now.0) * a, now.1 + (next.1 - now.1) * a)
        };
        for k in k0..(k0 + r).min(n.saturating_sub(1)) {
            for i in 0..m {
                let t = k as f64 * dt + i as f64 * h;
                self.imperfect_step(world, s, t, h, (at(i), at(i + 1)), k, false)?;
            }
        }
        Ok(())
    }

    /// Fills the disturbance table with trial number `trial`'s, as a trial does at its start.
    pub(in crate::sim) fn fill_disturbance(&self, world: &mut ImperfectWorld, trial: usize) {
        if let Some(d) = &world.disturbance {
            d.fill(world.seed, trial, self.dt, &mut world.table);
        }
    }

    /// One RK4 step of length h from t in the imperfect world; with `first`, the first stage's
    /// accelerations are those of the sample just evaluated.
    #[allow(clippy::too_many_arguments)]
    fn imperfect_step(
        &mut self,
        world: &mut ImperfectWorld,
        s: &mut State,
        t: f64,
        h: f64,
        ((v0, sigma0), (v1, sigma1)): ((Vector3<f64>, f64), (Vector3<f64>, f64)),
        k: usize,
        first: bool,
    ) -> Result<(), SolveError> {
        let n = s.dof();
        let (vm, sigma_m) = (0.5 * (v0 + v1), 0.5 * (sigma0 + sigma1));
        let grid = self.dt;
        let ImperfectWorld {
            plant: true_plant,
            stage: stage_fn,
            friction,
            period,
            held,
            tau,
            tau_f,
            a,
            rk4,
            u_stage,
            u_kernel,
            table,
            ..
        } = world;
        let dist = disturbance_at(table, k, n);
        let Core {
            arm,
            desired,
            motion,
            ..
        } = self;
        let contact = arm.contact;
        let digital = period.is_some();
        // the plant's accelerations at a stage: under the held torque (digital), or the
        // controller's at the stage's exact state (continuous)
        let mut stage = |tt: f64,
                         q: &[f64],
                         qdot: &[f64],
                         (v, sigma): (Vector3<f64>, f64),
                         out: &mut [f64]|
         -> Result<(), SolveError> {
            let u: &[f64] = if digital {
                held
            } else {
                let desired = desired_at(desired, motion.as_ref(), grid, tt);
                control(arm, desired, q, qdot, v, sigma, u_stage);
                u_stage
            };
            plant_accel(
                true_plant,
                *stage_fn,
                friction.as_ref(),
                (tau, tau_f, u_kernel),
                q,
                qdot,
                u,
                dist,
                out,
                false,
            )?;
            Ok(())
        };
        if !first {
            stage(t, &s.q, &s.qdot, (v0, sigma0), rk4.first())?;
        }
        let times = [t + 0.5 * h, t + 0.5 * h, t + h];
        let vs = [(vm, sigma_m), (vm, sigma_m), (v1, sigma1)];
        let mut later =
            |st: usize, q: &JointVector, qdot: &JointVector, qddot: &mut JointVector| {
                stage(times[st], q, qdot, vs[st], qddot)
            };
        rk4.step(n, h, (&mut s.q, &mut s.qdot), &mut later)?;
        if let Some(c) = contact.as_ref().filter(|c| c.project) {
            let p = true_plant;
            c.constraint
                .project_positions(&p.robot, &mut p.ws, &mut s.q, a, 3, 1e-16);
            c.constraint.project_velocities(&p.ws, &mut s.qdot, a);
        }
        Ok(())
    }
}
