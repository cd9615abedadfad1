//! Runs the paper's Lissajous experiment from the library, stepping the learning loop trial by
//! trial, and prints the error per trial.
//!
//! `cargo run --release -p taskilc-experiment --example lissajous`

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let exp = taskilc_experiment::preset("lissajous")?.experiment;
    let start = std::time::Instant::now();
    let mut learner = exp.learner()?; // Experiment::validate first: the CLI's checks
    let mut rec = learner.new_record(); // preallocated; trials do not allocate
    println!("trial  rms error (m)  max error (m)");
    for _ in 0..exp.trials {
        let m = learner.run_trial(&mut rec)?; // simulate with v_n, then v_{n+1} by eq. 3
        println!(
            "{:5}  {:.6e}   {:.6e}",
            m.trial, m.rms_error_m, m.max_error_m
        );
    }
    println!(
        "simulated {} trials in {:.1} ms",
        exp.trials,
        start.elapsed().as_secs_f64() * 1e3
    );
    Ok(())
}
