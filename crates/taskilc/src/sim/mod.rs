//! Trial simulator: the closed loop of eq. 1 (free endpoint) or eq. 24 (pen held on the paper)
//! with the feedback law of eq. 2 or eq. 26, integrated by classical fourth-order Runge-Kutta on
//! the trial's fixed time grid.
//!
//! Each step reads as the pipeline: kinematics (x, J) -> desired motion -> feedback law u ->
//! dynamics (H, h) -> [constraint solve for λ] -> q-ddot. The learned signals v_n and σ_n are
//! given on the grid; at the half step each is the mean of its two neighbours (linear
//! interpolation). The step does not allocate.
//!
//! The files follow the step, each importing only those before it: [`stage`] (what one
//! evaluation reads and gives) -> [`kernels`] (the evaluations) -> `rk4` (the one RK4 driver,
//! its stages a hook) -> `grid` (the signals on the trial's grid) -> `trial` (what every trial
//! loop shares) -> `ideal_world` -> `dispatch` (the kernels compiled) -> `imperfect_world` ->
//! `hybrid` (a pen that lifts) -> `simulator` ([`Simulator`]) -> [`lockstep`], [`linearize`]
//! (the trial as a lifted linear map); [`step_size`] (the stable RK4 step) stands apart.
//!
//! One evaluation of that pipeline is a *kernel* (see [Kernels](#kernels)): the modular path
//! through [`kinematics`](crate::kinematics), [`dynamics`](crate::dynamics) and
//! [`constraint`](crate::dynamics::constraint), or one of the fused kernels that do the same in one
//! pass over stack arrays for a planar chain, a turntable carrying a planar chain, or any spatial
//! chain of up to seven joints. The kernel is chosen once, when the simulator is built
//! ([`KernelChoice`], [`Simulator::kernel`]); the RK4 step is compiled once per kernel and size.
//!
//! # Kernels
//!
//! | kernel | serves | sizes |
//! |---|---|---|
//! | [`Kernel::Modular`] | every robot, contact and feedback law | 1..=[`MAX_DOF`](crate::MAX_DOF) |
//! | [`Kernel::Planar`] | [`Robot::is_planar_z`](crate::Robot::is_planar_z), no contact, no gravity compensation | 2..=8 |
//! | [`Kernel::Turntable`] | [`Robot::is_turntable`](crate::Robot::is_turntable), no contact or a plane of normal +z | 2..=7 |
//! | [`Kernel::Spatial`] | every robot and contact | 1..=7 |
//!
//! [`KernelChoice::Auto`] takes the first that serves, in the order planar, turntable, spatial
//! (for chains not in the x-y plane), modular.

mod dispatch;
mod grid;
mod hybrid;
mod ideal_world;
mod imperfect_world;
pub mod kernels;
pub mod linearize;
pub mod lockstep;
mod rk4;
mod simulator;
pub mod stage;
pub mod step_size;
mod trial;

pub use grid::DesiredTable;
pub use hybrid::{PenEvent, pen_metrics};
pub use kernels::{Kernel, KernelChoice, KernelError};
pub use linearize::{Interpolation, Linearization, LinearizeError, LinearizeOptions, linearizable};
pub use lockstep::LockstepKey;
pub use simulator::{Simulator, SimulatorSetup};
pub use stage::{Contact, SimError, SolveError, TaskSample};
