//! Recorder: the sampled signals of one trial ([`TrialRecord`]), the figures of merit computed
//! from them ([`metrics`]) and what the trials of a run say about learning ([`verdict`]).

pub mod metrics;
pub mod verdict;

pub use metrics::{ContactMetrics, LimitMetrics, MeasuredMetrics, PenMetrics, TrialMetrics};
pub use verdict::{Floor, Stop, Trend, Verdict, Watch};

use crate::model::Task;
use nalgebra::Vector3;

/// Length of the final window of the hold over which self-motion is measured (s).
pub const SELF_MOTION_WINDOW_S: f64 = 0.5;

/// Every signal of one trial on its time grid `t_k = k dt`, k = 0..N-1 (SI units).
///
/// Preallocated by [`TrialRecord::new`] (every signal) or [`TrialRecord::for_metrics`] (what the
/// learning update and the metrics read, the other fields empty); the simulator writes by index
/// and never grows it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRecord {
    /// Trial number, from 1.
    pub trial: usize,
    /// Number of joints.
    pub dof: usize,
    /// The task: which tool coordinates x holds (its first m components; the others are zero).
    pub task: Task,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Endpoint position x (m).
    pub x: Vec<Vector3<f64>>,
    /// Desired position x_d (m).
    pub x_d: Vec<Vector3<f64>>,
    /// Endpoint velocity x-dot (m/s).
    pub xdot: Vec<Vector3<f64>>,
    /// Desired velocity x_d-dot (m/s).
    pub xdot_d: Vec<Vector3<f64>>,
    /// Joint angles, sample-major (`q[k * dof + i]`, rad).
    pub q: Vec<f64>,
    /// Joint velocities, sample-major (rad/s).
    pub qdot: Vec<f64>,
    /// Feedforward v_n used in this trial (N).
    pub v: Vec<Vector3<f64>>,
    /// Joint torques u of eq. 2, sample-major (N m).
    pub u: Vec<f64>,
    /// Position error Δx = x - x_d (m).
    pub dx: Vec<Vector3<f64>>,
    /// Velocity error Δx-dot (m/s).
    pub dx_dot: Vec<Vector3<f64>>,
    /// Desired contact force λ_d (N), for constrained experiments.
    pub lambda_d: Option<f64>,
    /// Contact force λ (N), zero without contact.
    pub lambda: Vec<f64>,
    /// Learned force correction σ_n used in this trial (N, eq. 27).
    pub sigma: Vec<f64>,
    /// Constraint value φ (m): the pen's height above the paper.
    pub phi: Vec<f64>,
    /// Lowest height above the paper of joints 2..n (m); infinite without contact.
    pub min_joint_height: Vec<f64>,
    /// Whether the desired motion has the pen down at each sample (text and drawings: travel
    /// moves between strokes are pen up); empty for motions that never lift it.
    pub pen_down: Vec<bool>,
    /// With a pen that lifts between strokes, whether it is on the paper at each sample (the
    /// constraint active); empty otherwise.
    pub contact_phase: Vec<bool>,
    /// In an imperfect world, the task position error as the controller sees it: its nominal
    /// kinematics at its sensors' reading less x_d (m); between a digital controller's samples
    /// the reading is held, so `dx_meas + x_d` is constant there. What the learning update uses
    /// (at the controller's samples); empty in the ideal world, where it is `dx` (see
    /// [`learning_errors`](Self::learning_errors)).
    pub dx_meas: Vec<Vector3<f64>>,
    /// The velocity error as the controller sees it (m/s); empty in the ideal world.
    pub dx_dot_meas: Vec<Vector3<f64>>,
}

impl TrialRecord {
    /// A record for `samples` grid points and `dof` joints, zero-filled: [`bytes`](Self::bytes)
    /// of memory, unchecked (an experiment's grid is capped by its validation).
    /// Its task is x and y until a simulator fills it.
    pub fn new(samples: usize, dof: usize) -> Self {
        let z2 = vec![Vector3::zeros(); samples];
        Self {
            trial: 0,
            dof,
            task: Task::XY,
            t: vec![0.0; samples],
            x: z2.clone(),
            x_d: z2.clone(),
            xdot: z2.clone(),
            xdot_d: z2.clone(),
            q: vec![0.0; samples * dof],
            qdot: vec![0.0; samples * dof],
            v: z2.clone(),
            u: vec![0.0; samples * dof],
            dx: z2.clone(),
            dx_dot: z2,
            lambda_d: None,
            lambda: vec![0.0; samples],
            sigma: vec![0.0; samples],
            phi: vec![0.0; samples],
            min_joint_height: vec![f64::INFINITY; samples],
            pen_down: Vec::new(),
            contact_phase: Vec::new(),
            dx_meas: Vec::new(),
            dx_dot_meas: Vec::new(),
        }
    }

    /// A record of only what the learning update and [`metrics`](Self::metrics) read: t, Δx,
    /// Δx-dot, q-dot, u, λ, φ, the joints' height (and q when `with_q`, for joint-limit
    /// metrics); x, x_d, their rates, v, σ and (without `with_q`) q are left empty and are not
    /// written. For runs that keep nothing but metrics, such as sweeps: about half the memory
    /// and the writes of [`new`](Self::new). Only the ideal world's simulators fill it (see
    /// [`Learner::new_metrics_record`](crate::Learner::new_metrics_record)).
    pub fn for_metrics(samples: usize, dof: usize, with_q: bool) -> Self {
        let mut rec = Self::new(0, dof);
        let z2 = vec![Vector3::zeros(); samples];
        rec.t = vec![0.0; samples];
        rec.dx = z2.clone();
        rec.dx_dot = z2;
        rec.qdot = vec![0.0; samples * dof];
        rec.u = vec![0.0; samples * dof];
        rec.lambda = vec![0.0; samples];
        rec.phi = vec![0.0; samples];
        rec.min_joint_height = vec![f64::INFINITY; samples];
        if with_q {
            rec.q = vec![0.0; samples * dof];
        }
        rec
    }

    /// Whether this record holds every signal, as [`new`](Self::new) makes it, rather than
    /// only the metrics' ([`for_metrics`](Self::for_metrics)).
    pub fn is_full(&self) -> bool {
        self.x.len() == self.t.len()
    }

    /// The errors the learning update reads: the controller's view in an imperfect world, the
    /// true errors in the ideal one.
    pub fn learning_errors(&self) -> (&[Vector3<f64>], &[Vector3<f64>]) {
        if self.dx_meas.is_empty() {
            (&self.dx, &self.dx_dot)
        } else {
            (&self.dx_meas, &self.dx_dot_meas)
        }
    }

    /// Heap bytes of a record of `samples` grid points and `dof` joints.
    pub fn bytes(samples: usize, dof: usize) -> usize {
        // t, x, x_d, xdot, xdot_d, v, dx, dx_dot, lambda, sigma, phi, min_joint_height; q, qdot, u
        let per_sample = 8 * (1 + 7 * 3 + 4) + 8 * 3 * dof;
        samples.saturating_mul(per_sample)
    }

    /// Number of samples N.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Joint angles at sample k.
    pub fn q_at(&self, k: usize) -> &[f64] {
        &self.q[k * self.dof..(k + 1) * self.dof]
    }

    /// Joint velocities at sample k.
    pub fn qdot_at(&self, k: usize) -> &[f64] {
        &self.qdot[k * self.dof..(k + 1) * self.dof]
    }

    /// Torques at sample k.
    pub fn u_at(&self, k: usize) -> &[f64] {
        &self.u[k * self.dof..(k + 1) * self.dof]
    }
}
