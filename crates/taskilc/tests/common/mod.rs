//! Helpers shared by the library's test binaries.
#![allow(dead_code)]

use taskilc::{Experiment, TrialRecord};

/// Runs the first `n` trials of `exp` (learning between them) and returns the last one's record.
pub fn nth_trial(exp: &Experiment, n: usize) -> TrialRecord {
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    for _ in 0..n {
        learner.run_trial(&mut rec).unwrap();
    }
    rec
}
