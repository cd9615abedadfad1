//! The kernels compiled: for the kernel chosen and the robot's number of joints, the RK4 step,
//! the evaluation and the trial loop monomorphised for it ([`Dispatch`]), chosen once when the
//! simulator is built ([`select`], [`auto`]).

use crate::model::State;
use crate::record::TrialRecord;
use crate::sim::kernels::modular::Modular;
use crate::sim::kernels::planar::Planar;
use crate::sim::kernels::spatial::Spatial;
use crate::sim::kernels::turntable::Turntable;
use crate::sim::kernels::{Evaluate, Kernel, KernelChoice, KernelError, serves};
use crate::sim::stage::{ClosedLoop, SimError, SolveError, Stage, TaskSample};
use crate::sim::trial::Core;
use nalgebra::Vector3;
use std::fmt;

/// An RK4 step compiled for one kernel ([`Simulator::step`](crate::sim::Simulator::step)'s
/// signature).
type StepFn = fn(
    &mut Core,
    f64,
    &mut State,
    (Vector3<f64>, f64),
    (Vector3<f64>, f64),
) -> Result<TaskSample, SolveError>;

/// An evaluation compiled for one kernel
/// ([`Simulator::evaluate`](crate::sim::Simulator::evaluate)'s signature).
type EvaluateFn = fn(&mut Core, f64, &State, Vector3<f64>, f64) -> Result<TaskSample, SolveError>;

/// A trial compiled for one kernel ([`Simulator::run_trial`](crate::sim::Simulator::run_trial)'s
/// signature).
type RunTrialFn =
    fn(&mut Core, usize, &[Vector3<f64>], &[f64], &mut TrialRecord) -> Result<(), SimError>;

/// One grid interval compiled for one kernel (`Core::sample_with`): the sample at grid sample
/// k, then its substeps to k + 1 unless it is the last.
pub(in crate::sim) type SampleFn = fn(
    &mut Core,
    usize,
    &mut State,
    (Vector3<f64>, f64),
    (Vector3<f64>, f64),
    bool,
) -> Result<TaskSample, SolveError>;

/// One kernel evaluation ([`Evaluate::evaluate`] of the chosen kernel).
pub(in crate::sim) type StageFn =
    fn(&mut ClosedLoop, &Stage, &mut [f64], &mut [f64]) -> Result<TaskSample, SolveError>;

/// The simulator's entry points compiled for the chosen kernel.
#[derive(Clone, Copy)]
pub(in crate::sim) struct Dispatch {
    pub(in crate::sim) step: StepFn,
    pub(in crate::sim) evaluate: EvaluateFn,
    pub(in crate::sim) run_trial: RunTrialFn,
    /// One grid interval as the trial loop takes it (the linearisation's replay).
    pub(in crate::sim) sample: SampleFn,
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
            step: Core::step_with::<K>,
            evaluate: Core::evaluate_with::<K>,
            run_trial: Core::run_trial_with::<K>,
            sample: Core::sample_with::<K>,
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
            dispatch.sample = sample_avx2::<K>;
        }
        dispatch
    }
}

/// [`Core::run_trial_with`] compiled with AVX2 enabled (see [`Dispatch::of_avx2`]).
#[cfg(target_arch = "x86_64")]
fn run_trial_avx2<K: Evaluate>(
    sim: &mut Core,
    trial: usize,
    v: &[Vector3<f64>],
    sigma: &[f64],
    rec: &mut TrialRecord,
) -> Result<(), SimError> {
    #[target_feature(enable = "avx2")]
    fn with_avx2<K: Evaluate>(
        sim: &mut Core,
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

/// [`Core::sample_with`] compiled with AVX2 enabled (see [`Dispatch::of_avx2`]).
#[cfg(target_arch = "x86_64")]
fn sample_avx2<K: Evaluate>(
    sim: &mut Core,
    k: usize,
    s: &mut State,
    now: (Vector3<f64>, f64),
    next: (Vector3<f64>, f64),
    last: bool,
) -> Result<TaskSample, SolveError> {
    #[target_feature(enable = "avx2")]
    fn with_avx2<K: Evaluate>(
        sim: &mut Core,
        k: usize,
        s: &mut State,
        now: (Vector3<f64>, f64),
        next: (Vector3<f64>, f64),
        last: bool,
    ) -> Result<TaskSample, SolveError> {
        sim.sample_with::<K>(k, s, now, next, last)
    }
    if !std::arch::is_x86_feature_detected!("avx2") {
        return sim.sample_with::<K>(k, s, now, next, last);
    }
    // SAFETY: the CPU has AVX2 (checked just above; the detection is cached).
    unsafe { with_avx2::<K>(sim, k, s, now, next, last) }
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

/// The kernel `choice` for this closed loop, with its compiled entry points, or why it cannot
/// serve it ([`serves`], or no instance for the robot's number of joints).
pub(in crate::sim) fn select(
    choice: KernelChoice,
    arm: &ClosedLoop,
) -> Result<(Kernel, Dispatch), KernelError> {
    serves(choice, arm)?;
    let n = arm.robot.dof();
    match choice {
        KernelChoice::Auto => Ok(auto(arm)),
        KernelChoice::Modular => Ok((Kernel::Modular { joints: n }, Dispatch::of::<Modular>())),
        KernelChoice::Planar => {
            by_size!(Planar, Planar, n, [2 => 2, 3 => 3, 4 => 4, 5 => 5, 6 => 6, 7 => 7, 8 => 8])
        }
        KernelChoice::Turntable => {
            by_size!(Turntable, Turntable, n, [2 => 1, 3 => 2, 4 => 3, 5 => 4, 6 => 5, 7 => 6])
        }
        KernelChoice::Spatial => {
            by_size!(Spatial, Spatial, n, [1 => 1, 2 => 2, 3 => 3, 4 => 4, 5 => 5, 6 => 6, 7 => 7])
        }
    }
}

/// [`KernelChoice::Auto`]: the first kernel that serves, planar, turntable, spatial (for a
/// chain not in the x-y plane), else modular; modular for saturated actuators.
pub(in crate::sim) fn auto(arm: &ClosedLoop) -> (Kernel, Dispatch) {
    // a planar chain the planar kernel cannot serve (armature, damping) goes to the spatial one
    let spatial = !arm.robot.is_planar_z() || arm.robot.has_joint_terms();
    if arm.effort.is_some() {
        let joints = arm.robot.dof();
        return (Kernel::Modular { joints }, Dispatch::of::<Modular>());
    }
    [
        KernelChoice::Planar,
        KernelChoice::Turntable,
        KernelChoice::Spatial,
    ]
    .into_iter()
    .filter(|&choice| choice != KernelChoice::Spatial || spatial)
    .find_map(|choice| select(choice, arm).ok())
    .unwrap_or_else(|| {
        let joints = arm.robot.dof();
        (Kernel::Modular { joints }, Dispatch::of::<Modular>())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{FeedbackLaw, TaskGains};
    use crate::kinematics::RobotData;
    use crate::model::{JointVector, Robot};
    use crate::motion::trajectory::{Circle, TimedPath, Timing};
    use crate::sim::{Simulator, SimulatorSetup};
    use std::sync::Arc;

    /// A free trial of `robot` from `q0_deg` along a small circle, on the kernel `choice`.
    fn simulator(robot: Robot, q0_deg: &[f64], gravity: bool, choice: KernelChoice) -> Simulator {
        let n = robot.dof();
        let q0 = JointVector::from_degrees(q0_deg);
        let mut ws = RobotData::new(&robot);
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
        let setup = SimulatorSetup {
            max_joint_speed: 1e3,
            ..SimulatorSetup::new(robot, law, motion, q0, (1e-3, 400))
        };
        Simulator::new(setup).unwrap().with_kernel(choice).unwrap()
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
                Dispatch::of::<Planar<4>>().run_trial,
            ),
            (
                simulator(
                    Robot::handwriting4(),
                    &[90.0, 35.0, -100.0, 0.0],
                    true,
                    KernelChoice::Turntable,
                ),
                Dispatch::of::<Turntable<3>>().run_trial,
            ),
            (
                simulator(
                    Robot::handwriting4(),
                    &[90.0, 35.0, -100.0, 0.0],
                    true,
                    KernelChoice::Spatial,
                ),
                Dispatch::of::<Spatial<4>>().run_trial,
            ),
        ];
        for (mut sim, portable) in cases {
            let chosen = sim.dispatch.run_trial; // the AVX2 copy where the CPU has AVX2
            let n = sim.samples();
            let v = vec![Vector3::new(0.1, -0.05, 0.0); n];
            let sigma = vec![0.0; n];
            let dof = sim.robot().dof();
            let (mut a, mut b) = (TrialRecord::new(n, dof), TrialRecord::new(n, dof));
            portable(&mut sim.core, 1, &v, &sigma, &mut a).unwrap();
            chosen(&mut sim.core, 1, &v, &sigma, &mut b).unwrap();
            assert!(a == b, "{}: the two copies differ", sim.kernel());
        }
    }
}
