//! Criterion benches of the kernels and the paper's learning run.
//!
//! `cargo bench -p taskilc-experiment --bench core`; the numbers, the machine and the comparison with the
//! C++ reference loop are in docs/benchmarks.md.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Vector2, Vector3};
use std::hint::black_box;
use taskilc::{RobotData, dynamics, kinematics};

fn kernels(c: &mut Criterion) {
    let exp = paper("lissajous");
    let robot = &exp.robot;
    let mut ws = RobotData::new(robot);
    let q = exp.q0;
    let mut qdot = taskilc::JointVector::zeros(4);
    qdot.copy_from_slice(&[0.3, -0.2, 0.5, 0.1]);
    let tau = taskilc::JointVector::from_slice(&[0.1, 0.05, -0.01, 0.002]);
    c.bench_function(
        "planar4/forward_dynamics (FK + CRBA + RNEA + Cholesky)",
        |b| {
            b.iter(|| {
                kinematics::forward_kinematics(robot, &mut ws, black_box(&q));
                dynamics::forward_dynamics(robot, &mut ws, black_box(&qdot), black_box(&tau))
                    .unwrap()
            })
        },
    );

    let mut learner = exp.learner().unwrap();
    let sim = learner.simulator();
    let s0 = sim.start();
    let v = Vector3::new(0.01, -0.02, 0.0);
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
    let exp = paper("lissajous");
    let mut group = c.benchmark_group("lissajous");
    group.sample_size(20);
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    group.bench_function("one trial (3000 RK4 steps, recorded)", |b| {
        b.iter(|| learner.run_trial(&mut rec).unwrap())
    });
    // what a run pays before its first trial: Experiment::check (the stable-step estimate over
    // 65 postures among its rules) and the simulator's set-up
    group.bench_function("learner (checks and set-up)", |b| {
        b.iter(|| exp.learner().unwrap())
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
    // what `taskilc run` and Python's Experiment.run time: the experiment was checked when it
    // was loaded, so the learner is built with that check's integration
    let integration = exp.check().unwrap();
    group.bench_function(
        "10-trial learning run, checked at load (as taskilc run times it)",
        |b| {
            b.iter(|| {
                let mut learner = exp.learner_with(integration).unwrap();
                let mut rec = learner.new_record();
                let mut last = 0.0;
                for _ in 0..10 {
                    last = learner.run_trial(&mut rec).unwrap().rms_error_m;
                }
                last
            })
        },
    );
    group.finish();

    let hw = paper("handwriting-circle");
    let mut group = c.benchmark_group("handwriting");
    group.sample_size(20);
    let mut learner = hw.learner().unwrap();
    let mut rec = learner.new_record();
    group.bench_function(
        "one trial (3000 RK4 steps with the constraint solve, recorded)",
        |b| b.iter(|| learner.run_trial(&mut rec).unwrap()),
    );
    let mut learner = hw.learner().unwrap();
    let sim = learner.simulator();
    let s0 = sim.start();
    group.bench_function("rk4_step (4 constrained evaluations)", |b| {
        b.iter(|| {
            let mut s = s0;
            sim.step(
                black_box(0.5),
                &mut s,
                (Vector3::zeros(), 0.0),
                (Vector3::zeros(), 0.0),
            )
            .unwrap();
            s
        })
    });
    group.finish();
}

/// A planar chain of `n` joints with the planar4 arm's total length and mass, links equal, and
/// an experiment on it: a 1 s trial drawing a small Lissajous figure from a curled posture.
fn chain(n: usize) -> taskilc::Experiment {
    let l = vec![0.745 / n as f64; n];
    let lc: Vec<f64> = l.iter().map(|l| l / 2.0).collect();
    let m = vec![2.75 / n as f64; n];
    let iz: Vec<f64> = m.iter().zip(&l).map(|(m, l)| m * l * l / 12.0).collect();
    let robot = taskilc::Robot::planar(format!("planar{n}"), &l, &lc, &m, &iz).unwrap();
    let q0: Vec<f64> = (0..n)
        .map(|i| if i == 0 { 0.3 } else { 2.0 / n as f64 })
        .collect();
    let mut exp = paper("lissajous");
    exp.name = format!("planar{n}");
    exp.robot = robot;
    exp.q0 = taskilc::JointVector::from_slice(&q0);
    exp.hold = 0.0;
    exp.motion = std::sync::Arc::new(taskilc::TimedPath {
        path: taskilc::Lissajous {
            center: Vector3::new(0.1, 0.3, 0.0),
            amplitude: Vector2::new(0.02, 0.02),
            harmonics: Vector2::new(1.0, 2.0),
        },
        timing: taskilc::Timing::MinJerk,
        duration: 1.0,
    });
    // eq. 21 makes the light tip joints stiff for long chains; a light uniform damping keeps the
    // same RK4 step stable for every n, so that only the chain length changes
    exp.damping = taskilc::Damping::Given(vec![0.01; n]);
    exp.dt = 2.5e-4;
    exp
}

fn growth(c: &mut Criterion) {
    let mut group = c.benchmark_group("growth");
    group.sample_size(20);
    for n in [4usize, 7, 12, 24] {
        let exp = chain(n);
        let robot = &exp.robot;
        let mut ws = RobotData::new(robot);
        let q = exp.q0;
        let qdot = taskilc::JointVector::from_slice(&vec![0.2; n]);
        let tau = taskilc::JointVector::from_slice(&vec![0.01; n]);
        group.bench_function(format!("bias torques (RNEA), {n} joints"), |b| {
            kinematics::forward_kinematics(robot, &mut ws, &q);
            b.iter(|| dynamics::bias_torques(robot, &mut ws, black_box(&qdot)))
        });
        group.bench_function(format!("mass matrix (CRBA), {n} joints"), |b| {
            kinematics::forward_kinematics(robot, &mut ws, &q);
            b.iter(|| dynamics::mass_matrix(robot, &mut ws))
        });
        group.bench_function(format!("forward dynamics, {n} joints"), |b| {
            b.iter(|| {
                kinematics::forward_kinematics(robot, &mut ws, black_box(&q));
                dynamics::forward_dynamics(robot, &mut ws, black_box(&qdot), black_box(&tau))
                    .unwrap()
            })
        });
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        group.bench_function(format!("one trial (4000 steps), {n} joints"), |b| {
            b.iter(|| learner.run_trial(&mut rec).unwrap())
        });
    }
    group.finish();
}

/// A trial of the seven-joint arm from its URDF file (task x, y, z, gravity compensated, the
/// spatial kernel), against `urdf-reference.sh` on the same chain (docs/benchmarks.md).
fn arm7(c: &mut Criterion) {
    let exp = paper("arm7-circle");
    let mut group = c.benchmark_group("arm7");
    group.sample_size(20);
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    // trial 1 again and again (v_1 = 0): thousands of learning trials are not the point here
    let zero = vec![Vector3::zeros(); learner.feedforward().len()];
    group.bench_function("one trial (3000 RK4 steps, 7 joints, task xyz)", |b| {
        b.iter(|| {
            learner.set_feedforward(&zero).unwrap();
            learner.run_trial(&mut rec).unwrap()
        })
    });
    group.bench_function("10-trial learning run", |b| {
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

/// The imperfect world's cost (issue 13): one trial of the Lissajous experiment in the ideal
/// world, with a 1 kHz digital controller and 4 plant substeps, and with noise and friction on
/// top; trial 1 again and again.
fn realities(c: &mut Criterion) {
    let ideal = paper("lissajous");
    let mut digital = ideal.clone();
    digital.realities.control_rate_hz = Some(1000.0);
    digital.substeps = taskilc::sim::step_size::Substeps::Fixed(4);
    let mut noise = digital.clone();
    noise.realities.sensing = Some(taskilc::world::sensing::Sensing {
        q_noise_rad: 0.02_f64.to_radians(),
        qdot_noise_radps: 0.05,
        ..Default::default()
    });
    let mut friction = digital.clone();
    friction.realities.friction = Some(taskilc::world::plant::Friction {
        viscous: taskilc::JointVector::from_slice(&[0.02, 0.02, 0.005, 0.001]),
        coulomb: taskilc::JointVector::from_slice(&[0.02, 0.02, 0.005, 0.001]),
        stribeck: taskilc::JointVector::zeros(4),
        stribeck_speed: 0.1,
        smoothing_speed: 0.01,
    });
    let mut noisy = noise.clone();
    noisy.realities.friction = friction.realities.friction.clone();
    let mut group = c.benchmark_group("realities");
    group.sample_size(20);
    for (name, exp) in [
        ("ideal trial (fused kernel)", &ideal),
        ("1 kHz digital trial, 4 plant substeps", &digital),
        ("1 kHz digital trial, 4 substeps, noise", &noise),
        ("1 kHz digital trial, 4 substeps, friction", &friction),
        (
            "1 kHz digital trial, 4 substeps, noise and friction",
            &noisy,
        ),
    ] {
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        let zero = vec![Vector3::zeros(); learner.feedforward().len()];
        group.bench_function(name, |b| {
            b.iter(|| {
                learner.set_feedforward(&zero).unwrap();
                learner.run_trial(&mut rec).unwrap()
            })
        });
    }
    group.finish();
}

/// The certificate's pieces on the Lissajous trial (3001 samples, task dimension 2): the
/// linearisation, the forward and adjoint passes of G, one application of E and its transpose,
/// and the whole certificate as `taskilc certify` computes it.
fn certificate(c: &mut Criterion) {
    use taskilc::analysis::certificate::{About, CertifyOptions};
    use taskilc::learning::lifted::{law::LawMap, map::TrialMap};
    let exp = paper("lissajous");
    let mut group = c.benchmark_group("certificate");
    group.sample_size(10);
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    let (v, sigma) = (
        learner.feedforward().to_vec(),
        learner.force_correction().to_vec(),
    );
    learner.run_trial(&mut rec).unwrap();
    let start = learner.simulator().start();
    group.bench_function("linearise the trial (central differences)", |b| {
        b.iter(|| {
            learner
                .simulator()
                .linearize(1, &start, (&v, &sigma), false)
                .unwrap()
        })
    });
    let lin = learner
        .simulator()
        .linearize(1, &start, (&v, &sigma), false)
        .unwrap();
    let g = &lin.plant;
    let z = vec![0.3; g.points() * g.inputs()];
    let w = vec![0.2; g.points() * g.outputs()];
    let (mut y, mut zt) = (vec![0.0; w.len()], vec![0.0; z.len()]);
    group.bench_function("G z (forward pass)", |b| {
        b.iter(|| g.forward(black_box(&z), &mut y))
    });
    group.bench_function("G^T w (adjoint pass)", |b| {
        b.iter(|| g.adjoint(black_box(&w), &mut zt))
    });
    let law = LawMap::new(&exp.updater().unwrap(), exp.learning.as_ref(), None, false).unwrap();
    let map = TrialMap::new(g, &law);
    let mut out = vec![0.0; z.len()];
    group.bench_function("E z and E^T z", |b| {
        b.iter(|| {
            map.apply_full(black_box(&z), &mut out);
            map.apply_t_full(black_box(&z), &mut out);
        })
    });
    group.bench_function(
        "the whole certificate (10 predicted trials, both boundaries)",
        |b| {
            b.iter(|| {
                exp.certify(&CertifyOptions {
                    about: About::Last,
                    predict: 10,
                    boundary: true,
                    robustness: false,
                })
                .unwrap()
            })
        },
    );
    group.finish();
}

/// The linearisation for the learning laws that relinearise after every trial
/// (`LinearizeOptions::for_learning`) against the certificate's exact one, and the trial itself
/// for their ratio, on the shipped experiments the fast one was measured on: its budget is three
/// times the trial.
fn linearize(c: &mut Criterion) {
    use taskilc::sim::LinearizeOptions;
    let mut group = c.benchmark_group("linearize");
    group.sample_size(10);
    for name in [
        "lissajous",
        "handwriting-circle",
        "rate-1000",
        "arm7-circle",
    ] {
        let exp = paper(name);
        let force = exp.force_learning().is_some();
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        learner.run_trial(&mut rec).unwrap();
        let (v, sigma) = (
            learner.feedforward().to_vec(),
            learner.force_correction().to_vec(),
        );
        let sim = learner.simulator();
        let start = sim.start();
        group.bench_function(format!("{name}: the trial itself"), |b| {
            b.iter(|| sim.run_trial(2, &v, &sigma, &mut rec).unwrap())
        });
        group.bench_function(
            format!("{name}: exact (central differences, every sample)"),
            |b| b.iter(|| sim.linearize(2, &start, (&v, &sigma), force).unwrap()),
        );
        let fast = LinearizeOptions::for_learning();
        group.bench_function(
            format!("{name}: fast (for_learning), a new linearisation"),
            |b| {
                b.iter(|| {
                    sim.linearize_with(2, &start, (&v, &sigma), force, &fast)
                        .unwrap()
                })
            },
        );
        let mut lin = sim
            .linearize_with(2, &start, (&v, &sigma), force, &fast)
            .unwrap();
        group.bench_function(
            format!("{name}: fast (for_learning), into the last one"),
            |b| {
                b.iter(|| {
                    sim.linearize_into(&mut lin, 2, &start, (&v, &sigma), force, &fast)
                        .unwrap()
                })
            },
        );
    }
    group.finish();
}

/// Each learning law's run against the D-type law's, on the Lissajous figure and the
/// hand-writing circle: ten trials from the learner's set-up (the model-based laws'
/// linearisation and update included), per run of ten.
fn laws(c: &mut Criterion) {
    let mut group = c.benchmark_group("laws");
    group.sample_size(10);
    for name in ["lissajous", "handwriting-circle"] {
        for law in ["D", "norm-optimal", "gradient", "inverse"] {
            let set = taskilc_experiment::Override::parse(&format!("learning.law={law}")).unwrap();
            let exp = taskilc_experiment::Source::preset(name)
                .unwrap()
                .load(&[set])
                .unwrap();
            let (exp, integration) = (exp.experiment, exp.integration);
            group.bench_function(format!("{name}: 10 trials, {law}"), |b| {
                b.iter(|| {
                    let mut learner = exp.learner_with(integration).unwrap();
                    let mut rec = learner.new_record();
                    for _ in 0..10 {
                        learner.run_trial(&mut rec).unwrap();
                    }
                })
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    kernels,
    trials,
    growth,
    arm7,
    realities,
    certificate,
    linearize,
    laws
);
criterion_main!(benches);

/// A built-in experiment of the paper, by name.
fn paper(name: &str) -> taskilc::Experiment {
    taskilc_experiment::preset(name)
        .expect("the built-in experiments are valid")
        .experiment
}
