//! The commands: each loads its experiment, runs it with a progress bar, prints a table and
//! writes its folder through the output and report crates.

mod benchmark;
mod certify;
mod common;
mod reports;
mod run;
mod sweep;

pub use benchmark::benchmark;
pub use certify::{certify, parse_about};
pub use common::BAD_INPUT;
pub use reports::{analyze, animate, inspect, learn, paper, paths, studies};
pub use run::run;
pub use sweep::{sweep, sweep_merge};
