//! Helpers shared by the library's test binaries.
#![allow(dead_code)]

use nalgebra::{Vector2, Vector3};
use std::sync::Arc;
use taskilc::{
    DType, Damping, Experiment, JointVector, Kernel, KernelChoice, Lissajous, Robot, TaskGains,
    TimedPath, Timing, TrialRecord,
};

/// A planar four-joint experiment in the paper's style (not its values, which live in the
/// experiment files): Table I's arm drawing a Lissajous figure that starts where its endpoint
/// does, eq. 21's damping, D-type learning, a 1 ms grid over 2 s + 1 s.
pub fn planar_experiment() -> Experiment {
    let robot = Robot::planar4();
    let q0 = JointVector::from_degrees(&[20.0, 70.0, 40.0, 60.0]);
    let mut ws = taskilc::RobotData::new(&robot);
    taskilc::kinematics::forward_kinematics(&robot, &mut ws, &q0);
    let x0 = ws.task_position();
    Experiment {
        name: "planar".into(),
        robot,
        q0,
        motion: Arc::new(TimedPath {
            path: Lissajous {
                center: x0 - Vector3::new(0.07, 0.0, 0.0),
                amplitude: Vector2::new(0.07, 0.09),
                harmonics: Vector2::new(1.0, 2.0),
            },
            timing: Timing::MinJerk,
            duration: 2.0,
        }),
        hold: 1.0,
        gains: TaskGains {
            k: 10.0,
            zeta0: 0.5,
            zeta1: 2.0,
        },
        damping: Damping::FromInertia,
        learning: Arc::new(DType { phi: 8.0 }),
        trials: 10,
        dt: 1e-3,
        max_joint_speed: 1e3,
        gravity_compensation: false,
        contact: None,
        substeps: Default::default(),
        limits: None,
        realities: Default::default(),
        learning_options: Default::default(),
    }
}

/// Runs the first `n` trials of `exp` (learning between them) and returns the last one's record.
pub fn nth_trial(exp: &Experiment, n: usize) -> TrialRecord {
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    for _ in 0..n {
        learner.run_trial(&mut rec).unwrap();
    }
    rec
}

/// [`nth_trial`] with the simulator's kernel chosen, and the kernel it resolved to.
pub fn nth_trial_with(exp: &Experiment, n: usize, kernel: KernelChoice) -> (TrialRecord, Kernel) {
    let mut learner = exp.learner().unwrap();
    let kernel = learner.simulator().set_kernel(kernel).unwrap();
    let mut rec = learner.new_record();
    for _ in 0..n {
        learner.run_trial(&mut rec).unwrap();
    }
    (rec, kernel)
}
