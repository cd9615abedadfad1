//! The HTML pages: the report of one run, the paper's report, and the animated player; with
//! what they share (escaping, the head, the tables about one experiment).

pub(crate) mod page;
pub(crate) mod paper;
pub mod player;
pub mod run;
mod tables;
