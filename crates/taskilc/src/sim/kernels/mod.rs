//! The closed-loop kernels and their choice: one evaluation of kinematics -> feedback law ->
//! dynamics -> constraint force, by the modular functions ([`modular`]) or fused into one pass
//! over stack arrays for the common shapes ([`planar`], [`turntable`], [`spatial`]), each
//! monomorphised per number of joints.
//!
//! The choice is made once, when the simulator is built ([`select`], [`auto`]): it yields the
//! reported [`Kernel`] and a [`Dispatch`], the RK4 step and evaluation compiled for that kernel
//! and size, so that no stage tests the robot again.

pub(in crate::sim) mod modular;
pub(in crate::sim) mod planar;
mod spatial;
mod turntable;

use super::{Contact, SimError, Simulator, SolveError, Stage, TaskSample};
use crate::control::FeedbackLaw;
use crate::kinematics::Workspace;
use crate::model::Robot;
use crate::model::{JointVector, State};
use crate::record::TrialRecord;
use nalgebra::Vector3;
use std::fmt;

/// Which closed-loop kernel a [`Simulator`] uses. Every kernel computes the same dynamics (the
/// tests hold them to round-off over whole trials); the fused ones are faster.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum KernelChoice {
    /// The fastest kernel that serves the robot, contact and feedback law: planar, else
    /// turntable, else spatial (for a chain not in the x-y plane), else modular.
    #[default]
    Auto,
    /// The general path through the kinematics, dynamics and constraint modules: any robot.
    Modular,
    /// Fused, for a chain in the x-y plane ([`Robot::is_planar_z`]) of 2 to 8 joints, without
    /// contact or gravity compensation.
    Planar,
    /// Fused, for a turntable carrying a planar chain ([`Robot::is_turntable`]) of 2 to 7 joints
    /// in all, free or held on a plane of normal +z.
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

/// The kernel a [`Simulator`] resolved its [`KernelChoice`] to, with the robot's number of
/// joints (for the turntable kernel, its planar chain has one joint fewer).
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

/// Scratch of the modular kernel: gravity torques, a zero vector, the constraint gradient A
/// and H^-1 A^T (A also serves the projection onto the constraint).
#[derive(Clone, Debug)]
pub(in crate::sim) struct Solve {
    pub(in crate::sim) gravity: JointVector,
    pub(in crate::sim) zero: JointVector,
    pub(in crate::sim) a: JointVector,
    pub(in crate::sim) y: JointVector,
}

/// What every kernel evaluates: the robot, its workspace (the modular kernel's; the fused
/// kernels leave it untouched), the feedback law, the contact, and the modular kernel's scratch.
#[derive(Debug)]
pub(in crate::sim) struct Plant {
    pub(in crate::sim) robot: Robot,
    pub(in crate::sim) ws: Workspace,
    pub(in crate::sim) law: FeedbackLaw,
    pub(in crate::sim) contact: Option<Contact>,
    /// With no contact, a pressing force the law commands all the same (eq. 26's terms, no
    /// constraint): a pen scheduled to write that is still in the air is pushed down to the
    /// paper, as a controller that cannot see the contact would push it.
    pub(in crate::sim) pressing: Option<Contact>,
    pub(in crate::sim) solve: Solve,
    /// Actuator saturation: the applied torque of joint i is clamped to ±effort_i (N m).
    pub(in crate::sim) effort: Option<JointVector>,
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
        plant: &mut Plant,
        st: &Stage,
        u: &mut [f64],
        qddot: &mut [f64],
    ) -> Result<TaskSample, SolveError>;
}

/// An RK4 step compiled for one kernel ([`Simulator::step`]'s signature).
type StepFn = fn(
    &mut Simulator,
    f64,
    &mut State,
    (Vector3<f64>, f64),
    (Vector3<f64>, f64),
) -> Result<TaskSample, SolveError>;

/// An evaluation compiled for one kernel ([`Simulator::evaluate`]'s signature).
type EvaluateFn =
    fn(&mut Simulator, f64, &State, Vector3<f64>, f64) -> Result<TaskSample, SolveError>;

/// A trial compiled for one kernel ([`Simulator::run_trial`]'s signature).
type RunTrialFn =
    fn(&mut Simulator, usize, &[Vector3<f64>], &[f64], &mut TrialRecord) -> Result<(), SimError>;

/// One kernel evaluation ([`Evaluate::evaluate`] of the chosen kernel).
pub(in crate::sim) type StageFn =
    fn(&mut Plant, &Stage, &mut [f64], &mut [f64]) -> Result<TaskSample, SolveError>;

/// The simulator's entry points compiled for the chosen kernel.
#[derive(Clone, Copy)]
pub(in crate::sim) struct Dispatch {
    pub(in crate::sim) step: StepFn,
    pub(in crate::sim) evaluate: EvaluateFn,
    pub(in crate::sim) run_trial: RunTrialFn,
    /// The kernel's evaluation itself (the plant of an imperfect world uses it alone).
    pub(in crate::sim) stage: StageFn,
}

impl fmt::Debug for Dispatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Dispatch")
    }
}

impl Dispatch {
    fn of<K: Evaluate>() -> Self {
        Self {
            step: Simulator::step_with::<K>,
            evaluate: Simulator::evaluate_with::<K>,
            run_trial: Simulator::run_trial_with::<K>,
            stage: K::evaluate,
        }
    }

    /// [`of`](Self::of), with the trial loop compiled for AVX2 where the CPU has it: the same
    /// operations in the same order (AVX2 brings no fused multiply-add), so the same bits, with
    /// the three-operand encoding and 256-bit lanes (the planar kernel's sines and cosines of
    /// four joints in one register, the spatial kernel's of seven in two) where the portable
    /// build copies registers and splits vectors.
    fn of_avx2<K: Evaluate>() -> Self {
        #[allow(unused_mut)]
        let mut dispatch = Self::of::<K>();
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            dispatch.run_trial = run_trial_avx2::<K>;
        }
        dispatch
    }
}

/// [`Simulator::run_trial_with`] compiled with AVX2 enabled (see [`Dispatch::of_avx2`]).
#[cfg(target_arch = "x86_64")]
fn run_trial_avx2<K: Evaluate>(
    sim: &mut Simulator,
    trial: usize,
    v: &[Vector3<f64>],
    sigma: &[f64],
    rec: &mut TrialRecord,
) -> Result<(), SimError> {
    #[target_feature(enable = "avx2")]
    fn with_avx2<K: Evaluate>(
        sim: &mut Simulator,
        trial: usize,
        v: &[Vector3<f64>],
        sigma: &[f64],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        sim.run_trial_with::<K>(trial, v, sigma, rec)
    }
    if !std::arch::is_x86_feature_detected!("avx2") {
        return sim.run_trial_with::<K>(trial, v, sigma, rec);
    }
    // SAFETY: the CPU has AVX2 (checked just above; the detection is cached).
    unsafe { with_avx2::<K>(sim, trial, v, sigma, rec) }
}

/// The fused kernels' instances: `$kernel<M>` for `n` joints, by the table `n => M` (the
/// turntable's M is its planar chain's size, one joint fewer), each with its AVX2 trial loop.
macro_rules! by_size {
    ($kernel:ident, $choice:ident, $n:expr, [$($joints:literal => $m:literal),*]) => {{
        const SIZES: &[usize] = &[$($joints),*];
        match $n {
            $($joints => Ok((Kernel::$choice { joints: $n }, Dispatch::of_avx2::<$kernel::<$m>>())),)*
            n => Err(KernelError::Size {
                kernel: KernelChoice::$choice,
                joints: n,
                min: SIZES[0],
                max: SIZES[SIZES.len() - 1],
            }),
        }
    }};
}

/// The kernel `choice` for this robot, contact and feedback law, or why it cannot serve them.
pub(in crate::sim) fn select(
    choice: KernelChoice,
    plant: &Plant,
) -> Result<(Kernel, Dispatch), KernelError> {
    let (robot, law, contact) = (&plant.robot, &plant.law, plant.contact.as_ref());
    let n = robot.dof();
    let unsupported = |kernel, reason| Err(KernelError::Unsupported { kernel, reason });
    use planar::Planar;
    use spatial::Spatial;
    use turntable::Turntable;
    if plant.effort.is_some() && !matches!(choice, KernelChoice::Auto | KernelChoice::Modular) {
        return unsupported(choice, "it does not saturate the torques");
    }
    match choice {
        KernelChoice::Auto => Ok(auto(plant)),
        KernelChoice::Modular => Ok((
            Kernel::Modular { joints: n },
            Dispatch::of::<modular::Modular>(),
        )),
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
            by_size!(Planar, Planar, n, [2 => 2, 3 => 3, 4 => 4, 5 => 5, 6 => 6, 7 => 7, 8 => 8])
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
            by_size!(Turntable, Turntable, n, [2 => 1, 3 => 2, 4 => 3, 5 => 4, 6 => 5, 7 => 6])
        }
        KernelChoice::Spatial => {
            by_size!(Spatial, Spatial, n, [1 => 1, 2 => 2, 3 => 3, 4 => 4, 5 => 5, 6 => 6, 7 => 7])
        }
    }
}

/// [`KernelChoice::Auto`]: the first kernel that serves, planar, turntable, spatial (for a
/// chain not in the x-y plane), else modular; modular for saturated actuators.
pub(in crate::sim) fn auto(plant: &Plant) -> (Kernel, Dispatch) {
    let spatial = !plant.robot.is_planar_z();
    if plant.effort.is_some() {
        let joints = plant.robot.dof();
        return (
            Kernel::Modular { joints },
            Dispatch::of::<modular::Modular>(),
        );
    }
    [
        KernelChoice::Planar,
        KernelChoice::Turntable,
        KernelChoice::Spatial,
    ]
    .into_iter()
    .filter(|&choice| choice != KernelChoice::Spatial || spatial)
    .find_map(|choice| select(choice, plant).ok())
    .unwrap_or_else(|| {
        let joints = plant.robot.dof();
        (
            Kernel::Modular { joints },
            Dispatch::of::<modular::Modular>(),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::TaskGains;
    use crate::motion::trajectory::{Circle, TimedPath, Timing};
    use std::sync::Arc;

    /// A free trial of `robot` from `q0_deg` along a small circle, on the kernel `choice`.
    fn simulator(robot: Robot, q0_deg: &[f64], gravity: bool, choice: KernelChoice) -> Simulator {
        let n = robot.dof();
        let q0 = JointVector::from_degrees(q0_deg);
        let mut ws = Workspace::new(&robot);
        crate::kinematics::forward_kinematics(&robot, &mut ws, &q0);
        let motion = Arc::new(TimedPath {
            path: Circle {
                center: ws.task_position() - Vector3::new(0.02, 0.0, 0.0),
                radius: 0.02,
            },
            timing: Timing::MinJerk,
            duration: 0.3,
        });
        let law = FeedbackLaw {
            gains: TaskGains {
                k: 20.0,
                zeta0: 0.5,
                zeta1: 2.0,
            },
            damping: JointVector::from_slice(&vec![0.02; n]),
            gravity_compensation: gravity,
        };
        Simulator::new(robot, law, motion, None, q0, 1e-3, 400, 1e3)
            .with_kernel(choice)
            .unwrap()
    }

    #[test]
    fn both_copies_of_the_trial_loop_give_the_same_bits() {
        let cases = [
            (
                simulator(
                    Robot::planar4(),
                    &[20.0, 70.0, 40.0, 60.0],
                    false,
                    KernelChoice::Planar,
                ),
                Dispatch::of::<planar::Planar<4>>().run_trial,
            ),
            (
                simulator(
                    Robot::handwriting4(),
                    &[90.0, 35.0, -100.0, 0.0],
                    true,
                    KernelChoice::Turntable,
                ),
                Dispatch::of::<turntable::Turntable<3>>().run_trial,
            ),
            (
                simulator(
                    Robot::handwriting4(),
                    &[90.0, 35.0, -100.0, 0.0],
                    true,
                    KernelChoice::Spatial,
                ),
                Dispatch::of::<spatial::Spatial<4>>().run_trial,
            ),
        ];
        for (mut sim, portable) in cases {
            let chosen = sim.dispatch.run_trial; // the AVX2 copy where the CPU has AVX2
            let n = sim.samples();
            let v = vec![Vector3::new(0.1, -0.05, 0.0); n];
            let sigma = vec![0.0; n];
            let dof = sim.robot().dof();
            let (mut a, mut b) = (TrialRecord::new(n, dof), TrialRecord::new(n, dof));
            portable(&mut sim, 1, &v, &sigma, &mut a).unwrap();
            chosen(&mut sim, 1, &v, &sigma, &mut b).unwrap();
            assert!(a == b, "{}: the two copies differ", sim.kernel());
        }
    }
}
