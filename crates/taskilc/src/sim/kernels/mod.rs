//! The closed-loop kernels and their choice: one evaluation of kinematics -> feedback law ->
//! dynamics -> constraint force, by the modular functions (`modular`) or fused into one pass
//! over stack arrays for the common shapes (`planar`, `turntable`, `spatial`), each
//! monomorphised per number of joints.
//!
//! Which kernel can serve which closed loop is `serves`'s to say; the choice is made once, when
//! the simulator is built (`sim/dispatch.rs`): it yields the reported [`Kernel`] and the RK4 step,
//! evaluation and trial loop compiled for that kernel and size, so that no stage tests the robot
//! again.

pub(in crate::sim) mod modular;
pub(in crate::sim) mod planar;
pub(in crate::sim) mod spatial;
pub(in crate::sim) mod turntable;

use crate::sim::stage::{ClosedLoop, SolveError, Stage, TaskSample};
use nalgebra::Vector3;
use std::fmt;

/// Which closed-loop kernel a [`Simulator`](crate::sim::Simulator) uses. Every kernel computes the
/// same dynamics (the tests hold them to round-off over whole trials); the fused ones are faster.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum KernelChoice {
    /// The fastest kernel that serves the robot, contact and feedback law: planar, else
    /// turntable, else spatial (for a chain not in the x-y plane), else modular.
    #[default]
    Auto,
    /// The general path through the kinematics, dynamics and constraint modules: any robot.
    Modular,
    /// Fused, for a chain in the x-y plane ([`Robot::is_planar_z`](crate::Robot::is_planar_z)) of 2
    /// to 8 joints, without contact, gravity compensation, joint armature or joint damping.
    Planar,
    /// Fused, for a turntable carrying a planar chain
    /// ([`Robot::is_turntable`](crate::Robot::is_turntable)) of 2 to 7 joints in all, free or held
    /// on a plane of normal +z, without joint armature or joint damping.
    Turntable,
    /// Fused, for any chain of 1 to 7 joints, free or held on any plane.
    Spatial,
}

impl fmt::Display for KernelChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Auto => "auto",
            Self::Modular => "modular",
            Self::Planar => "planar",
            Self::Turntable => "turntable",
            Self::Spatial => "spatial",
        })
    }
}

/// The kernel a [`Simulator`](crate::sim::Simulator) resolved its [`KernelChoice`] to, with the
/// robot's number of joints (for the turntable kernel, its planar chain has one joint fewer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// [`KernelChoice::Modular`].
    Modular {
        /// Number of joints.
        joints: usize,
    },
    /// [`KernelChoice::Planar`].
    Planar {
        /// Number of joints.
        joints: usize,
    },
    /// [`KernelChoice::Turntable`].
    Turntable {
        /// Number of joints, the turntable included.
        joints: usize,
    },
    /// [`KernelChoice::Spatial`].
    Spatial {
        /// Number of joints.
        joints: usize,
    },
}

impl Kernel {
    /// The choice that asks for this kernel.
    pub fn choice(&self) -> KernelChoice {
        match self {
            Self::Modular { .. } => KernelChoice::Modular,
            Self::Planar { .. } => KernelChoice::Planar,
            Self::Turntable { .. } => KernelChoice::Turntable,
            Self::Spatial { .. } => KernelChoice::Spatial,
        }
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        match *self {
            Self::Modular { joints }
            | Self::Planar { joints }
            | Self::Turntable { joints }
            | Self::Spatial { joints } => joints,
        }
    }
}

impl fmt::Display for Kernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} kernel, {} joints", self.choice(), self.joints())
    }
}

/// A kernel asked for that cannot simulate the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KernelError {
    /// The kernel does not implement this robot's shape, this contact or this feedback law.
    #[error("the {kernel} kernel cannot simulate this: {reason}")]
    Unsupported {
        /// The kernel asked for.
        kernel: KernelChoice,
        /// What it lacks.
        reason: &'static str,
    },
    /// The kernel has no instance for this number of joints.
    #[error("the {kernel} kernel is built for {min} to {max} joints, the robot has {joints}")]
    Size {
        /// The kernel asked for.
        kernel: KernelChoice,
        /// The robot's number of joints.
        joints: usize,
        /// Fewest joints served.
        min: usize,
        /// Most joints served.
        max: usize,
    },
}

/// One closed-loop evaluation at a stage: writes q-ddot, and u (the torque actually applied,
/// gravity compensation included) when the stage asks for it.
pub(in crate::sim) trait Evaluate {
    /// The number of joints the kernel is compiled for, 0 for any: the RK4 step and the trial
    /// loop around a fused kernel then loop over a constant (unrolled, no bounds checks).
    const JOINTS: usize = 0;

    /// The number of joints of a state of `dof` joints ([`JOINTS`](Self::JOINTS) when set).
    #[inline(always)]
    fn joints(dof: usize) -> usize {
        if Self::JOINTS == 0 {
            dof
        } else {
            assert_eq!(dof, Self::JOINTS, "a state of the kernel's size");
            Self::JOINTS
        }
    }

    /// Evaluates the closed loop at `st`.
    fn evaluate(
        arm: &mut ClosedLoop,
        st: &Stage,
        u: &mut [f64],
        qddot: &mut [f64],
    ) -> Result<TaskSample, SolveError>;
}

/// Whether the kernel `choice` can simulate this closed loop (its robot's shape, contact,
/// feedback law and saturation), or why not; [`KernelChoice::Auto`] serves every one. Whether
/// the kernel has an instance for the robot's number of joints is the dispatch's to say.
pub(in crate::sim) fn serves(choice: KernelChoice, arm: &ClosedLoop) -> Result<(), KernelError> {
    let (robot, law, contact) = (&arm.robot, &arm.law, arm.contact.as_ref());
    let unsupported = |kernel, reason| Err(KernelError::Unsupported { kernel, reason });
    if arm.effort.is_some() && !matches!(choice, KernelChoice::Auto | KernelChoice::Modular) {
        return unsupported(choice, "it does not saturate the torques");
    }
    match choice {
        KernelChoice::Auto | KernelChoice::Modular | KernelChoice::Spatial => Ok(()),
        KernelChoice::Planar | KernelChoice::Turntable if robot.has_joint_terms() => {
            unsupported(choice, "it does not model the joints' armature or damping")
        }
        KernelChoice::Planar => {
            if !robot.is_planar_z() {
                return unsupported(choice, "the chain does not move in the x-y plane");
            }
            if robot.task() != crate::model::Task::XY {
                return unsupported(choice, "its task is the tool's x and y");
            }
            if contact.is_some() {
                return unsupported(choice, "it does not model contact");
            }
            if law.gravity_compensation {
                return unsupported(choice, "it does not add gravity compensation");
            }
            Ok(())
        }
        KernelChoice::Turntable => {
            if !robot.is_turntable() {
                return unsupported(
                    choice,
                    "the robot is not a turntable carrying a planar chain",
                );
            }
            if robot.task() != crate::model::Task::XY {
                return unsupported(choice, "its task is the tool's x and y");
            }
            if contact.is_some_and(|c| c.constraint.normal != Vector3::z()) {
                return unsupported(choice, "its contact plane must have the normal +z");
            }
            Ok(())
        }
    }
}
