//! URDF and MJCF (MuJoCo XML) robot descriptions as taskilc robots.
//!
//! [`load`] and [`from_text`] read URDF; [`mjcf::load`] and [`mjcf::from_text`] read MJCF,
//! compiled as MuJoCo's own compiler compiles it (the [`mjcf`] module says how).
//!
//! A URDF file describes a tree of links joined by joints. taskilc simulates a serial chain, so
//! [`load`] takes the chain from a base link to a tip link and reduces the tree to it, the way
//! Pinocchio's `buildReducedModel` locks joints:
//!
//! - the world frame is the base link's frame: whatever lies above the base in the file is
//!   ignored, and so is everything rigidly attached to the base (it does not move);
//! - revolute and continuous joints on the chain are the robot's joints, base to tip; a joint's
//!   `<origin>` (xyz, then rpy as fixed-axis roll-pitch-yaw, R = Rz(y) Ry(p) Rx(r)) places its
//!   frame in its parent link's frame, and the joint turns its child link about `<axis>`
//!   (default (1, 0, 0), normalised) in that frame, exactly as URDF defines them;
//! - a fixed joint on the chain, and every subtree hanging off a moving link (whatever its
//!   joints: off the chain they are held at zero), is rigidly part of the nearest moving link
//!   above it: its links' masses and inertias are merged into that moving body, about the
//!   combined centre of mass (parallel-axis theorem);
//! - a link's `<inertial>` origin places its centre of mass and, with its rpy, the axes of its
//!   inertia tensor; a link without `<inertial>` is massless; a moving body whose principal
//!   moments break the triangle inequality by at most 1 % is mended with a warning (or refused,
//!   [`InertiaCheck`]);
//! - `<visual>`, `<collision>` and meshes (`package://` paths or files) are never read;
//! - `<limit>` of a revolute joint gives its position range and its effort (torque) and
//!   velocity limits ([`JointLimits`]); a continuous joint has no position range;
//! - prismatic, floating, planar and spherical joints on the chain, and `<mimic>` joints on the
//!   chain, are refused by name (the dynamics are of revolute chains with independent joints).
//!
//! Every refusal is a [`UrdfError`]: the file, the element (a link or joint by name), the value
//! and what is wrong, on one line. [`load`] reads only a regular file (links followed: a FIFO
//! or a device is refused, never opened for reading), of at most
//! [`mjcf::MAX_FILE_BYTES`]; elements nesting deeper than [`mjcf::MAX_DEPTH`] (200) are
//! refused with their line ("nests deeper than 200 elements at line N"), before the parser
//! sees them.

mod body;
mod chain;
mod error;
mod files;
mod markup;
pub mod mjcf;
mod reduce;
mod robot_error;
mod triangle;

pub use chain::{ChainSpec, INERTIA_TOLERANCE, InertiaCheck, JointLimits, UrdfChain};
pub use error::UrdfError;
pub use mjcf::{MjcfChain, MjcfSpec, MjcfTip};
pub use reduce::{from_text, load};
