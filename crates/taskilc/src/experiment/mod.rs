//! The experiment: the problem ([`Experiment`], [`problem`]), how it is integrated
//! ([`integration`]), the one rule set it must satisfy and the warnings it deserves
//! ([`rules`]), the learning loop that runs it trial after trial ([`learner`]), learners run in
//! lockstep ([`lockstep`]) and the inspection of one state ([`inspect`]).

pub mod inspect;
pub mod integration;
pub mod learner;
pub mod lockstep;
pub mod problem;
pub mod rules;

pub use inspect::StateReport;
pub use learner::{Learner, RunError};
pub use lockstep::Lockstep;
pub use problem::{CONSTRAINT_TOLERANCE, ContactSetup, Experiment};
