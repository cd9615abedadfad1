//! Attribute values as MuJoCo reads them: numbers (a fixed count, or the first few of a list
//! whose later entries keep their default), keywords, and the five ways to write an
//! orientation; an element's value is its own, else its default class's.

use super::xml::Element;
use crate::error::UrdfError;
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

/// MuJoCo's smallest norm of a vector to be normalised (`mjEPS`).
pub(crate) const EPS: f64 = 1e-14;

/// How angles are written: degrees or radians (`<compiler angle>`), and the Euler sequence
/// (`<compiler eulerseq>`: lower case about the moving axes, upper case about the fixed ones).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Angles {
    pub degree: bool,
    pub seq: [u8; 3],
}

impl Angles {
    /// An angle as written, in radians.
    pub fn radians(&self, a: f64) -> f64 {
        if self.degree {
            a / 180.0 * std::f64::consts::PI
        } else {
            a
        }
    }
}

/// One source of attribute values: an element of the file (the element itself, or an element
/// of a default class it takes its defaults from) and how messages name it (shared: a class's
/// layer is handed to every element of the class).
#[derive(Clone, Debug)]
pub(crate) struct Src<'a> {
    pub el: &'a Element,
    pub label: std::rc::Rc<str>,
}

/// The refusal of a value of `src`: the file it was written in, its label, the value, the
/// reason and the line.
pub(crate) fn refuse(
    files: &[String],
    src: &Src,
    value: impl Into<String>,
    reason: impl std::fmt::Display,
) -> UrdfError {
    UrdfError::new(
        &files[src.el.file],
        &*src.label,
        value,
        format!("{reason} (line {})", src.el.line),
    )
}

/// An element's attributes with its defaults: the layers, first the default class's (its
/// ancestors' first), last the element's own.
pub(crate) struct Attrs<'a, 'f> {
    pub layers: Vec<Src<'a>>,
    pub files: &'f [String],
}

/// Attributes of a compiled element as written (the innermost layer's text), kept for the
/// messages that refuse it later.
#[derive(Clone, Debug, Default)]
pub(crate) struct Written<'a>(Vec<(&'static str, &'a str)>);

impl<'a> Written<'a> {
    /// The texts of those of `keys` the element or its defaults give.
    pub fn of(a: &Attrs<'a, '_>, keys: &[&'static str]) -> Self {
        Written(
            keys.iter()
                .filter_map(|&k| a.text(k).map(|v| (k, v)))
                .collect(),
        )
    }

    /// `key="text"` as written, or empty when not given.
    pub fn show(&self, key: &str) -> String {
        self.0
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(k, v)| format!("{k}=\"{v}\""))
            .unwrap_or_default()
    }
}

const ORIENTATIONS: [&str; 5] = ["quat", "axisangle", "xyaxes", "zaxis", "euler"];

/// Up to `max` numbers of a list written with white space between them, or why not.
pub(crate) fn numbers(text: &str, max: usize) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for word in text.split_ascii_whitespace() {
        if out.len() == max {
            return Err(format!("has more than {max} numbers"));
        }
        let x: f64 = word
            .parse()
            .map_err(|_| format!("{word:?} is not a number"))?;
        if !x.is_finite() {
            return Err(format!("{word:?} is not a finite number"));
        }
        out.push(x);
    }
    Ok(out)
}

impl<'a> Attrs<'a, '_> {
    /// The element's own layer.
    pub fn own(&self) -> &Src<'a> {
        self.layers
            .last()
            .expect("an element is its own last layer")
    }

    /// The refusal of the element itself.
    pub fn refuse(&self, value: impl Into<String>, reason: impl std::fmt::Display) -> UrdfError {
        refuse(self.files, self.own(), value, reason)
    }

    /// The innermost layer that gives `key`, and the value it gives.
    pub fn last(&self, key: &str) -> Option<(&'a str, &Src<'a>)> {
        self.layers
            .iter()
            .rev()
            .find_map(|s| s.el.attr(key).map(|v| (v, s)))
    }

    /// `key="text"` as the innermost layer giving it writes it, or empty when none does.
    pub fn written(&self, key: &str) -> String {
        self.last(key)
            .map(|(v, _)| format!("{key}=\"{v}\""))
            .unwrap_or_default()
    }

    /// Whether the element or its defaults give `key`.
    pub fn has(&self, key: &str) -> bool {
        self.last(key).is_some()
    }

    /// The text of `key`, if given.
    pub fn text(&self, key: &str) -> Option<&'a str> {
        self.last(key).map(|(v, _)| v)
    }

    /// Exactly `N` numbers, if given.
    pub fn fixed<const N: usize>(&self, key: &str) -> Result<Option<[f64; N]>, UrdfError> {
        let Some((text, src)) = self.last(key) else {
            return Ok(None);
        };
        let v = numbers(text, N).map_err(|why| self.bad(src, key, text, &why))?;
        if v.len() != N {
            let want = if N == 1 {
                "a number".into()
            } else {
                format!("{N} numbers")
            };
            return Err(self.bad(src, key, text, &format!("must be {want}")));
        }
        let mut out = [0.0; N];
        out.copy_from_slice(&v);
        Ok(Some(out))
    }

    /// One number, if given.
    pub fn number(&self, key: &str) -> Result<Option<f64>, UrdfError> {
        Ok(self.fixed::<1>(key)?.map(|[x]| x))
    }

    /// A list of up to `N` numbers: each layer that gives `key` overwrites the first entries,
    /// the rest keep what the layers before (or `init`) gave, as MuJoCo reads `size`,
    /// `damping`, `gear`.
    pub fn overlay<const N: usize>(
        &self,
        key: &str,
        init: [f64; N],
    ) -> Result<[f64; N], UrdfError> {
        let mut out = init;
        for src in &self.layers {
            let Some(text) = src.el.attr(key) else {
                continue;
            };
            let v = numbers(text, N).map_err(|why| self.bad(src, key, text, &why))?;
            if v.is_empty() {
                return Err(self.bad(src, key, text, &format!("must be 1 to {N} numbers")));
            }
            out[..v.len()].copy_from_slice(&v);
        }
        Ok(out)
    }

    /// An integer, if given.
    pub fn int(&self, key: &str) -> Result<Option<i64>, UrdfError> {
        let Some((text, src)) = self.last(key) else {
            return Ok(None);
        };
        text.trim()
            .parse()
            .map(Some)
            .map_err(|_| self.bad(src, key, text, "must be an integer"))
    }

    /// One of the keywords `allowed`, if given.
    pub fn keyword(
        &self,
        key: &str,
        allowed: &[&'static str],
    ) -> Result<Option<&'static str>, UrdfError> {
        let Some((text, src)) = self.last(key) else {
            return Ok(None);
        };
        match allowed.iter().find(|k| **k == text) {
            Some(k) => Ok(Some(k)),
            None => Err(self.bad(
                src,
                key,
                text,
                &format!("must be one of {}", allowed.join(", ")),
            )),
        }
    }

    /// `"true"` or `"false"`, if given.
    pub fn boolean(&self, key: &str) -> Result<Option<bool>, UrdfError> {
        Ok(self.keyword(key, &["true", "false"])?.map(|k| k == "true"))
    }

    fn bad(&self, src: &Src, key: &str, text: &str, why: &str) -> UrdfError {
        refuse(
            self.files,
            src,
            format!("{key}=\"{text}\""),
            format!("{key} {why}"),
        )
    }

    /// The orientation the innermost layer that writes one gives (`None`: none does), each
    /// layer allowed one of quat, axisangle, xyaxes, zaxis, euler.
    pub fn orientation(&self, angles: &Angles) -> Result<Option<UnitQuaternion<f64>>, UrdfError> {
        for src in self.layers.iter().rev() {
            let given: Vec<&str> = ORIENTATIONS
                .into_iter()
                .filter(|k| src.el.attr(k).is_some())
                .collect();
            match given.as_slice() {
                [] => continue,
                [key] => {
                    let one = Attrs {
                        layers: vec![src.clone()],
                        files: self.files,
                    };
                    return one.orientation_of(key, angles).map(Some);
                }
                many => {
                    return Err(refuse(
                        self.files,
                        src,
                        many.join(" "),
                        "multiple orientation specifiers are not allowed (MuJoCo reads one)",
                    ));
                }
            }
        }
        Ok(None)
    }

    fn orientation_of(&self, key: &str, angles: &Angles) -> Result<UnitQuaternion<f64>, UrdfError> {
        let (text, src) = self.last(key).expect("the key is given");
        let small = |what: &str| {
            self.bad(
                src,
                key,
                text,
                &format!("{what} too small (MuJoCo refuses it)"),
            )
        };
        match key {
            "quat" => {
                let [w, x, y, z] = self.fixed::<4>(key)?.expect("given");
                quaternion(w, x, y, z).ok_or_else(|| small("quaternion"))
            }
            "axisangle" => {
                let [x, y, z, a] = self.fixed::<4>(key)?.expect("given");
                let axis = Vector3::new(x, y, z);
                if axis.norm() < EPS {
                    return Err(small("axis"));
                }
                let half = angles.radians(a) / 2.0;
                let u = axis / axis.norm() * half.sin();
                Ok(UnitQuaternion::new_normalize(Quaternion::new(
                    half.cos(),
                    u.x,
                    u.y,
                    u.z,
                )))
            }
            "xyaxes" => {
                let v = self.fixed::<6>(key)?.expect("given");
                let mut x = Vector3::new(v[0], v[1], v[2]);
                let mut y = Vector3::new(v[3], v[4], v[5]);
                if x.norm() < EPS {
                    return Err(small("x axis"));
                }
                x /= x.norm();
                y -= x * x.dot(&y);
                if y.norm() < EPS {
                    return Err(small("y axis (orthogonalised)"));
                }
                y /= y.norm();
                let z = x.cross(&y);
                if z.norm() < EPS {
                    return Err(small("x × y"));
                }
                let z = z / z.norm();
                let m = Matrix3::from_columns(&[x, y, z]);
                Ok(UnitQuaternion::from_rotation_matrix(
                    &Rotation3::from_matrix_unchecked(m),
                ))
            }
            "zaxis" => {
                let [x, y, z] = self.fixed::<3>(key)?.expect("given");
                z_to(&Vector3::new(x, y, z)).ok_or_else(|| small("z axis"))
            }
            _ => {
                let e = self.fixed::<3>(key)?.expect("given");
                let mut q = Quaternion::new(1.0, 0.0, 0.0, 0.0);
                for (i, &axis) in angles.seq.iter().enumerate() {
                    let half = angles.radians(e[i]) / 2.0;
                    let (s, c) = half.sin_cos();
                    let r = match axis.to_ascii_lowercase() {
                        b'x' => Quaternion::new(c, s, 0.0, 0.0),
                        b'y' => Quaternion::new(c, 0.0, s, 0.0),
                        _ => Quaternion::new(c, 0.0, 0.0, s),
                    };
                    // moving axes (lower case) post-multiply, fixed axes pre-multiply
                    q = if axis.is_ascii_lowercase() {
                        q * r
                    } else {
                        r * q
                    };
                }
                Ok(UnitQuaternion::new_normalize(q))
            }
        }
    }
}

/// The unit quaternion w x y z normalised; `None` for one of norm below [`EPS`].
pub(crate) fn quaternion(w: f64, x: f64, y: f64, z: f64) -> Option<UnitQuaternion<f64>> {
    let q = Quaternion::new(w, x, y, z);
    (q.norm() >= EPS).then(|| UnitQuaternion::new_normalize(q))
}

/// MuJoCo's `mjuu_z2quat`: the smallest rotation taking z to `v` (about x when `v` is
/// ±z); `None` for a `v` shorter than [`EPS`].
pub(crate) fn z_to(v: &Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    let n = v.norm();
    if n < EPS {
        return None;
    }
    let v = v / n;
    let mut axis = Vector3::z().cross(&v);
    let s = axis.norm();
    if s < 1e-10 {
        axis = Vector3::x();
    } else {
        axis /= s;
    }
    let half = s.atan2(v.z) / 2.0;
    let u = axis * half.sin();
    Some(UnitQuaternion::new_normalize(Quaternion::new(
        half.cos(),
        u.x,
        u.y,
        u.z,
    )))
}

/// A placement: a translation and a rotation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pose {
    pub pos: Vector3<f64>,
    pub rot: UnitQuaternion<f64>,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        pos: Vector3::new(0.0, 0.0, 0.0),
        rot: UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(1.0, 0.0, 0.0, 0.0)),
    };

    /// `inner` (given in this pose's frame) in the frame this pose is given in.
    pub fn then(&self, inner: &Pose) -> Pose {
        Pose {
            pos: self.pos + self.rot * inner.pos,
            rot: UnitQuaternion::new_normalize(*(self.rot * inner.rot).quaternion()),
        }
    }
}
