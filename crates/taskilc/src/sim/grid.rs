//! The trial's signals on its grid t_k = k dt: the desired motion at every half step, computed
//! once per simulator and shareable ([`DesiredTable`]), and the learned signals between
//! samples (linear interpolation).

use crate::motion::trajectory::DesiredMotion;
use nalgebra::Vector3;
use std::sync::Arc;

/// A simulator's desired motion at every half step of its grid
/// ([`Simulator::desired_table`](crate::sim::Simulator::desired_table)), for simulators of the same
/// motion on the same grid to share rather than each compute
/// ([`SimulatorSetup::table`](crate::sim::SimulatorSetup::table)): the cases of a sweep that differ
/// only in their gains and learning, say. Cheap to clone.
#[derive(Clone, Debug)]
pub struct DesiredTable {
    pub(in crate::sim) points: Arc<[(Vector3<f64>, Vector3<f64>)]>,
    pub(in crate::sim) dt_bits: u64,
}

impl DesiredTable {
    /// Whether this is the table of a grid of `samples` samples `dt` apart.
    pub fn fits(&self, dt: f64, samples: usize) -> bool {
        self.dt_bits == dt.to_bits() && self.points.len() == (2 * samples).saturating_sub(1)
    }

    /// The memory its points take (bytes), shared by every holder.
    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(&*self.points)
    }
}

/// x_d and x_d-dot at t: from the half-step table when t is on it, else computed.
#[inline]
pub(in crate::sim) fn desired_at(
    table: &[(Vector3<f64>, Vector3<f64>)],
    motion: &dyn DesiredMotion,
    dt: f64,
    t: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    match half_step_index(table.len(), dt, t) {
        Some(i) => table[i],
        None => motion.desired(t),
    }
}

/// The learned signals (v, σ) at substep j of m between grid samples k and k + 1, linearly
/// interpolated (the samples themselves at j = 0 and j = m).
#[inline(always)]
pub(in crate::sim) fn learned_at(
    v: &[Vector3<f64>],
    sigma: &[f64],
    k: usize,
    j: usize,
    m: usize,
) -> (Vector3<f64>, f64) {
    if j == 0 {
        (v[k], sigma[k])
    } else if j == m {
        (v[k + 1], sigma[k + 1])
    } else {
        let a = j as f64 / m as f64;
        (
            v[k] + (v[k + 1] - v[k]) * a,
            sigma[k] + (sigma[k + 1] - sigma[k]) * a,
        )
    }
}

/// The entry of a half-step table of `len` entries (time `i dt / 2`) at t, if t is on it.
#[inline(always)]
pub(in crate::sim) fn half_step_index(len: usize, dt: f64, t: f64) -> Option<usize> {
    let i = (2.0 * t / dt).round();
    (i >= 0.0 && (i as usize) < len && (2.0 * t / dt - i).abs() < 1e-6).then_some(i as usize)
}
