//! An experiment (robot, start posture, desired motion, gains, learning law, grid) and the
//! learning loop that runs it trial after trial.

pub mod rules;

use crate::control::{Damping, FeedbackLaw, TaskGains, damping_from_inertia};
use crate::dynamics;
use crate::dynamics::constraint::{PointOnPlane, Stabilization};
use crate::error::ExperimentError;
use crate::kinematics::{self, Workspace};
use crate::learning::{ForceLearning, LearningLaw, LearningOptions, Updater};
use crate::model::JointLimits;
use crate::model::JointVector;
use crate::model::Robot;
use crate::motion::trajectory::DesiredMotion;
use crate::record::{TrialMetrics, TrialRecord};
use crate::sim::step_size::Integration;
use crate::sim::{Contact, SimError, Simulator};
use crate::world::Realities;
use nalgebra::Vector3;
use std::sync::Arc;

/// The pen held on the paper and the learning of its pressing force (Section IV).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSetup {
    /// The constraint φ(q) = 0 (eq. 25 for the paper z = 0).
    pub constraint: PointOnPlane,
    /// Drift stabilisation.
    pub stabilization: Stabilization,
    /// Desired contact force λ_d (N), positive.
    pub lambda_d: f64,
    /// Force learning gain Λ of eq. 27.
    pub force_gain: f64,
    /// Project onto the constraint after every step.
    pub project: bool,
    /// The pen lifts between strokes by this height (m): the contact is unilateral and follows
    /// the path's pen-down schedule (`sim/hybrid.rs`); the motion must then be lifted by
    /// [`PenLift`](crate::motion::pen::PenLift) along the task's z. `None`: the pen stays on the paper
    /// throughout, as in the paper's experiment.
    pub lift: Option<f64>,
}

/// Largest |φ(q(0))| accepted as "on the paper" (m).
pub const CONSTRAINT_TOLERANCE: f64 = 1e-9;

/// Everything that defines one learning experiment. Plain data: build it in code or from a file.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Name, used for output folders and reports.
    pub name: String,
    /// The robot.
    pub robot: Robot,
    /// Start posture q(0) of every trial (rad); every trial starts at rest.
    pub q0: JointVector,
    /// Desired endpoint motion over [0, T], held after T.
    pub motion: Arc<dyn DesiredMotion>,
    /// Hold time after T (s); the paper uses 1 s.
    pub hold: f64,
    /// Feedback gains of eq. 2.
    pub gains: TaskGains,
    /// Joint damping choice.
    pub damping: Damping,
    /// Learning law (eq. 3, eq. 23, ...).
    pub learning: Arc<dyn LearningLaw>,
    /// Number of trials.
    pub trials: usize,
    /// Integration step (s); the paper's experiments use 1e-3.
    pub dt: f64,
    /// Runaway limit on any joint speed (rad/s): a trial stops, naming the trial, the time and
    /// the joint, when one exceeds it. This is the energy guard too: the kinetic energy
    /// ½ q̇ᵀH(q)q̇ is at least ½ μ |q̇|², μ > 0 the least eigenvalue of H over the (compact) space of
    /// revolute postures, so energy that grows without bound drives some joint past the limit.
    pub max_joint_speed: f64,
    /// Add g(q) to the torques (eq. 26).
    pub gravity_compensation: bool,
    /// The pen on the paper, for constrained experiments.
    pub contact: Option<ContactSetup>,
    /// RK4 steps per grid interval ([`Substeps::Auto`](crate::sim::step_size::Substeps::Auto): from
    /// the closed loop's stable step along the path).
    pub substeps: crate::sim::step_size::Substeps,
    /// Joint limits: checked every trial, and with `enforce` the torques saturate; `None`: no
    /// limits.
    pub limits: Option<JointLimits>,
    /// How the simulated world differs from the ideal one the paper assumes (a mismatched
    /// plant, friction, sensors, a digital controller, reset errors, disturbances); the default
    /// is the ideal world.
    pub realities: Realities,
    /// Variants of the learning update (Q-filter, forgetting, the learning window); the
    /// default is the plain law.
    pub learning_options: LearningOptions,
}

impl Experiment {
    /// Horizon of one trial, T + hold (s).
    pub fn horizon(&self) -> f64 {
        self.motion.duration() + self.hold
    }

    /// Number of grid samples N = horizon/dt + 1.
    pub fn samples(&self) -> usize {
        (self.horizon() / self.dt).round() as usize + 1
    }

    /// Checks every rule the algorithms rely on, before anything is allocated: finiteness,
    /// signs, list lengths, a grid of whole steps, at most
    /// [`MAX_TRIALS`](crate::experiment::rules::MAX_TRIALS) trials and
    /// [`MAX_SAMPLES`](crate::experiment::rules::MAX_SAMPLES) samples per trial, q(0) on the contact
    /// constraint, the desired path inside the arm's reach. The refusal names the parameter by
    /// its experiment-file path ([`crate::experiment::rules`]).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.check().map(|_| ())
    }

    /// [`validate`](Self::validate), and how the valid experiment is integrated: the RK4
    /// substeps per sample and the closed loop's stable step along the path that chose them.
    /// The estimate costs some 65 eigenvalue problems; keep the result rather than ask again.
    pub fn check(&self) -> Result<Integration, ExperimentError> {
        crate::experiment::rules::validate(self, None)
    }

    /// [`check`](Self::check) for an experiment that differs from one already checked in its
    /// learning alone (the learning law and its gains, the learning options, the number of
    /// trials): every rule is checked but those the learning has no part in and that cost the
    /// time (the task's mobility, the reach along the path, the stable-step estimate), whose
    /// outcome is the other experiment's `integration`, returned. A sweep over learning gains
    /// checks each case so ([`Experiment::check`] is the same with the estimate made). The
    /// caller vouches for the likeness; nothing here can tell.
    pub fn check_reusing(&self, integration: Integration) -> Result<Integration, ExperimentError> {
        crate::experiment::rules::validate(self, Some(integration))
    }

    /// Conditions that do not stop a run but a user should know of: Φ outside the sufficient
    /// convergence condition, a start posture whose endpoint is more than 1 mm off x_d(0).
    pub fn warnings(&self) -> Vec<String> {
        crate::experiment::rules::warnings(self, None)
    }

    /// [`warnings`](Self::warnings) from the [`Integration`] [`check`](Self::check) returned for
    /// this experiment, without estimating its limits again.
    pub fn warnings_with(&self, integration: &Integration) -> Vec<String> {
        crate::experiment::rules::warnings(self, Some(integration))
    }

    /// H(q(0)) (row-major) and the workspace evaluated at q(0).
    pub fn start_workspace(&self) -> Workspace {
        let mut ws = Workspace::new(&self.robot);
        kinematics::forward_kinematics(&self.robot, &mut ws, &self.q0);
        dynamics::mass_matrix(&self.robot, &mut ws);
        ws
    }

    /// φ(q(0)) for constrained experiments (m).
    pub fn start_constraint_value(&self) -> Option<f64> {
        let c = self.contact?;
        let mut ws = Workspace::new(&self.robot);
        kinematics::forward_kinematics(&self.robot, &mut ws, &self.q0);
        Some(c.constraint.phi(&ws))
    }

    /// The posture nearest q(0) (minimum-norm Newton steps) that satisfies the constraint, for
    /// constrained experiments whose q(0) is off the paper.
    pub fn projected_start_posture(&self) -> Option<JointVector> {
        let c = self.contact?;
        let mut ws = Workspace::new(&self.robot);
        let mut q = self.q0;
        let mut a = JointVector::zeros(q.len());
        c.constraint
            .project_positions(&self.robot, &mut ws, &mut q, &mut a, 50, 1e-14)
            .then_some(q)
    }

    /// The posture nearest q(0) whose endpoint is on the path's start x_d(0) (and, with
    /// contact, whose pen is on the paper): minimum-norm Newton steps
    /// `q += G^T (G G^T)^-1 r` on the residual r = (x_d(0) - x(q), -φ(q)) with G its Jacobian,
    /// from q(0), to 1e-12 m in at most 100 steps (each at most 0.5 rad); `Err` with the
    /// residual left if they do not get there (x_d(0) out of reach, or a singular posture).
    pub fn start_on_path(&self) -> Result<JointVector, f64> {
        let (target, _) = self.motion.desired(0.0);
        let mut ws = Workspace::new(&self.robot);
        let mut q = self.q0;
        let n = q.len();
        let m = self.robot.task().dim();
        let rows = if self.contact.is_some() { m + 1 } else { m };
        let mut a = JointVector::zeros(n);
        let mut residual = f64::INFINITY;
        for _ in 0..100 {
            kinematics::forward_kinematics(&self.robot, &mut ws, &q);
            let e = target - ws.task_position();
            let mut r = nalgebra::DVector::from_fn(rows, |i, _| if i < m { e[i] } else { 0.0 });
            let mut g = nalgebra::DMatrix::from_fn(rows, n, |i, j| {
                if i < m { ws.task_jacobian(i, j) } else { 0.0 }
            });
            if let Some(c) = &self.contact {
                c.constraint.gradient(&ws, &mut a);
                r[m] = -c.constraint.phi(&ws);
                for j in 0..n {
                    g[(m, j)] = a[j];
                }
            }
            residual = r.norm();
            if residual < 1e-12 {
                return Ok(q);
            }
            // the minimum-norm least-squares step: rows may repeat (a task with z and the paper)
            let Ok(mut dq) = g.svd(true, true).solve(&r, 1e-12) else {
                return Err(residual);
            };
            let big = dq.amax();
            if big > 0.5 {
                dq *= 0.5 / big;
            }
            for j in 0..n {
                q[j] += dq[j];
            }
        }
        Err(residual)
    }

    /// The joint damping c_i actually used (eq. 21 or given).
    pub fn damping_values(&self) -> JointVector {
        match &self.damping {
            Damping::Given(c) => JointVector::from_slice(c),
            Damping::FromInertia => {
                damping_from_inertia(&self.start_workspace(), self.gains.k, self.gains.zeta0)
            }
        }
    }

    /// The torque each actuator saturates at (N m, infinity for none), from the enforced effort
    /// limits and [`Realities::torque_limit`]; `None` when nothing saturates.
    pub fn saturation(&self) -> Option<JointVector> {
        let limits = self.limits.as_ref().and_then(JointLimits::saturation);
        match (limits, self.realities.torque_limit) {
            (None, None) => None,
            (Some(l), None) | (None, Some(l)) => Some(l),
            (Some(a), Some(b)) => {
                let mut m = a;
                for i in 0..m.len() {
                    m[i] = a[i].min(b[i]);
                }
                Some(m)
            }
        }
    }

    /// True when the learning gain meets the sufficient condition 0 < Φ < 2 ζ_1 √k.
    pub fn condition_holds(&self) -> bool {
        let phi = self.learning.phi();
        phi > 0.0 && phi < self.gains.phi_bound()
    }

    /// The learning loop for this experiment, with v_1 = 0.
    pub fn learner(&self) -> Result<Learner, ExperimentError> {
        let integration = self.check()?;
        self.learner_with(integration)
    }

    /// [`learner`](Self::learner) with the [`Integration`] that [`check`](Self::check) returned
    /// for this experiment (a valid one: nothing is checked again), for callers that build many
    /// learners or have checked already.
    pub fn learner_with(&self, integration: Integration) -> Result<Learner, ExperimentError> {
        self.learner_sharing(integration, None)
    }

    /// [`learner_with`](Self::learner_with), its simulator reading the desired motion from
    /// `table` (from [`Learner::desired_table`] of a learner of an experiment with the same
    /// motion and grid: one that differs from this only in `[control]` and `[learning]`)
    /// rather than computing it ([`Simulator::new_sharing`]).
    pub fn learner_sharing(
        &self,
        integration: Integration,
        table: Option<&crate::sim::DesiredTable>,
    ) -> Result<Learner, ExperimentError> {
        let law = self.feedback_law();
        let contact = self.contact.map(|c| Contact {
            constraint: c.constraint,
            stabilization: c.stabilization,
            lambda_d: c.lambda_d,
            project: c.project,
        });
        let force = self.force_learning();
        let samples = self.samples();
        let arm = (
            self.robot.clone(),
            law,
            self.motion.clone(),
            contact,
            self.q0,
        );
        let mut sim = Simulator::new_sharing(arm, (self.dt, samples), self.max_joint_speed, table);
        sim.set_substeps(integration.substeps);
        let saturation = self.saturation();
        sim.set_torque_limits(saturation);
        // a pen that lifts between strokes: its schedule, on the grid
        let schedule: Option<Vec<bool>> = self.contact.and_then(|c| c.lift).map(|_| {
            (0..samples)
                .map(|k| self.motion.pen_down(k as f64 * self.dt).unwrap_or(true))
                .collect()
        });
        if let Some(s) = &schedule {
            sim.set_pen_schedule(s.clone());
        }
        let invalid = |path: &str, reason: String| ExperimentError::about(path, reason);
        sim.set_realities(&self.realities)
            .map_err(|e| invalid("plant", e.to_string()))?;
        Ok(Learner {
            integration,
            sim,
            law: self.learning.clone(),
            force,
            updater: self.updater()?,
            v: vec![Vector3::zeros(); samples],
            sigma: vec![0.0; samples],
            trials_done: 0,
            motion_end: self.motion.duration(),
            limits: self.limits.clone(),
            saturation,
            // with a lifting pen, σ learns only where the schedule has it write: elsewhere the
            // update sees λ = λ_d. Where a late pen is still in the air on a stroke it learns
            // from λ = 0: σ grows the pressing there until the pen lands on time (holding σ
            // instead leaves it late for good), and unwinds once it does
            masked_lambda: if schedule.is_some() {
                vec![0.0; samples]
            } else {
                Vec::new()
            },
            force_mask: schedule,
        })
    }

    /// The feedback law of eq. 2: the gains, the joint damping (eq. 21 or given) and gravity
    /// compensation.
    pub fn feedback_law(&self) -> FeedbackLaw {
        FeedbackLaw {
            gains: self.gains,
            damping: self.damping_values(),
            gravity_compensation: self.gravity_compensation,
        }
    }

    /// The learning update between trials: the law with the experiment's Q-filter,
    /// forgetting, learning window and (for a digital controller) one-sample lead, on its grid.
    pub fn updater(&self) -> Result<Updater, ExperimentError> {
        let period = self.realities.controller_period(self.dt).unwrap_or(1);
        Updater::new(
            &self.learning_options,
            self.samples(),
            self.dt,
            period,
            self.realities.is_digital(),
            self.robot.task().dim(),
            self.motion.duration(),
        )
        .map_err(|e| ExperimentError::about("learning.q_filter", e.to_string()))
    }

    /// The force learning of eq. 27 with contact.
    pub fn force_learning(&self) -> Option<ForceLearning> {
        self.contact.map(|c| ForceLearning {
            lambda_d: c.lambda_d,
            gain: c.force_gain,
        })
    }

    /// The controller of one trial on a real robot ([`Controller`](crate::online::controller::Controller)),
    /// with a zero feedforward.
    pub fn controller(&self) -> Result<crate::online::controller::Controller, ExperimentError> {
        crate::online::controller::Controller::new(self)
    }

    /// Runs every trial, calling `on_trial` after each, and returns all records.
    pub fn run(
        &self,
        on_trial: impl FnMut(&TrialRecord, &TrialMetrics),
    ) -> Result<Vec<TrialRecord>, RunError> {
        let integration = self.check()?;
        self.run_with(integration, on_trial)
    }

    /// [`run`](Self::run) with the [`Integration`] that [`check`](Self::check) returned for this
    /// experiment, as [`learner_with`](Self::learner_with) takes it: the rules are not checked
    /// again (the memory the records take still is).
    pub fn run_with(
        &self,
        integration: Integration,
        mut on_trial: impl FnMut(&TrialRecord, &TrialMetrics),
    ) -> Result<Vec<TrialRecord>, RunError> {
        crate::experiment::rules::recorded_bytes(self)?;
        let mut learner = self.learner_with(integration)?;
        let mut records = Vec::with_capacity(self.trials);
        for _ in 0..self.trials {
            let mut rec = learner.new_record();
            let m = learner.run_trial(&mut rec)?;
            on_trial(&rec, &m);
            records.push(rec);
        }
        Ok(records)
    }
}

/// Either the experiment was invalid or a trial failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// Invalid experiment.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// A trial stopped.
    #[error(transparent)]
    Simulation(#[from] SimError),
}

/// The learning loop: runs a trial with the current v_n, then applies the learning law.
#[derive(Debug)]
pub struct Learner {
    integration: Integration,
    sim: Simulator,
    law: Arc<dyn LearningLaw>,
    force: Option<ForceLearning>,
    updater: Updater,
    v: Vec<Vector3<f64>>,
    sigma: Vec<f64>,
    trials_done: usize,
    motion_end: f64,
    limits: Option<JointLimits>,
    saturation: Option<JointVector>,
    force_mask: Option<Vec<bool>>,
    masked_lambda: Vec<f64>,
}

impl Learner {
    /// How the trials are integrated: the substeps and the stable step that chose them.
    pub fn integration(&self) -> Integration {
        self.integration
    }

    /// A zeroed record that fits this learner's grid.
    pub fn new_record(&self) -> TrialRecord {
        let mut rec = TrialRecord::new(self.sim.samples(), self.sim.robot().dof());
        if self.sim.is_real() {
            rec.dx_meas = vec![Vector3::zeros(); rec.len()];
            rec.dx_dot_meas = vec![Vector3::zeros(); rec.len()];
        }
        self.fit(rec)
    }

    /// `rec` given this learner's task and pen schedule.
    fn fit(&self, mut rec: TrialRecord) -> TrialRecord {
        rec.task = self.sim.robot().task();
        let (motion, dt) = (self.sim.motion(), self.sim.dt());
        if motion.pen_down(0.0).is_some() {
            rec.pen_down = (0..rec.len())
                .map(|k| motion.pen_down(k as f64 * dt).unwrap_or(true))
                .collect();
        }
        rec
    }

    /// Its simulator's desired table, for learners of the same motion and grid to share
    /// ([`Experiment::learner_sharing`]).
    pub fn desired_table(&self) -> crate::sim::DesiredTable {
        self.sim.desired_table()
    }

    /// A zeroed record that holds only what the learning update and the metrics read
    /// ([`TrialRecord::for_metrics`]; q kept when joint limits are checked), for runs that keep
    /// only metrics, such as sweeps: the trials, learned signals and metrics are those a
    /// [`new_record`](Self::new_record) gives. In an imperfect world or with a pen that lifts
    /// between strokes, whose simulators read the record back, it is a full one.
    pub fn new_metrics_record(&self) -> TrialRecord {
        if self.sim.reads_record_back() {
            return self.new_record();
        }
        self.fit(TrialRecord::for_metrics(
            self.sim.samples(),
            self.sim.robot().dof(),
            self.limits.is_some(),
        ))
    }

    /// The feedforward the next trial will use (N, one value per sample).
    pub fn feedforward(&self) -> &[Vector3<f64>] {
        &self.v
    }

    /// Replaces the feedforward (for warm starts, or a v_n learned on a real robot): one finite
    /// value per grid sample, else refused and the feedforward kept.
    pub fn set_feedforward(&mut self, v: &[Vector3<f64>]) -> Result<(), ExperimentError> {
        crate::learning::check_feedforward(v, self.v.len(), self.sim.robot().task().dim())?;
        self.v.copy_from_slice(v);
        Ok(())
    }

    /// The learned force correction σ the next trial will use (N, eq. 27); zeros without contact.
    pub fn force_feedforward(&self) -> &[f64] {
        &self.sigma
    }

    /// What the pen did in the last trial, with a pen that lifts between strokes: its
    /// touch-downs (with the impact's energy loss and the delay for the stroke) and lift-offs
    /// (planned at a stroke's end, or where the contact force turned negative).
    pub fn pen_events(&self) -> &[crate::sim::PenEvent] {
        self.sim.pen_events()
    }

    /// Trials run so far.
    pub fn trials_done(&self) -> usize {
        self.trials_done
    }

    /// The simulator (robot, feedback law, grid).
    pub fn simulator(&mut self) -> &mut Simulator {
        &mut self.sim
    }

    /// Runs the next trial into `rec` (preallocated, see [`new_record`](Self::new_record)),
    /// then updates v by the learning law (and σ by eq. 27 with contact). Does not allocate.
    pub fn run_trial(&mut self, rec: &mut TrialRecord) -> Result<TrialMetrics, SimError> {
        let trial = self.trials_done + 1;
        self.sim.run_trial(trial, &self.v, &self.sigma, rec)?;
        Ok(self.learn_from_trial(trial, rec))
    }

    /// After trial number `trial` ran into `rec`: updates v (and σ) by the learning law and
    /// returns the trial's metrics.
    fn learn_from_trial(&mut self, trial: usize, rec: &TrialRecord) -> TrialMetrics {
        let (dx, dx_dot) = rec.learning_errors();
        let lambda: &[f64] = match (&self.force_mask, &self.force) {
            (Some(mask), Some(f)) => {
                for ((m, l), &down) in self.masked_lambda.iter_mut().zip(&rec.lambda).zip(mask) {
                    *m = if down { *l } else { f.lambda_d };
                }
                &self.masked_lambda
            }
            _ => &rec.lambda,
        };
        self.updater.update(
            self.law.as_ref(),
            self.force.as_ref(),
            &mut self.v,
            &mut self.sigma,
            dx,
            dx_dot,
            lambda,
        );
        self.trials_done = trial;
        let mut metrics = rec.metrics(self.motion_end);
        metrics.limits = (self.limits.as_ref()).map(|l| rec.limit_metrics(l, self.sim.dt()));
        metrics.saturation_s = self
            .saturation
            .as_ref()
            .map(|l| rec.saturation_time(l, self.sim.dt()));
        if self.force_mask.is_some() {
            metrics.pen = Some(crate::record::PenMetrics {
                rms_stroke_error_m: rec.rms_error_where(true),
                rms_travel_error_m: rec.rms_error_where(false),
                missed_strokes: rec.missed_strokes(),
                ..crate::sim::pen_metrics(self.sim.pen_events())
            });
        }
        metrics
    }
}

/// Learners whose trials run together: those whose simulators share a
/// [`LockstepKey`](crate::sim::LockstepKey) in packs of [`LANES`](crate::math::lanes::LANES),
/// integrated in lockstep ([`crate::sim::lockstep`]), the others one by one. Every learner's
/// trials, records, metrics and learned signals are exactly those of [`Learner::run_trial`]
/// (bit for bit): only the time taken differs. (A packed simulator's own scratch is not
/// written: its [`Simulator::last_torque`] is not that of the last trial.)
pub struct Lockstep {
    learners: Vec<Learner>,
    /// The learners' indices by pack, with the pack (`None`: one learner run alone).
    packs: Vec<(Vec<usize>, Option<crate::sim::lockstep::LockstepPack>)>,
}

impl Lockstep {
    /// Groups `learners` into packs, in their order: each learner joins the first open pack of
    /// its key.
    pub fn new(learners: Vec<Learner>) -> Self {
        use crate::math::lanes::LANES;
        let mut groups: Vec<(Option<crate::sim::LockstepKey>, Vec<usize>)> = Vec::new();
        for (i, learner) in learners.iter().enumerate() {
            let key = learner.sim.lockstep_key();
            match groups
                .iter_mut()
                .find(|(k, members)| key.is_some() && *k == key && members.len() < LANES)
            {
                Some((_, members)) => members.push(i),
                None => groups.push((key, vec![i])),
            }
        }
        let packs = groups
            .into_iter()
            .map(|(_, members)| {
                let pack = (members.len() > 1).then(|| {
                    let sims: Vec<&Simulator> = members.iter().map(|&i| &learners[i].sim).collect();
                    crate::sim::lockstep::LockstepPack::new(&sims)
                });
                (members, pack)
            })
            .collect();
        Self { learners, packs }
    }

    /// Every learner alone, none packed: the same results, one case at a time (the reference
    /// [`new`](Self::new) is timed and tested against).
    pub fn one_by_one(learners: Vec<Learner>) -> Self {
        let packs = (0..learners.len()).map(|i| (vec![i], None)).collect();
        Self { learners, packs }
    }

    /// The learners, in the order given.
    pub fn learners(&self) -> &[Learner] {
        &self.learners
    }

    /// The learners back.
    pub fn into_learners(self) -> Vec<Learner> {
        self.learners
    }

    /// How many learners run in lockstep packs (the rest run alone).
    pub fn packed(&self) -> usize {
        self.packs
            .iter()
            .filter(|(_, p)| p.is_some())
            .map(|(m, _)| m.len())
            .sum()
    }

    /// Runs the next trial of every learner `i` with `active[i]` into `recs[i]` (each from
    /// that learner's [`Learner::new_record`] or [`Learner::new_metrics_record`]): for each
    /// learner `None` if it was not run, else
    /// what [`Learner::run_trial`] returns.
    pub fn run_trial(
        &mut self,
        active: &[bool],
        recs: &mut [TrialRecord],
    ) -> Vec<Option<Result<TrialMetrics, SimError>>> {
        use crate::math::lanes::LANES;
        use crate::sim::lockstep::LaneTrial;
        let n = self.learners.len();
        assert!(
            active.len() == n && recs.len() == n,
            "one flag and one record per learner"
        );
        let mut out: Vec<Option<Result<TrialMetrics, SimError>>> = (0..n).map(|_| None).collect();
        let mut recs: Vec<Option<&mut TrialRecord>> = recs.iter_mut().map(Some).collect();
        for (members, pack) in &self.packs {
            let Some(pack) = pack else {
                let i = members[0];
                if active[i] {
                    out[i] = Some(
                        self.learners[i].run_trial(recs[i].as_deref_mut().expect("own record")),
                    );
                }
                continue;
            };
            if !members.iter().any(|&i| active[i]) {
                continue;
            }
            let learners = &self.learners;
            let mut lanes: [Option<LaneTrial<'_, '_>>; LANES] = Default::default();
            for (lane, &i) in lanes.iter_mut().zip(members) {
                if active[i] {
                    let l = &learners[i];
                    *lane = Some(LaneTrial {
                        sim: &l.sim,
                        trial: l.trials_done + 1,
                        v: &l.v,
                        sigma: &l.sigma,
                        rec: recs[i].take().expect("one lane per learner"),
                    });
                }
            }
            let results = pack.run_trial(&mut lanes);
            let done = lanes.map(|lane| lane.map(|lane| lane.rec));
            for ((rec, result), &i) in done.into_iter().zip(results).zip(members) {
                let (Some(rec), Some(result)) = (rec, result) else {
                    continue;
                };
                let learner = &mut self.learners[i];
                out[i] = Some(result.map(|()| {
                    let trial = learner.trials_done + 1;
                    learner.learn_from_trial(trial, rec)
                }));
            }
        }
        out
    }
}

/// The robot's kinematics and dynamics at one state, for inspection (`taskilc inspect`).
#[derive(Clone, Debug, PartialEq)]
pub struct StateReport {
    /// Endpoint x(q) (m).
    pub x: Vector3<f64>,
    /// Endpoint velocity J(q) q-dot (m/s).
    pub xdot: Vector3<f64>,
    /// H(q), rows (kg m²).
    pub mass_matrix: Vec<Vec<f64>>,
    /// h(q, q-dot): Coriolis, centrifugal and gravity torques (N m).
    pub bias_torque: Vec<f64>,
    /// J(q), 2 × n rows (m/rad).
    pub jacobian: Vec<Vec<f64>>,
    /// With contact: φ(q) (m) and ∂φ/∂q (m/rad).
    pub contact: Option<(f64, Vec<f64>)>,
}

impl Experiment {
    /// Kinematics and dynamics at the state (q, q-dot) (rad, rad/s); each must have one finite
    /// entry per joint, else the refusal names `q` or `qdot`.
    pub fn state_report(&self, q: &[f64], qdot: &[f64]) -> Result<StateReport, ExperimentError> {
        let n = self.robot.dof();
        for (name, v) in [("q", q), ("qdot", qdot)] {
            if v.len() != n {
                return Err(ExperimentError::new(
                    name,
                    crate::error::list(v),
                    format!("has {} entries, the robot has {n} joints", v.len()),
                ));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(ExperimentError::new(
                    format!("{name}[{}]", i + 1),
                    v[i],
                    "must be finite",
                ));
            }
        }
        let mut ws = Workspace::new(&self.robot);
        kinematics::forward_kinematics(&self.robot, &mut ws, q);
        dynamics::mass_matrix(&self.robot, &mut ws);
        let h = dynamics::bias_torques(&self.robot, &mut ws, qdot);
        let contact = self.contact.map(|c| {
            let mut a = JointVector::zeros(n);
            c.constraint.gradient(&ws, &mut a);
            (c.constraint.phi(&ws), a.to_vec())
        });
        Ok(StateReport {
            x: ws.task_position(),
            xdot: ws.task_velocity(qdot),
            mass_matrix: (0..n)
                .map(|i| (0..n).map(|j| ws.mass_matrix(i, j)).collect())
                .collect(),
            bias_torque: h.to_vec(),
            jacobian: (0..ws.task_dim())
                .map(|r| (0..n).map(|c| ws.task_jacobian(r, c)).collect())
                .collect(),
            contact,
        })
    }
}
