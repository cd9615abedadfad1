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
}

/// `[learning]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningSpec {
    /// The learning law.
    pub law: LawSpec,
    /// Φ (N s/m).
    pub phi: f64,
    /// Ψ (N/m), PI-type only.
    pub psi: Option<f64>,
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
