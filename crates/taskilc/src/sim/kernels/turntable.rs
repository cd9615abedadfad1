//! The fused turntable kernel: a turntable carrying a planar chain
//! ([`Robot::is_turntable`]), the hand-writing robot's shape, free or held on a horizontal
//! plane, with or without gravity compensation.

use super::Evaluate;
use crate::control::{self, FeedbackLaw};
use crate::dynamics::DynamicsError;
use crate::dynamics::constraint::{self, ConstraintRow};
use crate::math::linalg;
use crate::model::Robot;
use crate::sim::stage::ClosedLoop;
use crate::sim::stage::{Contact, SolveError, Stage, TaskSample};
use nalgebra::Vector3;

/// The turntable kernel for a planar chain of M joints (M + 1 in all).
pub(in crate::sim) struct Turntable<const M: usize>;

impl<const M: usize> Evaluate for Turntable<M> {
    const JOINTS: usize = M + 1;
    #[inline(always)]
    fn evaluate(
        arm: &mut ClosedLoop,
        st: &Stage,
        u: &mut [f64],
        qddot: &mut [f64],
    ) -> Result<TaskSample, SolveError> {
        evaluate::<M>(&arm.robot, &arm.law, arm.contact.as_ref(), st, u, qddot)
    }
}

/// (sin, cos) of the turntable's angle and of the links' M angles in the plane, all at once in
/// lanes (`sin_cos_lanes`, bit for bit `sin_cos`): four lanes for up to three planar joints,
/// eight beyond.
#[inline(always)]
fn sin_cos_all<const M: usize>(turn: f64, angles: [f64; M]) -> ((f64, f64), [f64; M], [f64; M]) {
    #[inline(always)]
    fn lanes<const L: usize, const M: usize>(
        turn: f64,
        angles: [f64; M],
    ) -> ((f64, f64), [f64; M], [f64; M]) {
        let mut x = [0.0; L];
        x[0] = turn;
        x[1..=M].copy_from_slice(&angles);
        let (s, c) = crate::math::trig::sin_cos_lanes(x);
        let (sin, cos) = (
            std::array::from_fn(|a| s[a + 1]),
            std::array::from_fn(|a| c[a + 1]),
        );
        ((s[0], c[0]), sin, cos)
    }
    if M < 4 {
        lanes::<4, M>(turn, angles)
    } else {
        lanes::<8, M>(turn, angles)
    }
}

/// The closed loop for a turntable carrying a planar chain of M joints ([`Robot::is_turntable`]),
/// the hand-writing robot's shape, in planar arithmetic. With the arm's vertical plane
/// described by (ρ, h), horizontal distance from the vertical axis and height, and link a's
/// angle Θ_a = Σ_{b<=a} s_b θ_b in that plane (s_b = ±1 from the axis sign), the kinetic energy
/// has no cross terms between the turntable and the plane:
///
/// `T = 1/2 H_11(θ) q-dot_1² + 1/2 θ-dot^T H_p(θ) θ-dot`,
/// `H_11 = I_zz,1 + m_1 ρ_c1² + Σ_a (m_a ρ_ca² + I_xx,a sin² Θ_a + I_zz,a cos² Θ_a)`,
///
/// H_p the planar inertia matrix of the chain with I_yy about its axes. Lagrange's equations
/// then give `H_11 q-ddot_1 + (Σ_b ∂H_11/∂θ_b θ-dot_b) q-dot_1 = τ_1` and
/// `H_p θ-ddot + c_p + g_p - 1/2 ∂H_11/∂θ q-dot_1² = τ_p`, with c_p, g_p from a planar RNEA and
/// `∂H_11/∂θ_b = Σ_{a>=b} 2 m_a ρ_ca ∂ρ_ca/∂θ_b + 2 (I_xx,a - I_zz,a) sin Θ_a cos Θ_a s_b`,
/// `∂ρ/∂θ_b = -s_b (h - h_b)`. Checked against the modular path over whole trials
/// (`tests/kernels.rs`).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn evaluate<const M: usize>(
    robot: &Robot,
    law: &FeedbackLaw,
    contact: Option<&Contact>,
    st: &Stage,
    u: &mut [f64],
    qddot: &mut [f64],
) -> Result<TaskSample, SolveError> {
    let ((x_d, xdot_d), q, qdot, v) = (st.desired, st.q, st.qdot, st.v);
    let (sigma, torque_out) = (st.sigma, st.torque_out);
    let joints = robot.joints();
    let links = robot.links();
    let hints = robot.hints();
    let (w1, th, thd) = (qdot[0], &q[1..=M], &qdot[1..=M]);
    // the planar chain in (ρ, h): joint positions P, centres of mass C, the tool
    let mut sgn = [0.0; M];
    let (mut pr, mut ph, mut cr, mut ch) = ([0.0; M], [0.0; M], [0.0; M], [0.0; M]);
    // the links' angles in the plane, and their sines and cosines all at once (in lanes)
    let (mut angles, mut angle) = ([0.0; M], 0.0);
    for a in 0..M {
        sgn[a] = -hints[a + 1].axis.map_or(1.0, |(_, s)| s);
        angle += sgn[a] * th[a];
        angles[a] = angle;
    }
    let ((s1, c1), sin_angle, cos_angle) = sin_cos_all(q[0], angles);
    let (mut c_prev, mut s_prev) = (1.0, 0.0);
    let (mut r_prev, mut h_prev) = (0.0, joints[0].origin.z);
    for a in 0..M {
        let (j, link) = (&joints[a + 1], &links[a + 1]);
        let o = &j.origin;
        pr[a] = r_prev + c_prev * o.x - s_prev * o.z;
        ph[a] = h_prev + s_prev * o.x + c_prev * o.z;
        let (s, c) = (sin_angle[a], cos_angle[a]);
        cr[a] = pr[a] + c * link.com.x - s * link.com.z;
        ch[a] = ph[a] + s * link.com.x + c * link.com.z;
        (c_prev, s_prev, r_prev, h_prev) = (c, s, pr[a], ph[a]);
    }
    let tool = robot.tool();
    let rt = r_prev + c_prev * tool.x - s_prev * tool.z;
    let ht = h_prev + s_prev * tool.x + c_prev * tool.z;
    // task Jacobian (world x, y) and the contact gradient A = ∂h_t/∂q
    let (mut drt, mut dht) = ([0.0; M], [0.0; M]);
    for b in 0..M {
        drt[b] = -sgn[b] * (ht - ph[b]);
        dht[b] = sgn[b] * (rt - pr[b]);
    }
    let x = Vector3::new(rt * c1, rt * s1, 0.0);
    let rt_dot: f64 = (0..M).map(|b| drt[b] * thd[b]).sum();
    let xdot = Vector3::new(-rt * s1 * w1 + rt_dot * c1, rt * c1 * w1 + rt_dot * s1, 0.0);
    // feedback law (eq. 2) and the commanded pressing force (eq. 26), or the torque given
    if let Some(input) = st.input {
        u[..=M].copy_from_slice(&input[..=M]);
    } else {
        let f = law.task_force(x - x_d, xdot - xdot_d, v);
        u[0] = -law.damping[0] * w1 - rt * (-s1 * f.x + c1 * f.y);
        let f_radial = c1 * f.x + s1 * f.y;
        for b in 0..M {
            u[b + 1] = -law.damping[b + 1] * thd[b] - drt[b] * f_radial;
        }
        if let Some(ct) = contact {
            // A = ∂h_t/∂q: nothing on the turntable, dht on the planar chain
            control::add_force_terms(&mut u[1..=M], &dht, ct.lambda_d, sigma);
        }
    }
    // planar bias torques at θ-ddot = 0 (α = 0): forward accelerations, backward moments
    let gravity = if law.gravity_compensation {
        0.0
    } else {
        -robot.gravity().z
    };
    let (mut fr, mut fh) = ([0.0; M], [0.0; M]);
    let (mut om, mut ar, mut ah) = (0.0, 0.0, gravity);
    for a in 0..M {
        if a > 0 {
            ar -= om * om * (pr[a] - pr[a - 1]);
            ah -= om * om * (ph[a] - ph[a - 1]);
        }
        om += sgn[a] * thd[a];
        let m = links[a + 1].mass;
        fr[a] = m * (ar - om * om * (cr[a] - pr[a]));
        fh[a] = m * (ah - om * om * (ch[a] - ph[a]));
    }
    // the tool's vertical acceleration at θ-ddot = 0, without gravity: A-dot q-dot
    let tool_vert_acc = ah - om * om * (ht - ph[M - 1]) - gravity;
    // ∂H_11/∂θ_b and H_11
    let l1 = &links[0];
    let mut mass_11 = l1.inertia[(2, 2)] + l1.mass * (l1.com.x * l1.com.x + l1.com.y * l1.com.y);
    let mut dmass_11 = [0.0; M];
    for a in 0..M {
        let l = &links[a + 1];
        let (ixx, izz) = (l.inertia[(0, 0)], l.inertia[(2, 2)]);
        mass_11 += l.mass * cr[a] * cr[a]
            + ixx * sin_angle[a] * sin_angle[a]
            + izz * cos_angle[a] * cos_angle[a];
        let rot = 2.0 * (ixx - izz) * sin_angle[a] * cos_angle[a];
        for b in 0..=a {
            dmass_11[b] += 2.0 * l.mass * cr[a] * (-sgn[b] * (ch[a] - ph[b])) + rot * sgn[b];
        }
    }
    let (mut fsr, mut fsh, mut moment) = (0.0, 0.0, 0.0);
    let mut tp = [0.0; M];
    for a in (0..M).rev() {
        let (rr, rh) = (cr[a] - pr[a], ch[a] - ph[a]);
        let (dr, dh) = if a + 1 < M {
            (pr[a + 1] - pr[a], ph[a + 1] - ph[a])
        } else {
            (0.0, 0.0)
        };
        moment += rr * fh[a] - rh * fr[a] + dr * fsh - dh * fsr;
        fsr += fr[a];
        fsh += fh[a];
        tp[a] = u[a + 1] - (sgn[a] * moment - 0.5 * dmass_11[a] * w1 * w1);
    }
    let turn_bias: f64 = (0..M).map(|b| dmass_11[b] * thd[b]).sum::<f64>() * w1;
    qddot[0] = (u[0] - turn_bias) / mass_11;
    // H_p by composite bodies about the plane's origin, with I_yy about the axes
    let mut mass_p = [[0.0; M]; M];
    let (mut m_c, mut sr, mut sh, mut i_o) = (0.0, 0.0, 0.0, 0.0);
    for a in (0..M).rev() {
        let l = &links[a + 1];
        m_c += l.mass;
        sr += l.mass * cr[a];
        sh += l.mass * ch[a];
        i_o += l.inertia[(1, 1)] + l.mass * (cr[a] * cr[a] + ch[a] * ch[a]);
        let (wr, wh) = (ph[a], -pr[a]);
        let nn = i_o + (sr * wh - sh * wr);
        let (gr, gh) = (m_c * wr - sh, m_c * wh + sr);
        for b in 0..=a {
            mass_p[a][b] = sgn[a] * sgn[b] * (nn + ph[b] * gr - pr[b] * gh);
        }
    }
    // θ-ddot = H_p^-1 (τ_p - c_p - g_p + 1/2 ∂H_11/∂θ q-dot_1²) by LDL^T
    if !linalg::ldlt(&mut mass_p) {
        return Err(DynamicsError::SingularInertia.into());
    }
    linalg::ldlt_solve(&mass_p, &mut tp);
    // the constraint force (eq. 24), on the planar part only (A_1 = 0)
    let mut state = None;
    let mut min_joint_height = f64::INFINITY;
    if let Some(ct) = contact {
        let row = ConstraintRow {
            a: &dht,
            phi: ht - ct.constraint.offset,
            accel_bias: tool_vert_acc,
        };
        let mut y = [0.0; M];
        state = Some(constraint::constraint_force(
            &mass_p,
            &row,
            &ct.stabilization,
            thd,
            &mut tp,
            &mut y,
        )?);
        if torque_out {
            min_joint_height = ph
                .iter()
                .fold(f64::INFINITY, |m, h| m.min(h - ct.constraint.offset));
        }
    }
    qddot[1..=M].copy_from_slice(&tp);
    // the applied torque includes g(q) (gravity compensation), for the record
    if torque_out && law.gravity_compensation {
        let gz = -robot.gravity().z;
        let mut moment = 0.0;
        let mut mass_out = 0.0;
        for a in (0..M).rev() {
            let m = links[a + 1].mass;
            let dr = if a + 1 < M { pr[a + 1] - pr[a] } else { 0.0 };
            moment += (cr[a] - pr[a]) * m * gz + dr * mass_out * gz;
            mass_out += m;
            u[a + 1] += sgn[a] * moment;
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
