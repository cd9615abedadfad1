//! The elements of a body, compiled as MuJoCo compiles them: joints (limits, anchors and
//! axes), geoms (`fromto`, sizes, what their mass comes from), sites and inertials, each in
//! its body's frame, the `<frame>`s around it folded in.

use super::model::Model;
use super::values::{Attrs, EPS, Pose, Src, Written, z_to};
use crate::error::UrdfError;
use nalgebra::{Matrix3, Vector3};

/// A joint's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum JointKind {
    Hinge,
    Slide,
    Ball,
    Free,
}

/// A joint, compiled: anchor and unit axis in its body's frame, range in radians for a hinge.
#[derive(Clone, Debug)]
pub(crate) struct JointDef<'a> {
    pub src: Src<'a>,
    pub name: Option<String>,
    pub kind: JointKind,
    pub pos: Vector3<f64>,
    pub axis: Vector3<f64>,
    pub range: Option<(f64, f64)>,
    pub actuator_range: Option<(f64, f64)>,
    pub armature: f64,
    pub damping: [f64; 3],
    pub stiffness: [f64; 3],
    pub springdamper: [f64; 2],
    pub reference: f64,
    pub frictionloss: f64,
    /// The attributes the chain may refuse later, as written.
    pub written: Written<'a>,
}

/// A geom's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum GeomKind {
    Plane,
    Hfield,
    Sphere,
    Capsule,
    Ellipsoid,
    Cylinder,
    Box,
    Mesh,
    Sdf,
}

const GEOM_KINDS: [(&str, GeomKind); 9] = [
    ("plane", GeomKind::Plane),
    ("hfield", GeomKind::Hfield),
    ("sphere", GeomKind::Sphere),
    ("capsule", GeomKind::Capsule),
    ("ellipsoid", GeomKind::Ellipsoid),
    ("cylinder", GeomKind::Cylinder),
    ("box", GeomKind::Box),
    ("mesh", GeomKind::Mesh),
    ("sdf", GeomKind::Sdf),
];

/// A geom, compiled: its size (`fromto` resolved), its pose in its body's frame, and what its
/// mass comes from.
#[derive(Clone, Debug)]
pub(crate) struct GeomDef<'a> {
    pub src: Src<'a>,
    pub kind: GeomKind,
    pub size: [f64; 3],
    pub pose: Pose,
    pub mass: Option<f64>,
    pub density: f64,
    pub group: i64,
    pub mesh: Option<String>,
    pub shell: bool,
    pub fitscale: f64,
    /// Its mass and density as written, for the messages that refuse them.
    pub written: Written<'a>,
}

/// A site: its name and pose in its body's frame.
#[derive(Clone, Debug)]
pub(crate) struct SiteDef {
    pub name: Option<String>,
    pub pose: Pose,
}

/// An `<inertial>`, in its body's frame.
#[derive(Clone, Debug)]
pub(crate) struct InertialDef {
    pub pose: Pose,
    pub mass: f64,
    /// The principal moments in `pose`'s axes, or (fullinertia) the tensor in the body's axes.
    pub diagonal: Option<[f64; 3]>,
    pub full: Option<Matrix3<f64>>,
}

/// A `<freejoint>`.
pub(crate) fn free_joint(src: Src<'_>, name: Option<String>) -> JointDef<'_> {
    JointDef {
        src,
        name,
        kind: JointKind::Free,
        pos: Vector3::zeros(),
        axis: Vector3::z(),
        range: None,
        actuator_range: None,
        armature: 0.0,
        damping: [0.0; 3],
        stiffness: [0.0; 3],
        springdamper: [0.0; 2],
        reference: 0.0,
        frictionloss: 0.0,
        written: Written::default(),
    }
}

/// Whether a range is in force: `limited` "true", or "auto" and a range given (MuJoCo's
/// autolimits), refused as MuJoCo refuses it; `owner` names what has it in messages.
pub(crate) fn limited(
    a: &Attrs,
    key: &str,
    range_key: &str,
    range: [f64; 2],
    autolimits: bool,
    owner: &str,
) -> Result<bool, UrdfError> {
    let given = !(range[0] == 0.0 && range[1] == 0.0);
    match a
        .keyword(key, &["false", "true", "auto"])?
        .unwrap_or("auto")
    {
        "true" => Ok(true),
        "false" => Ok(false),
        _ if given && !autolimits => Err(a.refuse(
            a.written(range_key),
            format!("{owner} has {range_key} but not {key}, and compiler autolimits is false"),
        )),
        _ => Ok(range[0] < range[1]),
    }
}

/// The refusal of a range in force that is empty: the range as written, or (none written) the
/// `limited` that puts it in force.
pub(crate) fn empty_range(a: &Attrs, key: &str, range_key: &str) -> UrdfError {
    match a.written(range_key) {
        r if r.is_empty() => a.refuse(
            a.written(key),
            format!("{range_key}[0] must be below {range_key}[1] (no {range_key} is given)"),
        ),
        r => a.refuse(r, format!("{range_key}[0] must be below {range_key}[1]")),
    }
}

pub(crate) fn joint<'a>(
    a: &Attrs<'a, '_>,
    name: Option<String>,
    frame: &Pose,
    model: &Model,
) -> Result<JointDef<'a>, UrdfError> {
    let kind = match a.keyword("type", &["hinge", "slide", "ball", "free"])? {
        Some("slide") => JointKind::Slide,
        Some("ball") => JointKind::Ball,
        Some("free") => JointKind::Free,
        _ => JointKind::Hinge,
    };
    let c = &model.compiler;
    let springdamper = a.fixed::<2>("springdamper")?.unwrap_or_default();
    if springdamper != [0.0; 2] && (springdamper[0] <= 0.0 || springdamper[1] <= 0.0) {
        return Err(a.refuse(
            a.written("springdamper"),
            "springdamper values must be positive when given",
        ));
    }
    let range = a.fixed::<2>("range")?.unwrap_or_default();
    let range = if kind != JointKind::Free
        && limited(a, "limited", "range", range, c.autolimits, "the joint")?
    {
        if range[0] >= range[1] && kind != JointKind::Ball {
            return Err(empty_range(a, "limited", "range"));
        }
        let scale = |x: f64| {
            if kind == JointKind::Hinge {
                c.angles.radians(x)
            } else {
                x
            }
        };
        Some((scale(range[0]), scale(range[1])))
    } else {
        None
    };
    let afr = a.fixed::<2>("actuatorfrcrange")?.unwrap_or_default();
    let actuator_range = if matches!(kind, JointKind::Hinge | JointKind::Slide)
        && limited(
            a,
            "actuatorfrclimited",
            "actuatorfrcrange",
            afr,
            c.autolimits,
            "the joint",
        )? {
        if afr[0] >= afr[1] {
            return Err(empty_range(a, "actuatorfrclimited", "actuatorfrcrange"));
        }
        Some((afr[0], afr[1]))
    } else {
        None
    };
    let (pos, axis) = match kind {
        JointKind::Free => (Vector3::zeros(), Vector3::z()),
        JointKind::Ball => (
            frame.pos + frame.rot * Vector3::from(a.fixed::<3>("pos")?.unwrap_or_default()),
            Vector3::z(),
        ),
        _ => {
            let axis = frame.rot * Vector3::from(a.fixed::<3>("axis")?.unwrap_or([0.0, 0.0, 1.0]));
            if axis.norm() < EPS {
                let text = a.text("axis").unwrap_or_default();
                return Err(a.refuse(
                    format!("axis=\"{text}\""),
                    "a joint's axis must not be zero",
                ));
            }
            (
                frame.pos + frame.rot * Vector3::from(a.fixed::<3>("pos")?.unwrap_or_default()),
                axis / axis.norm(),
            )
        }
    };
    Ok(JointDef {
        src: a.own().clone(),
        name,
        kind,
        pos,
        axis,
        range,
        actuator_range,
        armature: a.number("armature")?.unwrap_or(0.0),
        damping: a.overlay("damping", [0.0; 3])?,
        stiffness: a.overlay("stiffness", [0.0; 3])?,
        springdamper,
        reference: a.number("ref")?.unwrap_or(0.0),
        frictionloss: a.number("frictionloss")?.unwrap_or(0.0),
        written: Written::of(
            a,
            &["ref", "stiffness", "springdamper", "damping", "armature"],
        ),
    })
}

/// The pose and size `fromto` gives a capsule, cylinder, ellipsoid or box (MuJoCo's rule),
/// or `None` without one.
fn from_to(a: &Attrs, kind: GeomKind, size: &mut [f64; 3]) -> Result<Option<Pose>, UrdfError> {
    let Some(ft) = a.fixed::<6>("fromto")? else {
        return Ok(None);
    };
    let text = format!("fromto=\"{}\"", a.text("fromto").unwrap_or_default());
    if !matches!(
        kind,
        GeomKind::Capsule | GeomKind::Cylinder | GeomKind::Ellipsoid | GeomKind::Box
    ) {
        return Err(a.refuse(text, "fromto needs a capsule, cylinder, ellipsoid or box"));
    }
    if a.fixed::<3>("pos")?.is_some_and(|p| p != [0.0; 3]) {
        return Err(a.refuse(text, "both pos and fromto are given (MuJoCo refuses it)"));
    }
    let from = Vector3::new(ft[0], ft[1], ft[2]);
    let to = Vector3::new(ft[3], ft[4], ft[5]);
    let half = (from - to).norm() / 2.0;
    if half < EPS {
        return Err(a.refuse(text, "fromto's points are too close"));
    }
    if matches!(kind, GeomKind::Ellipsoid | GeomKind::Box) {
        *size = [size[0], size[0], half];
    } else {
        size[1] = half;
    }
    let rot = z_to(&(from - to)).expect("not too short");
    Ok(Some(Pose {
        pos: (from + to) / 2.0,
        rot,
    }))
}

pub(crate) fn geom<'a>(
    a: &Attrs<'a, '_>,
    frame: &Pose,
    model: &Model,
) -> Result<GeomDef<'a>, UrdfError> {
    let names: Vec<&'static str> = GEOM_KINDS.iter().map(|(n, _)| *n).collect();
    let kind = match a.keyword("type", &names)? {
        Some(k) => GEOM_KINDS.iter().find(|(n, _)| *n == k).expect("listed").1,
        None => GeomKind::Sphere,
    };
    let mut size = a.overlay("size", [0.0; 3])?;
    let pose = match from_to(a, kind, &mut size)? {
        Some(p) => p,
        None => Pose {
            pos: Vector3::from(a.fixed::<3>("pos")?.unwrap_or_default()),
            rot: a.orientation(&model.compiler.angles)?.unwrap_or_default(),
        },
    };
    let mesh = a.text("mesh").map(str::to_string);
    if matches!(kind, GeomKind::Mesh | GeomKind::Sdf) && mesh.is_none() {
        return Err(a.refuse("", "a mesh geom needs a mesh"));
    }
    if (kind == GeomKind::Hfield) != a.has("hfield") {
        return Err(a.refuse("", "an hfield geom, and only one, needs an hfield"));
    }
    let needed = match kind {
        GeomKind::Sphere => 1,
        GeomKind::Capsule | GeomKind::Cylinder => 2,
        GeomKind::Ellipsoid | GeomKind::Box => 3,
        _ => 0,
    };
    if mesh.is_none()
        && let Some(i) = (0..needed).find(|&i| size[i] <= 0.0)
    {
        let (value, given) = match a.written("size") {
            v if v.is_empty() => (v, " (no size is given)"),
            v => (v, ""),
        };
        return Err(a.refuse(
            value,
            format!("size {i} must be positive for this geom type{given}"),
        ));
    }
    if kind == GeomKind::Plane && size[2] <= 0.0 {
        return Err(a.refuse(a.written("size"), "a plane's size 2 must be positive"));
    }
    Ok(GeomDef {
        src: a.own().clone(),
        kind,
        size,
        pose: frame.then(&pose),
        mass: a.number("mass")?,
        density: a.number("density")?.unwrap_or(1000.0),
        group: a.int("group")?.unwrap_or(0),
        mesh,
        shell: a.boolean("shellinertia")?.unwrap_or(false),
        fitscale: a.number("fitscale")?.unwrap_or(1.0),
        written: Written::of(a, &["mass", "density"]),
    })
}

pub(crate) fn site_pose(a: &Attrs, model: &Model) -> Result<Pose, UrdfError> {
    let kind = match a.text("type") {
        Some("capsule") => GeomKind::Capsule,
        Some("cylinder") => GeomKind::Cylinder,
        Some("ellipsoid") => GeomKind::Ellipsoid,
        Some("box") => GeomKind::Box,
        _ => GeomKind::Sphere,
    };
    let mut size = a.overlay("size", [0.005; 3])?;
    Ok(match from_to(a, kind, &mut size)? {
        Some(p) => p,
        None => Pose {
            pos: Vector3::from(a.fixed::<3>("pos")?.unwrap_or_default()),
            rot: a.orientation(&model.compiler.angles)?.unwrap_or_default(),
        },
    })
}

pub(crate) fn inertial(
    src: Src<'_>,
    frame: &Pose,
    model: &Model,
) -> Result<InertialDef, UrdfError> {
    let a = Attrs {
        layers: vec![src],
        files: model.files,
    };
    let (Some(pos), Some(mass)) = (a.fixed::<3>("pos")?, a.number("mass")?) else {
        return Err(a.refuse("", "an <inertial> needs pos and mass"));
    };
    let rot = a.orientation(&model.compiler.angles)?;
    let diagonal = a.fixed::<3>("diaginertia")?;
    let full = match a.fixed::<6>("fullinertia")? {
        None => None,
        Some(f) => {
            if rot.is_some() {
                return Err(a.refuse("", "fullinertia and an orientation cannot both be given"));
            }
            if diagonal.is_some_and(|d| d != [0.0; 3]) {
                return Err(a.refuse("", "fullinertia and diaginertia cannot both be given"));
            }
            let m = Matrix3::new(f[0], f[3], f[4], f[3], f[1], f[5], f[4], f[5], f[2]);
            let low = nalgebra::SymmetricEigen::new(m).eigenvalues.min();
            if low.is_nan() || low < EPS {
                return Err(a.refuse(
                    format!(
                        "fullinertia=\"{}\"",
                        a.text("fullinertia").unwrap_or_default()
                    ),
                    "fullinertia must have positive eigenvalues",
                ));
            }
            Some(
                frame.rot.to_rotation_matrix().matrix()
                    * m
                    * frame.rot.to_rotation_matrix().matrix().transpose(),
            )
        }
    };
    let pose = frame.then(&Pose {
        pos: Vector3::from(pos),
        rot: rot.unwrap_or_default(),
    });
    Ok(InertialDef {
        pose,
        mass,
        diagonal: if full.is_some() {
            None
        } else {
            Some(diagonal.unwrap_or_default())
        },
        full,
    })
}
