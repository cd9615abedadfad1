//! The map of one controller sample, `(s_j, z_j, z_{j+1}) -> (s_{j+1}, y_j)`, as the
//! linearisation evaluates it: by the imperfect world's general step ([`General`], what
//! [`Simulator::linearize`](crate::sim::Simulator::linearize) differentiates), or in the ideal
//! world by the simulator's compiled kernel, as its trials step ([`Compiled`]).

use crate::model::State;
use crate::sim::dispatch::SampleFn;
use crate::sim::imperfect_world::ImperfectWorld;
use crate::sim::stage::SolveError;
use crate::sim::trial::Core;
use nalgebra::Vector3;

/// One controller sample's map, and what the linearisation reads about it.
pub(super) trait SampleMap {
    /// From `s` at controller sample `j`, with the learned input `now` there and `next` at
    /// j + 1 (`dim` coordinates of v, then σ with force learning): the output y_j into `y`,
    /// then, unless `last`, `s` advanced to sample j + 1.
    fn step(
        &mut self,
        j: usize,
        s: &mut State,
        now: &[f64],
        next: &[f64],
        last: bool,
        y: &mut [f64],
    ) -> Result<(), SolveError>;
    /// Grid samples N.
    fn samples(&self) -> usize;
    /// The grid step (s).
    fn dt(&self) -> f64;
    /// The task's dimension.
    fn dim(&self) -> usize;
    /// Whether σ is an input.
    fn learns_force(&self) -> bool;
    /// Whether λ is an output (the pen on the paper).
    fn contact(&self) -> bool;
    /// Whether the input is held over the sample (a digital controller): F = 0.
    fn holds_input(&self) -> bool;
}

/// The learned signals (v, σ) of an input z.
fn signal(z: &[f64], dim: usize, learns_force: bool) -> (Vector3<f64>, f64) {
    let mut w = Vector3::zeros();
    w.as_mut_slice()[..dim].copy_from_slice(&z[..dim]);
    (w, if learns_force { z[dim] } else { 0.0 })
}

/// The imperfect world's per-sample step (`Core::controller_step`).
pub(super) struct General<'a> {
    core: &'a mut Core,
    world: &'a mut ImperfectWorld,
    dim: usize,
    learns_force: bool,
}

impl<'a> General<'a> {
    pub(super) fn new(
        core: &'a mut Core,
        world: &'a mut ImperfectWorld,
        dim: usize,
        learns_force: bool,
    ) -> Self {
        Self {
            core,
            world,
            dim,
            learns_force,
        }
    }
}

impl SampleMap for General<'_> {
    fn step(
        &mut self,
        j: usize,
        s: &mut State,
        now: &[f64],
        next: &[f64],
        last: bool,
        y: &mut [f64],
    ) -> Result<(), SolveError> {
        let (dim, force) = (self.dim, self.learns_force);
        let here = signal(now, dim, force);
        let there = if last { here } else { signal(next, dim, force) };
        self.core
            .controller_step(self.world, j, s, here, there, y, dim)
    }
    fn samples(&self) -> usize {
        self.core.samples
    }
    fn dt(&self) -> f64 {
        self.core.dt
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn learns_force(&self) -> bool {
        self.learns_force
    }
    fn contact(&self) -> bool {
        self.core.arm.contact.is_some()
    }
    fn holds_input(&self) -> bool {
        self.world.digital().is_some()
    }
}

/// The ideal world's grid interval by the simulator's compiled kernel (`Core::sample_with`):
/// a continuous controller, one controller sample per grid sample.
pub(super) struct Compiled<'a> {
    core: &'a mut Core,
    sample: SampleFn,
    dim: usize,
    learns_force: bool,
}

impl<'a> Compiled<'a> {
    pub(super) fn new(
        core: &'a mut Core,
        sample: SampleFn,
        dim: usize,
        learns_force: bool,
    ) -> Self {
        Self {
            core,
            sample,
            dim,
            learns_force,
        }
    }
}

impl SampleMap for Compiled<'_> {
    fn step(
        &mut self,
        j: usize,
        s: &mut State,
        now: &[f64],
        next: &[f64],
        last: bool,
        y: &mut [f64],
    ) -> Result<(), SolveError> {
        let (dim, force) = (self.dim, self.learns_force);
        let here = signal(now, dim, force);
        let there = if last { here } else { signal(next, dim, force) };
        let sample = (self.sample)(self.core, j, s, here, there, last)?;
        for c in 0..dim {
            y[c] = sample.x[c] - sample.x_d[c];
            y[dim + c] = sample.xdot[c] - sample.xdot_d[c];
        }
        if self.core.arm.contact.is_some() {
            y[2 * dim] = sample.contact.map_or(0.0, |c| c.lambda);
        }
        Ok(())
    }
    fn samples(&self) -> usize {
        self.core.samples
    }
    fn dt(&self) -> f64 {
        self.core.dt
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn learns_force(&self) -> bool {
        self.learns_force
    }
    fn contact(&self) -> bool {
        self.core.arm.contact.is_some()
    }
    fn holds_input(&self) -> bool {
        false
    }
}
