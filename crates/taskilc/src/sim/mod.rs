//! Trial simulator: the closed loop of eq. 1 (free endpoint) or eq. 24 (pen held on the paper)
//! with the feedback law of eq. 2 or eq. 26, integrated by classical fourth-order Runge-Kutta on
//! the trial's fixed time grid.
//!
//! Each step reads as the pipeline: kinematics (x, J) -> desired motion -> feedback law u ->
//! dynamics (H, h) -> [constraint solve for λ] -> q-ddot. The learned signals v_n and σ_n are
//! given on the grid; at the half step each is the mean of its two neighbours (linear
//! interpolation). The step does not allocate.
//!
//! One evaluation of that pipeline is a *kernel* (see [Kernels](#kernels)): the modular path
//! through [`kinematics`](crate::kinematics), [`dynamics`](crate::dynamics) and
//! [`constraint`](crate::dynamics::constraint), or one of the fused kernels that do the same in one pass
//! over stack arrays for a planar chain, a turntable carrying a planar chain, or any spatial
//! chain of up to seven joints. The kernel is chosen once, when the simulator is built
//! ([`KernelChoice`], [`Simulator::kernel`]); the RK4 step is compiled once per kernel and size.
//!
//! # Kernels
//!
//! | kernel | serves | sizes |
//! |---|---|---|
//! | [`Kernel::Modular`] | every robot, contact and feedback law | 1..=[`MAX_DOF`](crate::MAX_DOF) |
//! | [`Kernel::Planar`] | [`Robot::is_planar_z`], no contact, no gravity compensation | 2..=8 |
//! | [`Kernel::Turntable`] | [`Robot::is_turntable`], no contact or a plane of normal +z | 2..=7 |
//! | [`Kernel::Spatial`] | every robot and contact | 1..=7 |
//!
//! [`KernelChoice::Auto`] takes the first that serves, in the order planar, turntable, spatial
//! (for chains not in the x-y plane), modular.

mod hybrid;
pub use hybrid::{PenEvent, pen_metrics};
mod kernels;
pub mod lockstep;
mod real;
pub mod step_size;

pub use kernels::{Kernel, KernelChoice, KernelError};
pub use lockstep::LockstepKey;

use crate::control::FeedbackLaw;
use crate::dynamics::DynamicsError;
use crate::dynamics::constraint::{ConstraintError, ContactState, PointOnPlane, Stabilization};
use crate::kinematics::Workspace;
use crate::model::Robot;
use crate::model::{JointVector, State};
use crate::motion::trajectory::DesiredMotion;
use crate::record::TrialRecord;
use kernels::{Dispatch, Evaluate, Plant, Solve};
use nalgebra::Vector3;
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
        source: SolveError,
    },
}

/// Why one evaluation of the closed loop failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The free dynamics.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The constraint solve.
    #[error(transparent)]
    Constraint(#[from] ConstraintError),
}

/// The pen held on the paper: the constraint, its stabilisation, the commanded force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The holonomic constraint (eq. 25 for the paper z = 0).
    pub constraint: PointOnPlane,
    /// Drift stabilisation.
    pub stabilization: Stabilization,
    /// Desired contact force λ_d (N), positive: the pen presses on the paper (eq. 26).
    pub lambda_d: f64,
    /// Project q and q-dot back onto the constraint after every step (Euclidean, one or more
    /// Newton steps for q): on top of the stabilisation, keeps φ at round-off level.
    pub project: bool,
}

/// Endpoint and desired motion at one evaluation (m, m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskSample {
    /// Endpoint position x.
    pub x: Vector3<f64>,
    /// Endpoint velocity x-dot.
    pub xdot: Vector3<f64>,
    /// Desired position x_d.
    pub x_d: Vector3<f64>,
    /// Desired velocity x_d-dot.
    pub xdot_d: Vector3<f64>,
    /// Contact force and constraint value, for constrained experiments.
    pub contact: Option<ContactState>,
    /// Lowest height above the contact plane of joints 2..n (m); infinite without contact.
    pub min_joint_height: f64,
}

/// Preallocated RK4 stage storage: stage states 2-4, the four accelerations, the torques.
#[derive(Clone, Debug)]
struct Scratch {
    q: [JointVector; 3],
    qdot: [JointVector; 3],
    qddot: [JointVector; 4],
    u: JointVector,
    u_first: JointVector,
    /// The torque at a sample, kept while its later substeps overwrite `u_first`.
    u_sample: JointVector,
}

/// A simulator's desired motion at every half step of its grid ([`Simulator::desired_table`]),
/// for simulators of the same motion on the same grid to share rather than each compute
/// ([`Simulator::new_sharing`]): the cases of a sweep that differ only in their gains and
/// learning, say. Cheap to clone.
#[derive(Clone, Debug)]
pub struct DesiredTable {
    points: Arc<[(Vector3<f64>, Vector3<f64>)]>,
    dt_bits: u64,
}

impl DesiredTable {
    /// Whether this is the table of a grid of `samples` samples `dt` apart.
    pub fn fits(&self, dt: f64, samples: usize) -> bool {
        self.dt_bits == dt.to_bits() && self.points.len() == (2 * samples).saturating_sub(1)
    }

    /// The memory its points take (bytes), shared by every holder.
    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(&*self.points)
    }
}

/// What [`Simulator::new_sharing`] simulates: the robot, its feedback law, the desired motion,
/// the contact and q(0).
pub type SimulatorArm = (
    Robot,
    FeedbackLaw,
    Arc<dyn DesiredMotion>,
    Option<Contact>,
    JointVector,
);

/// Integrates trials of one experiment. Owns its robot copy and workspace.
#[derive(Debug)]
pub struct Simulator {
    /// Robot, workspace, feedback law, contact: what the kernel evaluates.
    plant: Plant,
    motion: Arc<dyn DesiredMotion>,
    /// x_d and x_d-dot at every half step `i dt / 2`, i = 0..2N-2: the same in every trial, so
    /// computed once (and shared by simulators of one motion and grid, [`DesiredTable`]).
    desired: Arc<[(Vector3<f64>, Vector3<f64>)]>,
    start: State,
    dt: f64,
    samples: usize,
    max_joint_speed: f64,
    scratch: Scratch,
    /// The kernel chosen when the simulator was built, and the step, evaluation and trial loop
    /// compiled for it.
    kernel: Kernel,
    dispatch: Dispatch,
    /// RK4 steps per grid interval dt (1: one step of dt).
    substeps: usize,
    /// The imperfect world, when the experiment is not ideal.
    real: Option<real::Reality>,
    /// The pen's unilateral contact with its phase schedule, when it lifts between strokes.
    hybrid: Option<hybrid::Hybrid>,
}

/// What one closed-loop evaluation reads besides the robot, the law and the contact: the
/// desired motion `(x_d, x_d-dot)`, the state, the learned v and σ at that instant, and whether
/// the applied torque is wanted (the recorded stage).
#[derive(Clone, Copy)]
struct Stage<'a> {
    desired: (Vector3<f64>, Vector3<f64>),
    q: &'a [f64],
    qdot: &'a [f64],
    v: Vector3<f64>,
    sigma: f64,
    torque_out: bool,
    /// The applied torque, when it is given rather than computed by the feedback law: the
    /// plant of an imperfect world, driven by its controller's (held) torque, friction and
    /// disturbances (N m).
    input: Option<&'a [f64]>,
}

impl Simulator {
    /// A simulator on the grid `t_k = k dt`, `k = 0..samples-1`, every trial starting at rest
    /// at `q0`. `max_joint_speed` (rad/s) is the runaway limit; `contact` holds the pen on the
    /// paper. The kernel is [`KernelChoice::Auto`]'s; see [`with_kernel`](Self::with_kernel).
    ///
    /// A building block: it trusts its arguments and allocates a table of `2 samples` desired
    /// points. [`Experiment::learner`](crate::Experiment::learner) builds one after
    /// [`Experiment::validate`](crate::Experiment::validate) has checked the grid and its caps.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: Robot,
        law: FeedbackLaw,
        motion: Arc<dyn DesiredMotion>,
        contact: Option<Contact>,
        q0: JointVector,
        dt: f64,
        samples: usize,
        max_joint_speed: f64,
    ) -> Self {
        let (arm, grid) = ((robot, law, motion, contact, q0), (dt, samples));
        Self::new_sharing(arm, grid, max_joint_speed, None)
    }

    /// [`new`](Self::new) (its arguments grouped: robot, law, motion, contact, q(0); dt,
    /// samples) with the desired table of a simulator of the same `motion` on the same grid,
    /// rather than computing it again: the caller vouches that `table` is the motion's (a table
    /// of another grid is not used, [`DesiredTable::fits`]; one of another motion on this grid
    /// cannot be told apart and would be tracked instead). `None`: computed, as `new` does.
    pub fn new_sharing(
        (robot, law, motion, contact, q0): SimulatorArm,
        (dt, samples): (f64, usize),
        max_joint_speed: f64,
        table: Option<&DesiredTable>,
    ) -> Self {
        let desired = match table.filter(|t| t.fits(dt, samples)) {
            Some(t) => t.points.clone(),
            None => (0..(2 * samples).saturating_sub(1))
                .map(|i| motion.desired(i as f64 * (0.5 * dt)))
                .collect(),
        };
        let ws = Workspace::new(&robot);
        let z = JointVector::zeros(robot.dof());
        let plant = Plant {
            robot,
            ws,
            law,
            contact,
            pressing: None,
            solve: Solve {
                gravity: z,
                zero: z,
                a: z,
                y: z,
            },
            effort: None,
        };
        let (kernel, dispatch) = kernels::auto(&plant);
        Self {
            plant,
            motion,
            desired,
            start: State::at_rest(q0),
            dt,
            samples,
            max_joint_speed,
            scratch: Scratch {
                q: [z; 3],
                qdot: [z; 3],
                qddot: [z; 4],
                u: z,
                u_first: z,
                u_sample: z,
            },
            substeps: 1,
            kernel,
            dispatch,
            real: None,
            hybrid: None,
        }
    }

    /// This simulator's desired table, to share ([`new_sharing`](Self::new_sharing)).
    pub fn desired_table(&self) -> DesiredTable {
        DesiredTable {
            points: self.desired.clone(),
            dt_bits: self.dt.to_bits(),
        }
    }

    /// Simulates the imperfect world of `realities` (the ideal world for the default): the
    /// plant becomes the true robot of [`Mismatch::apply`](crate::world::plant::Mismatch::apply), with
    /// friction and disturbances, and the controller digital if it reads sensors or has a
    /// rate. The rate must give a whole number of grid steps per controller period
    /// ([`Realities::controller_period`](crate::world::Realities::controller_period); the
    /// experiment's validation checks it). Trials then take the general path, whatever
    /// [`kernel`](Self::kernel) reports; [`step`](Self::step) and
    /// [`evaluate`](Self::evaluate) remain the ideal closed loop.
    pub fn set_realities(
        &mut self,
        realities: &crate::world::Realities,
    ) -> Result<(), crate::model::ModelError> {
        self.real = if realities.is_ideal() {
            None
        } else {
            Some(real::Reality::new(
                &self.plant,
                realities,
                self.dt,
                self.samples,
            )?)
        };
        Ok(())
    }

    /// The true robot of an imperfect world (the nominal one in the ideal world).
    pub fn true_robot(&self) -> &Robot {
        self.real.as_ref().map_or(&self.plant.robot, |r| r.robot())
    }

    /// The kernel that evaluates the true robot of an imperfect world (chosen once, as
    /// [`kernel`](Self::kernel) is for the closed loop), or `None` in the ideal world.
    pub fn true_kernel(&self) -> Option<Kernel> {
        self.real.as_ref().map(|r| r.kernel())
    }

    /// Evaluates the true robot of an imperfect world with the kernel `choice` (for checking
    /// the fused kernels against the modular path there too); refused in the ideal world or
    /// when the kernel cannot serve the true robot.
    pub fn set_true_kernel(&mut self, choice: KernelChoice) -> Result<Kernel, KernelError> {
        match &mut self.real {
            Some(r) => r.set_kernel(choice),
            None => Err(KernelError::Unsupported {
                kernel: choice,
                reason: "the world is ideal: there is no true robot apart from the model",
            }),
        }
    }

    /// True when trials run in an imperfect world ([`set_realities`](Self::set_realities)).
    pub fn is_real(&self) -> bool {
        self.real.is_some()
    }

    /// Whether a trial reads its record back as it runs (an imperfect world's held readings, a
    /// lifting pen's phases), so that it needs every signal: not a
    /// [`TrialRecord::for_metrics`].
    pub(crate) fn reads_record_back(&self) -> bool {
        self.real.is_some() || self.hybrid.is_some()
    }

    /// The same simulator with the kernel `choice` (for checking one kernel against another, or
    /// timing them). A kernel that cannot serve this robot, contact or feedback law, or has no
    /// instance for its number of joints, is refused.
    pub fn with_kernel(mut self, choice: KernelChoice) -> Result<Self, KernelError> {
        self.set_kernel(choice)?;
        Ok(self)
    }

    /// Switches to the kernel `choice` and returns the kernel now used; on error the kernel is
    /// left as it was. See [`with_kernel`](Self::with_kernel).
    pub fn set_kernel(&mut self, choice: KernelChoice) -> Result<Kernel, KernelError> {
        let (kernel, dispatch) = kernels::select(choice, &self.plant)?;
        (self.kernel, self.dispatch) = (kernel, dispatch);
        Ok(kernel)
    }

    /// Saturates the actuators: the applied torque of joint i (gravity compensation included)
    /// is clamped to ±`effort[i]` (N m; infinity for none), or not at all for `None`. The
    /// kernel is chosen again ([`KernelChoice::Auto`]: the modular path saturates, the fused
    /// ones do not).
    pub fn set_torque_limits(&mut self, effort: Option<JointVector>) {
        self.plant.effort = effort;
        (self.kernel, self.dispatch) = kernels::auto(&self.plant);
    }

    /// The torque limits of [`set_torque_limits`](Self::set_torque_limits).
    pub fn torque_limits(&self) -> Option<&JointVector> {
        self.plant.effort.as_ref()
    }

    /// The kernel that evaluates the closed loop, with its number of joints.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Number of grid samples N per trial.
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// Step size (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// RK4 steps per grid interval in [`run_trial`](Self::run_trial) (1 by default).
    pub fn substeps(&self) -> usize {
        self.substeps
    }
    /// Integrates each grid interval dt by `substeps` RK4 steps of dt / substeps (at least 1),
    /// the learned signals linearly interpolated between the samples; the record stays on the
    /// grid. One substep is exactly the plain step.
    pub fn set_substeps(&mut self, substeps: usize) {
        self.substeps = substeps.max(1);
    }
    /// The desired motion.
    pub fn motion(&self) -> &dyn DesiredMotion {
        self.motion.as_ref()
    }
    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.plant.robot
    }
    /// The feedback law.
    pub fn feedback(&self) -> &FeedbackLaw {
        &self.plant.law
    }
    /// Makes the contact unilateral, with a phase schedule (the pen down at each grid sample,
    /// from the path's `pen_down`): the pen flies where the schedule lifts it (see
    /// `sim/hybrid.rs`). Needs the contact the simulator was built with; returns whether there
    /// was one.
    pub fn set_pen_schedule(&mut self, schedule: Vec<bool>) -> bool {
        let Some(contact) = self.plant.contact else {
            return false;
        };
        assert_eq!(schedule.len(), self.samples, "one phase per grid sample");
        let dof = self.plant.robot.dof();
        self.hybrid = Some(hybrid::Hybrid::new(contact, schedule, dof));
        true
    }

    /// What the pen did in the last trial (touch-downs and lift-offs), with a phase schedule.
    pub fn pen_events(&self) -> &[PenEvent] {
        self.hybrid.as_ref().map_or(&[], |h| h.events())
    }

    /// The contact, if the pen is held on the paper.
    pub fn contact(&self) -> Option<&Contact> {
        self.plant.contact.as_ref()
    }
    /// The start state of every trial.
    pub fn start(&self) -> State {
        self.start
    }

    /// x_d and x_d-dot at t: from the half-step table when t is on it, else computed.
    #[inline]
    fn desired_at(
        table: &[(Vector3<f64>, Vector3<f64>)],
        motion: &dyn DesiredMotion,
        dt: f64,
        t: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        match half_step_index(table.len(), dt, t) {
            Some(i) => table[i],
            None => motion.desired(t),
        }
    }

    /// One classical RK4 step of length dt, advancing `s` from t to t + dt in place, with the
    /// learned signals `(v0, σ0)` at t, `(v1, σ1)` at t + dt and their means at the half step.
    /// Returns the task signals at `(t, s)`; the torques there are then
    /// [`last_torque`](Self::last_torque). Allocation-free.
    #[inline]
    pub fn step(
        &mut self,
        t: f64,
        s: &mut State,
        first: (Vector3<f64>, f64),
        last: (Vector3<f64>, f64),
    ) -> Result<TaskSample, SolveError> {
        let step = self.dispatch.step;
        step(self, t, s, first, last)
    }

    /// [`step`](Self::step) with the kernel `K`: one copy per kernel and size, chosen once.
    #[inline]
    fn step_with<K: Evaluate>(
        &mut self,
        t: f64,
        s: &mut State,
        first: (Vector3<f64>, f64),
        last: (Vector3<f64>, f64),
    ) -> Result<TaskSample, SolveError> {
        let (dt, d) = (self.dt, self.desired_step(t, self.dt));
        self.substep_with::<K>(d, dt, s, first, last)
    }

    /// x_d and x_d-dot at t, t + h/2 and t + h (the RK4 stages' times).
    #[inline]
    fn desired_step(&self, t: f64, h: f64) -> [(Vector3<f64>, Vector3<f64>); 3] {
        let d = |t: f64| Self::desired_at(&self.desired, self.motion.as_ref(), self.dt, t);
        [d(t), d(t + 0.5 * h), d(t + h)]
    }

    /// x_d and x_d-dot at grid sample k, half a step later and at sample k + 1: the half-step
    /// table's entries 2k, 2k + 1, 2k + 2 (what [`desired_step`](Self::desired_step) finds).
    #[inline(always)]
    fn desired_grid_step(&self, k: usize) -> [(Vector3<f64>, Vector3<f64>); 3] {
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

    /// One RK4 step of length `dt` from t with the kernel `K` (the body of
    /// [`step`](Self::step); a substep when `dt` is a fraction of the grid's), `desired` the
    /// desired motion at t, t + dt/2 and t + dt.
    #[inline(always)]
    fn substep_with<K: Evaluate>(
        &mut self,
        desired: [(Vector3<f64>, Vector3<f64>); 3],
        dt: f64,
        s: &mut State,
        (v0, sigma0): (Vector3<f64>, f64),
        (v1, sigma1): (Vector3<f64>, f64),
    ) -> Result<TaskSample, SolveError> {
        let n = K::joints(s.dof());
        let (vm, sigma_m) = (0.5 * (v0 + v1), 0.5 * (sigma0 + sigma1));
        let Self {
            plant, scratch: sc, ..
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
        let first = K::evaluate(plant, &stage, &mut sc.u_first, &mut sc.qddot[0])?;
        // stages 2..4: state = start + h * (derivative of the previous stage)
        let stage_desired = [desired[1], desired[1], desired[2]];
        let vs = [(vm, sigma_m), (vm, sigma_m), (v1, sigma1)];
        let hs = [0.5 * dt, 0.5 * dt, dt];
        for st in 0..3 {
            let (qs, qdots, qddots) = (&mut sc.q, &mut sc.qdot, &mut sc.qddot);
            for i in 0..n {
                let (qd_prev, qdd_prev) = if st == 0 {
                    (s.qdot.slots()[i], qddots[0].slots()[i])
                } else {
                    (qdots[st - 1].slots()[i], qddots[st].slots()[i])
                };
                qs[st].slots_mut()[i] = s.q.slots()[i] + hs[st] * qd_prev;
                qdots[st].slots_mut()[i] = s.qdot.slots()[i] + hs[st] * qdd_prev;
            }
            let stage = Stage {
                desired: stage_desired[st],
                q: &qs[st],
                qdot: &qdots[st],
                v: vs[st].0,
                sigma: vs[st].1,
                torque_out: false,
                input: None,
            };
            K::evaluate(plant, &stage, &mut sc.u, &mut qddots[st + 1])?;
        }
        // combine
        let w = dt / 6.0;
        let (qdot, qddot) = (&sc.qdot, &sc.qddot);
        for i in 0..n {
            let qdot_i = s.qdot.slots()[i];
            s.q.slots_mut()[i] += w
                * (qdot_i
                    + 2.0 * qdot[0].slots()[i]
                    + 2.0 * qdot[1].slots()[i]
                    + qdot[2].slots()[i]);
            s.qdot.slots_mut()[i] += w
                * (qddot[0].slots()[i]
                    + 2.0 * qddot[1].slots()[i]
                    + 2.0 * qddot[2].slots()[i]
                    + qddot[3].slots()[i]);
        }
        let Plant {
            robot,
            ws,
            contact,
            solve,
            ..
        } = plant;
        if let Some(c) = contact.as_ref().filter(|c| c.project) {
            project(robot, ws, &c.constraint, s, &mut solve.a);
        }
        Ok(first)
    }

    /// One evaluation of the closed loop without stepping: the sample at `(t, s)`.
    pub fn evaluate(
        &mut self,
        t: f64,
        s: &State,
        v: Vector3<f64>,
        sigma: f64,
    ) -> Result<TaskSample, SolveError> {
        let evaluate = self.dispatch.evaluate;
        evaluate(self, t, s, v, sigma)
    }

    /// [`evaluate`](Self::evaluate) with the kernel `K`.
    fn evaluate_with<K: Evaluate>(
        &mut self,
        t: f64,
        s: &State,
        v: Vector3<f64>,
        sigma: f64,
    ) -> Result<TaskSample, SolveError> {
        let Self {
            plant,
            motion,
            desired,
            scratch: sc,
            dt,
            ..
        } = self;
        let stage = Stage {
            desired: Self::desired_at(desired, motion.as_ref(), *dt, t),
            q: &s.q,
            qdot: &s.qdot,
            v,
            sigma,
            torque_out: true,
            input: None,
        };
        K::evaluate(plant, &stage, &mut sc.u_first, &mut sc.qddot[0])
    }

    /// Torques u at the start of the last [`step`](Self::step) or [`evaluate`](Self::evaluate)
    /// (N m).
    pub fn last_torque(&self) -> &[f64] {
        &self.scratch.u_first
    }

    /// Runs trial number `trial` with the learned signals `v` (N) and `sigma` (N), one value per
    /// grid sample, from the start state, writing every sample into `rec` (which must have N
    /// samples and the robot's number of joints; a [`TrialRecord::for_metrics`] only in the ideal
    /// world with the pen on the paper). Stops with an error at the first non-finite
    /// or runaway state.
    pub fn run_trial(
        &mut self,
        trial: usize,
        v: &[Vector3<f64>],
        sigma: &[f64],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        assert!(
            rec.is_full() || !self.reads_record_back(),
            "a metrics-only record serves the ideal world with the pen on the paper"
        );
        if self.real.is_some() {
            return self.run_trial_real(trial, v, sigma, rec);
        }
        if let Some(mut h) = self.hybrid.take() {
            let result = self.run_trial_hybrid(&mut h, trial, v, sigma, rec);
            // the plant as the schedule starts, whether or not the trial finished
            self.plant.contact = Some(h.contact);
            self.plant.pressing = None;
            self.hybrid = Some(h);
            return result;
        }
        let run_trial = self.dispatch.run_trial;
        run_trial(self, trial, v, sigma, rec)
    }

    /// [`run_trial`](Self::run_trial) with the kernel `K`, whose steps are then inlined (into
    /// each copy of the loop: the portable one, and for some kernels one compiled for AVX2).
    #[inline(always)]
    pub(in crate::sim) fn run_trial_with<K: Evaluate>(
        &mut self,
        trial: usize,
        v: &[Vector3<f64>],
        sigma: &[f64],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        let n = self.samples;
        let dof = K::joints(self.plant.robot.dof());
        assert_eq!(
            v.len(),
            n,
            "feedforward has {} samples, the grid {n}",
            v.len()
        );
        assert_eq!(
            sigma.len(),
            n,
            "force feedforward has {} samples, the grid {n}",
            sigma.len()
        );
        assert!(
            rec.len() == n && rec.dof == dof,
            "record does not fit the grid"
        );
        rec.trial = trial;
        rec.task = self.plant.robot.task();
        rec.lambda_d = self.plant.contact.map(|c| c.lambda_d);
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

    /// Stops a trial whose state is not finite or whose joints run away.
    fn check(&self, trial: usize, time: f64, s: &State) -> Result<(), SimError> {
        self.check_joints(s.dof(), trial, time, s)
    }

    /// [`check`](Self::check) of a state of `n` joints (a constant in a fused kernel's trial
    /// loop).
    #[inline(always)]
    fn check_joints(&self, n: usize, trial: usize, time: f64, s: &State) -> Result<(), SimError> {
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

/// The learned signals (v, σ) at substep j of m between grid samples k and k + 1, linearly
/// interpolated (the samples themselves at j = 0 and j = m).
#[inline(always)]
fn learned_at(
    v: &[Vector3<f64>],
    sigma: &[f64],
    k: usize,
    j: usize,
    m: usize,
) -> (Vector3<f64>, f64) {
    if j == 0 {
        (v[k], sigma[k])
    } else if j == m {
        (v[k + 1], sigma[k + 1])
    } else {
        let a = j as f64 / m as f64;
        (
            v[k] + (v[k + 1] - v[k]) * a,
            sigma[k] + (sigma[k + 1] - sigma[k]) * a,
        )
    }
}

/// The entry of a half-step table of `len` entries (time `i dt / 2`) at t, if t is on it.
#[inline(always)]
fn half_step_index(len: usize, dt: f64, t: f64) -> Option<usize> {
    let i = (2.0 * t / dt).round();
    (i >= 0.0 && (i as usize) < len && (2.0 * t / dt - i).abs() < 1e-6).then_some(i as usize)
}

/// Writes the task signals of `sample` at grid sample `k` (time `t`) into `rec`, with the
/// learned signals `(v, σ)` used there; a non-finite contact force stops the trial. Inlined
/// into each trial loop, so that the sample is read from registers, not from the stack it was
/// just written to in pieces (which stalled the lockstep loop's reads).
#[inline(always)]
fn record_sample(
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
fn project(robot: &Robot, ws: &mut Workspace, c: &PointOnPlane, s: &mut State, a: &mut [f64]) {
    // up to three Newton steps, stopping once the pen is within 1e-16 m of the paper
    c.project_positions(robot, ws, &mut s.q, a, 3, 1e-16);
    c.project_velocities(ws, &mut s.qdot, a);
}
