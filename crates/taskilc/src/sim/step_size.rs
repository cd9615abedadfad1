//! Step-size safety: the closed loop's modes at a posture and the longest RK4 step that keeps
//! them stable.
//!
//! At rest on the path (Δx = 0, q-dot = 0, v_n frozen) the closed loop of eqs. 1-2 linearises to
//!
//! ```text
//! H(q) δq̈ + D δq̇ + K δq = 0,   D = C + ζ_1 √k Jᵀ J,   K = k Jᵀ J
//! ```
//!
//! (gravity, compensated or not, and the velocity products contribute nothing at rest to first
//! order in a horizontal plane, and little elsewhere). Its modes are the eigenvalues λ of
//! `[[0, I], [-H⁻¹K, -H⁻¹D]]`; classical RK4 with step h keeps a mode stable while
//! `|R(λ h)| <= 1`, `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24` (on the negative real axis up to
//! `|λ h| = 2.785`). A light last link under its joint damping c_i is the stiffest mode: its
//! eigenvalue is about `-c_i / H_ii`, which is why 2 ms is too long a step for the paper's arm.

use crate::control::Damping;
use crate::control::{TaskGains, damping_from_inertia};
use crate::dynamics;
use crate::experiment::Experiment;
use crate::kinematics::{self, Workspace};
use nalgebra::{Complex, DMatrix};

/// The stable step of an experiment's closed loop at one posture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StableStep {
    /// The longest RK4 step that keeps every mode stable (s).
    pub limit_s: f64,
    /// The stiffest mode's eigenvalue magnitude |λ| (1/s).
    pub stiffest_per_s: f64,
}

/// Whether classical RK4 amplifies the mode at z = λ h: |R(z)| > 1 + 1e-12, compared as
/// squares (no square root, no `hypot`: the scan below evaluates it some hundred times per mode).
fn rk4_amplifies(z: Complex<f64>) -> bool {
    const LIMIT: f64 = 1.0 + 1e-12;
    let z2 = z * z;
    // z2 * 0.5 is z2 / 2 exactly (a power of two)
    (Complex::new(1.0, 0.0) + z + z2 * 0.5 + z2 * z / 6.0 + z2 * z2 / 24.0).norm_sqr()
        > LIMIT * LIMIT
}

/// The longest h with `|R(λ h)| <= 1` on `[0, h]` for a mode with Re λ <= 0 (infinite for
/// λ = 0; zero for an unstable mode), where only a limit below `beat` matters: that one is
/// returned exactly (`beat = f64::INFINITY` for every limit exactly), and for a mode whose limit
/// is `beat` or more some value from `beat` up to it, found without the bisection (and without
/// scanning beyond `beat`). The least of several modes' limits, each with `beat` lowered to
/// the least so far, is then exactly the least exact limit when that is below the first `beat`.
fn mode_limit_below(lambda: Complex<f64>, beat: f64) -> f64 {
    let size = lambda.norm();
    if size < 1e-12 {
        return f64::INFINITY;
    }
    if lambda.re > 1e-9 * size {
        return 0.0;
    }
    // |R| first exceeds 1 below |λ h| = 3 (RK4's region reaches 2.83 at most, and is met once
    // along every ray from the origin into the left half-plane): scan, then bisect
    let top = 3.0 / size;
    let steps = 48;
    let mut lo = 0.0;
    for i in 1..=steps {
        let h = top * i as f64 / steps as f64;
        if rk4_amplifies(lambda * h) {
            if lo >= beat {
                return lo;
            }
            let mut hi = h;
            for _ in 0..48 {
                let mid = 0.5 * (lo + hi);
                if rk4_amplifies(lambda * mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return lo;
        }
        lo = h;
        // not amplified up to h: the limit is h or more (the boundary is met once per ray)
        if lo >= beat {
            return lo;
        }
    }
    top
}

/// The stable RK4 step of `exp`'s closed loop linearised at rest at posture `q` (rad).
///
/// In an imperfect world the plant is the true robot and its friction adds its slope at rest
/// ([`Friction::damping_at_rest`](crate::world::plant::Friction::damping_at_rest)) to D; a digital
/// controller holds its torque between samples, so between them the integrated equations have
/// no feedback: D is the friction alone and K = 0.
pub fn stable_step(exp: &Experiment, q: &[f64]) -> StableStep {
    let plant = exp.realities.mismatch.apply(&exp.robot).ok();
    let robot = plant.as_ref().unwrap_or(&exp.robot);
    let mut ws = Workspace::new(robot);
    let c = linear_damping(exp, robot.dof());
    stable_step_at(exp, (robot, &mut ws), &c, q, f64::INFINITY)
}

/// The joint damping the linearised loop integrates with: the law's (none between a digital
/// controller's samples) and the friction's slope at rest.
fn linear_damping(exp: &Experiment, n: usize) -> Vec<f64> {
    let mut c = if exp.realities.is_digital() {
        vec![0.0; n]
    } else {
        match &exp.damping {
            Damping::Given(c) => c.clone(),
            Damping::FromInertia => {
                // eq. 21 uses the nominal H(q(0)), whatever the posture examined
                let TaskGains { k, zeta0, .. } = exp.gains;
                damping_from_inertia(&exp.start_workspace(), k, zeta0).to_vec()
            }
        }
    };
    if let Some(f) = &exp.realities.friction {
        for (i, c) in c.iter_mut().enumerate() {
            *c += f.damping_at_rest(i);
        }
    }
    c
}

/// [`stable_step`] at q of the plant `robot` with the joint damping `c` (`ws` a workspace of
/// `robot`). Only a limit below `beat` is wanted: one of `beat` or more is returned as some
/// value from `beat` up to it ([`mode_limit_below`]); `f64::INFINITY` for the limit itself.
fn stable_step_at(
    exp: &Experiment,
    (robot, ws): (&crate::Robot, &mut Workspace),
    c: &[f64],
    q: &[f64],
    beat: f64,
) -> StableStep {
    let n = robot.dof();
    kinematics::forward_kinematics(robot, ws, q);
    dynamics::mass_matrix(robot, ws);
    let digital = exp.realities.is_digital();
    let h = DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
    let j = DMatrix::from_fn(ws.task_dim(), n, |r, col| ws.task_jacobian(r, col));
    let jtj = j.transpose() * &j;
    let TaskGains { k, zeta1, .. } = exp.gains;
    let feedback = if digital { 0.0 } else { 1.0 };
    let d = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(c))
        + &jtj * (feedback * zeta1 * k.sqrt());
    let stiffness = &jtj * (feedback * k);
    let Some(h_inv) = h.try_inverse() else {
        return StableStep {
            limit_s: 0.0,
            stiffest_per_s: f64::INFINITY,
        };
    };
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    a.view_mut((n, 0), (n, n)).copy_from(&(-&h_inv * stiffness));
    a.view_mut((n, n), (n, n)).copy_from(&(-&h_inv * d));
    // a bounded Schur iteration: a loop with absurd (but finite) gains must not hang
    let eig = match (a.iter().all(|x| x.is_finite()))
        .then(|| nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 10_000))
        .flatten()
    {
        Some(schur) => schur.complex_eigenvalues(),
        None => {
            return StableStep {
                limit_s: 0.0,
                stiffest_per_s: f64::INFINITY,
            };
        }
    };
    let stiffest_per_s = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    // the redundant joints' positions have no stiffness: their eigenvalues are zero, computed
    // to round-off, and are no constraint on the step; a complex pair (exact conjugates from
    // the Schur form's 2x2 blocks) sets one limit, RK4's R having real coefficients
    let limit_s = eig
        .iter()
        .filter(|l| l.im >= 0.0 && l.norm() > 1e-9 * stiffest_per_s)
        .fold(f64::INFINITY, |least, l| {
            least.min(mode_limit_below(*l, least.min(beat)))
        });
    StableStep {
        limit_s,
        stiffest_per_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode_limit(lambda: Complex<f64>) -> f64 {
        mode_limit_below(lambda, f64::INFINITY)
    }

    #[test]
    fn rk4_is_stable_to_2_785_on_the_real_axis_and_2_828_on_the_imaginary() {
        let real = mode_limit(Complex::new(-1.0, 0.0));
        assert!((real - 2.785_293_563).abs() < 1e-6, "{real}");
        let imag = mode_limit(Complex::new(-1e-12, 1.0));
        assert!((imag - 2.0 * 2f64.sqrt()).abs() < 1e-4, "{imag}");
        assert_eq!(mode_limit(Complex::new(0.0, 0.0)), f64::INFINITY);
        assert_eq!(mode_limit(Complex::new(1.0, 0.0)), 0.0);
    }

    #[test]
    fn a_bounded_limit_is_exact_below_its_bound_and_at_least_the_bound_above() {
        let mut rng = crate::math::random::Rng::from_state([0x9e37_79b9_7f4a_7c15_u64, 1, 2, 3]);
        let mut uniform = move || rng.uniform();
        for _ in 0..2000 {
            let angle = std::f64::consts::FRAC_PI_2 * (1.0 + uniform());
            let lambda = Complex::from_polar(10f64.powf(4.0 * uniform()), angle);
            let exact = mode_limit(lambda);
            let beat = exact * (0.5 + uniform());
            let bounded = mode_limit_below(lambda, beat);
            if exact < beat {
                assert_eq!(bounded.to_bits(), exact.to_bits(), "{lambda} below {beat}");
            } else {
                assert!(
                    bounded >= beat && bounded <= exact,
                    "{lambda}: {bounded} vs {beat}"
                );
            }
        }
    }

    #[test]
    fn the_coarse_scan_finds_the_boundary_a_dense_scan_finds_on_every_ray() {
        for i in 0..=180 {
            let angle = std::f64::consts::FRAC_PI_2 * (1.0 + 1e-6 + i as f64 / 90.5);
            let lambda = Complex::from_polar(7.0, angle);
            // the first of 30 000 even steps in |λ h| <= 3 where |R| exceeds 1
            let dense = (1..=30_000)
                .map(|k| 3.0 * k as f64 / 30_000.0 / 7.0)
                .find(|&h| rk4_amplifies(lambda * h))
                .unwrap_or(3.0 / 7.0);
            let fast = mode_limit(lambda);
            assert!(
                (fast - dense).abs() <= 3.0 / 30_000.0 / 7.0 + 1e-12,
                "angle {angle}: {fast} vs {dense}"
            );
        }
    }
}

/// Postures that follow x_d(t) from q(0) by minimum-norm Newton steps (no self-motion), at 64
/// instants of [0, T], after q(0) itself.
pub fn path_postures(exp: &Experiment) -> Vec<crate::JointVector> {
    let robot = &exp.robot;
    let mut ws = Workspace::new(robot);
    let mut q = exp.q0;
    let duration = exp.motion.duration();
    let points = 64;
    let mut postures = vec![q];
    for i in 1..=points {
        let t = duration * i as f64 / points as f64;
        let (target, _) = exp.motion.desired(t);
        kinematics::reach_point(robot, &mut ws, &mut q, target, 8, 1e-10);
        postures.push(q);
    }
    postures
}

/// The least stable step along the desired path, over [`path_postures`]. The closed loop's
/// postures differ by their self-motion, so this is an estimate, not a bound.
pub fn stable_step_along_path(exp: &Experiment) -> StableStep {
    stable_step_over(exp, &path_postures(exp))
}

fn stable_step_over(exp: &Experiment, postures: &[crate::JointVector]) -> StableStep {
    // the plant and its damping once, for every posture
    let plant = exp.realities.mismatch.apply(&exp.robot).ok();
    let robot = plant.as_ref().unwrap_or(&exp.robot);
    let c = linear_damping(exp, robot.dof());
    let mut ws = Workspace::new(robot);
    // the first least limit wins; a posture's limit is wanted only when below it (each
    // posture's stiff modes alone are bisected, the result the same as with every limit exact)
    postures
        .iter()
        .fold(None, |worst: Option<StableStep>, q| {
            let beat = worst.map_or(f64::INFINITY, |w| w.limit_s);
            let s = stable_step_at(exp, (robot, &mut ws), &c, q, beat);
            match worst {
                Some(w) if w.limit_s <= s.limit_s => Some(w),
                _ => Some(s),
            }
        })
        .expect("q(0) is always examined")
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
/// 0 < Φ h λ_max(J H⁻¹ Jᵀ) < 2,   h = T_c (digital),  h = dt / 2 (continuous, on the grid)
/// ```
///
/// (for the continuous controller the learned signal is interpolated linearly over each grid
/// interval and read at its end, which halves the first Markov parameter). The largest
/// mobility `λ_max(J H⁻¹ Jᵀ)` (1/kg: task acceleration per unit task force) is taken over
/// [`path_postures`] of the true robot. Above the limit the error grows trial after trial at
/// the sample rate's Nyquist frequency, whatever Appendix A's condition says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LearningLimit {
    /// h: the controller period T_c (digital; α T_c / 2 when the velocity is differenced and
    /// low-passed by α) or half the grid step (continuous) (s).
    pub step_s: f64,
    /// The largest eigenvalue of J H⁻¹ Jᵀ along the path (1/kg).
    pub mobility_per_kg: f64,
    /// The largest Φ the sampled update converges with, 2 / (h λ_max) (N s/m).
    pub phi_max: f64,
    /// Whether the controller is digital.
    pub digital: bool,
}

/// The largest eigenvalue of J H⁻¹ Jᵀ at posture q (1/kg), H of `robot`, J of `model` (the
/// controller's: it applies the force through its Jᵀ and measures through its J).
pub fn mobility(robot: &crate::Robot, model: &crate::Robot, q: &[f64]) -> f64 {
    let n = robot.dof();
    let mut ws = Workspace::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    dynamics::mass_matrix(robot, &mut ws);
    let h = DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
    let j = if robot == model {
        DMatrix::from_fn(ws.task_dim(), n, |r, col| ws.task_jacobian(r, col))
    } else {
        let mut wn = Workspace::new(model);
        kinematics::forward_kinematics(model, &mut wn, q);
        DMatrix::from_fn(wn.task_dim(), n, |r, col| wn.task_jacobian(r, col))
    };
    let Some(h_inv) = h.try_inverse() else {
        return f64::INFINITY;
    };
    let m = &j * h_inv * j.transpose();
    let m = (&m + m.transpose()) * 0.5;
    nalgebra::SymmetricEigen::try_new(m, f64::EPSILON, 10_000)
        .map_or(f64::INFINITY, |e| e.eigenvalues.max())
}

/// The [`LearningLimit`] of an experiment. A digital controller that differences its angle
/// readings sees the held force's effect on the mean velocity over the period, half the end
/// velocity, through its low-pass α: h = α T_c / 2 then.
pub fn learning_limit(exp: &Experiment) -> LearningLimit {
    learning_limit_over(exp, &path_postures(exp))
}

fn learning_limit_over(exp: &Experiment, postures: &[crate::JointVector]) -> LearningLimit {
    let plant = exp.realities.mismatch.apply(&exp.robot).ok();
    let robot = plant.as_ref().unwrap_or(&exp.robot);
    let mobility_per_kg = postures
        .iter()
        .map(|q| mobility(robot, &exp.robot, q))
        .fold(0.0, f64::max);
    let (step_s, digital) = match exp.realities.controller_period(exp.dt) {
        Some(r) if exp.realities.is_digital() => {
            let period = r as f64 * exp.dt;
            let velocity = exp.realities.sensing.map(|s| s.velocity);
            let factor = match velocity {
                Some(crate::world::sensing::VelocityEstimate::Difference { cutoff_hz }) => {
                    let alpha = cutoff_hz
                        .map_or(1.0, |f| 1.0 - (-std::f64::consts::TAU * f * period).exp());
                    0.5 * alpha
                }
                _ => 1.0,
            };
            (factor * period, true)
        }
        _ => (0.5 * exp.dt, false),
    };
    LearningLimit {
        step_s,
        mobility_per_kg,
        phi_max: 2.0 / (step_s * mobility_per_kg),
        digital,
    }
}

/// The digital feedback loop's stability: eq. 2 evaluated every T_c from the sensors' readings
/// and held, linearised at rest.
///
/// Between samples the true robot moves freely, `H δq̈ = u - F δq̇` (F the viscous friction:
/// the Coulomb part's steep slope at rest does not hold once the arm moves), so over one period `(δq, δq̇)` maps by `Φ = exp(A T_c)` and the held torque enters by
/// `Γ = ∫₀^T_c exp(A s) ds B` (both from one exponential of `[[A, B], [0, 0]] T_c`). The
/// controller reads the angles (and the velocity: exact, or the low-passed difference of the
/// readings), waits `delay` samples, and applies `u = -K δq̃ - D δq̃̇` with
/// `K = k Jᵀ J`, `D = C + ζ₁ √k Jᵀ J` of the nominal model. The loop is stable when the
/// spectral radius of the map of the augmented state (the robot's, the last reading and the
/// filter's, the delay line) is below 1, the self-motion's eigenvalues 1 aside. A continuous loop that is stable can lose stability
/// when sampled: the light last link under its joint damping, whose continuous mode
/// `-c_i / H_ii` is the stiffest, needs roughly `T_c < 2 H_ii / c_i`.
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
fn sampled_radius(exp: &Experiment, robot: &crate::Robot, q: &[f64], period: f64) -> f64 {
    let n = robot.dof();
    let sensing = exp.realities.sensing.unwrap_or_default();
    let delay = sensing.delay_samples.min(crate::world::sensing::MAX_DELAY);
    // the true robot's H, the nominal J and damping
    let mut ws = Workspace::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    dynamics::mass_matrix(robot, &mut ws);
    let h = DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
    let Some(h_inv) = h.try_inverse() else {
        return f64::INFINITY;
    };
    let mut wn = Workspace::new(&exp.robot);
    kinematics::forward_kinematics(&exp.robot, &mut wn, q);
    let j = DMatrix::from_fn(wn.task_dim(), n, |r, col| wn.task_jacobian(r, col));
    let jtj = j.transpose() * &j;
    let TaskGains { k, zeta1, .. } = exp.gains;
    let c = exp.damping_values();
    let d_gain =
        DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&c)) + &jtj * (zeta1 * k.sqrt());
    let k_gain = &jtj * k;
    // the viscous part only: the Coulomb slope at rest, (F_c + F_s) / ε, holds for |q̇| < ε
    // alone, and counting it would call a moving arm's loop stable when it is not
    let mut friction = DMatrix::zeros(n, n);
    if let Some(f) = &exp.realities.friction {
        for i in 0..n {
            friction[(i, i)] = f.viscous[i];
        }
    }
    // [[A, B], [0, 0]] T_c, A = [[0, I], [0, -H^-1 F]], B = [0; H^-1]
    let mut big = DMatrix::zeros(3 * n, 3 * n);
    for i in 0..n {
        big[(i, n + i)] = 1.0;
    }
    big.view_mut((n, n), (n, n))
        .copy_from(&(-&h_inv * friction));
    big.view_mut((n, 2 * n), (n, n)).copy_from(&h_inv);
    let e = (big * period).exp();
    let phi = e.view((0, 0), (2 * n, 2 * n)).into_owned();
    let gamma = e.view((0, 2 * n), (2 * n, n)).into_owned();
    // augmented state: x (2n), the last angle reading (n), the velocity filter (n), the delay
    // line of readings (delay × 2n, newest first)
    let difference = matches!(
        sensing.velocity,
        crate::world::sensing::VelocityEstimate::Difference { .. }
    );
    let alpha = match sensing.velocity {
        crate::world::sensing::VelocityEstimate::Difference { cutoff_hz: Some(f) } => {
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
        next.rows_mut(0, 2 * n).copy_from(&(&phi * x + &gamma * u));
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

/// The [`DigitalLoop`] of an experiment with a digital controller (`None` for a continuous
/// one, and with contact, whose constraint the free-arm model does not include: there it would
/// warn of instabilities the constrained arm does not have): the spectral radius at q(0) and at
/// every eighth of [`path_postures`], and the longest stable period at q(0) (0 when none is).
pub fn digital_loop(exp: &Experiment) -> Option<DigitalLoop> {
    digital_loop_over(exp, &path_postures(exp))
}

fn digital_loop_over(exp: &Experiment, postures: &[crate::JointVector]) -> Option<DigitalLoop> {
    if exp.contact.is_some() {
        return None;
    }
    let r = exp.realities.controller_period(exp.dt)?;
    let period = r as f64 * exp.dt;
    let plant = exp.realities.mismatch.apply(&exp.robot).ok();
    let robot = plant.as_ref().unwrap_or(&exp.robot);
    let spectral_radius = postures
        .iter()
        .step_by(8)
        .map(|q| sampled_radius(exp, robot, q, period))
        .fold(0.0, f64::max);
    // the longest stable period at q(0): grow from the stable side, then bisect
    let stable = |p: f64| sampled_radius(exp, robot, &exp.q0, p) < 1.0;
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

/// How many RK4 steps integrate each grid interval dt.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Substeps {
    /// As few as keep dt / m within [`AUTO_MARGIN`] of the stable step along the path: one for
    /// the paper's experiments at dt = 1 ms.
    #[default]
    Auto,
    /// Exactly this many; refused if dt / m is beyond the stable step along the path.
    Fixed(usize),
}

/// Auto substeps keep the step within this fraction of the stable step along the path: the
/// trial's postures differ by their self-motion, and the estimate is of the linearised loop.
pub const AUTO_MARGIN: f64 = 0.75;
/// Most substeps per grid interval.
pub const MAX_SUBSTEPS: usize = 1000;

/// How a valid experiment is integrated: the RK4 substeps per grid interval and the stable step
/// along the path that chose them (the result of [`Experiment::check`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integration {
    /// RK4 steps per grid interval dt.
    pub substeps: usize,
    /// The closed loop's stable step along the path ([`stable_step_along_path`]).
    pub stable: StableStep,
    /// The limit the sampled learning update sets on Φ ([`learning_limit`]).
    pub learning: LearningLimit,
    /// A digital controller's loop stability ([`digital_loop`]).
    pub digital: Option<DigitalLoop>,
}

/// The substeps an experiment integrates with, and the stable step along its path
/// ([`stable_step_along_path`]) that chose them; the refusal (of `simulation.substeps`, naming
/// dt, the stable limit and the fix) when a fixed count is unstable or more than
/// [`MAX_SUBSTEPS`] are needed. Part of [`Experiment::check`], which callers should prefer: this
/// alone assumes the rest of the experiment is valid.
pub fn substeps(exp: &Experiment) -> Result<Integration, crate::ExperimentError> {
    // the postures once, for the three estimates
    let postures = path_postures(exp);
    let stable = stable_step_over(exp, &postures);
    let dt = exp.dt;
    let limit_ms = stable.limit_s * 1e3;
    match exp.substeps {
        Substeps::Auto => {
            let m = (dt / (AUTO_MARGIN * stable.limit_s)).ceil().max(1.0);
            if m.is_nan() || m > MAX_SUBSTEPS as f64 {
                return Err(crate::ExperimentError::new(
                    "simulation.dt_s",
                    dt,
                    format!(
                        "the closed loop's stiffest mode along the path ({:.3e} 1/s) needs a step of at most {limit_ms:.4} ms, more than {MAX_SUBSTEPS} substeps of dt: lower the damping or the gains",
                        stable.stiffest_per_s
                    ),
                ));
            }
            Ok(Integration {
                substeps: m as usize,
                stable,
                learning: learning_limit_over(exp, &postures),
                digital: digital_loop_over(exp, &postures),
            })
        }
        Substeps::Fixed(m) => {
            if m == 0 || m > MAX_SUBSTEPS {
                return Err(crate::ExperimentError::new(
                    "simulation.substeps",
                    m,
                    format!("must be \"auto\" or 1 to {MAX_SUBSTEPS}"),
                ));
            }
            let h = dt / m as f64;
            if h > stable.limit_s {
                let needed = (dt / (AUTO_MARGIN * stable.limit_s)).ceil() as usize;
                return Err(crate::ExperimentError::new(
                    "simulation.substeps",
                    m,
                    format!(
                        "an RK4 step of dt / substeps = {:.4} ms is beyond the closed loop's stable step of {limit_ms:.4} ms along the path (its stiffest mode {:.1} 1/s): the trial would blow up; use substeps = \"auto\" (here {needed}), at least {needed}, or a smaller simulation.dt_s",
                        h * 1e3,
                        stable.stiffest_per_s
                    ),
                ));
            }
            Ok(Integration {
                substeps: m,
                stable,
                learning: learning_limit_over(exp, &postures),
                digital: digital_loop_over(exp, &postures),
            })
        }
    }
}
