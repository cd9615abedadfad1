//! The closed loop as its linear analyses see it (the stable RK4 step, the sampled learning
//! update's limit, the digital loop's stability): linearised at rest on the path, Δx = 0,
//! q-dot = 0, v_n frozen, where eq. 2 is the joint-space spring and damper
//!
//! ```text
//! H(q) δq̈ + D δq̇ + K δq = 0,   D = C + D_r + ζ_1 √k Jᵀ J,   K = k Jᵀ J
//! ```
//!
//! with H of the true robot (its armature on the diagonal), D_r its own joint damping
//! ([`Robot::joint_damping`](crate::Robot::joint_damping)) and J, C of the controller's model. With the pen held on the paper
//! ([`LinearContact`]) the loop is that of eq. 24 under eq. 26: the constraint force removes the
//! motion normal to the paper and Baumgarte's stabilisation adds the modes of φ itself.

use crate::control::TaskGains;
use crate::dynamics::constraint::{PointOnPlane, Stabilization};
use crate::model::Robot;
use crate::world::plant::Friction;
use crate::world::sensing::Sensing;

/// The pen held on the paper, as the linear analyses read it: the constraint φ(q) = 0 of eq. 25
/// on the plant, its Baumgarte stabilisation and whether each step is projected back onto it
/// (the simulator's [`Contact`](crate::sim::Contact)), and whether the pen lifts between strokes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearContact {
    /// The constraint φ(q) = n · p_tool(q) - offset (m).
    pub constraint: PointOnPlane,
    /// Its drift stabilisation: φ̈ + 2 ζ ω φ̇ + ω² φ = 0.
    pub stabilization: Stabilization,
    /// q and q-dot are projected back onto the constraint after every RK4 step.
    pub project: bool,
    /// The pen lifts between strokes (a unilateral contact): in flight the arm is free.
    pub lifts: bool,
}

/// What the linear analyses of the closed loop read: the controller's model, the robot it
/// drives, the gains and damping of eq. 2, the plant's friction and how the controller samples.
#[derive(Clone, Copy, Debug)]
pub struct LinearLoop<'a> {
    /// The controller's robot: its J measures and applies the task force.
    pub model: &'a Robot,
    /// The robot driven (the model itself in the ideal world): its H.
    pub plant: &'a Robot,
    /// The gains of eq. 2.
    pub gains: TaskGains,
    /// The law's joint damping c_i (N m s), eq. 21 or given.
    pub damping: &'a [f64],
    /// The plant's joint friction.
    pub friction: Option<&'a Friction>,
    /// A digital controller's sensors (`None`: exact readings).
    pub sensing: Option<&'a Sensing>,
    /// Whether the controller is digital: evaluated at its samples and held between them.
    pub digital: bool,
    /// A digital controller's period T_c (s), when it is a whole number of grid steps.
    pub period_s: Option<f64>,
    /// The grid step dt (s).
    pub dt: f64,
    /// The pen held on the paper (eqs. 24-26); `None`: a free endpoint (eq. 1).
    pub contact: Option<LinearContact>,
}
