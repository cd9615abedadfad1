//! One evaluation of the closed loop, as every kernel and trial loop sees it: what it reads
//! (`Stage`, and the `ClosedLoop` it evaluates: robot, robot data, feedback law, contact),
//! what it gives ([`TaskSample`]), and why an evaluation ([`SolveError`]) or a trial
//! ([`SimError`]) stops.

use crate::control::FeedbackLaw;
use crate::dynamics::DynamicsError;
use crate::dynamics::constraint::{ConstraintError, ContactState, PointOnPlane, Stabilization};
use crate::kinematics::RobotData;
use crate::model::{JointVector, Robot};
use crate::record::Stop;
use nalgebra::Vector3;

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

impl SimError {
    /// The trial that stopped, from 1.
    pub fn trial(&self) -> usize {
        match self {
            Self::NonFinite { trial, .. }
            | Self::Runaway { trial, .. }
            | Self::Dynamics { trial, .. } => *trial,
        }
    }

    /// When in the trial it stopped (s).
    pub fn time(&self) -> f64 {
        match self {
            Self::NonFinite { time, .. }
            | Self::Runaway { time, .. }
            | Self::Dynamics { time, .. } => *time,
        }
    }

    /// The stop as a run's verdict tells it: the trial, the time, and what happened (this
    /// error's message without its `trial N, t = ... s: `).
    pub fn stop(&self) -> Stop {
        let text = self.to_string();
        let head = format!("trial {}, t = {:.4} s: ", self.trial(), self.time());
        Stop {
            trial: self.trial(),
            time_s: self.time(),
            reason: text.strip_prefix(&head).unwrap_or(&text).to_string(),
        }
    }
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

/// What one closed-loop evaluation reads besides the robot, the law and the contact: the
/// desired motion `(x_d, x_d-dot)`, the state, the learned v and σ at that instant, and whether
/// the applied torque is wanted (the recorded stage).
#[derive(Clone, Copy)]
pub(in crate::sim) struct Stage<'a> {
    pub(in crate::sim) desired: (Vector3<f64>, Vector3<f64>),
    pub(in crate::sim) q: &'a [f64],
    pub(in crate::sim) qdot: &'a [f64],
    pub(in crate::sim) v: Vector3<f64>,
    pub(in crate::sim) sigma: f64,
    pub(in crate::sim) torque_out: bool,
    /// The applied torque, when it is given rather than computed by the feedback law: the
    /// plant of an imperfect world, driven by its controller's (held) torque, friction and
    /// disturbances (N m).
    pub(in crate::sim) input: Option<&'a [f64]>,
}

/// Scratch of the modular kernel: gravity torques, a zero vector, the constraint gradient A
/// and H^-1 A^T (A also serves the projection onto the constraint).
#[derive(Clone, Debug)]
pub(in crate::sim) struct Solve {
    pub(in crate::sim) gravity: JointVector,
    pub(in crate::sim) zero: JointVector,
    pub(in crate::sim) a: JointVector,
    pub(in crate::sim) y: JointVector,
}

/// What every kernel evaluates: the robot, its robot data (the modular kernel's; the fused
/// kernels leave it untouched), the feedback law, the contact, and the modular kernel's scratch.
/// (The true robot of an imperfect world is one too, driven by a given torque.)
#[derive(Debug)]
pub(in crate::sim) struct ClosedLoop {
    pub(in crate::sim) robot: Robot,
    pub(in crate::sim) ws: RobotData,
    pub(in crate::sim) law: FeedbackLaw,
    pub(in crate::sim) contact: Option<Contact>,
    /// With no contact, a pressing force the law commands all the same (eq. 26's terms, no
    /// constraint): a pen scheduled to write that is still in the air is pushed down to the
    /// paper, as a controller that cannot see the contact would push it.
    pub(in crate::sim) pressing: Option<Contact>,
    pub(in crate::sim) solve: Solve,
    /// Actuator saturation: the applied torque of joint i is clamped to ±effort_i (N m).
    pub(in crate::sim) effort: Option<JointVector>,
}

impl ClosedLoop {
    /// The closed loop of `robot` under `law`, with the pen held on the paper by `contact`: no
    /// pressing without contact, no saturation.
    pub(in crate::sim) fn new(robot: Robot, law: FeedbackLaw, contact: Option<Contact>) -> Self {
        let z = JointVector::zeros(robot.dof());
        Self {
            ws: RobotData::new(&robot),
            robot,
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
        }
    }
}
