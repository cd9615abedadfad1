//! `[robot]` (planar, serial, URDF, MJCF), `[task]` and `[initial]`.

use serde::Deserialize;

/// `[robot]`, by its `kind`.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotSpec {
    /// `kind = "planar"`.
    Planar(PlanarRobotSpec),
    /// `kind = "serial"`.
    Serial(SerialRobotSpec),
    /// `kind = "urdf"`.
    Urdf(UrdfRobotSpec),
    /// `kind = "mjcf"`.
    Mjcf(MjcfRobotSpec),
}

/// The values `robot.kind` may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotKind {
    /// A planar chain in the horizontal plane, joints about the vertical.
    Planar,
    /// A serial chain of revolute joints, joint by joint.
    Serial,
    /// A chain of a URDF file.
    Urdf,
    /// A chain of an MJCF (MuJoCo) file.
    Mjcf,
}

/// A chain of a URDF file, from `base_link` (whose frame is the world) to `tip_link`
/// (`taskilc_urdf` says how the file becomes a robot).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfRobotSpec {
    /// `"urdf"`.
    pub kind: RobotKind,
    /// The URDF file, relative to the experiment file (absolute accepted).
    pub file: String,
    /// The chain's base link; default the file's root link.
    pub base_link: Option<String>,
    /// The chain's tip link; default the file's only leaf link.
    pub tip_link: Option<String>,
    /// The tool point in the tip link's frame (m); default its origin.
    #[serde(default, deserialize_with = "crate::schema::fixed::xyz")]
    pub tool_m: [f64; 3],
    /// Gravity in the base link's frame (m/s²); default [0, 0, -9.81].
    #[serde(
        default = "standard_gravity",
        deserialize_with = "crate::schema::fixed::xyz"
    )]
    pub gravity_mps2: [f64; 3],
    /// What the file's joint limits do: `"report"` (default), `"enforce"`, `"ignore"`.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// What an inertia tensor just outside the physical ones does: `"warn"` (default: within
    /// 1 % a warning, and mended) or `"strict"` (refused).
    #[serde(default)]
    pub inertia: InertiaSpec,
    /// The joints' `<dynamics damping>` (the robot's own viscous torque -d q̇, besides the
    /// controller's C of eq. 21): `"file"` uses it, `"ignore"` leaves it out; unset, it is left
    /// out with a warning where the file gives one (taskilc before MJCF did not read it).
    pub damping: Option<FromFile>,
}

/// A chain of an MJCF (MuJoCo XML) file, from `base_body` (whose frame is the world) to
/// `tip_body` or `tip_site` (`taskilc_urdf::mjcf` says how the file becomes a robot).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MjcfRobotSpec {
    /// `"mjcf"`.
    pub kind: RobotKind,
    /// The MJCF file, relative to the experiment file (absolute accepted); its `<include>`s
    /// are found beside it.
    pub file: String,
    /// The chain's base body; default the world body.
    pub base_body: Option<String>,
    /// The chain's tip body (the tool point is in its frame); default the only leaf body.
    pub tip_body: Option<String>,
    /// A site whose frame holds the tool point instead of a body's (not with `tip_body`).
    pub tip_site: Option<String>,
    /// The tool point in the tip's frame (m); default its origin.
    #[serde(default, deserialize_with = "crate::schema::fixed::xyz")]
    pub tool_m: [f64; 3],
    /// Gravity in the base body's frame (m/s²); default the file's `<option gravity>` (MuJoCo's
    /// default [0, 0, -9.81]).
    #[serde(default, deserialize_with = "crate::schema::fixed::xyz_opt")]
    pub gravity_mps2: Option<[f64; 3]>,
    /// What the file's joint limits do: `"report"` (default), `"enforce"`, `"ignore"`.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// What an inertia tensor just outside the physical ones does: `"warn"` (default) or
    /// `"strict"`.
    #[serde(default)]
    pub inertia: InertiaSpec,
    /// The joints' `armature` (rotor inertia on H's diagonal): `"file"` (default) or
    /// `"ignore"`.
    #[serde(default)]
    pub armature: FromFile,
    /// The joints' `damping` (the robot's own viscous torque -d q̇, on top of the controller's
    /// C of eq. 21): `"file"` (default) or `"ignore"`.
    #[serde(default)]
    pub damping: FromFile,
}

/// Whether a value the robot file gives is used.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FromFile {
    /// As the file gives it.
    #[default]
    File,
    /// Left out (zero).
    Ignore,
}

/// `robot.inertia`: what a moving body's inertia whose principal moments break the triangle
/// inequality does (`taskilc_urdf::InertiaCheck`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InertiaSpec {
    /// Within 1 % of the largest moment: a warning, and the largest moment lowered to the sum
    /// of the other two; beyond it, refused.
    #[default]
    Warn,
    /// Refused beyond round-off.
    Strict,
}

/// `robot.limits`: what the joint limits of a URDF file do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitsSpec {
    /// Each trial is checked against the position and effort limits, and what it broke is
    /// reported (when, which joint, by how much); the simulation is not changed.
    #[default]
    Report,
    /// As `report`, and the actuators saturate: the applied torque is clamped at each joint's
    /// effort limit.
    Enforce,
    /// The limits are not read.
    Ignore,
}

fn standard_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// A planar chain in the x-y plane: joints about z, link i along its own x axis.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarRobotSpec {
    /// `"planar"`.
    pub kind: RobotKind,
    /// Link lengths l_i (m).
    pub lengths_m: Vec<f64>,
    /// Joint i to the centre of mass of link i, along the link (m).
    pub com_m: Vec<f64>,
    /// Link masses (kg).
    pub masses_kg: Vec<f64>,
    /// Moments of inertia about the centre of mass, axis normal to the plane (kg m²).
    pub inertias_kgm2: Vec<f64>,
}

/// A serial chain of revolute joints in space.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SerialRobotSpec {
    /// `"serial"`.
    pub kind: RobotKind,
    /// Gravity in the world frame (m/s²).
    #[serde(deserialize_with = "crate::schema::fixed::xyz")]
    pub gravity_mps2: [f64; 3],
    /// Tool point in the last link's frame (m).
    #[serde(deserialize_with = "crate::schema::fixed::xyz")]
    pub tool_m: [f64; 3],
    /// `[[robot.joints]]`, base to tip.
    pub joints: Vec<JointSpec>,
}

/// One `[[robot.joints]]` entry: the joint and the link it moves.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Joint position in the parent link's frame (m).
    #[serde(deserialize_with = "crate::schema::fixed::xyz")]
    pub origin_m: [f64; 3],
    /// Fixed rotation from the parent frame to the joint frame at q = 0, roll-pitch-yaw (deg).
    #[serde(default, deserialize_with = "crate::schema::fixed::rpy_opt")]
    pub rotation_rpy_deg: Option<[f64; 3]>,
    /// Rotation axis in the joint frame (any length but zero).
    #[serde(deserialize_with = "crate::schema::fixed::xyz")]
    pub axis: [f64; 3],
    /// Link mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the link frame (m).
    #[serde(deserialize_with = "crate::schema::fixed::xyz")]
    pub com_m: [f64; 3],
    /// Inertia about the centre of mass, link frame: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg m²).
    #[serde(deserialize_with = "crate::schema::fixed::inertia")]
    pub inertia_kgm2: [f64; 6],
}

/// `[task]`: the task coordinates, world components of the tool point in `base`'s frame.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// 2 or 3 of "x", "y", "z", in the order of the task vector; default ["x", "y"].
    #[serde(default = "default_coordinates")]
    pub coordinates: Vec<TaskCoordinate>,
}

impl Default for TaskSpec {
    fn default() -> Self {
        TaskSpec {
            coordinates: default_coordinates(),
        }
    }
}

fn default_coordinates() -> Vec<TaskCoordinate> {
    vec![TaskCoordinate::X, TaskCoordinate::Y]
}

/// One task coordinate: a world component of the tool point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskCoordinate {
    /// World x.
    X,
    /// World y.
    Y,
    /// World z.
    Z,
}

/// `[initial]`: the start posture of every trial, at rest.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Relative joint angles (deg); with `solve`, the guess. Omitted: solved from
    /// [`DEFAULT_GUESS_DEG`] at every joint.
    pub q0_deg: Option<Vec<f64>>,
    /// With contact: move q(0) onto the constraint first.
    #[serde(default)]
    pub project_q0: bool,
    /// `"nearest"`: start from the posture nearest `q0_deg` that puts the tool on x_d(0) (and
    /// the pen on the paper).
    pub solve: Option<SolveSpec>,
}

/// The guess at every joint when `initial.q0_deg` is omitted (deg): a bent arm, away from the
/// stretched singular posture.
pub const DEFAULT_GUESS_DEG: f64 = 30.0;

/// `initial.solve`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolveSpec {
    /// The posture nearest the guess on the path's start.
    Nearest,
}
