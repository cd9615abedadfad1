//! The library call behind `taskilc run` and Python's `Experiment.run`: the 10-trial Lissajous
//! learning run through `stream_trials`, keeping every record or none. The Python module's
//! overhead is measured against it by `crates/taskilc-py/bench/run_overhead.py`, in the same
//! sitting (docs/benchmarks.md).
//!
//!     cargo bench -p taskilc-output --bench stream

use criterion::{Criterion, criterion_group, criterion_main};

fn stream(c: &mut Criterion) {
    let loaded = taskilc_experiment::preset("lissajous").expect("the built-in experiment");
    let mut group = c.benchmark_group("stream_trials");
    group.sample_size(30);
    for (name, keep) in [
        ("lissajous, every record kept", true),
        ("lissajous, no record kept", false),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let out = taskilc_output::stream_trials(
                    &loaded.experiment,
                    loaded.integration,
                    &|_| keep,
                    |_, _| Ok(()),
                )
                .expect("a stable run");
                out.metrics.last().map(|m| m.rms_error_m)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, stream);
criterion_main!(benches);
