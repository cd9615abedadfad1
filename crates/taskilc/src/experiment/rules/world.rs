//! The rules of the imperfect world ([`Realities`](crate::world::Realities)): the plant's
//! mismatch, friction, sensors, the digital controller's rate, reset errors, disturbances and
//! torque limits.

use super::checks::{at_most, below_nyquist, non_negative, per_joint, positive};
use super::reach::MAX_ANGLE_ERROR_DEG;
use crate::error::ExperimentError;
use crate::experiment::Experiment;

/// `[plant]`, `[sensing]`, `control.rate_hz`, `[trials]` and `seed`: the imperfect world.
pub(super) fn realities(e: &Experiment) -> Result<(), ExperimentError> {
    let r = &e.realities;
    let n = e.robot.dof();
    let m = &r.mismatch;
    positive("plant.mass_scale", m.mass_scale)?;
    for (path, list) in [
        ("plant.link_mass_scale", &m.link_mass_scale),
        ("plant.link_inertia_scale", &m.link_inertia_scale),
        ("plant.link_length_scale", &m.link_length_scale),
    ] {
        if !list.is_empty() {
            per_joint(path, list, n, positive)?;
        }
    }
    non_negative("plant.payload_kg", m.payload_kg)?;
    if let Err(err) = m.apply(&e.robot) {
        return Err(ExperimentError::about(
            "plant",
            format!("the true robot is not a valid robot: {err}"),
        ));
    }
    if let Some(f) = &r.friction {
        per_joint("plant.viscous_nms", &f.viscous, n, non_negative)?;
        per_joint("plant.coulomb_nm", &f.coulomb, n, non_negative)?;
        per_joint("plant.stribeck_nm", &f.stribeck, n, non_negative)?;
        positive("plant.stribeck_speed_radps", f.stribeck_speed)?;
        positive("plant.smoothing_speed_radps", f.smoothing_speed)?;
    }
    if let Some(l) = &r.torque_limit {
        // infinity: that joint does not saturate
        per_joint("plant.torque_limit_nm", l, n, |path, v| {
            if v > 0.0 {
                Ok(())
            } else {
                Err(ExperimentError::new(
                    path,
                    v,
                    "must be positive (inf for no limit)",
                ))
            }
        })?;
    }
    let dt = e.dt;
    let rate = match r.control_rate_hz {
        Some(rate) => {
            positive("control.rate_hz", rate)?;
            if rate > (1.0 + 1e-9) / dt {
                return Err(ExperimentError::new(
                    "control.rate_hz",
                    rate,
                    format!(
                        "is faster than the simulation grid's {:.6} Hz (simulation.dt_s = {dt}): lower simulation.dt_s",
                        1.0 / dt
                    ),
                ));
            }
            if 1.0 / rate > e.horizon() {
                return Err(ExperimentError::new(
                    "control.rate_hz",
                    rate,
                    format!(
                        "gives a period of {:.6} s, longer than the trial's {} s: the controller would act once",
                        1.0 / rate,
                        e.horizon()
                    ),
                ));
            }
            if crate::math::grid::whole_steps(1.0 / rate, dt).is_none() {
                return Err(ExperimentError::new(
                    "control.rate_hz",
                    rate,
                    format!(
                        "gives a period of {:.6} ms, not a whole number of simulation.dt_s = {} ms steps: the controller's samples must fall on the grid",
                        1e3 / rate,
                        dt * 1e3
                    ),
                ));
            }
            rate
        }
        None => 1.0 / dt,
    };
    let nyquist = 0.5 * rate;
    if let Some(s) = &r.sensing {
        non_negative("sensing.q_noise_deg", s.q_noise_rad.to_degrees())?;
        at_most(
            "sensing.q_noise_deg",
            s.q_noise_rad.to_degrees(),
            MAX_ANGLE_ERROR_DEG,
        )?;
        non_negative("sensing.qdot_noise_radps", s.qdot_noise_radps)?;
        if let Some(c) = s.counts_per_rev
            && c < 2
        {
            return Err(ExperimentError::new(
                "sensing.encoder_counts_per_rev",
                c,
                "must be at least 2",
            ));
        }
        if let crate::world::sensing::VelocityEstimate::Difference { cutoff_hz } = s.velocity {
            if s.qdot_noise_radps > 0.0 {
                return Err(ExperimentError::new(
                    "sensing.qdot_noise_radps",
                    s.qdot_noise_radps,
                    "applies to velocity = \"exact\" only: a differenced velocity inherits the angle's noise (sensing.q_noise_deg)",
                ));
            }
            if let Some(f) = cutoff_hz {
                positive("sensing.velocity_cutoff_hz", f)?;
                below_nyquist("sensing.velocity_cutoff_hz", f, nyquist)?;
            }
        }
        if s.delay_samples > crate::world::sensing::MAX_DELAY {
            return Err(ExperimentError::new(
                "sensing.delay_samples",
                s.delay_samples,
                format!(
                    "more than the limit of {} samples",
                    crate::world::sensing::MAX_DELAY
                ),
            ));
        }
    }
    non_negative("trials.reset_error_deg", r.reset_error_rad.to_degrees())?;
    at_most(
        "trials.reset_error_deg",
        r.reset_error_rad.to_degrees(),
        MAX_ANGLE_ERROR_DEG,
    )?;
    if let Some(d) = &r.disturbance {
        per_joint(
            "trials.repeating_torque_nm",
            &d.repeating_nm,
            n,
            non_negative,
        )?;
        per_joint("trials.random_torque_nm", &d.random_nm, n, non_negative)?;
        positive("trials.disturbance_bandwidth_hz", d.bandwidth_hz)?;
        below_nyquist("trials.disturbance_bandwidth_hz", d.bandwidth_hz, 0.5 / dt)?;
    }
    Ok(())
}
