//! The `[robot]` table as a [`Robot`](taskilc::Robot): a planar chain, a serial chain joint by
//! joint, a URDF file or an MJCF file, with its task coordinates.

use super::checks::{finite, positive_reason};
use crate::error::InputError;
use crate::files::Files;
use crate::schema::*;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use taskilc::JointLimits;
use taskilc::error::list;
use taskilc::{Joint, Link, ModelError, Robot};

/// The `[robot]` table built: the robot, the joint limits its file gives (as `robot.limits`
/// asks), what reading the file warns of, and the joints' names (the file's, base to tip; `q1`,
/// `q2`, ... for a chain given in the experiment file, as the trial CSVs name its columns).
#[derive(Clone, Debug)]
pub struct BuiltRobot {
    /// The robot, its task not yet set.
    pub robot: Robot,
    /// The joint limits of its file, if it gives any and `robot.limits` reads them.
    pub limits: Option<JointLimits>,
    /// What reading its file warns of, one line each.
    pub warnings: Vec<String>,
    /// The joints' names, base to tip.
    pub joint_names: Vec<String>,
}

/// `[robot]`: a planar chain from link lists, a serial chain joint by joint, or a chain of a
/// URDF or MJCF file (found in `files`).
pub fn robot(
    spec: &RobotSpec,
    name: &str,
    source: &str,
    files: &Files,
) -> Result<BuiltRobot, InputError> {
    let given = |robot: Robot| {
        let joint_names = (1..=robot.dof()).map(|i| format!("q{i}")).collect();
        BuiltRobot {
            robot,
            limits: None,
            warnings: Vec::new(),
            joint_names,
        }
    };
    match spec {
        RobotSpec::Planar(p) => planar(p, name, source).map(given),
        RobotSpec::Serial(s) => serial(s, name, source).map(given),
        RobotSpec::Urdf(u) => {
            let chain = urdf(u, source, files)?;
            let mut warnings = chain.warnings;
            let given = chain.damping.iter().any(|&d| d != 0.0);
            let robot = match u.damping {
                Some(FromFile::File) => {
                    chain
                        .robot
                        .with_joint_damping(&chain.damping)
                        .map_err(|e| {
                            InputError::new(source, "robot.damping", "\"file\"", e.to_string())
                        })?
                }
                None if given => {
                    warnings.push(format!(
                        "{}: the file's joint damping ({} N m s/rad, <dynamics damping>) is left out: robot.damping = \"file\" applies it, \"ignore\" says so",
                        u.file,
                        list(&chain.damping)
                    ));
                    chain.robot
                }
                _ => chain.robot,
            };
            Ok(BuiltRobot {
                limits: file_limits(&chain.limits, u.limits),
                robot,
                warnings,
                joint_names: chain.joint_names,
            })
        }
        RobotSpec::Mjcf(m) => mjcf(m, source, files).map(|chain| BuiltRobot {
            limits: file_limits(&chain.limits, m.limits),
            robot: chain.robot,
            warnings: chain.warnings,
            joint_names: chain.joint_names,
        }),
    }
}

/// The joint limits a robot file gives, as `robot.limits` asks; `None` where it gives none.
fn file_limits(given: &[taskilc_urdf::JointLimits], spec: LimitsSpec) -> Option<JointLimits> {
    let any = given
        .iter()
        .any(|l| l.position.is_some() || l.effort.is_some());
    (spec != LimitsSpec::Ignore && any).then(|| JointLimits {
        position: given.iter().map(|l| l.position).collect(),
        effort: given.iter().map(|l| l.effort).collect(),
        enforce: spec == LimitsSpec::Enforce,
    })
}

/// A robot file's refusal as an input error: one about a `robot.*` field names the experiment
/// file and the field (and the robot file in the reason), one about the file's content names
/// the robot file and its element.
fn file_error(e: taskilc_urdf::UrdfError, source: &str, shown: &str) -> InputError {
    if e.element.starts_with("robot.") {
        let mut err = InputError::new(source, e.element, format!("{:?}", e.value), e.reason);
        err.reason.push_str(&format!(" ({shown})"));
        err
    } else {
        InputError {
            file: e.file,
            path: e.element,
            value: e.value,
            reason: e.reason,
            line: None,
            set_by: None,
        }
    }
}

/// The chain of a URDF robot. A refusal about the file's content names the URDF file and the
/// element; one about `base_link` or `tip_link` names the experiment file and the field.
pub fn urdf(
    u: &UrdfRobotSpec,
    source: &str,
    files: &Files,
) -> Result<taskilc_urdf::UrdfChain, InputError> {
    finite(source, "robot.gravity_mps2", &u.gravity_mps2)?;
    finite(source, "robot.tool_m", &u.tool_m)?;
    let (text, shown) = files.read(&u.file).map_err(|why| {
        InputError::new(
            source,
            "robot.file",
            format!("{:?}", u.file),
            format!("cannot read the URDF file: {why}"),
        )
    })?;
    let spec = taskilc_urdf::ChainSpec {
        base_link: u.base_link.clone(),
        tip_link: u.tip_link.clone(),
        tool: u.tool_m.into(),
        gravity: u.gravity_mps2.into(),
        inertia: match u.inertia {
            InertiaSpec::Warn => taskilc_urdf::InertiaCheck::Warn,
            InertiaSpec::Strict => taskilc_urdf::InertiaCheck::Strict,
        },
    };
    taskilc_urdf::from_text(&text, &shown, &spec).map_err(|e| file_error(e, source, &shown))
}

/// The chain of an MJCF robot, its `<include>`s read beside it. Refusals as for
/// [`urdf`]; `tip_body` and `tip_site` together are refused.
pub fn mjcf(
    m: &MjcfRobotSpec,
    source: &str,
    files: &Files,
) -> Result<taskilc_urdf::mjcf::MjcfChain, InputError> {
    if let Some(g) = &m.gravity_mps2 {
        finite(source, "robot.gravity_mps2", g)?;
    }
    finite(source, "robot.tool_m", &m.tool_m)?;
    let tip = match (&m.tip_body, &m.tip_site) {
        (Some(_), Some(site)) => {
            return Err(InputError::new(
                source,
                "robot.tip_site",
                format!("{site:?}"),
                "give robot.tip_body or robot.tip_site, not both",
            ));
        }
        (Some(body), None) => taskilc_urdf::mjcf::MjcfTip::Body(body.clone()),
        (None, Some(site)) => taskilc_urdf::mjcf::MjcfTip::Site(site.clone()),
        (None, None) => taskilc_urdf::mjcf::MjcfTip::Default,
    };
    let (text, shown) = files.read(&m.file).map_err(|why| {
        InputError::new(
            source,
            "robot.file",
            format!("{:?}", m.file),
            format!("cannot read the MJCF file: {why}"),
        )
    })?;
    let spec = taskilc_urdf::mjcf::MjcfSpec {
        base_body: m.base_body.clone(),
        tip,
        tool: m.tool_m.into(),
        gravity: m.gravity_mps2.map(Into::into),
        armature: m.armature == FromFile::File,
        damping: m.damping == FromFile::File,
        inertia: match m.inertia {
            InertiaSpec::Warn => taskilc_urdf::InertiaCheck::Warn,
            InertiaSpec::Strict => taskilc_urdf::InertiaCheck::Strict,
        },
    };
    let dir = files.folder_of(&m.file);
    taskilc_urdf::mjcf::from_text(&text, &shown, dir.as_deref(), &spec)
        .map_err(|e| file_error(e, source, &shown))
}

pub(super) fn planar(p: &PlanarRobotSpec, name: &str, source: &str) -> Result<Robot, InputError> {
    let n = p.lengths_m.len();
    if n == 0 || n > taskilc::MAX_DOF {
        return Err(InputError::new(
            source,
            "robot.lengths_m",
            list(&p.lengths_m),
            format!("needs 1 to {} links", taskilc::MAX_DOF),
        ));
    }
    Robot::planar(name, &p.lengths_m, &p.com_m, &p.masses_kg, &p.inertias_kgm2).map_err(|e| {
        let field = |what: &str| match what {
            "lengths" => "robot.lengths_m",
            "inertias_z" => "robot.inertias_kgm2",
            "mass" | "masses" => "robot.masses_kg",
            "coms" => "robot.com_m",
            _ => "robot",
        };
        match e {
            ModelError::Length { what, got, .. } => {
                let values = match what {
                    "coms" => &p.com_m,
                    "masses" => &p.masses_kg,
                    _ => &p.inertias_kgm2,
                };
                InputError::new(
                    source,
                    field(what),
                    list(values),
                    format!("has {got} entries, robot.lengths_m has {n}"),
                )
            }
            ModelError::NotPositive { what, index, value } => InputError::new(
                source,
                format!("{}[{}]", field(what), index + 1),
                value,
                positive_reason(value),
            ),
            ModelError::BadLink { index, reason } => InputError::new(
                source,
                format!("robot.com_m[{}]", index + 1),
                p.com_m[index],
                reason,
            ),
            other => InputError::about(source, "robot", other.to_string()),
        }
    })
}

pub(super) fn serial(s: &SerialRobotSpec, name: &str, source: &str) -> Result<Robot, InputError> {
    if s.joints.is_empty() || s.joints.len() > taskilc::MAX_DOF {
        return Err(InputError::new(
            source,
            "robot.joints",
            format!("{} joints", s.joints.len()),
            format!("needs 1 to {} joints", taskilc::MAX_DOF),
        ));
    }
    finite(source, "robot.gravity_mps2", &s.gravity_mps2)?;
    finite(source, "robot.tool_m", &s.tool_m)?;
    let mut joints = Vec::with_capacity(s.joints.len());
    let mut links = Vec::with_capacity(s.joints.len());
    for (i, j) in s.joints.iter().enumerate() {
        let at = |f: &str| format!("robot.joints[{}].{f}", i + 1);
        finite(source, &at("origin_m"), &j.origin_m)?;
        finite(source, &at("axis"), &j.axis)?;
        finite(source, &at("com_m"), &j.com_m)?;
        finite(source, &at("inertia_kgm2"), &j.inertia_kgm2)?;
        let rpy = j.rotation_rpy_deg.unwrap_or_default();
        finite(source, &at("rotation_rpy_deg"), &rpy)?;
        let axis = Vector3::from(j.axis);
        if axis.norm() < 1e-12 {
            return Err(InputError::new(
                source,
                at("axis"),
                list(&j.axis),
                "must not be zero",
            ));
        }
        let [ixx, iyy, izz, ixy, ixz, iyz] = j.inertia_kgm2;
        joints.push(Joint {
            origin: j.origin_m.into(),
            rotation: *Rotation3::from_euler_angles(
                rpy[0].to_radians(),
                rpy[1].to_radians(),
                rpy[2].to_radians(),
            )
            .matrix(),
            axis: Unit::new_normalize(axis),
        });
        links.push(Link {
            mass: j.mass_kg,
            com: j.com_m.into(),
            inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        });
    }
    Robot::new(name, joints, links, s.tool_m.into(), s.gravity_mps2.into()).map_err(|e| match e {
        ModelError::NotPositive { index, value, .. } => InputError::new(
            source,
            format!("robot.joints[{}].mass_kg", index + 1),
            value,
            positive_reason(value),
        ),
        ModelError::BadLink { index, reason } => InputError::new(
            source,
            format!("robot.joints[{}].inertia_kgm2", index + 1),
            list(&s.joints[index].inertia_kgm2),
            reason,
        ),
        other => InputError::about(source, "robot.joints", other.to_string()),
    })
}

/// `[task]`: the robot with its task coordinates `coordinates` (`field` names them in
/// refusals: `task.coordinates` in a file); a planar chain's are x and y.
pub fn with_task(
    robot: Robot,
    coordinates: &[TaskCoordinate],
    source: &str,
    field: &str,
) -> Result<Robot, InputError> {
    let coords: Vec<usize> = (coordinates.iter())
        .map(|c| match c {
            TaskCoordinate::X => 0,
            TaskCoordinate::Y => 1,
            TaskCoordinate::Z => 2,
        })
        .collect();
    let names: Vec<&str> = coords.iter().map(|&c| ["x", "y", "z"][c]).collect();
    let shown = format!("{names:?}");
    let Some(task) = taskilc::Task::new(&coords) else {
        return Err(InputError::new(
            source,
            field,
            shown,
            "must name 2 or 3 of \"x\", \"y\", \"z\", each once",
        ));
    };
    if task.dim() > robot.dof() {
        return Err(InputError::new(
            source,
            field,
            shown,
            format!(
                "has {} coordinates, more than the robot's {} joints",
                task.dim(),
                robot.dof()
            ),
        ));
    }
    Ok(robot.with_task(task))
}
