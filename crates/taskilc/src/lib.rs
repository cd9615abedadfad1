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
//! The modules follow the pipeline, data flowing one way:
//! [`model`] -> [`kinematics`] -> [`dynamics`] -> [`control`] -> [`learning`] ->
//! [`trajectory`] -> [`sim`] -> [`record`], with [`experiment`] tying them into a learning loop
//! and [`paper`] holding the paper's experiments. The library never touches files or terminals.
//!
//! ```
//! let exp = taskilc::paper::lissajous();
//! let records = exp.run(|_, _| {}).unwrap();
//! let first = records[0].metrics(2.0).rms_error_m;
//! let last = records[9].metrics(2.0).rms_error_m;
//! assert!(last < first / 10.0);
//! ```
#![warn(missing_docs)]

pub mod constraint;
pub mod control;
pub mod dynamics;
pub mod experiment;
pub mod ideal;
pub mod jvec;
pub mod kinematics;
pub mod learning;
mod linalg;
pub mod model;
pub mod paper;
pub mod record;
pub mod sim;
pub mod trajectory;
mod trig;

pub use control::{FeedbackLaw, TaskGains};
pub use experiment::{Damping, Experiment, ExperimentError, Learner, RunError};
pub use jvec::{JointVector, MAX_DOF, State};
pub use kinematics::Workspace;
pub use learning::{DType, LearningLaw, PiType};
pub use model::{HANDWRITING4, HandwritingParams, Joint, Link, ModelError, Robot};
pub use record::{TrialMetrics, TrialRecord};
pub use sim::{SimError, Simulator};
pub use trajectory::{
    Circle, DesiredMotion, Lissajous, Path, PathError, Polyline, TimedPath, Timing,
};
