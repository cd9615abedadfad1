//! The body tree as MuJoCo compiles it: each body placed in its parent's frame, and its
//! joints, geoms, sites and inertial in its own, `<frame>`s folded in and defaults resolved.

pub(crate) use super::elements::{GeomDef, GeomKind, InertialDef, JointDef, JointKind, SiteDef};
use super::elements::{free_joint, geom, inertial, joint, site_pose};
use super::model::{Kind, Model, known_attributes};
use super::schema;
use super::values::{Attrs, Pose, Src, refuse};
use super::xml::Element;
use crate::error::UrdfError;
use nalgebra::Vector3;
use std::collections::{HashMap, HashSet};

/// The most bodies, and the most joints, a file may have: 10 000 each.
pub const MAX_BODIES: usize = 10_000;

/// A body, compiled.
#[derive(Clone, Debug)]
pub(crate) struct BodyDef<'a> {
    pub src: Src<'a>,
    pub name: Option<String>,
    pub parent: Option<usize>,
    pub children: Vec<usize>,
    /// In the parent body's frame (through the frames around it).
    pub pose: Pose,
    /// As written (the frames around it not folded in): MuJoCo puts a body's centre of mass
    /// here when nothing else places it.
    pub own: Pose,
    pub mocap: bool,
    pub gravcomp: f64,
    pub joints: Vec<JointDef<'a>>,
    pub geoms: Vec<GeomDef<'a>>,
    pub sites: Vec<SiteDef>,
    pub inertial: Option<InertialDef>,
    /// Elements that add bodies or mass the reader does not model (replicate, attach,
    /// composite, flexcomp, plugin), with their labels.
    pub unread: Vec<Src<'a>>,
}

struct Builder<'a, 'm> {
    model: &'m Model<'a>,
    bodies: Vec<BodyDef<'a>>,
    joints: usize,
    names: HashMap<&'static str, HashSet<String>>,
}

/// The bodies of the model, the world body first (index 0), each after its parent.
pub(crate) fn read_bodies<'a>(model: &Model<'a>) -> Result<Vec<BodyDef<'a>>, UrdfError> {
    let Some(el) = model.worldbodies.first().copied() else {
        return Err(UrdfError::new(
            &model.files[0],
            "",
            "",
            "has no <worldbody>: there is no chain to read",
        ));
    };
    let mut b = Builder {
        model,
        bodies: Vec::new(),
        joints: 0,
        names: HashMap::new(),
    };
    b.names.entry("body").or_default().insert("world".into());
    b.bodies.push(world(el));
    for w in &model.worldbodies {
        let src = Src {
            el: w,
            label: "worldbody".into(),
        };
        if let Some((k, v)) = w.attrs.first() {
            return Err(refuse(
                model.files,
                &src,
                format!("{k}=\"{v}\""),
                "the world body cannot have attributes",
            ));
        }
        b.contents(w)?;
    }
    Ok(b.bodies)
}

fn world(el: &Element) -> BodyDef<'_> {
    BodyDef {
        src: Src {
            el,
            label: "worldbody".into(),
        },
        name: Some("world".into()),
        parent: None,
        children: Vec::new(),
        pose: Pose::IDENTITY,
        own: Pose::IDENTITY,
        mocap: false,
        gravcomp: 0.0,
        joints: Vec::new(),
        geoms: Vec::new(),
        sites: Vec::new(),
        inertial: None,
        unread: Vec::new(),
    }
}

impl<'a, 'm> Builder<'a, 'm> {
    fn files(&self) -> &'m [String] {
        self.model.files
    }

    /// The layers of an element of a default class's kind: its class's (given, or the one
    /// around it), then its own.
    fn with_class(
        &self,
        src: Src<'a>,
        around: &str,
        kind: Kind,
    ) -> Result<Attrs<'a, 'm>, UrdfError> {
        let class = src.el.attr("class").unwrap_or(around);
        let Some(mut layers) = self.model.classes.layers(class, kind) else {
            return Err(refuse(
                self.files(),
                &src,
                format!("class=\"{class}\""),
                "unknown default class",
            ));
        };
        layers.push(src);
        Ok(Attrs {
            layers,
            files: self.model.files,
        })
    }

    fn unique(
        &mut self,
        kind: &'static str,
        name: &Option<String>,
        src: &Src,
    ) -> Result<(), UrdfError> {
        if let Some(n) = name
            && !self.names.entry(kind).or_default().insert(n.clone())
        {
            return Err(refuse(
                self.files(),
                src,
                format!("name=\"{n}\""),
                format!("repeated {kind} name"),
            ));
        }
        Ok(())
    }

    fn childclass(&self, src: &Src, around: &str) -> Result<String, UrdfError> {
        match src.el.attr("childclass") {
            None => Ok(around.to_string()),
            Some(c) if self.model.classes.contains(c) => Ok(c.to_string()),
            Some(c) => Err(refuse(
                self.files(),
                src,
                format!("childclass=\"{c}\""),
                "unknown default childclass",
            )),
        }
    }

    /// Reads the children of `container` (the world body) and, depth first in the file's
    /// order, of every body and frame below it (a stack, not recursion: nesting is bounded
    /// only by the file's limits).
    fn contents(&mut self, container: &'a Element) -> Result<(), UrdfError> {
        struct Level<'a> {
            el: &'a Element,
            next: usize,
            body: usize,
            frame: Pose,
            class: String,
            label: std::rc::Rc<str>,
            count: HashMap<&'a str, usize>,
        }
        let level = |el, body, frame, class, label| Level {
            el,
            next: 0,
            body,
            frame,
            class,
            label,
            count: HashMap::new(),
        };
        let mut stack = vec![level(
            container,
            0,
            Pose::IDENTITY,
            "main".to_string(),
            "worldbody".into(),
        )];
        while let Some(top) = stack.last_mut() {
            let Some(c) = top.el.children.get(top.next) else {
                stack.pop();
                continue;
            };
            top.next += 1;
            let tag = c.tag.as_str();
            let index = top.count.entry(tag).or_default();
            let name = c.attr("name").map(str::to_string);
            let src = Src {
                el: c,
                label: match &name {
                    Some(n)
                        if matches!(
                            tag,
                            "body" | "joint" | "geom" | "site" | "frame" | "freejoint"
                        ) =>
                    {
                        format!("{tag} {n:?}").into()
                    }
                    _ => place(&top.label, tag, *index).into(),
                },
            };
            *index += 1;
            let (body, frame, class) = (top.body, top.frame, top.class.clone());
            let world = body == 0;
            if !schema::BODY_CHILDREN.contains(&tag)
                || (world && matches!(tag, "inertial" | "joint" | "freejoint"))
            {
                let why = if world {
                    "cannot be in the world body"
                } else {
                    "unknown element in a body (MuJoCo refuses it)"
                };
                return Err(refuse(self.files(), &src, "", why));
            }
            match tag {
                "body" => {
                    let label = src.label.clone();
                    let (index, inner) = self.body(src, name, body, frame, &class)?;
                    stack.push(level(c, index, Pose::IDENTITY, inner, label));
                }
                "frame" => {
                    known_attributes(self.files(), &src, schema::FRAME, false)?;
                    let class = match c.attr("class") {
                        Some(k) if self.model.classes.contains(k) => k.to_string(),
                        Some(k) => {
                            return Err(refuse(
                                self.files(),
                                &src,
                                format!("class=\"{k}\""),
                                "unknown default class",
                            ));
                        }
                        None => class,
                    };
                    let inner = self.childclass(&src, &class)?;
                    let own = self.pose(&Attrs {
                        layers: vec![src.clone()],
                        files: self.model.files,
                    })?;
                    stack.push(level(c, body, frame.then(&own), inner, src.label));
                }
                "joint" | "freejoint" => {
                    self.joints += 1;
                    if self.joints > MAX_BODIES {
                        return Err(refuse(
                            self.files(),
                            &src,
                            "",
                            format!("the file has more than {MAX_BODIES} joints: not read"),
                        ));
                    }
                    self.unique("joint", &name, &src)?;
                    let j = if tag == "joint" {
                        known_attributes(self.files(), &src, schema::JOINT, true)?;
                        let a = self.with_class(src, &class, Kind::Joint)?;
                        joint(&a, name, &frame, self.model)?
                    } else {
                        known_attributes(self.files(), &src, schema::FREEJOINT, false)?;
                        free_joint(src, name)
                    };
                    if j.kind == JointKind::Free && self.bodies[body].parent != Some(0) {
                        return Err(refuse(
                            self.files(),
                            &j.src,
                            "",
                            "a free joint can only be in a child of the world body (MuJoCo refuses it)",
                        ));
                    }
                    self.bodies[body].joints.push(j);
                }
                "geom" => {
                    known_attributes(self.files(), &src, schema::GEOM, true)?;
                    self.unique("geom", &name, &src)?;
                    let a = self.with_class(src, &class, Kind::Geom)?;
                    let g = geom(&a, &frame, self.model)?;
                    self.bodies[body].geoms.push(g);
                }
                "site" => {
                    known_attributes(self.files(), &src, schema::SITE, true)?;
                    self.unique("site", &name, &src)?;
                    let a = self.with_class(src, &class, Kind::Site)?;
                    let pose = site_pose(&a, self.model)?;
                    self.bodies[body].sites.push(SiteDef {
                        name,
                        pose: frame.then(&pose),
                    });
                }
                "inertial" => {
                    known_attributes(self.files(), &src, schema::INERTIAL, false)?;
                    if self.bodies[body].inertial.is_some() {
                        return Err(refuse(
                            self.files(),
                            &src,
                            "",
                            "a body has at most one <inertial>",
                        ));
                    }
                    let i = inertial(src, &frame, self.model)?;
                    self.bodies[body].inertial = Some(i);
                }
                "camera" | "light" => {}
                _ => self.bodies[body].unread.push(src),
            }
        }
        Ok(())
    }

    fn pose(&self, a: &Attrs<'a, '_>) -> Result<Pose, UrdfError> {
        let pos = Vector3::from(a.fixed::<3>("pos")?.unwrap_or_default());
        let rot = a
            .orientation(&self.model.compiler.angles)?
            .unwrap_or_default();
        Ok(Pose { pos, rot })
    }

    /// Adds a body under `parent` (in `frame` of it): its index, and the class its contents
    /// take their defaults from.
    fn body(
        &mut self,
        src: Src<'a>,
        name: Option<String>,
        parent: usize,
        frame: Pose,
        class: &str,
    ) -> Result<(usize, String), UrdfError> {
        known_attributes(self.files(), &src, schema::BODY, false)?;
        self.unique("body", &name, &src)?;
        if self.bodies.len() >= MAX_BODIES {
            return Err(refuse(
                self.files(),
                &src,
                "",
                format!("the file has more than {MAX_BODIES} bodies: not read"),
            ));
        }
        let inner = self.childclass(&src, class)?;
        let a = Attrs {
            layers: vec![src.clone()],
            files: self.model.files,
        };
        let own = self.pose(&a)?;
        let mocap = a.boolean("mocap")?.unwrap_or(false);
        let gravcomp = a.number("gravcomp")?.unwrap_or(0.0);
        let index = self.bodies.len();
        self.bodies.push(BodyDef {
            src,
            name,
            parent: Some(parent),
            children: Vec::new(),
            pose: frame.then(&own),
            own,
            mocap,
            gravcomp,
            joints: Vec::new(),
            geoms: Vec::new(),
            sites: Vec::new(),
            inertial: None,
            unread: Vec::new(),
        });
        self.bodies[parent].children.push(index);
        Ok((index, inner))
    }
}

/// How messages name an unnamed element: its parent's label, then its tag and its index
/// among its siblings of that tag; beyond 120 characters, only the end (the line says where).
fn place(parent: &str, tag: &str, index: usize) -> String {
    let full = format!("{parent}/{tag}[{index}]");
    match full.char_indices().rev().nth(100) {
        Some((at, _)) if full.len() > 120 => format!("...{}", &full[at..]),
        _ => full,
    }
}
