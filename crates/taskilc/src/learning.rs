//! Learning laws: how the feedforward v_n(t) is updated between trials from the errors of the
//! trial just run (eqs. 3 and 23). Signals live on the trial's time grid, one value per sample.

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
    /// Updates `v` in place; all three slices have one entry per grid sample.
    fn update(&self, v: &mut [Vector3<f64>], dx: &[Vector3<f64>], dx_dot: &[Vector3<f64>]);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn updates_follow_eqs_3_and_23() {
        let dx = [Vector3::new(0.01, -0.02, 0.0), Vector3::new(0.0, 0.5, 0.0)];
        let dxd = [Vector3::new(1.0, 2.0, 0.0), Vector3::new(-3.0, 0.25, 0.0)];
        let mut v = [Vector3::new(0.1, 0.2, 0.0), Vector3::new(0.0, 0.0, 0.0)];
        DType { phi: 8.0 }.update(&mut v, &dx, &dxd);
        assert_eq!(v[0], Vector3::new(0.1 - 8.0, 0.2 - 16.0, 0.0));
        assert_eq!(v[1], Vector3::new(24.0, -2.0, 0.0));
        let mut w = [Vector3::zeros(); 2];
        PiType { phi: 8.0, psi: 4.0 }.update(&mut w, &dx, &dxd);
        assert_eq!(w[0], Vector3::new(-8.0 - 0.04, -16.0 + 0.08, 0.0));
        assert_eq!(w[1], Vector3::new(24.0, -2.0 - 2.0, 0.0));
    }
}
