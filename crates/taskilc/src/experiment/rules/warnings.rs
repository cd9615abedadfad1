//! Conditions that do not stop a run but a user should know of.

use super::reach::{immobile_coordinate, outside_range};
use crate::experiment::Experiment;
use crate::kinematics::{self, RobotData};
use crate::sim::step_size::Integration;

/// Conditions that do not stop a run but a user should know of: a learning gain outside the
/// sufficient convergence condition, a start posture whose endpoint is off x_d(0).
pub(crate) fn warnings(e: &Experiment, integration: Option<&Integration>) -> Vec<String> {
    let computed;
    let (limit, digital) = match integration {
        Some(i) => (&i.learning, i.digital),
        None => {
            computed = e.learning_limit();
            (&computed, e.digital_loop())
        }
    };
    let mut out = Vec::new();
    if let Some(name) = immobile_coordinate(e, &e.q0) {
        out.push(format!(
            "q(0) is a singular posture: the tool cannot move along {name:?} there (the task Jacobian loses rank), so the first samples cannot track that coordinate"
        ));
    }
    if let Some(l) = &e.limits
        && let Some((i, q, lo, hi)) = outside_range(e, l)
    {
        out.push(format!(
            "initial.q0_deg[{}] = {:.4} is outside joint {}'s range [{:.4}, {:.4}] deg: every trial starts beyond a limit",
            i + 1,
            q.to_degrees(),
            i + 1,
            lo.to_degrees(),
            hi.to_degrees()
        ));
    }
    let phi = e.learning.phi();
    if !e.learning.appendix_a() {
        // P-type and the model-based laws: no velocity gain for Appendix A to bound
    } else if phi == 0.0 {
        out.push(
            "learning.phi = 0: no learning; v_n stays zero and every trial repeats the first"
                .to_string(),
        );
    } else if phi < 0.0 {
        out.push(format!(
            "learning.phi = {phi} is negative: anti-learning, eq. 3 pushes v_n away from the desired motion; expect the error to grow from trial to trial"
        ));
    } else if !e.condition_holds() {
        out.push(format!(
            "learning.phi = {} is outside the sufficient convergence condition 0 < Phi < 2 zeta1 sqrt(k) = {:.4}; learning may still converge, or may not",
            e.learning.phi(),
            e.phi_bound()
        ));
    }
    let stable = match integration {
        Some(i) => Some(i.stable),
        None => e.integration().ok().map(|i| i.stable),
    };
    if let (crate::sim::step_size::Substeps::Fixed(m), Some(stable)) = (e.substeps, stable) {
        let h = e.dt / m as f64;
        if h > crate::sim::step_size::AUTO_MARGIN * stable.limit_s {
            out.push(format!(
                "simulation.substeps = {m}: the RK4 step {:.4} ms is within {:.0} % of the closed loop's stable step {:.4} ms along the path; the trial's postures may be stiffer (\"auto\" keeps {:.0} % of it)",
                h * 1e3,
                100.0 * (1.0 - h / stable.limit_s),
                stable.limit_s * 1e3,
                100.0 * crate::sim::step_size::AUTO_MARGIN
            ));
        }
    }
    if let Some(d) = digital
        && d.spectral_radius >= 1.0
    {
        let needed = if d.stable_period_s > 0.0 {
            format!(
                "with these gains and sensors the period must be below {:.4} ms at q(0) (a rate above {:.1} Hz)",
                d.stable_period_s * 1e3,
                1.0 / d.stable_period_s
            )
        } else {
            "no period keeps it stable with these gains and sensors".to_string()
        };
        out.push(format!(
            "the digital controller at {:.6} Hz: its feedback loop is unstable (spectral radius {:.3} of the sampled loop at rest on the path): {needed}, or lower control.zeta0 and control.k_npm; expect the first trial to run away",
            1.0 / d.period_s,
            d.spectral_radius,
        ));
    }
    if phi > 0.0 && phi >= limit.phi_max {
        let how = if limit.digital {
            format!(
                "2 / (T_c lambda_max(J H^-1 J^T)) = {:.4} (T_c = {:.4} ms; lambda_max = {:.4} 1/kg along the path)",
                limit.phi_max,
                limit.step_s * 1e3,
                limit.mobility_per_kg
            )
        } else {
            format!(
                "{:.4} (the closed loop's response over one {:.4} ms grid step, at rest along the path)",
                limit.phi_max,
                limit.step_s * 1e3
            )
        };
        out.push(format!(
            "learning.phi = {phi} is beyond the sampled update's limit {how}: the trial-to-trial map's diagonal leaves the unit circle, so the error grows trial after trial at the sample rate (`taskilc certify` computes it along the trial)"
        ));
    }
    let mut ws = RobotData::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, &e.q0);
    let (xd0, _) = e.motion.desired(0.0);
    let gap = (ws.task_position() - xd0).norm();
    if gap > 1e-3 {
        out.push(format!(
            "initial.q0_deg puts the endpoint {:.1} mm from the path's start x_d(0); the first trial begins with that error",
            gap * 1e3
        ));
    }
    out
}
