//! The JSON files of a run: `summary.json` (parameters, the convergence condition, warnings,
//! per-trial metrics, compute time).

use crate::Run;
use serde_json::json;
use std::io::Write;
use std::path::Path;
use taskilc::experiment::StateReport;
use taskilc::sim::step_size::Integration;
use taskilc::{Experiment, TrialMetrics, Verdict};

/// Writes a JSON value, pretty-printed, with a trailing newline.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let mut f = std::fs::File::create(path).map_err(|e| fail(&e))?;
    serde_json::to_writer_pretty(&mut f, value).map_err(|e| fail(&e))?;
    f.write_all(b"\n").map_err(|e| fail(&e))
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
        "max_torque_nm": m.max_torque_nm,
    });
    if let Some(obj) = v.as_object_mut() {
        if let Some(s) = m.saturation_s {
            obj.insert("saturation_s".into(), json!(s));
        }
        if let Some(me) = m.measured {
            obj.insert("measured_rms_error_m".into(), json!(me.rms_error_m));
            obj.insert("measured_final_error_m".into(), json!(me.final_error_m));
        }
    }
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
        if let Some(p) = m.pen {
            obj.insert(
                "pen".into(),
                json!({
                    "rms_stroke_error_m": p.rms_stroke_error_m,
                    "rms_travel_error_m": p.rms_travel_error_m,
                    "touch_downs": p.touch_downs,
                    "impact_loss_j": p.impact_loss_j,
                    "max_delay_s": p.max_delay_s,
                    "unplanned_lift_offs": p.unplanned_lift_offs,
                    "first_unplanned_lift_off_t_s": p.first_unplanned_lift_off_t_s,
                    "first_unplanned_lift_off_stroke": p.first_unplanned_lift_off_stroke,
                    "missed_strokes": p.missed_strokes,
                }),
            );
        }
    }
    if let (Some(l), Some(obj)) = (m.limits, v.as_object_mut()) {
        let first = l.first_position_violation.map(|(joint, t, by)| {
            json!({"joint": joint, "t_s": t, "by_rad": by, "by_deg": by.to_degrees()})
        });
        obj.insert(
            "limits".into(),
            json!({
                "first_position_violation": first,
                "max_position_excess_rad": l.max_position_excess_rad,
                "torque_limit_s": l.torque_limit_s.to_vec(),
            }),
        );
    }
    v
}

/// The summary of a run: `summary.json`.
pub fn summary_json(run: &Run) -> serde_json::Value {
    let (exp, about, out) = (run.experiment, run.metadata, run.outcome);
    let (substeps, stable_step_s) = (run.integration.substeps, run.integration.stable.limit_s);
    let parameters: serde_json::Map<String, serde_json::Value> = about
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
        about
            .parameters
            .iter()
            .filter(|p| p.origin == o)
            .map(|p| p.path.as_str())
            .collect()
    };
    let mut summary = json!({
        "experiment": exp.name,
        "description": about.description,
        "source": about.source,
        "robot": {
            "name": exp.robot.name,
            "dof": exp.robot.dof(),
            "chain": chain_json(&exp.robot),
            // the joints' own terms (a robot file's armature and damping; zeros otherwise)
            "armature_kgm2": exp.robot.armature(),
            "joint_damping_nms": exp.robot.joint_damping(),
        },
        "parameters": parameters,
        "derived": origin("derived"),
        "reconstructed": origin("reconstructed"),
        "computed": {
            "damping_nms": exp.damping_values().to_vec(),
            "learning_law": exp.learning.name(),
            "law": law_json(exp),
            "motion_duration_s": exp.motion.duration(),
            "samples_per_trial": exp.samples(),
            "q0_deg": exp.q0.iter().map(|q| q.to_degrees()).collect::<Vec<_>>(),
            "substeps": substeps,
            "stable_step_s": stable_step_s,
            "task": exp.robot.task().names(),
            "limits": exp.limits.as_ref().map(|l| if l.enforce { "enforce" } else { "report" }),
        },
        "condition": {
            "phi": exp.learning.phi(),
            "phi_bound": exp.phi_bound(),
            "holds": exp.condition_holds(),
            "sampled": sampled_json(exp, &run.integration),
        },
        "world": world_json(exp, &run.integration),
        "warnings": about.warnings.iter().chain(&out.warnings).collect::<Vec<_>>(),
        "trials": out.metrics.iter().map(metrics_json).collect::<Vec<_>>(),
        "timing": { "simulate_s": out.simulate_s },
    });
    if let (Some(v), Some(obj)) = (run.verdict(), summary.as_object_mut()) {
        obj.insert("verdict".into(), verdict_json(&v));
    }
    if let (Some(e), Some(obj)) = (&out.stopped, summary.as_object_mut()) {
        let stop = e.stop();
        obj.insert(
            "stopped".into(),
            json!({
                "trial": stop.trial,
                "t_s": stop.time_s,
                "reason": stop.reason,
                "completed_trials": out.metrics.len(),
            }),
        );
    }
    if let (true, Some(obj)) = (
        out.written.trials.len() != out.metrics.len(),
        summary.as_object_mut(),
    ) {
        obj.insert(
            "records".into(),
            json!({ "written": out.written.trials, "note": out.written.note }),
        );
    }
    if let (false, Some(obj)) = (about.overrides.is_empty(), summary.as_object_mut()) {
        obj.insert("overrides".into(), json!(about.overrides));
    }
    summary
}

/// A run's verdict as `summary.json` has it: `converged` (every learned quantity settled and
/// the run finished), the path's course (`best_trial`, `best_rms_error_m`, `growth` = last
/// over least, `growing_trials`) and the `text`; `floor` when the path's error converged to its
/// floor rather than falling to the last trial, `force` when learning did not settle the force
/// error (eq. 27). A run that a trial stopped says so in its `text` (and the summary's
/// `stopped`).
fn verdict_json(v: &Verdict) -> serde_json::Value {
    let p = &v.path;
    let mut out = json!({
        "converged": v.converged,
        "best_trial": p.best_trial,
        "best_rms_error_m": p.least,
        "growth": p.growth,
        "growing_trials": p.growing_trials,
        "text": v.describe(),
    });
    if let Some(obj) = out.as_object_mut() {
        if let Some(f) = p.floor {
            obj.insert(
                "floor".into(),
                json!({ "rms_error_m": f.value, "trial": f.trial, "fall": f.fall }),
            );
        }
        if let Some(f) = v.unsettled_force() {
            obj.insert(
                "force".into(),
                json!({
                    "converged": false,
                    "first_rms_force_error_n": f.first,
                    "best_trial": f.best_trial,
                    "best_rms_force_error_n": f.least,
                    "last_rms_force_error_n": f.last,
                    "growth": f.growth,
                    "growing_trials": f.growing_trials,
                    "growth_per_trial": f.growth_per_trial,
                }),
            );
        }
    }
    out
}

/// The sampled learning update's limit on Φ (`taskilc::sim::step_size::learning_limit`).
/// The robot's kinematic chain as its kinematics use it (`p_i = p_{i-1} + R_{i-1} o_i`,
/// `R_i = R_{i-1} R0_i Rot(a_i, q_i)`, the tool at `p_n + R_n t`): what a player needs to draw
/// the arm from the joint angles of a run's CSVs.
pub fn chain_json(robot: &taskilc::Robot) -> serde_json::Value {
    let joints: Vec<serde_json::Value> = (robot.joints().iter())
        .map(|j| {
            let r = &j.rotation;
            json!({
                "origin_m": [j.origin.x, j.origin.y, j.origin.z],
                "rotation": [
                    [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                    [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                    [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
                ],
                "axis": [j.axis.x, j.axis.y, j.axis.z],
            })
        })
        .collect();
    let t = robot.tool();
    json!({ "joints": joints, "tool_m": [t.x, t.y, t.z] })
}

fn sampled_json(exp: &Experiment, i: &Integration) -> serde_json::Value {
    let l = i.learning;
    json!({
        "step_s": l.step_s,
        "controller": if l.digital { "digital" } else { "continuous" },
        "mobility_per_kg": l.mobility_per_kg,
        "phi_max": l.phi_max,
        "holds": exp.learning.phi() > 0.0 && exp.learning.phi() < l.phi_max,
    })
}

/// The imperfect world: ideal or not, the digital controller and its loop's stability.
fn world_json(exp: &Experiment, i: &Integration) -> serde_json::Value {
    let r = &exp.realities;
    json!({
        "ideal": r.is_ideal() && r.torque_limit.is_none(),
        "controller": if r.is_digital() { "digital" } else { "continuous" },
        "controller_period_s": r.controller_period(exp.dt).map(|p| p as f64 * exp.dt),
        "digital_loop": i.digital.map(|d| json!({
            "spectral_radius": d.spectral_radius,
            "stable": d.spectral_radius < 1.0,
            "stable_period_s": d.stable_period_s,
        })),
        "seed": r.seed,
    })
}

/// What `taskilc inspect` prints: the robot, the gains and the dynamics at the state (q, q-dot).
pub fn inspect_json(
    exp: &Experiment,
    integration: &Integration,
    q: &[f64],
    qdot: &[f64],
    s: &StateReport,
) -> serde_json::Value {
    let m = exp.robot.task().dim();
    let mut report = json!({
        "task": exp.robot.task().names(),
        "experiment": exp.name,
        "robot": exp.robot.name,
        "dof": exp.robot.dof(),
        "q0_rad": exp.q0.to_vec(),
        "q_rad": q,
        "qdot_radps": qdot,
        "x0_m": &s.x.as_slice()[..m],
        "xdot_mps": &s.xdot.as_slice()[..m],
        "mass_matrix": s.mass_matrix,
        "bias_torque": s.bias_torque,
        "jacobian": s.jacobian,
        "damping": exp.damping_values().to_vec(),
        "armature_kgm2": exp.robot.armature(),
        "joint_damping_nms": exp.robot.joint_damping(),
        "k": exp.gains.k,
        "zeta0": exp.gains.zeta0,
        "zeta1": exp.gains.zeta1,
        "phi": exp.learning.phi(),
        "phi_bound": exp.phi_bound(),
        "condition_holds": exp.condition_holds(),
        "learning_law": exp.learning.name(),
        "law": law_json(exp),
        "sampled": sampled_json(exp, integration),
        "world": world_json(exp, integration),
    });
    if let (Some(c), Some((phi, gradient)), Some(obj)) =
        (exp.contact, &s.contact, report.as_object_mut())
    {
        obj.insert(
            "contact".into(),
            json!({
                "phi_m": phi,
                "constraint_gradient": gradient,
                "lambda_d_n": c.lambda_d,
                "force_gain": c.force_gain,
            }),
        );
    }
    report
}

/// The learning law: its name, its parameters (the weights one per task coordinate, `q[1]`,
/// ...), whether Appendix A's condition speaks of it, and for a model-based law the model it
/// learns with.
pub fn law_json(exp: &Experiment) -> serde_json::Value {
    let dim = exp.robot.task().dim();
    let mut parameters = serde_json::Map::new();
    for (name, value) in exp.learning.gains() {
        let index = name
            .split_once('[')
            .and_then(|(_, i)| i.trim_end_matches(']').parse::<usize>().ok());
        if index.is_none_or(|i| i <= dim) {
            parameters.insert(name.into(), json!(value));
        }
    }
    if exp.learning.name() == "gradient" && !parameters.contains_key("beta") {
        parameters.insert("beta".into(), json!("auto"));
    }
    json!({
        "name": exp.learning.name(),
        "parameters": parameters,
        "appendix_a_applies": exp.learning.appendix_a(),
        "model": exp.learning.model_based().map(|_| json!({
            "linearised": "the nominal model (the controller's rate, sensors and actuator limits; no mass error, friction, reset error or disturbance) about its own trial with the same v and sigma from q(0), after every trial",
            "method": "forward differences of the controller step at every 20th controller sample (at most 20 ms apart), cubic between (LinearizeOptions::for_learning)",
        })),
    })
}
