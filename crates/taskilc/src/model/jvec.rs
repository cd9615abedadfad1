//! Fixed-capacity joint-space vectors: the small `Copy` type that holds q, q-dot, torques.
//!
//! A [`JointVector`] owns `MAX_DOF` slots on the stack and a length, so that a state can be
//! copied to reset a trial and the integrator never touches the heap.

use std::ops::{Deref, DerefMut};

/// Largest number of joints a chain may have.
pub const MAX_DOF: usize = 32;

/// A vector of one value per joint (rad, rad/s, N m, ...), stored inline.
#[derive(Clone, Copy, PartialEq)]
pub struct JointVector {
    len: usize,
    data: [f64; MAX_DOF],
}

impl JointVector {
    /// `n` zeros. Panics if `n > MAX_DOF` (checked when the robot is built).
    pub fn zeros(n: usize) -> Self {
        assert!(
            n <= MAX_DOF,
            "at most {MAX_DOF} joints are supported, got {n}"
        );
        Self {
            len: n,
            data: [0.0; MAX_DOF],
        }
    }

    /// Copy of a slice. Panics if it is longer than `MAX_DOF`.
    pub fn from_slice(values: &[f64]) -> Self {
        let mut v = Self::zeros(values.len());
        v.data[..values.len()].copy_from_slice(values);
        v
    }

    /// Degrees to radians, element by element.
    pub fn from_degrees(values_deg: &[f64]) -> Self {
        let mut v = Self::from_slice(values_deg);
        for x in v.iter_mut() {
            *x = x.to_radians();
        }
        v
    }

    /// Largest absolute entry (0 for an empty vector).
    pub fn max_abs(&self) -> f64 {
        self.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Dot product with another vector of the same length.
    pub fn dot(&self, other: &Self) -> f64 {
        debug_assert_eq!(self.len, other.len);
        self.iter().zip(other.iter()).map(|(a, b)| a * b).sum()
    }

    /// Every slot, the unused ones past the length included: a loop whose bound is known when
    /// it is compiled (a fused kernel's number of joints) indexes these without bounds checks.
    #[inline(always)]
    pub(crate) fn slots(&self) -> &[f64; MAX_DOF] {
        &self.data
    }

    /// [`slots`](Self::slots), to write. Slots past the length must be left as they are.
    #[inline(always)]
    pub(crate) fn slots_mut(&mut self) -> &mut [f64; MAX_DOF] {
        &mut self.data
    }

    /// `self + s * other`, element by element.
    #[inline]
    pub fn add_scaled(&self, s: f64, other: &Self) -> Self {
        debug_assert_eq!(self.len, other.len);
        let mut out = *self;
        for i in 0..self.len {
            out.data[i] += s * other.data[i];
        }
        out
    }
}

impl Deref for JointVector {
    type Target = [f64];
    #[inline]
    fn deref(&self) -> &[f64] {
        &self.data[..self.len]
    }
}

impl DerefMut for JointVector {
    #[inline]
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.data[..self.len]
    }
}

impl std::fmt::Debug for JointVector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

/// Joint positions and velocities at one instant: what a trial resets and the integrator advances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Joint angles q (rad).
    pub q: JointVector,
    /// Joint velocities q-dot (rad/s).
    pub qdot: JointVector,
}

impl State {
    /// At rest at `q`.
    pub fn at_rest(q: JointVector) -> Self {
        Self {
            q,
            qdot: JointVector::zeros(q.len()),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.q.len()
    }
}
