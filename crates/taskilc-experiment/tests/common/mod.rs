//! Helpers shared by the test binaries that run the paper's experiments.
#![allow(dead_code)]

use taskilc::{Experiment, Kernel, KernelChoice, TrialRecord};

/// Runs the first `n` trials of `exp` (learning between them) and returns the last one's record.
pub fn nth_trial(exp: &Experiment, n: usize) -> TrialRecord {
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    for _ in 0..n {
        learner.run_trial(&mut rec).unwrap();
    }
    rec
}

/// [`nth_trial`] with the simulator's kernel chosen, and the kernel it resolved to.
pub fn nth_trial_with(exp: &Experiment, n: usize, kernel: KernelChoice) -> (TrialRecord, Kernel) {
    let mut learner = exp.learner().unwrap();
    let kernel = learner.simulator().set_kernel(kernel).unwrap();
    let mut rec = learner.new_record();
    for _ in 0..n {
        learner.run_trial(&mut rec).unwrap();
    }
    (rec, kernel)
}

/// A built-in experiment of the paper, by name.
pub fn paper(name: &str) -> Experiment {
    taskilc_experiment::preset(name).unwrap().experiment
}
