//! Feedback law: task-space PD with joint damping and the learned feedforward (eq. 2), and the
//! choice of joint damping from the inertia matrix (eq. 21).

pub mod digital;
pub mod linear;

use crate::dynamics::constraint::PointOnPlane;
use crate::kinematics::{self, RobotData};
use crate::model::JointVector;
use crate::model::Robot;
use crate::{dynamics, model::jvec};
use nalgebra::Vector3;

/// Gains of the task-space feedback.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskGains {
    /// Task stiffness k (N/m).
    pub k: f64,
    /// Damping ratio ζ_0 used by eq. 21 to choose the joint damping c_i.
    pub zeta0: f64,
    /// Task damping factor ζ_1: the task damping is ζ_1 √k (N s/m, eq. 2).
    pub zeta1: f64,
}

/// Joint damping from the inertia matrix at the start posture (eq. 21):
/// `c_i = ζ_0 √k √(Σ_j |H_ij(q(0))|)` (N m s). `ws.mass` must hold H(q(0)).
pub fn damping_from_inertia(ws: &RobotData, k: f64, zeta0: f64) -> JointVector {
    let n = ws.n;
    let mut c = JointVector::zeros(n);
    for i in 0..n {
        let row: f64 = (0..n).map(|j| ws.mass[i * n + j].abs()).sum();
        c[i] = zeta0 * k.sqrt() * row.sqrt();
    }
    c
}

/// How the joint damping C = diag(c_i) of eq. 2 is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Damping {
    /// From H(q(0)) by eq. 21 with ζ_0.
    FromInertia,
    /// Given c_i (N m s).
    Given(Vec<f64>),
}

/// The feedback law of eq. 2:
/// `u = -C q-dot - J(q)^T (k Δx + ζ_1 √k Δx-dot - v_n)`, with `Δx = x - x_d`,
/// `Δx-dot = x-dot - x_d-dot` and `C = diag(c_i)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeedbackLaw {
    /// Task gains.
    pub gains: TaskGains,
    /// Joint damping c_i (N m s).
    pub damping: JointVector,
    /// Add the gravity torques g(q) (eq. 26); off for a chain moving in a horizontal plane.
    pub gravity_compensation: bool,
}

/// The pressing term of eq. 26, `u += -A^T (λ_d - σ_n)`: press the pen on the paper with λ_d
/// less the learned correction σ_n, along A = ∂φ/∂q. (Its other term, + g(q), the simulator adds
/// where it cancels against gravity in the dynamics.)
#[inline]
pub fn add_force_terms(u: &mut [f64], a: &[f64], lambda_d: f64, sigma: f64) {
    let f = lambda_d - sigma;
    for (u, a) in u.iter_mut().zip(a) {
        *u -= a * f;
    }
}

impl FeedbackLaw {
    /// The task-space force of eq. 2, `F = k Δx + ζ_1 √k Δx-dot - v_n` (N); the torque is then
    /// `u = -C q-dot - J^T F`.
    #[inline]
    pub fn task_force(
        &self,
        dx: Vector3<f64>,
        dx_dot: Vector3<f64>,
        v: Vector3<f64>,
    ) -> Vector3<f64> {
        let g = &self.gains;
        g.k * dx + g.zeta1 * g.k.sqrt() * dx_dot - v
    }

    /// The joint torques u (N m) of eq. 2 into `u`, after forward kinematics at the current q
    /// (for J), given the errors and the feedforward v_n(t) (N). Allocation-free.
    #[inline]
    pub fn torque(
        &self,
        ws: &RobotData,
        qdot: &[f64],
        dx: Vector3<f64>,
        dx_dot: Vector3<f64>,
        v: Vector3<f64>,
        u: &mut [f64],
    ) {
        let f = self.task_force(dx, dx_dot, v);
        let m = ws.task_dim();
        for i in 0..qdot.len() {
            let jt_f: f64 = (0..m).map(|r| ws.task_jacobian(r, i) * f[r]).sum();
            u[i] = -self.damping[i] * qdot[i] - jt_f;
        }
    }
}

/// The whole command of a controller at one reading (q, q-dot): forward kinematics, eq. 2's torque,
/// with contact eq. 26's pressing term `-A^T (λ_d - σ_n)` (`contact` = the paper and λ_d), the
/// gravity torques g(q) when the law compensates gravity, then the actuators' saturation ±`effort`.
/// Returns the task position and velocity at the reading. What the simulator's digital controller
/// holds and what [`Controller`](crate::online::controller::Controller) computes each tick; `a` and
/// `gravity` are scratch of one entry per joint. Allocation-free.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn command(
    robot: &Robot,
    ws: &mut RobotData,
    law: &FeedbackLaw,
    contact: Option<(&PointOnPlane, f64)>,
    effort: Option<&JointVector>,
    desired: (Vector3<f64>, Vector3<f64>),
    (q, qdot): (&[f64], &[f64]),
    (v, sigma): (Vector3<f64>, f64),
    (a, gravity): (&mut [f64], &mut [f64]),
    u: &mut [f64],
) -> (Vector3<f64>, Vector3<f64>) {
    kinematics::forward_kinematics(robot, ws, q);
    let (x, xdot) = (ws.task_position(), ws.task_velocity(qdot));
    law.torque(ws, qdot, x - desired.0, xdot - desired.1, v, u);
    if let Some((paper, lambda_d)) = contact {
        paper.gradient(ws, a);
        add_force_terms(u, a, lambda_d, sigma);
    }
    if law.gravity_compensation {
        let zero = jvec::JointVector::zeros(q.len());
        dynamics::inverse_dynamics_into(robot, ws, &zero, None, true, gravity);
        for (u, g) in u.iter_mut().zip(gravity.iter()) {
            *u += g;
        }
    }
    if let Some(limit) = effort {
        for (u, l) in u.iter_mut().zip(limit.iter()) {
            *u = u.clamp(-l, *l);
        }
    }
    (x, xdot)
}
