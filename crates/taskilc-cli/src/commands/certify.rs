//! `taskilc certify`: the convergence certificate of an experiment's learning.

use super::common::{Failure, NUMERICAL, load, out_dir};
use crate::args::ExperimentArgs;
use crate::print::say;
use std::path::Path;
use std::time::Instant;
use taskilc::analysis::certificate::{About, CertifyError, CertifyOptions};
use taskilc::sim::LinearizeError;
use taskilc_experiment::Loaded;
use taskilc_output::{self as output, StagedDir};
use taskilc_report::certificate as report;

/// `--about`'s words: `last`, `desired`, `trial N` or `N`.
pub fn parse_about(words: &[String]) -> Result<About, String> {
    let bad = || {
        format!(
            "--about {}: give last, desired or trial N (N from 1)",
            words.join(" ")
        )
    };
    let number = |s: &str| match s.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(About::Trial(n)),
        _ => Err(bad()),
    };
    match words {
        [w] if w == "last" => Ok(About::Last),
        [w] if w == "desired" => Ok(About::Desired),
        [w, n] if w == "trial" => number(n),
        [n] => number(n),
        _ => Err(bad()),
    }
}

/// A certificate's error as the CLI reports it: a blow-up is numerical (exit 3); what the
/// certificate cannot cover is the input's (exit 2).
pub(super) fn certify_failure(loaded: &Loaded, e: CertifyError) -> Failure {
    let code = match e {
        CertifyError::Trial(_) | CertifyError::Linearize(LinearizeError::Dynamics { .. }) => {
            NUMERICAL
        }
        _ => super::common::BAD_INPUT,
    };
    Failure {
        code,
        message: format!("{}: {e}", loaded.source),
    }
}

/// `taskilc certify [EXPERIMENT] [--about ...] [--predict N] [--no-boundary]
/// [--no-robustness] [--trials N] [--out DIR]`.
pub fn certify(
    args: &ExperimentArgs,
    trials: Option<usize>,
    about: About,
    (predict, boundary, robustness): (usize, bool, bool),
    out: Option<&Path>,
) -> Result<(), Failure> {
    let loaded = load(args, trials)?;
    let exp = &loaded.experiment;
    let staged = StagedDir::new(
        &out_dir(out, &format!("{}-certificate", exp.name)),
        "certificate.json",
    )?;
    let metadata = loaded.metadata();
    let options = CertifyOptions {
        about,
        predict,
        boundary,
        robustness,
    };
    let started = Instant::now();
    let c = exp
        .certify(&options)
        .map_err(|e| certify_failure(&loaded, e))?;
    let seconds = started.elapsed().as_secs_f64();
    output::write_json(
        &staged.path().join("certificate.json"),
        &report::certificate_json(exp, &metadata, &c),
    )?;
    report::write_certificate_figures(staged.path(), exp, &metadata, &c)?;
    let dir = staged.commit()?;
    say!("{}: {}", exp.name, c.verdict());
    let reference = match c.about {
        About::Desired => "the trial run with the ideal input v_d".to_string(),
        _ => format!("trial {}", c.trial),
    };
    say!(
        "linearised about {reference}: {} controller samples, {} Lanczos steps; replayed to {:.1e} m",
        c.points,
        c.norm_iterations,
        c.replay_error_m
    );
    if let Some(r) = c.robustness {
        let g =
            |x: Option<f64>, side: &str| x.map_or(format!("beyond {side}"), |x| format!("{x:.3}"));
        say!(
            "the plant's masses may be scaled by {} to {} and keep it",
            g(r.low, "1/8"),
            g(r.high, "8")
        );
    }
    if !c.predicted.is_empty() {
        say!("trial   predicted rms (m)   simulated rms (m)");
        for p in &c.predicted {
            say!(
                "{:5}   {:17.4e}   {:17.4e}",
                p.trial,
                p.predicted_rms_m,
                p.simulated_rms_m
            );
        }
        match c.departs_at {
            Some(n) => {
                say!("the simulation leaves the linear prediction (by more than 10 %) at trial {n}")
            }
            None => say!("the simulation follows the linear prediction within 10 % throughout"),
        }
    }
    say!("wrote {} ({seconds:.2} s)", dir.display());
    Ok(())
}
