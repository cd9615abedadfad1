//! The file's settings as MuJoCo reads them: `<compiler>`, `<option>` and the `<default>`
//! classes, and where the other sections are.

use super::schema;
use super::values::{Angles, Attrs, Src, refuse};
use super::xml::{Document, Element};
use crate::error::UrdfError;
use nalgebra::Vector3;
use std::collections::HashMap;

/// Whether a body's mass comes from its geoms (`<compiler inertiafromgeom>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FromGeom {
    /// Only for a body without `<inertial>` (MuJoCo's default).
    Auto,
    /// Always, `<inertial>` ignored.
    Always,
    /// Never: only `<inertial>`.
    Never,
}

/// What `<compiler>` says (the last value given of each attribute).
#[derive(Clone, Debug)]
pub(crate) struct Compiler {
    pub angles: Angles,
    pub autolimits: bool,
    pub boundmass: f64,
    pub boundinertia: f64,
    pub balanceinertia: bool,
    pub from_geom: FromGeom,
    pub groups: [i64; 2],
}

/// What `<option>` says that the dynamics feel.
#[derive(Clone, Debug)]
pub(crate) struct Options {
    /// `gravity`, zero when `<flag gravity="disable">`.
    pub gravity: Vector3<f64>,
    pub damper: bool,
    pub spring: bool,
    pub frictionloss: bool,
    /// Whether controls are clamped to their `ctrlrange` (the clampctrl flag).
    pub clampctrl: bool,
    /// `density` or `viscosity` is not zero (MuJoCo's fluid forces).
    pub fluid: bool,
}

/// The kinds of element a default class gives defaults to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Joint,
    Geom,
    Site,
    /// Every actuator (they all set one shared set of actuator defaults).
    Actuator,
}

/// One default class: its parent, when it was made, and its own default elements, each with
/// when it was read (a class is a copy of its parent's as the parent was when the class was
/// made, as MuJoCo makes them: what a later top-level `<default>` adds to "main" is not in
/// the classes made before it).
#[derive(Debug)]
struct Class<'a> {
    parent: Option<usize>,
    born: usize,
    own: Vec<(Kind, usize, Src<'a>)>,
}

/// The default classes: each stored once, as its parent and its own layer (memory linear in
/// the file, however deep the nesting), its defaults collected up its ancestors when asked.
#[derive(Debug)]
pub(crate) struct Classes<'a> {
    by_name: HashMap<String, usize>,
    list: Vec<Class<'a>>,
    /// Default elements read so far (each one's time stamp).
    read: usize,
}

impl<'a> Classes<'a> {
    fn new() -> Self {
        let mut c = Classes {
            by_name: HashMap::new(),
            list: Vec::new(),
            read: 0,
        };
        c.add("main", None);
        c
    }

    fn add(&mut self, name: &str, parent: Option<usize>) -> usize {
        self.list.push(Class {
            parent,
            born: self.read,
            own: Vec::new(),
        });
        self.by_name.insert(name.to_string(), self.list.len() - 1);
        self.list.len() - 1
    }

    fn push(&mut self, class: usize, kind: Kind, src: Src<'a>) {
        self.list[class].own.push((kind, self.read, src));
        self.read += 1;
    }

    /// Whether the class `name` exists.
    pub fn contains(&self, name: &str) -> bool {
        self.by_name.contains_key(name)
    }

    /// The default elements of `kind` an element of class `name` takes its values from,
    /// outermost first; `None` for an unknown class.
    pub fn layers(&self, name: &str, kind: Kind) -> Option<Vec<Src<'a>>> {
        let mut at = *self.by_name.get(name)?;
        let (mut before, mut out) = (usize::MAX, Vec::new());
        loop {
            let c = &self.list[at];
            for (k, when, src) in c.own.iter().rev() {
                if *k == kind && *when < before {
                    out.push(src.clone());
                }
            }
            before = c.born;
            match c.parent {
                Some(p) => at = p,
                None => break,
            }
        }
        out.reverse();
        Some(out)
    }
}

/// The file read as MuJoCo reads it, but for the bodies (see `tree`).
pub(crate) struct Model<'a> {
    pub files: &'a [String],
    pub name: String,
    pub compiler: Compiler,
    pub options: Options,
    pub classes: Classes<'a>,
    /// The `<worldbody>` sections, in order.
    pub worldbodies: Vec<&'a Element>,
    /// The `<tendon>`, `<equality>`, `<actuator>` and `<deformable>` sections.
    pub tendons: Vec<&'a Element>,
    pub equalities: Vec<&'a Element>,
    pub actuators: Vec<&'a Element>,
    pub deformables: Vec<&'a Element>,
}

fn root_src(root: &Element) -> Src<'_> {
    Src {
        el: root,
        label: "<mujoco>".into(),
    }
}

/// Checks that an element has only the attributes `allowed` (and name and class if `named`).
pub(crate) fn known_attributes(
    files: &[String],
    src: &Src,
    allowed: &[&str],
    named: bool,
) -> Result<(), UrdfError> {
    for (k, v) in &src.el.attrs {
        if !schema::allowed(k, allowed, named) {
            return Err(refuse(
                files,
                src,
                format!("{k}=\"{v}\""),
                format!(
                    "unknown attribute {k} of <{}> (MuJoCo refuses it)",
                    src.el.tag
                ),
            ));
        }
    }
    Ok(())
}

/// Reads the settings of a document.
pub(crate) fn read_model(doc: &Document) -> Result<Model<'_>, UrdfError> {
    let files = doc.files.as_slice();
    let root = &doc.root;
    if root.tag != "mujoco" {
        let hint = if root.tag == "robot" {
            ": is it a URDF file?"
        } else {
            ""
        };
        return Err(UrdfError::new(
            &files[0],
            format!("<{}>", root.tag),
            "",
            format!("the root element must be <mujoco>{hint}"),
        ));
    }
    known_attributes(files, &root_src(root), &["model"], false)?;
    let mut by_tag: HashMap<&str, Vec<&Element>> = HashMap::new();
    for s in &root.children {
        if !schema::SECTIONS.contains(&s.tag.as_str()) {
            let src = Src {
                el: s,
                label: format!("<{}>", s.tag).into(),
            };
            return Err(refuse(
                files,
                &src,
                "",
                "unknown section of <mujoco> (MuJoCo refuses it)",
            ));
        }
        by_tag.entry(s.tag.as_str()).or_default().push(s);
    }
    let mut take = |tag: &str| by_tag.remove(tag).unwrap_or_default();
    let compiler = read_compiler(files, &take("compiler"))?;
    let options = read_options(files, &take("option"))?;
    let mut classes = Classes::new();
    for d in take("default") {
        read_default(files, d, None, &mut classes)?;
    }
    Ok(Model {
        files,
        name: root
            .attr("model")
            .filter(|m| !m.is_empty())
            .unwrap_or("mjcf")
            .to_string(),
        compiler,
        options,
        classes,
        worldbodies: take("worldbody"),
        tendons: take("tendon"),
        equalities: take("equality"),
        actuators: take("actuator"),
        deformables: take("deformable"),
    })
}

fn layers<'a>(sections: &[&'a Element], label: &str) -> Vec<Src<'a>> {
    sections
        .iter()
        .map(|el| Src {
            el,
            label: label.into(),
        })
        .collect()
}

fn read_compiler(files: &[String], sections: &[&Element]) -> Result<Compiler, UrdfError> {
    let a = Attrs {
        layers: layers(sections, "<compiler>"),
        files,
    };
    for s in &a.layers {
        known_attributes(files, s, schema::COMPILER, false)?;
        if let Some(c) = s.el.children.iter().find(|c| c.tag != "lengthrange") {
            let src = Src {
                el: c,
                label: format!("<compiler>/<{}>", c.tag).into(),
            };
            return Err(refuse(files, &src, "", "unknown element in <compiler>"));
        }
    }
    if a.keyword("coordinate", &["local", "global"])? == Some("global") {
        return Err(a.refuse(
            "coordinate=\"global\"",
            "global coordinates are no longer supported by MuJoCo (4.2 refuses them; MuJoCo 2.3.3 or older converts them)",
        ));
    }
    if let Some(total) = a.number("settotalmass")?
        && total > 0.0
    {
        return Err(a.refuse(
            format!("settotalmass=\"{total}\""),
            "settotalmass (every body's mass rescaled) is not supported",
        ));
    }
    let seq = match a.last("eulerseq") {
        None => *b"xyz",
        Some((text, src)) => {
            let b = text.as_bytes();
            if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
                return Err(refuse(
                    files,
                    src,
                    format!("eulerseq=\"{text}\""),
                    "eulerseq must be 3 of x, y, z, X, Y, Z",
                ));
            }
            [b[0], b[1], b[2]]
        }
    };
    let groups = match a.last("inertiagrouprange") {
        None => [0, 5],
        Some((text, src)) => {
            let v: Vec<Result<i64, _>> = text
                .split_ascii_whitespace()
                .take(3)
                .map(str::parse)
                .collect();
            match v.as_slice() {
                [Ok(lo), Ok(hi)] => [*lo, *hi],
                _ => {
                    return Err(refuse(
                        files,
                        src,
                        format!("inertiagrouprange=\"{text}\""),
                        "inertiagrouprange must be 2 integers",
                    ));
                }
            }
        }
    };
    Ok(Compiler {
        angles: Angles {
            degree: a.keyword("angle", &["radian", "degree"])? != Some("radian"),
            seq,
        },
        autolimits: a.boolean("autolimits")?.unwrap_or(true),
        boundmass: a.number("boundmass")?.unwrap_or(0.0),
        boundinertia: a.number("boundinertia")?.unwrap_or(0.0),
        balanceinertia: a.boolean("balanceinertia")?.unwrap_or(false),
        from_geom: match a.keyword("inertiafromgeom", &["false", "true", "auto"])? {
            Some("true") => FromGeom::Always,
            Some("false") => FromGeom::Never,
            _ => FromGeom::Auto,
        },
        groups,
    })
}

fn read_options(files: &[String], sections: &[&Element]) -> Result<Options, UrdfError> {
    let a = Attrs {
        layers: layers(sections, "<option>"),
        files,
    };
    let mut flags = Vec::new();
    for s in &a.layers {
        known_attributes(files, s, schema::OPTION, false)?;
        for c in &s.el.children {
            let src = Src {
                el: c,
                label: format!("<option>/<{}>", c.tag).into(),
            };
            if c.tag != "flag" {
                return Err(refuse(files, &src, "", "unknown element in <option>"));
            }
            known_attributes(files, &src, schema::FLAG, false)?;
            flags.push(src);
        }
    }
    let f = Attrs {
        layers: flags,
        files,
    };
    let on = |key: &str| -> Result<bool, UrdfError> {
        Ok(f.keyword(key, &["enable", "disable"])? != Some("disable"))
    };
    let gravity = if on("gravity")? {
        Vector3::from(a.fixed::<3>("gravity")?.unwrap_or([0.0, 0.0, -9.81]))
    } else {
        Vector3::zeros()
    };
    let fluid =
        a.number("density")?.unwrap_or(0.0) != 0.0 || a.number("viscosity")?.unwrap_or(0.0) != 0.0;
    Ok(Options {
        gravity,
        damper: on("damper")?,
        spring: on("spring")?,
        frictionloss: on("frictionloss")? && on("constraint")?,
        clampctrl: on("clampctrl")?,
        fluid,
    })
}

/// Reads a `<default>` section into `classes`: the top-level one is class "main"; a nested one
/// a new class under `parent`.
fn read_default<'a>(
    files: &[String],
    section: &'a Element,
    parent: Option<usize>,
    classes: &mut Classes<'a>,
) -> Result<(), UrdfError> {
    let label = match section.attr("class") {
        Some(c) => format!("default class {c:?}"),
        None => "<default>".into(),
    };
    let src = Src {
        el: section,
        label: label.as_str().into(),
    };
    known_attributes(files, &src, &["class"], false)?;
    let class = section.attr("class").unwrap_or("");
    let index = match parent {
        None => {
            if !class.is_empty() && class != "main" {
                return Err(refuse(
                    files,
                    &src,
                    format!("class=\"{class}\""),
                    "the top-level default class is \"main\" and cannot be renamed",
                ));
            }
            0
        }
        Some(p) => {
            if class.is_empty() {
                return Err(refuse(
                    files,
                    &src,
                    "",
                    "a nested default needs a class name",
                ));
            }
            if classes.contains(class) {
                return Err(refuse(
                    files,
                    &src,
                    format!("class=\"{class}\""),
                    "repeated default class name",
                ));
            }
            classes.add(class, Some(p))
        }
    };
    let mut seen: Vec<&str> = Vec::new();
    for c in &section.children {
        let tag = c.tag.as_str();
        if !schema::DEFAULT_CHILDREN.contains(&tag) {
            let src = Src {
                el: c,
                label: format!("{label}/<{tag}>").into(),
            };
            return Err(refuse(
                files,
                &src,
                "",
                "unknown element in a default class (MuJoCo refuses it)",
            ));
        }
        if tag == "default" {
            continue;
        }
        let src = Src {
            el: c,
            label: format!("{label}/{tag}").into(),
        };
        if seen.contains(&tag) {
            return Err(refuse(
                files,
                &src,
                "",
                format!("a default class has at most one <{tag}>"),
            ));
        }
        seen.push(tag);
        // all actuators of a class set one set of actuator defaults
        let (kind, allowed) = match tag {
            "joint" => (Kind::Joint, schema::JOINT),
            "geom" => (Kind::Geom, schema::GEOM),
            "site" => (Kind::Site, schema::SITE),
            _ if schema::ACTUATORS.contains(&tag) => (Kind::Actuator, &[][..]),
            _ => continue,
        };
        if kind != Kind::Actuator {
            known_attributes(files, &src, allowed, false)?;
        }
        classes.push(index, kind, src);
    }
    for c in section.children.iter().filter(|c| c.tag == "default") {
        read_default(files, c, Some(index), classes)?;
    }
    Ok(())
}
