//! `taskilc certify`: the convergence certificate as `certificate.json` and its figures, the
//! predicted errors against the simulated ones and the input deviation the trial-to-trial map
//! stretches most.

use crate::canvas::convergence::ConvergenceFigure;
use crate::canvas::figure::write_figure;
use crate::canvas::frame::Heading;
use crate::canvas::signals::SignalFigure;
use serde_json::{Value, json};
use std::path::Path;
use taskilc::Experiment;
use taskilc::analysis::certificate::{About, Boundary, Certificate, Convergence};
use taskilc::learning::lifted::map::{Criterion, RadiusMethod};
use taskilc_output::Metadata;

/// The names the files and the command line give a certificate's reference motion.
pub fn about_name(about: About) -> String {
    match about {
        About::Last => "last".into(),
        About::Trial(n) => format!("trial {n}"),
        About::Desired => "desired".into(),
    }
}

fn convergence_name(c: Convergence) -> &'static str {
    match c {
        Convergence::Monotone => "monotone",
        Convergence::Asymptotic => "asymptotic",
        Convergence::Undecided => "undecided",
        Convergence::Diverges => "diverges",
    }
}

fn boundary_json(b: &Option<Boundary>) -> Value {
    match b {
        None => Value::Null,
        Some(b) => json!({
            "gain": b.gain,
            "largest_asymptotic": b.asymptotic,
            "largest_monotone": b.monotone,
        }),
    }
}

/// A finite number, or null (JSON has no NaN).
fn num(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// `certificate.json`: every number of the certificate, the predicted and simulated trials and
/// the growth direction per controller sample.
pub fn certificate_json(exp: &Experiment, metadata: &Metadata, c: &Certificate) -> Value {
    let names = exp.robot.task().names();
    let dim = names.len();
    let (radius_method, radius_at) = match c.radius_method {
        RadiusMethod::DiagonalBlocks { sample } => ("diagonal blocks", Some(c.times[sample])),
        RadiusMethod::Arnoldi { .. } => ("arnoldi estimate", None),
    };
    let mut direction = serde_json::Map::new();
    direction.insert("t_s".into(), json!(c.times));
    for (i, name) in names.iter().enumerate() {
        let col: Vec<f64> = (0..c.points)
            .map(|j| c.growth_direction[j * c.inputs + i])
            .collect();
        direction.insert(format!("v_{name}"), json!(col));
    }
    if c.inputs > dim {
        let col: Vec<f64> = (0..c.points)
            .map(|j| c.growth_direction[j * c.inputs + dim])
            .collect();
        direction.insert("force_correction".into(), json!(col));
    }
    json!({
        "experiment": exp.name,
        "source": metadata.source,
        "about": about_name(c.about),
        "trial": c.trial,
        "law": c.law,
        "controller_samples": c.points,
        "controller_period_steps": c.period,
        "verdict": c.verdict(),
        "convergence": convergence_name(c.convergence),
        "spectral_radius": c.spectral_radius,
        "spectral_radius_method": radius_method,
        "spectral_radius_at_s": radius_at,
        "norm": c.norm,
        "norm_converged": c.norm_converged,
        "norm_lanczos_steps": c.norm_iterations,
        "trials_per_decade": {
            "asymptotic": c.trials_per_decade.0,
            "monotone_at_most": c.trials_per_decade.1,
            "predicted": c.predicted_tenfold,
        },
        "appendix_a_bound": c.appendix_a_bound,
        "phi": boundary_json(&c.phi),
        "force_gain": boundary_json(&c.force_gain),
        "robustness": c.robustness.map(|r| json!({
            "criterion": match r.criterion { Criterion::Monotone => "monotone", Criterion::Asymptotic => "asymptotic" },
            "mass_scale_low": r.low,
            "mass_scale_high": r.high,
        })),
        "predicted": c.predicted.iter().map(|p| json!({
            "trial": p.trial,
            "predicted_rms_m": num(p.predicted_rms_m),
            "simulated_rms_m": num(p.simulated_rms_m),
            "predicted_force_rms_n": p.force_rms_n.map(|f| num(f.0)),
            "simulated_force_rms_n": p.force_rms_n.map(|f| num(f.1)),
        })).collect::<Vec<_>>(),
        "reference_rms_m": c.reference_rms_m,
        "departs_at_trial": c.departs_at,
        "replay_error_m": c.replay_error_m,
        "growth_direction": direction,
    })
}

/// The figures: `certificate-prediction` (the predicted RMS error of the trials after the
/// reference against the simulated one; the force error's too with force learning) and
/// `certificate-growth` (the growth direction's v, and σ, against time).
pub fn write_certificate_figures(
    dir: &Path,
    exp: &Experiment,
    metadata: &Metadata,
    c: &Certificate,
) -> Result<(), String> {
    let subtitle = format!(
        "{}, linearised about {}",
        metadata.title(&exp.name),
        match c.about {
            About::Desired => "the desired motion".to_string(),
            _ => format!("trial {}", c.trial),
        }
    );
    if !c.predicted.is_empty() {
        // from the reference trial, where both are the same
        let first = c.trial;
        let with_reference = |values: Vec<f64>| -> Vec<f64> {
            std::iter::once(c.reference_rms_m).chain(values).collect()
        };
        write_figure(
            &ConvergenceFigure {
                heading: Heading::new(
                    "Predicted by the linear map, and simulated",
                    subtitle.clone(),
                ),
                series: vec![
                    (
                        "predicted".into(),
                        with_reference(c.predicted.iter().map(|p| p.predicted_rms_m).collect()),
                    ),
                    (
                        "simulated".into(),
                        with_reference(c.predicted.iter().map(|p| p.simulated_rms_m).collect()),
                    ),
                ],
                quantity: "RMS endpoint error (m)",
                log: true,
                first_trial: first,
            },
            dir,
            "certificate-prediction",
        )?;
        if c.predicted[0].force_rms_n.is_some() {
            let f = |i: usize| -> Vec<f64> {
                c.predicted
                    .iter()
                    .map(|p| {
                        p.force_rms_n
                            .map_or(f64::NAN, |f| if i == 0 { f.0 } else { f.1 })
                    })
                    .collect()
            };
            write_figure(
                &ConvergenceFigure {
                    heading: Heading::new(
                        "Pen force error, predicted and simulated",
                        subtitle.clone(),
                    ),
                    series: vec![("predicted".into(), f(0)), ("simulated".into(), f(1))],
                    quantity: "RMS force error (N)",
                    log: true,
                    first_trial: first + 1,
                },
                dir,
                "certificate-force",
            )?;
        }
    }
    let names = exp.robot.task().names();
    let dim = names.len();
    let mut series: Vec<(String, Vec<(f64, f64)>)> = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let pts = (0..c.points).map(|j| (c.times[j], c.growth_direction[j * c.inputs + i]));
            (format!("v_{n}"), pts.collect())
        })
        .collect();
    if c.inputs > dim {
        let pts = (0..c.points).map(|j| (c.times[j], c.growth_direction[j * c.inputs + dim]));
        series.push(("force correction".into(), pts.collect()));
    }
    write_figure(
        &SignalFigure {
            heading: Heading::new(
                format!(
                    "The input deviation the map stretches most (|E| = {:.4})",
                    c.norm
                ),
                subtitle,
            ),
            series,
            quantity: "top right singular vector (unit)".into(),
            marker: Some((exp.motion.duration(), "end of the motion".into())),
        },
        dir,
        "certificate-growth",
    )
}
