//! # taskilc
//!
//! Iterative learning control of redundant robot arms in task space, after Arimoto, Sekimoto
//! and Kawamura, "Iterative Learning of Specified Motions in Task-Space for Redundant Multi-Joint
//! Hand-Arm Robots". An arm with more joints than its task has coordinates learns, trial after
//! trial, the task-space feedforward v_n that makes its endpoint trace a specified path, with no
//! inverse kinematics:
//!
//! ```text
//! u   = -C q_dot - J(q)^T ( k dx + zeta_1 sqrt(k) dx_dot - v_n )    (eq. 2)
//! v_n = v_{n-1} - Phi dx_dot_{n-1}                                   (eq. 3)
//! ```
//!
//! # Layers
//!
//! The modules follow the pipeline, each importing only the modules before it in this order
//! (`tests/architecture.rs` reads this line, kept on one line, and fails on an import that points
//! up it, and on files that import each other):
//!
//! math -> error -> model -> kinematics -> motion -> world -> dynamics -> control -> learning -> record -> sim -> experiment -> online -> analysis -> notation
//!
//! | layer | its job |
//! |---|---|
//! | [`math`] | small dense linear algebra, sines in lanes, the sample grid, seeded random streams |
//! | [`error`] | [`ExperimentError`]: a refusal naming the parameter by its path in the file format |
//! | [`model`] | the immutable robot ([`Robot`], Table I), joint vectors and states, joint limits |
//! | [`kinematics`] | x(q), J(q), J-dot q-dot into a preallocated [`RobotData`]; reaching a point |
//! | [`motion`] | the desired motion x_d(t): timing laws, paths (eqs. 19, 20, 22, 29), splines, strokes, the pen's lift |
//! | [`world`] | the imperfect world ([`Realities`]): mismatched plant, friction, disturbances, sensors |
//! | [`dynamics`] | H(q), h(q, q-dot), forward dynamics (eq. 1); the pen's constraint (eqs. 24-25) |
//! | [`control`] | the feedback law (eq. 2, eq. 26), the damping of eq. 21, the loop at rest as its linear analyses read it, the digital loop's stability |
//! | [`learning`] | the learning laws (eqs. 3, 23, 27), learned signals given from outside, the Q-filter, the update between trials, the convergence conditions |
//! | [`record`] | a trial's sampled signals and its figures of merit, the verdict over trials |
//! | [`sim`] | the closed loop integrated by RK4: kernels, the trial loops, the step size |
//! | [`experiment`] | the problem ([`Experiment`]), its rules and warnings, the learner, lockstep, inspection |
//! | [`online`] | the learning law on a physical robot: the per-tick controller, learning from logs |
//! | [`analysis`] | Section II's theory: the ideal motion and input, the convergence argument per trial |
//! | [`notation`] | the paper's symbols and their names in code, files and CSVs (documentation only) |
//!
//! [`sim`] integrates the closed loop by RK4, one evaluation per stage done by a kernel chosen
//! once per simulator ([`KernelChoice`]): the modular path through the modules above, or a fused
//! one for planar, turntable and spatial chains. The library never touches files or terminals.
//!
//! The paper's experiments are experiment files, read by the `taskilc-experiment` crate; an
//! experiment can as well be built field by field:
//!
//! ```
//! use nalgebra::{Vector2, Vector3};
//! use std::sync::Arc;
//! use taskilc::{DType, Damping, Experiment, JointVector, Lissajous, Robot, TaskGains};
//! use taskilc::{TimedPath, Timing};
//!
//! let robot = Robot::planar4(); // Table I
//! let q0 = JointVector::from_degrees(&[20.0, 70.0, 40.0, 60.0]);
//! let mut ws = taskilc::RobotData::new(&robot);
//! taskilc::kinematics::forward_kinematics(&robot, &mut ws, &q0);
//! let start = ws.task_position();
//! let exp = Experiment {
//!     name: "figure-eight".into(),
//!     robot,
//!     q0,
//!     motion: Arc::new(TimedPath {
//!         path: Lissajous {
//!             center: start - Vector3::new(0.07, 0.0, 0.0), // the figure starts where the arm is
//!             amplitude: Vector2::new(0.07, 0.09),
//!             harmonics: Vector2::new(1.0, 2.0),
//!         },
//!         timing: Timing::MinJerk,
//!         duration: 2.0,
//!     }),
//!     hold: 1.0,
//!     gains: TaskGains { k: 10.0, zeta0: 0.5, zeta1: 2.0 },
//!     damping: Damping::FromInertia, // eq. 21
//!     learning: Arc::new(DType { phi: 8.0 }), // eq. 3
//!     trials: 10,
//!     dt: 1e-3,
//!     max_joint_speed: 1e3,
//!     gravity_compensation: false,
//!     contact: None,
//!     substeps: Default::default(), // "auto": from the stable step at q(0)
//!     limits: None,                 // no joint limits
//!     realities: Default::default(),        // the ideal world of the paper
//!     learning_options: Default::default(), // the plain law
//! };
//! let records = exp.run(|_, _| {}).unwrap(); // validated first, as a file would be
//! let first = records[0].metrics(2.0).rms_error_m;
//! let last = records[9].metrics(2.0).rms_error_m;
//! assert!(last < first / 10.0);
//! ```
#![warn(missing_docs)]

pub mod analysis;
pub mod control;
pub mod dynamics;
pub mod error;
pub mod experiment;
pub mod kinematics;
pub mod learning;
pub mod math;
pub mod model;
pub mod motion;
pub mod notation;
pub mod online;
pub mod record;
pub mod sim;
pub mod world;

pub use control::{Damping, FeedbackLaw, TaskGains};
pub use error::ExperimentError;
pub use experiment::{Experiment, Learner, Lockstep, RunError};
pub use kinematics::RobotData;
#[allow(deprecated)]
pub use kinematics::Workspace;
pub use learning::{DType, LearningLaw, PiType};
pub use model::{
    HANDWRITING4, HandwritingParams, Joint, JointLimits, JointVector, Link, MAX_DOF, ModelError,
    Robot, State, Task,
};
pub use motion::trajectory::{
    Circle, DesiredMotion, Lissajous, Path, PathError, Polyline, TimedPath, Timing,
};
pub use record::{
    LimitMetrics, MeasuredMetrics, PenMetrics, Stop, Trend, TrialMetrics, TrialRecord, Verdict,
};
pub use sim::{Kernel, KernelChoice, KernelError, SimError, Simulator, SimulatorSetup};
pub use world::Realities;
