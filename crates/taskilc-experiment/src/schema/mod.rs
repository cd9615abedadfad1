//! The experiment file's schema: one type per TOML table, SI units, angles in degrees where a
//! person types them. [`ExperimentSpec`] is the typed content of a file, with the robot kind, the
//! path, the timing law and the learning law as enums; the file's own shape (a `kind` field, a
//! `[motion.<path>]` sub-table) is read into it by [`crate::parse`].

mod control;
pub(crate) mod fixed;
mod joints;
mod learning;
mod motion;
mod robot;
pub(crate) mod shape;
mod world;

pub use control::*;
pub use joints::*;
pub use learning::*;
pub use motion::*;
pub use robot::*;
pub use world::*;

/// The typed content of an experiment file.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentSpec {
    /// Names the output folder: letters, digits, '-' and '_'.
    pub name: String,
    /// One line for reports.
    pub description: String,
    /// `[robot]`.
    pub robot: RobotSpec,
    /// `[initial]`.
    pub initial: InitialSpec,
    /// `[motion]` with its path table.
    pub motion: MotionSpec,
    /// `[control]`.
    pub control: ControlSpec,
    /// `[learning]`.
    pub learning: LearningSpec,
    /// `[simulation]`.
    pub simulation: SimulationSpec,
    /// `[contact]`: the pen held on the paper (Section IV).
    pub contact: Option<ContactSpec>,
    /// `[task]`: which world components of the tool point are the task coordinates.
    pub task: TaskSpec,
    /// `[provenance]`.
    pub provenance: ProvenanceSpec,
    /// `[plant]`: how the simulated robot differs from the model the controller uses.
    pub plant: Option<PlantSpec>,
    /// `[sensing]`: what the digital controller measures.
    pub sensing: Option<SensingSpec>,
    /// `[trials]`: what changes from trial to trial.
    pub trials: Option<TrialsSpec>,
    /// `seed`: of every random stream (noise, reset errors, disturbances).
    pub seed: u64,
}
