//! What acts on the chain from outside the body tree: the actuators' armature and damping
//! (added to their joints'), and the tendons, equality constraints and flexes that would
//! couple its joints or bodies (refused).

use super::model::Model;
use super::schema;
use super::tree::{BodyDef, JointDef};
use super::values::{Attrs, Src, refuse};
use crate::error::UrdfError;
use std::collections::{HashMap, HashSet};

/// The chain and what its reading decided.
pub(crate) struct Coupled<'a, 'm> {
    pub model: &'m Model<'a>,
    pub bodies: &'m [BodyDef<'a>],
    /// The bodies whose mass the robot carries.
    pub moving: &'m HashSet<usize>,
    /// The chain's joints, base to tip.
    pub chain: &'m [&'m JointDef<'a>],
    /// Whether damping is read (the spec's `damping` and MuJoCo's damper flag).
    pub damping_read: bool,
}

impl Coupled<'_, '_> {
    fn files(&self) -> &[String] {
        self.model.files
    }

    /// Adds each actuator's armature and damping on a chain joint (times its gear squared, as
    /// MuJoCo does) and refuses what couples the chain.
    pub fn check(&self, armature: &mut [f64], damping: &mut [f64]) -> Result<(), UrdfError> {
        let joint_index: HashMap<&str, usize> = self
            .chain
            .iter()
            .enumerate()
            .filter_map(|(i, j)| j.name.as_deref().map(|n| (n, i)))
            .collect();
        // which body each named body, site and geom is (or is on)
        let mut body_of: HashMap<(&str, &str), usize> = HashMap::new();
        for (i, b) in self.bodies.iter().enumerate() {
            if let Some(n) = b.name.as_deref() {
                body_of.insert(("body", n), i);
            }
            for s in &b.sites {
                if let Some(n) = s.name.as_deref() {
                    body_of.insert(("site", n), i);
                }
            }
            for g in &b.geoms {
                if let Some(n) = g.src.el.attr("name") {
                    body_of.insert(("geom", n), i);
                }
            }
        }
        let moves = |kind: &str, name: Option<&str>| {
            name.and_then(|n| body_of.get(&(kind, n)))
                .is_some_and(|b| self.moving.contains(b))
        };
        for section in &self.model.actuators {
            for (i, el) in section.children.iter().enumerate() {
                let src = label(el, "actuator", i);
                if !schema::ACTUATORS.contains(&el.tag.as_str()) {
                    return Err(refuse(
                        self.files(),
                        &src,
                        "",
                        "unknown element in <actuator> (MuJoCo refuses it)",
                    ));
                }
                let class = el.attr("class").unwrap_or("main");
                let Some(c) = self.model.classes.get(class) else {
                    return Err(refuse(
                        self.files(),
                        &src,
                        format!("class=\"{class}\""),
                        "unknown default class",
                    ));
                };
                let mut layers = c.actuator.clone();
                layers.push(src.clone());
                let a = Attrs {
                    layers,
                    files: self.files(),
                };
                let arm = a.number("armature")?.unwrap_or(0.0);
                let damp = a.overlay("damping", [0.0; 3])?;
                let gear = a.overlay("gear", [1.0, 0.0, 0.0, 0.0, 0.0, 0.0])?[0];
                let joint = el.attr("joint").or(el.attr("jointinparent"));
                if let Some(&k) = joint.and_then(|j| joint_index.get(j)) {
                    if self.damping_read && (damp[1] != 0.0 || damp[2] != 0.0) {
                        return Err(refuse(
                            self.files(),
                            &src,
                            format!("damping=\"{} {} {}\"", damp[0], damp[1], damp[2]),
                            "nonlinear damping (more than one coefficient) is not supported: taskilc's joint damping is viscous",
                        ));
                    }
                    armature[k] += gear * gear * arm;
                    damping[k] += gear * gear * damp[0];
                } else if arm != 0.0 || damp != [0.0; 3] {
                    let on_chain = moves("site", el.attr("site"))
                        || moves("site", el.attr("cranksite"))
                        || moves("site", el.attr("slidersite"))
                        || moves("body", el.attr("body"));
                    if on_chain {
                        return Err(refuse(
                            self.files(),
                            &src,
                            "",
                            "an actuator with armature or damping that moves the chain through a site or body is not supported (only through a joint)",
                        ));
                    }
                }
            }
        }
        for section in &self.model.tendons {
            for (i, t) in section.children.iter().enumerate() {
                let src = label(t, "tendon", i);
                if !schema::TENDONS.contains(&t.tag.as_str()) {
                    return Err(refuse(
                        self.files(),
                        &src,
                        "",
                        "unknown element in <tendon> (MuJoCo refuses it)",
                    ));
                }
                for part in &t.children {
                    let joint = (part.tag == "joint").then(|| part.attr("joint")).flatten();
                    let by_joint = joint.is_some_and(|j| joint_index.contains_key(j));
                    let by_body = (part.tag == "site" && moves("site", part.attr("site")))
                        || (part.tag == "geom" && moves("geom", part.attr("geom")));
                    if by_joint || by_body {
                        let what = joint
                            .or(part.attr("site"))
                            .or(part.attr("geom"))
                            .unwrap_or_default();
                        return Err(refuse(
                            self.files(),
                            &src,
                            format!("<{} {}=\"{what}\">", part.tag, part.tag),
                            "a tendon on the chain's joints or moving bodies is not supported",
                        ));
                    }
                }
            }
        }
        for section in &self.model.equalities {
            for (i, e) in section.children.iter().enumerate() {
                let src = label(e, "equality", i);
                if !schema::EQUALITIES.contains(&e.tag.as_str()) {
                    return Err(refuse(
                        self.files(),
                        &src,
                        "",
                        "unknown element in <equality> (MuJoCo refuses it)",
                    ));
                }
                let mut hit = None;
                for key in ["joint1", "joint2"] {
                    if let Some(j) = e.attr(key).filter(|j| joint_index.contains_key(j)) {
                        hit = Some(format!("{key}=\"{j}\""));
                    }
                }
                for (key, kind) in [
                    ("body1", "body"),
                    ("body2", "body"),
                    ("site1", "site"),
                    ("site2", "site"),
                ] {
                    if (e.tag == "connect" || e.tag == "weld") && moves(kind, e.attr(key)) {
                        hit = Some(format!("{key}=\"{}\"", e.attr(key).unwrap_or_default()));
                    }
                }
                if let Some(value) = hit {
                    return Err(refuse(
                        self.files(),
                        &src,
                        value,
                        "an equality constraint on the chain's joints or moving bodies is not supported",
                    ));
                }
            }
        }
        for section in &self.model.deformables {
            for (i, f) in section.children.iter().enumerate() {
                let src = label(f, "deformable", i);
                let bodies = f.attr("body").unwrap_or_default();
                if f.tag == "flex"
                    && bodies
                        .split_ascii_whitespace()
                        .any(|b| moves("body", Some(b)))
                {
                    return Err(refuse(
                        self.files(),
                        &src,
                        format!("body=\"{bodies}\""),
                        "a flex on the chain's moving bodies is not supported",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// How messages name an element of a section: by name, else by place.
fn label<'a>(el: &'a super::xml::Element, section: &str, index: usize) -> Src<'a> {
    Src {
        el,
        label: match el.attr("name") {
            Some(n) => format!("{} {n:?}", el.tag),
            None => format!("{section}/{}[{index}]", el.tag),
        },
    }
}
