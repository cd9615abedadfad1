//! The modular kernel: one closed-loop evaluation through the library's modules, for any robot,
//! contact and feedback law. The fused kernels are checked against it.

use super::Evaluate;
use crate::control;
use crate::dynamics;
use crate::dynamics::constraint;
use crate::kinematics;
use crate::sim::stage::ClosedLoop;
use crate::sim::stage::{SolveError, Stage, TaskSample};

/// Kinematics ([`kinematics::forward_kinematics`]), the feedback law
/// ([`FeedbackLaw::torque`](crate::control::FeedbackLaw::torque)), forward dynamics
/// ([`dynamics::forward_dynamics_with`]), the constraint force
/// ([`constraint::constrained_accelerations`]), all through the robot data.
pub(in crate::sim) struct Modular;

impl Evaluate for Modular {
    /// One evaluation of the closed loop at state (q, q-dot) with the desired motion
    /// `(x_d, x_d-dot)`, feedforward v and σ: kinematics -> feedback law (eq. 2, plus the terms
    /// of eq. 26 with contact) -> forward dynamics (eq. 1) -> constraint force (eq. 24). Writes
    /// q-ddot, and u if `torque_out` (the torque actually applied, gravity compensation
    /// included).
    ///
    /// With gravity compensation, u contains +g(q) and h contains g(q): they cancel in
    /// `H q-ddot = u - h`, so the dynamics are solved without gravity on either side and g(q) is
    /// computed only when the applied torque is wanted (the recorded samples).
    #[inline(always)]
    fn evaluate(
        arm: &mut ClosedLoop,
        st: &Stage,
        u: &mut [f64],
        qddot: &mut [f64],
    ) -> Result<TaskSample, SolveError> {
        let ClosedLoop {
            robot,
            ws,
            law,
            contact,
            pressing,
            solve: sv,
            effort,
        } = arm;
        let contact = contact.as_ref();
        let (x_d, xdot_d) = st.desired;
        let (q, qdot, v, sigma, torque_out) = (st.q, st.qdot, st.v, st.sigma, st.torque_out);
        // kinematics: x, J, x-dot = J q-dot
        kinematics::forward_kinematics(robot, ws, q);
        let x = ws.task_position();
        let xdot = ws.task_velocity(qdot);
        // how close the joints come to the paper (joint 1 stands on it at the base)
        let min_joint_height = match contact {
            Some(c) if torque_out => {
                ws.p.iter()
                    .skip(1)
                    .map(|p| c.constraint.normal.dot(p) - c.constraint.offset)
                    .fold(f64::INFINITY, f64::min)
            }
            _ => f64::INFINITY,
        };
        // feedback law (eq. 2), and the commanded pressing force (eq. 26), or the torque given
        if let Some(input) = st.input {
            u.copy_from_slice(input);
        } else {
            law.torque(ws, qdot, x - x_d, xdot - xdot_d, v, u);
            if let Some(c) = contact.or(pressing.as_ref()) {
                c.constraint.gradient(ws, &mut sv.a);
                control::add_force_terms(u, &sv.a, c.lambda_d, sigma);
            }
        }
        // saturated actuators: the applied torque, + g(q) of eq. 26 included, is clamped, and
        // the dynamics then see gravity in full
        if let Some(limit) = effort {
            if law.gravity_compensation {
                dynamics::inverse_dynamics_into(robot, ws, &sv.zero, None, true, &mut sv.gravity);
                for (u, g) in u.iter_mut().zip(sv.gravity.iter()) {
                    *u += g;
                }
            }
            for (u, l) in u.iter_mut().zip(limit.iter()) {
                *u = u.clamp(-l, *l);
            }
        }
        // dynamics (eq. 1), then the constraint force (eq. 24); + g(q) of eq. 26 cancels gravity
        let with_gravity = !law.gravity_compensation || effort.is_some();
        dynamics::forward_dynamics_with(robot, ws, qdot, u, qddot, with_gravity)?;
        let state = match contact {
            Some(c) => Some(constraint::constrained_accelerations(
                &c.constraint,
                &c.stabilization,
                ws,
                qdot,
                qddot,
                &mut sv.a,
                &mut sv.y,
            )?),
            None => None,
        };
        if torque_out && law.gravity_compensation && effort.is_none() {
            dynamics::inverse_dynamics_into(robot, ws, &sv.zero, None, true, &mut sv.gravity);
            for (u, g) in u.iter_mut().zip(sv.gravity.iter()) {
                *u += g;
            }
        }
        Ok(TaskSample {
            x,
            xdot,
            x_d,
            xdot_d,
            contact: state,
            min_joint_height,
        })
    }
}
