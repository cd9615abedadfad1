//! The imperfect world's tables: `[plant]`, `[sensing]`, `[trials]`.

use crate::schema::joints::PerJoint;
use serde::Deserialize;

/// `[plant]`: the true robot (mismatch, payload), its friction and its torque saturation.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Every link's mass and inertia multiplied by this.
    pub mass_scale: Option<f64>,
    /// Per link, mass and inertia multiplied.
    pub link_mass_scale: Option<Vec<f64>>,
    /// Per link, the inertia about the centre of mass multiplied.
    pub link_inertia_scale: Option<Vec<f64>>,
    /// Per link, the geometry scaled (next joint, centre of mass; inertia by the square).
    pub link_length_scale: Option<Vec<f64>>,
    /// A point mass at the tool (kg).
    pub payload_kg: Option<f64>,
    /// Viscous friction b (N m s/rad).
    pub viscous_nms: Option<PerJoint>,
    /// Coulomb friction F_c (N m).
    pub coulomb_nm: Option<PerJoint>,
    /// Stribeck excess F_s at rest (N m).
    pub stribeck_nm: Option<PerJoint>,
    /// Stribeck speed v_s (rad/s).
    pub stribeck_speed_radps: Option<f64>,
    /// Regularising speed ε of the Coulomb friction's smooth sign (rad/s).
    pub smoothing_speed_radps: Option<f64>,
    /// Actuator saturation: |u_i| at most this (N m).
    pub torque_limit_nm: Option<PerJoint>,
}

/// `sensing.velocity`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VelocitySpec {
    /// The true speed plus noise.
    #[default]
    Exact,
    /// Finite differences of the angle readings.
    Difference,
}

/// `[sensing]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingSpec {
    /// Angle noise, standard deviation (deg).
    #[serde(default)]
    pub q_noise_deg: f64,
    /// Speed noise, standard deviation (rad/s), for `velocity = "exact"`.
    #[serde(default)]
    pub qdot_noise_radps: f64,
    /// Encoder counts per revolution (quantisation).
    pub encoder_counts_per_rev: Option<u64>,
    /// `"exact"` or `"difference"`.
    #[serde(default)]
    pub velocity: VelocitySpec,
    /// First-order low-pass of the differenced velocity (Hz).
    pub velocity_cutoff_hz: Option<f64>,
    /// Controller samples between a reading and its use.
    #[serde(default)]
    pub delay_samples: usize,
}

/// `[trials]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialsSpec {
    /// Standard deviation of each joint's start angle error at each reset (deg).
    #[serde(default)]
    pub reset_error_deg: f64,
    /// Disturbance torque repeated in every trial, standard deviation (N m).
    pub repeating_torque_nm: Option<PerJoint>,
    /// Disturbance torque new in every trial, standard deviation (N m).
    pub random_torque_nm: Option<PerJoint>,
    /// Bandwidth of both disturbances (Hz).
    pub disturbance_bandwidth_hz: Option<f64>,
}
