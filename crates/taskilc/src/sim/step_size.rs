//! Step-size safety: the closed loop's modes at a posture and the longest RK4 step that keeps
//! them stable.
//!
//! At rest on the path (Δx = 0, q-dot = 0, v_n frozen) the closed loop of eqs. 1-2 linearises to
//! ([`LinearLoop`])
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
//!
//! With the pen held on the paper the simulator integrates another loop, eq. 24 under eq. 26:
//! the contact force removes the motion normal to the paper, and Baumgarte's stabilisation gives
//! the constraint error φ dynamics of its own. Its modes are those of the spring and damper
//! projected onto the paper, `Nᵀ H N`, `Nᵀ D N`, `Nᵀ K N` with N a basis of the joint motions
//! that keep φ = 0, and the roots of `s² + 2 ζ ω s + ω²` unless every step is projected back
//! onto the paper. The free arm's stiffest mode may be one the paper stops (the hand-writing
//! robot's pen link turning alone under its joint damping moves the tip into the paper), and
//! Baumgarte's may be stiffer than any of the arm's.

use crate::control::TaskGains;
use crate::control::digital::DigitalLoop;
use crate::control::linear::{LinearContact, LinearLoop};
use crate::dynamics;
use crate::dynamics::constraint::Stabilization;
use crate::error::ExperimentError;
use crate::kinematics::{self, RobotData};
use crate::learning::convergence::LearningLimit;
use crate::model::JointVector;
use nalgebra::{Complex, DMatrix, DVector};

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

/// The stable RK4 step of the closed loop `lp` linearised at rest at posture `q` (rad): of the
/// free arm (eq. 1 under eq. 2), or with `lp.contact` of the arm held on the paper (eq. 24 under
/// eq. 26, whose modes the module documentation gives).
///
/// In an imperfect world the plant is the true robot and its friction adds its slope at rest
/// ([`Friction::damping_at_rest`](crate::world::plant::Friction::damping_at_rest)) to D; a digital
/// controller holds its torque between samples, so between them the integrated equations have
/// no feedback: D is the friction alone and K = 0.
pub fn stable_step(lp: &LinearLoop, q: &[f64]) -> StableStep {
    let mut ws = RobotData::new(lp.plant);
    let c = linear_damping(lp);
    stable_step_at(lp, &mut ws, &c, q, f64::INFINITY)
}

/// The least stable step over `postures`. The closed loop's postures along a path differ by
/// their self-motion, so over postures along the path this is an estimate, not a bound.
pub fn stable_step_over(lp: &LinearLoop, postures: &[JointVector]) -> StableStep {
    // the damping once, for every posture
    let c = linear_damping(lp);
    let mut ws = RobotData::new(lp.plant);
    // the first least limit wins; a posture's limit is wanted only when below it (each
    // posture's stiff modes alone are bisected, the result the same as with every limit exact)
    postures
        .iter()
        .fold(None, |worst: Option<StableStep>, q| {
            let beat = worst.map_or(f64::INFINITY, |w| w.limit_s);
            let s = stable_step_at(lp, &mut ws, &c, q, beat);
            match worst {
                Some(w) if w.limit_s <= s.limit_s => Some(w),
                _ => Some(s),
            }
        })
        .expect("at least one posture")
}

/// The joint damping the linearised loop integrates with: the law's (none between a digital
/// controller's samples), the plant's own joint damping and the friction's slope at rest.
fn linear_damping(lp: &LinearLoop) -> Vec<f64> {
    let mut c = if lp.digital {
        vec![0.0; lp.plant.dof()]
    } else {
        lp.damping.to_vec()
    };
    for (c, d) in c.iter_mut().zip(lp.plant.joint_damping()) {
        *c += d;
    }
    if let Some(f) = lp.friction {
        for (i, c) in c.iter_mut().enumerate() {
            *c += f.damping_at_rest(i);
        }
    }
    c
}

/// A loop whose modes cannot be computed (a singular H or constraint, a matrix that is not
/// finite, a Schur iteration that does not converge): no step is stable.
const UNSTABLE: StableStep = StableStep {
    limit_s: 0.0,
    stiffest_per_s: f64::INFINITY,
};

/// [`stable_step`] at q with the joint damping `c` (`ws` the plant's robot data). Only a limit
/// below `beat` is wanted: one of `beat` or more is returned as some value from `beat` up to it
/// ([`mode_limit_below`]); `f64::INFINITY` for the limit itself. With the pen on the paper the
/// modes are those of the constrained loop ([`constrained_modes`]); a pen that lifts flies at
/// some postures, so there the free loop's modes count as well, and on the paper (|φ| at most
/// [`ON_THE_PAPER_M`]) both do.
fn stable_step_at(
    lp: &LinearLoop,
    ws: &mut RobotData,
    c: &[f64],
    q: &[f64],
    beat: f64,
) -> StableStep {
    let robot = lp.plant;
    let n = robot.dof();
    kinematics::forward_kinematics(robot, ws, q);
    dynamics::mass_matrix(robot, ws);
    let digital = lp.digital;
    let mass = DMatrix::from_fn(n, n, |i, j| ws.mass_matrix(i, j));
    let j = DMatrix::from_fn(ws.task_dim(), n, |r, col| ws.task_jacobian(r, col));
    let jtj = j.transpose() * &j;
    let TaskGains { k, zeta1, .. } = lp.gains;
    let feedback = if digital { 0.0 } else { 1.0 };
    let d = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(c))
        + &jtj * (feedback * zeta1 * k.sqrt());
    let stiffness = &jtj * (feedback * k);
    let free = lp.contact.is_none_or(|pen| pen.lifts);
    let on_paper = lp
        .contact
        .filter(|pen| !pen.lifts || pen.constraint.phi(ws).abs() <= ON_THE_PAPER_M);
    let mut least: Option<StableStep> = None;
    if free {
        least = Some(modes(&mass, &d, &stiffness).map_or(UNSTABLE, |eig| step_of(&eig, beat)));
    }
    if let Some(pen) = on_paper {
        let beat = least.map_or(beat, |l| beat.min(l.limit_s));
        let s = constrained_modes(&pen, ws, &mass, &d, &stiffness)
            .map_or(UNSTABLE, |eig| step_of(&eig, beat));
        if least.is_none_or(|l| s.limit_s < l.limit_s) {
            least = Some(s);
        }
    }
    least.unwrap_or(UNSTABLE)
}

/// The stable step of a loop whose modes are `eig`: the least [`mode_limit_below`] `beat`, and
/// the largest |λ|. The redundant joints' positions have no stiffness: their eigenvalues are
/// zero, computed to round-off, and are no constraint on the step; a complex pair (exact
/// conjugates from the Schur form's 2x2 blocks) sets one limit, RK4's R having real
/// coefficients.
fn step_of(eig: &[Complex<f64>], beat: f64) -> StableStep {
    let stiffest_per_s = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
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

/// The modes of `M δq̈ + D δq̇ + K δq = 0`: the eigenvalues of `[[0, I], [-M⁻¹K, -M⁻¹D]]`
/// (none for a loop of no coordinates); `None` when M is singular, the matrix not finite or its
/// Schur iteration does not converge (bounded: a loop with absurd but finite gains must not
/// hang).
fn modes(
    mass: &DMatrix<f64>,
    d: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Option<Vec<Complex<f64>>> {
    let n = mass.nrows();
    if n == 0 {
        return Some(Vec::new());
    }
    let mass_inv = mass.clone().try_inverse()?;
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    a.view_mut((n, 0), (n, n))
        .copy_from(&(-&mass_inv * stiffness));
    a.view_mut((n, n), (n, n)).copy_from(&(-&mass_inv * d));
    let schur = (a.iter().all(|x| x.is_finite()))
        .then(|| nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 10_000))
        .flatten()?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// |φ| (m) up to which a posture of a pen that lifts is on the paper, where the constrained
/// loop's modes count (the rules' tolerance for q(0) on the paper).
pub const ON_THE_PAPER_M: f64 = 1e-9;

/// The modes of the loop with the pen held on the paper at the posture of `ws` (kinematics done),
/// `mass`, `d` and `stiffness` the free loop's H, D and K there.
///
/// The integrated equations are eq. 24 under eq. 26: `H q̈ = u - h + Aᵀ λ` with λ from
/// `A q̈ = -Ȧq̇ - 2 ζ ω φ̇ - ω² φ` (Baumgarte). Linearised at rest on the paper they are
///
/// ```text
/// δq̈ = P H⁻¹ (-K δq - D δq̇) - Y S⁻¹ (2 ζ ω A δq̇ + ω² A δq),
/// Y = H⁻¹ Aᵀ,  S = A Y,  P = I - Y S⁻¹ A
/// ```
///
/// (eq. 26's pressing force -Aᵀ (λ_d - σ_n) is taken up by the contact force whatever q is,
/// P H⁻¹ Aᵀ = 0, so neither it nor the curvature of φ adds stiffness, the controller's A being
/// the plant's; gravity and the velocity products are left out as for the free loop). `A δq̈ = -2 ζ ω A δq̇ - ω² A δq`: the constraint
/// error (φ, φ̇) moves by itself, with the roots of `s² + 2 ζ ω s + ω²` ([`baumgarte_modes`]),
/// and the motions on the paper (A δq = A δq̇ = 0) stay on it. Those, δq = N a with N an
/// orthonormal basis of A's null space ([`tangent_basis`]), obey the projected spring and damper
///
/// ```text
/// Nᵀ H N ä + Nᵀ D N ȧ + Nᵀ K N a = 0
/// ```
///
/// (Nᵀ removes the contact force, Nᵀ Aᵀ = 0): the motion normal to the paper is gone, and with it
/// the stiff modes it may have had. The modes are those on the paper and, unless every RK4 step is
/// projected back onto the paper (which removes the constraint error the step leaves, so that
/// Baumgarte's modes never act over a step), Baumgarte's two. `None` where the constraint is
/// singular (A = 0) or the modes cannot be computed.
fn constrained_modes(
    pen: &LinearContact,
    ws: &RobotData,
    mass: &DMatrix<f64>,
    d: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Option<Vec<Complex<f64>>> {
    let mut a = vec![0.0; mass.nrows()];
    pen.constraint.gradient(ws, &mut a);
    let basis = tangent_basis(&a)?;
    let reduce = |m: &DMatrix<f64>| basis.transpose() * m * &basis;
    let mut eig = modes(&reduce(mass), &reduce(d), &reduce(stiffness))?;
    if !pen.project {
        eig.extend(baumgarte_modes(&pen.stabilization));
    }
    Some(eig)
}

/// An orthonormal basis of A's null space, the joint motions that keep the pen on the paper
/// (n × (n - 1)): the columns but the k-th of the Householder reflection `I - 2 v vᵀ / (vᵀ v)`,
/// `v = Aᵀ + sign(A_k) |A| e_k` with k A's largest entry, which maps Aᵀ onto e_k. `None` for A = 0
/// (|A|² at most 1e-300, where the simulator's constraint solve fails too).
fn tangent_basis(a: &[f64]) -> Option<DMatrix<f64>> {
    let n = a.len();
    let norm_sq: f64 = a.iter().map(|x| x * x).sum();
    if !(norm_sq > 1e-300 && norm_sq.is_finite()) {
        return None;
    }
    let k = (0..n).fold(0, |k, i| if a[i].abs() > a[k].abs() { i } else { k });
    let mut v = DVector::from_column_slice(a);
    v[k] += norm_sq.sqrt().copysign(a[k]);
    let scale = 2.0 / v.norm_squared();
    let reflection = DMatrix::identity(n, n) - &v * v.transpose() * scale;
    Some(reflection.remove_column(k))
}

/// The modes of Baumgarte's constraint error, `φ̈ + 2 ζ ω φ̇ + ω² φ = 0`: the roots of
/// `s² + 2 ζ ω s + ω²`, `-ζ ω ± ω √(ζ² - 1)` (1/s; the slower real root as ω² over the faster,
/// free of cancellation; both zero for ω = 0, no stabilisation).
fn baumgarte_modes(stabilization: &Stabilization) -> [Complex<f64>; 2] {
    let Stabilization { omega, zeta } = *stabilization;
    if zeta >= 1.0 {
        let fast = -omega * (zeta + (zeta * zeta - 1.0).sqrt());
        let slow = if fast == 0.0 {
            0.0
        } else {
            omega * omega / fast
        };
        [Complex::new(fast, 0.0), Complex::new(slow, 0.0)]
    } else {
        let im = omega * (1.0 - zeta * zeta).sqrt();
        [
            Complex::new(-zeta * omega, im),
            Complex::new(-zeta * omega, -im),
        ]
    }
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
/// along the path that chose them (the result of [`Experiment::check`](crate::Experiment::check)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integration {
    /// RK4 steps per grid interval dt.
    pub substeps: usize,
    /// The closed loop's stable step along the path ([`stable_step_over`] the postures along the
    /// path).
    pub stable: StableStep,
    /// The limit the sampled learning update sets on Φ
    /// ([`learning_limit`](crate::learning::convergence::learning_limit)).
    pub learning: LearningLimit,
    /// A digital controller's loop stability
    /// ([`digital_loop`](crate::control::digital::digital_loop)).
    pub digital: Option<DigitalLoop>,
}

/// The RK4 steps per grid interval `dt` for the choice `substeps`, from the closed loop's
/// stable step along the path: the refusal (of `simulation.substeps`, or of `simulation.dt_s`
/// for "auto", naming dt, the stable limit and the fix) when a fixed count is unstable or more
/// than [`MAX_SUBSTEPS`] are needed.
pub fn substeps_for(
    dt: f64,
    substeps: Substeps,
    stable: &StableStep,
) -> Result<usize, ExperimentError> {
    let limit_ms = stable.limit_s * 1e3;
    match substeps {
        Substeps::Auto => {
            let m = (dt / (AUTO_MARGIN * stable.limit_s)).ceil().max(1.0);
            if m.is_nan() || m > MAX_SUBSTEPS as f64 {
                return Err(ExperimentError::new(
                    "simulation.dt_s",
                    dt,
                    format!(
                        "the closed loop's stiffest mode along the path ({:.3e} 1/s) needs a step of at most {limit_ms:.4} ms, more than {MAX_SUBSTEPS} substeps of dt: lower the damping or the gains",
                        stable.stiffest_per_s
                    ),
                ));
            }
            Ok(m as usize)
        }
        Substeps::Fixed(m) => {
            if m == 0 || m > MAX_SUBSTEPS {
                return Err(ExperimentError::new(
                    "simulation.substeps",
                    m,
                    format!("must be \"auto\" or 1 to {MAX_SUBSTEPS}"),
                ));
            }
            let h = dt / m as f64;
            if h > stable.limit_s {
                let needed = (dt / (AUTO_MARGIN * stable.limit_s)).ceil() as usize;
                return Err(ExperimentError::new(
                    "simulation.substeps",
                    m,
                    format!(
                        "an RK4 step of dt / substeps = {:.4} ms is beyond the closed loop's stable step of {limit_ms:.4} ms along the path (its stiffest mode {:.1} 1/s): the trial would blow up; use substeps = \"auto\" (here {needed}), at least {needed}, or a smaller simulation.dt_s",
                        h * 1e3,
                        stable.stiffest_per_s
                    ),
                ));
            }
            Ok(m)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode_limit(lambda: Complex<f64>) -> f64 {
        mode_limit_below(lambda, f64::INFINITY)
    }

    #[test]
    fn baumgarte_modes_are_the_roots_of_its_characteristic_polynomial() {
        for (omega, zeta) in [
            (50.0, 1.0),
            (2000.0, 0.3),
            (900.0, 3.0),
            (1e4, 1e4),
            (0.0, 1.0),
        ] {
            for s in baumgarte_modes(&Stabilization { omega, zeta }) {
                let p = s * s + s * (2.0 * zeta * omega) + omega * omega;
                assert!(
                    p.norm() <= 1e-12 * (omega * omega).max(1.0),
                    "{omega} {zeta}: {s}"
                );
                assert!(s.re <= 0.0);
            }
        }
    }

    #[test]
    fn the_tangent_basis_is_orthonormal_and_normal_to_the_gradient() {
        for a in [
            vec![0.1, -0.3, 0.02, 0.0],
            vec![0.0, 0.0, -2.0],
            vec![1e-8, 3e-9],
        ] {
            let n = a.len();
            let basis = tangent_basis(&a).unwrap();
            assert_eq!(basis.shape(), (n, n - 1));
            let gram = basis.transpose() * &basis - DMatrix::<f64>::identity(n - 1, n - 1);
            assert!(gram.amax() < 1e-15, "{gram}");
            let along = DMatrix::from_row_slice(1, n, &a) * &basis;
            assert!(along.amax() < 1e-15 * a.iter().fold(1.0, |m: f64, x| m.max(x.abs())));
        }
        assert!(tangent_basis(&[0.0, 0.0]).is_none());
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
