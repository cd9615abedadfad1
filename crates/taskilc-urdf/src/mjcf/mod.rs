//! MJCF (MuJoCo XML) robot files as taskilc robots, compiled as MuJoCo 4.2's compiler
//! compiles them.
//!
//! [`load`] takes the chain of bodies from a base body (the world body unless named) down to a
//! tip body or site and reduces the body tree to it:
//!
//! - the world frame is the base body's frame: what lies above or beside the base is ignored,
//!   and so is everything rigidly attached to it; gravity, unless given, is the file's
//!   `<option gravity>` (default 0 0 -9.81, zero under `<flag gravity="disable">`) turned into
//!   the base body's frame;
//! - each chain body below the base with a hinge joint is one robot joint, base to tip: the
//!   body turns about the line through the joint's `pos` along its `axis` (normalised), both in
//!   the body's frame; a chain body without joints is fixed to the moving body above it, and
//!   every subtree hanging off a moving body (whatever its joints: they are held at their
//!   `qpos0`, the pose the file draws, and one warning names them) is merged into that body by
//!   the parallel-axis theorem;
//! - a body, site, geom, joint or `<frame>` is placed by `pos` and one of `quat` (w x y z,
//!   normalised), `axisangle` (axis, then angle), `xyaxes` (x, then y made orthogonal to it),
//!   `zaxis` (the smallest rotation taking z to it) or `euler` (`<compiler eulerseq>`, default
//!   "xyz": lower case about the moving axes, upper case about the fixed ones); two of them on
//!   one element are refused; angles (euler, axisangle, a hinge's `range` and `ref`) are in
//!   degrees unless `<compiler angle="radian">`; `<frame>`s place what they hold;
//! - `<default>` classes, nested, supply what an element does not give: its `class`, else the
//!   nearest `childclass` of an enclosing body or frame, else "main" (a class is a copy of its
//!   parent's as it was when the class was made, then its own values: each is stored once, as
//!   its parent and its own defaults, so memory stays linear in the file); a list such as
//!   `size` or `damping` given in part keeps the default's later entries, as MuJoCo reads it;
//! - a body's mass is MuJoCo's: its `<inertial>` (`diaginertia` in its orientation, or
//!   `fullinertia`), or (`<compiler inertiafromgeom>`: "auto" without `<inertial>`, "true"
//!   always) the sum of its geoms in `inertiagrouprange` (default 0 to 5): solid spheres,
//!   capsules (hemispheres included), cylinders, ellipsoids and boxes of `density` (default
//!   1000) or of their `mass`, `fromto` resolved; then `boundmass` and `boundinertia` (on the
//!   principal moments, for every body, with or without joints), and `balanceinertia`; a body
//!   whose moments break the triangle inequality is otherwise mended or refused as
//!   [`InertiaCheck`](crate::InertiaCheck) says;
//! - an actuator's transmission target is, as MuJoCo 4.2 takes it, the last given of `joint`,
//!   `jointinparent`, `tendon`, `cranksite`, `site`, `body` (the others ignored, with a
//!   warning); a target missing, empty or naming nothing in the file is refused, as MuJoCo
//!   refuses it, and so are a slider-crank without its `slidersite` or `cranklength`, and a
//!   `refsite` off a site transmission;
//! - each chain joint's `armature` and `damping` (and those of the actuators that drive it
//!   through a joint transmission, times their gear squared, as MuJoCo 4.2 adds them) are the
//!   robot's [`armature`](taskilc::Robot::armature) and
//!   [`joint_damping`](taskilc::Robot::joint_damping); its `range` (when limited: MuJoCo's
//!   `limited="auto"` is limited iff a range is given) its position limit in
//!   [`JointLimits`](crate::JointLimits); its effort limit is the torque MuJoCo lets its
//!   actuators apply: each actuator's force clamped to its `forcerange` (when
//!   `forcelimited`, "auto" as for ranges; a `<motor>`'s force is its control, clamped first to
//!   its `ctrlrange`), times its gear, summed over the actuators with a joint transmission on
//!   the joint, the sum clamped to the joint's `actuatorfrcrange` (which alone bounds it when
//!   an actuator of the joint is unbounded, or none drives it); the smaller magnitude of the
//!   two bounds when they differ, none when they do not hold zero (each with a warning). This
//!   is exact for motors; another actuator's `ctrlrange` bounds its force only through its
//!   gain and bias, which depend on the state, and is not read (a warning names them), and an
//!   actuator moving the chain through a site, body or slider-crank is not counted (a warning
//!   names it): the limit is then what forcerange and actuatorfrcrange allow. `frictionloss`
//!   is ignored with a warning (a constraint, in neither H nor the bias);
//! - `<include file>`s are found as MuJoCo finds them: the path (relative, `..` allowed, or
//!   absolute: the reader confines nothing that MuJoCo would not, the top file itself being
//!   anywhere the user names) taken from the top file's folder first, then from the including
//!   file's; only regular files (links followed) are read, a FIFO or a device refused as such;
//!   assets, visuals, sensors, contacts, keyframes, cameras and lights are never read, and
//!   meshes never are: a mesh, hfield or sdf geom whose mass is needed is refused by name.
//!
//! An attribute's value is normalised as XML does (a line break or tab written in it is a
//! space); a message shows a value as the file writes it (its default class's text when it
//! comes from one), and escapes any control character left (as `\n`), so it is one line.
//!
//! Refused by name, each a one-line [`UrdfError`] (the file, the element: its name, or its
//! place such as `body "arm"/geom[1]`, the value and why, with its line): slide, ball and free
//! joints, several joints in one body, a nonzero `ref`, a negative `armature` or `damping`
//! (MuJoCo accepts them), springs (`stiffness`, `springdamper`)
//! and nonlinear damping on the chain; `gravcomp`, planes, `replicate`, `attach`,
//! `composite`, `flexcomp` and `plugin` on a moving body; tendons, equality constraints and
//! flexes on the chain's joints or moving bodies; `settotalmass`, `coordinate="global"`,
//! `shellinertia`, `fitscale`; unknown elements and attributes (as MuJoCo refuses them), a
//! malformed or non-finite number; and hostile input: a `<!DOCTYPE>` (no entity is ever
//! expanded), nesting deeper than [`MAX_DEPTH`], a file above [`MAX_FILE_BYTES`] (never read
//! beyond it, whatever its size claims) or not a regular file, an attribute
//! above [`MAX_ATTRIBUTE_BYTES`], more than [`MAX_ELEMENTS`] elements or [`MAX_BODIES`]
//! bodies or joints, includes beyond [`MAX_INCLUDES`] files or [`MAX_INCLUDE_DEPTH`] deep.

mod actuators;
mod chain;
mod coupling;
mod elements;
mod inertia;
mod model;
mod schema;
mod spec;
mod tree;
mod values;
mod xml;

pub use tree::MAX_BODIES;
pub use xml::{
    MAX_ATTRIBUTE_BYTES, MAX_DEPTH, MAX_ELEMENTS, MAX_FILE_BYTES, MAX_INCLUDE_DEPTH, MAX_INCLUDES,
};

use crate::error::UrdfError;
pub use spec::{MjcfChain, MjcfSpec, MjcfTip};
use std::path::Path;

/// Reads the MJCF file at `path` (its includes beside it) and takes its chain
/// ([`from_text`]); `shown` names the file in errors (as the user wrote it). Only a regular
/// file (symbolic links followed) of at most [`MAX_FILE_BYTES`] is read.
pub fn load(path: &Path, shown: &str, spec: &MjcfSpec) -> Result<MjcfChain, UrdfError> {
    let fail = |why: String| UrdfError::new(shown, "", "", why);
    let bytes = crate::files::read_regular(path, MAX_FILE_BYTES).map_err(|e| match e {
        crate::files::Unread::TooLarge | crate::files::Unread::NotRegular => {
            fail(e.why(MAX_FILE_BYTES))
        }
        _ => fail(format!(
            "cannot read the MJCF file: {}",
            e.why(MAX_FILE_BYTES)
        )),
    })?;
    let text = String::from_utf8(bytes).map_err(|_| fail("is not UTF-8 text".into()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    from_text(&text, shown, Some(dir), spec)
}

/// Takes the chain `spec` names from MJCF text; `shown` names it in errors; its includes
/// are read from `dir` (`None`: an include is refused).
pub fn from_text(
    text: &str,
    shown: &str,
    dir: Option<&Path>,
    spec: &MjcfSpec,
) -> Result<MjcfChain, UrdfError> {
    let doc = xml::read_document(text, shown, dir)?;
    let model = model::read_model(&doc)?;
    let bodies = tree::read_bodies(&model)?;
    chain::reduce(&model, &bodies, spec)
}
