//! A sweep case against the single run it wraps (issue 14): one case of the Lissajous
//! experiment with 10 trials (the base loaded with its override, built, checked, learned, its
//! metrics kept) and the same experiment's 10-trial learning run from the loaded experiment.
//! `cargo bench -p taskilc-sweep --bench sweep`

use criterion::{Criterion, criterion_group, criterion_main};

fn case(c: &mut Criterion) {
    let dir = std::env::temp_dir();
    let text = "base = \"lissajous\"\ntrials = 10\n[grid]\n\"learning.phi\" = [8.0]\n";
    let sweep = taskilc_sweep::Sweep::parse(text, "bench.toml", &dir).unwrap();
    let exp = taskilc_experiment::preset("lissajous").unwrap().experiment;
    let mut group = c.benchmark_group("sweep");
    group.sample_size(20);
    group.bench_function("one case (load, check, 10 trials, metrics)", |b| {
        b.iter(|| taskilc_sweep::run_case(&sweep, 0))
    });
    group.bench_function("the 10-trial learning run it wraps", |b| {
        b.iter(|| {
            let mut learner = exp.learner().unwrap();
            let mut rec = learner.new_record();
            let mut last = 0.0;
            for _ in 0..10 {
                last = learner.run_trial(&mut rec).unwrap().rms_error_m;
            }
            last
        })
    });
    group.finish();
}

criterion_group!(benches, case);
criterion_main!(benches);
