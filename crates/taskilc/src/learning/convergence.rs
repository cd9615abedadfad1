//! When learning converges: Appendix A's sufficient condition on the learning gain,
//! 0 < Φ < 2 ζ₁ √k ([`phi_bound`], [`condition_holds`]; its one home), and the limit a sampled
//! learning update sets on Φ ([`LearningLimit`]).

use crate::control::TaskGains;
use crate::control::linear::LinearLoop;
use crate::dynamics;
use crate::kinematics::{self, RobotData};
use crate::model::{JointVector, Robot};
use crate::world::sensing::VelocityEstimate;
use nalgebra::DMatrix;

/// The upper end of Appendix A's sufficient condition on the learning gain, 2 ζ₁ √k (N s/m),
/// for the task stiffness k (N/m) and damping factor ζ₁ of eq. 2.
pub fn phi_bound(k: f64, zeta1: f64) -> f64 {
    2.0 * zeta1 * k.sqrt()
}

/// Whether the learning gain `phi` meets Appendix A's sufficient condition 0 < Φ < 2 ζ₁ √k
/// with the gains of eq. 2.
pub fn condition_holds(phi: f64, gains: &TaskGains) -> bool {
    phi > 0.0 && phi < phi_bound(gains.k, gains.zeta1)
}

/// The limit a sampled learning update sets on Φ, beside Appendix A's 0 < Φ < 2 ζ₁ √k.
///
/// Over one controller period the held task force δv changes the task velocity by
/// `T_c J H⁻¹ Jᵀ δv` before the feedback can answer (the first Markov parameter of the sampled
/// loop). The learning update reads the velocity error that sample first sees (one sample
/// later, for a digital controller), so in the lifted trial-to-trial map the error of each
/// sample is multiplied by `I - Φ T_c J H⁻¹ Jᵀ`; asymptotic convergence needs every eigenvalue
/// inside the unit circle:
///
/// ```text
/// 0 < Φ T λ_max(J H⁻¹ Jᵀ) < 2,   T = T_c (digital),  T = dt / 2 (continuous, on the grid)
/// ```
///
/// (for the continuous controller the learned signal is interpolated linearly over each grid
/// interval and read at its end, which halves the first Markov parameter). The largest
/// mobility `λ_max(J H⁻¹ Jᵀ)` (1/kg: task acceleration per unit task force) is taken over
/// postures along the path of the true robot. Above the limit the error grows trial after trial at
/// the sample rate's Nyquist frequency, whatever Appendix A's condition says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LearningLimit {
    /// T: the controller period T_c (digital; α T_c / 2 when the velocity is differenced and
    /// low-passed by α) or half the grid step (continuous) (s).
    pub step_s: f64,
    /// The largest eigenvalue of J H⁻¹ Jᵀ along the path (1/kg).
    pub mobility_per_kg: f64,
    /// The largest Φ the sampled update converges with, 2 / (T λ_max) (N s/m).
    pub phi_max: f64,
    /// Whether the controller is digital.
    pub digital: bool,
}

/// The largest eigenvalue of J H⁻¹ Jᵀ at posture q (1/kg), H of `robot`, J of `model` (the
/// controller's: it applies the force through its Jᵀ and measures through its J).
pub fn mobility(robot: &Robot, model: &Robot, q: &[f64]) -> f64 {
    let n = robot.dof();
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    dynamics::mass_matrix(robot, &mut ws);
    let mass = DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
    let j = if robot == model {
        DMatrix::from_fn(ws.task_dim(), n, |r, col| ws.task_jacobian(r, col))
    } else {
        let mut wn = RobotData::new(model);
        kinematics::forward_kinematics(model, &mut wn, q);
        DMatrix::from_fn(wn.task_dim(), n, |r, col| wn.task_jacobian(r, col))
    };
    let Some(mass_inv) = mass.try_inverse() else {
        return f64::INFINITY;
    };
    let m = &j * mass_inv * j.transpose();
    let m = (&m + m.transpose()) * 0.5;
    nalgebra::SymmetricEigen::try_new(m, f64::EPSILON, 10_000)
        .map_or(f64::INFINITY, |e| e.eigenvalues.max())
}

/// The [`LearningLimit`] of the loop `lp` over `postures` of the true robot. A digital
/// controller that differences its angle readings sees the held force's effect on the mean
/// velocity over the period, half the end velocity, through its low-pass α: T = α T_c / 2 then.
pub fn learning_limit(lp: &LinearLoop, postures: &[JointVector]) -> LearningLimit {
    let mobility_per_kg = postures
        .iter()
        .map(|q| mobility(lp.plant, lp.model, q))
        .fold(0.0, f64::max);
    let (step_s, digital) = match lp.period_s {
        Some(period) if lp.digital => {
            let velocity = lp.sensing.map(|s| s.velocity);
            let factor = match velocity {
                Some(VelocityEstimate::Difference { cutoff_hz }) => {
                    let alpha = cutoff_hz
                        .map_or(1.0, |f| 1.0 - (-std::f64::consts::TAU * f * period).exp());
                    0.5 * alpha
                }
                _ => 1.0,
            };
            (factor * period, true)
        }
        _ => (0.5 * lp.dt, false),
    };
    LearningLimit {
        step_s,
        mobility_per_kg,
        phi_max: 2.0 / (step_s * mobility_per_kg),
        digital,
    }
}
