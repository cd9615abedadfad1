//! The convergence certificate on the shipped experiments: the lifted plant G against finite
//! differences of the simulator's own trial loops (the continuous controller, the pen on the
//! paper with force learning, the digital controller, a mismatched plant with friction), its
//! two passes against each other, and the certificate's boundaries against simulation.

use std::path::Path;
use taskilc::analysis::certificate::{About, CertifyOptions, Convergence};
use taskilc::model::State;
use taskilc::{Experiment, JointVector, TrialRecord};

fn experiment(name: &str) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../experiments")
        .join(format!("{name}.toml"));
    taskilc_experiment::load(Some(&path), &[])
        .unwrap()
        .experiment
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A smooth pseudo-random input direction: a few sines per coordinate.
fn direction(points: usize, nz: usize, seed: u64) -> Vec<f64> {
    let mut z = vec![0.0; points * nz];
    for c in 0..nz {
        let (f1, f2) = (1.0 + (seed + c as u64) as f64 * 0.7, 3.3 + c as f64);
        for j in 0..points {
            let s = j as f64 / points as f64;
            z[j * nz + c] = (std::f64::consts::TAU * f1 * s).sin()
                + 0.5 * (std::f64::consts::TAU * f2 * s + 1.0).cos();
        }
    }
    z
}

/// The outputs the learning reads at the controller's samples of a simulated trial.
fn outputs(rec: &TrialRecord, period: usize, dim: usize, contact: bool) -> Vec<f64> {
    let (dx, dx_dot) = rec.learning_errors();
    let mut y = Vec::new();
    for k in (0..rec.len()).step_by(period) {
        y.extend((0..dim).map(|c| dx[k][c]));
        y.extend((0..dim).map(|c| dx_dot[k][c]));
        if contact {
            y.push(rec.lambda[k]);
        }
    }
    y
}

/// G δz from the forward pass against the central difference of two trials of the simulator
/// itself (its own trial loop, whatever kernel and world), about trial `trial`; and the passes'
/// duality on the same plant.
fn check_against_the_simulator(name: &str, trial: usize, tol: f64) {
    let exp = experiment(name);
    let force = exp.force_learning().is_some();
    let contact = exp.contact.is_some();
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
    let sim = learner.simulator();
    let lin = sim.linearize(trial, &start, (&v, &sigma), force).unwrap();
    let g = &lin.plant;
    let (p, nz, ny, r) = (g.points(), g.inputs(), g.outputs(), lin.period);
    let dim = exp.robot.task().dim();
    // the replay is the trial
    let y_rec = outputs(&rec, r, dim, contact);
    let worst = lin
        .outputs
        .iter()
        .zip(&y_rec)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        worst < 1e-9,
        "{name}: the replay differs from the trial by {worst:e}"
    );
    let dz = direction(p, nz, 3);
    let mut gdz = vec![0.0; p * ny];
    g.forward(&dz, &mut gdz);
    // the same direction through two simulated trials
    let eps = 1e-4;
    let spread = |s: f64| {
        let (mut v2, mut sig2) = (v.clone(), sigma.clone());
        for k in 0..v.len() {
            let j = k / r;
            for c in 0..dim {
                v2[k][c] += s * dz[j * nz + c];
            }
            if force {
                sig2[k] += s * dz[j * nz + dim];
            }
        }
        (v2, sig2)
    };
    let mut run = |s: f64| {
        let (v2, sig2) = spread(s);
        let mut rec2 = learner.new_record();
        learner
            .simulator()
            .run_trial(trial, &v2, &sig2, &mut rec2)
            .unwrap();
        outputs(&rec2, r, dim, contact)
    };
    let (yp, ym) = (run(eps), run(-eps));
    let fd: Vec<f64> = yp
        .iter()
        .zip(&ym)
        .map(|(a, b)| (a - b) / (2.0 * eps))
        .collect();
    // per output kind, relative to that kind's size
    for (kind, rows) in [
        ("dx", 0..dim),
        ("dx_dot", dim..2 * dim),
        ("lambda", 2 * dim..ny),
    ] {
        let pick = |y: &[f64]| -> Vec<f64> {
            (0..p)
                .flat_map(|j| rows.clone().map(move |i| (j, i)))
                .map(|(j, i)| y[j * ny + i])
                .collect()
        };
        let (a, b) = (pick(&gdz), pick(&fd));
        if a.is_empty() {
            continue;
        }
        let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let err = a
            .iter()
            .zip(&b)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            err <= tol * scale,
            "{name} {kind}: |G dz - fd| = {err:e}, |fd| = {scale:e}"
        );
    }
    // ⟨G x, w⟩ = ⟨x, Gᵀ w⟩
    let w: Vec<f64> = (0..p * ny)
        .map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5)
        .collect();
    let mut gtw = vec![0.0; p * nz];
    g.adjoint(&w, &mut gtw);
    let (lhs, rhs) = (dot(&gdz, &w), dot(&dz, &gtw));
    let scale = (dot(&gdz, &gdz) * dot(&w, &w)).sqrt();
    assert!(
        (lhs - rhs).abs() <= 1e-12 * scale,
        "{name}: <Gx,w> {lhs} against <x,G'w> {rhs}"
    );
}

#[test]
fn the_lifted_plant_is_the_simulators_derivative_continuous_controller() {
    check_against_the_simulator("lissajous", 3, 2e-6);
}

#[test]
fn the_lifted_plant_is_the_simulators_derivative_pen_on_the_paper() {
    check_against_the_simulator("handwriting-circle", 2, 2e-6);
}

#[test]
fn the_lifted_plant_is_the_simulators_derivative_digital_controller() {
    check_against_the_simulator("rate-slow-gains", 2, 2e-6);
}

#[test]
fn the_lifted_plant_is_the_simulators_derivative_mismatched_plant_with_friction() {
    check_against_the_simulator("mismatch-friction", 2, 2e-6);
}

fn options(about: About, predict: usize) -> CertifyOptions {
    CertifyOptions {
        about,
        predict,
        boundary: true,
        robustness: false,
    }
}

#[test]
fn about_the_desired_motion_the_prediction_is_the_simulation() {
    // near the learning's limit the trials stay in the linear regime: the linear model's
    // errors are the simulated ones
    let exp = experiment("lissajous");
    let c = exp.certify(&options(About::Desired, 8)).unwrap();
    assert_eq!(c.predicted.len(), 8);
    for p in &c.predicted {
        let rel = (p.predicted_rms_m - p.simulated_rms_m).abs() / p.simulated_rms_m;
        assert!(rel < 1e-3, "trial {}: {p:?}", p.trial);
    }
    assert_eq!(c.departs_at, None);
}

#[test]
fn the_lissajous_run_is_not_monotone_and_its_rise_is_predicted_from_trial_2() {
    let exp = experiment("lissajous");
    let c = exp.certify(&options(About::Trial(2), 1)).unwrap();
    assert_eq!(c.convergence, Convergence::Asymptotic, "{}", c.verdict());
    assert!(c.norm > 1.0 && c.spectral_radius < 1.0);
    // the simulated error rises from trial 2 to 3, and the prediction from trial 2 says so
    let rms2 = {
        let mut learner = exp.learner().unwrap();
        let mut rec = learner.new_record();
        learner.run_trial(&mut rec).unwrap();
        learner.run_trial(&mut rec).unwrap().rms_error_m
    };
    let p3 = c.predicted[0];
    assert!(
        p3.simulated_rms_m > rms2 && p3.predicted_rms_m > rms2,
        "{p3:?} after {rms2}"
    );
    // Appendix A's bound is not the boundary: learning converges (asymptotically) far beyond
    let b = c.phi.unwrap();
    assert!(b.asymptotic.unwrap() > 3.0 * c.appendix_a_bound, "{b:?}");
}

/// The largest force-error RMS ratio between consecutive trials over the last `tail` of `n`.
fn force_growth(exp: &Experiment, n: usize) -> f64 {
    let recs = exp.run(|_, _| {}).unwrap();
    let f: Vec<f64> = recs
        .iter()
        .map(|r| {
            r.metrics(exp.motion.duration())
                .contact
                .unwrap()
                .rms_force_error_n
        })
        .collect();
    f[n - 1] / f[n - 6]
}

#[test]
fn the_force_gain_boundary_is_the_simulated_one() {
    // eq. 27's loop has its own limit, near 2 on the hand-writing robot: the certificate's
    // asymptotic boundary, and the simulation on both sides of it
    let exp = experiment("handwriting-circle");
    let c = exp
        .certify(&CertifyOptions {
            predict: 0,
            ..options(About::Trial(1), 0)
        })
        .unwrap();
    let limit = c.force_gain.unwrap().asymptotic.unwrap();
    assert!((1.9..2.1).contains(&limit), "force gain limit {limit}");
    let with_gain = |g: f64| {
        let mut e = exp.clone();
        e.contact.as_mut().unwrap().force_gain = g;
        e.trials = 30;
        e
    };
    let below = force_growth(&with_gain(0.9 * limit), 30);
    let above = force_growth(&with_gain(1.1 * limit), 30);
    assert!(
        below < 1.0,
        "force error over 5 trials at 0.9 x the limit: x{below}"
    );
    assert!(
        above > 1.0,
        "force error over 5 trials at 1.1 x the limit: x{above}"
    );
}

#[test]
fn on_the_digital_controller_the_predicted_curve_not_the_radius_decides() {
    // the 100 Hz digital controller: E's diagonal gives ρ < 1 up to Φ ≈ 1.68 (the sampled-data
    // limit), but E is far from normal (‖E‖ ≈ 8 at Φ = 1.5): the deviation grows for many
    // trials before the radius could matter, and the arm runs away first. The linear model's
    // predicted errors show it: at Φ = 1.5 they grow tenfold within 14 trials, and the
    // simulation stops in trial 12
    let mut exp = experiment("rate-slow-gains");
    exp.learning = std::sync::Arc::new(taskilc::DType { phi: 1.5 });
    let c = exp.certify(&options(About::Trial(1), 14)).unwrap();
    let limit = c.phi.unwrap().asymptotic.unwrap();
    assert!((1.6..1.75).contains(&limit), "{limit}");
    assert_eq!(c.convergence, Convergence::Asymptotic);
    assert!(c.norm > 5.0, "{}", c.norm);
    let first = c.predicted[0].predicted_rms_m;
    assert!(
        c.predicted.iter().any(|p| p.predicted_rms_m > 10.0 * first),
        "{:?}",
        c.predicted
    );
    let stopped = c.predicted.iter().position(|p| p.simulated_rms_m.is_nan());
    assert!(matches!(stopped, Some(i) if i < 14), "{:?}", c.predicted);
    // beyond the limit the radius itself says no
    exp.learning = std::sync::Arc::new(taskilc::DType { phi: 1.1 * limit });
    let c = exp.certify(&options(About::Trial(1), 0)).unwrap();
    assert_eq!(c.convergence, Convergence::Diverges, "{}", c.verdict());
}

#[test]
fn the_continuous_controllers_sampled_limit_sees_the_feedback_within_the_step() {
    // the Lissajous experiment on a 10 ms grid: the open-loop estimate 2 / ((h/2) λ_max) = 3.40
    // cried wolf at the paper's Φ = 8; the closed loop's diagonal block at rest gives 21.3, the
    // certificate's along trial 1 agrees to a few per cent, and the run converges without a
    // warning of growth
    let mut exp = experiment("lissajous");
    exp.dt = 0.01;
    let limit = exp.learning_limit();
    assert!(
        !limit.digital && (20.0..23.0).contains(&limit.phi_max),
        "{limit:?}"
    );
    let open_loop = 2.0 / (0.5 * exp.dt * limit.mobility_per_kg);
    assert!((open_loop - 3.40).abs() < 0.01, "{open_loop}");
    let c = exp.certify(&options(About::Trial(1), 0)).unwrap();
    let along = c.phi.unwrap().asymptotic.unwrap();
    assert!(
        (along / limit.phi_max - 1.0).abs() < 0.05,
        "{along} against {}",
        limit.phi_max
    );
    let check = exp.check().unwrap();
    assert!(
        !exp.warnings_with(&check)
            .iter()
            .any(|w| w.contains("sampled update")),
        "{:?}",
        exp.warnings_with(&check)
    );
    exp.trials = 60;
    let recs = exp.run(|_, _| {}).unwrap();
    let m: Vec<f64> = recs.iter().map(|r| r.metrics(2.0).rms_error_m).collect();
    assert!(m[59] < m[0] / 300.0, "{} -> {}", m[0], m[59]);
}

/// The verdict of `exp` run as it is: whether its learning settled.
fn settles(exp: &Experiment) -> bool {
    let recs = exp.run(|_, _| {}).unwrap();
    let metrics: Vec<_> = recs
        .iter()
        .zip(1..)
        .map(|(r, n)| {
            let mut m = r.metrics(exp.motion.duration());
            m.trial = n;
            m
        })
        .collect();
    taskilc::Verdict::of(&metrics, exp.learns_force(), None)
        .unwrap()
        .converged
}

#[test]
fn the_mass_scale_range_holds_in_simulation_at_its_ends() {
    // the paper's Lissajous run keeps asymptotic convergence (rho about 0.99 to 0.9995) for
    // plants 1/8 to 8 times as heavy as the model; simulated at both ends, learning settles (the
    // heavy arm slowly: |E| is about 380 there, and it wanders for 100 trials before it falls)
    let exp = experiment("lissajous");
    let c = exp
        .certify(&CertifyOptions {
            boundary: false,
            robustness: true,
            ..options(About::Last, 0)
        })
        .unwrap();
    let r = c.robustness.unwrap();
    assert_eq!((r.low, r.high), (None, None), "{r:?}");
    for (scale, trials) in [(0.125, 30), (8.0, 150)] {
        let mut e = exp.clone();
        e.realities.mismatch.mass_scale = scale;
        e.trials = trials;
        assert!(settles(&e), "mass scale {scale}: learning did not settle");
    }
}

#[test]
fn the_mass_scales_are_judged_at_the_scaled_plants_own_step() {
    // a lighter hand-writing arm is stiffer: at a third of the masses, the nominal step (and
    // even the scaled plant's automatic one) is at RK4's edge, which once showed as a mass
    // limit of 0.341; integrated finely, the learning keeps converging at 1/8, as simulated
    let exp = experiment("handwriting-circle");
    let c = exp
        .certify(&CertifyOptions {
            boundary: false,
            robustness: true,
            ..options(About::Trial(1), 0)
        })
        .unwrap();
    let r = c.robustness.unwrap();
    assert_eq!(r.low, None, "{r:?}");
    let mut e = exp.clone();
    e.realities.mismatch.mass_scale = 0.125;
    e.substeps = taskilc::sim::step_size::Substeps::Fixed(8);
    e.trials = 30;
    assert!(settles(&e), "mass scale 1/8: learning did not settle");
}
