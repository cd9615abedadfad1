//! What is asked of a URDF file (the chain from a base link to a tip link) and what it gives:
//! the robot and its joint limits.

use nalgebra::Vector3;
use taskilc::Robot;

/// Which chain of the file to take, and what the file does not say.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainSpec {
    /// The chain's base link, whose frame is the world; `None`: the file's root link.
    pub base_link: Option<String>,
    /// The chain's tip link; `None`: the file's only leaf link (refused if there are several).
    pub tip_link: Option<String>,
    /// The tool point in the tip link's frame (m).
    pub tool: Vector3<f64>,
    /// Gravity in the base link's frame (m/s²).
    pub gravity: Vector3<f64>,
    /// What an inertia tensor a little outside the physical ones does (see [`InertiaCheck`]).
    pub inertia: InertiaCheck,
}

/// What a moving body's inertia tensor whose principal moments break the triangle inequality
/// (the largest above the sum of the other two, which no rigid body has) does. Published
/// models carry such rounding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InertiaCheck {
    /// Refused (beyond round-off, 1e-9 of the largest moment).
    Strict,
    /// Within [`INERTIA_TOLERANCE`] of the largest moment, a warning naming the link and the
    /// margin, and the largest moment lowered to the sum of the other two (its principal axes
    /// kept); beyond it, refused.
    #[default]
    Warn,
}

/// The largest violation of the triangle inequality [`InertiaCheck::Warn`] mends, relative to
/// the largest principal moment: 1 %.
pub const INERTIA_TOLERANCE: f64 = 0.01;

/// The limits `<limit>` gives one joint of the chain; `None` where the file gives none.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// Lowest and highest position (rad); `None` for a continuous joint or no range given.
    pub position: Option<(f64, f64)>,
    /// Largest torque magnitude (N m).
    pub effort: Option<f64>,
    /// Largest speed (rad/s).
    pub velocity: Option<f64>,
}

/// A chain of a URDF file, ready to simulate.
#[derive(Clone, Debug)]
pub struct UrdfChain {
    /// The robot: one joint per movable joint of the chain, fixed parts merged.
    pub robot: Robot,
    /// The chain's movable joints' names, base to tip (the order of q).
    pub joint_names: Vec<String>,
    /// The moving links' names (each joint's child link), base to tip.
    pub link_names: Vec<String>,
    /// Each joint's limits, base to tip.
    pub limits: Vec<JointLimits>,
    /// The base link used.
    pub base_link: String,
    /// The tip link used.
    pub tip_link: String,
    /// Each joint's `<dynamics damping>` (N m s/rad; 0 where the file gives none), base to
    /// tip: not applied to the robot (the caller chooses, see `robot.damping`).
    pub damping: Vec<f64>,
    /// What the file's reading warns of (an inertia mended), one line each.
    pub warnings: Vec<String>,
}
