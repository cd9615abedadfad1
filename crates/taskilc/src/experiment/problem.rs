//! The problem: everything that defines one learning experiment ([`Experiment`]: robot, start
//! posture, desired motion, gains, learning law, grid, contact, limits, the imperfect world),
//! and what follows from it alone (the horizon, the damping of eq. 21, the feedback law, the
//! learning update).

use crate::control::{Damping, FeedbackLaw, TaskGains, damping_from_inertia};
use crate::dynamics;
use crate::dynamics::constraint::{PointOnPlane, Stabilization};
use crate::error::ExperimentError;
use crate::kinematics::{self, RobotData};
use crate::learning::{ForceLearning, LearningLaw, LearningOptions, Updater};
use crate::model::{JointLimits, JointVector, Robot};
use crate::motion::trajectory::DesiredMotion;
use crate::sim::step_size::Substeps;
use crate::world::Realities;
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
    /// The pen lifts between strokes by this height (m): the contact is unilateral and follows the
    /// path's pen-down schedule (`sim/hybrid.rs`); the motion must then be lifted by
    /// [`PenLift`](crate::motion::pen::PenLift) along the task's z. `None`: the pen stays on the
    /// paper throughout, as in the paper's experiment.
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
    /// Runaway limit on any joint speed (rad/s): a trial stops, naming the trial, the time and the
    /// joint, when one exceeds it. This is the energy guard too: the kinetic energy ½ q̇ᵀH(q)q̇ is
    /// at least ½ μ |q̇|², μ > 0 the least eigenvalue of H over the (compact) space of revolute
    /// postures, so energy that grows without bound drives some joint past the limit.
    pub max_joint_speed: f64,
    /// Add g(q) to the torques (eq. 26).
    pub gravity_compensation: bool,
    /// The pen on the paper, for constrained experiments.
    pub contact: Option<ContactSetup>,
    /// RK4 steps per grid interval ([`Substeps::Auto`]: from
    /// the closed loop's stable step along the path).
    pub substeps: Substeps,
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

    /// The robot data (kinematics and H(q(0)), row-major) evaluated at q(0).
    pub fn start_robot_data(&self) -> RobotData {
        let mut ws = RobotData::new(&self.robot);
        kinematics::forward_kinematics(&self.robot, &mut ws, &self.q0);
        dynamics::mass_matrix(&self.robot, &mut ws);
        ws
    }

    /// The former name of [`start_robot_data`](Self::start_robot_data).
    #[deprecated(note = "renamed `start_robot_data`: \"workspace\" is the reachable set")]
    pub fn start_workspace(&self) -> RobotData {
        self.start_robot_data()
    }

    /// φ(q(0)) for constrained experiments (m).
    pub fn start_constraint_value(&self) -> Option<f64> {
        let c = self.contact?;
        let mut ws = RobotData::new(&self.robot);
        kinematics::forward_kinematics(&self.robot, &mut ws, &self.q0);
        Some(c.constraint.phi(&ws))
    }

    /// The posture nearest q(0) (minimum-norm Newton steps) that satisfies the constraint, for
    /// constrained experiments whose q(0) is off the paper.
    pub fn projected_start_posture(&self) -> Option<JointVector> {
        let c = self.contact?;
        let mut ws = RobotData::new(&self.robot);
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
        let paper = self.contact.as_ref().map(|c| &c.constraint);
        self.reach_on_paper(self.q0, target, paper)
    }

    /// The posture nearest `from` whose endpoint is at `target` (m) and, with `paper`, whose pen
    /// is on it: the Newton steps of [`start_on_path`](Self::start_on_path), from `from`.
    pub(crate) fn reach_on_paper(
        &self,
        from: JointVector,
        target: nalgebra::Vector3<f64>,
        paper: Option<&PointOnPlane>,
    ) -> Result<JointVector, f64> {
        let mut ws = RobotData::new(&self.robot);
        let mut q = from;
        let n = q.len();
        let m = self.robot.task().dim();
        let rows = if paper.is_some() { m + 1 } else { m };
        let mut a = JointVector::zeros(n);
        let mut residual = f64::INFINITY;
        for _ in 0..100 {
            kinematics::forward_kinematics(&self.robot, &mut ws, &q);
            let e = target - ws.task_position();
            let mut r = nalgebra::DVector::from_fn(rows, |i, _| if i < m { e[i] } else { 0.0 });
            let mut g = nalgebra::DMatrix::from_fn(rows, n, |i, j| {
                if i < m { ws.task_jacobian(i, j) } else { 0.0 }
            });
            if let Some(paper) = paper {
                paper.gradient(&ws, &mut a);
                r[m] = -paper.phi(&ws);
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
                damping_from_inertia(&self.start_robot_data(), self.gains.k, self.gains.zeta0)
            }
        }
    }

    /// The joint damping the closed loop feels: the controller's C of eq. 21
    /// ([`damping_values`](Self::damping_values)) plus the robot's own damping D
    /// ([`Robot::joint_damping`](crate::Robot::joint_damping)), C + D (N m s/rad).
    pub fn loop_damping(&self) -> JointVector {
        let mut c = self.damping_values();
        for (c, d) in c.iter_mut().zip(self.robot.joint_damping()) {
            *c += d;
        }
        c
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

    /// The upper end of Appendix A's sufficient condition, 2 ζ_1 √k
    /// ([`phi_bound`](crate::learning::convergence::phi_bound)).
    pub fn phi_bound(&self) -> f64 {
        crate::learning::convergence::phi_bound(self.gains.k, self.gains.zeta1)
    }

    /// True when the learning gain meets Appendix A's sufficient condition 0 < Φ < 2 ζ_1 √k
    /// ([`condition_holds`](crate::learning::convergence::condition_holds)).
    pub fn condition_holds(&self) -> bool {
        crate::learning::convergence::condition_holds(self.learning.phi(), &self.gains)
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

    /// Whether the pressing force is learned (eq. 27 with Λ > 0), so that a run's verdict
    /// judges its error too ([`Verdict`](crate::Verdict)).
    pub fn learns_force(&self) -> bool {
        self.contact.is_some_and(|c| c.force_gain > 0.0)
    }

    /// The force learning of eq. 27 with contact.
    pub fn force_learning(&self) -> Option<ForceLearning> {
        self.contact.map(|c| ForceLearning {
            lambda_d: c.lambda_d,
            gain: c.force_gain,
        })
    }
}
