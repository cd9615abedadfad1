//! The convergence certificate of an experiment: will its learning converge, monotonically or
//! only eventually, how fast, up to which gains and how much model error; computed on the
//! closed loop linearised about one of its trials (`docs/certificate.md`).
//!
//! Linearised about trial n, the trial is the lifted map δy = G δz of
//! [`learning::lifted`](crate::learning::lifted) (built by
//! [`Simulator::linearize`](crate::sim::Simulator::linearize)), and the learning law turns one
//! trial's input into the next's by `z_{n+1} = U(z_n, y_n)`, linear in both: the deviation
//! from the law's fixed point obeys `δz_{n+1} = E δz_n` with `E = U_z + U_y G`
//! (`Q (I - L G)` for a Q-filtered law). Then
//!
//! - the spectral radius ρ(E) < 1 is asymptotic convergence (from E's diagonal blocks when E is
//!   causal: exact; by Arnoldi's method with a Q-filter: an estimate);
//! - ‖E‖₂ < 1 is monotone convergence: the learned input's ℓ2 distance to its fixed point falls
//!   every trial (and, for the D-type law, whose E is also the map of the velocity error, the
//!   ℓ2 norm of Δx-dot over the trial);
//! - iterating the law on the linear model predicts the errors of the trials that follow;
//! - bisection on the certificate gives the largest gains, and the largest plant mass errors,
//!   that keep each.
//!
//! A local certificate: it holds for the nonlinear arm as far as the trials stay near the
//! motion linearised about; the predicted errors show how far that is.

mod run;

pub use run::{certifiable, certify};

use crate::ExperimentError;
use crate::analysis::ideal::IdealError;
use crate::learning::lifted::law::LawMapError;
use crate::learning::lifted::map::{Criterion, RadiusMethod};
use crate::sim::{LinearizeError, SimError};

/// The motion a certificate linearises about.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum About {
    /// The last trial of the experiment (its `trials`).
    #[default]
    Last,
    /// Trial number n (from 1; trial 1 runs with v = 0).
    Trial(usize),
    /// The desired motion: the trial run with the ideal input v_d of Section II, the learning's
    /// limit (a free endpoint only).
    Desired,
}

/// What to compute besides the map's radius and norm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CertifyOptions {
    /// The motion linearised about.
    pub about: About,
    /// Trials after the reference to predict and simulate (0: none).
    pub predict: usize,
    /// The largest gains Φ (and Λ with force learning) for asymptotic and monotone convergence.
    pub boundary: bool,
    /// The plant's largest mass scales (below and above 1) that keep the map monotone.
    pub robustness: bool,
}

impl Default for CertifyOptions {
    fn default() -> Self {
        Self {
            about: About::Last,
            predict: 10,
            boundary: true,
            robustness: true,
        }
    }
}

/// Why a certificate could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CertifyError {
    /// The experiment breaks a rule.
    #[error(transparent)]
    Invalid(#[from] ExperimentError),
    /// A trial before the reference stopped.
    #[error(transparent)]
    Trial(#[from] SimError),
    /// The trial cannot be linearised.
    #[error(transparent)]
    Linearize(#[from] LinearizeError),
    /// The learning law has no linear lifted map.
    #[error(transparent)]
    Law(#[from] LawMapError),
    /// The desired motion's ideal input could not be computed.
    #[error("certify --about desired: {0}")]
    Ideal(#[from] IdealError),
    /// Trial 0 asked for.
    #[error("certify --about trial {0}: trials count from 1")]
    NoSuchTrial(usize),
}

/// Convergence by the certificate's numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convergence {
    /// ‖E‖₂ < 1 (and so ρ < 1): monotone in ℓ2.
    Monotone,
    /// ρ < 1 ≤ ‖E‖₂: converges, but a deviation can grow for a while before it falls.
    Asymptotic,
    /// ρ < 1, and ‖E‖₂'s estimate below 1 has not settled: the top of E's spectrum is a cluster
    /// at 1 (inputs that change sample to sample, which the arm filters out and the law barely
    /// moves), and monotonicity is undecided.
    Undecided,
    /// ρ ≥ 1: grows along the eigenvector.
    Diverges,
}

/// The largest gain for each kind of convergence (`None`: none found, even far below the
/// experiment's; the search cap when it holds beyond it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// The gain of the experiment.
    pub gain: f64,
    /// The largest gain with ρ(E) < 1.
    pub asymptotic: Option<f64>,
    /// The largest gain with ‖E‖₂ < 1.
    pub monotone: Option<f64>,
}

/// The plant's mass scale range that keeps the certificate's convergence (every link's mass
/// and inertia times s, relative to the experiment's plant): ‖E‖₂ < 1 for a monotone map, else
/// ρ(E) < 1. `None`: the limit lies beyond the range searched ([`MASS_SCALE_RANGE`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robustness {
    /// The criterion kept.
    pub criterion: Criterion,
    /// The smallest scale that keeps it.
    pub low: Option<f64>,
    /// The largest.
    pub high: Option<f64>,
}

/// The mass scales the robustness search spans: 1/8 to 8.
pub const MASS_SCALE_RANGE: (f64, f64) = (0.125, 8.0);

/// One trial after the reference: its error as the linear model predicts it and as simulated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Predicted {
    /// Trial number.
    pub trial: usize,
    /// RMS of |Δx| over the controller's samples, predicted (m).
    pub predicted_rms_m: f64,
    /// The same, simulated (m; NaN where the simulation stopped).
    pub simulated_rms_m: f64,
    /// RMS of λ - λ_d, predicted and simulated (N), with contact.
    pub force_rms_n: Option<(f64, f64)>,
}

/// The certificate of an experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// The trial linearised about (for [`About::Desired`], the trial run with v_d: 1).
    pub trial: usize,
    /// What it linearises about.
    pub about: About,
    /// The law's name.
    pub law: String,
    /// Controller samples and their spacing (s).
    pub points: usize,
    /// Grid steps per controller sample.
    pub period: usize,
    /// The controller samples' times (s).
    pub times: Vec<f64>,
    /// ρ(E) and how it was found.
    pub spectral_radius: f64,
    /// How.
    pub radius_method: RadiusMethod,
    /// ‖E‖₂.
    pub norm: f64,
    /// Whether the norm's Lanczos iteration settled, and its steps.
    pub norm_converged: bool,
    /// Lanczos steps.
    pub norm_iterations: usize,
    /// The input deviation E stretches most (unit, ℓ2): v per sample, and σ with force
    /// learning (task coordinates first).
    pub growth_direction: Vec<f64>,
    /// Inputs per sample in [`growth_direction`](Self::growth_direction).
    pub inputs: usize,
    /// The verdict.
    pub convergence: Convergence,
    /// Trials for a tenfold fall of the distance to the fixed point at the asymptotic rate ρ
    /// per trial (`ln 0.1 / ln ρ`; the rate the error settles to, not the fall of the first
    /// trials), and, when monotone, at most by ‖E‖.
    pub trials_per_decade: (Option<f64>, Option<f64>),
    /// The trials after the reference until the predicted error is a tenth of the reference's,
    /// if within the trials predicted.
    pub predicted_tenfold: Option<usize>,
    /// Appendix A's sufficient bound 2 ζ₁ √k on Φ.
    pub appendix_a_bound: f64,
    /// The velocity gain Φ's boundary.
    pub phi: Option<Boundary>,
    /// The force gain Λ's boundary (eq. 27), with force learning.
    pub force_gain: Option<Boundary>,
    /// The mass scale range that keeps it monotone.
    pub robustness: Option<Robustness>,
    /// RMS of |Δx| over the controller's samples of the reference trial (m).
    pub reference_rms_m: f64,
    /// The predicted and simulated trials after the reference.
    pub predicted: Vec<Predicted>,
    /// The first predicted trial whose error differs from the simulated one by more than 10 %
    /// (of the simulated): where the nonlinear run leaves the linear model.
    pub departs_at: Option<usize>,
    /// Largest |Δx| difference between the reference replayed by the linearisation and the
    /// trial simulated (m): round-off in a world without noise.
    pub replay_error_m: f64,
}

impl Certificate {
    /// The one-line verdict: "converges monotonically in ℓ2: ‖E‖ = 0.93; spectral radius 0.41;
    /// largest monotone Φ 9.8, asymptotic 31; Appendix A's bound 12.6".
    pub fn verdict(&self) -> String {
        let head = match self.convergence {
            Convergence::Monotone => {
                format!("converges monotonically in l2: |E| = {:.4}", self.norm)
            }
            Convergence::Asymptotic => format!(
                "converges, not monotonically in l2: |E| = {:.4} (a deviation can grow that much in one trial before it falls)",
                self.norm
            ),
            Convergence::Undecided => format!(
                "converges; monotone in l2 undecided: |E| >= {:.6} after {} Lanczos steps, a cluster at 1",
                self.norm, self.norm_iterations
            ),
            Convergence::Diverges => "does not converge: the spectral radius is at least 1".into(),
        };
        let mut s = format!("{head}; spectral radius {:.4}", self.spectral_radius);
        let g = |x: Option<f64>| x.map_or("none".to_string(), |x| format!("{x:.4}"));
        if let Some(b) = &self.phi {
            s += &format!(
                "; largest monotone Phi {}, asymptotic {}",
                g(b.monotone),
                g(b.asymptotic)
            );
        }
        if let Some(b) = &self.force_gain {
            s += &format!(
                "; largest monotone force gain {}, asymptotic {}",
                g(b.monotone),
                g(b.asymptotic)
            );
        }
        s + &format!("; Appendix A's bound {:.4}", self.appendix_a_bound)
    }
}

impl crate::Experiment {
    /// The convergence certificate of this experiment's learning ([`certify`]).
    pub fn certify(&self, options: &CertifyOptions) -> Result<Certificate, CertifyError> {
        certify(self, options)
    }
}
