//! Dynamics of the free chain: H(q) by the composite-rigid-body algorithm, bias torques
//! h(q, q-dot) = (1/2 H-dot + S) q-dot + g(q) by recursive Newton-Euler, and forward dynamics
//! H q-ddot = tau - h - D q-dot (eq. 1).
//!
//! A robot's joint armature ([`Robot::armature`]) is part of H (its diagonal); its joint
//! damping D ([`Robot::joint_damping`]) is a passive torque of the plant, kept out of the bias
//! torques (as MuJoCo keeps `qfrc_passive` out of `qfrc_bias`) and applied by the forward
//! dynamics.
//!
//! All quantities are in the world frame (see [`crate::model`]); each function expects
//! [`forward_kinematics`](crate::kinematics::forward_kinematics) to have been run on `ws` at the
//! same q.
//!
//! References: \[1\] R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008 (RNEA
//! section 5.3, CRBA section 6.2). \[2\] J. J. Craig, *Introduction to Robotics*, 3rd ed., section
//! 6.5 (Newton-Euler in vector form).

pub mod constraint;

use crate::kinematics::RobotData;
use crate::math::linalg;
use crate::model::JointVector;
use crate::model::Robot;
use nalgebra::Vector3;

/// Forward dynamics failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// H(q) is not numerically positive definite (a degenerate inertia distribution).
    #[error("the inertia matrix H(q) is not positive definite")]
    SingularInertia,
}

/// Recursive Newton-Euler inverse dynamics: the torques that give joint accelerations `qddot`
/// at velocities `qdot`, with gravity if `with_gravity` (\[1\] section 5.3, \[2\] section 6.5).
///
/// Forward pass (base at rest, accelerating at `-g` to include gravity):
/// `ω_i = ω_{i-1} + z_i qd_i`, `α_i = α_{i-1} + z_i qdd_i + ω_{i-1} × z_i qd_i`,
/// `a_{p_i} = a_{p_{i-1}} + α_{i-1} × d_i + ω_{i-1} × (ω_{i-1} × d_i)`,
/// `a_{c_i} = a_{p_i} + α_i × r_i + ω_i × (ω_i × r_i)` with `r_i = c_i - p_i`;
/// `f_i = m_i a_{c_i}`, `n_i = I_i α_i + ω_i × I_i ω_i`.
/// Backward pass: `F_i = f_i + F_{i+1}`,
/// `N_i = n_i + r_i × f_i + N_{i+1} + (p_{i+1} - p_i) × F_{i+1}`, `tau_i = z_i · N_i`,
/// plus `a_i qdd_i` of the joint's armature. The joint damping's torque is not included.
pub fn inverse_dynamics(
    robot: &Robot,
    ws: &mut RobotData,
    qdot: &[f64],
    qddot: Option<&[f64]>,
    with_gravity: bool,
) -> JointVector {
    let mut tau = JointVector::zeros(ws.n);
    inverse_dynamics_into(robot, ws, qdot, qddot, with_gravity, &mut tau);
    tau
}

/// [`inverse_dynamics`] writing the torques into `tau` (one entry per joint).
pub fn inverse_dynamics_into(
    robot: &Robot,
    ws: &mut RobotData,
    qdot: &[f64],
    qddot: Option<&[f64]>,
    with_gravity: bool,
    tau: &mut [f64],
) {
    if robot.is_planar_z() {
        planar::inverse_dynamics(robot, ws, qdot, qddot, tau);
    } else {
        spatial_inverse_dynamics(robot, ws, qdot, qddot, with_gravity, tau);
    }
    if let Some(qddot) = qddot {
        for ((t, a), w) in tau.iter_mut().zip(robot.armature()).zip(qddot) {
            *t += a * w;
        }
    }
}

/// [`inverse_dynamics_into`] of the rigid bodies, for any chain.
fn spatial_inverse_dynamics(
    robot: &Robot,
    ws: &mut RobotData,
    qdot: &[f64],
    qddot: Option<&[f64]>,
    with_gravity: bool,
    tau: &mut [f64],
) {
    let n = ws.n;
    let links = robot.links();
    let mut omega = Vector3::zeros();
    let mut alpha = Vector3::zeros();
    let mut a_p = if with_gravity {
        -robot.gravity()
    } else {
        Vector3::zeros()
    };
    let mut p_prev = ws.p[0];
    // forward: velocities and accelerations, then each link's own inertial wrench
    for i in 0..n {
        let d = ws.p[i] - p_prev;
        a_p += alpha.cross(&d) + omega.cross(&omega.cross(&d));
        let w = ws.z[i] * qdot[i];
        alpha += omega.cross(&w);
        if let Some(qddot) = qddot {
            alpha += ws.z[i] * qddot[i];
        }
        omega += w;
        let r = ws.c[i] - ws.p[i];
        let a_c = a_p + alpha.cross(&r) + omega.cross(&omega.cross(&r));
        ws.force[i] = links[i].mass * a_c;
        ws.moment[i] = ws.inertia[i] * alpha + omega.cross(&(ws.inertia[i] * omega));
        p_prev = ws.p[i];
    }
    // backward: accumulate wrenches about each joint and project on its axis
    let mut f_next = Vector3::zeros();
    let mut n_next = Vector3::zeros();
    let mut p_next = ws.p[n - 1];
    for i in (0..n).rev() {
        let r = ws.c[i] - ws.p[i];
        let nn = ws.moment[i] + r.cross(&ws.force[i]) + n_next + (p_next - ws.p[i]).cross(&f_next);
        f_next += ws.force[i];
        n_next = nn;
        p_next = ws.p[i];
        tau[i] = ws.z[i].dot(&nn);
    }
}

/// Bias torques h(q, q-dot) = (1/2 H-dot + S) q-dot + g(q): Coriolis, centrifugal and gravity
/// (eq. 1), by RNEA with q-ddot = 0.
pub fn bias_torques(robot: &Robot, ws: &mut RobotData, qdot: &[f64]) -> JointVector {
    inverse_dynamics(robot, ws, qdot, None, true)
}

/// Gravity torques g(q) (N m): RNEA at rest.
pub fn gravity_torques(robot: &Robot, ws: &mut RobotData) -> JointVector {
    let zero = JointVector::zeros(ws.n);
    inverse_dynamics(robot, ws, &zero, None, true)
}

/// Joint-space inertia matrix H(q) into `ws.mass` by the composite-rigid-body algorithm
/// (\[1\] section 6.2), with spatial quantities taken at the world origin.
///
/// For `i = n..1`: accumulate the composite of links `i..n` (mass `M`, first moment
/// `s = Σ m c`, rotational inertia about the origin `Ī = Σ I_k + m_k [c_k]×[c_k]×^T`); its
/// wrench for unit q-ddot_i (twist `(z_i, p_i × z_i)`) is `n = Ī z_i + s × v`,
/// `f = M v - s × z_i`; then `H_ji = z_j · n + (p_j × z_j) · f` for `j <= i`. Each joint's
/// armature is added to its diagonal entry.
pub fn mass_matrix(robot: &Robot, ws: &mut RobotData) {
    if robot.is_planar_z() {
        planar::mass_matrix(robot, ws);
    } else {
        spatial_mass_matrix(robot, ws);
    }
    if robot.has_joint_terms() {
        let n = ws.n;
        for (i, a) in robot.armature().iter().enumerate() {
            ws.mass[i * n + i] += a;
        }
    }
}

/// [`mass_matrix`] of the rigid bodies, for any chain.
fn spatial_mass_matrix(robot: &Robot, ws: &mut RobotData) {
    let n = ws.n;
    let links = robot.links();
    let mut m_c = 0.0;
    let mut s_c = Vector3::zeros();
    let mut i_c = nalgebra::Matrix3::zeros();
    // the joint twists' linear parts p_j × z_j, the same for every composite (`force` as scratch)
    for j in 0..n {
        ws.force[j] = ws.p[j].cross(&ws.z[j]);
    }
    for i in (0..n).rev() {
        let m = links[i].mass;
        let c = ws.c[i];
        m_c += m;
        s_c += m * c;
        i_c += ws.inertia[i] + parallel_axis(m, &c);
        let z = ws.z[i];
        let v = ws.force[i];
        let nn = i_c * z + s_c.cross(&v);
        let f = m_c * v - s_c.cross(&z);
        for j in 0..=i {
            let hji = ws.z[j].dot(&nn) + ws.force[j].dot(&f);
            ws.mass[j * n + i] = hji;
            ws.mass[i * n + j] = hji;
        }
    }
}

/// The parallel-axis term `m (|c|² E - c c^T)`: a point mass m at c, about the origin.
#[inline]
pub(crate) fn parallel_axis(m: f64, c: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    let (xy, xz, yz) = (-c.x * c.y, -c.x * c.z, -c.y * c.z);
    m * nalgebra::Matrix3::new(
        c.y * c.y + c.z * c.z,
        xy,
        xz,
        xy,
        c.x * c.x + c.z * c.z,
        yz,
        xz,
        yz,
        c.x * c.x + c.y * c.y,
    )
}

/// Forward dynamics of the free chain (eq. 1): q-ddot = H(q)^-1 (tau - h(q, q-dot) - D q-dot),
/// D the joints' own damping.
/// Fills `ws.mass` and its Cholesky factor on the way.
pub fn forward_dynamics(
    robot: &Robot,
    ws: &mut RobotData,
    qdot: &[f64],
    tau: &[f64],
) -> Result<JointVector, DynamicsError> {
    let mut qddot = JointVector::zeros(ws.n);
    forward_dynamics_into(robot, ws, qdot, tau, &mut qddot)?;
    Ok(qddot)
}

/// [`forward_dynamics`] writing q-ddot into `qddot`; allocation-free.
pub fn forward_dynamics_into(
    robot: &Robot,
    ws: &mut RobotData,
    qdot: &[f64],
    tau: &[f64],
    qddot: &mut [f64],
) -> Result<(), DynamicsError> {
    forward_dynamics_with(robot, ws, qdot, tau, qddot, true)
}

/// [`forward_dynamics_into`] with gravity in the bias torques or not (`with_gravity = false`
/// when tau leaves out a gravity compensation that would cancel it).
pub fn forward_dynamics_with(
    robot: &Robot,
    ws: &mut RobotData,
    qdot: &[f64],
    tau: &[f64],
    qddot: &mut [f64],
    with_gravity: bool,
) -> Result<(), DynamicsError> {
    let n = ws.n;
    // h into qddot, then tau - h - D qdot, then solve H qddot = tau - h - D qdot
    inverse_dynamics_into(robot, ws, qdot, None, with_gravity, qddot);
    let d = robot.joint_damping();
    for i in 0..n {
        qddot[i] = tau[i] - qddot[i] - d[i] * qdot[i];
    }
    mass_matrix(robot, ws);
    if !linalg::ldlt_rows(&ws.mass, &mut ws.chol, n) {
        return Err(DynamicsError::SingularInertia);
    }
    linalg::ldlt_solve_rows(&ws.chol, qddot, n);
    Ok(())
}

/// Kinetic energy 1/2 q-dot^T H q-dot (J), after [`mass_matrix`].
pub fn kinetic_energy(ws: &RobotData, qdot: &[f64]) -> f64 {
    let n = ws.n;
    let mut e = 0.0;
    for i in 0..n {
        for j in 0..n {
            e += qdot[i] * ws.mass[i * n + j] * qdot[j];
        }
    }
    0.5 * e
}

/// Potential energy of gravity, `-Σ m_i g · c_i` (J), after forward kinematics.
pub fn potential_energy(robot: &Robot, ws: &RobotData) -> f64 {
    let g = robot.gravity();
    -robot
        .links()
        .iter()
        .zip(&ws.c)
        .map(|(l, c)| l.mass * g.dot(c))
        .sum::<f64>()
}

/// The same algorithms for chains whose joints all turn about world z ([`Robot::is_planar_z`]):
/// every angular quantity is a scalar about z, every linear one lies in the x-y plane, and
/// gravity (along z, if any) does no work. Checked against the general path in the tests.
mod planar {
    use super::*;

    /// 2D cross product, the z component of `a × b`.
    #[inline]
    fn cross(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        a.x * b.y - a.y * b.x
    }

    /// RNEA in the plane: `ω_i = ω_{i-1} + qd_i`, `α_i = α_{i-1} + qdd_i`,
    /// `a_{p_i} = a_{p_{i-1}} + α_{i-1} d^⊥ - ω_{i-1}² d`, `a_c = a_p + α_i r^⊥ - ω_i² r`;
    /// `N_i = I_zz α_i + r × f_i + N_{i+1} + (p_{i+1} - p_i) × F_{i+1}`, `tau_i = N_i`.
    pub(super) fn inverse_dynamics(
        robot: &Robot,
        ws: &mut RobotData,
        qdot: &[f64],
        qddot: Option<&[f64]>,
        tau: &mut [f64],
    ) {
        let n = ws.n;
        let links = robot.links();
        let (mut omega, mut alpha) = (0.0, 0.0);
        let (mut ax, mut ay) = (0.0, 0.0);
        let mut p_prev = ws.p[0];
        for i in 0..n {
            let d = ws.p[i] - p_prev;
            ax += -alpha * d.y - omega * omega * d.x;
            ay += alpha * d.x - omega * omega * d.y;
            omega += qdot[i];
            if let Some(qddot) = qddot {
                alpha += qddot[i];
            }
            let r = ws.c[i] - ws.p[i];
            let m = links[i].mass;
            ws.force[i].x = m * (ax - alpha * r.y - omega * omega * r.x);
            ws.force[i].y = m * (ay + alpha * r.x - omega * omega * r.y);
            ws.moment[i].z = links[i].inertia[(2, 2)] * alpha;
            p_prev = ws.p[i];
        }
        let (mut fx, mut fy, mut nz) = (0.0, 0.0, 0.0);
        let mut p_next = ws.p[n - 1];
        for i in (0..n).rev() {
            let r = ws.c[i] - ws.p[i];
            let d = p_next - ws.p[i];
            let nn = ws.moment[i].z + cross(&r, &ws.force[i]) + nz + (d.x * fy - d.y * fx);
            fx += ws.force[i].x;
            fy += ws.force[i].y;
            nz = nn;
            p_next = ws.p[i];
            tau[i] = nn;
        }
    }

    /// CRBA in the plane: composite mass `M`, first moment `s`, inertia about the origin
    /// `I_O = Σ I_zz + m |c|²`; for unit q-ddot_i the twist at the origin is
    /// `(1, v_i = (p_i,y, -p_i,x))`, the wrench `n = I_O + s × v_i`, `f = M v_i - (s_y, -s_x)`,
    /// and `H_ji = n + v_j · f`.
    pub(super) fn mass_matrix(robot: &Robot, ws: &mut RobotData) {
        let n = ws.n;
        let links = robot.links();
        let (mut m_c, mut sx, mut sy, mut i_o) = (0.0, 0.0, 0.0, 0.0);
        for i in (0..n).rev() {
            let l = &links[i];
            let c = ws.c[i];
            m_c += l.mass;
            sx += l.mass * c.x;
            sy += l.mass * c.y;
            i_o += l.inertia[(2, 2)] + l.mass * (c.x * c.x + c.y * c.y);
            let (vx, vy) = (ws.p[i].y, -ws.p[i].x);
            let nn = i_o + (sx * vy - sy * vx);
            let (fx, fy) = (m_c * vx - sy, m_c * vy + sx);
            for j in 0..=i {
                let hji = nn + ws.p[j].y * fx - ws.p[j].x * fy;
                ws.mass[j * n + i] = hji;
                ws.mass[i * n + j] = hji;
            }
        }
    }
}
