//! The robot's kinematics and dynamics at one state, for inspection ([`StateReport`],
//! `taskilc inspect`).

use crate::dynamics;
use crate::error::ExperimentError;
use crate::experiment::problem::Experiment;
use crate::kinematics::{self, RobotData};
use crate::model::{JointVector, Robot};
use nalgebra::Vector3;

/// The robot's kinematics and dynamics at one state, for inspection (`taskilc inspect`).
#[derive(Clone, Debug, PartialEq)]
pub struct StateReport {
    /// Endpoint x(q) (m).
    pub x: Vector3<f64>,
    /// Endpoint velocity J(q) q-dot (m/s).
    pub xdot: Vector3<f64>,
    /// H(q), rows (kg m²).
    pub mass_matrix: Vec<Vec<f64>>,
    /// h(q, q-dot): Coriolis, centrifugal and gravity torques (N m).
    pub bias_torque: Vec<f64>,
    /// J(q), 2 × n rows (m/rad).
    pub jacobian: Vec<Vec<f64>>,
    /// With contact: φ(q) (m) and ∂φ/∂q (m/rad).
    pub contact: Option<(f64, Vec<f64>)>,
}

impl Experiment {
    /// Kinematics and dynamics at the state (q, q-dot) (rad, rad/s); each must have one finite
    /// entry per joint, else the refusal names `q` or `qdot`.
    pub fn state_report(&self, q: &[f64], qdot: &[f64]) -> Result<StateReport, ExperimentError> {
        let mut report = StateReport::of_robot(&self.robot, q, qdot)?;
        report.contact = self.contact.map(|c| {
            let mut ws = RobotData::new(&self.robot);
            kinematics::forward_kinematics(&self.robot, &mut ws, q);
            let mut a = JointVector::zeros(self.robot.dof());
            c.constraint.gradient(&ws, &mut a);
            (c.constraint.phi(&ws), a.to_vec())
        });
        Ok(report)
    }
}

impl StateReport {
    /// A robot's kinematics and dynamics at the state (q, q-dot), without contact; refused as
    /// [`Experiment::state_report`] refuses.
    pub fn of_robot(
        robot: &Robot,
        q: &[f64],
        qdot: &[f64],
    ) -> Result<StateReport, ExperimentError> {
        let n = robot.dof();
        for (name, v) in [("q", q), ("qdot", qdot)] {
            if v.len() != n {
                return Err(ExperimentError::new(
                    name,
                    crate::error::list(v),
                    format!("has {} entries, the robot has {n} joints", v.len()),
                ));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(ExperimentError::new(
                    format!("{name}[{}]", i + 1),
                    v[i],
                    "must be finite",
                ));
            }
        }
        let mut ws = RobotData::new(robot);
        kinematics::forward_kinematics(robot, &mut ws, q);
        dynamics::mass_matrix(robot, &mut ws);
        let bias = dynamics::bias_torques(robot, &mut ws, qdot);
        Ok(StateReport {
            x: ws.task_position(),
            xdot: ws.task_velocity(qdot),
            mass_matrix: (0..n)
                .map(|i| (0..n).map(|j| ws.mass_matrix(i, j)).collect())
                .collect(),
            bias_torque: bias.to_vec(),
            jacobian: (0..ws.task_dim())
                .map(|r| (0..n).map(|c| ws.task_jacobian(r, c)).collect())
                .collect(),
            contact: None,
        })
    }
}
