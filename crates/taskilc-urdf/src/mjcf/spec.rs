//! What is asked of an MJCF file (the chain from a base body to a tip) and what it gives.

use crate::chain::{InertiaCheck, JointLimits};
use nalgebra::Vector3;

/// Where the chain ends, and whose frame holds the tool point.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MjcfTip {
    /// The body of this name.
    Body(String),
    /// The site of this name (its body ends the chain; the tool point is in its frame).
    Site(String),
    /// The only leaf body below the base (refused, listing them, if there are several).
    Default,
}

/// Which chain of an MJCF file to take, and what the file does not say.
#[derive(Clone, Debug, PartialEq)]
pub struct MjcfSpec {
    /// The chain's base body, whose frame is the world; `None`: the world body.
    pub base_body: Option<String>,
    /// The chain's tip.
    pub tip: MjcfTip,
    /// The tool point in the tip body's (or site's) frame (m).
    pub tool: Vector3<f64>,
    /// Gravity in the base body's frame (m/s²); `None`: the file's `<option gravity>` (world
    /// frame, default 0 0 -9.81) turned into the base body's frame.
    pub gravity: Option<Vector3<f64>>,
    /// `true`: the joints' (and their actuators') armature as the file gives it; `false`:
    /// none.
    pub armature: bool,
    /// `true`: the joints' (and their actuators') damping as the file gives it; `false`: none.
    pub damping: bool,
    /// What a body's inertia a little outside the physical ones does.
    pub inertia: InertiaCheck,
}

impl Default for MjcfSpec {
    /// The world body to the only leaf body, the tool at its origin, the file's gravity,
    /// armature and damping.
    fn default() -> Self {
        MjcfSpec {
            base_body: None,
            tip: MjcfTip::Default,
            tool: Vector3::zeros(),
            gravity: None,
            armature: true,
            damping: true,
            inertia: InertiaCheck::Warn,
        }
    }
}

/// A chain of an MJCF file, ready to simulate.
#[derive(Clone, Debug)]
pub struct MjcfChain {
    /// The robot (named by `<mujoco model>`, default "mjcf"): one joint per hinge of the
    /// chain, fixed bodies merged, with the armature and damping below.
    pub robot: taskilc::Robot,
    /// The chain's joints' names, base to tip (the order of q); an unnamed one by its place.
    pub joint_names: Vec<String>,
    /// The moving bodies' names (each joint's body), base to tip.
    pub body_names: Vec<String>,
    /// Each joint's limits: position from `range` when limited, effort from the torque its
    /// actuators can apply (their `forcerange` times gear, clamped to the joint's
    /// `actuatorfrcrange`, as the [module](crate::mjcf) says), no velocity limit (MJCF has
    /// none).
    pub limits: Vec<JointLimits>,
    /// Each joint's armature (kg m²), as given to the robot (zeros when ignored).
    pub armature: Vec<f64>,
    /// Each joint's viscous damping (N m s/rad), as given to the robot (zeros when ignored).
    pub damping: Vec<f64>,
    /// The gravity the robot feels, in the base body's frame (m/s²).
    pub gravity: Vector3<f64>,
    /// The base body used ("world" for the world body).
    pub base_body: String,
    /// The tip body or site used.
    pub tip: String,
    /// What the file's reading warns of (an inertia mended, a friction loss ignored, joints
    /// off the chain held at their reference pose), one line each.
    pub warnings: Vec<String>,
}
