//! The closed loop linearised about a trial: the lifted plant G of
//! [`learning::lifted`](crate::learning::lifted) for this simulator's robot, world and grid.
//!
//! The trial is replayed on the controller's samples through the imperfect world's
//! per-sample step (the ideal world is the imperfect world with nothing imperfect): the
//! controller of eq. 2 (eq. 26 with the pen on the paper) on the nominal model, the plant
//! (mismatched, with friction, saturated) integrated by the simulator's RK4 substeps, the pen's
//! constraint with its stabilisation and projection. Each sample's map
//! `(s_j, z_j, z_{j+1}) -> (s_{j+1}, y_j)` is then differentiated by central differences, one
//! column per state and input coordinate: A_j, B_j, F_j, C_j, D_j are the derivatives of the
//! very arithmetic a trial runs, to the differences' accuracy (about 1e-9 relative with steps
//! of 1e-5), not of a second model of it.
//!
//! [`Simulator::linearize_with`] trades that exactness for speed, for the learning laws that
//! linearise after every trial ([`LinearizeOptions`]): every `stride`-th sample differentiated
//! and the blocks between interpolated, forward differences from the replay's own step, and in
//! the ideal world the replay and its perturbations stepped by the simulator's compiled kernel
//! (as its trials are) instead of the imperfect world's general step.
//! [`LinearizeOptions::for_learning`] is the measured compromise.
//!
//! The linearisation sees the world without its randomness: sensor readings exact (no noise,
//! quantisation), the disturbance of the trial given held as it was. Sensor delay and a
//! differenced velocity estimate add state the lifted plant does not carry, and a pen that
//! lifts switches its dynamics: those are refused.

mod blocks;
mod engine;

use crate::learning::lifted::LiftedPlant;
use crate::model::{JointVector, State};
use crate::record::TrialRecord;
use crate::sim::imperfect_world::ImperfectWorld;
use crate::sim::simulator::Simulator;
use crate::sim::stage::SolveError;
use crate::world::Realities;
use crate::world::sensing::{Sensing, VelocityEstimate};
use blocks::{Differencing, Shape};
use engine::{Compiled, General, SampleMap};
use nalgebra::Vector3;

/// Why a simulator's trial cannot be linearised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    /// A pen that lifts between strokes: the contact switches.
    #[error(
        "contact.lift: a pen that lifts switches its dynamics at every landing; the certificate covers a pen held on the paper or none"
    )]
    PenLifts,
    /// The sensors delay their readings.
    #[error(
        "sensing.delay_samples = {0}: a delayed reading adds state the certificate does not model"
    )]
    SensorDelay(usize),
    /// The speed is estimated by differences.
    #[error(
        "sensing.velocity = \"difference\": the estimate's memory adds state the certificate does not model"
    )]
    VelocityEstimate,
    /// The learned signals do not fit the grid.
    #[error("the learned signals have {got} samples, the grid {expected}")]
    Signals {
        /// Samples given.
        got: usize,
        /// Grid samples.
        expected: usize,
    },
    /// The closed loop could not be evaluated along the trial.
    #[error("t = {time:.4} s: {source}")]
    Dynamics {
        /// Time within the trial (s).
        time: f64,
        /// The failure.
        source: SolveError,
    },
}

/// A trial linearised: its lifted plant and the reference it was linearised about.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// G: δy = G δz on the controller's samples.
    pub plant: LiftedPlant,
    /// The reference input z_j = (v, σ) per controller sample, sample-major.
    pub inputs: Vec<f64>,
    /// The reference output y_j = (Δx, Δx-dot, λ) per controller sample, as the learning
    /// reads it.
    pub outputs: Vec<f64>,
    /// The reference states (q, q-dot) at the controller samples.
    pub states: Vec<State>,
    /// Grid steps per controller sample.
    pub period: usize,
}

/// How [`Simulator::linearize_with`] differentiates a trial: [`exact`](Self::exact) is
/// [`Simulator::linearize`]'s, [`for_learning`](Self::for_learning) the fast default of the
/// learning laws that relinearise after every trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearizeOptions {
    /// Differentiate every `stride`-th controller sample (and the last two, which close the
    /// trial), and fill the blocks of the samples between from theirs, entry by entry
    /// ([`interpolation`](Self::interpolation)). 1: every sample differentiated; 0 is taken
    /// as 1.
    pub stride: usize,
    /// The differentiated samples at most this far apart (s): the stride is cut to the
    /// controller samples that fit in it (at least one), so that a slow digital controller's
    /// samples, far apart, are not skipped by a stride meant for fast ones. Infinity: the
    /// stride alone.
    pub max_spacing_s: f64,
    /// Forward differences from the replay's own step instead of central ones: per
    /// differentiated sample, nx + nz steps (+ nz for F with a continuous controller) beside
    /// the replay's, instead of twice as many; about 1e-7 relative instead of 1e-9.
    pub one_sided: bool,
    /// In the ideal world, step the replay and its perturbations by the simulator's compiled
    /// kernel ([`Simulator::kernel`]), exactly as its trials are stepped, rather than by the
    /// imperfect world's general per-sample step (the nominal model's modular controller and
    /// the plant's kernel): the same closed loop, to rounding, two to three times faster.
    /// Ignored in an imperfect world.
    pub compiled_kernel: bool,
    /// How the blocks between the differentiated samples are filled.
    pub interpolation: Interpolation,
}

/// How [`LinearizeOptions::stride`] fills the blocks between the differentiated samples, entry
/// by entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Linearly between the two differentiated samples around: an error of order stride².
    Linear,
    /// By the cubic through the four nearest differentiated samples (Lagrange's, two on each
    /// side but at the ends): an error of order stride⁴ where the blocks vary smoothly.
    Cubic,
}

impl LinearizeOptions {
    /// [`Simulator::linearize`]'s: every sample, central differences, the general step.
    pub const fn exact() -> Self {
        Self {
            stride: 1,
            max_spacing_s: f64::INFINITY,
            one_sided: false,
            compiled_kernel: false,
            interpolation: Interpolation::Linear,
        }
    }

    /// The learning laws' default: every 20th controller sample but at most 20 ms apart,
    /// cubic interpolation between, forward differences, the compiled kernel. Measured on the
    /// shipped experiments (`crates/taskilc-experiment/tests/fast_linearize.rs`): G z and Gᵀ w
    /// for smooth z and w within 0.06 % of the exact plant's (the interpolation's error; the
    /// differences' is 1e-6), in 1.6 to 2.4 times the trial's own simulation time with
    /// [`Simulator::linearize_into`] (the exact linearisation takes 20 to 160 times). Blocks
    /// that change within the spacing are smeared: friction's smoothed Coulomb term at a
    /// joint's reversal (`mismatch-friction`: 1.3 %).
    pub const fn for_learning() -> Self {
        Self {
            stride: 20,
            max_spacing_s: 0.02,
            one_sided: true,
            compiled_kernel: true,
            interpolation: Interpolation::Cubic,
        }
    }

    /// The stride on controller samples `period_s` apart: [`stride`](Self::stride), cut to
    /// [`max_spacing_s`](Self::max_spacing_s).
    pub fn stride_at(&self, period_s: f64) -> usize {
        // the spacing's samples, a rounding short of a whole number counted whole
        let fit = (self.max_spacing_s / period_s * (1.0 + 1e-9)).floor();
        let fit = if fit >= usize::MAX as f64 {
            usize::MAX
        } else {
            fit as usize
        };
        self.stride.min(fit).max(1)
    }
}

impl Default for LinearizeOptions {
    /// [`exact`](Self::exact).
    fn default() -> Self {
        Self::exact()
    }
}

impl Simulator {
    /// Linearises trial number `trial` (its disturbance is that trial's), run from `start` with
    /// the learned signals `v`, `sigma` on the grid, about its own motion: see the
    /// [module documentation](self). `learns_force`: σ is an input (eq. 27 learns it).
    /// [`linearize_with`](Self::linearize_with) the [exact](LinearizeOptions::exact) options.
    pub fn linearize(
        &mut self,
        trial: usize,
        start: &State,
        signals: (&[Vector3<f64>], &[f64]),
        learns_force: bool,
    ) -> Result<Linearization, LinearizeError> {
        self.linearize_with(
            trial,
            start,
            signals,
            learns_force,
            &LinearizeOptions::exact(),
        )
    }

    /// [`linearize`](Self::linearize) as `options` say: the same model, approximated for
    /// speed (see [`LinearizeOptions`]). Allocates its result and its scratch per call; the
    /// steps themselves do not allocate.
    pub fn linearize_with(
        &mut self,
        trial: usize,
        start: &State,
        signals: (&[Vector3<f64>], &[f64]),
        learns_force: bool,
        options: &LinearizeOptions,
    ) -> Result<Linearization, LinearizeError> {
        let mut lin = Linearization {
            plant: LiftedPlant::new(0, 0, 0, 0),
            inputs: Vec::new(),
            outputs: Vec::new(),
            states: Vec::new(),
            period: 1,
        };
        self.linearize_into(&mut lin, trial, start, signals, learns_force, options)?;
        Ok(lin)
    }

    /// [`linearize_with`](Self::linearize_with) into `lin`, reusing its storage: a learning
    /// law that relinearises after every trial keeps one and saves the allocations (and the
    /// first touch of fresh memory, a good part of a fast linearisation's time). On an error
    /// `lin` holds a partial result.
    pub fn linearize_into(
        &mut self,
        lin: &mut Linearization,
        trial: usize,
        start: &State,
        (v, sigma): (&[Vector3<f64>], &[f64]),
        learns_force: bool,
        options: &LinearizeOptions,
    ) -> Result<(), LinearizeError> {
        self.linearizable()?;
        let n = self.core.samples;
        if v.len() != n || sigma.len() != n {
            return Err(LinearizeError::Signals {
                got: v.len().min(sigma.len()),
                expected: n,
            });
        }
        let dim = self.core.arm.robot.task().dim();
        if self.imperfect.is_none() && options.compiled_kernel {
            let sample = self.dispatch.sample;
            let mut map = Compiled::new(&mut self.core, sample, dim, learns_force);
            return linearize_by(&mut map, 1, start, (v, sigma), options, lin);
        }
        // the simulator's own imperfect world, given back after; or the ideal one
        let own = self.imperfect.take();
        let kept = own.is_some();
        let mut world = match own {
            Some(world) => world,
            None => ImperfectWorld::new(&self.core.arm, &Realities::default(), self.core.dt, n)
                .expect("the ideal world's plant is the nominal robot"),
        };
        self.core.fill_disturbance(&mut world, trial);
        let r = world.digital().map_or(1, |(_, r)| r);
        let mut map = General::new(&mut self.core, &mut world, dim, learns_force);
        let result = linearize_by(&mut map, r, start, (v, sigma), options, lin);
        if kept {
            self.imperfect = Some(world);
        }
        result
    }

    /// [`linearize_into`](Self::linearize_into) about the trial `rec` this simulator just ran
    /// from its start with the learned signals `(v, σ)`: in the ideal world, with the compiled
    /// kernel, the trial's recorded states and errors are the reference (the replay would give
    /// the same numbers, bit for bit), so only the differentiated samples are stepped; in any
    /// other world, or from a record that does not hold every sample's state and errors (a
    /// sweep's lean record), the reference is replayed as `linearize_into` does.
    pub fn linearize_about(
        &mut self,
        lin: &mut Linearization,
        rec: &TrialRecord,
        (v, sigma): (&[Vector3<f64>], &[f64]),
        learns_force: bool,
        options: &LinearizeOptions,
    ) -> Result<(), LinearizeError> {
        self.linearizable()?;
        let n = self.core.samples;
        let dim = self.core.arm.robot.task().dim();
        let dof = self.core.arm.robot.dof();
        let recorded = rec.q.len() == n * dof
            && rec.qdot.len() == n * dof
            && rec.dx.len() == n
            && rec.dx_dot.len() == n
            && rec.lambda.len() == n;
        if self.imperfect.is_some() || !options.compiled_kernel || !recorded {
            let start = self.start();
            return self.linearize_into(lin, rec.trial, &start, (v, sigma), learns_force, options);
        }
        let sample = self.dispatch.sample;
        let mut map = Compiled::new(&mut self.core, sample, dim, learns_force);
        let shape = shape_of(&map, 1, dof);
        let ny = shape.ny;
        if v.len() != n || sigma.len() != n {
            return Err(LinearizeError::Signals {
                got: v.len().min(sigma.len()),
                expected: n,
            });
        }
        fill_inputs(&mut lin.inputs, &shape, (1, dim), (v, sigma));
        lin.period = 1;
        lin.states.clear();
        lin.states.extend((0..n).map(|k| State {
            q: JointVector::from_slice(&rec.q[k * dof..(k + 1) * dof]),
            qdot: JointVector::from_slice(&rec.qdot[k * dof..(k + 1) * dof]),
        }));
        lin.outputs.resize(n * ny, 0.0);
        for (k, y) in lin.outputs.chunks_exact_mut(ny).enumerate() {
            for c in 0..dim {
                y[c] = rec.dx[k][c];
                y[dim + c] = rec.dx_dot[k][c];
            }
            if map.contact() {
                y[2 * dim] = rec.lambda[k];
            }
        }
        let dt = map.dt();
        blocks::differentiate(
            &mut map,
            &shape,
            &lin.inputs,
            (&lin.states, &lin.outputs),
            differencing(options, dt),
            &mut lin.plant,
        )
        .map_err(|(j, source)| LinearizeError::Dynamics {
            time: j as f64 * dt,
            source,
        })
    }

    /// Whether [`linearize`](Self::linearize) can linearise this simulator's trials: refused
    /// for a pen that lifts, a sensor that delays its readings or differences the angles.
    pub fn linearizable(&self) -> Result<(), LinearizeError> {
        let sensing = self.imperfect.as_ref().and_then(|w| w.digital());
        linearizable(self.hybrid.is_some(), sensing.map(|(s, _)| s))
    }
}

/// Whether a trial can be linearised: not with a pen that lifts (`pen_lifts`), nor a digital
/// controller's `sensing` that delays its readings or differences the angles. The one rule
/// [`Simulator::linearizable`] and an experiment's model-based law are refused by.
pub fn linearizable(pen_lifts: bool, sensing: Option<&Sensing>) -> Result<(), LinearizeError> {
    if pen_lifts {
        return Err(LinearizeError::PenLifts);
    }
    if let Some(sensing) = sensing {
        if sensing.delay_samples > 0 {
            return Err(LinearizeError::SensorDelay(sensing.delay_samples));
        }
        if !matches!(sensing.velocity, VelocityEstimate::Exact) {
            return Err(LinearizeError::VelocityEstimate);
        }
    }
    Ok(())
}

/// The trial linearised through `map` into `lin`, on the controller samples `r` grid steps
/// apart: the inputs read off the grid, the reference replayed, the blocks differentiated.
fn linearize_by<M: SampleMap>(
    map: &mut M,
    r: usize,
    start: &State,
    (v, sigma): (&[Vector3<f64>], &[f64]),
    options: &LinearizeOptions,
    lin: &mut Linearization,
) -> Result<(), LinearizeError> {
    let dof = start.dof();
    let shape = shape_of(map, r, dof);
    lin.period = r;
    fill_inputs(&mut lin.inputs, &shape, (r, map.dim()), (v, sigma));
    let inputs = &lin.inputs;
    let dt = map.dt();
    let fail = |(j, source): (usize, SolveError)| LinearizeError::Dynamics {
        time: (j * r) as f64 * dt,
        source,
    };
    blocks::replay(
        map,
        &shape,
        start,
        inputs,
        (&mut lin.outputs, &mut lin.states),
    )
    .map_err(fail)?;
    blocks::differentiate(
        map,
        &shape,
        inputs,
        (&lin.states, &lin.outputs),
        differencing(options, r as f64 * dt),
        &mut lin.plant,
    )
    .map_err(fail)
}

/// The shape of the lifted plant of `map`'s trial on controller samples `r` grid steps apart,
/// for an arm of `dof` joints.
fn shape_of<M: SampleMap>(map: &M, r: usize, dof: usize) -> Shape {
    let (n, dim, learns_force) = (map.samples(), map.dim(), map.learns_force());
    Shape {
        nx: 2 * dof,
        nz: dim + usize::from(learns_force),
        ny: 2 * dim + usize::from(map.contact()),
        points: (n - 1) / r + 1,
        held: map.holds_input(),
    }
}

/// The reference inputs z_j = (v, σ) read off the grid at the controller samples `r` apart,
/// into `inputs`: `dim` coordinates of v, then σ if the shape has an input more.
fn fill_inputs(
    inputs: &mut Vec<f64>,
    shape: &Shape,
    (r, dim): (usize, usize),
    (v, sigma): (&[Vector3<f64>], &[f64]),
) {
    let (nz, points) = (shape.nz, shape.points);
    inputs.resize(points * nz, 0.0);
    for (j, z) in inputs.chunks_exact_mut(nz).enumerate() {
        z[..dim].copy_from_slice(&v[j * r].as_slice()[..dim]);
        if nz > dim {
            z[dim] = sigma[j * r];
        }
    }
}

/// How `options` differentiate controller samples `period_s` apart.
fn differencing(options: &LinearizeOptions, period_s: f64) -> Differencing {
    Differencing {
        stride: options.stride_at(period_s),
        one_sided: options.one_sided,
        cubic: options.interpolation == Interpolation::Cubic,
    }
}
