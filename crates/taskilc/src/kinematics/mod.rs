//! Kinematics: joint frames in the world, the task point x, the task Jacobian J and J-dot q-dot.
//!
//! Every function here is `algo(robot, ws, ...)`: it reads the immutable [`Robot`] and writes
//! its results into the preallocated [`RobotData`], which later stages (dynamics, feedback law)
//! read. Nothing allocates after [`RobotData::new`].

use crate::model::{Robot, Task};
use nalgebra::{Matrix3, Vector3};

/// Preallocated results and scratch of the algorithms for one robot: the "Data" of Pinocchio's
/// Model/Data split, the [`Robot`] being the model. (Named so, not "workspace", which robotics
/// readers take for the reachable set.)
///
/// Fields are grouped by what fills them; each vector has one entry per joint.
#[derive(Clone, Debug)]
pub struct RobotData {
    pub(crate) n: usize,
    /// The robot's task (which tool coordinates are x).
    pub(crate) task: Task,
    // --- filled by `forward_kinematics(q)` ---
    /// World rotation of each link frame. Not filled for planar chains
    /// ([`Robot::is_planar_z`]), where link i is turned by Rz(q_1 + ... + q_i).
    pub rot: Vec<Matrix3<f64>>,
    /// World position of each joint (m).
    pub p: Vec<Vector3<f64>>,
    /// World direction of each joint axis (unit); world z for planar chains, set once.
    pub z: Vec<Vector3<f64>>,
    /// World position of each link's centre of mass (m).
    pub c: Vec<Vector3<f64>>,
    /// Each link's inertia about its centre of mass, world axes (kg m²). Left untouched for
    /// planar chains ([`Robot::is_planar_z`]), whose algorithms need only the constant I_zz.
    pub inertia: Vec<Matrix3<f64>>,
    /// World position of the tool point (m).
    pub tool: Vector3<f64>,
    /// Columns of the tool's linear-velocity Jacobian, `z_i × (tool - p_i)` (m/rad).
    pub jac: Vec<Vector3<f64>>,
    // --- filled by dynamics ---
    /// Joint-space inertia matrix H(q), row-major n×n (kg m²); filled by `mass_matrix`.
    pub mass: Vec<f64>,
    /// LDL^T factor of H (row-major: unit-lower L below the diagonal, 1 / D on it); filled by
    /// `forward_dynamics`.
    pub(crate) chol: Vec<f64>,
    // recursion scratch for the Newton-Euler passes
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) moment: Vec<Vector3<f64>>,
}

/// The former name of [`RobotData`].
#[deprecated(note = "renamed `RobotData`: \"workspace\" is the reachable set")]
pub type Workspace = RobotData;

impl RobotData {
    /// Allocates everything a robot of this size needs, once.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        let v3 = vec![Vector3::zeros(); n];
        let m3 = vec![Matrix3::identity(); n];
        Self {
            n,
            task: robot.task(),
            rot: m3.clone(),
            p: v3.clone(),
            z: vec![Vector3::z(); n],
            c: v3.clone(),
            inertia: m3,
            tool: Vector3::zeros(),
            jac: v3.clone(),
            mass: vec![0.0; n * n],
            chol: vec![0.0; n * n],
            force: v3.clone(),
            moment: v3,
        }
    }

    /// The task coordinates x (the task's components of the tool point, zero beyond m) after
    /// [`forward_kinematics`] (m).
    #[inline]
    pub fn task_position(&self) -> Vector3<f64> {
        self.task.select(&self.tool)
    }

    /// Task velocity x-dot = J q-dot after [`forward_kinematics`] (m/s).
    #[inline]
    pub fn task_velocity(&self, qdot: &[f64]) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        for (col, w) in self.jac.iter().zip(qdot) {
            v += col * *w;
        }
        self.task.select(&v)
    }

    /// Entry (row, col) of the m×n task Jacobian J = ∂x/∂q after [`forward_kinematics`]; zero
    /// for a row at or beyond m.
    #[inline]
    pub fn task_jacobian(&self, row: usize, col: usize) -> f64 {
        if row < self.task.dim() {
            self.jac[col][self.task.coords()[row]]
        } else {
            0.0
        }
    }

    /// m, the number of task coordinates.
    #[inline]
    pub fn task_dim(&self) -> usize {
        self.task.dim()
    }

    /// Entry (i, j) of H(q) after `mass_matrix`.
    #[inline]
    pub fn mass_matrix(&self, i: usize, j: usize) -> f64 {
        self.mass[i * self.n + j]
    }
}

/// Rotation by the angle q whose `(sin q, cos q)` is given about the unit axis `a` (Rodrigues'
/// formula).
#[inline(always)]
fn axis_rotation(a: &Vector3<f64>, (s, c): (f64, f64)) -> Matrix3<f64> {
    let t = 1.0 - c;
    Matrix3::new(
        c + t * a.x * a.x,
        t * a.x * a.y - s * a.z,
        t * a.x * a.z + s * a.y,
        t * a.x * a.y + s * a.z,
        c + t * a.y * a.y,
        t * a.y * a.z - s * a.x,
        t * a.x * a.z - s * a.y,
        t * a.y * a.z + s * a.x,
        c + t * a.z * a.z,
    )
}

/// Places every link in the world at joint angles `q` and fills the tool position and the
/// Jacobian columns.
///
/// Pass: `R_i = R_{i-1} R0_i Rot(a_i, q_i)`, `p_i = p_{i-1} + R_{i-1} o_i`, `z_i = R_{i-1} R0_i
/// a_i`, `c_i = p_i + R_i com_i`, `I_i = R_i Ic_i R_i^T`, tool `= p_n + R_n t`, `J_i = z_i × (tool
/// - p_i)`.
pub fn forward_kinematics(robot: &Robot, ws: &mut RobotData, q: &[f64]) {
    debug_assert_eq!(q.len(), robot.dof());
    if robot.is_planar_z() {
        return forward_kinematics_planar(robot, ws, q);
    }
    let joints = robot.joints();
    let links = robot.links();
    let hints = robot.hints();
    let mut r_parent = Matrix3::identity();
    let mut p_parent = Vector3::zeros();
    for i in 0..ws.n {
        let pose = place_link(&r_parent, &p_parent, &joints[i], &hints[i], &links[i], q[i]);
        ws.rot[i] = pose.rot;
        ws.p[i] = pose.p;
        ws.z[i] = pose.z;
        ws.c[i] = pose.c;
        ws.inertia[i] = pose.inertia;
        r_parent = pose.rot;
        p_parent = pose.p;
    }
    ws.tool = p_parent + r_parent * robot.tool();
    for i in 0..ws.n {
        ws.jac[i] = ws.z[i].cross(&(ws.tool - ws.p[i]));
    }
}

/// Where one link sits in the world, given its parent's rotation and joint position.
pub(crate) struct LinkPose {
    /// World rotation of the link frame.
    pub rot: Matrix3<f64>,
    /// World position of the joint (m).
    pub p: Vector3<f64>,
    /// World direction of the joint axis.
    pub z: Vector3<f64>,
    /// World position of the centre of mass (m).
    pub c: Vector3<f64>,
    /// Inertia about the centre of mass, world axes (kg m²).
    pub inertia: Matrix3<f64>,
}

/// One step of the kinematic recursion: `p = p_parent + R_parent o`, `R = R_parent R0 Rot(a, q)`,
/// `z = R_parent R0 a`, `c = p + R com`, `I = R Ic R^T`. A joint about a coordinate axis mixes two
/// columns instead of multiplying by a rotation; a diagonal inertia is rotated as the six entries
/// of `Σ_k d_k r_k r_k^T`.
#[inline]
pub(crate) fn place_link(
    r_parent: &Matrix3<f64>,
    p_parent: &Vector3<f64>,
    joint: &crate::model::Joint,
    hint: &crate::model::JointHints,
    link: &crate::model::Link,
    q: f64,
) -> LinkPose {
    let turn = crate::math::trig::sin_cos(joint_turn(hint, q));
    place_link_turned(r_parent, p_parent, joint, hint, link, turn)
}

/// The angle whose sine and cosine [`place_link_turned`] takes for joint angle `q`: `q` about
/// the joint's own axis, `sign q` about the coordinate axis it lies along.
#[inline(always)]
pub(crate) fn joint_turn(hint: &crate::model::JointHints, q: f64) -> f64 {
    match hint.axis {
        Some((_, sign)) => sign * q,
        None => q,
    }
}

/// [`place_link`] given `(sin, cos)` of [`joint_turn`] (so that a kernel finds every joint's
/// sine and cosine at once, [`crate::math::trig::sin_cos_lanes`]).
#[inline(always)]
pub(crate) fn place_link_turned(
    r_parent: &Matrix3<f64>,
    p_parent: &Vector3<f64>,
    joint: &crate::model::Joint,
    hint: &crate::model::JointHints,
    link: &crate::model::Link,
    (s, c): (f64, f64),
) -> LinkPose {
    let p = p_parent + r_parent * joint.origin;
    let r_joint = if hint.identity_rotation {
        *r_parent
    } else {
        r_parent * joint.rotation
    };
    let (rot, z) = match hint.axis {
        // about a coordinate axis of the joint frame: mix the other two columns
        Some((k, sign)) => {
            // the columns by constant index, one branch per axis: a matrix indexed by a
            // runtime column is stored and reloaded, a stall per joint
            #[inline(always)]
            fn mix<const K: usize, const A: usize, const B: usize>(
                r_joint: &Matrix3<f64>,
                (s, c, sign): (f64, f64, f64),
            ) -> (Matrix3<f64>, Vector3<f64>) {
                let (ca, cb) = (
                    r_joint.column(A).into_owned(),
                    r_joint.column(B).into_owned(),
                );
                let mut r = *r_joint;
                r.set_column(A, &(ca * c + cb * s));
                r.set_column(B, &(cb * c - ca * s));
                (r, r_joint.column(K) * sign)
            }
            match k {
                0 => mix::<0, 1, 2>(&r_joint, (s, c, sign)),
                1 => mix::<1, 2, 0>(&r_joint, (s, c, sign)),
                _ => mix::<2, 0, 1>(&r_joint, (s, c, sign)),
            }
        }
        None => (
            r_joint * axis_rotation(&joint.axis, (s, c)),
            r_joint * joint.axis.into_inner(),
        ),
    };
    let r = &rot;
    let inertia = if hint.diagonal_inertia {
        let d = [
            link.inertia[(0, 0)],
            link.inertia[(1, 1)],
            link.inertia[(2, 2)],
        ];
        let e = |a: usize, b: usize| {
            d[0] * r[(a, 0)] * r[(b, 0)]
                + d[1] * r[(a, 1)] * r[(b, 1)]
                + d[2] * r[(a, 2)] * r[(b, 2)]
        };
        let (xx, yy, zz, xy, xz, yz) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2));
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    } else {
        r * link.inertia * r.transpose()
    };
    LinkPose {
        c: p + r * link.com,
        rot,
        p,
        z,
        inertia,
    }
}

/// [`forward_kinematics`] for chains turning about world z only: the rotation of link i is
/// `Rz(q_1 + ... + q_i)`, so positions need one sine and cosine per joint and 2D arithmetic.
fn forward_kinematics_planar(robot: &Robot, ws: &mut RobotData, q: &[f64]) {
    let joints = robot.joints();
    let links = robot.links();
    let rotate =
        |c: f64, s: f64, v: &Vector3<f64>| Vector3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
    let (mut c_parent, mut s_parent) = (1.0, 0.0);
    let mut p_parent = Vector3::zeros();
    let mut theta = 0.0;
    for i in 0..ws.n {
        let p = p_parent + rotate(c_parent, s_parent, &joints[i].origin);
        theta += q[i];
        let (s, c) = crate::math::trig::sin_cos(theta);
        ws.p[i] = p;
        ws.c[i] = p + rotate(c, s, &links[i].com);
        c_parent = c;
        s_parent = s;
        p_parent = p;
    }
    ws.tool = p_parent + rotate(c_parent, s_parent, robot.tool());
    for i in 0..ws.n {
        let d = ws.tool - ws.p[i];
        ws.jac[i] = Vector3::new(-d.y, d.x, 0.0);
    }
}

/// The tool's acceleration at zero joint acceleration and zero gravity, J-dot q-dot (m/s²),
/// after [`forward_kinematics`]. Its x and y are the task part.
///
/// Forward pass: `ω_i = ω_{i-1} + z_i q̇_i`, `a_{p_i} = a_{p_{i-1}} + ω_{i-1} × (ω_{i-1} × d_i)`
/// plus `α_{i-1} × d_i` with `α_i = α_{i-1} + ω_{i-1} × z_i q̇_i`, `d_i = p_i - p_{i-1}`.
pub fn jdot_qdot(ws: &RobotData, qdot: &[f64]) -> Vector3<f64> {
    let mut omega = Vector3::zeros();
    let mut alpha = Vector3::zeros();
    let mut a = Vector3::zeros();
    let mut p_prev = ws.p.first().copied().unwrap_or_else(Vector3::zeros);
    for ((p, z), &w) in ws.p.iter().zip(&ws.z).zip(qdot) {
        let d = p - p_prev;
        a += alpha.cross(&d) + omega.cross(&omega.cross(&d));
        let w = z * w;
        alpha += omega.cross(&w);
        omega += w;
        p_prev = *p;
    }
    let d = ws.tool - p_prev;
    a + alpha.cross(&d) + omega.cross(&omega.cross(&d))
}

/// Moves `q` so that the endpoint reaches `target` by minimum-norm Newton steps
/// `q += J^T (J J^T)^-1 (target - x(q))`, at most `max_steps` of them, until the error is below
/// `tol` (m). Returns whether it got there; the workspace then holds the kinematics at the final
/// q. Allocation-free. With a redundant arm the result is the posture nearest the start in the
/// joint metric to first order: no self-motion is added.
pub fn reach_point(
    robot: &Robot,
    ws: &mut RobotData,
    q: &mut [f64],
    target: Vector3<f64>,
    max_steps: usize,
    tol: f64,
) -> bool {
    for _ in 0..max_steps {
        forward_kinematics(robot, ws, q);
        let e = target - ws.task_position();
        if e.norm() < tol {
            return true;
        }
        let n = q.len();
        if ws.task_dim() == 3 {
            let mut jjt = Matrix3::zeros();
            for k in 0..n {
                let col = Vector3::from_fn(|r, _| ws.task_jacobian(r, k));
                jjt += col * col.transpose();
            }
            let Some(w) = jjt.lu().solve(&e) else {
                return false;
            };
            if !w.iter().all(|x| x.is_finite()) {
                return false;
            }
            for (k, qk) in q.iter_mut().enumerate() {
                *qk += (0..3).map(|r| ws.task_jacobian(r, k) * w[r]).sum::<f64>();
            }
            continue;
        }
        // J J^T = [[a, b], [b, c]]
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let (jx, jy) = (ws.task_jacobian(0, k), ws.task_jacobian(1, k));
            a += jx * jx;
            b += jx * jy;
            c += jy * jy;
        }
        let det = a * c - b * b;
        if det.abs() <= 1e-18 || det.is_nan() {
            return false;
        }
        let (wx, wy) = ((c * e.x - b * e.y) / det, (a * e.y - b * e.x) / det);
        for (k, qk) in q.iter_mut().enumerate() {
            *qk += ws.task_jacobian(0, k) * wx + ws.task_jacobian(1, k) * wy;
        }
    }
    forward_kinematics(robot, ws, q);
    (target - ws.task_position()).norm() < tol
}
