//! The closed loop as its linear analyses see it (the stable RK4 step, the sampled learning
//! update's limit, the digital loop's stability): linearised at rest on the path, Δx = 0,
//! q-dot = 0, v_n frozen, where eq. 2 is the joint-space spring and damper
//!
//! ```text
//! H(q) δq̈ + D δq̇ + K δq = 0,   D = C + ζ_1 √k Jᵀ J,   K = k Jᵀ J
//! ```
//!
//! with H of the true robot and J, C of the controller's model.

use crate::control::TaskGains;
use crate::model::Robot;
use crate::world::plant::Friction;
use crate::world::sensing::Sensing;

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
}
