//! The learning laws of the signals alone (D, PI, P, PD: eqs. 3 and 23 and their kin) and of the
//! pressing force (eq. 27); the [`LearningLaw`] trait every law implements, the model-based
//! ones of [`model_based`](super::model_based) too.

use crate::learning::model_based::model::ModelLaw;
use nalgebra::Vector3;

/// A trial-to-trial update of the learned task-space feedforward v (N).
///
/// After trial n-1 has been run with `v` (= v_{n-1}), [`update`](LearningLaw::update) turns `v`
/// into v_n in place, reading the sampled errors Δx = x - x_d (m) and Δx-dot (m/s) of that trial.
pub trait LearningLaw: Send + Sync + std::fmt::Debug {
    /// Short name for reports ("D", "PI").
    fn name(&self) -> &'static str;
    /// The velocity-error gain Φ whose range the convergence condition restricts.
    fn phi(&self) -> f64;
    /// The law's gains by their experiment-file names (`("phi", Φ)`, `("psi", Ψ)`), each of which
    /// must be finite; checked by [`Experiment::validate`](crate::Experiment::validate).
    fn gains(&self) -> Vec<(&'static str, f64)> {
        vec![("phi", self.phi())]
    }
    /// Updates `v` in place. The three slices have one entry per sample the update works on,
    /// in order: the grid's, or a digital controller's samples (whose errors [`Updater`](super::Updater) reads
    /// one sample later), and a window of them with `learn_until`.
    fn update(&self, v: &mut [Vector3<f64>], dx: &[Vector3<f64>], dx_dot: &[Vector3<f64>]);
    /// Whether Appendix A's sufficient condition 0 < Φ < 2 ζ₁ √k speaks of this law: the laws
    /// with a velocity-error gain Φ (D, PI, PD).
    fn appendix_a(&self) -> bool {
        true
    }
    /// The model-based update, for a law that needs the lifted model of the trial just run
    /// ([`model_based`](super::model_based)): [`Updater::update_with_model`](super::Updater::update_with_model) calls it instead of
    /// [`update`](Self::update).
    fn model_based(&self) -> Option<&dyn ModelLaw> {
        None
    }
    /// The first parameter out of its range, as `(field of [learning], value, what it must
    /// be)`; checked by [`Experiment::validate`](crate::Experiment::validate) after every gain
    /// is found finite.
    fn out_of_range(&self) -> Option<(&'static str, f64, &'static str)> {
        None
    }
}

/// P-type learning: `v_n = v_{n-1} - Φ_p Δx_{n-1}`, from the position error alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PType {
    /// Position-error gain Φ_p (N/m).
    pub phi_p: f64,
}

impl LearningLaw for PType {
    fn name(&self) -> &'static str {
        "P"
    }
    fn phi(&self) -> f64 {
        0.0
    }
    fn appendix_a(&self) -> bool {
        false
    }
    fn gains(&self) -> Vec<(&'static str, f64)> {
        vec![("phi_p", self.phi_p)]
    }
    fn update(&self, v: &mut [Vector3<f64>], dx: &[Vector3<f64>], _dx_dot: &[Vector3<f64>]) {
        for (v, e) in v.iter_mut().zip(dx) {
            *v -= self.phi_p * e;
        }
    }
}

/// PD-type learning: `v_n = v_{n-1} - Φ_p Δx_{n-1} - Φ Δx-dot_{n-1}`. In the position error it is
/// PD; the paper calls the same update PI-type in the velocity error (eq. 23, Ψ = Φ_p).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdType {
    /// Position-error gain Φ_p (N/m).
    pub phi_p: f64,
    /// Velocity-error gain Φ (N s/m).
    pub phi: f64,
}

impl LearningLaw for PdType {
    fn name(&self) -> &'static str {
        "PD"
    }
    fn phi(&self) -> f64 {
        self.phi
    }
    fn gains(&self) -> Vec<(&'static str, f64)> {
        vec![("phi_p", self.phi_p), ("phi", self.phi)]
    }
    fn update(&self, v: &mut [Vector3<f64>], dx: &[Vector3<f64>], dx_dot: &[Vector3<f64>]) {
        for ((v, e), ed) in v.iter_mut().zip(dx).zip(dx_dot) {
            *v -= self.phi_p * e + self.phi * ed;
        }
    }
}

/// D-type learning (eq. 3): `v_n = v_{n-1} - Φ Δx-dot_{n-1}`.
///
/// Convergence is guaranteed (a sufficient condition, Section II) for `0 < Φ < 2 ζ_1 √k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DType {
    /// Learning gain Φ (N s/m).
    pub phi: f64,
}

impl LearningLaw for DType {
    fn name(&self) -> &'static str {
        "D"
    }
    fn phi(&self) -> f64 {
        self.phi
    }
    fn update(&self, v: &mut [Vector3<f64>], _dx: &[Vector3<f64>], dx_dot: &[Vector3<f64>]) {
        for (v, e) in v.iter_mut().zip(dx_dot) {
            *v -= self.phi * e;
        }
    }
}

/// PI-type learning (eq. 23): `v_n = v_{n-1} - (Φ Δx-dot_{n-1} + Ψ Δx_{n-1})`. "PI" in the
/// velocity error Δx-dot (Δx is its integral); in position terms it is PD-type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiType {
    /// Velocity-error gain Φ (N s/m).
    pub phi: f64,
    /// Position-error gain Ψ (N/m).
    pub psi: f64,
}

impl LearningLaw for PiType {
    fn name(&self) -> &'static str {
        "PI"
    }
    fn gains(&self) -> Vec<(&'static str, f64)> {
        vec![("phi", self.phi), ("psi", self.psi)]
    }
    fn phi(&self) -> f64 {
        self.phi
    }
    fn update(&self, v: &mut [Vector3<f64>], dx: &[Vector3<f64>], dx_dot: &[Vector3<f64>]) {
        for ((v, e), ed) in v.iter_mut().zip(dx).zip(dx_dot) {
            *v -= self.phi * ed + self.psi * e;
        }
    }
}

/// Learning of the pressing force (eq. 27): `σ_n = σ_{n-1} + Λ (λ_{n-1} - λ_d)`.
///
/// σ_n is subtracted from the commanded force in eq. 26: a trial that pressed too hard presses
/// less the next time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceLearning {
    /// Desired contact force λ_d (N).
    pub lambda_d: f64,
    /// Learning gain Λ (dimensionless).
    pub gain: f64,
}

impl ForceLearning {
    /// Updates σ in place from the contact force λ of the trial just run.
    pub fn update(&self, sigma: &mut [f64], lambda: &[f64]) {
        for (s, l) in sigma.iter_mut().zip(lambda) {
            *s += self.gain * (l - self.lambda_d);
        }
    }
}
