//! An experiment (robot, start posture, desired motion, gains, learning law, grid) and the
//! learning loop that runs it trial after trial.

use crate::constraint::{PointOnPlane, Stabilization};
use crate::control::{FeedbackLaw, TaskGains, damping_from_inertia};
use crate::dynamics;
use crate::jvec::JointVector;
use crate::kinematics::{self, Workspace};
use crate::learning::{ForceLearning, LearningLaw};
use crate::model::Robot;
use crate::record::{TrialMetrics, TrialRecord};
use crate::sim::{Contact, SimError, Simulator};
use crate::trajectory::DesiredMotion;
use nalgebra::Vector2;
use std::sync::Arc;

/// How the joint damping C = diag(c_i) of eq. 2 is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Damping {
    /// From H(q(0)) by eq. 21 with ζ_0.
    FromInertia,
    /// Given c_i (N m s).
    Given(Vec<f64>),
}

/// Why an experiment cannot be run as specified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    /// A scalar parameter out of range.
    #[error("{field} = {value} {reason}")]
    Parameter {
        /// Parameter name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// A joint list of the wrong length.
    #[error("{field} has {got} entries, the robot has {expected} joints")]
    Length {
        /// Parameter name.
        field: &'static str,
        /// Entries given.
        got: usize,
        /// Joints of the robot.
        expected: usize,
    },
    /// The start posture does not satisfy the contact constraint.
    #[error("q0 puts the pen {phi:.3e} m {side} the paper (|phi| must be below {tol:e} m)")]
    OffConstraint {
        /// φ(q0) (m).
        phi: f64,
        /// "above" or "below".
        side: &'static str,
        /// Tolerance (m).
        tol: f64,
    },
    /// dt does not divide the horizon T + hold into a whole number of steps.
    #[error("dt = {dt} s does not divide the horizon T + hold = {horizon} s into whole steps")]
    Grid {
        /// Step (s).
        dt: f64,
        /// Horizon (s).
        horizon: f64,
    },
}

/// The pen held on the paper and the learning of its pressing force (Section IV).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSetup {
    /// The constraint φ(q) = 0 (eq. 25 for the paper z = 0).
    pub constraint: PointOnPlane,
    /// Drift stabilisation.
    pub stabilization: Stabilization,
    /// Desired contact force λ_d (N), positive.
    pub lambda_d: f64,
    /// Force learning gain Λ of eq. 27.
    pub force_gain: f64,
    /// Project onto the constraint after every step.
    pub project: bool,
}

/// The number of steps of length `dt` in `horizon` if it is a whole number (to a relative 1e-6)
/// and at least one, else `None`.
pub fn whole_steps(horizon: f64, dt: f64) -> Option<usize> {
    let steps = horizon / dt;
    ((steps - steps.round()).abs() <= 1e-6 * steps.max(1.0) && steps.round() >= 1.0)
        .then(|| steps.round() as usize)
}

/// Largest |φ(q(0))| accepted as "on the paper" (m).
pub const CONSTRAINT_TOLERANCE: f64 = 1e-9;

/// Everything that defines one learning experiment. Plain data: build it in code or from a file.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Name, used for output folders and reports.
    pub name: String,
    /// The robot.
    pub robot: Robot,
    /// Start posture q(0) of every trial (rad); every trial starts at rest.
    pub q0: JointVector,
    /// Desired endpoint motion over [0, T], held after T.
    pub motion: Arc<dyn DesiredMotion>,
    /// Hold time after T (s); the paper uses 1 s.
    pub hold: f64,
    /// Feedback gains of eq. 2.
    pub gains: TaskGains,
    /// Joint damping choice.
    pub damping: Damping,
    /// Learning law (eq. 3, eq. 23, ...).
    pub learning: Arc<dyn LearningLaw>,
    /// Number of trials.
    pub trials: usize,
    /// Integration step (s), default 1e-3.
    pub dt: f64,
    /// Runaway limit on any joint speed (rad/s).
    pub max_joint_speed: f64,
    /// Add g(q) to the torques (eq. 26).
    pub gravity_compensation: bool,
    /// The pen on the paper, for constrained experiments.
    pub contact: Option<ContactSetup>,
}

impl Experiment {
    /// Horizon of one trial, T + hold (s).
    pub fn horizon(&self) -> f64 {
        self.motion.duration() + self.hold
    }

    /// Number of grid samples N = horizon/dt + 1.
    pub fn samples(&self) -> usize {
        (self.horizon() / self.dt).round() as usize + 1
    }

    /// Checks the ranges the algorithms rely on.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let positive = |field, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(ExperimentError::Parameter {
                    field,
                    value,
                    reason: "must be positive and finite",
                })
            }
        };
        positive("dt", self.dt)?;
        positive("k", self.gains.k)?;
        positive("zeta1", self.gains.zeta1)?;
        positive("duration", self.motion.duration())?;
        positive("max_joint_speed", self.max_joint_speed)?;
        if matches!(self.damping, Damping::FromInertia) {
            positive("zeta0", self.gains.zeta0)?;
        }
        if !(self.hold >= 0.0 && self.hold.is_finite()) {
            return Err(ExperimentError::Parameter {
                field: "hold",
                value: self.hold,
                reason: "must be non-negative and finite",
            });
        }
        if self.trials == 0 {
            return Err(ExperimentError::Parameter {
                field: "trials",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if self.q0.len() != self.robot.dof() {
            return Err(ExperimentError::Length {
                field: "q0",
                got: self.q0.len(),
                expected: self.robot.dof(),
            });
        }
        if let Damping::Given(c) = &self.damping {
            if c.len() != self.robot.dof() {
                return Err(ExperimentError::Length {
                    field: "damping",
                    got: c.len(),
                    expected: self.robot.dof(),
                });
            }
            if let Some(&bad) = c.iter().find(|c| !(**c >= 0.0 && c.is_finite())) {
                return Err(ExperimentError::Parameter {
                    field: "damping",
                    value: bad,
                    reason: "must be non-negative and finite",
                });
            }
        }
        if let Some(c) = &self.contact {
            positive("lambda_d", c.lambda_d)?;
            for (field, value) in [
                ("force_gain", c.force_gain),
                ("stabilization omega", c.stabilization.omega),
                ("stabilization zeta", c.stabilization.zeta),
            ] {
                if !(value >= 0.0 && value.is_finite()) {
                    return Err(ExperimentError::Parameter {
                        field,
                        value,
                        reason: "must be non-negative and finite",
                    });
                }
            }
            let phi = self.start_constraint_value().unwrap_or(0.0);
            if phi.abs() > CONSTRAINT_TOLERANCE {
                return Err(ExperimentError::OffConstraint {
                    phi: phi.abs(),
                    side: if phi > 0.0 { "above" } else { "below" },
                    tol: CONSTRAINT_TOLERANCE,
                });
            }
        }
        if whole_steps(self.horizon(), self.dt).is_none() {
            return Err(ExperimentError::Grid {
                dt: self.dt,
                horizon: self.horizon(),
            });
        }
        Ok(())
    }

    /// H(q(0)) (row-major) and the workspace evaluated at q(0).
    pub fn start_workspace(&self) -> Workspace {
        let mut ws = Workspace::new(&self.robot);
        kinematics::forward_kinematics(&self.robot, &mut ws, &self.q0);
        dynamics::mass_matrix(&self.robot, &mut ws);
        ws
    }

    /// φ(q(0)) for constrained experiments (m).
    pub fn start_constraint_value(&self) -> Option<f64> {
        let c = self.contact?;
        let mut ws = Workspace::new(&self.robot);
        kinematics::forward_kinematics(&self.robot, &mut ws, &self.q0);
        Some(c.constraint.phi(&ws))
    }

    /// The posture nearest q(0) (minimum-norm Newton steps) that satisfies the constraint, for
    /// constrained experiments whose q(0) is off the paper.
    pub fn projected_start_posture(&self) -> Option<JointVector> {
        let c = self.contact?;
        let mut ws = Workspace::new(&self.robot);
        let mut q = self.q0;
        let mut a = JointVector::zeros(q.len());
        c.constraint
            .project_positions(&self.robot, &mut ws, &mut q, &mut a, 50, 1e-14)
            .then_some(q)
    }

    /// The joint damping c_i actually used (eq. 21 or given).
    pub fn damping_values(&self) -> JointVector {
        match &self.damping {
            Damping::Given(c) => JointVector::from_slice(c),
            Damping::FromInertia => {
                damping_from_inertia(&self.start_workspace(), self.gains.k, self.gains.zeta0)
            }
        }
    }

    /// True when the learning gain meets the sufficient condition 0 < Φ < 2 ζ_1 √k.
    pub fn condition_holds(&self) -> bool {
        let phi = self.learning.phi();
        phi > 0.0 && phi < self.gains.phi_bound()
    }

    /// The learning loop for this experiment, with v_1 = 0.
    pub fn learner(&self) -> Result<Learner, ExperimentError> {
        self.validate()?;
        let law = FeedbackLaw {
            gains: self.gains,
            damping: self.damping_values(),
            gravity_compensation: self.gravity_compensation,
        };
        let contact = self.contact.map(|c| Contact {
            constraint: c.constraint,
            stabilization: c.stabilization,
            lambda_d: c.lambda_d,
            project: c.project,
        });
        let force = self.contact.map(|c| ForceLearning {
            lambda_d: c.lambda_d,
            gain: c.force_gain,
        });
        let samples = self.samples();
        Ok(Learner {
            sim: Simulator::new(
                self.robot.clone(),
                law,
                self.motion.clone(),
                contact,
                self.q0,
                self.dt,
                samples,
                self.max_joint_speed,
            ),
            law: self.learning.clone(),
            force,
            v: vec![Vector2::zeros(); samples],
            sigma: vec![0.0; samples],
            trials_done: 0,
            motion_end: self.motion.duration(),
        })
    }

    /// Runs every trial, calling `on_trial` after each, and returns all records.
    pub fn run(
        &self,
        mut on_trial: impl FnMut(&TrialRecord, &TrialMetrics),
    ) -> Result<Vec<TrialRecord>, RunError> {
        let mut learner = self.learner()?;
        let mut records = Vec::with_capacity(self.trials);
        for _ in 0..self.trials {
            let mut rec = learner.new_record();
            let m = learner.run_trial(&mut rec)?;
            on_trial(&rec, &m);
            records.push(rec);
        }
        Ok(records)
    }
}

/// Either the experiment was invalid or a trial failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// Invalid experiment.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// A trial stopped.
    #[error(transparent)]
    Simulation(#[from] SimError),
}

/// The learning loop: runs a trial with the current v_n, then applies the learning law.
#[derive(Debug)]
pub struct Learner {
    sim: Simulator,
    law: Arc<dyn LearningLaw>,
    force: Option<ForceLearning>,
    v: Vec<Vector2<f64>>,
    sigma: Vec<f64>,
    trials_done: usize,
    motion_end: f64,
}

impl Learner {
    /// A zeroed record that fits this learner's grid.
    pub fn new_record(&self) -> TrialRecord {
        TrialRecord::new(self.sim.samples(), self.sim.robot().dof())
    }

    /// The feedforward the next trial will use (N, one value per sample).
    pub fn feedforward(&self) -> &[Vector2<f64>] {
        &self.v
    }

    /// Replaces the feedforward (for warm starts, or a v_n learned on a real robot).
    pub fn set_feedforward(&mut self, v: &[Vector2<f64>]) {
        self.v.copy_from_slice(v);
    }

    /// The learned force correction σ the next trial will use (N, eq. 27); zeros without contact.
    pub fn force_feedforward(&self) -> &[f64] {
        &self.sigma
    }

    /// Trials run so far.
    pub fn trials_done(&self) -> usize {
        self.trials_done
    }

    /// The simulator (robot, feedback law, grid).
    pub fn simulator(&mut self) -> &mut Simulator {
        &mut self.sim
    }

    /// Runs the next trial into `rec` (preallocated, see [`new_record`](Self::new_record)),
    /// then updates v by the learning law (and σ by eq. 27 with contact). Does not allocate.
    pub fn run_trial(&mut self, rec: &mut TrialRecord) -> Result<TrialMetrics, SimError> {
        let trial = self.trials_done + 1;
        self.sim.run_trial(trial, &self.v, &self.sigma, rec)?;
        self.law.update(&mut self.v, &rec.dx, &rec.dx_dot);
        if let Some(f) = &self.force {
            f.update(&mut self.sigma, &rec.lambda);
        }
        self.trials_done = trial;
        Ok(rec.metrics(self.motion_end))
    }
}
