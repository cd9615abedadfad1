//! The cost of each learning law per trial against the trial itself, on the Lissajous and
//! hand-writing experiments: ten trials from the learner's set-up, the laws alternated round by
//! round (a virtual machine's speed drifts), the minimum of the rounds kept.
//!
//! `cargo run --release -p taskilc-experiment --example law_costs [ROUNDS]`

use std::time::Instant;

const LAWS: [&str; 4] = ["D", "norm-optimal", "gradient", "inverse"];

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let rounds: usize = match std::env::args().nth(1) {
        Some(a) => a.parse().map_err(|_| format!("ROUNDS: not a count: {a}"))?,
        None => 20,
    };
    for name in ["lissajous", "handwriting-circle"] {
        let mut setups = Vec::new();
        for law in LAWS {
            let set = taskilc_experiment::Override::parse(&format!("learning.law={law}"))?;
            let loaded = taskilc_experiment::Source::preset(name)?.load(&[set])?;
            setups.push((loaded.experiment, loaded.integration));
        }
        let mut best = [f64::INFINITY; LAWS.len()];
        for _ in 0..rounds {
            for (b, (exp, integration)) in best.iter_mut().zip(&setups) {
                let start = Instant::now();
                let mut learner = exp.learner_with(*integration)?;
                let mut rec = learner.new_record();
                for _ in 0..10 {
                    learner.run_trial(&mut rec)?;
                }
                *b = b.min(start.elapsed().as_secs_f64() * 1e3);
            }
        }
        println!("{name}: 10 trials, min of {rounds} rounds");
        for (law, b) in LAWS.iter().zip(best) {
            println!("  {law:<13} {b:7.2} ms  {:4.2}× D", b / best[0]);
        }
    }
    Ok(())
}
