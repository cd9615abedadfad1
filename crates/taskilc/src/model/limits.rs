//! A robot's joint limits: ranges and efforts, and whether the actuators saturate at them.

use crate::model::JointVector;

/// The joint limits a trial is checked against, base to tip; with `enforce`, the actuators
/// saturate at their effort limits.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest and highest angle of each joint (rad), `None` for an unlimited joint.
    pub position: Vec<Option<(f64, f64)>>,
    /// Largest torque magnitude of each joint (N m), `None` for an unlimited joint.
    pub effort: Vec<Option<f64>>,
    /// Clamp the applied torque at the effort limits (actuator saturation) instead of only
    /// reporting where it is beyond them.
    pub enforce: bool,
}

impl JointLimits {
    /// The effort limits as the simulator saturates at them (infinity where none), if enforced
    /// and any is given.
    pub fn saturation(&self) -> Option<JointVector> {
        (self.enforce && self.effort.iter().any(Option::is_some)).then(|| {
            let mut v = JointVector::zeros(self.effort.len());
            for (x, e) in v.iter_mut().zip(&self.effort) {
                *x = e.unwrap_or(f64::INFINITY);
            }
            v
        })
    }
}
