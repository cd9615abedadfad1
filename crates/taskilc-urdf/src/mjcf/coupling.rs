//! What acts on the chain from outside the body tree: the tendons, equality constraints and
//! flexes that would couple its joints or bodies (refused); the actuators are read in
//! `actuators`.

use super::model::Model;
use super::schema;
use super::tree::{BodyDef, JointDef};
use super::values::{Src, refuse};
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
    pub fn files(&self) -> &[String] {
        self.model.files
    }

    /// Each named chain joint's place on the chain.
    pub fn joint_index(&self) -> HashMap<&str, usize> {
        self.chain
            .iter()
            .enumerate()
            .filter_map(|(i, j)| j.name.as_deref().map(|n| (n, i)))
            .collect()
    }

    /// Which body each named body, site and geom is (or is on), by kind and name.
    pub fn places(&self) -> HashMap<(&'static str, &str), usize> {
        let mut body_of = HashMap::new();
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
        body_of
    }

    /// Whether the body, site or geom `name` (of `kind`) is on a body the robot carries.
    pub fn moves(
        &self,
        places: &HashMap<(&str, &str), usize>,
        kind: &str,
        name: Option<&str>,
    ) -> bool {
        name.and_then(|n| places.get(&(kind, n)))
            .is_some_and(|b| self.moving.contains(b))
    }

    /// Refuses the tendons, equality constraints and flexes that couple the chain.
    pub fn check(&self) -> Result<(), UrdfError> {
        let joint_index = self.joint_index();
        let places = self.places();
        let moves = |kind: &str, name: Option<&str>| self.moves(&places, kind, name);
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
pub(crate) fn label<'a>(el: &'a super::xml::Element, section: &str, index: usize) -> Src<'a> {
    Src {
        el,
        label: match el.attr("name") {
            Some(n) => format!("{} {n:?}", el.tag),
            None => format!("{section}/{}[{index}]", el.tag),
        }
        .into(),
    }
}
