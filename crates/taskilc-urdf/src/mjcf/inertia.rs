//! A body's mass, centre of mass and inertia as MuJoCo's compiler makes them: from its
//! `<inertial>` or from its geoms' shapes (`inertiafromgeom`), then bounded below
//! (`boundmass`, `boundinertia`) and checked (or balanced) against the triangle inequality.

use super::model::{Compiler, FromGeom};
use super::tree::{BodyDef, GeomDef, GeomKind};
use super::values::{EPS, refuse};
use crate::body::Body;
use crate::chain::InertiaCheck;
use crate::error::UrdfError;
use crate::triangle::mend_inertia;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// A body's mass properties in its frame, and its principal moments.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyMass {
    pub body: Body,
    pub principal: [f64; 3],
}

/// Mass, centre of mass, principal moments and their axes (columns).
struct Props {
    mass: f64,
    com: Vector3<f64>,
    principal: [f64; 3],
    axes: Matrix3<f64>,
}

fn principal(tensor: &Matrix3<f64>) -> ([f64; 3], Matrix3<f64>) {
    let e = nalgebra::SymmetricEigen::new((tensor + tensor.transpose()) * 0.5);
    (
        [e.eigenvalues[0], e.eigenvalues[1], e.eigenvalues[2]],
        e.eigenvectors,
    )
}

/// Why a geom's mass cannot be had from its shape, if it cannot.
fn unreadable(g: &GeomDef) -> Option<&'static str> {
    if matches!(g.kind, GeomKind::Mesh | GeomKind::Sdf) {
        return Some(
            "its mass and inertia come from its mesh, which the reader never reads: give its body an <inertial>, or the geom mass=\"0\"",
        );
    }
    if g.kind == GeomKind::Hfield {
        return Some(
            "an hfield's mass is not read: give its body an <inertial>, or the geom mass=\"0\"",
        );
    }
    if g.mesh.is_some() {
        return Some(
            "its size is fitted to a mesh, which the reader never reads: give its body an <inertial>, or the geom a size and no mesh",
        );
    }
    if g.shell {
        return Some("shellinertia is not supported: give its body an <inertial>");
    }
    if g.fitscale != 1.0 {
        return Some("fitscale is not supported: give its body an <inertial>");
    }
    None
}

/// A geom's volume (MuJoCo's `GetVolume`, solid shapes).
fn volume(g: &GeomDef) -> f64 {
    let s = g.size;
    match g.kind {
        GeomKind::Sphere => 4.0 * PI * s[0] * s[0] * s[0] / 3.0,
        GeomKind::Capsule => PI * (s[0] * s[0] * 2.0 * s[1] + 4.0 * s[0] * s[0] * s[0] / 3.0),
        GeomKind::Cylinder => PI * s[0] * s[0] * 2.0 * s[1],
        GeomKind::Ellipsoid => 4.0 * PI * s[0] * s[1] * s[2] / 3.0,
        GeomKind::Box => 8.0 * s[0] * s[1] * s[2],
        _ => 0.0,
    }
}

/// A solid geom's principal moments about its centre, in its frame (MuJoCo's `SetInertia`;
/// a capsule's hemispheres included).
pub(crate) fn geom_moments(kind: GeomKind, s: [f64; 3], mass: f64) -> [f64; 3] {
    let (s0, s1, s2) = (s[0] * s[0], s[1] * s[1], s[2] * s[2]);
    match kind {
        GeomKind::Sphere => [2.0 * mass * s0 / 5.0; 3],
        GeomKind::Capsule => {
            let (r, h) = (s[0], 2.0 * s[1]);
            let sphere = mass * 4.0 * r / (4.0 * r + 3.0 * h);
            let cylinder = mass - sphere;
            let side = cylinder * (3.0 * r * r + h * h) / 12.0
                + 2.0 * sphere * r * r / 5.0
                + sphere * h * (3.0 * r + 2.0 * h) / 8.0;
            [
                side,
                side,
                cylinder * r * r / 2.0 + 2.0 * sphere * r * r / 5.0,
            ]
        }
        GeomKind::Cylinder => {
            let (r, h) = (s[0], 2.0 * s[1]);
            let side = mass * (3.0 * r * r + h * h) / 12.0;
            [side, side, mass * r * r / 2.0]
        }
        GeomKind::Ellipsoid => [
            mass * (s1 + s2) / 5.0,
            mass * (s0 + s2) / 5.0,
            mass * (s0 + s1) / 5.0,
        ],
        GeomKind::Box => [
            mass * (s1 + s2) / 3.0,
            mass * (s0 + s2) / 3.0,
            mass * (s0 + s1) / 3.0,
        ],
        _ => [0.0; 3],
    }
}

/// A geom's mass as MuJoCo infers it: its `mass` if given (zero if its volume is below
/// 1e-14), else `density` times its volume.
fn geom_mass(g: &GeomDef, files: &[String]) -> Result<f64, UrdfError> {
    let m = match g.mass {
        Some(0.0) => return Ok(0.0),
        None if g.density == 0.0 => return Ok(0.0),
        given => {
            if let Some(why) = unreadable(g) {
                return Err(refuse(files, &g.src, "", why));
            }
            let v = volume(g);
            match given {
                Some(m) if v > EPS => m,
                Some(_) => 0.0,
                None => g.density * v,
            }
        }
    };
    if m < 0.0 {
        // the value as written: the mass if given (it overrides the density), else the density
        let value = match g.mass {
            Some(_) => g.written.show("mass"),
            None => g.written.show("density"),
        };
        return Err(refuse(
            files,
            &g.src,
            value,
            "a geom's mass and density must not be negative (MuJoCo refuses it in a body other than the world)",
        ));
    }
    Ok(m)
}

/// The mass properties of `body` in its own frame, as MuJoCo compiles them (the world
/// body's are none). A triangle inequality broken is balanced (`balanceinertia`), or mended
/// or refused as `check` says, its warning added to `warnings`.
pub(crate) fn body_mass(
    body: &BodyDef,
    c: &Compiler,
    check: InertiaCheck,
    files: &[String],
    warnings: &mut Vec<String>,
) -> Result<BodyMass, UrdfError> {
    let mut props = body.inertial.as_ref().map(|i| match (i.full, i.diagonal) {
        (Some(full), _) => {
            let (principal, axes) = principal(&full);
            Props {
                mass: i.mass,
                com: i.pose.pos,
                principal,
                axes,
            }
        }
        (None, d) => Props {
            mass: i.mass,
            com: i.pose.pos,
            principal: d.unwrap_or_default(),
            axes: *i.pose.rot.to_rotation_matrix().matrix(),
        },
    });
    let from_geoms = c.from_geom == FromGeom::Always
        || (c.from_geom == FromGeom::Auto && body.inertial.is_none());
    if from_geoms {
        let mut chosen = Vec::new();
        for g in &body.geoms {
            if g.group < c.groups[0] || g.group > c.groups[1] {
                continue;
            }
            let m = geom_mass(g, files)?;
            if m > EPS {
                chosen.push((g, m));
            }
        }
        let parts: Vec<Props> = chosen
            .iter()
            .map(|(g, m)| Props {
                mass: *m,
                com: g.pose.pos,
                principal: geom_moments(g.kind, g.size, *m),
                axes: *g.pose.rot.to_rotation_matrix().matrix(),
            })
            .collect();
        match parts.len() {
            0 => {}
            1 => props = parts.into_iter().next(),
            _ => {
                let mass: f64 = parts.iter().map(|p| p.mass).sum();
                let com = parts.iter().map(|p| p.com * p.mass).sum::<Vector3<f64>>() / mass;
                let mut total = Matrix3::zeros();
                for p in &parts {
                    let d = p.com - com;
                    total += p.axes
                        * Matrix3::from_diagonal(&Vector3::from(p.principal))
                        * p.axes.transpose()
                        + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass;
                }
                let (principal, axes) = principal(&total);
                if principal.iter().any(|&x| x < EPS) {
                    return Err(refuse(
                        files,
                        &body.src,
                        "",
                        "the inertia of its geoms has a principal moment below 1e-14 (MuJoCo refuses it)",
                    ));
                }
                props = Some(Props {
                    mass,
                    com,
                    principal,
                    axes,
                });
            }
        }
    }
    // nothing placed the centre of mass: MuJoCo puts it at the body's own pos and quat
    let mut p = props.unwrap_or(Props {
        mass: 0.0,
        com: body.own.pos,
        principal: [0.0; 3],
        axes: *body.own.rot.to_rotation_matrix().matrix(),
    });
    p.mass = p.mass.max(c.boundmass);
    for x in &mut p.principal {
        *x = x.max(c.boundinertia);
    }
    if p.mass < 0.0 || p.principal.iter().any(|&x| x < 0.0) {
        let [a, b, d] = p.principal;
        return Err(refuse(
            files,
            &body.src,
            format!("mass {} inertia {a} {b} {d}", p.mass),
            "mass and inertia must not be negative",
        ));
    }
    let [a, b, d] = p.principal;
    let broken = a + b < d || a + d < b || b + d < a;
    if broken && c.balanceinertia {
        p.principal = [(a + b + d) / 3.0; 3];
    }
    let mut inertia =
        p.axes * Matrix3::from_diagonal(&Vector3::from(p.principal)) * p.axes.transpose();
    inertia = (inertia + inertia.transpose()) * 0.5;
    if broken && !c.balanceinertia {
        let file = &files[body.src.el.file];
        let what = format!(
            "as MuJoCo compiles it (line {}; MuJoCo refuses it without <compiler balanceinertia=\"true\">)",
            body.src.el.line
        );
        let (mended, warning) = mend_inertia(&inertia, check, file, &body.src.label, &what)?;
        if warning.is_some() {
            (p.principal, _) = principal(&mended);
        }
        inertia = mended;
        warnings.extend(warning);
    }
    Ok(BodyMass {
        body: Body {
            mass: p.mass,
            com: p.com,
            inertia,
        },
        principal: p.principal,
    })
}
