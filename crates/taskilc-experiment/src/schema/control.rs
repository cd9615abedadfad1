//! `[control]`, `[simulation]`, `[contact]` and `[provenance]`.

use serde::Deserialize;

/// `[control]`: the gains of eq. 2.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// Task stiffness k (N/m).
    pub k_npm: f64,
    /// ζ_0 of eq. 21.
    pub zeta0: f64,
    /// ζ_1 of eq. 2.
    pub zeta1: f64,
    /// Joint damping c_i given instead of eq. 21 (N m s).
    pub damping_nms: Option<Vec<f64>>,
    /// Add g(q) to the torques (eq. 26).
    #[serde(default)]
    pub gravity_compensation: bool,
    /// A digital controller's rate (Hz).
    pub rate_hz: Option<f64>,
}

/// `[simulation]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// RK4 step (s); must divide the horizon into whole steps.
    pub dt_s: f64,
    /// Runaway limit on any joint speed (rad/s).
    pub max_joint_speed_radps: f64,
    /// RK4 steps per sample: `"auto"` (the default) or a count.
    #[serde(default)]
    pub substeps: SubstepsSpec,
}

/// `simulation.substeps`: `"auto"` or a number.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(untagged, expecting = "\"auto\" or a whole number of substeps")]
pub enum SubstepsSpec {
    /// `"auto"`.
    #[default]
    #[serde(skip_deserializing)]
    Default,
    /// `"auto"`, written.
    Auto(AutoWord),
    /// A count.
    Count(usize),
}

/// The word `"auto"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AutoWord {
    /// `"auto"`.
    Auto,
}

/// `[contact]`: the pen held on the plane z = `plane_height_m` (eq. 25).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Height of the paper (m).
    pub plane_height_m: f64,
    /// Desired pressing force λ_d (N).
    pub lambda_d_n: f64,
    /// Λ of eq. 27.
    pub force_gain: f64,
    /// Baumgarte natural frequency (rad/s).
    pub stabilization_omega_radps: f64,
    /// Baumgarte damping ratio.
    pub stabilization_zeta: f64,
    /// Project q, q-dot onto the constraint after every step.
    #[serde(default)]
    pub project: bool,
    /// The pen's lift between strokes (m): the contact becomes unilateral, the pen flies on
    /// travel moves; absent: the pen stays on the paper.
    #[serde(default)]
    pub lift_m: Option<f64>,
}

/// `[provenance]`: parameter paths whose values were derived or reconstructed.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProvenanceSpec {
    /// Values that follow from the paper's own numbers.
    #[serde(default)]
    pub derived: Vec<String>,
    /// Values lost from the paper and recovered.
    #[serde(default)]
    pub reconstructed: Vec<String>,
}
