//! The open benchmark of learning control on redundant arms: tasks, worlds and laws in a grid
//! of cells run by the sweep machinery, each cell scored by the same metrics and the laws
//! ranked by one rule ([`metrics`]).

pub mod metrics;

pub use metrics::{CellMetrics, places};
