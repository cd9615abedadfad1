//! The theory of Section II made computable: the ideal motion q_d(t) and the ideal input v_d(t)
//! that the learning converges to (eqs. 5-13, 30-31), and per-trial checks of the convergence
//! argument: the input error |v_n - v_d|, the energy E_dn of eq. 18, the dissipation of eq. 17
//! and the eigenvalues of (J_n^+)^T C J_n^+ whose positive definiteness Appendix A assumes.
//!
//! # The ideal motion
//!
//! Joint velocities split into task and null-space parts (eq. 5): `q-dot = J^+ x-dot + P y-dot`
//! with `J^+ = J^T (J J^T)^-1` (eq. 6) and P an n×(n-2) orthonormal basis of the null space of J
//! (`J P = 0`, `P^T P = I`). The ideal motion follows the desired path exactly, `x-dot = x_d-dot`,
//! and its null-space coordinates obey the second block row of eq. 11 (eq. 13), integrated with
//! `y-dot_d(0) = 0` (eqs. 30-31). In joint terms that row reads
//! `P^T (H q-ddot + h + C q-dot) = 0` with
//! `q-ddot = d/dt(J^+) x_d-dot + J^+ x_d-ddot + P-dot y-dot + P y-ddot`, which gives y-ddot from
//! `H_22 = P^T H P`. The first block row then gives the ideal input,
//! `v_d = (J^+)^T (H q-ddot + h + C q-dot)`.
//!
//! # The choice of P
//!
//! P must be continuous along the motion. Within each integration step it is a smooth function
//! of q: the null-space projection of a reference basis P_ref, orthonormalised symmetrically
//! (Löwdin): `N = (I - J^+ J) P_ref`, `P = N (N^T N)^-1/2`, the orthonormal basis of the null
//! space closest to P_ref. P_ref starts as the null space of J(q(0)) (from the eigenvectors of
//! J^T J) and is re-anchored to P(q) after every step, which leaves P unchanged there (P is
//! already in the null space and orthonormal), so P is continuous along the whole motion and
//! follows the null space however far it turns. The *basis margin*, the smallest singular value
//! of N within a step, says how far it turned in one step (1 = not at all). d/dt(J^+) and P-dot
//! are directional derivatives along q-dot, by central differences.

use crate::dynamics;
use crate::experiment::Experiment;
use crate::kinematics::{self, RobotData};
use crate::model::JointVector;
use crate::model::Robot;
use crate::record::TrialRecord;
use nalgebra::{DMatrix, DVector, Vector3};

/// Condition number of J J^T above which a posture counts as near-singular.
pub const NEAR_SINGULAR: f64 = 1e6;
/// Condition number of J J^T above which the analysis stops.
pub const SINGULAR: f64 = 1e12;

/// Why the ideal motion could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdealError {
    /// The experiment breaks a rule of [`Experiment::validate`].
    #[error(transparent)]
    Invalid(#[from] crate::ExperimentError),
    /// The theory of Section II is for a free endpoint.
    #[error(
        "the ideal input of Section II is defined for a free endpoint; this experiment holds the pen on a contact plane"
    )]
    Constrained,
    /// The task has as many coordinates as the arm has joints, or more.
    #[error("the arm has {dof} joints, fewer than the task's {task} coordinates")]
    TooFewJoints {
        /// Joints.
        dof: usize,
        /// Task coordinates m.
        task: usize,
    },
    /// J J^T is singular.
    #[error(
        "t = {t:.4} s: J J^T is singular (condition number {condition:.3e}); the arm is stretched or folded onto a singular posture"
    )]
    Singular {
        /// Time (s).
        t: f64,
        /// Condition number of J J^T.
        condition: f64,
    },
    /// The continuous null-space basis lost rank.
    #[error(
        "t = {t:.4} s: the null space turned away from its initial basis (margin {margin:.3e}); the basis cannot be continued"
    )]
    Basis {
        /// Time (s).
        t: f64,
        /// Smallest singular value of the projected reference basis.
        margin: f64,
    },
    /// A quantity became non-finite.
    #[error("t = {t:.4} s: the ideal motion is not finite")]
    NonFinite {
        /// Time (s).
        t: f64,
    },
}

/// J, J^+, P at one posture.
struct Frame {
    jplus: DMatrix<f64>,
    p: DMatrix<f64>,
    condition: f64,
    margin: f64,
}

/// Condition number and inverse of a symmetric positive 2×2 matrix [[a, b], [b, c]].
fn sym2(a: f64, b: f64, c: f64) -> (f64, f64, f64) {
    let tr = 0.5 * (a + c);
    let d = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    (tr + d, tr - d, a * c - b * b)
}

/// J (m×n) after forward kinematics at q, its pseudo-inverse J^+ = J^T (J J^T)^-1 (eq. 6) and
/// the condition number of J J^T.
fn pseudo_inverse(
    robot: &Robot,
    ws: &mut RobotData,
    q: &[f64],
) -> (DMatrix<f64>, DMatrix<f64>, f64) {
    let n = q.len();
    kinematics::forward_kinematics(robot, ws, q);
    let m = ws.task_dim();
    let jac = DMatrix::from_fn(m, n, |r, c| ws.task_jacobian(r, c));
    let jjt = &jac * jac.transpose();
    if m != 2 {
        let eig = jjt.clone().symmetric_eigen().eigenvalues;
        let (hi, lo) = (eig.max(), eig.min());
        let condition = if lo > 0.0 { hi / lo } else { f64::INFINITY };
        let inv = jjt
            .try_inverse()
            .unwrap_or_else(|| DMatrix::from_element(m, m, f64::NAN));
        return (jac.clone(), jac.transpose() * inv, condition);
    }
    let (hi, lo, det) = sym2(jjt[(0, 0)], jjt[(0, 1)], jjt[(1, 1)]);
    let condition = if lo > 0.0 { hi / lo } else { f64::INFINITY };
    let inv = DMatrix::from_row_slice(
        2,
        2,
        &[
            jjt[(1, 1)] / det,
            -jjt[(0, 1)] / det,
            -jjt[(1, 0)] / det,
            jjt[(0, 0)] / det,
        ],
    );
    let jplus = jac.transpose() * inv;
    (jac, jplus, condition)
}

fn frame(robot: &Robot, ws: &mut RobotData, q: &[f64], p_ref: &DMatrix<f64>) -> Frame {
    let n = q.len();
    let (jac, jplus, condition) = pseudo_inverse(robot, ws, q);
    let m = p_ref.ncols();
    let (p, margin) = if m == 0 {
        (DMatrix::zeros(n, 0), 1.0)
    } else {
        let proj = DMatrix::identity(n, n) - &jplus * &jac;
        let nmat = proj * p_ref;
        let eig = (nmat.transpose() * &nmat).symmetric_eigen();
        let margin = eig.eigenvalues.min().max(0.0).sqrt();
        let inv_sqrt = &eig.eigenvectors
            * DMatrix::from_diagonal(
                &eig.eigenvalues
                    .map(|l| if l > 0.0 { 1.0 / l.sqrt() } else { 0.0 }),
            )
            * eig.eigenvectors.transpose();
        (nmat * inv_sqrt, margin)
    };
    Frame {
        jplus,
        p,
        condition,
        margin,
    }
}

/// The ideal motion and input on the experiment's grid.
#[derive(Clone, Debug)]
pub struct IdealMotion {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Ideal joint angles q_d (rad).
    pub q: Vec<JointVector>,
    /// Ideal joint velocities (rad/s).
    pub qdot: Vec<JointVector>,
    /// Ideal joint accelerations (rad/s²).
    pub qddot: Vec<JointVector>,
    /// Null-space velocities y-dot_d (n - 2 per sample).
    pub ydot_d: Vec<Vec<f64>>,
    /// Ideal input v_d (N), eq. 11.
    pub v: Vec<Vector3<f64>>,
    /// |x(q_d(t)) - x_d(t)| (m): how well the ideal joint motion reproduces the path.
    pub path_error: Vec<f64>,
    /// Largest condition number of J J^T along the motion, and when.
    pub worst_condition: (f64, f64),
    /// Smallest basis margin along the motion: how far the null space turned within one step
    /// (1 = not at all).
    pub basis_margin: f64,
}

impl IdealMotion {
    /// Largest path error (m).
    pub fn max_path_error(&self) -> f64 {
        self.path_error.iter().fold(0.0, |m, e| m.max(*e))
    }
    /// RMS over the samples of |v_d| (N).
    pub fn rms_input(&self) -> f64 {
        (self.v.iter().map(|v| v.norm_squared()).sum::<f64>() / self.v.len().max(1) as f64).sqrt()
    }
    /// True if the motion passes near a singular posture.
    pub fn near_singular(&self) -> bool {
        self.worst_condition.0 > NEAR_SINGULAR
    }
}

struct Rhs<'a> {
    exp: &'a Experiment,
    ws: RobotData,
    c: JointVector,
    p_ref: DMatrix<f64>,
}

/// What one evaluation of eqs. 30-31 gives.
struct Deriv {
    qdot: DVector<f64>,
    ydd: DVector<f64>,
    qddot: DVector<f64>,
    v: Vector3<f64>,
    condition: f64,
    margin: f64,
}

impl Rhs<'_> {
    fn eval(&mut self, t: f64, q: &DVector<f64>, y: &DVector<f64>) -> Result<Deriv, IdealError> {
        let exp = self.exp;
        let robot = &exp.robot;
        let n = q.len();
        let f0 = frame(robot, &mut self.ws, q.as_slice(), &self.p_ref);
        if f0.condition.is_nan() || f0.condition >= SINGULAR {
            return Err(IdealError::Singular {
                t,
                condition: f0.condition,
            });
        }
        if f0.margin < 1e-3 {
            return Err(IdealError::Basis {
                t,
                margin: f0.margin,
            });
        }
        let (_, xdot_d) = exp.motion.desired(t);
        let xdd = exp.motion.acceleration(t);
        let task = self.ws.task_dim();
        let xv = DVector::from_column_slice(&xdot_d.as_slice()[..task]);
        let xa = DVector::from_column_slice(&xdd.as_slice()[..task]);
        // eq. 30: q-dot = J^+ x_d-dot + P y-dot
        let qdot = &f0.jplus * &xv + &f0.p * y;
        // directional derivatives of J^+ and P along q-dot
        let speed = qdot.norm();
        let (djp, dp) = if speed > 0.0 {
            let eps = 1e-6 / speed;
            let fp = frame(
                robot,
                &mut self.ws,
                (q + &qdot * eps).as_slice(),
                &self.p_ref,
            );
            let fm = frame(
                robot,
                &mut self.ws,
                (q - &qdot * eps).as_slice(),
                &self.p_ref,
            );
            (
                (fp.jplus - fm.jplus) / (2.0 * eps),
                (fp.p - fm.p) / (2.0 * eps),
            )
        } else {
            (DMatrix::zeros(n, task), DMatrix::zeros(n, f0.p.ncols()))
        };
        // dynamics at (q, q-dot): H, h (less g if the law compensates gravity), C q-dot
        kinematics::forward_kinematics(robot, &mut self.ws, q.as_slice());
        dynamics::mass_matrix(robot, &mut self.ws);
        let h_mat = DMatrix::from_fn(n, n, |i, j| self.ws.mass_matrix(i, j));
        let mut h = dynamics::bias_torques(robot, &mut self.ws, qdot.as_slice());
        if exp.gravity_compensation {
            let g = dynamics::gravity_torques(robot, &mut self.ws);
            for i in 0..n {
                h[i] -= g[i];
            }
        }
        let nonlinear = DVector::from_fn(n, |i, _| h[i] + self.c[i] * qdot[i]);
        // eq. 31 in joint terms: P^T (H (a0 + P y-ddot) + h + C q-dot) = 0
        let a0 = &djp * &xv + &f0.jplus * &xa + &dp * y;
        let m = f0.p.ncols();
        let ydd = if m > 0 {
            let h22 = f0.p.transpose() * &h_mat * &f0.p;
            let rhs = -(f0.p.transpose() * (&h_mat * &a0 + &nonlinear));
            h22.cholesky()
                .map(|ch| ch.solve(&rhs))
                .ok_or(IdealError::NonFinite { t })?
        } else {
            DVector::zeros(0)
        };
        let qddot = &a0 + &f0.p * &ydd;
        // eq. 11, first block row: v_d = J^+T (H q-ddot + h + C q-dot)
        let force = f0.jplus.transpose() * (&h_mat * &qddot + &nonlinear);
        Ok(Deriv {
            qdot,
            ydd,
            qddot,
            v: Vector3::from_fn(|i, _| if i < task { force[i] } else { 0.0 }),
            condition: f0.condition,
            margin: f0.margin,
        })
    }
}

/// Integrates eqs. 30-31 by RK4 on the experiment's grid from q(0) with y-dot_d(0) = 0 and
/// returns the ideal motion and input v_d (eq. 11).
pub fn ideal_motion(exp: &Experiment) -> Result<IdealMotion, IdealError> {
    exp.validate()?;
    if exp.contact.is_some() {
        return Err(IdealError::Constrained);
    }
    let n = exp.robot.dof();
    let task = exp.robot.task().dim();
    if n < task {
        return Err(IdealError::TooFewJoints { dof: n, task });
    }
    let mut ws = RobotData::new(&exp.robot);
    // reference null-space basis: the last n - m right singular vectors of J(q(0))
    kinematics::forward_kinematics(&exp.robot, &mut ws, &exp.q0);
    let j0 = DMatrix::from_fn(task, n, |r, c| ws.task_jacobian(r, c));
    let p_ref = if n > task {
        let svd = (j0.transpose() * &j0).symmetric_eigen();
        // eigenvectors of J^T J with the n - m smallest eigenvalues (zero) span the null space
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&a, &b| svd.eigenvalues[a].total_cmp(&svd.eigenvalues[b]));
        DMatrix::from_fn(n, n - task, |r, c| svd.eigenvectors[(r, idx[c])])
    } else {
        DMatrix::zeros(n, 0)
    };
    let mut rhs = Rhs {
        exp,
        ws,
        c: exp.loop_damping(),
        p_ref,
    };
    let samples = exp.samples();
    let dt = exp.dt;
    let m = n - task;
    let mut q = DVector::from_column_slice(&exp.q0);
    let mut y = DVector::zeros(m);
    let mut out = IdealMotion {
        t: Vec::with_capacity(samples),
        q: Vec::with_capacity(samples),
        qdot: Vec::with_capacity(samples),
        qddot: Vec::with_capacity(samples),
        ydot_d: Vec::with_capacity(samples),
        v: Vec::with_capacity(samples),
        path_error: Vec::with_capacity(samples),
        worst_condition: (0.0, 0.0),
        basis_margin: 1.0,
    };
    let mut ws = RobotData::new(&exp.robot);
    for k in 0..samples {
        let t = k as f64 * dt;
        let d1 = rhs.eval(t, &q, &y)?;
        // record the sample
        kinematics::forward_kinematics(&exp.robot, &mut ws, q.as_slice());
        let (x_d, _) = exp.motion.desired(t);
        out.t.push(t);
        out.q.push(JointVector::from_slice(q.as_slice()));
        out.qdot.push(JointVector::from_slice(d1.qdot.as_slice()));
        out.qddot.push(JointVector::from_slice(d1.qddot.as_slice()));
        out.ydot_d.push(y.as_slice().to_vec());
        out.v.push(d1.v);
        out.path_error.push((ws.task_position() - x_d).norm());
        if d1.condition > out.worst_condition.0 {
            out.worst_condition = (d1.condition, t);
        }
        out.basis_margin = out.basis_margin.min(d1.margin);
        if !(d1.v.x.is_finite() && d1.v.y.is_finite()) {
            return Err(IdealError::NonFinite { t });
        }
        if k + 1 == samples {
            break;
        }
        // RK4 on (q, y-dot)
        let d2 = rhs.eval(
            t + 0.5 * dt,
            &(&q + &d1.qdot * (0.5 * dt)),
            &(&y + &d1.ydd * (0.5 * dt)),
        )?;
        let d3 = rhs.eval(
            t + 0.5 * dt,
            &(&q + &d2.qdot * (0.5 * dt)),
            &(&y + &d2.ydd * (0.5 * dt)),
        )?;
        let d4 = rhs.eval(t + dt, &(&q + &d3.qdot * dt), &(&y + &d3.ydd * dt))?;
        q += (&d1.qdot + &d2.qdot * 2.0 + &d3.qdot * 2.0 + &d4.qdot) * (dt / 6.0);
        y += (&d1.ydd + &d2.ydd * 2.0 + &d3.ydd * 2.0 + &d4.ydd) * (dt / 6.0);
        // re-anchor the basis where the step ended: P(q) is unchanged there, continuous onwards
        if m > 0 {
            let f = frame(&exp.robot, &mut ws, q.as_slice(), &rhs.p_ref);
            rhs.p_ref = f.p;
        }
    }
    Ok(out)
}

/// The convergence quantities of one trial against the ideal motion.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialAnalysis {
    /// Trial number.
    pub trial: usize,
    /// RMS over t of |v_n(t) - v_d(t)| (N).
    pub rms_input_error: f64,
    /// Smallest eigenvalue of (J_n^+)^T C J_n^+ over the trial (N s/m), and when; C here is
    /// the loop's joint damping, the controller's plus the robot's own
    /// ([`Experiment::loop_damping`]).
    pub min_eigenvalue: (f64, f64),
    /// The m eigenvalues at every sample, ascending.
    pub eigenvalues: Vec<Vec<f64>>,
    /// E_dn at the end of the trial (eq. 18, linearised about q_d) (J).
    pub energy_final: f64,
    /// ∫ ζ_1 √k |Δx-dot|² + Δq-dot^T C Δq-dot dt over the trial (C as above), the integral of
    /// eq. 17 (J).
    pub dissipation: f64,
    /// ∫ Δx-dot^T Δv dt, the supply of eq. 17 (J).
    pub supply: f64,
    /// Largest condition number of J_n J_n^T over the trial, and when.
    pub worst_condition: (f64, f64),
}

/// Evaluates one recorded trial against the ideal motion.
///
/// In the linearised view of eqs. 15-18, (Δx-dot, Δy-dot) = Q_d^-1 Δq-dot, so
/// `E_dn = 1/2 Δq-dot^T H(q_d) Δq-dot + 1/2 k |Δx|²` and the dissipation's second term is
/// `Δq-dot^T C Δq-dot` (C with the robot's own joint damping added), whatever the choice of P.
pub fn analyze_trial(exp: &Experiment, ideal: &IdealMotion, rec: &TrialRecord) -> TrialAnalysis {
    let robot = &exp.robot;
    let n = robot.dof();
    let c = exp.loop_damping();
    let mut ws = RobotData::new(robot);
    let (k, z1) = (exp.gains.k, exp.gains.zeta1);
    let len = rec.len().min(ideal.t.len());
    let mut sum_dv = 0.0;
    let mut eigenvalues = Vec::with_capacity(len);
    let mut min_eig = (f64::INFINITY, 0.0);
    let mut worst = (0.0, 0.0);
    let mut dissipation = 0.0;
    let mut supply = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..len {
        let dv = rec.v[i] - ideal.v[i];
        sum_dv += dv.norm_squared();
        // (J^+)^T C J^+ at the trial's posture
        let (_, jplus, cond) = pseudo_inverse(robot, &mut ws, rec.q_at(i));
        if cond > worst.0 {
            worst = (cond, rec.t[i]);
        }
        let task = jplus.ncols();
        let eig = if cond < SINGULAR {
            let m = jplus.transpose()
                * DMatrix::from_diagonal(&DVector::from_column_slice(&c))
                * &jplus;
            if task == 2 {
                let (big, small, _) = sym2(m[(0, 0)], 0.5 * (m[(0, 1)] + m[(1, 0)]), m[(1, 1)]);
                vec![small, big]
            } else {
                let sym = (&m + m.transpose()) * 0.5;
                let mut e: Vec<f64> = sym.symmetric_eigen().eigenvalues.iter().copied().collect();
                e.sort_by(f64::total_cmp);
                e
            }
        } else {
            vec![f64::NAN; task]
        };
        if eig[0] < min_eig.0 {
            min_eig = (eig[0], rec.t[i]);
        }
        eigenvalues.push(eig);
        // dissipation and supply integrands (trapezoid)
        let dq: Vec<f64> = (0..n)
            .map(|j| rec.qdot_at(i)[j] - ideal.qdot[i][j])
            .collect();
        let dxd = rec.dx_dot[i];
        let diss =
            z1 * k.sqrt() * dxd.norm_squared() + (0..n).map(|j| c[j] * dq[j] * dq[j]).sum::<f64>();
        let sup = dxd.dot(&dv);
        if let Some((pd, ps)) = prev {
            let dt = rec.t[i] - rec.t[i - 1];
            dissipation += 0.5 * dt * (pd + diss);
            supply += 0.5 * dt * (ps + sup);
        }
        prev = Some((diss, sup));
    }
    // E_dn at the last sample
    let last = len - 1;
    kinematics::forward_kinematics(robot, &mut ws, &ideal.q[last]);
    dynamics::mass_matrix(robot, &mut ws);
    let dq: Vec<f64> = (0..n)
        .map(|j| rec.qdot_at(last)[j] - ideal.qdot[last][j])
        .collect();
    let mut kinetic = 0.0;
    for i in 0..n {
        for j in 0..n {
            kinetic += dq[i] * ws.mass_matrix(i, j) * dq[j];
        }
    }
    let energy_final = 0.5 * kinetic + 0.5 * k * rec.dx[last].norm_squared();
    TrialAnalysis {
        trial: rec.trial,
        rms_input_error: (sum_dv / len as f64).sqrt(),
        min_eigenvalue: min_eig,
        eigenvalues,
        energy_final,
        dissipation,
        supply,
        worst_condition: worst,
    }
}
