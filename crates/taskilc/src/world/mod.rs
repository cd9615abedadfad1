//! The imperfect world: how the simulated robot and its sensors differ from the model the
//! controller assumes ([`Realities`]): the plant's mismatch, friction and disturbances
//! ([`plant`]) and the digital controller's sensors ([`sensing`]).

pub mod plant;
pub mod sensing;

use crate::math::grid::whole_steps;
use crate::model::JointVector;
use plant::{Disturbance, Friction, Mismatch};
use sensing::Sensing;

/// How the simulated world differs from the ideal one of the paper's simulations. Every part is
/// optional; [`Realities::default`] is the ideal world, simulated exactly as without it.
///
/// The controller (eq. 2, eq. 26) always works on the nominal robot (`Experiment::robot`); the
/// plant is the robot of [`Mismatch::apply`], with friction and disturbance torques. With
/// [`sensing`](Self::sensing) or [`control_rate_hz`](Self::control_rate_hz) the controller is
/// digital: evaluated at its sample instants from the sensors' readings, its torque held (zero
/// order) while the plant is integrated; otherwise it is evaluated at every integration stage from
/// the exact state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Realities {
    /// The true robot's differences from the nominal one.
    pub mismatch: Mismatch,
    /// Joint friction of the true robot.
    pub friction: Option<Friction>,
    /// The sensors of a digital controller.
    pub sensing: Option<Sensing>,
    /// The digital controller's rate (Hz): its period must be a whole number of grid steps.
    /// `None` with sensing: the grid's rate 1/dt.
    pub control_rate_hz: Option<f64>,
    /// Standard deviation of each joint's start angle error at each trial's reset (rad).
    pub reset_error_rad: f64,
    /// Disturbance torques at the joints.
    pub disturbance: Option<Disturbance>,
    /// Actuator saturation of the true robot: |u_i| at most this (N m), together with any
    /// enforced effort limit of the experiment's limits (the lower of the two).
    pub torque_limit: Option<JointVector>,
    /// Seed of every random stream (sensor noise, reset errors, disturbances).
    pub seed: u64,
}

impl Realities {
    /// True for the ideal world: nothing differs from the model.
    pub fn is_ideal(&self) -> bool {
        self.mismatch.is_none()
            && self.friction.is_none()
            && !self.is_digital()
            && self.reset_error_rad == 0.0
            && self.disturbance.is_none()
    }

    /// The world a model-based learning law's model knows: the controller as it is (digital
    /// rate, sensors, actuator limits), the robot nominal (no mass error, friction, reset error
    /// or disturbance).
    pub fn model(&self) -> Self {
        Self {
            sensing: self.sensing,
            control_rate_hz: self.control_rate_hz,
            torque_limit: self.torque_limit,
            seed: self.seed,
            ..Self::default()
        }
    }

    /// True when the controller is digital (sensors or a rate given).
    pub fn is_digital(&self) -> bool {
        self.sensing.is_some() || self.control_rate_hz.is_some()
    }

    /// The digital controller's period in grid steps of `dt` (1 at the grid's rate); `None` for
    /// a continuous controller, or a rate whose period is not a whole number of steps.
    pub fn controller_period(&self, dt: f64) -> Option<usize> {
        if !self.is_digital() {
            return None;
        }
        match self.control_rate_hz {
            None => Some(1),
            Some(rate) => whole_steps(1.0 / rate, dt),
        }
    }
}
