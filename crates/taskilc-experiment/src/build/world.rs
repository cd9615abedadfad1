//! The imperfect world's tables (`[plant]`, `[sensing]`, `[trials]`, `control.rate_hz`) and the
//! learning options as the core's types.

use crate::schema::*;
use taskilc::JointVector;

/// `[plant]`, `[sensing]`, `control.rate_hz`, `[trials]` and `seed` as the core's imperfect
/// world, for `n` joints (lists keep their length for the core to check).
pub(super) fn realities(spec: &ExperimentSpec, n: usize) -> taskilc::Realities {
    use taskilc::world::plant::{DEFAULT_SMOOTHING_SPEED, Disturbance, Friction, Mismatch};
    use taskilc::world::sensing::{Sensing, VelocityEstimate};
    let joints = |p: &Option<PerJoint>| {
        JointVector::from_slice(&p.as_ref().map_or(vec![0.0; n], |p| p.values(n)))
    };
    let plant = spec.plant.clone().unwrap_or_default();
    // any friction field given builds the friction, so that each is checked
    let friction = (plant.viscous_nms.is_some()
        || plant.coulomb_nm.is_some()
        || plant.stribeck_nm.is_some()
        || plant.stribeck_speed_radps.is_some()
        || plant.smoothing_speed_radps.is_some())
    .then(|| Friction {
        viscous: joints(&plant.viscous_nms),
        coulomb: joints(&plant.coulomb_nm),
        stribeck: joints(&plant.stribeck_nm),
        stribeck_speed: plant.stribeck_speed_radps.unwrap_or(DEFAULT_STRIBECK_SPEED),
        smoothing_speed: plant
            .smoothing_speed_radps
            .unwrap_or(DEFAULT_SMOOTHING_SPEED),
    });
    let trials = spec.trials.clone().unwrap_or_default();
    let disturbance = (trials.repeating_torque_nm.is_some()
        || trials.random_torque_nm.is_some()
        || trials.disturbance_bandwidth_hz.is_some())
    .then(|| Disturbance {
        repeating_nm: joints(&trials.repeating_torque_nm),
        random_nm: joints(&trials.random_torque_nm),
        bandwidth_hz: trials
            .disturbance_bandwidth_hz
            .unwrap_or(DEFAULT_DISTURBANCE_BANDWIDTH_HZ),
    });
    taskilc::Realities {
        mismatch: Mismatch {
            mass_scale: plant.mass_scale.unwrap_or(1.0),
            link_mass_scale: plant.link_mass_scale.clone().unwrap_or_default(),
            link_inertia_scale: plant.link_inertia_scale.clone().unwrap_or_default(),
            link_length_scale: plant.link_length_scale.clone().unwrap_or_default(),
            payload_kg: plant.payload_kg.unwrap_or(0.0),
        },
        friction,
        sensing: spec.sensing.as_ref().map(|s| Sensing {
            q_noise_rad: s.q_noise_deg.to_radians(),
            qdot_noise_radps: s.qdot_noise_radps,
            counts_per_rev: s.encoder_counts_per_rev,
            velocity: match s.velocity {
                VelocitySpec::Exact => VelocityEstimate::Exact,
                VelocitySpec::Difference => VelocityEstimate::Difference {
                    cutoff_hz: s.velocity_cutoff_hz,
                },
            },
            delay_samples: s.delay_samples,
        }),
        control_rate_hz: spec.control.rate_hz,
        reset_error_rad: trials.reset_error_deg.to_radians(),
        disturbance,
        torque_limit: plant
            .torque_limit_nm
            .as_ref()
            .map(|l| JointVector::from_slice(&l.values(n))),
        seed: spec.seed,
    }
}

/// The learning update's variants of `[learning]`.
pub(super) fn learning_options(l: &LearningSpec) -> taskilc::learning::LearningOptions {
    use taskilc::learning::{LearnUntil, LearningOptions, QFilter};
    LearningOptions {
        q_filter: l.q_filter.map(|q| QFilter {
            order: q.order,
            cutoff_hz: q.cutoff_hz,
        }),
        forgetting: l.forgetting,
        learn_until: match l.learn_until {
            LearnUntilSpec::Motion => LearnUntil::Motion,
            LearnUntilSpec::End => LearnUntil::End,
        },
    }
}

/// The Stribeck speed when `[plant]` gives a Stribeck torque without one (rad/s).
pub const DEFAULT_STRIBECK_SPEED: f64 = 0.1;

/// The disturbances' bandwidth when `[trials]` gives none (Hz).
pub const DEFAULT_DISTURBANCE_BANDWIDTH_HZ: f64 = 5.0;
