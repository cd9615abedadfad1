//! The fused planar kernel: a chain whose joints all turn about world z
//! ([`Robot::is_planar_z`](crate::model::Robot::is_planar_z)), free (no contact), without
//! gravity compensation (gravity has no part in the plane, so g(q) = 0 there anyway).

use super::{Evaluate, Plant};
use crate::control::FeedbackLaw;
use crate::dynamics::DynamicsError;
use crate::linalg;
use crate::model::Robot;
use crate::sim::{SolveError, Stage, TaskSample};
use nalgebra::Vector3;

/// The planar kernel for N joints.
pub(in crate::sim) struct Planar<const N: usize>;

impl<const N: usize> Evaluate for Planar<N> {
    #[inline(always)]
    fn evaluate(
        plant: &mut Plant,
        st: &Stage,
        u: &mut [f64],
        qddot: &mut [f64],
    ) -> Result<TaskSample, SolveError> {
        evaluate::<N>(&plant.robot, &plant.law, st, u, qddot)
    }
}

/// The closed loop for a planar chain of N joints without contact, fused into one pass over
/// stack arrays: kinematics (x, J), the feedback law (eq. 2), the bias torques (RNEA at
/// q-ddot = 0, scalar about z), H (CRBA), its LDL^T factor and q-ddot. The same algorithms as
/// [`crate::dynamics`]'s planar path, checked against the modular path (`tests/kernels.rs`).
/// Leaves the workspace untouched.
#[allow(clippy::needless_range_loop)]
#[inline]
fn evaluate<const N: usize>(
    robot: &Robot,
    law: &FeedbackLaw,
    st: &Stage,
    u: &mut [f64],
    qddot: &mut [f64],
) -> Result<TaskSample, SolveError> {
    let ((x_d, xdot_d), q, qdot, v) = (st.desired, st.q, st.qdot, st.v);
    // slices of the known length N: the loops below need no bounds checks
    let joints = &robot.joints()[..N];
    let links = &robot.links()[..N];
    let damping = &law.damping[..N];
    let (q, qdot, u, qddot) = (&q[..N], &qdot[..N], &mut u[..N], &mut qddot[..N]);
    // kinematics: joint positions p, centres of mass c, the tool, J
    let (mut px, mut py) = ([0.0; N], [0.0; N]);
    let (mut cx, mut cy) = ([0.0; N], [0.0; N]);
    let (mut c_prev, mut s_prev, mut theta) = (1.0, 0.0, 0.0);
    let (mut x_prev, mut y_prev) = (0.0, 0.0);
    for i in 0..N {
        let o = &joints[i].origin;
        px[i] = x_prev + c_prev * o.x - s_prev * o.y;
        py[i] = y_prev + s_prev * o.x + c_prev * o.y;
        theta += q[i];
        let (s, c) = crate::trig::sin_cos(theta);
        let com = &links[i].com;
        cx[i] = px[i] + c * com.x - s * com.y;
        cy[i] = py[i] + s * com.x + c * com.y;
        (c_prev, s_prev, x_prev, y_prev) = (c, s, px[i], py[i]);
    }
    let tool = robot.tool();
    let tx = x_prev + c_prev * tool.x - s_prev * tool.y;
    let ty = y_prev + s_prev * tool.x + c_prev * tool.y;
    let (mut jx, mut jy) = ([0.0; N], [0.0; N]);
    let (mut vx, mut vy) = (0.0, 0.0);
    for i in 0..N {
        jx[i] = -(ty - py[i]);
        jy[i] = tx - px[i];
        vx += jx[i] * qdot[i];
        vy += jy[i] * qdot[i];
    }
    let (x, xdot) = (Vector3::new(tx, ty, 0.0), Vector3::new(vx, vy, 0.0));
    // feedback law (eq. 2), or the torque given
    if let Some(input) = st.input {
        u.copy_from_slice(&input[..N]);
    } else {
        let f = law.task_force(x - x_d, xdot - xdot_d, v);
        for i in 0..N {
            u[i] = -damping[i] * qdot[i] - (jx[i] * f.x + jy[i] * f.y);
        }
    }
    // bias torques at q-ddot = 0: forward accelerations, backward moments about each joint
    let (mut fx, mut fy) = ([0.0; N], [0.0; N]);
    let (mut omega, mut ax, mut ay) = (0.0, 0.0, 0.0);
    for i in 0..N {
        let (dx, dy) = if i == 0 {
            (0.0, 0.0)
        } else {
            (px[i] - px[i - 1], py[i] - py[i - 1])
        };
        ax -= omega * omega * dx;
        ay -= omega * omega * dy;
        omega += qdot[i];
        let (rx, ry) = (cx[i] - px[i], cy[i] - py[i]);
        let m = links[i].mass;
        fx[i] = m * (ax - omega * omega * rx);
        fy[i] = m * (ay - omega * omega * ry);
    }
    let (mut fsx, mut fsy, mut moment) = (0.0, 0.0, 0.0);
    for i in (0..N).rev() {
        let (rx, ry) = (cx[i] - px[i], cy[i] - py[i]);
        let (dx, dy) = if i + 1 < N {
            (px[i + 1] - px[i], py[i + 1] - py[i])
        } else {
            (0.0, 0.0)
        };
        moment += rx * fy[i] - ry * fx[i] + dx * fsy - dy * fsx;
        fsx += fx[i];
        fsy += fy[i];
        qddot[i] = u[i] - moment;
    }
    // H by composite bodies about the origin (as dynamics::planar::mass_matrix)
    let mut mass = [[0.0; N]; N];
    let (mut m_c, mut sx, mut sy, mut i_o) = (0.0, 0.0, 0.0, 0.0);
    for i in (0..N).rev() {
        let l = &links[i];
        m_c += l.mass;
        sx += l.mass * cx[i];
        sy += l.mass * cy[i];
        i_o += l.inertia[(2, 2)] + l.mass * (cx[i] * cx[i] + cy[i] * cy[i]);
        let (wx, wy) = (py[i], -px[i]);
        let nn = i_o + (sx * wy - sy * wx);
        let (gx, gy) = (m_c * wx - sy, m_c * wy + sx);
        for j in 0..=i {
            mass[i][j] = nn + py[j] * gx - px[j] * gy;
        }
    }
    // q-ddot = H^-1 (u - h) by LDL^T
    if !linalg::ldlt(&mut mass) {
        return Err(DynamicsError::SingularInertia.into());
    }
    linalg::ldlt_solve(&mass, qddot);
    Ok(TaskSample {
        x,
        xdot,
        x_d,
        xdot_d,
        contact: None,
        min_joint_height: f64::INFINITY,
    })
}
