//! Runs the paper's Lissajous experiment from the library alone and prints the error per trial.
//!
//! `cargo run --release -p taskilc-experiment --example lissajous`

fn main() {
    let exp = paper("lissajous");
    let t = exp.motion.duration();
    let start = std::time::Instant::now();
    let records = match exp.run(|_, _| {}) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let elapsed = start.elapsed();
    println!("trial  rms error (m)  max error (m)");
    for rec in &records {
        let m = rec.metrics(t);
        println!(
            "{:5}  {:.6e}   {:.6e}",
            m.trial, m.rms_error_m, m.max_error_m
        );
    }
    println!(
        "simulated {} trials in {:.1} ms",
        records.len(),
        elapsed.as_secs_f64() * 1e3
    );
}

/// A built-in experiment of the paper, by name.
fn paper(name: &str) -> taskilc::Experiment {
    taskilc_experiment::preset(name)
        .expect("the built-in experiments are valid")
        .experiment
}
