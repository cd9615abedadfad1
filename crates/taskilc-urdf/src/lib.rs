//! URDF robot descriptions as taskilc robots.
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
//!   inertia tensor; a link without `<inertial>` is massless;
//! - `<visual>`, `<collision>` and meshes (`package://` paths or files) are never read;
//! - `<limit>` of a revolute joint gives its position range and its effort (torque) and
//!   velocity limits ([`JointLimits`]); a continuous joint has no position range;
//! - prismatic, floating, planar and spherical joints on the chain, and `<mimic>` joints on the
//!   chain, are refused by name (the dynamics are of revolute chains with independent joints).
//!
//! Every refusal is a [`UrdfError`]: the file, the element (a link or joint by name), the value
//! and what is wrong.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::collections::HashMap;
use std::path::Path;
use taskilc::{Joint, Link, ModelError, Robot};

/// Why a URDF file could not be made into a robot: the file, the element (`joint "elbow"`,
/// `link "forearm"`, or empty for the whole file), the value and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.line())]
pub struct UrdfError {
    /// The URDF file, as the user named it.
    pub file: String,
    /// The element: `joint "NAME"`, `link "NAME"`, or empty.
    pub element: String,
    /// The offending value as text, or empty.
    pub value: String,
    /// What is wrong.
    pub reason: String,
}

impl UrdfError {
    fn new(
        file: &str,
        element: impl Into<String>,
        value: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        let mut value: String = value.into();
        if value.chars().count() > 80 {
            value = value.chars().take(77).collect::<String>() + "...";
        }
        UrdfError {
            file: file.to_string(),
            element: element.into(),
            value,
            reason: reason.into(),
        }
    }

    /// The one-line message.
    pub fn line(&self) -> String {
        let mut out = format!("{}: ", self.file);
        if !self.element.is_empty() {
            out.push_str(&self.element);
            if !self.value.is_empty() {
                out.push_str(" = ");
                out.push_str(&self.value);
            }
            out.push_str(": ");
        }
        out.push_str(&self.reason);
        out
    }
}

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
}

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
}

/// Reads the URDF file at `path` and takes its chain ([`from_text`]); `shown` names the file in
/// errors (as the user wrote it).
pub fn load(path: &Path, shown: &str, spec: &ChainSpec) -> Result<UrdfChain, UrdfError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        let why = match e.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            _ => e.to_string(),
        };
        UrdfError::new(shown, "", "", format!("cannot read the URDF file: {why}"))
    })?;
    from_text(&text, shown, spec)
}

/// A rigid body's mass (kg), centre of mass (m) and inertia about it (kg m²), in one frame.
#[derive(Clone, Copy, Debug)]
struct Body {
    mass: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
}

impl Body {
    const EMPTY: Body = Body {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// This body seen from a frame in which its own frame sits at `origin`, turned by `rotation`.
    fn moved(&self, rotation: &Matrix3<f64>, origin: &Vector3<f64>) -> Body {
        Body {
            mass: self.mass,
            com: rotation * self.com + origin,
            inertia: rotation * self.inertia * rotation.transpose(),
        }
    }

    /// The two bodies as one rigid body: masses added, inertias carried to the combined centre
    /// of mass by the parallel-axis theorem.
    fn merged(&self, other: &Body) -> Body {
        // a massless, inertia-free part changes nothing (and leaves the numbers exact)
        let empty = |b: &Body| b.mass == 0.0 && b.inertia == Matrix3::zeros();
        if empty(other) {
            return *self;
        }
        if empty(self) {
            return *other;
        }
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Body {
                mass,
                com: Vector3::zeros(),
                inertia: self.inertia + other.inertia,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &Body| {
            let d = b.com - com;
            b.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        Body {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }
}

/// A pose's translation and rotation (URDF `<origin xyz rpy>`).
fn pose(p: &urdf_rs::Pose) -> (Vector3<f64>, Matrix3<f64>) {
    (
        Vector3::from(p.xyz.0),
        *Rotation3::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]).matrix(),
    )
}

/// A link's own inertial parameters in its frame.
fn link_body(link: &urdf_rs::Link) -> Body {
    let i = &link.inertial;
    let (origin, rotation) = pose(&i.origin);
    let t = &i.inertia;
    let tensor = Matrix3::new(
        t.ixx, t.ixy, t.ixz, //
        t.ixy, t.iyy, t.iyz, //
        t.ixz, t.iyz, t.izz,
    );
    Body {
        mass: i.mass.value,
        com: origin,
        inertia: rotation * tensor * rotation.transpose(),
    }
}

fn fmt3(v: &[f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

/// The text without its `<visual>`, `<collision>` and `<material>` elements, which the dynamics
/// never read (and which the parser would refuse for details urdfdom allows, such as a
/// `<texture/>` without a file); refused with its line if it is not well-formed XML.
fn without_appearance(text: &str, file: &str) -> Result<String, UrdfError> {
    use quick_xml::events::{BytesStart, Event};
    let appearance = |name: &[u8]| matches!(name, b"visual" | b"collision" | b"material");
    let line_at = |at: usize| text[..at.min(text.len())].matches('\n').count() + 1;
    let bad = |why: String| UrdfError::new(file, "", "", format!("not well-formed XML{why}"));
    let mut reader = quick_xml::Reader::from_str(text);
    let mut cuts: Vec<(usize, usize)> = Vec::new();
    // the elements open, innermost last: name and where each opened; and the appearance
    // element being cut, with the depth it opened at
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut skip = None::<(usize, usize)>;
    // the link or joint being read (for messages), and the children it must have seen
    let mut owner = String::new();
    let mut seen: Vec<&'static str> = Vec::new();
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            bad(format!(
                " at line {}: {e}",
                line_at(reader.error_position() as usize)
            ))
        })?;
        // only the robot's own links and joints (not a <transmission>'s <joint>, say)
        let dynamics = |open: &[(String, usize)]| {
            open.len() >= 2 && matches!(open[1].0.as_str(), "link" | "joint")
        };
        let element = |e: &BytesStart, owner: &mut String, seen: &mut Vec<&'static str>| {
            check_element(e, owner, seen, file, line_at(before))
        };
        match event {
            Event::Start(e) => {
                open.push((
                    String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                    before,
                ));
                if skip.is_none() && appearance(e.name().as_ref()) {
                    skip = Some((before, open.len()));
                }
                if skip.is_none() && dynamics(&open) {
                    element(&e, &mut owner, &mut seen)?;
                }
            }
            Event::End(e) => {
                if let Some((start, depth)) = skip
                    && depth == open.len()
                {
                    cuts.push((start, reader.buffer_position() as usize));
                    skip = None;
                }
                let inside = dynamics(&open);
                if let Some((_, at)) = open.pop()
                    && skip.is_none()
                    && inside
                {
                    finish_element(e.name().as_ref(), &owner, &seen, file, line_at(at))?;
                }
            }
            Event::Empty(e) if skip.is_none() && appearance(e.name().as_ref()) => {
                cuts.push((before, reader.buffer_position() as usize));
            }
            Event::Empty(e) if skip.is_none() => {
                open.push((
                    String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                    before,
                ));
                if dynamics(&open) {
                    element(&e, &mut owner, &mut seen)?;
                    finish_element(e.name().as_ref(), &owner, &seen, file, line_at(before))?;
                }
                open.pop();
            }
            Event::Eof => {
                if let Some((name, at)) = open.last() {
                    return Err(bad(format!(
                        ": <{name}> at line {} is never closed",
                        line_at(*at)
                    )));
                }
                break;
            }
            _ => {}
        }
    }
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for (start, end) in cuts {
        out.push_str(&text[at..start]);
        at = end;
    }
    out.push_str(&text[at..]);
    Ok(out)
}

/// The numbers an element's attributes must hold: (attribute, how many numbers).
fn numeric_attributes(element: &[u8]) -> &'static [(&'static str, usize)] {
    match element {
        b"origin" => &[("xyz", 3), ("rpy", 3)],
        b"axis" => &[("xyz", 3)],
        b"mass" => &[("value", 1)],
        b"inertia" => &[
            ("ixx", 1),
            ("ixy", 1),
            ("ixz", 1),
            ("iyy", 1),
            ("iyz", 1),
            ("izz", 1),
        ],
        b"limit" => &[("lower", 1), ("upper", 1), ("effort", 1), ("velocity", 1)],
        _ => &[],
    }
}

/// Checks an opening element of the dynamics: a link's or joint's name, and numbers where
/// numbers belong, naming the link or joint it is in and the line.
fn check_element(
    e: &quick_xml::events::BytesStart,
    owner: &mut String,
    seen: &mut Vec<&'static str>,
    file: &str,
    line: usize,
) -> Result<(), UrdfError> {
    let tag = e.name().as_ref().to_vec();
    let attr = |key: &str| -> Option<String> {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref() == key.as_bytes())
            .map(|a| String::from_utf8_lossy(&a.value).into_owned())
    };
    let tag_name = String::from_utf8_lossy(&tag).into_owned();
    if tag == b"link" || tag == b"joint" {
        let Some(name) = attr("name") else {
            return Err(UrdfError::new(
                file,
                format!("<{tag_name}>"),
                "",
                format!("has no name attribute (line {line})"),
            ));
        };
        *owner = format!("{tag_name} {name:?}");
        seen.clear();
        if tag == b"joint" && attr("type").is_none() {
            return Err(UrdfError::new(
                file,
                owner.clone(),
                "",
                format!("has no type attribute (line {line})"),
            ));
        }
    }
    for (known, _) in [("mass", 0), ("inertia", 0), ("parent", 0), ("child", 0)] {
        if tag == known.as_bytes() {
            seen.push(known);
        }
    }
    if (tag == b"parent" || tag == b"child") && attr("link").is_none() {
        return Err(UrdfError::new(
            file,
            owner.clone(),
            "",
            format!("<{tag_name}> has no link attribute (line {line})"),
        ));
    }
    for &(key, count) in numeric_attributes(&tag) {
        let Some(text) = attr(key) else { continue };
        let numbers: Vec<&str> = text.split_whitespace().collect();
        let parsed = numbers.iter().all(|n| n.parse::<f64>().is_ok());
        if numbers.len() != count || !parsed {
            let want = if count == 1 {
                "a number".to_string()
            } else {
                format!("{count} numbers")
            };
            return Err(UrdfError::new(
                file,
                owner.clone(),
                format!("<{tag_name} {key}=\"{text}\">"),
                format!("{key} must be {want} (line {line})"),
            ));
        }
    }
    Ok(())
}

/// Checks a closing element of the dynamics: an inertial with its mass and inertia, a joint
/// with its parent and child.
fn finish_element(
    tag: &[u8],
    owner: &str,
    seen: &[&'static str],
    file: &str,
    line: usize,
) -> Result<(), UrdfError> {
    let needs: &[&str] = match tag {
        b"inertial" => &["mass", "inertia"],
        b"joint" => &["parent", "child"],
        _ => &[],
    };
    for need in needs {
        if !seen.contains(need) {
            return Err(UrdfError::new(
                file,
                owner.to_string(),
                "",
                format!(
                    "<{}> at line {line} has no <{need}>",
                    String::from_utf8_lossy(tag)
                ),
            ));
        }
    }
    Ok(())
}

/// Takes the chain `spec` names from URDF text; `file` names it in errors.
pub fn from_text(text: &str, file: &str, spec: &ChainSpec) -> Result<UrdfChain, UrdfError> {
    let text = without_appearance(text, file)?;
    let urdf = urdf_rs::read_from_string(&text).map_err(|e| {
        let msg = e.to_string().replace('\n', " ");
        UrdfError::new(file, "", "", format!("not a readable URDF file: {msg}"))
    })?;
    let err = |element: String, value: String, reason: String| {
        Err(UrdfError::new(file, element, value, reason))
    };
    let link_el = |name: &str| format!("link {name:?}");
    let joint_el = |name: &str| format!("joint {name:?}");

    let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
    for l in &urdf.links {
        if links.insert(l.name.as_str(), l).is_some() {
            return err(link_el(&l.name), String::new(), "is defined twice".into());
        }
        let i = &l.inertial;
        let m = i.mass.value;
        if !(m.is_finite() && m >= 0.0) {
            return err(
                link_el(&l.name),
                m.to_string(),
                "mass must be finite and not negative".into(),
            );
        }
        let t = &i.inertia;
        let entries = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
        let placement = i.origin.xyz.iter().chain(i.origin.rpy.iter());
        if !entries.iter().chain(placement).all(|x| x.is_finite()) {
            return err(
                link_el(&l.name),
                format!("{entries:?}"),
                "inertial values must be finite".into(),
            );
        }
    }
    // each link's parent joint, and each link's child joints
    let mut parent_of: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    let mut joint_names = std::collections::HashSet::new();
    for j in &urdf.joints {
        if !joint_names.insert(j.name.as_str()) {
            return err(joint_el(&j.name), String::new(), "is defined twice".into());
        }
        for end in [&j.parent.link, &j.child.link] {
            if !links.contains_key(end.as_str()) {
                return err(
                    joint_el(&j.name),
                    end.clone(),
                    "names a link the file does not define".into(),
                );
            }
        }
        if parent_of.insert(j.child.link.as_str(), j).is_some() {
            return err(
                link_el(&j.child.link),
                String::new(),
                "is the child of two joints: a URDF file is a tree".into(),
            );
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    // a tree: walking up from any link ends at a root within as many steps as there are joints
    for l in &urdf.links {
        let mut at = l.name.as_str();
        let mut steps = 0;
        while let Some(j) = parent_of.get(at) {
            at = j.parent.link.as_str();
            steps += 1;
            if steps > urdf.joints.len() {
                return err(
                    link_el(&l.name),
                    String::new(),
                    "lies on a loop of joints: a URDF file is a tree".into(),
                );
            }
        }
    }
    let roots: Vec<&str> = urdf
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_of.contains_key(l))
        .collect();
    let base = match &spec.base_link {
        Some(b) => {
            if !links.contains_key(b.as_str()) {
                return err(
                    "robot.base_link".into(),
                    b.clone(),
                    format!(
                        "no such link in the file ({})",
                        names(urdf.links.iter().map(|l| &l.name))
                    ),
                );
            }
            b.clone()
        }
        None => match roots.as_slice() {
            [root] => root.to_string(),
            [] => {
                return err(
                    String::new(),
                    String::new(),
                    "has no root link: its joints form a loop".into(),
                );
            }
            many => {
                return err(
                    String::new(),
                    String::new(),
                    format!(
                        "has {} root links ({}): a URDF file is one tree",
                        many.len(),
                        names(many.iter())
                    ),
                );
            }
        },
    };
    let tip = match &spec.tip_link {
        Some(t) => {
            if !links.contains_key(t.as_str()) {
                return err(
                    "robot.tip_link".into(),
                    t.clone(),
                    format!(
                        "no such link in the file ({})",
                        names(urdf.links.iter().map(|l| &l.name))
                    ),
                );
            }
            t.clone()
        }
        None => {
            let leaves: Vec<&str> = urdf
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|l| !children.contains_key(l))
                .collect();
            match leaves.as_slice() {
                [leaf] => leaf.to_string(),
                _ => {
                    return err(
                        "robot.tip_link".into(),
                        String::new(),
                        format!(
                            "is needed: the file has {} leaf links ({})",
                            leaves.len(),
                            names(leaves.iter())
                        ),
                    );
                }
            }
        }
    };
    // the joints from the base down to the tip
    let mut path: Vec<&urdf_rs::Joint> = Vec::new();
    let mut at = tip.as_str();
    while at != base {
        let Some(j) = parent_of.get(at) else {
            return err(
                "robot.base_link".into(),
                base.clone(),
                format!("is not an ancestor of the tip link {tip:?}"),
            );
        };
        path.push(j);
        at = j.parent.link.as_str();
        if path.len() > urdf.joints.len() {
            return err(
                String::new(),
                String::new(),
                "its joints form a loop".into(),
            );
        }
    }
    path.reverse();
    let on_path: Vec<&str> = path.iter().map(|j| j.name.as_str()).collect();

    // walk down: fixed joints accumulate into the placement of the next movable joint, links
    // rigidly attached merge into the current moving body
    let mut joints: Vec<Joint> = Vec::new();
    let mut bodies: Vec<Body> = Vec::new();
    let mut joint_names = Vec::new();
    let mut link_names = Vec::new();
    let mut limits = Vec::new();
    // the frame of the link reached, in the current moving frame (or the base frame)
    let (mut origin, mut rotation) = (Vector3::zeros(), Matrix3::identity());
    let mut link = base.as_str();
    for j in &path {
        let (o, r) = pose(&j.origin);
        for (what, v) in [
            ("origin xyz", &j.origin.xyz.0),
            ("origin rpy", &j.origin.rpy.0),
            ("axis", &j.axis.xyz.0),
        ] {
            if !v.iter().all(|x| x.is_finite()) {
                return err(joint_el(&j.name), fmt3(v), format!("{what} must be finite"));
            }
        }
        // the subtrees off the chain at the link reached belong to the body that carries it
        let here = attached(link, &on_path, &children, &links).moved(&rotation, &origin);
        if let Some(b) = bodies.last_mut() {
            *b = b.merged(&here);
        }
        match j.joint_type {
            urdf_rs::JointType::Fixed => {
                origin += rotation * o;
                rotation *= r;
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                if let Some(m) = &j.mimic {
                    return err(
                        joint_el(&j.name),
                        m.joint.clone(),
                        "mimics another joint: coupled joints on the chain are not supported"
                            .into(),
                    );
                }
                let axis = Vector3::from(j.axis.xyz.0);
                if axis.norm().is_nan() || axis.norm() <= 1e-12 {
                    return err(
                        joint_el(&j.name),
                        fmt3(&j.axis.xyz.0),
                        "a movable joint needs a non-zero axis".into(),
                    );
                }
                joints.push(Joint {
                    origin: origin + rotation * o,
                    rotation: rotation * r,
                    axis: Unit::new_normalize(axis),
                });
                bodies.push(Body::EMPTY);
                joint_names.push(j.name.clone());
                link_names.push(j.child.link.clone());
                limits.push(joint_limits(j, file)?);
                (origin, rotation) = (Vector3::zeros(), Matrix3::identity());
            }
            ref other => {
                return err(
                    joint_el(&j.name),
                    format!("{other:?}").to_lowercase(),
                    "only revolute, continuous and fixed joints can be on the chain".into(),
                );
            }
        }
        link = j.child.link.as_str();
        let own = link_body(links[link]).moved(&rotation, &origin);
        if let Some(b) = bodies.last_mut() {
            *b = b.merged(&own);
        }
    }
    // what hangs off the tip, and the tool point, in the last moving frame
    let here = attached(link, &on_path, &children, &links).moved(&rotation, &origin);
    if let Some(b) = bodies.last_mut() {
        *b = b.merged(&here);
    }
    if joints.is_empty() {
        return err(
            String::new(),
            String::new(),
            format!("the chain from {base:?} to {tip:?} has no revolute or continuous joint"),
        );
    }
    let tool = origin + rotation * spec.tool;
    let robot_links: Vec<Link> = bodies
        .iter()
        .map(|b| Link {
            mass: b.mass,
            com: b.com,
            // symmetric to round-off after the rotations
            inertia: (b.inertia + b.inertia.transpose()) * 0.5,
        })
        .collect();
    let name = if urdf.name.is_empty() {
        "urdf".to_string()
    } else {
        urdf.name.clone()
    };
    let robot = Robot::new(name, joints, robot_links, tool, spec.gravity).map_err(|e| {
        let (index, reason) = match &e {
            ModelError::NotPositive { index, value, .. } => (
                Some(*index),
                format!(
                    "the body it moves (link {:?} and what is fixed to it) has mass {value}: a moving body needs mass",
                    link_names[*index]
                ),
            ),
            ModelError::BadLink { index, reason } => (
                Some(*index),
                format!("the body it moves (link {:?} and what is fixed to it): {reason}", link_names[*index]),
            ),
            other => (None, other.to_string()),
        };
        match index {
            Some(i) => UrdfError::new(file, joint_el(&joint_names[i]), "", reason),
            None => UrdfError::new(file, "", "", reason),
        }
    })?;
    Ok(UrdfChain {
        robot,
        joint_names,
        link_names,
        limits,
        base_link: base,
        tip_link: tip,
    })
}

/// The limits of a revolute (position, effort, velocity) or continuous (effort, velocity)
/// joint; a value the file leaves at zero, or does not give, is no limit.
fn joint_limits(j: &urdf_rs::Joint, file: &str) -> Result<JointLimits, UrdfError> {
    let l = &j.limit;
    let positive = |v: f64| (v.is_finite() && v > 0.0).then_some(v);
    for (what, v) in [("effort", l.effort), ("velocity", l.velocity)] {
        if v < 0.0 || v.is_nan() {
            return Err(UrdfError::new(
                file,
                format!("joint {:?}", j.name),
                format!("{what} {v}"),
                format!("the limit's {what} must not be negative"),
            ));
        }
    }
    let position = match j.joint_type {
        urdf_rs::JointType::Revolute
            if l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper =>
        {
            Some((l.lower, l.upper))
        }
        urdf_rs::JointType::Revolute if l.lower > l.upper => {
            return Err(UrdfError::new(
                file,
                format!("joint {:?}", j.name),
                format!("lower {} upper {}", l.lower, l.upper),
                "the limit's lower bound is above its upper bound",
            ));
        }
        _ => None,
    };
    Ok(JointLimits {
        position,
        effort: positive(l.effort),
        velocity: positive(l.velocity),
    })
}

/// Everything rigidly hanging off `link` through joints that are not on the chain (held at
/// zero), in `link`'s frame.
fn attached(
    link: &str,
    on_path: &[&str],
    children: &HashMap<&str, Vec<&urdf_rs::Joint>>,
    links: &HashMap<&str, &urdf_rs::Link>,
) -> Body {
    let mut total = Body::EMPTY;
    for j in children.get(link).into_iter().flatten() {
        if on_path.contains(&j.name.as_str()) {
            continue;
        }
        let (o, r) = pose(&j.origin);
        let child = j.child.link.as_str();
        let sub = link_body(links[child]).merged(&attached(child, on_path, children, links));
        total = total.merged(&sub.moved(&r, &o));
    }
    total
}

fn names<S: AsRef<str>>(items: impl Iterator<Item = S>) -> String {
    let all: Vec<String> = items.map(|s| format!("{:?}", s.as_ref())).collect();
    if all.len() > 8 {
        format!("{}, ... {} in all", all[..8].join(", "), all.len())
    } else {
        all.join(", ")
    }
}
