//! Criterion benches of the kernels and the paper's learning run.
//!
//! `cargo bench -p taskilc --bench core`; the numbers, the machine and the comparison with the
//! C++ reference loop are in docs/benchmarks.md.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use std::hint::black_box;
use taskilc::{Workspace, dynamics, kinematics, paper};

fn kernels(c: &mut Criterion) {
    let exp = paper::lissajous();
    let robot = &exp.robot;
    let mut ws = Workspace::new(robot);
    let q = exp.q0;
    let mut qd = taskilc::JointVector::zeros(4);
    qd.copy_from_slice(&[0.3, -0.2, 0.5, 0.1]);
    let tau = taskilc::JointVector::from_slice(&[0.1, 0.05, -0.01, 0.002]);
    c.bench_function(
        "planar4/forward_dynamics (FK + CRBA + RNEA + Cholesky)",
        |b| {
            b.iter(|| {
                kinematics::forward_kinematics(robot, &mut ws, black_box(&q));
                dynamics::forward_dynamics(robot, &mut ws, black_box(&qd), black_box(&tau)).unwrap()
            })
        },
    );

    let mut learner = exp.learner().unwrap();
    let sim = learner.simulator();
    let s0 = sim.start();
    let v = Vector2::new(0.01, -0.02);
    c.bench_function("planar4/rk4_step (4 closed-loop evaluations)", |b| {
        b.iter(|| {
            let mut s = s0;
            sim.step(black_box(0.5), &mut s, (v, 0.0), (v, 0.0))
                .unwrap();
            s
        })
    });
}

fn trials(c: &mut Criterion) {
    let exp = paper::lissajous();
    let mut group = c.benchmark_group("lissajous");
    group.sample_size(20);
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    group.bench_function("one trial (3000 RK4 steps, recorded)", |b| {
        b.iter(|| learner.run_trial(&mut rec).unwrap())
    });
    group.bench_function("10-trial learning run (eq. 2 + eq. 3)", |b| {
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

criterion_group!(benches, kernels, trials);
criterion_main!(benches);
