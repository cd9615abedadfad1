//! The fast linearisation of the learning laws (`LinearizeOptions::for_learning`) against the
//! exact one of the certificate on the shipped experiments: G z and Gᵀ w for smooth z and w
//! within a tight bound of the exact plant's, and the exact options through `linearize_with`
//! the certificate's `linearize`, bit for bit.

use std::path::Path;
use std::time::Instant;
use taskilc::model::State;
use taskilc::sim::{Linearization, LinearizeOptions, Simulator};
use taskilc::{Experiment, JointVector, Learner};

fn experiment(name: &str) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../experiments")
        .join(format!("{name}.toml"));
    taskilc_experiment::load(Some(&path), &[])
        .unwrap()
        .experiment
}

/// A smooth pseudo-random signal: a few sines per coordinate (as `tests/certificate.rs`).
fn direction(points: usize, n: usize, seed: u64) -> Vec<f64> {
    let mut z = vec![0.0; points * n];
    for c in 0..n {
        let (f1, f2) = (1.0 + (seed + c as u64) as f64 * 0.7, 3.3 + c as f64);
        for j in 0..points {
            let s = j as f64 / points as f64;
            z[j * n + c] = (std::f64::consts::TAU * f1 * s).sin()
                + 0.5 * (std::f64::consts::TAU * f2 * s + 1.0).cos();
        }
    }
    z
}

fn norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn relative(a: &[f64], exact: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(exact).map(|(x, y)| x - y).collect();
    norm(&d) / norm(exact)
}

/// An experiment's learner after `trial - 1` trials, with what linearising trial `trial`
/// needs: its learned signals, its start, whether it learns the force.
struct Case {
    learner: Learner,
    trial: usize,
    v: Vec<nalgebra::Vector3<f64>>,
    sigma: Vec<f64>,
    start: State,
    force: bool,
}

impl Case {
    fn new(name: &str, trial: usize) -> Self {
        Self::of(&experiment(name), trial)
    }

    fn of(exp: &Experiment, trial: usize) -> Self {
        let force = exp.force_learning().is_some();
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        for _ in 1..trial {
            learner.run_trial(&mut rec).unwrap();
        }
        let (v, sigma) = (
            learner.feedforward().to_vec(),
            learner.force_correction().to_vec(),
        );
        learner.run_trial(&mut rec).unwrap();
        let dof = rec.dof;
        let start = State {
            q: JointVector::from_slice(&rec.q[..dof]),
            qdot: JointVector::from_slice(&rec.qdot[..dof]),
        };
        Self {
            learner,
            trial,
            v,
            sigma,
            start,
            force,
        }
    }

    fn sim(&mut self) -> &mut Simulator {
        self.learner.simulator()
    }

    fn linearize(&mut self, options: &LinearizeOptions) -> Linearization {
        let (trial, start, force) = (self.trial, self.start, self.force);
        let (v, sigma) = (self.v.clone(), self.sigma.clone());
        self.sim()
            .linearize_with(trial, &start, (&v, &sigma), force, options)
            .unwrap()
    }

    /// The least of `reps` timings of `f` (s).
    fn time<T>(&mut self, reps: usize, mut f: impl FnMut(&mut Self) -> T) -> f64 {
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(f(self));
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The trial itself, simulated (s).
    fn trial_time(&mut self, reps: usize) -> f64 {
        let mut rec = self.learner.new_record();
        let (trial, v, sigma) = (self.trial, self.v.clone(), self.sigma.clone());
        self.time(reps, |c| {
            c.sim().run_trial(trial, &v, &sigma, &mut rec).unwrap()
        })
    }
}

/// The worst relative error of G z and of Gᵀ w of `fast` against `exact`, over three smooth
/// z and three smooth w.
fn errors(fast: &Linearization, exact: &Linearization) -> (f64, f64) {
    let (g, e) = (&fast.plant, &exact.plant);
    let (p, nz, ny) = (g.points(), g.inputs(), g.outputs());
    let (mut forward, mut adjoint) = (0.0_f64, 0.0_f64);
    for seed in 1..=3 {
        let z = direction(p, nz, seed);
        let (mut yg, mut ye) = (vec![0.0; p * ny], vec![0.0; p * ny]);
        g.forward(&z, &mut yg);
        e.forward(&z, &mut ye);
        forward = forward.max(relative(&yg, &ye));
        let w = direction(p, ny, seed + 10);
        let (mut zg, mut ze) = (vec![0.0; p * nz], vec![0.0; p * nz]);
        g.adjoint(&w, &mut zg);
        e.adjoint(&w, &mut ze);
        adjoint = adjoint.max(relative(&zg, &ze));
    }
    (forward, adjoint)
}

/// The shipped experiments measured: name and the trial linearised.
const CASES: [(&str, usize); 4] = [
    ("lissajous", 3),
    ("handwriting-circle", 2),
    ("rate-1000", 2),
    ("arm7-circle", 2),
];

/// The learning laws' default within `bound` of the exact plant on an experiment, in G z and
/// in Gᵀ w (measured: the bounds are about twice the errors, which are the interpolation's).
fn fast_is_close(name: &str, trial: usize, bound: f64) {
    let mut case = Case::new(name, trial);
    let exact = case.linearize(&LinearizeOptions::exact());
    let fast = case.linearize(&LinearizeOptions::for_learning());
    // the reference is the same trial, to rounding
    let worst = fast
        .outputs
        .iter()
        .zip(&exact.outputs)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-9, "{name}: the replays differ by {worst:e}");
    let (forward, adjoint) = errors(&fast, &exact);
    assert!(
        forward < bound && adjoint < bound,
        "{name}: G z off by {forward:e}, G' w by {adjoint:e} (bound {bound:e})"
    );
}

#[test]
fn the_fast_plant_is_close_continuous_controller() {
    // measured 3.8e-4 and 5.3e-4
    fast_is_close("lissajous", 3, 1e-3);
}

#[test]
fn the_fast_plant_is_close_pen_on_the_paper() {
    // measured 7.3e-5 and 4.6e-5
    fast_is_close("handwriting-circle", 2, 1.5e-4);
}

#[test]
fn the_fast_plant_is_close_digital_controller() {
    // measured 2.9e-4 and 3.9e-4
    fast_is_close("rate-1000", 2, 8e-4);
}

#[test]
fn the_fast_plant_is_close_seven_joints() {
    // measured 2.5e-5 and 1.1e-5
    fast_is_close("arm7-circle", 2, 5e-5);
}

#[test]
fn a_slow_controllers_samples_are_differentiated_20_ms_apart() {
    // the 100 Hz controller: every second sample (a stride of 20 would miss by 65 %);
    // measured 9.0e-4 and 3.8e-4
    let fast = LinearizeOptions::for_learning();
    assert_eq!(
        [1e-4, 1e-3, 0.004, 0.01, 0.05].map(|p| fast.stride_at(p)),
        [20, 20, 5, 2, 1]
    );
    assert_eq!(LinearizeOptions::exact().stride_at(0.01), 1);
    fast_is_close("rate-slow-gains", 2, 2e-3);
}

#[test]
fn without_interpolation_the_fast_differences_are_the_exact_ones() {
    // every sample differentiated: forward differences (1e-7) on the compiled kernel (the same
    // closed loop, to rounding); central ones on it agree to rounding. The pen on the paper,
    // and the Lissajous trial in three substeps per grid step
    let mut substeps = experiment("lissajous");
    substeps.substeps = taskilc::sim::step_size::Substeps::Fixed(3);
    for (name, exp) in [
        ("handwriting-circle", experiment("handwriting-circle")),
        ("lissajous, 3 substeps", substeps),
    ] {
        let mut case = Case::of(&exp, 2);
        let exact = case.linearize(&LinearizeOptions::exact());
        let every = LinearizeOptions {
            stride: 1,
            ..LinearizeOptions::for_learning()
        };
        let (forward, adjoint) = errors(&case.linearize(&every), &exact);
        assert!(
            forward < 2e-6 && adjoint < 3e-6,
            "{name}: {forward:e} {adjoint:e}"
        );
        let central = LinearizeOptions {
            one_sided: false,
            ..every
        };
        let (forward, adjoint) = errors(&case.linearize(&central), &exact);
        assert!(
            forward < 1e-8 && adjoint < 1e-8,
            "{name}: {forward:e} {adjoint:e}"
        );
    }
}

#[test]
fn the_exact_options_are_linearize_bit_for_bit() {
    for (name, trial) in [("handwriting-circle", 2), ("rate-slow-gains", 2)] {
        let mut case = Case::new(name, trial);
        let (t, start, force) = (case.trial, case.start, case.force);
        let (v, sigma) = (case.v.clone(), case.sigma.clone());
        let a = case
            .sim()
            .linearize(t, &start, (&v, &sigma), force)
            .unwrap();
        let b = case.linearize(&LinearizeOptions::exact());
        assert!(a.plant == b.plant, "{name}: the plants differ");
        assert_eq!(a.outputs, b.outputs, "{name}");
        assert_eq!(a.states, b.states, "{name}");
        assert_eq!(a.inputs, b.inputs, "{name}");
    }
}

#[test]
fn a_linearisation_into_another_is_a_new_one() {
    // the storage of a continuous controller's plant (F set, 2 inputs, 4 outputs) reused for
    // the pen on the paper (3 inputs, 5 outputs) and then a digital controller (F zero)
    let mut kept = Case::new("lissajous", 2).linearize(&LinearizeOptions::exact());
    for (name, options) in [
        ("handwriting-circle", LinearizeOptions::for_learning()),
        ("rate-1000", LinearizeOptions::for_learning()),
        ("rate-1000", LinearizeOptions::exact()),
    ] {
        let mut case = Case::new(name, 2);
        let new = case.linearize(&options);
        let (t, start, force) = (case.trial, case.start, case.force);
        let (v, sigma) = (case.v.clone(), case.sigma.clone());
        case.sim()
            .linearize_into(&mut kept, t, &start, (&v, &sigma), force, &options)
            .unwrap();
        assert!(kept.plant == new.plant, "{name}: the plants differ");
        assert_eq!(kept.outputs, new.outputs, "{name}");
        assert_eq!(kept.states, new.states, "{name}");
        assert_eq!(kept.inputs, new.inputs, "{name}");
        assert_eq!(kept.period, new.period, "{name}");
    }
}

/// The measurements behind `LinearizeOptions::for_learning`: times and errors of each option
/// on each shipped experiment (`cargo test --release -p taskilc-experiment --test
/// fast_linearize -- --ignored --nocapture`).
#[test]
#[ignore]
fn measure() {
    use taskilc::sim::Interpolation::{Cubic, Linear};
    let only = std::env::var("CASES").ok();
    let mut cases: Vec<(String, Experiment, usize)> = CASES
        .iter()
        .chain(&[("rate-slow-gains", 2), ("mismatch-friction", 2)])
        .map(|&(name, trial)| (name.to_string(), experiment(name), trial))
        .collect();
    let mut coarse = experiment("lissajous");
    coarse.dt = 0.01;
    cases.push(("lissajous-dt10".into(), coarse, 2));
    for (name, exp, trial) in cases {
        if only
            .as_ref()
            .is_some_and(|o| !o.split(',').any(|n| n == name))
        {
            continue;
        }
        let mut case = Case::of(&exp, trial);
        let exact = case.linearize(&LinearizeOptions::exact());
        let t_trial = case.trial_time(20);
        let t_exact = case.time(3, |c| c.linearize(&LinearizeOptions::exact()));
        println!(
            "{name}: P = {}, trial {:.2} ms, exact {:.1} ms ({:.0} x)",
            exact.plant.points(),
            1e3 * t_trial,
            1e3 * t_exact,
            t_exact / t_trial
        );
        let mut options = vec![
            (1, false, false, Linear),
            (1, true, false, Linear),
            (1, false, true, Linear),
            (1, true, true, Linear),
        ];
        let strides: Vec<usize> = std::env::var("STRIDES").map_or(vec![5, 10, 20, 30, 50], |s| {
            s.split(',').map(|x| x.parse().unwrap()).collect()
        });
        for stride in strides {
            options.push((stride, true, true, Linear));
            options.push((stride, true, true, Cubic));
        }
        let mut kept = case.linearize(&LinearizeOptions::exact());
        for (stride, one_sided, compiled_kernel, interpolation) in options {
            let o = LinearizeOptions {
                stride,
                max_spacing_s: f64::INFINITY,
                one_sided,
                compiled_kernel,
                interpolation,
            };
            let fast = case.linearize(&o);
            let t = case.time(5, |c| c.linearize(&o));
            let (trial, start, force) = (case.trial, case.start, case.force);
            let (v, sigma) = (case.v.clone(), case.sigma.clone());
            let t_into = case.time(5, |c| {
                c.sim()
                    .linearize_into(&mut kept, trial, &start, (&v, &sigma), force, &o)
                    .unwrap()
            });
            let (f, a) = errors(&fast, &exact);
            println!(
                "  stride {stride:>2} one-sided {one_sided:<5} kernel {compiled_kernel:<5} \
                 {interpolation:?}: {:7.2} ms ({:5.2} x trial), into {:7.2} ms ({:5.2} x)  \
                 G z {f:.1e}  G'w {a:.1e}",
                1e3 * t,
                t / t_trial,
                1e3 * t_into,
                t_into / t_trial
            );
        }
    }
}

/// The default's times against the trial's and the exact linearisation's, measured in turns
/// (the least of each over the rounds), so that a machine whose load changes gives honest
/// ratios: `cargo test --release -p taskilc-experiment --test fast_linearize -- --ignored
/// --nocapture ratios`.
#[test]
#[ignore]
fn ratios() {
    let fast = LinearizeOptions::for_learning();
    for (name, trial) in CASES {
        let mut case = Case::new(name, trial);
        let exact = case.linearize(&LinearizeOptions::exact());
        let new = case.linearize(&fast);
        let (forward, adjoint) = errors(&new, &exact);
        let mut kept = new.clone();
        let (t, start, force) = (case.trial, case.start, case.force);
        let (v, sigma) = (case.v.clone(), case.sigma.clone());
        let mut least = [f64::INFINITY; 4];
        for round in 0..10 {
            let times = [
                case.trial_time(3),
                if round < 3 {
                    case.time(1, |c| c.linearize(&LinearizeOptions::exact()))
                } else {
                    f64::INFINITY
                },
                case.time(3, |c| c.linearize(&fast)),
                case.time(3, |c| {
                    c.sim()
                        .linearize_into(&mut kept, t, &start, (&v, &sigma), force, &fast)
                        .unwrap()
                }),
            ];
            for (l, t) in least.iter_mut().zip(times) {
                *l = l.min(t);
            }
        }
        let [trial, exact, new, into] = least;
        println!(
            "{name}: trial {:.2} ms; exact {:.1} ms ({:.0} x); fast {:.2} ms ({:.2} x), \
             into a kept one {:.2} ms ({:.2} x); G z {forward:.1e}, G'w {adjoint:.1e}",
            1e3 * trial,
            1e3 * exact,
            exact / trial,
            1e3 * new,
            new / trial,
            1e3 * into,
            into / trial
        );
    }
}

/// About the trial a simulator just ran, its record is the reference the replay would be: the
/// same plant, bit for bit, in the ideal world (the record read, no replay), with the pen on
/// the paper, on seven joints, and in a world it replays (a digital controller).
#[test]
fn a_linearisation_about_the_record_is_the_replayed_one() {
    for name in [
        "lissajous",
        "handwriting-circle",
        "arm7-circle",
        "rate-1000",
    ] {
        let exp = experiment(name);
        let force = exp.force_learning().is_some();
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        learner.run_trial(&mut rec).unwrap();
        let (v, sigma) = (
            learner.feedforward().to_vec(),
            learner.force_correction().to_vec(),
        );
        let sim = learner.simulator();
        sim.run_trial(2, &v, &sigma, &mut rec).unwrap();
        let options = LinearizeOptions::for_learning();
        let start = sim.start();
        let replayed = sim
            .linearize_with(2, &start, (&v, &sigma), force, &options)
            .unwrap();
        let mut about = sim
            .linearize_with(1, &start, (&v, &sigma), force, &LinearizeOptions::exact())
            .unwrap();
        sim.linearize_about(&mut about, &rec, (&v, &sigma), force, &options)
            .unwrap();
        assert_eq!(about.states, replayed.states, "{name}");
        assert_eq!(about.outputs, replayed.outputs, "{name}");
        assert_eq!(about.inputs, replayed.inputs, "{name}");
        assert!(about.plant == replayed.plant, "{name}: the plants differ");
    }
}
