//! Fixed-length lists of numbers (a point, an axis, an inertia): read as a list and refused at
//! any other length, saying the length expected, on every path (the file's text and the table
//! an override changed read alike; serde's arrays would cut a longer list short on one and
//! refuse it on the other).

use serde::de::Error;
use serde::{Deserialize, Deserializer};

/// The list as exactly `N` numbers named `names`, or "must be N numbers (names), got M".
fn exact<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
    names: &str,
) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let got = v.len();
    v.try_into()
        .map_err(|_| D::Error::custom(format!("must be {N} numbers ({names}), got {got}")))
}

/// A point or vector in the plane: `[x, y]`.
pub fn xy<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    exact(d, "x, y")
}

/// Harmonic numbers: `[n_x, n_y]`.
pub fn harmonics<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    exact(d, "n_x, n_y")
}

/// A point or vector in space: `[x, y, z]`.
pub fn xyz<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    exact(d, "x, y, z")
}

/// [`xyz`], optional.
pub fn xyz_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 3]>, D::Error> {
    Option::<Xyz>::deserialize(d).map(|o| o.map(|p| p.0))
}

/// Roll, pitch and yaw: `[roll, pitch, yaw]`.
pub fn rpy_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 3]>, D::Error> {
    Option::<Rpy>::deserialize(d).map(|o| o.map(|p| p.0))
}

/// An inertia tensor's six entries: `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`.
pub fn inertia<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 6], D::Error> {
    exact(d, "Ixx, Iyy, Izz, Ixy, Ixz, Iyz")
}

/// A box in the plane: `[x0, y0, x1, y1]`.
pub fn box2<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 4], D::Error> {
    exact(d, "x0, y0, x1, y1")
}

struct Xyz([f64; 3]);

impl<'de> Deserialize<'de> for Xyz {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        xyz(d).map(Xyz)
    }
}

struct Rpy([f64; 3]);

impl<'de> Deserialize<'de> for Rpy {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        exact(d, "roll, pitch, yaw").map(Rpy)
    }
}
