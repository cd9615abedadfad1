//! The simulator of one experiment's trials ([`Simulator`]), built once from its setup
//! ([`SimulatorSetup`]): the kernel is chosen and compiled for the robot, and each trial runs in
//! the loop of its world (ideal, imperfect, or with a pen that lifts between strokes).

use crate::control::FeedbackLaw;
use crate::model::{JointVector, ModelError, Robot, State};
use crate::motion::trajectory::DesiredMotion;
use crate::record::TrialRecord;
use crate::sim::dispatch::{Dispatch, auto, select};
use crate::sim::grid::DesiredTable;
use crate::sim::hybrid::{Hybrid, PenEvent};
use crate::sim::imperfect_world::ImperfectWorld;
use crate::sim::kernels::{Kernel, KernelChoice, KernelError};
use crate::sim::rk4::Rk4;
use crate::sim::stage::{ClosedLoop, Contact, SimError, SolveError, TaskSample};
use crate::sim::trial::{Core, Scratch};
use crate::world::Realities;
use nalgebra::Vector3;
use std::sync::Arc;

/// What a [`Simulator`] simulates and how: the robot under its feedback law following the
/// desired motion from q(0) at rest, on the grid `t_k = k dt`, `k = 0..samples-1`, with the pen
/// held on the paper by `contact`, and the rest as [`SimulatorSetup::new`] leaves it unless
/// set: no runaway limit, one RK4 step per grid interval, no saturation, the ideal world, the
/// pen on the paper throughout, the desired motion computed.
#[derive(Clone, Debug)]
pub struct SimulatorSetup {
    /// The robot the controller models (and, in the ideal world, the one simulated).
    pub robot: Robot,
    /// The feedback law of eq. 2 (eq. 26 with contact).
    pub law: FeedbackLaw,
    /// The desired motion x_d(t).
    pub motion: Arc<dyn DesiredMotion>,
    /// The pen held on the paper, for constrained experiments.
    pub contact: Option<Contact>,
    /// The start posture of every trial (rad), at rest.
    pub q0: JointVector,
    /// The grid step (s).
    pub dt: f64,
    /// The grid samples per trial.
    pub samples: usize,
    /// The runaway limit on any joint speed (rad/s): a trial stops where one exceeds it.
    pub max_joint_speed: f64,
    /// RK4 steps per grid interval (at least 1): each interval dt is integrated by that many
    /// steps of dt / substeps, the learned signals linearly interpolated between the samples;
    /// the record stays on the grid.
    pub substeps: usize,
    /// Actuator saturation: the applied torque of joint i (gravity compensation included) is
    /// clamped to ±`torque_limits[i]` (N m; infinity for none). The modular kernel saturates,
    /// the fused ones do not ([`KernelChoice::Auto`] takes it then).
    pub torque_limits: Option<JointVector>,
    /// The imperfect world (the ideal world by default): the plant is the true robot of
    /// [`Mismatch::apply`](crate::world::plant::Mismatch::apply), with friction and
    /// disturbances, and the controller digital if it reads sensors or has a rate. The rate
    /// must give a whole number of grid steps per controller period
    /// ([`Realities::controller_period`]; the experiment's validation checks it). Trials then
    /// take the general path, whatever [`Simulator::kernel`] reports; [`Simulator::step`] and
    /// [`Simulator::evaluate`] remain the ideal closed loop.
    pub realities: Realities,
    /// A pen that lifts between strokes: the pen down at each grid sample (from the path's
    /// `pen_down`), the contact unilateral, flying where the schedule lifts it
    /// (`sim/hybrid.rs`). Needs `contact` and one phase per sample.
    pub pen_schedule: Option<Vec<bool>>,
    /// The desired table of a simulator of the same motion on the same grid
    /// ([`Simulator::desired_table`]), used rather than computed again: the caller vouches
    /// that it is this motion's (a table of another grid is not used,
    /// [`DesiredTable::fits`]; one of another motion on this grid cannot be told apart and
    /// would be tracked instead). `None`: computed.
    pub table: Option<DesiredTable>,
}

impl SimulatorSetup {
    /// The setup of `robot` under `law` following `motion` from `q0` on `samples` samples
    /// `dt` apart, the rest as the type's documentation says.
    pub fn new(
        robot: Robot,
        law: FeedbackLaw,
        motion: Arc<dyn DesiredMotion>,
        q0: JointVector,
        (dt, samples): (f64, usize),
    ) -> Self {
        Self {
            robot,
            law,
            motion,
            contact: None,
            q0,
            dt,
            samples,
            max_joint_speed: f64::INFINITY,
            substeps: 1,
            torque_limits: None,
            realities: Realities::default(),
            pen_schedule: None,
            table: None,
        }
    }
}

/// Integrates trials of one experiment. Owns its robot copy and robot data.
#[derive(Debug)]
pub struct Simulator {
    /// What every trial loop reads.
    pub(in crate::sim) core: Core,
    /// The kernel chosen when the simulator was built, and the step, evaluation and trial loop
    /// compiled for it.
    kernel: Kernel,
    pub(in crate::sim) dispatch: Dispatch,
    /// The imperfect world, when the experiment is not ideal.
    pub(in crate::sim) imperfect: Option<ImperfectWorld>,
    /// The pen's unilateral contact with its phase schedule, when it lifts between strokes.
    pub(in crate::sim) hybrid: Option<Hybrid>,
}

impl Simulator {
    /// The simulator of `setup`; the kernel is [`KernelChoice::Auto`]'s (see
    /// [`with_kernel`](Self::with_kernel)). Refused when the imperfect world's true robot
    /// cannot be built ([`Mismatch::apply`](crate::world::plant::Mismatch::apply)).
    ///
    /// A building block: it trusts the rest of its setup and allocates a table of `2 samples - 1`
    /// desired points (none when it is given one that fits).
    /// [`Experiment::learner`](crate::Experiment::learner) builds one after
    /// [`Experiment::validate`](crate::Experiment::validate) has checked the grid and its caps.
    ///
    /// # Panics
    ///
    /// With a pen schedule but no contact, or one whose length is not the samples', or with a pen
    /// schedule in an imperfect world (a pen that lifts is simulated on the ideal plant only).
    pub fn new(setup: SimulatorSetup) -> Result<Self, ModelError> {
        let SimulatorSetup {
            robot,
            law,
            motion,
            contact,
            q0,
            dt,
            samples,
            max_joint_speed,
            substeps,
            torque_limits,
            realities,
            pen_schedule,
            table,
        } = setup;
        let desired = match table.filter(|t| t.fits(dt, samples)) {
            Some(t) => t.points,
            None => (0..(2 * samples).saturating_sub(1))
                .map(|i| motion.desired(i as f64 * (0.5 * dt)))
                .collect(),
        };
        let z = JointVector::zeros(robot.dof());
        let mut arm = ClosedLoop::new(robot, law, contact);
        arm.effort = torque_limits;
        let (kernel, dispatch) = auto(&arm);
        let imperfect = if realities.is_ideal() {
            None
        } else {
            Some(ImperfectWorld::new(&arm, &realities, dt, samples)?)
        };
        assert!(
            imperfect.is_none() || pen_schedule.is_none(),
            "a pen that lifts between strokes is simulated in the ideal world only"
        );
        let hybrid = pen_schedule.map(|schedule| {
            let contact = contact.expect("a pen schedule needs the contact it lifts off");
            assert_eq!(schedule.len(), samples, "one phase per grid sample");
            Hybrid::new(contact, schedule, z.len())
        });
        Ok(Self {
            core: Core {
                arm,
                motion,
                desired,
                start: State::at_rest(q0),
                dt,
                samples,
                max_joint_speed,
                scratch: Scratch {
                    rk4: Rk4::new(z),
                    u: z,
                    u_first: z,
                    u_sample: z,
                },
                substeps: substeps.max(1),
            },
            kernel,
            dispatch,
            imperfect,
            hybrid,
        })
    }

    /// This simulator's desired table, to share ([`SimulatorSetup::table`]).
    pub fn desired_table(&self) -> DesiredTable {
        DesiredTable {
            points: self.core.desired.clone(),
            dt_bits: self.core.dt.to_bits(),
        }
    }

    /// The true robot of an imperfect world (the nominal one in the ideal world).
    pub fn true_robot(&self) -> &Robot {
        self.imperfect
            .as_ref()
            .map_or(&self.core.arm.robot, |r| r.robot())
    }

    /// The kernel that evaluates the true robot of an imperfect world (chosen once, as
    /// [`kernel`](Self::kernel) is for the closed loop), or `None` in the ideal world.
    pub fn true_kernel(&self) -> Option<Kernel> {
        self.imperfect.as_ref().map(|r| r.kernel())
    }

    /// Evaluates the true robot of an imperfect world with the kernel `choice` (for checking
    /// the fused kernels against the modular path there too); refused in the ideal world or
    /// when the kernel cannot serve the true robot.
    pub fn set_true_kernel(&mut self, choice: KernelChoice) -> Result<Kernel, KernelError> {
        match &mut self.imperfect {
            Some(r) => r.set_kernel(choice),
            None => Err(KernelError::Unsupported {
                kernel: choice,
                reason: "the world is ideal: there is no true robot apart from the model",
            }),
        }
    }

    /// True when trials run in an imperfect world ([`SimulatorSetup::realities`]).
    pub fn is_imperfect(&self) -> bool {
        self.imperfect.is_some()
    }

    /// Whether a trial reads its record back as it runs (an imperfect world's held readings, a
    /// lifting pen's phases), so that it needs every signal: not a
    /// [`TrialRecord::for_metrics`].
    pub(crate) fn reads_record_back(&self) -> bool {
        self.imperfect.is_some() || self.hybrid.is_some()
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
        let (kernel, dispatch) = select(choice, &self.core.arm)?;
        (self.kernel, self.dispatch) = (kernel, dispatch);
        Ok(kernel)
    }

    /// The actuators' torque limits ([`SimulatorSetup::torque_limits`]).
    pub fn torque_limits(&self) -> Option<&JointVector> {
        self.core.arm.effort.as_ref()
    }

    /// The kernel that evaluates the closed loop, with its number of joints.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Number of grid samples N per trial.
    pub fn samples(&self) -> usize {
        self.core.samples
    }
    /// The grid step dt (s); the RK4 step is dt / [`substeps`](Self::substeps).
    pub fn dt(&self) -> f64 {
        self.core.dt
    }
    /// RK4 steps per grid interval in [`run_trial`](Self::run_trial) (1 by default).
    pub fn substeps(&self) -> usize {
        self.core.substeps
    }
    /// The desired motion.
    pub fn motion(&self) -> &dyn DesiredMotion {
        self.core.motion.as_ref()
    }
    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.core.arm.robot
    }
    /// The feedback law.
    pub fn feedback(&self) -> &FeedbackLaw {
        &self.core.arm.law
    }
    /// What the pen did in the last trial (touch-downs and lift-offs), with a phase schedule.
    pub fn pen_events(&self) -> &[PenEvent] {
        self.hybrid.as_ref().map_or(&[], |h| h.events())
    }

    /// The contact, if the pen is held on the paper.
    pub fn contact(&self) -> Option<&Contact> {
        self.core.arm.contact.as_ref()
    }
    /// The start state of every trial.
    pub fn start(&self) -> State {
        self.core.start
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
        step(&mut self.core, t, s, first, last)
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
        evaluate(&mut self.core, t, s, v, sigma)
    }

    /// Torques u at the start of the last [`step`](Self::step) or [`evaluate`](Self::evaluate)
    /// (N m).
    pub fn last_torque(&self) -> &[f64] {
        &self.core.scratch.u_first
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
        if let Some(mut world) = self.imperfect.take() {
            let result = self
                .core
                .run_trial_imperfect(&mut world, trial, v, sigma, rec);
            self.imperfect = Some(world);
            return result;
        }
        if let Some(mut pen) = self.hybrid.take() {
            let result = self.core.run_trial_hybrid(&mut pen, trial, v, sigma, rec);
            // the plant as the schedule starts, whether or not the trial finished
            self.core.arm.contact = Some(pen.contact);
            self.core.arm.pressing = None;
            self.hybrid = Some(pen);
            return result;
        }
        let run_trial = self.dispatch.run_trial;
        run_trial(&mut self.core, trial, v, sigma, rec)
    }
}
