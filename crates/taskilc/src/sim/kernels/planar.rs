//! The fused planar kernel: a chain whose joints all turn about world z
//! ([`Robot::is_planar_z`](crate::model::Robot::is_planar_z)), free (no contact), without
//! gravity compensation (gravity has no part in the plane, so g(q) = 0 there anyway).
//!
//! Written once over [`Real`]: for one simulation in `f64` ([`Planar`]) and for [`LANES`]
//! simulations of one chain shape in lockstep ([`crate::sim::lockstep`]), each lane computing
//! what the `f64` kernel computes for its numbers, bit for bit.

use super::Evaluate;
use crate::control::FeedbackLaw;
use crate::dynamics::DynamicsError;
use crate::math::lanes::{LANES, Pack, Real};
use crate::math::linalg;
use crate::model::{Joint, Link, Robot};
use crate::sim::stage::ClosedLoop;
use crate::sim::stage::{SolveError, Stage, TaskSample};
use nalgebra::Vector3;

/// The planar kernel for N joints.
pub(in crate::sim) struct Planar<const N: usize>;

impl<const N: usize> Evaluate for Planar<N> {
    const JOINTS: usize = N;
    #[inline(always)]
    fn evaluate(
        arm: &mut ClosedLoop,
        st: &Stage,
        u: &mut [f64],
        qddot: &mut [f64],
    ) -> Result<TaskSample, SolveError> {
        let one = OneArm::<N>::new(&arm.robot, &arm.law);
        let (x_d, xdot_d) = st.desired;
        let input = st.input.map(|i| &i[..N]);
        let (x, failed) = closed_loop::<f64, _, N>(
            &one,
            [x_d.x, x_d.y, xdot_d.x, xdot_d.y],
            (&st.q[..N], &st.qdot[..N]),
            (st.v.x, st.v.y),
            input,
            (&mut u[..N], &mut qddot[..N]),
        );
        if failed != 0 {
            return Err(DynamicsError::SingularInertia.into());
        }
        Ok(TaskSample {
            x: Vector3::new(x[0], x[1], 0.0),
            xdot: Vector3::new(x[2], x[3], 0.0),
            x_d,
            xdot_d,
            contact: None,
            min_joint_height: f64::INFINITY,
        })
    }
}

/// What the planar closed loop reads of the robot and the feedback law (eq. 2), for one arm
/// (`f64`) or one per lane ([`Pack`]): joint origins and centres of mass in their link frames
/// (x, y), masses, the inertia about z, the tool point, the joint damping, the gains.
pub(in crate::sim) trait PlanarArm<T: Real> {
    /// Joint i's origin in its parent link's frame (m).
    fn origin(&self, i: usize) -> (T, T);
    /// Link i's centre of mass in its frame (m).
    fn com(&self, i: usize) -> (T, T);
    /// Link i's mass (kg).
    fn mass(&self, i: usize) -> T;
    /// Link i's inertia about z through its centre of mass (kg m²).
    fn inertia_zz(&self, i: usize) -> T;
    /// The tool point in the last link's frame (m).
    fn tool(&self) -> (T, T);
    /// Joint i's damping c_i (N m s).
    fn damping(&self, i: usize) -> T;
    /// k and ζ_1 √k of eq. 2 (N/m, N s/m).
    fn gains(&self) -> (T, T);
}

/// One arm, read in place from the robot and the law.
pub(in crate::sim) struct OneArm<'a, const N: usize> {
    joints: &'a [Joint; N],
    links: &'a [Link; N],
    tool: &'a Vector3<f64>,
    law: &'a FeedbackLaw,
}

impl<'a, const N: usize> OneArm<'a, N> {
    #[inline(always)]
    pub(in crate::sim) fn new(robot: &'a Robot, law: &'a FeedbackLaw) -> Self {
        let size = "the planar kernel is chosen for the robot's number of joints";
        Self {
            joints: robot.joints()[..N].try_into().expect(size),
            links: robot.links()[..N].try_into().expect(size),
            tool: robot.tool(),
            law,
        }
    }
}

impl<const N: usize> PlanarArm<f64> for OneArm<'_, N> {
    #[inline(always)]
    fn origin(&self, i: usize) -> (f64, f64) {
        let o = &self.joints[i].origin;
        (o.x, o.y)
    }
    #[inline(always)]
    fn com(&self, i: usize) -> (f64, f64) {
        let c = &self.links[i].com;
        (c.x, c.y)
    }
    #[inline(always)]
    fn mass(&self, i: usize) -> f64 {
        self.links[i].mass
    }
    #[inline(always)]
    fn inertia_zz(&self, i: usize) -> f64 {
        self.links[i].inertia[(2, 2)]
    }
    #[inline(always)]
    fn tool(&self) -> (f64, f64) {
        (self.tool.x, self.tool.y)
    }
    #[inline(always)]
    fn damping(&self, i: usize) -> f64 {
        self.law.damping[i]
    }
    #[inline(always)]
    fn gains(&self) -> (f64, f64) {
        let g = &self.law.gains;
        (g.k, g.zeta1 * g.k.sqrt())
    }
}

/// Largest planar chain the lockstep simulator packs.
pub(in crate::sim) const MAX_PACKED: usize = 8;

/// [`LANES`] arms of one shape, a number per lane: the arms of the cases in lockstep.
#[derive(Clone, Copy, Debug)]
pub(in crate::sim) struct PackedArms {
    origin: [(Pack, Pack); MAX_PACKED],
    com: [(Pack, Pack); MAX_PACKED],
    mass: [Pack; MAX_PACKED],
    inertia_zz: [Pack; MAX_PACKED],
    tool: (Pack, Pack),
    damping: [Pack; MAX_PACKED],
    gains: (Pack, Pack),
}

impl PackedArms {
    /// Lane l holds `arms[l]` (robot and law), read as [`OneArm`] reads them.
    pub(in crate::sim) fn new(arms: [(&Robot, &FeedbackLaw); LANES]) -> Self {
        let zero = Pack::splat(0.0);
        let mut p = Self {
            origin: [(zero, zero); MAX_PACKED],
            com: [(zero, zero); MAX_PACKED],
            mass: [zero; MAX_PACKED],
            inertia_zz: [zero; MAX_PACKED],
            tool: (zero, zero),
            damping: [zero; MAX_PACKED],
            gains: (zero, zero),
        };
        for (l, (robot, law)) in arms.into_iter().enumerate() {
            let n = robot.dof();
            assert!(n <= MAX_PACKED, "at most {MAX_PACKED} joints in lockstep");
            for i in 0..n {
                let (o, link) = (&robot.joints()[i].origin, &robot.links()[i]);
                p.origin[i].0.set_lane(l, o.x);
                p.origin[i].1.set_lane(l, o.y);
                p.com[i].0.set_lane(l, link.com.x);
                p.com[i].1.set_lane(l, link.com.y);
                p.mass[i].set_lane(l, link.mass);
                p.inertia_zz[i].set_lane(l, link.inertia[(2, 2)]);
                p.damping[i].set_lane(l, law.damping[i]);
            }
            p.tool.0.set_lane(l, robot.tool().x);
            p.tool.1.set_lane(l, robot.tool().y);
            let g = &law.gains;
            p.gains.0.set_lane(l, g.k);
            p.gains.1.set_lane(l, g.zeta1 * g.k.sqrt());
        }
        p
    }
}

impl PlanarArm<Pack> for PackedArms {
    #[inline(always)]
    fn origin(&self, i: usize) -> (Pack, Pack) {
        self.origin[i]
    }
    #[inline(always)]
    fn com(&self, i: usize) -> (Pack, Pack) {
        self.com[i]
    }
    #[inline(always)]
    fn mass(&self, i: usize) -> Pack {
        self.mass[i]
    }
    #[inline(always)]
    fn inertia_zz(&self, i: usize) -> Pack {
        self.inertia_zz[i]
    }
    #[inline(always)]
    fn tool(&self) -> (Pack, Pack) {
        self.tool
    }
    #[inline(always)]
    fn damping(&self, i: usize) -> Pack {
        self.damping[i]
    }
    #[inline(always)]
    fn gains(&self) -> (Pack, Pack) {
        self.gains
    }
}

/// The closed loop for a planar chain of N joints without contact, fused into one pass over
/// stack arrays: kinematics (x, J), the feedback law (eq. 2), the bias torques (RNEA at
/// q-ddot = 0, scalar about z), H (CRBA), its LDL^T factor and q-ddot. The same algorithms as
/// [`crate::dynamics`]'s planar path, checked against the modular path (`tests/kernels.rs`).
///
/// Reads the desired motion `[x_d, y_d, x_d-dot, y_d-dot]`, the state, the feedforward
/// `(v_x, v_y)` and, when given, the applied torque instead of the law's; writes u and q-ddot.
/// Returns `[x, y, x-dot, y-dot]` and a bit per lane whose H was not positive definite (its
/// q-ddot is then garbage).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(in crate::sim) fn closed_loop<T: Real, A: PlanarArm<T>, const N: usize>(
    arm: &A,
    desired: [T; 4],
    (q, qdot): (&[T], &[T]),
    v: (T, T),
    input: Option<&[T]>,
    (u, qddot): (&mut [T], &mut [T]),
) -> ([T; 4], u32) {
    // slices of the known length N: the loops below need no bounds checks
    let (q, qdot, u, qddot) = (&q[..N], &qdot[..N], &mut u[..N], &mut qddot[..N]);
    let zero = T::splat(0.0);
    // kinematics: joint positions p, centres of mass c, the tool, J
    let (mut px, mut py) = ([zero; N], [zero; N]);
    let (mut cx, mut cy) = ([zero; N], [zero; N]);
    // the links' absolute angles, and their sines and cosines all at once
    let mut theta = [zero; N];
    let mut sum = zero;
    for i in 0..N {
        sum += q[i];
        theta[i] = sum;
    }
    let (sin, cos) = T::sin_cos_each(theta);
    let (mut c_prev, mut s_prev) = (T::splat(1.0), zero);
    let (mut x_prev, mut y_prev) = (zero, zero);
    for i in 0..N {
        let (ox, oy) = arm.origin(i);
        px[i] = x_prev + c_prev * ox - s_prev * oy;
        py[i] = y_prev + s_prev * ox + c_prev * oy;
        let (s, c) = (sin[i], cos[i]);
        let (comx, comy) = arm.com(i);
        cx[i] = px[i] + c * comx - s * comy;
        cy[i] = py[i] + s * comx + c * comy;
        (c_prev, s_prev, x_prev, y_prev) = (c, s, px[i], py[i]);
    }
    let (toolx, tooly) = arm.tool();
    let tx = x_prev + c_prev * toolx - s_prev * tooly;
    let ty = y_prev + s_prev * toolx + c_prev * tooly;
    let (mut jx, mut jy) = ([zero; N], [zero; N]);
    let (mut vx, mut vy) = (zero, zero);
    for i in 0..N {
        jx[i] = -(ty - py[i]);
        jy[i] = tx - px[i];
        vx += jx[i] * qdot[i];
        vy += jy[i] * qdot[i];
    }
    // feedback law (eq. 2): F = k Δx + ζ_1 √k Δx-dot - v_n, u = -C q-dot - J^T F; or the
    // torque given
    if let Some(input) = input {
        u.copy_from_slice(&input[..N]);
    } else {
        let [x_d, y_d, xdot_d, ydot_d] = desired;
        let (k, kd) = arm.gains();
        let fx = k * (tx - x_d) + kd * (vx - xdot_d) - v.0;
        let fy = k * (ty - y_d) + kd * (vy - ydot_d) - v.1;
        for i in 0..N {
            u[i] = -arm.damping(i) * qdot[i] - (jx[i] * fx + jy[i] * fy);
        }
    }
    // bias torques at q-ddot = 0: forward accelerations, backward moments about each joint
    let (mut fx, mut fy) = ([zero; N], [zero; N]);
    let (mut omega, mut ax, mut ay) = (zero, zero, zero);
    for i in 0..N {
        let (dx, dy) = if i == 0 {
            (zero, zero)
        } else {
            (px[i] - px[i - 1], py[i] - py[i - 1])
        };
        ax -= omega * omega * dx;
        ay -= omega * omega * dy;
        omega += qdot[i];
        let (rx, ry) = (cx[i] - px[i], cy[i] - py[i]);
        let m = arm.mass(i);
        fx[i] = m * (ax - omega * omega * rx);
        fy[i] = m * (ay - omega * omega * ry);
    }
    let (mut fsx, mut fsy, mut moment) = (zero, zero, zero);
    for i in (0..N).rev() {
        let (rx, ry) = (cx[i] - px[i], cy[i] - py[i]);
        let (dx, dy) = if i + 1 < N {
            (px[i + 1] - px[i], py[i + 1] - py[i])
        } else {
            (zero, zero)
        };
        moment += rx * fy[i] - ry * fx[i] + dx * fsy - dy * fsx;
        fsx += fx[i];
        fsy += fy[i];
        qddot[i] = u[i] - moment;
    }
    // H by composite bodies about the origin (as dynamics::planar::mass_matrix)
    let mut mass = [[zero; N]; N];
    let (mut m_c, mut sx, mut sy, mut i_o) = (zero, zero, zero, zero);
    for i in (0..N).rev() {
        let m = arm.mass(i);
        m_c += m;
        sx += m * cx[i];
        sy += m * cy[i];
        i_o += arm.inertia_zz(i) + m * (cx[i] * cx[i] + cy[i] * cy[i]);
        let (wx, wy) = (py[i], -px[i]);
        let nn = i_o + (sx * wy - sy * wx);
        let (gx, gy) = (m_c * wx - sy, m_c * wy + sx);
        for j in 0..=i {
            mass[i][j] = nn + py[j] * gx - px[j] * gy;
        }
    }
    // q-ddot = H^-1 (u - h): by 2x2 blocks for four joints, else by LDL^T
    let failed = if N == 4 {
        linalg::spd4_solve(&mass, qddot)
    } else {
        let failed = linalg::ldlt_lanes(&mut mass);
        linalg::ldlt_solve(&mass, qddot);
        failed
    };
    ([tx, ty, vx, vy], failed)
}
