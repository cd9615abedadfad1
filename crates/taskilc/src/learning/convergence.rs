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

/// The limit a sampled learning update sets on Φ, beside Appendix A's 0 < Φ < 2 ζ₁ √k: where
/// the diagonal blocks of the trial-to-trial map `E = I - Φ G` of the lifted trial (the map the
/// certificate computes along a trial, [`learning::lifted`](crate::learning::lifted)) leave the
/// unit circle, estimated here at rest at postures along the path, before anything runs.
///
/// The diagonal block is the response of the velocity error a sample's update reads to the
/// input of that sample, `G_jj`; every eigenvalue μ of it must keep `|1 - Φ μ| < 1`, that is
/// `Φ < 2 Re μ / |μ|²`.
///
/// - **Digital controller** (period T_c): the held task force δv changes the task velocity by
///   `T_c J H⁻¹ Jᵀ δv` before the feedback can answer (the first Markov parameter of the
///   sampled loop), and the update reads the error one sample later: `Φ T_c λ_max(J H⁻¹ Jᵀ) <
///   2` (T_c halved and scaled by the low-pass when the speed is differenced).
/// - **Continuous controller** on the grid step h: the learned signal is interpolated linearly
///   over each interval and the feedback acts within it, so the block is that of the closed
///   loop linearised at rest (`H δq̈ + D δq̇ + K δq = Jᵀ δv`, D and K of eq. 2 as
///   [`LinearLoop`] has them) driven by a ramp from 0 to δv over h, read as `J δq̇(h)`. Where
///   the task damping's time constant is short beside h, this is far above the open-loop
///   estimate `2 / ((h/2) λ_max)` (20.8 against 3.40 on the Lissajous experiment at h = 10 ms).
///
/// Above the limit the error grows trial after trial at the sample rate's Nyquist frequency,
/// whatever Appendix A's condition says. Below it, the map can still make a deviation grow for
/// many trials before it falls (it is far from normal): the certificate's norm and predicted
/// errors say whether and how much.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LearningLimit {
    /// T: the controller period T_c (digital; α T_c / 2 when the velocity is differenced and
    /// low-passed by α) or the grid step (continuous) (s).
    pub step_s: f64,
    /// The largest eigenvalue of J H⁻¹ Jᵀ along the path (1/kg).
    pub mobility_per_kg: f64,
    /// The largest Φ the sampled update converges with (N s/m): 2 / (T λ_max) for a digital
    /// controller, the closed loop's over one interval for a continuous one.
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
    match lp.period_s {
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
            let step_s = factor * period;
            LearningLimit {
                step_s,
                mobility_per_kg,
                phi_max: 2.0 / (step_s * mobility_per_kg),
                digital: true,
            }
        }
        _ => LearningLimit {
            step_s: lp.dt,
            mobility_per_kg,
            phi_max: postures
                .iter()
                .map(|q| interval_limit(lp, q))
                .fold(f64::INFINITY, f64::min),
            digital: false,
        },
    }
}

/// The largest Φ that keeps the continuous controller's diagonal block `I - Φ G` inside the
/// unit circle at rest at q: G = J δq̇(h) per unit δv for the closed loop
/// `δq̈ = H⁻¹ (Jᵀ δv(t) - K δq - D δq̇)` driven by the ramp `δv(t) = (t / h) δv` over the grid
/// step h from rest, integrated by RK4 in [`RAMP_STEPS`] steps (the ramp's response is smooth:
/// far finer than the modes it excites need).
fn interval_limit(lp: &LinearLoop, q: &[f64]) -> f64 {
    let robot = lp.plant;
    let n = robot.dof();
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    dynamics::mass_matrix(robot, &mut ws);
    let mass = DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
    let Some(mass_inv) = mass.try_inverse() else {
        return 0.0;
    };
    let mut wn = RobotData::new(lp.model);
    kinematics::forward_kinematics(lp.model, &mut wn, q);
    let m = wn.task_dim();
    let j = DMatrix::from_fn(m, n, |r, col| wn.task_jacobian(r, col));
    let jtj = j.transpose() * &j;
    let TaskGains { k, zeta1, .. } = lp.gains;
    // D = C + ζ₁ √k JᵀJ (+ the plant's own damping and viscous friction), K = k JᵀJ, both
    // through H⁻¹
    let mut damping = &jtj * (zeta1 * k.sqrt());
    for i in 0..n {
        damping[(i, i)] +=
            lp.damping[i] + robot.joint_damping()[i] + lp.friction.map_or(0.0, |f| f.viscous[i]);
    }
    let stiff = &mass_inv * (&jtj * k);
    let damp = &mass_inv * damping;
    let drive = &mass_inv * j.transpose();
    let h = lp.dt;
    let hs = h / RAMP_STEPS as f64;
    // x = (δq, δq̇); its derivative at ramp level s (0..1) for input coordinate c
    let deriv = |x: &[f64], s: f64, c: usize, out: &mut [f64]| {
        for i in 0..n {
            out[i] = x[n + i];
            let mut a = drive[(i, c)] * s;
            for l in 0..n {
                a -= stiff[(i, l)] * x[l] + damp[(i, l)] * x[n + l];
            }
            out[n + i] = a;
        }
    };
    let mut g = DMatrix::<f64>::zeros(m, m);
    let (mut x, mut y) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    let mut ks = [
        vec![0.0; 2 * n],
        vec![0.0; 2 * n],
        vec![0.0; 2 * n],
        vec![0.0; 2 * n],
    ];
    for c in 0..m {
        x.fill(0.0);
        for step in 0..RAMP_STEPS {
            let s0 = step as f64 / RAMP_STEPS as f64;
            let (sm, s1) = (
                s0 + 0.5 / RAMP_STEPS as f64,
                (step + 1) as f64 / RAMP_STEPS as f64,
            );
            for (stage, (s, frac)) in [(s0, 0.0), (sm, 0.5), (sm, 0.5), (s1, 1.0)]
                .into_iter()
                .enumerate()
            {
                for i in 0..2 * n {
                    y[i] = x[i]
                        + if stage == 0 {
                            0.0
                        } else {
                            frac * hs * ks[stage - 1][i]
                        };
                }
                let (_, rest) = ks.split_at_mut(stage);
                deriv(&y, s, c, &mut rest[0]);
            }
            for i in 0..2 * n {
                x[i] += hs / 6.0 * (ks[0][i] + 2.0 * ks[1][i] + 2.0 * ks[2][i] + ks[3][i]);
            }
        }
        for r in 0..m {
            g[(r, c)] = (0..n).map(|l| j[(r, l)] * x[n + l]).sum();
        }
    }
    if !g.iter().all(|x| x.is_finite()) {
        return 0.0;
    }
    g.complex_eigenvalues()
        .iter()
        .map(|mu| {
            if mu.re > 0.0 {
                2.0 * mu.re / mu.norm_sqr()
            } else {
                0.0
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// RK4 steps over one grid step for the ramp's response in [`interval_limit`].
const RAMP_STEPS: usize = 256;
