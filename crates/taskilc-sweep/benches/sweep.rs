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

/// Eight cases of the bound study's experiment (issue 19): four values of ζ_1 times two of Φ,
/// on one thread, one by one and in lockstep packs; the same results either way.
fn lockstep(c: &mut Criterion) {
    let dir = std::env::temp_dir();
    let text = "base = \"lissajous\"\ntrials = 10\n[grid]\n\
        \"control.zeta1\" = [1.0, 1.5, 2.0, 2.5]\n\"learning.phi\" = [4.0, 8.0]\n";
    let sweep = taskilc_sweep::Sweep::parse(text, "bench.toml", &dir).unwrap();
    let ids: Vec<usize> = (0..sweep.cases()).collect();
    let json = |lockstep| {
        let cases = taskilc_sweep::run_together(&sweep, &ids, lockstep);
        cases
            .iter()
            .map(|c| c.to_json().to_string())
            .collect::<Vec<_>>()
    };
    assert!(json(true) == json(false), "lockstep changed a result");
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("8 cases of the bound study, one by one", |b| {
        b.iter(|| taskilc_sweep::run_together(&sweep, &ids, false))
    });
    group.bench_function("8 cases of the bound study, in lockstep", |b| {
        b.iter(|| taskilc_sweep::run_together(&sweep, &ids, true))
    });
    group.finish();
}

criterion_group!(benches, case, lockstep);
criterion_main!(benches);
