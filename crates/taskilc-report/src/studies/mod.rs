//! The imperfect-world studies (`taskilc studies`): what breaks when the robot is not the model,
//! and what repairs it. Each study runs a few built-in experiments (`taskilc run NAME` runs any
//! one of them alone), draws their convergence side by side and reports the numbers a
//! conclusion can be drawn from: the first and last trial, the floor (the mean over the last
//! tenth of the trials), a trial that ran away.

mod plan;
mod report;
mod run;

pub use plan::{Quantity, STUDIES, Study, Variant, second_stem};
pub use report::{default_out, studies_json, write_studies};
pub use run::{VariantOutcome, load, roughness, run, run_all};
