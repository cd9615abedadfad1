//! The body tree reduced to the chain from the base body to the tip: hinge joints base to
//! tip, bodies without joints and subtrees off the chain merged into the moving body above
//! them, the joints' armature and damping and the actuators' added to them.

use super::actuators::{actuate, effort};
use super::inertia::{BodyMass, body_mass};
use super::model::Model;
use super::spec::{MjcfChain, MjcfSpec, MjcfTip};
use super::tree::{BodyDef, JointDef, JointKind};
use super::values::Pose;
use super::values::{Src, refuse};
use crate::body::Body;
use crate::chain::JointLimits;
use crate::error::UrdfError;
use crate::error::one_line;
use crate::reduce::names;
use crate::robot_error::robot_error;
use nalgebra::{Matrix3, Unit, Vector3};
use std::collections::{HashMap, HashSet};
use taskilc::{Joint, Link, Robot};

/// What the reduction needs at hand.
struct Reducer<'a, 'm> {
    model: &'m Model<'a>,
    bodies: &'m [BodyDef<'a>],
    spec: &'m MjcfSpec,
    masses: HashMap<usize, BodyMass>,
    warnings: Vec<String>,
    /// The bodies whose mass the robot carries.
    moving: HashSet<usize>,
}

fn rot(p: &Pose) -> Matrix3<f64> {
    *p.rot.to_rotation_matrix().matrix()
}

impl<'a> Reducer<'a, '_> {
    fn files(&self) -> &[String] {
        self.model.files
    }

    fn fail(&self, src: &Src, value: impl Into<String>, why: impl std::fmt::Display) -> UrdfError {
        refuse(self.files(), src, value, why)
    }

    /// A body's own mass properties (computed once).
    fn mass(&mut self, b: usize) -> Result<BodyMass, UrdfError> {
        if let Some(m) = self.masses.get(&b) {
            return Ok(*m);
        }
        let def = &self.bodies[b];
        let files = self.model.files;
        let m = body_mass(
            def,
            &self.model.compiler,
            self.spec.inertia,
            files,
            &mut self.warnings,
        )?;
        self.masses.insert(b, m);
        Ok(m)
    }

    /// Checks what a body whose mass the robot carries may not have.
    fn check_moving(&mut self, b: usize) -> Result<(), UrdfError> {
        self.moving.insert(b);
        let def = &self.bodies[b];
        if def.gravcomp != 0.0 {
            return Err(self.fail(&def.src, format!("gravcomp=\"{}\"", def.gravcomp), "gravity compensation of a moving body (a passive force, not in H or the bias) is not supported"));
        }
        if def.mocap {
            return Err(self.fail(
                &def.src,
                "mocap=\"true\"",
                "a mocap body must be a fixed child of the world (MuJoCo refuses it)",
            ));
        }
        if let Some(u) = def.unread.first() {
            return Err(self.fail(u, "", format!("<{}> on a moving body (it adds bodies or mass the reader does not model) is not supported", u.el.tag)));
        }
        if let Some(g) = def
            .geoms
            .iter()
            .find(|g| g.kind == super::tree::GeomKind::Plane)
        {
            return Err(self.fail(
                &g.src,
                "type=\"plane\"",
                "a plane is only allowed in a static body (MuJoCo refuses it)",
            ));
        }
        // MuJoCo: a body with joints needs mass and inertia, its own or a jointless child's
        if !def.joints.is_empty() && !self.massive(b)? {
            return Err(self.fail(&def.src, "", "a moving body's mass and inertia must be above 1e-15 (its own or a body fixed to it; MuJoCo refuses it)"));
        }
        Ok(())
    }

    fn massive(&mut self, b: usize) -> Result<bool, UrdfError> {
        let m = self.mass(b)?;
        if m.body.mass >= 1e-15 && m.principal.iter().all(|&x| x >= 1e-15) {
            return Ok(true);
        }
        for &c in &self.bodies[b].children {
            if self.bodies[c].joints.is_empty() && self.massive(c)? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Everything of the subtree at `b` (held at its file pose), in `b`'s frame.
    fn subtree(&mut self, b: usize) -> Result<Body, UrdfError> {
        self.check_moving(b)?;
        let mut total = self.mass(b)?.body;
        for &c in &self.bodies[b].children.clone() {
            let pose = self.bodies[c].pose;
            let sub = self.subtree(c)?.moved(&rot(&pose), &pose.pos);
            total = total.merged(&sub);
        }
        Ok(total)
    }
}

fn label_of(def: &BodyDef) -> String {
    def.name
        .clone()
        .unwrap_or_else(|| def.src.label.to_string())
}

fn joint_label(j: &JointDef) -> String {
    j.name.clone().unwrap_or_else(|| j.src.label.to_string())
}

/// The chain `spec` names, reduced to a robot.
pub(crate) fn reduce(
    model: &Model,
    bodies: &[BodyDef],
    spec: &MjcfSpec,
) -> Result<MjcfChain, UrdfError> {
    let file = model.files[0].as_str();
    let whole =
        |what: &str, value: String, why: String| Err(UrdfError::new(file, what, value, why));
    let by_name: HashMap<&str, usize> = bodies
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.name.as_deref().map(|n| (n, i)))
        .collect();
    let all_names = || names(bodies.iter().filter_map(|b| b.name.as_deref()));
    let base = match &spec.base_body {
        None => 0,
        Some(n) => match by_name.get(n.as_str()) {
            Some(&i) => i,
            None => {
                return whole(
                    "robot.base_body",
                    n.clone(),
                    format!("no such body in the file ({})", all_names()),
                );
            }
        },
    };
    let below = |b: usize| {
        let mut at = b;
        while let Some(p) = bodies[at].parent {
            if p == base {
                return true;
            }
            at = p;
        }
        false
    };
    let (tip, tip_pose, tip_name) = match &spec.tip {
        MjcfTip::Body(n) => match by_name.get(n.as_str()) {
            Some(&i) => (i, Pose::IDENTITY, n.clone()),
            None => {
                return whole(
                    "robot.tip_body",
                    n.clone(),
                    format!("no such body in the file ({})", all_names()),
                );
            }
        },
        MjcfTip::Site(n) => {
            let found = bodies.iter().enumerate().find_map(|(i, b)| {
                b.sites
                    .iter()
                    .find(|s| s.name.as_deref() == Some(n))
                    .map(|s| (i, s.pose))
            });
            match found {
                Some((i, pose)) => (i, pose, n.clone()),
                None => {
                    let sites = names(
                        bodies
                            .iter()
                            .flat_map(|b| b.sites.iter().filter_map(|s| s.name.as_deref())),
                    );
                    let why = if sites.is_empty() {
                        "no such site: the file names none".to_string()
                    } else {
                        format!("no such site in the file ({sites})")
                    };
                    return whole("robot.tip_site", n.clone(), why);
                }
            }
        }
        MjcfTip::Default => {
            let leaves: Vec<usize> = (1..bodies.len())
                .filter(|&i| bodies[i].children.is_empty() && below(i))
                .collect();
            match leaves.as_slice() {
                [one] => (*one, Pose::IDENTITY, label_of(&bodies[*one])),
                _ => {
                    let listed = names(leaves.iter().map(|&i| label_of(&bodies[i])));
                    return whole(
                        "robot.tip_body",
                        String::new(),
                        format!(
                            "is needed: the bodies below the base have {} leaves ({listed})",
                            leaves.len()
                        ),
                    );
                }
            }
        }
    };
    let base_label = label_of(&bodies[base]);
    let tip_field = match &spec.tip {
        MjcfTip::Site(_) => "robot.tip_site",
        _ => "robot.tip_body",
    };
    if tip == 0 {
        let why = match &spec.tip {
            MjcfTip::Site(_) => "the site is on the world body: the tip cannot be the world body",
            _ => "the tip cannot be the world body",
        };
        return whole(tip_field, tip_name, why.into());
    }
    if tip == base {
        return whole(
            tip_field,
            tip_name,
            "the tip is on the base body: the chain has no joint".into(),
        );
    }
    if !below(tip) {
        return whole(
            "robot.base_body",
            base_label,
            format!("is not an ancestor of the tip {tip_name:?}"),
        );
    }
    let mut path = Vec::new();
    let mut at = tip;
    while at != base {
        path.push(at);
        at = bodies[at].parent.expect("below the base");
    }
    path.reverse();

    let mut r = Reducer {
        model,
        bodies,
        spec,
        masses: HashMap::new(),
        warnings: Vec::new(),
        moving: HashSet::new(),
    };
    let options = &model.options;
    if options.fluid {
        r.warnings.push(format!("{file}: <option>: density or viscosity is not zero: MuJoCo's fluid forces (passive, not in H or the bias) are not modelled"));
    }
    let mut joints: Vec<Joint> = Vec::new();
    let mut links: Vec<Body> = Vec::new();
    let mut chain_joints: Vec<&JointDef> = Vec::new();
    let mut body_names = Vec::new();
    // the frame of the body reached, in the current moving frame (or the base's)
    let (mut origin, mut rotation) = (Vector3::zeros(), Matrix3::identity());
    for (k, &b) in path.iter().enumerate() {
        let def = &bodies[b];
        let (o, rr) = (origin + rotation * def.pose.pos, rotation * rot(&def.pose));
        if let Some(j) = def.joints.iter().find(|j| j.kind != JointKind::Hinge) {
            let kind = format!("{:?}", j.kind).to_lowercase();
            return Err(r.fail(
                &j.src,
                format!("type=\"{kind}\""),
                format!(
                    "only hinge joints can be on the chain (body {:?})",
                    label_of(def)
                ),
            ));
        }
        if def.joints.len() > 1 {
            return Err(r.fail(&def.src, format!("{} hinge joints", def.joints.len()), "several joints in one body of the chain are not supported: taskilc's links each need mass, and the link between two joints of one body would have none"));
        }
        if let Some(j) = def.joints.first() {
            if let Some(w) = check_joint(&r, j)? {
                r.warnings.push(w);
            }
            joints.push(Joint {
                origin: o + rr * j.pos,
                rotation: rr,
                axis: Unit::new_normalize(j.axis),
            });
            links.push(Body::EMPTY);
            chain_joints.push(j);
            body_names.push(label_of(def));
            (origin, rotation) = (-j.pos, Matrix3::identity());
        } else {
            (origin, rotation) = (o, rr);
        }
        if links.is_empty() {
            continue; // fixed to the base: it does not move
        }
        r.check_moving(b)?;
        let mut here = r.mass(b)?.body;
        for &c in &def.children {
            if path.get(k + 1) == Some(&c) {
                continue;
            }
            let pose = bodies[c].pose;
            here = here.merged(&r.subtree(c)?.moved(&rot(&pose), &pose.pos));
        }
        let last = links.last_mut().expect("a moving body");
        *last = last.merged(&here.moved(&rotation, &origin));
    }
    if joints.is_empty() {
        // the base's field when it cuts off joints above it on the way to the tip
        let mut above = false;
        let mut at = base;
        while let Some(p) = bodies[at].parent {
            above |= !bodies[at].joints.is_empty();
            at = p;
        }
        let field = if spec.base_body.is_some() && above {
            ("robot.base_body", base_label.clone())
        } else {
            (tip_field, tip_name.clone())
        };
        return whole(
            field.0,
            field.1,
            format!("the chain from {base_label:?} to {tip_name:?} has no hinge joint"),
        );
    }
    // the joints the robot carries but does not move: held where the file draws them
    // (a body of the path has one joint at most, on the chain: the others are off it)
    let mut off_path: Vec<usize> = r
        .moving
        .iter()
        .copied()
        .filter(|b| !path.contains(b))
        .collect();
    off_path.sort_unstable();
    let frozen: Vec<String> = off_path
        .iter()
        .flat_map(|&b| bodies[b].joints.iter())
        .map(|j| match &j.name {
            Some(n) => format!("{n:?}"),
            None => j.src.label.to_string(),
        })
        .collect();
    if !frozen.is_empty() {
        let (what, are, their) = if frozen.len() == 1 {
            ("joint", "is", "its")
        } else {
            ("joints", "are", "their")
        };
        r.warnings.push(format!(
            "{file}: {what} {} off the chain {are} held at {their} reference pose (qpos0, as the file draws them): the bodies they move ride rigidly on the moving body above",
            listed(&frozen)
        ));
    }
    let tool = origin + rotation * (tip_pose.pos + rot(&tip_pose) * spec.tool);
    let joint_names: Vec<String> = chain_joints.iter().map(|j| joint_label(j)).collect();
    let mut armature: Vec<f64> = chain_joints.iter().map(|j| j.armature).collect();
    let mut damping: Vec<f64> = chain_joints.iter().map(|j| j.damping[0]).collect();
    let coupled = super::coupling::Coupled {
        model,
        bodies,
        moving: &r.moving,
        chain: &chain_joints,
        damping_read: spec.damping && options.damper,
    };
    coupled.check()?;
    let torque = actuate(&coupled, &mut armature, &mut damping, &mut r.warnings)?;
    let limits: Vec<JointLimits> = chain_joints
        .iter()
        .zip(&torque)
        .map(|(j, t)| JointLimits {
            position: j.range,
            effort: effort(j, *t, &mut r.warnings, file),
            velocity: None,
        })
        .collect();
    if !spec.armature {
        armature.iter_mut().for_each(|a| *a = 0.0);
    }
    if !(spec.damping && options.damper) {
        damping.iter_mut().for_each(|d| *d = 0.0);
    }
    // gravity: the base body's frame at the file's pose
    let mut base_rot = Matrix3::identity();
    let mut at = base;
    while let Some(p) = bodies[at].parent {
        base_rot = rot(&bodies[at].pose) * base_rot;
        at = p;
    }
    let gravity = spec
        .gravity
        .unwrap_or_else(|| base_rot.transpose() * options.gravity);
    let robot_links: Vec<Link> = links.iter().map(Body::link).collect();
    let to_error = |e: taskilc::ModelError| {
        robot_error(
            &e,
            "body",
            &body_names,
            |i, reason| refuse(model.files, &chain_joints[i].src, "", reason),
            |reason| UrdfError::new(file, "", "", reason),
        )
    };
    let robot =
        Robot::new(model.name.clone(), joints, robot_links, tool, gravity).map_err(to_error)?;
    // the plant's joint terms (taskilc's armature and viscous joint damping)
    let robot = robot
        .with_armature(&armature)
        .and_then(|r| r.with_joint_damping(&damping))
        .map_err(to_error)?;
    Ok(MjcfChain {
        robot,
        joint_names,
        body_names,
        limits,
        armature,
        damping,
        gravity,
        base_body: base_label,
        tip: tip_name,
        warnings: r.warnings.iter().map(|w| one_line(w)).collect(),
    })
}

/// Refuses what a chain joint may not have; the warning of its friction loss, if any.
fn check_joint(r: &Reducer, j: &JointDef) -> Result<Option<String>, UrdfError> {
    let o = &r.model.options;
    let w = &j.written;
    if j.reference != 0.0 {
        return Err(r.fail(&j.src, w.show("ref"), "a chain joint's reference position must be zero (taskilc's q = 0 is the pose the file draws)"));
    }
    if o.spring && (j.stiffness != [0.0; 3] || j.springdamper != [0.0; 2]) {
        let value = match w.show("springdamper") {
            s if s.is_empty() || j.springdamper == [0.0; 2] => w.show("stiffness"),
            s => s,
        };
        return Err(r.fail(
            &j.src,
            value,
            "a joint spring on the chain (a passive torque, not in H or the bias) is not supported",
        ));
    }
    let damping = r.spec.damping && o.damper;
    if damping && (j.damping[1] != 0.0 || j.damping[2] != 0.0) {
        return Err(r.fail(&j.src, w.show("damping"), "nonlinear damping (more than one coefficient) is not supported: taskilc's joint damping is viscous"));
    }
    for (key, value, read) in [
        ("armature", j.armature, r.spec.armature),
        ("damping", j.damping[0], damping),
    ] {
        if read && value < 0.0 {
            return Err(r.fail(
                &j.src,
                w.show(key),
                format!("a chain joint's {key} must not be negative (MuJoCo accepts it; taskilc's plant does not)"),
            ));
        }
    }
    if j.frictionloss != 0.0 && o.frictionloss {
        let file = &r.files()[j.src.el.file];
        return Ok(Some(format!(
            "{file}: {}: frictionloss {} is ignored: dry friction is a constraint in MuJoCo, not in H or the bias",
            j.src.label, j.frictionloss
        )));
    }
    Ok(None)
}

/// Up to 8 items, then how many in all.
fn listed(items: &[String]) -> String {
    if items.len() > 8 {
        format!("{}, ... {} in all", items[..8].join(", "), items.len())
    } else {
        items.join(", ")
    }
}
