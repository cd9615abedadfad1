//! Holonomic constraints φ(q) = 0 and the constrained forward dynamics of eq. 24.
//!
//! The pen of the hand-writing robot is held on the paper: φ(q) is the height of the tool point
//! above a plane (eq. 25 for the plane z = 0), its gradient A = ∂φ/∂q the plane normal through
//! the tool Jacobian, and the constraint force is A^T λ with λ the Lagrange multiplier: the
//! contact force in newtons, positive when the paper pushes the pen up.
//!
//! Drift of φ under integration is stabilised after Baumgarte: the solver asks for
//! `φ̈ + 2 ζ ω φ̇ + ω² φ = 0` instead of `φ̈ = 0`, i.e. a constraint that behaves like a stiff
//! critically damped spring of natural frequency ω. References: \[1\] J. Baumgarte, Comput.
//! Methods Appl. Mech. Eng. 1 (1972) 1-16. \[2\] R. Featherstone, *Rigid Body Dynamics
//! Algorithms*, section 8.1 (constrained dynamics by the Schur complement).

use crate::kinematics::{self, RobotData};
use crate::math::linalg;
use nalgebra::Vector3;

/// The tool point held on a plane: φ(q) = n · p_tool(q) - offset (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointOnPlane {
    /// Unit normal of the plane, pointing to the side where φ > 0.
    pub normal: Vector3<f64>,
    /// Plane offset along the normal (m): the plane is n · p = offset.
    pub offset: f64,
}

impl PointOnPlane {
    /// The horizontal plane z = `height`: φ is the tool's height above it (eq. 25 for height 0).
    pub fn horizontal(height: f64) -> Self {
        Self {
            normal: Vector3::z(),
            offset: height,
        }
    }

    /// φ(q) after forward kinematics (m).
    #[inline]
    pub fn phi(&self, ws: &RobotData) -> f64 {
        self.normal.dot(&ws.tool) - self.offset
    }

    /// The gradient A = ∂φ/∂q into `a` (m/rad): `A_i = n · (z_i × (tool - p_i))`.
    #[inline]
    pub fn gradient(&self, ws: &RobotData, a: &mut [f64]) {
        for (a, col) in a.iter_mut().zip(&ws.jac) {
            *a = self.normal.dot(col);
        }
    }

    /// Moves `q` onto φ(q) = 0 by minimum-norm Newton steps `q -= A^T φ / (A A^T)`, at most
    /// `max_steps` of them, until |φ| < `tol` (m). Returns whether it got there; on return the
    /// robot data holds the kinematics at the final q. Allocation-free; `a` is scratch.
    pub fn project_positions(
        &self,
        robot: &crate::model::Robot,
        ws: &mut RobotData,
        q: &mut [f64],
        a: &mut [f64],
        max_steps: usize,
        tol: f64,
    ) -> bool {
        for _ in 0..max_steps {
            kinematics::forward_kinematics(robot, ws, q);
            let phi = self.phi(ws);
            if phi.abs() < tol {
                return true;
            }
            self.gradient(ws, a);
            let aa: f64 = a.iter().map(|x| x * x).sum();
            if aa <= 1e-300 {
                return false;
            }
            for (q, a) in q.iter_mut().zip(a.iter()) {
                *q -= a * phi / aa;
            }
        }
        kinematics::forward_kinematics(robot, ws, q);
        self.phi(ws).abs() < tol
    }

    /// Removes the part of `qdot` that leaves the constraint, `qdot -= A^T (A qdot) / (A A^T)`,
    /// after forward kinematics at the current q. `a` is scratch.
    pub fn project_velocities(&self, ws: &RobotData, qdot: &mut [f64], a: &mut [f64]) {
        self.gradient(ws, a);
        let aa: f64 = a.iter().map(|x| x * x).sum();
        let aq: f64 = a.iter().zip(qdot.iter()).map(|(a, w)| a * w).sum();
        if aa > 0.0 {
            for (w, a) in qdot.iter_mut().zip(a.iter()) {
                *w -= a * aq / aa;
            }
        }
    }

    /// A-dot q-dot = n · (J-dot q-dot) (m/s²), the velocity-product part of φ̈.
    #[inline]
    pub fn accel_bias(&self, ws: &RobotData, qdot: &[f64]) -> f64 {
        self.normal.dot(&kinematics::jdot_qdot(ws, qdot))
    }
}

/// Baumgarte stabilisation, stated physically.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stabilization {
    /// Natural frequency ω of the constraint error's decay (rad/s); 0 switches it off.
    pub omega: f64,
    /// Damping ratio ζ (1 = critically damped).
    pub zeta: f64,
}

impl Stabilization {
    /// What A q̈ must be for `φ̈ + 2 ζ ω φ̇ + ω² φ = 0`, with `φ̈ = A q̈ + Ȧq̇` and Ȧq̇ given
    /// as `accel_bias`: `γ = -Ȧq̇ - 2 ζ ω φ̇ - ω² φ`, the right side of the constraint row of
    /// eq. 24's KKT system.
    #[inline]
    pub fn gamma(&self, phi: f64, phi_dot: f64, accel_bias: f64) -> f64 {
        let Self { omega, zeta } = *self;
        -accel_bias - 2.0 * zeta * omega * phi_dot - omega * omega * phi
    }
}

impl Default for Stabilization {
    /// ω = 50 rad/s, ζ = 1: errors decay within about 0.1 s, far below the trial's time scale,
    /// and ω dt = 0.05 at dt = 1 ms, well inside RK4's stability region.
    fn default() -> Self {
        Self {
            omega: 50.0,
            zeta: 1.0,
        }
    }
}

/// Constrained forward dynamics failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ConstraintError {
    /// A H^-1 A^T vanished: the constraint gradient is zero (a singular posture for the contact).
    #[error("the constraint is singular at this posture (A H^-1 A^T = {0:e})")]
    Singular(f64),
}

/// What a plastic touch-down did ([`plastic_impact`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// The pen's normal speed before the impact, φ̇⁻ = A q̇⁻ (m/s; negative: approaching).
    pub approach_mps: f64,
    /// The impulse Λ of the paper on the pen (N s, positive: pushing it up).
    pub impulse_ns: f64,
    /// The kinetic energy the impact took (J): ½ (A q̇⁻)² / (A H⁻¹ Aᵀ).
    pub energy_loss_j: f64,
}

/// The pen touching down on the paper, a plastic impact: in an instant the paper's impulse
/// Aᵀ Λ changes the joint velocity so that the pen's normal velocity vanishes,
///
/// ```text
/// H (q̇⁺ - q̇⁻) = Aᵀ Λ,   A q̇⁺ = 0   ⇒   Λ = -(A q̇⁻) / (A H⁻¹ Aᵀ),   q̇⁺ = q̇⁻ + H⁻¹ Aᵀ Λ,
/// ```
///
/// the projection of q̇⁻ onto the constraint's tangent space in the metric of H (the nearest
/// velocity in kinetic energy that keeps the pen on the paper). The kinetic energy lost is that
/// of the removed normal component, `½ (A q̇⁻)² / (A H⁻¹ Aᵀ)`; nothing else changes. `qdot`
/// holds q̇⁻ on entry and q̇⁺ on return; the robot data's kinematics and H are computed at `q`,
/// `a` receives A and `y` H⁻¹ Aᵀ. Allocation-free.
pub fn plastic_impact(
    constraint: &PointOnPlane,
    robot: &crate::model::Robot,
    ws: &mut RobotData,
    q: &[f64],
    qdot: &mut [f64],
    a: &mut [f64],
    y: &mut [f64],
) -> Result<Impact, ConstraintError> {
    let n = q.len();
    kinematics::forward_kinematics(robot, ws, q);
    crate::dynamics::mass_matrix(robot, ws);
    if !linalg::ldlt_rows(&ws.mass, &mut ws.chol, n) {
        return Err(ConstraintError::Singular(f64::NAN));
    }
    constraint.gradient(ws, a);
    y[..n].copy_from_slice(&a[..n]);
    linalg::ldlt_solve_rows(&ws.chol, y, n);
    let schur: f64 = a.iter().zip(y.iter()).take(n).map(|(a, y)| a * y).sum();
    if schur.is_nan() || schur <= 1e-300 {
        return Err(ConstraintError::Singular(schur));
    }
    let approach: f64 = a.iter().zip(qdot.iter()).map(|(a, w)| a * w).sum();
    let impulse = -approach / schur;
    for (w, y) in qdot.iter_mut().zip(y.iter()) {
        *w += y * impulse;
    }
    Ok(Impact {
        approach_mps: approach,
        impulse_ns: impulse,
        energy_loss_j: 0.5 * approach * approach / schur,
    })
}

/// What the constrained solve yields besides q-ddot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactState {
    /// Contact force λ (N).
    pub lambda: f64,
    /// Constraint value φ (m).
    pub phi: f64,
    /// Its rate φ̇ = A q-dot (m/s).
    pub phi_dot: f64,
}

/// One constraint at one state, as the solve of eq. 24 needs it: the gradient A = ∂φ/∂q, the
/// value φ and the velocity-product part Ȧq̇ of φ̈.
pub(crate) struct ConstraintRow<'a> {
    /// A (one entry per joint the factor covers).
    pub a: &'a [f64],
    /// φ (m).
    pub phi: f64,
    /// Ȧq̇ (m/s²).
    pub accel_bias: f64,
}

/// The constraint force of eq. 24 on an LDL^T factor of H (the robot data's or a fused kernel's):
/// φ̇ = A q̇, γ by the stabilisation, then the Schur complement ([`linalg::schur_complement`]).
/// `qddot` holds the unconstrained accelerations on entry and the constrained ones on return; `y`
/// receives H^-1 A^T. The one implementation for the modular path and every fused kernel.
#[inline(always)]
pub(crate) fn constraint_force<S: linalg::Square<Elem = f64>>(
    factor: &S,
    row: &ConstraintRow,
    stabilization: &Stabilization,
    qdot: &[f64],
    qddot: &mut [f64],
    y: &mut [f64],
) -> Result<ContactState, ConstraintError> {
    let phi_dot: f64 = row.a.iter().zip(qdot).map(|(a, w)| a * w).sum();
    let gamma = stabilization.gamma(row.phi, phi_dot, row.accel_bias);
    let lambda = linalg::schur_complement(factor, row.a, y, gamma, qddot)
        .map_err(ConstraintError::Singular)?;
    Ok(ContactState {
        lambda,
        phi: row.phi,
        phi_dot,
    })
}

/// Solves eq. 24 with the constraint: given the LDL^T factor of H in `ws` (from
/// [`forward_dynamics_into`](crate::dynamics::forward_dynamics_into), which also leaves the
/// unconstrained accelerations `qddot = H^-1 (tau - h)`), adds the constraint force. The KKT system
///
/// ```text
/// [ H  -A^T ] [ q̈ ]   [ τ - h                      ]
/// [ A   0   ] [ λ ] = [ -Ȧq̇ - 2ζω φ̇ - ω² φ ]
/// ```
///
/// is solved by its Schur complement: `y = H^-1 A^T`, `λ = (γ - A q̈_0) / (A y)`,
/// `q̈ = q̈_0 + y λ`. `a` receives the gradient A and `y` the vector H^-1 A^T. Allocation-free.
pub fn constrained_accelerations(
    constraint: &PointOnPlane,
    stabilization: &Stabilization,
    ws: &RobotData,
    qdot: &[f64],
    qddot: &mut [f64],
    a: &mut [f64],
    y: &mut [f64],
) -> Result<ContactState, ConstraintError> {
    constraint.gradient(ws, a);
    let row = ConstraintRow {
        a,
        phi: constraint.phi(ws),
        accel_bias: constraint.accel_bias(ws, qdot),
    };
    let factor = linalg::RowMajor::new(&ws.chol[..], qdot.len());
    constraint_force(&factor, &row, stabilization, qdot, qddot, y)
}
