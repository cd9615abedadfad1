//! A joint's own terms beyond the rigid links: its armature (rotor inertia, on the diagonal of
//! H) and its viscous damping (a passive torque of the plant), as MuJoCo's joints carry them.

use super::{JointVector, ModelError, Robot};

impl Robot {
    /// The same robot with each joint's armature a_i (kg m²): the reflected inertia of its rotor
    /// and gearing, added to the diagonal of H(q) (MuJoCo's joint `armature`), so that it enters
    /// the plant's dynamics (eq. 1), the kinetic energy and, through H(q(0)), the controller's
    /// damping C of eq. 21. Refuses a list of another length than the joints
    /// ([`Length`](ModelError::Length)) or an entry negative or not finite
    /// ([`Negative`](ModelError::Negative)).
    pub fn with_armature(mut self, armature: impl AsRef<[f64]>) -> Result<Self, ModelError> {
        self.armature = self.joint_terms("armature", armature.as_ref())?;
        Ok(self)
    }

    /// The same robot with each joint's viscous damping d_i (N m s/rad): the robot itself
    /// (its bearings and drives, MuJoCo's joint `damping`) applies the torque -d_i q̇_i, so the
    /// plant is H q̈ + h = u - D q̇ (eq. 1 with a passive torque). The controller's damping C of
    /// eq. 21 is its own torque, added to this one: the closed loop is damped by C + D. Refuses
    /// as [`with_armature`](Self::with_armature) does.
    pub fn with_joint_damping(mut self, damping: impl AsRef<[f64]>) -> Result<Self, ModelError> {
        self.damping = self.joint_terms("damping", damping.as_ref())?;
        Ok(self)
    }

    fn joint_terms(&self, what: &'static str, v: &[f64]) -> Result<JointVector, ModelError> {
        if v.len() != self.dof() {
            return Err(ModelError::Length {
                what,
                got: v.len(),
                expected: self.dof(),
            });
        }
        if let Some((index, &value)) = v
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
        {
            return Err(ModelError::Negative { what, index, value });
        }
        Ok(JointVector::from_slice(v))
    }

    /// Each joint's armature (kg m², zeros unless given): added to H(q)'s diagonal.
    pub fn armature(&self) -> &[f64] {
        &self.armature
    }

    /// Each joint's own viscous damping (N m s/rad, zeros unless given): the plant's passive
    /// torque -d_i q̇_i.
    pub fn joint_damping(&self) -> &[f64] {
        &self.damping
    }

    /// True when some joint has armature or damping (the fused planar and turntable kernels
    /// model neither).
    pub fn has_joint_terms(&self) -> bool {
        self.armature
            .iter()
            .chain(self.damping.iter())
            .any(|&x| x != 0.0)
    }
}
