//! `[learning]`: the law and its gains, the Q-filter, forgetting, the learning window.

use serde::Deserialize;

/// `[learning.q_filter]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QFilterSpec {
    /// Butterworth order of one pass.
    pub order: usize,
    /// -3 dB frequency of the zero-phase (forward-backward) filter (Hz).
    pub cutoff_hz: f64,
}

/// `learning.learn_until`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
pub enum LearnUntilSpec {
    /// Up to the end of the motion T.
    #[serde(rename = "T", alias = "t")]
    Motion,
    /// The whole trial.
    #[default]
    #[serde(rename = "end")]
    End,
}

/// `learning.law`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum LawSpec {
    /// D-type, eq. 3.
    #[serde(rename = "D", alias = "d")]
    D,
    /// PI-type, eq. 23.
    #[serde(rename = "PI", alias = "pi")]
    Pi,
    /// P-type: v_n = v_{n-1} - Φ_p Δx_{n-1}.
    #[serde(rename = "P", alias = "p")]
    P,
    /// PD-type: v_n = v_{n-1} - Φ_p Δx_{n-1} - Φ Δẋ_{n-1}.
    #[serde(rename = "PD", alias = "pd")]
    Pd,
    /// Norm-optimal ILC on the trial's lifted model.
    #[serde(rename = "norm-optimal")]
    NormOptimal,
    /// Gradient ILC with the adjoint pass.
    #[serde(rename = "gradient")]
    Gradient,
    /// Inverse-model ILC by LSQR.
    #[serde(rename = "inverse")]
    Inverse,
}

/// A weight per task coordinate, or one for all.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum WeightsSpec {
    /// The same for every coordinate.
    One(f64),
    /// One per task coordinate.
    Each(Vec<f64>),
}

/// A step: a number, or `"auto"`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum StepSpec {
    /// This step.
    Value(f64),
    /// A word (`"auto"`).
    Word(String),
}

/// `[learning]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningSpec {
    /// The learning law.
    pub law: LawSpec,
    /// Φ (N s/m): D, PI, PD.
    pub phi: Option<f64>,
    /// Ψ (N/m), PI-type only.
    pub psi: Option<f64>,
    /// Φ_p (N/m): P, PD.
    pub phi_p: Option<f64>,
    /// Weights of the position error (norm-optimal, gradient).
    pub q: Option<WeightsSpec>,
    /// Weights of the change of v (norm-optimal).
    pub r: Option<WeightsSpec>,
    /// Weights of v (norm-optimal).
    pub s: Option<WeightsSpec>,
    /// The step β (gradient: a number or "auto"; inverse: in (0, 1]).
    pub beta: Option<StepSpec>,
    /// Tikhonov's α (inverse, m²/N²).
    pub regularization: Option<f64>,
    /// Most LSQR iterations (inverse).
    pub iterations: Option<usize>,
    /// Number of trials.
    pub trials: usize,
    /// The zero-phase Q-filter applied to the learned signals.
    pub q_filter: Option<QFilterSpec>,
    /// Forgetting factor γ: v_n = (1 - γ) v_{n-1} - Φ Δẋ_{n-1}.
    #[serde(default)]
    pub forgetting: f64,
    /// `"T"` or `"end"` (the default).
    #[serde(default)]
    pub learn_until: LearnUntilSpec,
}
