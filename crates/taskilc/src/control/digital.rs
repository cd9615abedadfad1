//! The digital feedback loop's stability: eq. 2 evaluated every T_c from the sensors' readings
//! and held, linearised at rest ([`LinearLoop`]).

use crate::control::TaskGains;
use crate::control::linear::LinearLoop;
use crate::dynamics;
use crate::kinematics::{self, RobotData};
use crate::model::JointVector;
use crate::world::sensing::{MAX_DELAY, VelocityEstimate};
use nalgebra::{Complex, DMatrix};

/// The digital feedback loop's stability: eq. 2 evaluated every T_c from the sensors' readings
/// and held, linearised at rest.
///
/// Between samples the true robot moves freely, `H δq̈ = u - F δq̇` (F the viscous friction: the
/// Coulomb part's steep slope at rest does not hold once the arm moves), so over one period `(δq,
/// δq̇)` maps by the state transition `A_d = exp(A T_c)` and the held torque enters by `Γ = ∫₀^T_c
/// exp(A s) ds B` (both from one exponential of `[[A, B], [0, 0]] T_c`). The controller reads the
/// angles (and the velocity: exact, or the low-passed difference of the readings), waits `delay`
/// samples, and applies `u = -K δq̃ - D δq̃̇` with `K = k Jᵀ J`, `D = C + ζ₁ √k Jᵀ J` of the
/// nominal model. The loop is stable when the spectral radius of the map of the augmented state
/// (the robot's, the last reading and the filter's, the delay line) is below 1, the self-motion's
/// eigenvalues 1 aside. A continuous loop that is stable can lose stability when sampled: the light
/// last link under its joint damping, whose continuous mode `-c_i / H_ii` is the stiffest, needs
/// roughly `T_c < 2 H_ii / c_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DigitalLoop {
    /// The controller period T_c (s).
    pub period_s: f64,
    /// The largest spectral radius of the sampled loop over the examined postures.
    pub spectral_radius: f64,
    /// The longest period at which the loop at q(0) is stable (s), found by bisection.
    pub stable_period_s: f64,
}

/// The spectral radius of the sampled loop at posture q with period `period` (s).
fn sampled_radius(lp: &LinearLoop, q: &[f64], period: f64) -> f64 {
    let robot = lp.plant;
    let n = robot.dof();
    let sensing = lp.sensing.copied().unwrap_or_default();
    let delay = sensing.delay_samples.min(MAX_DELAY);
    // the true robot's H, the nominal J and damping
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    dynamics::mass_matrix(robot, &mut ws);
    let mass = DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
    let Some(mass_inv) = mass.try_inverse() else {
        return f64::INFINITY;
    };
    let mut wn = RobotData::new(lp.model);
    kinematics::forward_kinematics(lp.model, &mut wn, q);
    let j = DMatrix::from_fn(wn.task_dim(), n, |r, col| wn.task_jacobian(r, col));
    let jtj = j.transpose() * &j;
    let TaskGains { k, zeta1, .. } = lp.gains;
    let c = lp.damping;
    let d_gain =
        DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(c)) + &jtj * (zeta1 * k.sqrt());
    let k_gain = &jtj * k;
    // the viscous part only: the Coulomb slope at rest, (F_c + F_s) / ε, holds for |q̇| < ε
    // alone, and counting it would call a moving arm's loop stable when it is not
    let mut friction = DMatrix::zeros(n, n);
    for i in 0..n {
        friction[(i, i)] = robot.joint_damping()[i] + lp.friction.map_or(0.0, |f| f.viscous[i]);
    }
    // [[A, B], [0, 0]] T_c, A = [[0, I], [0, -H^-1 F]], B = [0; H^-1]
    let mut big = DMatrix::zeros(3 * n, 3 * n);
    for i in 0..n {
        big[(i, n + i)] = 1.0;
    }
    big.view_mut((n, n), (n, n))
        .copy_from(&(-&mass_inv * friction));
    big.view_mut((n, 2 * n), (n, n)).copy_from(&mass_inv);
    let e = (big * period).exp();
    let transition = e.view((0, 0), (2 * n, 2 * n)).into_owned();
    let gamma = e.view((0, 2 * n), (2 * n, n)).into_owned();
    // augmented state: x (2n), the last angle reading (n), the velocity filter (n), the delay
    // line of readings (delay × 2n, newest first)
    let difference = matches!(sensing.velocity, VelocityEstimate::Difference { .. });
    let alpha = match sensing.velocity {
        VelocityEstimate::Difference { cutoff_hz: Some(f) } => {
            1.0 - (-std::f64::consts::TAU * f * period).exp()
        }
        _ => 1.0,
    };
    let size = 4 * n + 2 * n * delay;
    let step = |z: &nalgebra::DVector<f64>| -> nalgebra::DVector<f64> {
        let x = z.rows(0, 2 * n);
        let q = x.rows(0, n).into_owned();
        let w = if difference {
            let raw = (&q - z.rows(2 * n, n)) / period;
            z.rows(3 * n, n) + (raw - z.rows(3 * n, n)) * alpha
        } else {
            x.rows(n, n).into_owned()
        };
        // the reading used: this one, or the oldest in the line
        let (q_used, w_used) = if delay == 0 {
            (q.clone(), w.clone())
        } else {
            let base = 4 * n + 2 * n * (delay - 1);
            (
                z.rows(base, n).into_owned(),
                z.rows(base + n, n).into_owned(),
            )
        };
        let u = -(&k_gain * q_used) - &d_gain * w_used;
        let mut next = nalgebra::DVector::zeros(size);
        next.rows_mut(0, 2 * n)
            .copy_from(&(&transition * x + &gamma * u));
        next.rows_mut(2 * n, n).copy_from(&q);
        next.rows_mut(3 * n, n).copy_from(&w);
        if delay > 0 {
            next.rows_mut(4 * n, n).copy_from(&q);
            next.rows_mut(5 * n, n).copy_from(&w);
            for s in 1..delay {
                let from = 4 * n + 2 * n * (s - 1);
                let to = 4 * n + 2 * n * s;
                let moved = z.rows(from, 2 * n).into_owned();
                next.rows_mut(to, 2 * n).copy_from(&moved);
            }
        }
        next
    };
    let mut m = DMatrix::zeros(size, size);
    for col in 0..size {
        let mut e = nalgebra::DVector::zeros(size);
        e[col] = 1.0;
        m.set_column(col, &step(&e));
    }
    if !m.iter().all(|x| x.is_finite()) {
        return f64::INFINITY;
    }
    match nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 10_000) {
        // the redundant joints' positions have no stiffness: their eigenvalues are 1 (zero in
        // continuous time), to round-off, and say nothing of stability
        Some(schur) => schur
            .complex_eigenvalues()
            .iter()
            .filter(|l| (*l - Complex::new(1.0, 0.0)).norm() > 1e-7)
            .map(|l| l.norm())
            .fold(0.0, f64::max),
        None => f64::INFINITY,
    }
}

/// The [`DigitalLoop`] of a digital controller (`None` for a continuous one): the spectral
/// radius at every eighth of `postures` (the first is q(0)), and the longest stable period at
/// `q0` (0 when none is). The free-arm model does not include a contact constraint: with one
/// it would warn of instabilities the constrained arm does not have, so callers leave it out.
pub fn digital_loop(lp: &LinearLoop, q0: &[f64], postures: &[JointVector]) -> Option<DigitalLoop> {
    if !lp.digital {
        return None;
    }
    let period = lp.period_s?;
    let spectral_radius = postures
        .iter()
        .step_by(8)
        .map(|q| sampled_radius(lp, q, period))
        .fold(0.0, f64::max);
    // the longest stable period at q(0): grow from the stable side, then bisect
    let stable = |p: f64| sampled_radius(lp, q0, p) < 1.0;
    let mut lo = period;
    while !stable(lo) && lo > 1e-7 {
        lo *= 0.5;
    }
    if !stable(lo) {
        return Some(DigitalLoop {
            period_s: period,
            spectral_radius,
            stable_period_s: 0.0,
        });
    }
    let mut hi = lo * 2.0;
    while stable(hi) && hi < 10.0 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(DigitalLoop {
        period_s: period,
        spectral_radius,
        stable_period_s: lo,
    })
}
