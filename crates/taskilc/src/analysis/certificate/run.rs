//! Computing a certificate: the reference trial simulated, linearised, the law's map on it,
//! its numbers, the predicted trials against simulated ones, the gain boundaries and the mass
//! scales by bisection.

use super::{
    About, Boundary, Certificate, CertifyError, CertifyOptions, Convergence, MASS_SCALE_RANGE,
    Predicted, Robustness,
};
use crate::analysis::ideal::ideal_motion;
use crate::experiment::Experiment;
use crate::learning::convergence::phi_bound;
use crate::learning::lifted::law::LawMap;
use crate::learning::lifted::map::{Criterion, TrialMap, criterion_holds, largest_gain};
use crate::model::{JointVector, State};
use crate::sim::Linearization;
use crate::sim::step_size::{Integration, Substeps};
use crate::{ExperimentError, TrialRecord};

/// The relative width the gain and mass-scale bisections stop at.
const BISECTION_TOL: f64 = 1e-3;

/// Refuses, before any trial runs, what [`certify`] would refuse of `exp` whatever the motion:
/// an experiment that breaks a rule, a world that cannot be linearised (a pen that lifts, a
/// sensor delay, a differenced velocity), a law with no linear lifted map.
pub fn certifiable(exp: &Experiment) -> Result<(), CertifyError> {
    let integration = exp.check()?;
    exp.learner_with(integration)?.simulator().linearizable()?;
    let force = exp.force_learning();
    LawMap::new(
        &exp.updater()?,
        exp.learning.as_ref(),
        force.as_ref(),
        exp.contact.is_some(),
    )?;
    Ok(())
}

/// The certificate of `exp`: see the [module documentation](super).
pub fn certify(exp: &Experiment, options: &CertifyOptions) -> Result<Certificate, CertifyError> {
    certifiable(exp)?;
    let integration = exp.check()?;
    let (trial, start_input) = match options.about {
        About::Last => (exp.trials.max(1), None),
        About::Trial(0) => return Err(CertifyError::NoSuchTrial(0)),
        About::Trial(n) => (n, None),
        About::Desired => (1, Some(ideal_motion(exp)?.v)),
    };
    let force = exp.force_learning();
    let learns_force = force.is_some();
    let mut learner = exp.learner_with(integration)?;
    // refused before any trial runs
    learner.simulator().linearizable()?;
    if let Some(v) = &start_input {
        learner
            .set_feedforward(v)
            .map_err(|e| ExperimentError::about("feedforward", e.to_string()))?;
    }
    // the trials up to the reference; its learned signals are those before it runs
    let mut rec = learner.new_record();
    let (mut v_ref, mut sigma_ref) = (Vec::new(), Vec::new());
    for n in 1..=trial {
        if n == trial {
            v_ref = learner.feedforward().to_vec();
            sigma_ref = learner.force_correction().to_vec();
        }
        learner.run_trial(&mut rec)?;
    }
    let start = start_of(&rec);
    let lin = learner
        .simulator()
        .linearize(trial, &start, (&v_ref, &sigma_ref), learns_force)?;
    let updater = exp.updater()?;
    let law = LawMap::new(
        &updater,
        exp.learning.as_ref(),
        force.as_ref(),
        exp.contact.is_some(),
    )?;
    let replay_error_m = replay_error(&lin, &rec, law.dim());
    // the simulated trials after it, at the controller's samples
    let mut simulated = Vec::with_capacity(options.predict);
    for _ in 0..options.predict {
        match learner.run_trial(&mut rec) {
            Ok(_) => simulated.push(errors_at_samples(&rec, lin.period, law.dim())),
            Err(_) => break,
        }
    }
    let map = TrialMap::new(&lin.plant, &law);
    let (spectral_radius, radius_method) = map.spectral_radius();
    let top = map.norm();
    let convergence = if spectral_radius.is_nan() || spectral_radius >= 1.0 {
        Convergence::Diverges
    } else if top.sigma >= 1.0 {
        Convergence::Asymptotic
    } else if top.converged {
        Convergence::Monotone
    } else {
        Convergence::Undecided
    };
    let decade = |r: f64| (r > 0.0 && r < 1.0).then(|| 0.1_f64.ln() / r.ln());
    let predicted = predict(
        &lin,
        &law,
        &updater,
        exp,
        (trial + 1, options.predict),
        &simulated,
    );
    let departs_at = predicted
        .iter()
        .find(|p| {
            let gap = (p.predicted_rms_m - p.simulated_rms_m).abs();
            gap.is_nan() || gap > 0.1 * p.simulated_rms_m
        })
        .map(|p| p.trial);
    let phi = exp.learning.phi();
    let bound = phi_bound(exp.gains.k, exp.gains.zeta1);
    let cap = 1e3 * phi.max(bound).max(1.0);
    let boundary = |at: &dyn Fn(f64) -> LawMap, gain: f64| Boundary {
        gain,
        asymptotic: largest_gain(
            &lin.plant,
            at,
            Criterion::Asymptotic,
            gain,
            cap,
            BISECTION_TOL,
        ),
        monotone: largest_gain(
            &lin.plant,
            at,
            Criterion::Monotone,
            gain,
            cap,
            BISECTION_TOL,
        ),
    };
    let phi_boundary = (options.boundary && phi > 0.0)
        .then(|| boundary(&|g| law.with_velocity_gain_scaled(g / phi), phi));
    let force_boundary = force
        .filter(|f| options.boundary && f.gain > 0.0)
        .map(|f| boundary(&|g| law.with_force_gain(g), f.gain));
    let criterion = if convergence == Convergence::Monotone {
        Criterion::Monotone
    } else {
        Criterion::Asymptotic
    };
    let robustness = (options.robustness && convergence != Convergence::Diverges).then(|| {
        let reference = Reference {
            trial,
            start,
            v: &v_ref,
            sigma: &sigma_ref,
            learns_force,
        };
        mass_scales(exp, integration, &law, &reference, criterion)
    });
    let points = lin.plant.points();
    let dt = exp.dt;
    let reference_rms = errors_at_samples_of(&lin, law.dim());
    let predicted_tenfold = predicted
        .iter()
        .position(|p| p.predicted_rms_m <= 0.1 * reference_rms)
        .map(|i| i + 1);
    Ok(Certificate {
        trial,
        about: options.about,
        law: exp.learning.name().to_string(),
        points,
        period: lin.period,
        times: (0..points).map(|j| (j * lin.period) as f64 * dt).collect(),
        spectral_radius,
        radius_method,
        norm: top.sigma,
        norm_converged: top.converged,
        norm_iterations: top.iterations,
        growth_direction: top.right,
        inputs: law.inputs(),
        convergence,
        trials_per_decade: (
            decade(spectral_radius),
            (convergence == Convergence::Monotone)
                .then(|| decade(top.sigma))
                .flatten(),
        ),
        predicted_tenfold,
        appendix_a_bound: bound,
        phi: phi_boundary,
        force_gain: force_boundary,
        robustness,
        reference_rms_m: reference_rms,
        predicted,
        departs_at,
        replay_error_m,
    })
}

/// A trial's start state, from its record.
fn start_of(rec: &TrialRecord) -> State {
    let dof = rec.dof;
    State {
        q: JointVector::from_slice(&rec.q[..dof]),
        qdot: JointVector::from_slice(&rec.qdot[..dof]),
    }
}

/// The errors the learning read, at the controller's samples: RMS of |Δx| (m), and of
/// λ - λ_d (N) with contact.
fn errors_at_samples(rec: &TrialRecord, period: usize, dim: usize) -> (f64, Option<f64>) {
    let (dx, _) = rec.learning_errors();
    let (mut ss, mut sf, mut count) = (0.0, 0.0, 0usize);
    for k in (0..rec.len()).step_by(period) {
        ss += (0..dim).map(|c| dx[k][c] * dx[k][c]).sum::<f64>();
        if let Some(ld) = rec.lambda_d {
            sf += (rec.lambda[k] - ld).powi(2);
        }
        count += 1;
    }
    let n = count.max(1) as f64;
    ((ss / n).sqrt(), rec.lambda_d.map(|_| (sf / n).sqrt()))
}

/// RMS of |Δx| over the controller's samples of the linearisation's reference (m).
fn errors_at_samples_of(lin: &Linearization, dim: usize) -> f64 {
    let ny = lin.plant.outputs();
    let p = lin.plant.points();
    let ss: f64 = (0..p)
        .map(|j| {
            (0..dim)
                .map(|c| lin.outputs[j * ny + c].powi(2))
                .sum::<f64>()
        })
        .sum();
    (ss / p as f64).sqrt()
}

/// Largest |Δx| between the linearisation's replay of the reference and the trial simulated.
fn replay_error(lin: &Linearization, rec: &TrialRecord, dim: usize) -> f64 {
    let (dx, _) = rec.learning_errors();
    let ny = lin.plant.outputs();
    let mut worst = 0.0_f64;
    for j in 0..lin.plant.points() {
        let d: f64 = (0..dim)
            .map(|c| (lin.outputs[j * ny + c] - dx[j * lin.period][c]).powi(2))
            .sum::<f64>()
            .sqrt();
        worst = worst.max(d);
    }
    worst
}

/// The trials after the reference as the linear model predicts them: the experiment's own
/// update (λ_d and all) applied to the predicted errors `y_ref + G (z - z_ref)`, numbered
/// from `first`.
fn predict(
    lin: &Linearization,
    law: &LawMap,
    updater: &crate::learning::Updater,
    exp: &Experiment,
    (first, count): (usize, usize),
    simulated: &[(f64, Option<f64>)],
) -> Vec<Predicted> {
    let (p, ny, dim) = (lin.plant.points(), lin.plant.outputs(), law.dim());
    let force = exp.force_learning();
    let lambda_d = force.map(|f| f.lambda_d);
    let mut z = lin.inputs.clone();
    let mut y = lin.outputs.clone();
    let mut dy = vec![0.0; y.len()];
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        z = law.through_updater(updater, exp.learning.as_ref(), force.as_ref(), &z, &y);
        let dz: Vec<f64> = z.iter().zip(&lin.inputs).map(|(a, b)| a - b).collect();
        lin.plant.forward(&dz, &mut dy);
        for ((yi, r), d) in y.iter_mut().zip(&lin.outputs).zip(&dy) {
            *yi = r + d;
        }
        let (mut ss, mut sf) = (0.0, 0.0);
        for j in 0..p {
            ss += (0..dim).map(|c| y[j * ny + c].powi(2)).sum::<f64>();
            if let Some(ld) = lambda_d {
                // y's λ is the force itself, not its error
                sf += (y[j * ny + 2 * dim] - ld).powi(2);
            }
        }
        let sim = simulated.get(i);
        out.push(Predicted {
            trial: first + i,
            predicted_rms_m: (ss / p as f64).sqrt(),
            simulated_rms_m: sim.map_or(f64::NAN, |s| s.0),
            force_rms_n: lambda_d.map(|_| {
                (
                    (sf / p as f64).sqrt(),
                    sim.and_then(|s| s.1).unwrap_or(f64::NAN),
                )
            }),
        });
    }
    out
}

/// The reference a robustness search relinearises with: the same learned input from the same
/// start, on a plant of other masses.
struct Reference<'a> {
    trial: usize,
    start: State,
    v: &'a [nalgebra::Vector3<f64>],
    sigma: &'a [f64],
    learns_force: bool,
}

/// The mass scales below and above 1 where ‖E‖₂ reaches 1, by bisection in log scale.
fn mass_scales(
    exp: &Experiment,
    integration: Integration,
    law: &LawMap,
    reference: &Reference,
    criterion: Criterion,
) -> Robustness {
    let holds = |s: f64| -> bool {
        let mut e = exp.clone();
        e.realities.mismatch.mass_scale *= s;
        // the scaled plant integrated as stably as the nominal one: a lighter arm is stiffer,
        // and the nominal step's RK4 edge is not the learning's
        e.substeps = Substeps::Auto;
        let scaled = e.check().map(|i| Integration {
            substeps: 2 * i.substeps.max(integration.substeps),
            ..i
        });
        let Ok(mut learner) = scaled.and_then(|i| e.learner_with(i)) else {
            return false;
        };
        let lin = learner.simulator().linearize(
            reference.trial,
            &reference.start,
            (reference.v, reference.sigma),
            reference.learns_force,
        );
        match lin {
            Ok(lin) => criterion_holds(&lin.plant, law, criterion),
            Err(_) => false,
        }
    };
    let search = |far: f64| -> Option<f64> {
        if holds(far) {
            return None;
        }
        let (mut inside, mut outside) = (1.0_f64, far);
        while (outside / inside).ln().abs() > BISECTION_TOL {
            let mid = (inside * outside).sqrt();
            if holds(mid) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        Some(inside)
    };
    Robustness {
        criterion,
        low: search(MASS_SCALE_RANGE.0),
        high: search(MASS_SCALE_RANGE.1),
    }
}
