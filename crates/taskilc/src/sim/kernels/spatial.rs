//! The fused spatial kernel: any chain of 1 to 7 joints, free or held on any plane, with or
//! without gravity compensation.

use super::Evaluate;
use crate::control::{self, FeedbackLaw};
use crate::dynamics::constraint::{self, ConstraintRow};
use crate::dynamics::{self, DynamicsError};
use crate::kinematics;
use crate::math::linalg;
use crate::model::Robot;
use crate::sim::stage::ClosedLoop;
use crate::sim::stage::{Contact, SolveError, Stage, TaskSample};

/// The spatial kernel for N joints.
pub(in crate::sim) struct Spatial<const N: usize>;

impl<const N: usize> Evaluate for Spatial<N> {
    const JOINTS: usize = N;
    #[inline(always)]
    fn evaluate(
        arm: &mut ClosedLoop,
        st: &Stage,
        u: &mut [f64],
        qddot: &mut [f64],
    ) -> Result<TaskSample, SolveError> {
        evaluate::<N>(&arm.robot, &arm.law, arm.contact.as_ref(), st, u, qddot)
    }
}

/// The closed loop for a spatial chain of N joints, fused into one pass over stack arrays:
/// kinematics (with the coordinate-axis and diagonal-inertia shortcuts), the feedback law of eq. 2
/// and the contact terms of eq. 26, the bias torques (RNEA at q-ddot = 0, whose forward pass also
/// gives J-dot q-dot), H (CRBA, the joints' armature on its diagonal), LDL^T, q-ddot (the
/// joints' own damping included), and the constraint force (eq. 24). The same
/// algorithms as [`crate::kinematics`], [`crate::dynamics`] and [`crate::dynamics::constraint`],
/// checked against them in the tests. Leaves the robot data untouched.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn evaluate<const N: usize>(
    robot: &Robot,
    law: &FeedbackLaw,
    contact: Option<&Contact>,
    st: &Stage,
    u: &mut [f64],
    qddot: &mut [f64],
) -> Result<TaskSample, SolveError> {
    let ((x_d, xdot_d), q, qdot, v) = (st.desired, st.q, st.qdot, st.v);
    let (sigma, torque_out) = (st.sigma, st.torque_out);
    use nalgebra::{Matrix3, Vector3};
    let joints = robot.joints();
    let links = robot.links();
    let hints = robot.hints();
    let (q, qdot, u, qddot) = (&q[..N], &qdot[..N], &mut u[..N], &mut qddot[..N]);
    // kinematics
    let mut p = [Vector3::zeros(); N];
    let mut z = [Vector3::zeros(); N];
    let mut c = [Vector3::zeros(); N];
    let mut inertia = [Matrix3::zeros(); N];
    let mut r_parent = Matrix3::identity();
    let mut p_parent = Vector3::zeros();
    // every joint's sine and cosine at once, in lanes
    let mut turn = [0.0; N];
    for i in 0..N {
        turn[i] = kinematics::joint_turn(&hints[i], q[i]);
    }
    let (sin, cos) = crate::math::trig::sin_cos_padded(turn);
    for i in 0..N {
        let (joint, hint, link) = (&joints[i], &hints[i], &links[i]);
        let pose = kinematics::place_link_turned(
            &r_parent,
            &p_parent,
            joint,
            hint,
            link,
            (sin[i], cos[i]),
        );
        (p[i], z[i], c[i], inertia[i]) = (pose.p, pose.z, pose.c, pose.inertia);
        r_parent = pose.rot;
        p_parent = pose.p;
    }
    let tool = p_parent + r_parent * robot.tool();
    let task = robot.task();
    let mut jac = [Vector3::zeros(); N];
    let mut tool_velocity = Vector3::zeros();
    for i in 0..N {
        jac[i] = z[i].cross(&(tool - p[i]));
        tool_velocity += jac[i] * qdot[i];
    }
    let (x, xdot) = (task.select(&tool), task.select(&tool_velocity));
    // feedback law (eq. 2) and the commanded pressing force (eq. 26), or the torque given
    let mut a = [0.0; N];
    if let Some(ct) = contact {
        // A = ∂φ/∂q = n · J_i
        for i in 0..N {
            a[i] = ct.constraint.normal.dot(&jac[i]);
        }
    }
    if let Some(input) = st.input {
        u.copy_from_slice(&input[..N]);
    } else {
        let f = law.task_force(x - x_d, xdot - xdot_d, v);
        let coords = task.coords();
        for i in 0..N {
            let jt_f: f64 = (0..coords.len()).map(|r| jac[i][coords[r]] * f[r]).sum();
            u[i] = -law.damping[i] * qdot[i] - jt_f;
        }
        if let Some(ct) = contact {
            control::add_force_terms(u, &a, ct.lambda_d, sigma);
        }
    }
    // bias torques at q-ddot = 0; + g(q) of eq. 26 cancels gravity, so it is left out then
    let a_base = if law.gravity_compensation {
        Vector3::zeros()
    } else {
        -robot.gravity()
    };
    let mut force = [Vector3::zeros(); N];
    let mut moment = [Vector3::zeros(); N];
    let (mut omega, mut alpha, mut a_p) = (Vector3::zeros(), Vector3::zeros(), a_base);
    for i in 0..N {
        let d = if i == 0 {
            Vector3::zeros()
        } else {
            p[i] - p[i - 1]
        };
        a_p += alpha.cross(&d) + omega.cross(&omega.cross(&d));
        let w = z[i] * qdot[i];
        alpha += omega.cross(&w);
        omega += w;
        let r = c[i] - p[i];
        let a_c = a_p + alpha.cross(&r) + omega.cross(&omega.cross(&r));
        force[i] = links[i].mass * a_c;
        moment[i] = inertia[i] * alpha + omega.cross(&(inertia[i] * omega));
    }
    // the same forward pass carried to the tool is J-dot q-dot (less the base acceleration)
    let rt = tool - p[N - 1];
    let jdot_qdot = a_p + alpha.cross(&rt) + omega.cross(&omega.cross(&rt)) - a_base;
    let (mut f_next, mut n_next) = (Vector3::zeros(), Vector3::zeros());
    for i in (0..N).rev() {
        let r = c[i] - p[i];
        let d = if i + 1 < N {
            p[i + 1] - p[i]
        } else {
            Vector3::zeros()
        };
        n_next = moment[i] + r.cross(&force[i]) + n_next + d.cross(&f_next);
        f_next += force[i];
        qddot[i] = u[i] - z[i].dot(&n_next);
    }
    // the joints' own damping and armature (dynamics::forward_dynamics_with)
    let extras = robot.has_joint_terms();
    if extras {
        let damping = robot.joint_damping();
        for i in 0..N {
            qddot[i] -= damping[i] * qdot[i];
        }
    }
    // H by composite bodies about the origin (as dynamics::mass_matrix)
    let mut twist = [Vector3::zeros(); N];
    for j in 0..N {
        twist[j] = p[j].cross(&z[j]);
    }
    let mut mass = [[0.0; N]; N];
    let (mut m_c, mut s_c, mut i_c) = (0.0, Vector3::zeros(), Matrix3::zeros());
    for i in (0..N).rev() {
        let m = links[i].mass;
        m_c += m;
        s_c += m * c[i];
        i_c += inertia[i] + dynamics::parallel_axis(m, &c[i]);
        let nn = i_c * z[i] + s_c.cross(&twist[i]);
        let fi = m_c * twist[i] - s_c.cross(&z[i]);
        for j in 0..=i {
            mass[i][j] = z[j].dot(&nn) + twist[j].dot(&fi);
        }
    }
    if extras {
        let armature = robot.armature();
        for i in 0..N {
            mass[i][i] += armature[i];
        }
    }
    // q-ddot = H^-1 (u - h) by LDL^T
    if !linalg::ldlt(&mut mass) {
        return Err(DynamicsError::SingularInertia.into());
    }
    linalg::ldlt_solve(&mass, qddot);
    // the constraint force (eq. 24) by the Schur complement
    let mut state = None;
    let mut min_joint_height = f64::INFINITY;
    if let Some(ct) = contact {
        let cn = &ct.constraint;
        let phi = cn.normal.dot(&tool) - cn.offset;
        let row = ConstraintRow {
            a: &a,
            phi,
            accel_bias: cn.normal.dot(&jdot_qdot),
        };
        let mut y = [0.0; N];
        state = Some(constraint::constraint_force(
            &mass,
            &row,
            &ct.stabilization,
            qdot,
            qddot,
            &mut y,
        )?);
        if torque_out {
            min_joint_height = p
                .iter()
                .skip(1)
                .map(|p| cn.normal.dot(p) - cn.offset)
                .fold(f64::INFINITY, f64::min);
        }
    }
    // the applied torque includes g(q): a gravity-only pass (at rest every link accelerates
    // at -g), for the record
    if torque_out && law.gravity_compensation {
        let gvec = -robot.gravity();
        let (mut f_next, mut n_next) = (Vector3::zeros(), Vector3::zeros());
        for i in (0..N).rev() {
            let fi = links[i].mass * gvec;
            let r = c[i] - p[i];
            let d = if i + 1 < N {
                p[i + 1] - p[i]
            } else {
                Vector3::zeros()
            };
            n_next = r.cross(&fi) + n_next + d.cross(&f_next);
            f_next += fi;
            u[i] += z[i].dot(&n_next);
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
