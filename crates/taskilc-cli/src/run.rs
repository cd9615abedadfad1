//! Running one experiment and writing its files: the part `taskilc run` and `taskilc paper`
//! share.

use crate::config::Loaded;
use crate::{output, plot};
use serde_json::json;
use std::path::Path;
use std::time::Instant;
use taskilc::{TrialMetrics, TrialRecord};

/// The recorded trials of one experiment and their figures of merit.
pub struct Outcome {
    /// Every trial's signals.
    pub records: Vec<TrialRecord>,
    /// Per-trial metrics.
    pub metrics: Vec<TrialMetrics>,
    /// Compute time of simulation and learning (s).
    pub simulate_s: f64,
    /// What the run noticed (a pen lifting off).
    pub warnings: Vec<String>,
}

/// Runs every trial with a progress bar on stderr (unless `quiet`).
pub fn simulate(loaded: &Loaded, quiet: bool) -> Result<Outcome, String> {
    let exp = &loaded.experiment;
    let progress = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(exp.trials as u64)
    };
    progress.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] trial {pos}/{len} {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    progress.set_prefix(exp.name.clone());
    let started = Instant::now();
    let records = exp
        .run(|_, m| {
            progress.set_message(format!("rms {:.3e} m", m.rms_error_m));
            progress.inc(1);
        })
        .map_err(|e| {
            let hint = match e {
                taskilc::RunError::Simulation(_) => {
                    " (the closed loop is unstable: try a smaller simulation.dt_s or gentler gains)"
                }
                _ => "",
            };
            format!("{}: {e}{hint}", loaded.source)
        })?;
    let simulate_s = started.elapsed().as_secs_f64();
    progress.finish_and_clear();
    let t_end = exp.motion.duration();
    let metrics: Vec<TrialMetrics> = records.iter().map(|r| r.metrics(t_end)).collect();
    let lift_offs = lift_off_warnings(&metrics);
    for w in &lift_offs {
        eprintln!("warning: {}: {w}", loaded.source);
    }
    Ok(Outcome {
        records,
        metrics,
        simulate_s,
        warnings: lift_offs,
    })
}

/// A contact force that turns negative means a real pen would lift off the paper.
fn lift_off_warnings(metrics: &[TrialMetrics]) -> Vec<String> {
    metrics
        .iter()
        .filter_map(|m| {
            let c = m.contact?;
            let t = c.first_lift_off_t_s?;
            Some(format!(
                "trial {}: the contact force turns negative at t = {t:.3} s (lowest {:.4} N at t = {:.3} s): a real pen would lift off the paper",
                m.trial, c.min_lambda_n, c.min_lambda_t_s
            ))
        })
        .collect()
}

/// Prints the per-trial table.
pub fn print_table(loaded: &Loaded, out: &Outcome) {
    println!(
        "{}: {} trials, {:.3} s of compute",
        loaded.experiment.name,
        out.metrics.len(),
        out.simulate_s
    );
    let contact = out.metrics.first().is_some_and(|m| m.contact.is_some());
    if contact {
        println!(
            "trial   rms error (m)   max error (m)   rms force error (N)   min lambda (N)   max |phi| (m)   min joint height (m)"
        );
    } else {
        println!(
            "trial   rms error (m)   max error (m)   final error (m)   joint speed after T (rad/s)"
        );
    }
    for m in &out.metrics {
        match m.contact {
            Some(c) => println!(
                "{:5}   {:13.6e}   {:13.6e}   {:19.6e}   {:14.4}   {:13.3e}   {:20.4}",
                m.trial,
                m.rms_error_m,
                m.max_error_m,
                c.rms_force_error_n,
                c.min_lambda_n,
                c.max_constraint_violation_m,
                c.min_joint_height_m
            ),
            None => println!(
                "{:5}   {:13.6e}   {:13.6e}   {:15.6e}   {:27.3e}",
                m.trial,
                m.rms_error_m,
                m.max_error_m,
                m.final_error_m,
                m.max_joint_speed_after_t_radps
            ),
        }
    }
}

/// One trial's metrics as JSON, with the contract's names.
pub fn metrics_json(m: &TrialMetrics) -> serde_json::Value {
    let mut v = json!({
        "trial": m.trial,
        "rms_error_m": m.rms_error_m,
        "max_error_m": m.max_error_m,
        "final_error_m": m.final_error_m,
        "rms_velocity_error_mps": m.rms_velocity_error_mps,
        "max_joint_speed_after_T_radps": m.max_joint_speed_after_t_radps,
    });
    if let (Some(c), Some(obj)) = (m.contact, v.as_object_mut()) {
        obj.insert("rms_force_error_n".into(), json!(c.rms_force_error_n));
        obj.insert(
            "max_constraint_violation_m".into(),
            json!(c.max_constraint_violation_m),
        );
        obj.insert("min_joint_height_m".into(), json!(c.min_joint_height_m));
        obj.insert("min_lambda_n".into(), json!(c.min_lambda_n));
        obj.insert("min_lambda_t_s".into(), json!(c.min_lambda_t_s));
        obj.insert("lift_off_t_s".into(), json!(c.first_lift_off_t_s));
    }
    v
}

/// The summary of a run.
pub fn summary_json(loaded: &Loaded, out: &Outcome) -> serde_json::Value {
    let exp = &loaded.experiment;
    let parameters: serde_json::Map<String, serde_json::Value> = loaded
        .parameters
        .iter()
        .map(|p| {
            let value: serde_json::Value =
                toml::from_str::<toml::Table>(&format!("v = {}", p.value))
                    .ok()
                    .and_then(|t| t.get("v").cloned())
                    .and_then(|v| serde_json::to_value(v).ok())
                    .unwrap_or_else(|| json!(p.value));
            (p.path.clone(), value)
        })
        .collect();
    let origin = |o: &str| -> Vec<&str> {
        loaded
            .parameters
            .iter()
            .filter(|p| p.origin == o)
            .map(|p| p.path.as_str())
            .collect()
    };
    json!({
        "experiment": exp.name,
        "description": loaded.description,
        "source": loaded.source,
        "robot": { "name": exp.robot.name, "dof": exp.robot.dof() },
        "parameters": parameters,
        "derived": origin("derived"),
        "reconstructed": origin("reconstructed"),
        "computed": {
            "damping_nms": exp.damping_values().to_vec(),
            "learning_law": exp.learning.name(),
            "motion_duration_s": exp.motion.duration(),
            "samples_per_trial": exp.samples(),
        },
        "condition": {
            "phi": exp.learning.phi(),
            "phi_bound": exp.gains.phi_bound(),
            "holds": exp.condition_holds(),
        },
        "warnings": loaded.warnings.iter().chain(&out.warnings).collect::<Vec<_>>(),
        "trials": out.metrics.iter().map(metrics_json).collect::<Vec<_>>(),
        "timing": { "simulate_s": out.simulate_s },
    })
}

/// Writes `summary.json` and `trial-NN.csv` into `dir`.
pub fn write_data(dir: &Path, loaded: &Loaded, out: &Outcome) -> Result<(), String> {
    for rec in &out.records {
        output::write_trial_csv(&dir.join(format!("trial-{:02}.csv", rec.trial)), rec)?;
    }
    output::write_json(&dir.join("summary.json"), &summary_json(loaded, out))
}

/// What a figure of the report shows.
#[derive(Clone, Copy)]
pub enum Kind {
    /// Endpoint paths with the arm at its initial and final posture (Figs. 3, 8-11).
    Paths,
    /// Endpoint paths, one panel per trial (Fig. 4).
    PathPanels,
    /// x and y against time (Fig. 5).
    Position,
    /// x-dot and y-dot against time (Fig. 6).
    Velocity,
    /// Joint angles against time (Fig. 7).
    Joints,
    /// The arm seen from the side, in its plane (Fig. 11).
    Side,
    /// x, y and the contact force against time, every trial (Fig. 12).
    Contact,
}

/// Draws one figure of an experiment's run as `<stem>.png` and `<stem>.svg` in `dir`.
pub fn draw(
    kind: Kind,
    loaded: &Loaded,
    out: &Outcome,
    dir: &Path,
    stem: &str,
) -> Result<(), String> {
    let exp = &loaded.experiment;
    let recs = &out.records;
    let shown = plot::paper_trials(recs.len());
    let name = &exp.name;
    let t_end = exp.motion.duration();
    let time = |what: &str, channels| plot::TimeFigure {
        title: format!("{name}: {what} against time (T = {t_end} s dashed)"),
        records: recs,
        shown: shown.clone(),
        channels,
        motion_end: t_end,
        reference: "desired",
    };
    match kind {
        Kind::Paths => plot::write_figure(
            &plot::PathFigure {
                title: format!("{name}: endpoint paths and postures"),
                robot: &exp.robot,
                records: recs,
                shown: shown.clone(),
                arm: true,
            },
            dir,
            stem,
        ),
        Kind::PathPanels => plot::write_figure(
            &plot::PathPanels {
                title: format!("{name}: endpoint paths"),
                records: recs,
                shown: shown.clone(),
            },
            dir,
            stem,
        ),
        Kind::Position => plot::write_figure(
            &time("endpoint position", plot::position_channels()),
            dir,
            stem,
        ),
        Kind::Velocity => plot::write_figure(
            &time("endpoint velocity", plot::velocity_channels()),
            dir,
            stem,
        ),
        Kind::Joints => plot::write_figure(
            &time("joint angles", plot::joint_channels(exp.robot.dof())),
            dir,
            stem,
        ),
        Kind::Side => plot::write_figure(
            &plot::SideFigure {
                title: format!("{name}: the arm seen from the side, in its plane"),
                robot: &exp.robot,
                records: recs,
            },
            dir,
            stem,
        ),
        Kind::Contact => plot::write_figure(
            &plot::TimeFigure {
                shown: (1..=recs.len()).collect(),
                ..time(
                    "x, y and contact force, every trial,",
                    plot::contact_channels(),
                )
            },
            dir,
            stem,
        ),
    }
}

/// Writes the standard figures of one experiment into `dir`: paths with the arm, x-y panels,
/// position, velocity and joint angles against time, (with contact) the side view and the
/// contact force, and the convergence plot.
pub fn write_figures(dir: &Path, loaded: &Loaded, out: &Outcome) -> Result<(), String> {
    let mut kinds = vec![
        (Kind::Paths, "paths"),
        (Kind::PathPanels, "path-panels"),
        (Kind::Position, "position"),
        (Kind::Velocity, "velocity"),
        (Kind::Joints, "joints"),
    ];
    if loaded.experiment.contact.is_some() {
        kinds.extend([(Kind::Side, "side"), (Kind::Contact, "force")]);
    }
    for (kind, stem) in kinds {
        draw(kind, loaded, out, dir, stem)?;
    }
    let name = &loaded.experiment.name;
    plot::write_figure(
        &plot::ConvergenceFigure {
            title: format!("{name}: RMS endpoint error per trial"),
            series: vec![(
                name.clone(),
                out.metrics.iter().map(|m| m.rms_error_m).collect(),
            )],
        },
        dir,
        "convergence",
    )
}
