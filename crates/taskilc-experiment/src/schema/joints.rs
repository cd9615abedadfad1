//! A value given once for every joint or joint by joint.

use serde::Deserialize;

/// A value per joint: one number for every joint, or a list with one entry per joint.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged, expecting = "a number, or a list with one number per joint")]
pub enum PerJoint {
    /// The same value at every joint.
    All(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl PerJoint {
    /// The values for `n` joints (a list is kept as it is, for the length check to name).
    pub fn values(&self, n: usize) -> Vec<f64> {
        match self {
            Self::All(v) => vec![*v; n],
            Self::Each(v) => v.clone(),
        }
    }
}
