//! Model-based learning laws: norm-optimal, gradient and inverse-model ILC in task space, on the
//! lifted model of the trial just run.
//!
//! With v as the input and the endpoint's position error Δx = x - x_d as the output, the
//! redundant arm under eq. 2 is a square system in task space: the lifted model of a trial,
//! δΔx = G δv over the controller's samples ([`TrialModel`], from the
//! [`LiftedPlant`](crate::learning::lifted::LiftedPlant) of the trial linearised), is m·P × m·P
//! for m task coordinates and P samples, causal, and never formed: G is applied by a forward
//! pass and Gᵀ by a backward (adjoint) pass, O(P) each. The laws, with e = Δx_{n-1} of the
//! trial just run and the learner's sign (v enters eq. 2 as `+ Jᵀ v`: a positive v pushes the
//! endpoint in +x, so Δx falls with `-Gᵀ Δx`):
//!
//! ```text
//! norm-optimal  v_n = v_{n-1} + d,  d = argmin ‖e + G d‖²_Q + ‖d‖²_R + ‖v_{n-1} + d‖²_S
//!                 = -(GᵀQG + R + S)⁻¹ (GᵀQ e + S v_{n-1})            (Amann, Owens, Rogers 1996)
//! gradient      v_n = v_{n-1} - β GᵀQ e                               (steepest descent of ‖e‖²_Q)
//! inverse       v_n = v_{n-1} - β (GᵀG + α I)⁻¹ Gᵀ e                   (Tikhonov-regularised G⁺)
//! ```
//!
//! Q, R, S are diagonal, one weight per task coordinate, the same at every sample (the costs
//! are sums over the samples; only their ratios matter). The norm-optimal step is solved
//! exactly by one backward Riccati sweep and one forward pass on the model in its standard form
//! ([`riccati`]): O(P·nx³) once, never the O(P³) of a dense solve, and unlike conjugate
//! gradients on the normal equations (whose condition number 1 + q‖G‖²/r is about 10⁴ at the
//! default weights, some 100 iterations of a forward and an adjoint pass each) its cost does not
//! grow as R shrinks. It works on the lifted plant exactly as linearised (a continuous
//! controller's interpolated input, the digital controller's hold and delay, the pen's
//! constraint): the interpolated input's share F_j is folded into the standard form's B̃ and D̃
//! ([`TrialModel`]). The inverse step is LSQR on G with damping √α, which is better conditioned
//! than CG on GᵀG, and stopped after a few iterations is itself a regularisation. β = "auto" of
//! the gradient law is [`GRADIENT_MARGIN`] times the largest step that makes the linear model's
//! error fall monotonically in the Q-norm, 2 / ‖Q^½ G‖², with ‖Q^½ G‖ by Lanczos on the first
//! trial and by power iterations from the last trial's top direction after it.

pub mod model;
pub mod riccati;

pub use model::{ModelLaw, ModelStep, TrialModel};

use crate::learning::laws::LearningLaw;
use crate::math::solve::lsqr;
use model::scale;
use nalgebra::Vector3;

/// The fraction of the monotone limit 2 / ‖Q^½ G‖² the gradient law's β = "auto" takes: 1/2, the
/// step that removes the error along G's top singular direction in one trial and shrinks every
/// other direction's.
pub const GRADIENT_MARGIN: f64 = 0.5;

/// Norm-optimal ILC (Amann, Owens and Rogers 1996) in task space: the v that minimises the
/// predicted `‖e_n‖²_Q + ‖v_n - v_{n-1}‖²_R + ‖v_n‖²_S` on the model of the trial just run
/// (see the [module documentation](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormOptimal {
    /// Weights of the position error, per task coordinate (1/m²).
    pub q: [f64; 3],
    /// Weights of the change of v, per task coordinate (1/N²).
    pub r: [f64; 3],
    /// Weights of v itself, per task coordinate (1/N²): zeros for none.
    pub s: [f64; 3],
}

impl ModelLaw for NormOptimal {
    fn step(&self, model: &mut TrialModel, e: &[f64], v: &mut [f64]) -> ModelStep {
        let mut d = vec![0.0; model.inputs()];
        model.norm_optimal_change((&self.q, &self.r, &self.s), e, v, &mut d);
        for (vi, di) in v.iter_mut().zip(&d) {
            *vi += di;
        }
        ModelStep {
            solve: None,
            beta: None,
            model_norm: None,
        }
    }
}

/// Gradient ILC in task space: `v_n = v_{n-1} - β Gᵀ Q e` (see the [module documentation](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gradient {
    /// The step β (N² for Q in 1/m²: Gᵀ Q e is in 1/N), or `None` for "auto":
    /// [`GRADIENT_MARGIN`] × 2 / ‖Q^½ G‖² of each trial's model.
    pub beta: Option<f64>,
    /// Weights of the position error, per task coordinate.
    pub q: [f64; 3],
}

impl ModelLaw for Gradient {
    fn step(&self, model: &mut TrialModel, e: &[f64], v: &mut [f64]) -> ModelStep {
        let dim = model.dim();
        let (beta, model_norm) = match self.beta {
            Some(b) => (b, None),
            None => {
                let norm = model.weighted_norm(&self.q);
                let beta = if norm > 0.0 {
                    GRADIENT_MARGIN * 2.0 / (norm * norm)
                } else {
                    0.0
                };
                (beta, Some(norm))
            }
        };
        let mut qe = e.to_vec();
        scale(&mut qe, &self.q, dim, 1.0);
        let mut g = vec![0.0; model.inputs()];
        model.adjoint(&qe, &mut g);
        for (vi, gi) in v.iter_mut().zip(&g) {
            *vi -= beta * gi;
        }
        ModelStep {
            solve: None,
            beta: Some(beta),
            model_norm,
        }
    }
}

/// Inverse-model ILC in task space: `v_n = v_{n-1} - β (GᵀG + α I)⁻¹ Gᵀ e` by LSQR (see the
/// [module documentation](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inverse {
    /// The step β in (0, 1].
    pub beta: f64,
    /// Tikhonov's α (m²/N²): 0 for the plain pseudo-inverse.
    pub regularization: f64,
    /// Most LSQR iterations per update.
    pub iterations: usize,
}

impl ModelLaw for Inverse {
    fn step(&self, model: &mut TrialModel, e: &[f64], v: &mut [f64]) -> ModelStep {
        let n = model.inputs();
        let minus_e: Vec<f64> = e.iter().map(|x| -x).collect();
        let (d, solve) = lsqr(
            n,
            |x, y| model.forward(x, y),
            |y, x| model.adjoint(y, x),
            &minus_e,
            self.regularization.sqrt(),
            1e-10,
            self.iterations,
        );
        for (vi, di) in v.iter_mut().zip(&d) {
            *vi += self.beta * di;
        }
        ModelStep {
            solve: Some(solve),
            beta: Some(self.beta),
            model_norm: None,
        }
    }
}

/// [`LearningLaw`] for a model-based law: its name and parameters for the reports; no velocity
/// gain Φ, so Appendix A's condition does not apply; the update is [`ModelLaw::step`].
macro_rules! model_law {
    ($t:ty, $name:expr, |$s:ident| $gains:expr) => {
        impl LearningLaw for $t {
            fn name(&self) -> &'static str {
                $name
            }
            fn phi(&self) -> f64 {
                0.0
            }
            fn appendix_a(&self) -> bool {
                false
            }
            fn gains(&self) -> Vec<(&'static str, f64)> {
                let $s = self;
                $gains
            }
            fn update(&self, _: &mut [Vector3<f64>], _: &[Vector3<f64>], _: &[Vector3<f64>]) {}
            fn model_based(&self) -> Option<&dyn ModelLaw> {
                Some(self)
            }
            fn out_of_range(&self) -> Option<(&'static str, f64, &'static str)> {
                out_of_range_of(self)
            }
        }
    };
}

/// The parameter ranges of each model-based law.
trait Ranges {
    fn ranges(&self) -> Vec<(&'static str, f64, bool, &'static str)>;
}

fn out_of_range_of(law: &impl Ranges) -> Option<(&'static str, f64, &'static str)> {
    law.ranges()
        .into_iter()
        .find(|(_, _, ok, _)| !ok)
        .map(|(f, v, _, why)| (f, v, why))
}

/// `(field, value, in range, what it must be)` for each weight of `w`.
fn weight_ranges(
    field: &'static str,
    w: &[f64; 3],
    ok: fn(f64) -> bool,
    why: &'static str,
) -> Vec<(&'static str, f64, bool, &'static str)> {
    w.iter().map(|&x| (field, x, ok(x), why)).collect()
}

impl Ranges for NormOptimal {
    fn ranges(&self) -> Vec<(&'static str, f64, bool, &'static str)> {
        let mut r = weight_ranges("q", &self.q, |x| x >= 0.0, "must be at least 0");
        let top = self.q.iter().copied().fold(0.0, f64::max);
        r.push(("q", top, top > 0.0, "must have a weight above 0"));
        let rmax = self.r.iter().copied().fold(0.0, f64::max);
        r.extend(weight_ranges(
            "r",
            &self.r,
            |x| x >= 0.0,
            "must be at least 0",
        ));
        r.push((
            "r",
            rmax,
            rmax > 0.0,
            "must be above 0 (the change of v must cost something)",
        ));
        r.extend(weight_ranges(
            "s",
            &self.s,
            |x| x >= 0.0,
            "must be at least 0",
        ));
        r
    }
}

impl Ranges for Gradient {
    fn ranges(&self) -> Vec<(&'static str, f64, bool, &'static str)> {
        let mut r = weight_ranges("q", &self.q, |x| x >= 0.0, "must be at least 0");
        let top = self.q.iter().copied().fold(0.0, f64::max);
        r.push(("q", top, top > 0.0, "must have a weight above 0"));
        if let Some(b) = self.beta {
            r.push(("beta", b, b > 0.0, "must be above 0, or \"auto\""));
        }
        r
    }
}

impl Ranges for Inverse {
    fn ranges(&self) -> Vec<(&'static str, f64, bool, &'static str)> {
        vec![
            (
                "beta",
                self.beta,
                self.beta > 0.0 && self.beta <= 1.0,
                "must be in (0, 1]",
            ),
            (
                "regularization",
                self.regularization,
                self.regularization >= 0.0,
                "must be at least 0",
            ),
            (
                "iterations",
                self.iterations as f64,
                (1..=1000).contains(&self.iterations),
                "must be 1 to 1000",
            ),
        ]
    }
}

fn weights(name: &'static [&'static str; 3], w: &[f64; 3]) -> Vec<(&'static str, f64)> {
    name.iter().copied().zip(w.iter().copied()).collect()
}

model_law!(NormOptimal, "norm-optimal", |s| {
    let mut g = weights(&["q[1]", "q[2]", "q[3]"], &s.q);
    g.extend(weights(&["r[1]", "r[2]", "r[3]"], &s.r));
    g.extend(weights(&["s[1]", "s[2]", "s[3]"], &s.s));
    g
});
model_law!(Gradient, "gradient", |s| {
    let mut g = weights(&["q[1]", "q[2]", "q[3]"], &s.q);
    if let Some(b) = s.beta {
        g.push(("beta", b));
    }
    g
});
model_law!(Inverse, "inverse", |s| vec![
    ("beta", s.beta),
    ("regularization", s.regularization),
    ("iterations", s.iterations as f64),
]);

#[cfg(test)]
mod tests;
