//! Trial simulator: the closed loop of eq. 1 (free endpoint) or eq. 24 (pen held on the paper)
//! with the feedback law of eq. 2 or eq. 26, integrated by classical fourth-order Runge-Kutta on
//! the trial's fixed time grid.
//!
//! Each step reads as the pipeline: kinematics (x, J) -> desired motion -> feedback law u ->
//! dynamics (H, h) -> [constraint solve for λ] -> q-ddot. The learned signals v_n and σ_n are
//! given on the grid; at the half step each is the mean of its two neighbours (linear
//! interpolation). The step does not allocate.

use crate::constraint::{self, ConstraintError, ContactState, PointOnPlane, Stabilization};
use crate::control::{self, FeedbackLaw};
use crate::dynamics::{self, DynamicsError};
use crate::jvec::{JointVector, State};
use crate::kinematics::{self, Workspace};
use crate::model::Robot;
use crate::record::TrialRecord;
use crate::trajectory::DesiredMotion;
use nalgebra::Vector2;
use std::sync::Arc;

/// A trial that had to stop: the state left the physically meaningful range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A state or acceleration entry became NaN or infinite.
    #[error("trial {trial}, t = {time:.4} s: {quantity} is not finite ({value})")]
    NonFinite {
        /// Trial number, from 1.
        trial: usize,
        /// Time within the trial (s).
        time: f64,
        /// Which quantity, with its joint.
        quantity: String,
        /// The value.
        value: f64,
    },
    /// A joint speed exceeded the runaway limit.
    #[error(
        "trial {trial}, t = {time:.4} s: {quantity} = {value:.4e} rad/s exceeds the runaway limit {limit:.4e} rad/s"
    )]
    Runaway {
        /// Trial number, from 1.
        trial: usize,
        /// Time within the trial (s).
        time: f64,
        /// Which quantity, with its joint.
        quantity: String,
        /// The value (rad/s).
        value: f64,
        /// The limit (rad/s).
        limit: f64,
    },
    /// The dynamics could not be solved.
    #[error("trial {trial}, t = {time:.4} s: {source}")]
    Dynamics {
        /// Trial number, from 1.
        trial: usize,
        /// Time within the trial (s).
        time: f64,
        /// The failure.
        source: SolveError,
    },
}

/// Why one evaluation of the closed loop failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The free dynamics.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The constraint solve.
    #[error(transparent)]
    Constraint(#[from] ConstraintError),
}

/// The pen held on the paper: the constraint, its stabilisation, the commanded force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The holonomic constraint (eq. 25 for the paper z = 0).
    pub constraint: PointOnPlane,
    /// Drift stabilisation.
    pub stabilization: Stabilization,
    /// Desired contact force λ_d (N), positive: the pen presses on the paper (eq. 26).
    pub lambda_d: f64,
    /// Project q and q-dot back onto the constraint after every step (Euclidean, one or more
    /// Newton steps for q): on top of the stabilisation, keeps φ at round-off level.
    pub project: bool,
}

/// Endpoint and desired motion at one evaluation (m, m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskSample {
    /// Endpoint position x.
    pub x: Vector2<f64>,
    /// Endpoint velocity x-dot.
    pub xdot: Vector2<f64>,
    /// Desired position x_d.
    pub xd: Vector2<f64>,
    /// Desired velocity x_d-dot.
    pub xd_dot: Vector2<f64>,
    /// Contact force and constraint value, for constrained experiments.
    pub contact: Option<ContactState>,
    /// Lowest height above the contact plane of joints 2..n (m); infinite without contact.
    pub min_joint_height: f64,
}

/// Scratch of one closed-loop evaluation: gravity torques, a zero vector, the constraint
/// gradient A and H^-1 A^T.
#[derive(Clone, Debug)]
struct Solve {
    gravity: JointVector,
    zero: JointVector,
    a: JointVector,
    y: JointVector,
}

/// Preallocated RK4 stage storage: stage states 2-4, the four accelerations, the torques.
#[derive(Clone, Debug)]
struct Scratch {
    q: [JointVector; 3],
    qd: [JointVector; 3],
    qdd: [JointVector; 4],
    u: JointVector,
    u_first: JointVector,
    solve: Solve,
}

/// Integrates trials of one experiment. Owns its robot copy and workspace.
#[derive(Debug)]
pub struct Simulator {
    robot: Robot,
    ws: Workspace,
    law: FeedbackLaw,
    motion: Arc<dyn DesiredMotion>,
    /// x_d and x_d-dot at every half step `i dt / 2`, i = 0..2N-2: the same in every trial, so
    /// computed once.
    desired: Vec<(Vector2<f64>, Vector2<f64>)>,
    contact: Option<Contact>,
    start: State,
    dt: f64,
    samples: usize,
    max_joint_speed: f64,
    scratch: Scratch,
}

/// What one closed-loop evaluation reads besides the robot, the law and the contact: the
/// desired motion `(x_d, x_d-dot)`, the state, the learned v and σ at that instant, and whether
/// the applied torque is wanted (the recorded stage).
#[derive(Clone, Copy)]
struct Stage<'a> {
    desired: (Vector2<f64>, Vector2<f64>),
    q: &'a [f64],
    qd: &'a [f64],
    v: Vector2<f64>,
    sigma: f64,
    torque_out: bool,
}

/// One evaluation of the closed loop at state (q, q-dot) with the desired motion
/// `(x_d, x_d-dot)`, feedforward v and σ: kinematics -> feedback law (eq. 2, plus the terms of
/// eq. 26 with contact) -> forward dynamics (eq. 1) -> constraint force (eq. 24). Writes q-ddot,
/// and u if `torque_out` (the torque actually applied, gravity compensation included).
///
/// With gravity compensation, u contains +g(q) and h contains g(q): they cancel in
/// `H q-ddot = u - h`, so the dynamics are solved without gravity on either side and g(q) is
/// computed only when the applied torque is wanted (the recorded samples).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn evaluate(
    robot: &Robot,
    ws: &mut Workspace,
    law: &FeedbackLaw,
    contact: Option<&Contact>,
    sv: &mut Solve,
    st: &Stage,
    u: &mut [f64],
    qdd: &mut [f64],
) -> Result<TaskSample, SolveError> {
    let (xd, xd_dot) = st.desired;
    let (q, qd, v, sigma, torque_out) = (st.q, st.qd, st.v, st.sigma, st.torque_out);
    // the fused kernels for the common sizes: one monomorphised copy per number of joints
    // (the turntable kernel's size is that of its planar chain, one joint fewer)
    macro_rules! by_size {
        ($kernel:ident, [$($n:literal => $m:literal),*], $args:tt) => {
            match q.len() {
                $($n => Some($kernel::<$m> $args),)*
                _ => None,
            }
        };
    }
    let fusable = robot.fused_kernels();
    let fused = if !fusable {
        None
    } else if contact.is_none() && robot.is_planar_z() && !law.gravity_compensation {
        by_size!(
            evaluate_planar,
            [2 => 2, 3 => 3, 4 => 4, 5 => 5, 6 => 6, 7 => 7, 8 => 8],
            (robot, law, st, u, qdd)
        )
    } else if robot.is_turntable()
        && contact.is_none_or(|c| c.constraint.normal == nalgebra::Vector3::z())
    {
        by_size!(
            evaluate_turntable,
            [2 => 1, 3 => 2, 4 => 3, 5 => 4, 6 => 5, 7 => 6],
            (robot, law, contact, st, u, qdd)
        )
    } else if !robot.is_planar_z() {
        by_size!(
            evaluate_spatial,
            [2 => 2, 3 => 3, 4 => 4, 5 => 5, 6 => 6, 7 => 7],
            (robot, law, contact, st, u, qdd)
        )
    } else {
        None
    };
    if let Some(result) = fused {
        return result;
    }
    // kinematics: x, J, x-dot = J q-dot
    kinematics::forward_kinematics(robot, ws, q);
    let x = ws.task_position();
    let xdot = ws.task_velocity(qd);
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
    // feedback law (eq. 2), and the commanded pressing force (eq. 26)
    law.torque(ws, qd, x - xd, xdot - xd_dot, v, u);
    if let Some(c) = contact {
        c.constraint.gradient(ws, &mut sv.a);
        control::add_force_terms(u, &sv.a, c.lambda_d, sigma);
    }
    // dynamics (eq. 1), then the constraint force (eq. 24); + g(q) of eq. 26 cancels gravity
    let with_gravity = !law.gravity_compensation;
    dynamics::forward_dynamics_with(robot, ws, qd, u, qdd, with_gravity)?;
    let state = match contact {
        Some(c) => Some(constraint::constrained_accelerations(
            &c.constraint,
            &c.stabilization,
            ws,
            qd,
            qdd,
            &mut sv.a,
            &mut sv.y,
        )?),
        None => None,
    };
    if torque_out && law.gravity_compensation {
        dynamics::inverse_dynamics_into(robot, ws, &sv.zero, None, true, &mut sv.gravity);
        for (u, g) in u.iter_mut().zip(sv.gravity.iter()) {
            *u += g;
        }
    }
    Ok(TaskSample {
        x,
        xdot,
        xd,
        xd_dot,
        contact: state,
        min_joint_height,
    })
}

impl Simulator {
    /// A simulator on the grid `t_k = k dt`, `k = 0..samples-1`, every trial starting at rest
    /// at `q0`. `max_joint_speed` (rad/s) is the runaway limit; `contact` holds the pen on the
    /// paper.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: Robot,
        law: FeedbackLaw,
        motion: Arc<dyn DesiredMotion>,
        contact: Option<Contact>,
        q0: JointVector,
        dt: f64,
        samples: usize,
        max_joint_speed: f64,
    ) -> Self {
        let ws = Workspace::new(&robot);
        let z = JointVector::zeros(robot.dof());
        let half = 0.5 * dt;
        let desired = (0..(2 * samples).saturating_sub(1))
            .map(|i| motion.desired(i as f64 * half))
            .collect();
        Self {
            robot,
            ws,
            law,
            motion,
            desired,
            contact,
            start: State::at_rest(q0),
            dt,
            samples,
            max_joint_speed,
            scratch: Scratch {
                q: [z; 3],
                qd: [z; 3],
                qdd: [z; 4],
                u: z,
                u_first: z,
                solve: Solve {
                    gravity: z,
                    zero: z,
                    a: z,
                    y: z,
                },
            },
        }
    }

    /// Number of grid samples N per trial.
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// Step size (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    /// The feedback law.
    pub fn feedback(&self) -> &FeedbackLaw {
        &self.law
    }
    /// The contact, if the pen is held on the paper.
    pub fn contact(&self) -> Option<&Contact> {
        self.contact.as_ref()
    }
    /// The start state of every trial.
    pub fn start(&self) -> State {
        self.start
    }

    /// x_d and x_d-dot at t: from the half-step table when t is on it, else computed.
    #[inline]
    fn desired_at(
        table: &[(Vector2<f64>, Vector2<f64>)],
        motion: &dyn DesiredMotion,
        dt: f64,
        t: f64,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let i = (2.0 * t / dt).round();
        if i >= 0.0 && (i as usize) < table.len() && (2.0 * t / dt - i).abs() < 1e-6 {
            table[i as usize]
        } else {
            motion.desired(t)
        }
    }

    /// One classical RK4 step of length dt, advancing `s` from t to t + dt in place, with the
    /// learned signals `(v0, σ0)` at t, `(v1, σ1)` at t + dt and their means at the half step.
    /// Returns the task signals at `(t, s)`; the torques there are then
    /// [`last_torque`](Self::last_torque). Allocation-free.
    #[inline]
    pub fn step(
        &mut self,
        t: f64,
        s: &mut State,
        (v0, sigma0): (Vector2<f64>, f64),
        (v1, sigma1): (Vector2<f64>, f64),
    ) -> Result<TaskSample, SolveError> {
        let n = s.dof();
        let dt = self.dt;
        let (vm, sigma_m) = (0.5 * (v0 + v1), 0.5 * (sigma0 + sigma1));
        let Self {
            robot,
            ws,
            law,
            motion,
            desired,
            contact,
            scratch: sc,
            ..
        } = self;
        let motion = motion.as_ref();
        let contact = contact.as_ref();
        let d = |t: f64| Self::desired_at(desired, motion, dt, t);
        // k1 at (t, q, qd), with the applied torque for the record
        let stage = Stage {
            desired: d(t),
            q: &s.q,
            qd: &s.qd,
            v: v0,
            sigma: sigma0,
            torque_out: true,
        };
        let first = evaluate(
            robot,
            ws,
            law,
            contact,
            &mut sc.solve,
            &stage,
            &mut sc.u_first,
            &mut sc.qdd[0],
        )?;
        // stages 2..4: state = start + h * (derivative of the previous stage)
        let times = [t + 0.5 * dt, t + 0.5 * dt, t + dt];
        let vs = [(vm, sigma_m), (vm, sigma_m), (v1, sigma1)];
        let hs = [0.5 * dt, 0.5 * dt, dt];
        for st in 0..3 {
            let (qs, qds, qdds) = (&mut sc.q, &mut sc.qd, &mut sc.qdd);
            for i in 0..n {
                let (qd_prev, qdd_prev) = if st == 0 {
                    (s.qd[i], qdds[0][i])
                } else {
                    (qds[st - 1][i], qdds[st][i])
                };
                qs[st][i] = s.q[i] + hs[st] * qd_prev;
                qds[st][i] = s.qd[i] + hs[st] * qdd_prev;
            }
            let stage = Stage {
                desired: d(times[st]),
                q: &qs[st],
                qd: &qds[st],
                v: vs[st].0,
                sigma: vs[st].1,
                torque_out: false,
            };
            evaluate(
                robot,
                ws,
                law,
                contact,
                &mut sc.solve,
                &stage,
                &mut sc.u,
                &mut qdds[st + 1],
            )?;
        }
        // combine
        let w = dt / 6.0;
        for i in 0..n {
            s.q[i] += w * (s.qd[i] + 2.0 * sc.qd[0][i] + 2.0 * sc.qd[1][i] + sc.qd[2][i]);
            s.qd[i] += w * (sc.qdd[0][i] + 2.0 * sc.qdd[1][i] + 2.0 * sc.qdd[2][i] + sc.qdd[3][i]);
        }
        if let Some(c) = contact.filter(|c| c.project) {
            project(robot, ws, &c.constraint, s, &mut sc.solve.a);
        }
        Ok(first)
    }

    /// One evaluation of the closed loop without stepping: the sample at `(t, s)`.
    pub fn evaluate(
        &mut self,
        t: f64,
        s: &State,
        v: Vector2<f64>,
        sigma: f64,
    ) -> Result<TaskSample, SolveError> {
        let Self {
            robot,
            ws,
            law,
            motion,
            desired,
            contact,
            scratch: sc,
            dt,
            ..
        } = self;
        let stage = Stage {
            desired: Self::desired_at(desired, motion.as_ref(), *dt, t),
            q: &s.q,
            qd: &s.qd,
            v,
            sigma,
            torque_out: true,
        };
        evaluate(
            robot,
            ws,
            law,
            contact.as_ref(),
            &mut sc.solve,
            &stage,
            &mut sc.u_first,
            &mut sc.qdd[0],
        )
    }

    /// Torques u at the start of the last [`step`](Self::step) or [`evaluate`](Self::evaluate)
    /// (N m).
    pub fn last_torque(&self) -> &[f64] {
        &self.scratch.u_first
    }

    /// Runs trial number `trial` with the learned signals `v` (N) and `sigma` (N), one value per
    /// grid sample, from the start state, writing every sample into `rec` (which must have N
    /// samples and the robot's number of joints). Stops with an error at the first non-finite
    /// or runaway state.
    pub fn run_trial(
        &mut self,
        trial: usize,
        v: &[Vector2<f64>],
        sigma: &[f64],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        let n = self.samples;
        let dof = self.robot.dof();
        assert_eq!(
            v.len(),
            n,
            "feedforward has {} samples, the grid {n}",
            v.len()
        );
        assert_eq!(
            sigma.len(),
            n,
            "force feedforward has {} samples, the grid {n}",
            sigma.len()
        );
        assert!(
            rec.len() == n && rec.dof == dof,
            "record does not fit the grid"
        );
        rec.trial = trial;
        rec.lambda_d = self.contact.map(|c| c.lambda_d);
        let mut s = self.start;
        for k in 0..n {
            let t = k as f64 * self.dt;
            // record the state at t_k before stepping past it
            rec.q[k * dof..(k + 1) * dof].copy_from_slice(&s.q);
            rec.qd[k * dof..(k + 1) * dof].copy_from_slice(&s.qd);
            let dynamics_error = |source| SimError::Dynamics {
                trial,
                time: t,
                source,
            };
            let sample = if k + 1 < n {
                let sample = self
                    .step(t, &mut s, (v[k], sigma[k]), (v[k + 1], sigma[k + 1]))
                    .map_err(dynamics_error)?;
                self.check(trial, t + self.dt, &s)?;
                sample
            } else {
                // last sample: evaluate only, nothing to integrate
                self.evaluate(t, &s, v[k], sigma[k])
                    .map_err(dynamics_error)?
            };
            rec.t[k] = t;
            rec.x[k] = sample.x;
            rec.xd[k] = sample.xd;
            rec.xdot[k] = sample.xdot;
            rec.xd_dot[k] = sample.xd_dot;
            rec.dx[k] = sample.x - sample.xd;
            rec.dx_dot[k] = sample.xdot - sample.xd_dot;
            rec.v[k] = v[k];
            rec.sigma[k] = sigma[k];
            rec.min_joint_height[k] = sample.min_joint_height;
            if let Some(c) = sample.contact {
                if !c.lambda.is_finite() {
                    return Err(SimError::NonFinite {
                        trial,
                        time: t,
                        quantity: "contact force lambda".into(),
                        value: c.lambda,
                    });
                }
                rec.lambda[k] = c.lambda;
                rec.phi[k] = c.phi;
            }
            rec.u[k * dof..(k + 1) * dof].copy_from_slice(&self.scratch.u_first);
        }
        Ok(())
    }

    /// Stops a trial whose state is not finite or whose joints run away.
    fn check(&self, trial: usize, time: f64, s: &State) -> Result<(), SimError> {
        for i in 0..s.dof() {
            for (name, value) in [("q", s.q[i]), ("q-dot", s.qd[i])] {
                if !value.is_finite() {
                    return Err(SimError::NonFinite {
                        trial,
                        time,
                        quantity: format!("{name} of joint {}", i + 1),
                        value,
                    });
                }
            }
            if s.qd[i].abs() > self.max_joint_speed {
                return Err(SimError::Runaway {
                    trial,
                    time,
                    quantity: format!("q-dot of joint {}", i + 1),
                    value: s.qd[i],
                    limit: self.max_joint_speed,
                });
            }
        }
        Ok(())
    }
}

/// Projects q onto φ(q) = 0 (Newton steps along the gradient, minimum norm) and then q-dot onto
/// A q-dot = 0. Allocation-free; `a` is scratch.
fn project(robot: &Robot, ws: &mut Workspace, c: &PointOnPlane, s: &mut State, a: &mut [f64]) {
    // up to three Newton steps, stopping once the pen is within 1e-16 m of the paper
    c.project_positions(robot, ws, &mut s.q, a, 3, 1e-16);
    c.project_velocities(ws, &mut s.qd, a);
}

/// [`evaluate`] for a planar chain of N joints without contact, fused into one pass over
/// stack arrays: kinematics (x, J), the feedback law (eq. 2), the bias torques (RNEA at
/// q-ddot = 0, scalar about z), H (CRBA), its LDL^T factor and q-ddot. The same algorithms as
/// [`crate::dynamics`]'s planar path, checked against the general spatial path in the tests.
/// Leaves the workspace untouched.
#[allow(clippy::needless_range_loop)]
#[inline]
fn evaluate_planar<const N: usize>(
    robot: &Robot,
    law: &FeedbackLaw,
    st: &Stage,
    u: &mut [f64],
    qdd: &mut [f64],
) -> Result<TaskSample, SolveError> {
    let ((xd, xd_dot), q, qd, v) = (st.desired, st.q, st.qd, st.v);
    // slices of the known length N: the loops below need no bounds checks
    let joints = &robot.joints()[..N];
    let links = &robot.links()[..N];
    let damping = &law.damping[..N];
    let (q, qd, u, qdd) = (&q[..N], &qd[..N], &mut u[..N], &mut qdd[..N]);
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
        vx += jx[i] * qd[i];
        vy += jy[i] * qd[i];
    }
    let (x, xdot) = (Vector2::new(tx, ty), Vector2::new(vx, vy));
    // feedback law (eq. 2)
    let f = law.task_force(x - xd, xdot - xd_dot, v);
    for i in 0..N {
        u[i] = -damping[i] * qd[i] - (jx[i] * f.x + jy[i] * f.y);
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
        omega += qd[i];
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
        qdd[i] = u[i] - moment;
    }
    // H by composite bodies about the origin (as dynamics::planar::mass_matrix)
    let mut h = [[0.0; N]; N];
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
            h[i][j] = nn + py[j] * gx - px[j] * gy;
        }
    }
    let d_inv = ldlt_fixed(&mut h)?;
    ldlt_solve(&h, &d_inv, qdd);
    Ok(TaskSample {
        x,
        xdot,
        xd,
        xd_dot,
        contact: None,
        min_joint_height: f64::INFINITY,
    })
}

/// In-place LDL^T of the symmetric matrix whose lower triangle is in `h`: L below the diagonal,
/// the reciprocal pivots returned.
#[allow(clippy::needless_range_loop)]
#[inline]
fn ldlt_fixed<const N: usize>(h: &mut [[f64; N]; N]) -> Result<[f64; N], SolveError> {
    let mut d_inv = [0.0; N];
    for j in 0..N {
        let mut d = h[j][j];
        for k in 0..j {
            let ljk_dk = h[j][k];
            let ljk = ljk_dk * d_inv[k];
            d -= ljk * ljk_dk;
            h[j][k] = ljk;
        }
        if d <= 0.0 || d.is_nan() {
            return Err(DynamicsError::SingularInertia.into());
        }
        d_inv[j] = 1.0 / d;
        for i in j + 1..N {
            let mut s = h[i][j];
            for k in 0..j {
                s -= h[i][k] * h[j][k];
            }
            h[i][j] = s;
        }
    }
    Ok(d_inv)
}

/// Solves `L D L^T x = b` in place with the factor of [`ldlt_fixed`].
#[allow(clippy::needless_range_loop)]
#[inline]
fn ldlt_solve<const N: usize>(l: &[[f64; N]; N], d_inv: &[f64; N], b: &mut [f64]) {
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * b[k];
        }
        b[i] = s;
    }
    for i in 0..N {
        b[i] *= d_inv[i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= l[k][i] * b[k];
        }
        b[i] = s;
    }
}

/// [`evaluate`] for a spatial chain of N joints, fused into one pass over stack arrays:
/// kinematics (with the coordinate-axis and diagonal-inertia shortcuts), the feedback law of
/// eq. 2 and the contact terms of eq. 26, the bias torques (RNEA at q-ddot = 0, whose forward
/// pass also gives J-dot q-dot), H (CRBA), LDL^T, q-ddot, and the constraint force (eq. 24).
/// The same algorithms as [`crate::kinematics`], [`crate::dynamics`] and [`crate::constraint`],
/// checked against them in the tests. Leaves the workspace untouched.
#[allow(clippy::needless_range_loop)]
#[inline(never)]
fn evaluate_spatial<const N: usize>(
    robot: &Robot,
    law: &FeedbackLaw,
    contact: Option<&Contact>,
    st: &Stage,
    u: &mut [f64],
    qdd: &mut [f64],
) -> Result<TaskSample, SolveError> {
    let ((xd, xd_dot), q, qd, v) = (st.desired, st.q, st.qd, st.v);
    let (sigma, torque_out) = (st.sigma, st.torque_out);
    use nalgebra::{Matrix3, Vector3};
    let joints = robot.joints();
    let links = robot.links();
    let hints = robot.hints();
    let (q, qd, u, qdd) = (&q[..N], &qd[..N], &mut u[..N], &mut qdd[..N]);
    // kinematics
    let mut p = [Vector3::zeros(); N];
    let mut z = [Vector3::zeros(); N];
    let mut c = [Vector3::zeros(); N];
    let mut inertia = [Matrix3::zeros(); N];
    let mut r_parent = Matrix3::identity();
    let mut p_parent = Vector3::zeros();
    for i in 0..N {
        let pose =
            kinematics::place_link(&r_parent, &p_parent, &joints[i], &hints[i], &links[i], q[i]);
        (p[i], z[i], c[i], inertia[i]) = (pose.p, pose.z, pose.c, pose.inertia);
        r_parent = pose.rot;
        p_parent = pose.p;
    }
    let tool = p_parent + r_parent * robot.tool();
    let mut jac = [Vector3::zeros(); N];
    let mut xdot = Vector2::zeros();
    for i in 0..N {
        jac[i] = z[i].cross(&(tool - p[i]));
        xdot.x += jac[i].x * qd[i];
        xdot.y += jac[i].y * qd[i];
    }
    let x = Vector2::new(tool.x, tool.y);
    // feedback law (eq. 2) and the commanded pressing force (eq. 26)
    let f = law.task_force(x - xd, xdot - xd_dot, v);
    let mut a = [0.0; N];
    for i in 0..N {
        u[i] = -law.damping[i] * qd[i] - (jac[i].x * f.x + jac[i].y * f.y);
    }
    if let Some(ct) = contact {
        let push = ct.lambda_d - sigma;
        for i in 0..N {
            a[i] = ct.constraint.normal.dot(&jac[i]);
            u[i] -= a[i] * push;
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
        let w = z[i] * qd[i];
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
        qdd[i] = u[i] - z[i].dot(&n_next);
    }
    // H by composite bodies about the origin (as dynamics::mass_matrix)
    let mut twist = [Vector3::zeros(); N];
    for j in 0..N {
        twist[j] = p[j].cross(&z[j]);
    }
    let mut h = [[0.0; N]; N];
    let (mut m_c, mut s_c, mut i_c) = (0.0, Vector3::zeros(), Matrix3::zeros());
    for i in (0..N).rev() {
        let m = links[i].mass;
        m_c += m;
        s_c += m * c[i];
        i_c += inertia[i] + dynamics::parallel_axis(m, &c[i]);
        let nn = i_c * z[i] + s_c.cross(&twist[i]);
        let fi = m_c * twist[i] - s_c.cross(&z[i]);
        for j in 0..=i {
            h[i][j] = z[j].dot(&nn) + twist[j].dot(&fi);
        }
    }
    let d_inv = ldlt_fixed(&mut h)?;
    ldlt_solve(&h, &d_inv, qdd);
    // the constraint force (eq. 24) by the Schur complement
    let mut state = None;
    let mut min_joint_height = f64::INFINITY;
    if let Some(ct) = contact {
        let cn = &ct.constraint;
        let phi = cn.normal.dot(&tool) - cn.offset;
        state = Some(schur_constraint(
            &h,
            &d_inv,
            &a,
            qd,
            qdd,
            phi,
            cn.normal.dot(&jdot_qdot),
            &ct.stabilization,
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
        xd,
        xd_dot,
        contact: state,
        min_joint_height,
    })
}

/// [`evaluate`] for a turntable carrying a planar chain of M joints ([`Robot::is_turntable`]),
/// the hand-writing robot's shape, in planar arithmetic. With the arm's vertical plane
/// described by (ρ, h), horizontal distance from the vertical axis and height, and link a's
/// angle φ_a = Σ_{b<=a} s_b θ_b in that plane (s_b = ±1 from the axis sign), the kinetic energy
/// has no cross terms between the turntable and the plane:
///
/// `T = 1/2 H_11(θ) q-dot_1² + 1/2 θ-dot^T H_p(θ) θ-dot`,
/// `H_11 = I_zz,1 + m_1 ρ_c1² + Σ_a (m_a ρ_ca² + I_xx,a sin² φ_a + I_zz,a cos² φ_a)`,
///
/// H_p the planar inertia matrix of the chain with I_yy about its axes. Lagrange's equations
/// then give `H_11 q-ddot_1 + (Σ_b ∂H_11/∂θ_b θ-dot_b) q-dot_1 = τ_1` and
/// `H_p θ-ddot + c_p + g_p - 1/2 ∂H_11/∂θ q-dot_1² = τ_p`, with c_p, g_p from a planar RNEA and
/// `∂H_11/∂θ_b = Σ_{a>=b} 2 m_a ρ_ca ∂ρ_ca/∂θ_b + 2 (I_xx,a - I_zz,a) sin φ_a cos φ_a s_b`,
/// `∂ρ/∂θ_b = -s_b (h - h_b)`. Checked against the general spatial path over whole trials.
#[allow(clippy::needless_range_loop)]
#[inline(never)]
fn evaluate_turntable<const M: usize>(
    robot: &Robot,
    law: &FeedbackLaw,
    contact: Option<&Contact>,
    st: &Stage,
    u: &mut [f64],
    qdd: &mut [f64],
) -> Result<TaskSample, SolveError> {
    let ((xd, xd_dot), q, qd, v) = (st.desired, st.q, st.qd, st.v);
    let (sigma, torque_out) = (st.sigma, st.torque_out);
    let joints = robot.joints();
    let links = robot.links();
    let hints = robot.hints();
    let (w1, th, thd) = (qd[0], &q[1..=M], &qd[1..=M]);
    let (s1, c1) = crate::trig::sin_cos(q[0]);
    // the planar chain in (ρ, h): joint positions P, centres of mass C, the tool
    let mut sgn = [0.0; M];
    let (mut pr, mut ph, mut cr, mut ch) = ([0.0; M], [0.0; M], [0.0; M], [0.0; M]);
    let (mut sphi, mut cphi) = ([0.0; M], [0.0; M]);
    let (mut phi, mut c_prev, mut s_prev) = (0.0, 1.0, 0.0);
    let (mut r_prev, mut h_prev) = (0.0, joints[0].origin.z);
    for a in 0..M {
        let (j, link) = (&joints[a + 1], &links[a + 1]);
        sgn[a] = -hints[a + 1].axis.map_or(1.0, |(_, s)| s);
        let o = &j.origin;
        pr[a] = r_prev + c_prev * o.x - s_prev * o.z;
        ph[a] = h_prev + s_prev * o.x + c_prev * o.z;
        phi += sgn[a] * th[a];
        let (s, c) = crate::trig::sin_cos(phi);
        (sphi[a], cphi[a]) = (s, c);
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
    let x = Vector2::new(rt * c1, rt * s1);
    let rt_dot: f64 = (0..M).map(|b| drt[b] * thd[b]).sum();
    let xdot = Vector2::new(-rt * s1 * w1 + rt_dot * c1, rt * c1 * w1 + rt_dot * s1);
    // feedback law (eq. 2) and the commanded pressing force (eq. 26)
    let f = law.task_force(x - xd, xdot - xd_dot, v);
    u[0] = -law.damping[0] * w1 - rt * (-s1 * f.x + c1 * f.y);
    let f_radial = c1 * f.x + s1 * f.y;
    let push = contact.map_or(0.0, |ct| ct.lambda_d - sigma);
    for b in 0..M {
        u[b + 1] = -law.damping[b + 1] * thd[b] - drt[b] * f_radial;
        if contact.is_some() {
            u[b + 1] -= dht[b] * push;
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
    let mut h11 = l1.inertia[(2, 2)] + l1.mass * (l1.com.x * l1.com.x + l1.com.y * l1.com.y);
    let mut dh11 = [0.0; M];
    for a in 0..M {
        let l = &links[a + 1];
        let (ixx, izz) = (l.inertia[(0, 0)], l.inertia[(2, 2)]);
        h11 += l.mass * cr[a] * cr[a] + ixx * sphi[a] * sphi[a] + izz * cphi[a] * cphi[a];
        let rot = 2.0 * (ixx - izz) * sphi[a] * cphi[a];
        for b in 0..=a {
            dh11[b] += 2.0 * l.mass * cr[a] * (-sgn[b] * (ch[a] - ph[b])) + rot * sgn[b];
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
        tp[a] = u[a + 1] - (sgn[a] * moment - 0.5 * dh11[a] * w1 * w1);
    }
    let turn_bias: f64 = (0..M).map(|b| dh11[b] * thd[b]).sum::<f64>() * w1;
    qdd[0] = (u[0] - turn_bias) / h11;
    // H_p by composite bodies about the plane's origin, with I_yy about the axes
    let mut hp = [[0.0; M]; M];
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
            hp[a][b] = sgn[a] * sgn[b] * (nn + ph[b] * gr - pr[b] * gh);
        }
    }
    let d_inv = ldlt_fixed(&mut hp)?;
    ldlt_solve(&hp, &d_inv, &mut tp);
    // the constraint force (eq. 24), on the planar part only (A_1 = 0)
    let mut state = None;
    let mut min_joint_height = f64::INFINITY;
    if let Some(ct) = contact {
        state = Some(schur_constraint(
            &hp,
            &d_inv,
            &dht,
            thd,
            &mut tp,
            ht - ct.constraint.offset,
            tool_vert_acc,
            &ct.stabilization,
        )?);
        if torque_out {
            min_joint_height = ph
                .iter()
                .fold(f64::INFINITY, |m, h| m.min(h - ct.constraint.offset));
        }
    }
    qdd[1..=M].copy_from_slice(&tp);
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
        xd,
        xd_dot,
        contact: state,
        min_joint_height,
    })
}

/// The constraint force by the Schur complement of eq. 24's KKT system on an LDL^T-factored
/// inertia matrix: `y = H^-1 a`, `λ = (γ - a · q̈_0) / (a · y)`, `q̈ = q̈_0 + y λ`, with
/// `γ = -Ȧq̇ - 2 ζ ω φ̇ - ω² φ` (Baumgarte). `qdd` holds q̈_0 on entry, q̈ on return.
#[allow(clippy::too_many_arguments)]
#[inline]
fn schur_constraint<const K: usize>(
    h: &[[f64; K]; K],
    d_inv: &[f64; K],
    a: &[f64; K],
    qd: &[f64],
    qdd: &mut [f64],
    phi: f64,
    accel_bias: f64,
    stabilization: &Stabilization,
) -> Result<ContactState, SolveError> {
    let mut y = *a;
    ldlt_solve(h, d_inv, &mut y);
    let s: f64 = a.iter().zip(&y).map(|(a, y)| a * y).sum();
    if s.is_nan() || s <= 1e-300 {
        return Err(ConstraintError::Singular(s).into());
    }
    let phi_dot: f64 = a.iter().zip(qd).map(|(a, w)| a * w).sum();
    let Stabilization { omega, zeta } = *stabilization;
    let gamma = -accel_bias - 2.0 * zeta * omega * phi_dot - omega * omega * phi;
    let a_qdd0: f64 = a.iter().zip(qdd.iter()).map(|(a, q)| a * q).sum();
    let lambda = (gamma - a_qdd0) / s;
    for (q, y) in qdd.iter_mut().zip(&y) {
        *q += y * lambda;
    }
    Ok(ContactState {
        lambda,
        phi,
        phi_dot,
    })
}
