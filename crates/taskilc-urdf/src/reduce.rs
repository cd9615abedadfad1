//! The tree reduced to the chain: moving joints base to tip, fixed parts and side trees merged
//! into the moving link above them.

use crate::body::{Body, link_body, pose};
use crate::chain::{ChainSpec, JointLimits, UrdfChain};
use crate::error::UrdfError;
use crate::files::{MAX_FILE_BYTES, Unread, read_regular};
use crate::markup::{fmt3, without_appearance};
use crate::robot_error::robot_error;
use crate::triangle::mend_inertia;
use nalgebra::{Matrix3, Unit, Vector3};
use std::collections::HashMap;
use std::path::Path;
use taskilc::{Joint, Link, Robot};

/// Reads the URDF file at `path` and takes its chain ([`from_text`]); `shown` names the file in
/// errors (as the user wrote it). Only a regular file (symbolic links followed) of at most
/// [`MAX_FILE_BYTES`](crate::mjcf::MAX_FILE_BYTES) is read.
pub fn load(path: &Path, shown: &str, spec: &ChainSpec) -> Result<UrdfChain, UrdfError> {
    let fail = |why: String| UrdfError::new(shown, "", "", why);
    let bytes = read_regular(path, MAX_FILE_BYTES).map_err(|e| match e {
        Unread::TooLarge | Unread::NotRegular => fail(e.why(MAX_FILE_BYTES)),
        _ => fail(format!(
            "cannot read the URDF file: {}",
            e.why(MAX_FILE_BYTES)
        )),
    })?;
    let text = String::from_utf8(bytes).map_err(|_| fail("is not UTF-8 text".into()))?;
    from_text(&text, shown, spec)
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
    let mut damping = Vec::new();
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
                let d = j.dynamics.as_ref().map_or(0.0, |d| d.damping);
                if !(d.is_finite() && d >= 0.0) {
                    return err(
                        joint_el(&j.name),
                        format!("damping {d}"),
                        "the joint's <dynamics damping> must be finite and not negative".into(),
                    );
                }
                damping.push(d);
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
    let mut robot_links: Vec<Link> = bodies.iter().map(Body::link).collect();
    let mut warnings = Vec::new();
    for (i, l) in robot_links.iter_mut().enumerate() {
        let what = format!(
            "the body it moves (link {:?} and what is fixed to it)",
            link_names[i]
        );
        let (mended, warning) = mend_inertia(
            &l.inertia,
            spec.inertia,
            file,
            &joint_el(&joint_names[i]),
            &what,
        )?;
        l.inertia = mended;
        warnings.extend(warning);
    }
    let name = if urdf.name.is_empty() {
        "urdf".to_string()
    } else {
        urdf.name.clone()
    };
    let robot = Robot::new(name, joints, robot_links, tool, spec.gravity).map_err(|e| {
        robot_error(
            &e,
            "link",
            &link_names,
            |i, reason| UrdfError::new(file, joint_el(&joint_names[i]), "", reason),
            |reason| UrdfError::new(file, "", "", reason),
        )
    })?;
    Ok(UrdfChain {
        robot,
        joint_names,
        link_names,
        damping,
        limits,
        base_link: base,
        tip_link: tip,
        warnings,
    })
}

/// The limits of a revolute (position, effort, velocity) or continuous (effort, velocity)
/// joint; a value the file leaves at zero, or does not give, is no limit.
pub(crate) fn joint_limits(j: &urdf_rs::Joint, file: &str) -> Result<JointLimits, UrdfError> {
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
pub(crate) fn attached(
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

pub(crate) fn names<S: AsRef<str>>(items: impl Iterator<Item = S>) -> String {
    let all: Vec<String> = items.map(|s| format!("{:?}", s.as_ref())).collect();
    if all.len() > 8 {
        format!("{}, ... {} in all", all[..8].join(", "), all.len())
    } else {
        all.join(", ")
    }
}
