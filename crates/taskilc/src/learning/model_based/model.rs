//! The lifted model a model-based law learns with ([`TrialModel`]: G_x and its transpose on the
//! learned samples), what an update did ([`ModelStep`]), and the trait of such laws
//! ([`ModelLaw`]).

use crate::learning::lifted::LiftedPlant;
use crate::math::krylov::top_singular;
use crate::math::solve::Solved;

/// The lifted model a model-based law learns with: δΔx = G δv on the controller's samples,
/// from a lifted plant whose first `dim` inputs of each sample are v and first `dim` outputs
/// are Δx; v of the samples from `learned` on is held (not an input). Vectors are
/// sample-major: `inputs()` = learned·dim entries, `outputs()` = P·dim.
#[derive(Debug)]
pub struct TrialModel<'a> {
    plant: &'a LiftedPlant,
    dim: usize,
    learned: usize,
    z: Vec<f64>,
    y: Vec<f64>,
}

impl<'a> TrialModel<'a> {
    /// The model of `plant` for `dim` task coordinates, v learned on the first `learned` samples.
    pub fn new(plant: &'a LiftedPlant, dim: usize, learned: usize) -> Self {
        assert!(
            dim <= plant.inputs() && dim <= plant.outputs(),
            "task coordinates"
        );
        let p = plant.points();
        Self {
            plant,
            dim,
            learned: learned.min(p),
            z: vec![0.0; p * plant.inputs()],
            y: vec![0.0; p * plant.outputs()],
        }
    }

    /// Entries of an input vector: learned samples × task coordinates.
    pub fn inputs(&self) -> usize {
        self.learned * self.dim
    }

    /// Entries of an output vector: samples × task coordinates.
    pub fn outputs(&self) -> usize {
        self.plant.points() * self.dim
    }

    /// Task coordinates.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The lifted plant it restricts.
    pub fn plant(&self) -> &LiftedPlant {
        self.plant
    }

    /// `de = G dv` by the forward pass.
    pub fn forward(&mut self, dv: &[f64], de: &mut [f64]) {
        let (nz, ny, m) = (self.plant.inputs(), self.plant.outputs(), self.dim);
        self.z.fill(0.0);
        for j in 0..self.learned {
            self.z[j * nz..j * nz + m].copy_from_slice(&dv[j * m..(j + 1) * m]);
        }
        self.plant.forward(&self.z, &mut self.y);
        for j in 0..self.plant.points() {
            de[j * m..(j + 1) * m].copy_from_slice(&self.y[j * ny..j * ny + m]);
        }
    }

    /// `dv = Gᵀ w` by the adjoint pass.
    pub fn adjoint(&mut self, w: &[f64], dv: &mut [f64]) {
        let (nz, ny, m) = (self.plant.inputs(), self.plant.outputs(), self.dim);
        self.y.fill(0.0);
        for j in 0..self.plant.points() {
            self.y[j * ny..j * ny + m].copy_from_slice(&w[j * m..(j + 1) * m]);
        }
        self.plant.adjoint(&self.y, &mut self.z);
        for j in 0..self.learned {
            dv[j * m..(j + 1) * m].copy_from_slice(&self.z[j * nz..j * nz + m]);
        }
    }

    /// ‖Q^½ G‖₂ for the per-coordinate weights `q`, by Lanczos.
    pub fn weighted_norm(&mut self, q: &[f64; 3]) -> f64 {
        let (n, m, dim) = (self.inputs(), self.outputs(), self.dim);
        let mut w = vec![0.0; m];
        let top = {
            let this = std::cell::RefCell::new(&mut *self);
            top_singular(
                n,
                m,
                |x, y| {
                    this.borrow_mut().forward(x, y);
                    scale(y, q, dim, 0.5);
                },
                |y, x| {
                    w.copy_from_slice(y);
                    scale(&mut w, q, dim, 0.5);
                    this.borrow_mut().adjoint(&w, x);
                },
                60,
                1e-6,
            )
        };
        top.sigma
    }
}

/// `x[j·dim + c] *= weights[c]^power`.
pub(super) fn scale(x: &mut [f64], weights: &[f64; 3], dim: usize, power: f64) {
    for (i, xi) in x.iter_mut().enumerate() {
        *xi *= weights[i % dim].powf(power);
    }
}

/// What one model-based update did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelStep {
    /// The iterative solve (none for the gradient law).
    pub solve: Option<Solved>,
    /// The step β used (gradient, inverse).
    pub beta: Option<f64>,
    /// ‖Q^½ G‖ when β = "auto" computed it.
    pub model_norm: Option<f64>,
}

/// A learning law that needs the lifted model of the trial just run.
pub trait ModelLaw: Send + Sync + std::fmt::Debug {
    /// Updates `v` (the learned samples' v, `model.inputs()` entries) in place from the trial's
    /// position errors `e` (`model.outputs()` entries), on `model`.
    fn step(&self, model: &mut TrialModel, e: &[f64], v: &mut [f64]) -> ModelStep;
}
