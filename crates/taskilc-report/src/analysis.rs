//! `taskilc analyze`: the ideal input v_d, the learned v_n against it (Fig. 13), the eigenvalues
//! of (J^+)^T C J^+ (Fig. 14), E_dn and the dissipation of eqs. 17-18, the convergence condition.

use crate::canvas::chart::paper_trials;
use crate::canvas::figure::write_figure;
use crate::canvas::frame::Heading;
use crate::canvas::time::{Channel, TimeFigure};
use serde_json::json;
use std::path::Path;
use taskilc::Experiment;
use taskilc::analysis::ideal::{self, IdealMotion, TrialAnalysis};
use taskilc_output::{Metadata, Outcome, Run};

/// Everything the analysis computed.
pub struct Analysis {
    /// The ideal motion and input.
    pub ideal: IdealMotion,
    /// Per trial.
    pub trials: Vec<TrialAnalysis>,
    /// Near-singular postures and the like.
    pub warnings: Vec<String>,
}

/// The ideal motion of an experiment, or a one-line reason why there is none, after the
/// experiment's source.
pub fn ideal_of(exp: &Experiment, metadata: &Metadata) -> Result<IdealMotion, String> {
    ideal::ideal_motion(exp).map_err(|e| format!("{}: {e}", metadata.source))
}

/// Analyses recorded trials against the ideal motion; what it notices is in the warnings.
pub fn analyze(exp: &Experiment, ideal: IdealMotion, outcome: &Outcome) -> Analysis {
    let mut warnings = Vec::new();
    if ideal.near_singular() {
        warnings.push(format!(
            "the ideal motion passes near a singular posture at t = {:.3} s (condition number of J J^T {:.3e}); J^+ and v_d are ill-conditioned there",
            ideal.worst_condition.1, ideal.worst_condition.0
        ));
    }
    if ideal.basis_margin < 0.5 {
        warnings.push(format!(
            "the null space turned fast within one step (basis margin {:.3}); a smaller simulation.dt_s would follow it more closely",
            ideal.basis_margin
        ));
    }
    let trials: Vec<TrialAnalysis> = outcome
        .records
        .iter()
        .map(|r| ideal::analyze_trial(exp, &ideal, r))
        .collect();
    for a in &trials {
        if a.worst_condition.0 > ideal::NEAR_SINGULAR {
            warnings.push(format!(
                "trial {}: near-singular posture at t = {:.3} s (condition number of J J^T {:.3e})",
                a.trial, a.worst_condition.1, a.worst_condition.0
            ));
        }
        if a.min_eigenvalue.0 <= 0.0 || a.min_eigenvalue.0.is_nan() {
            warnings.push(format!(
                "trial {}: (J^+)^T C J^+ is not positive definite at t = {:.3} s (smallest eigenvalue {:.3e}); the convergence proof's assumption fails there",
                a.trial, a.min_eigenvalue.1, a.min_eigenvalue.0
            ));
        }
    }
    Analysis {
        ideal,
        trials,
        warnings,
    }
}

/// `analysis.json`.
pub fn analysis_json(run: &Run, a: &Analysis) -> serde_json::Value {
    let (exp, outcome) = (run.experiment, run.outcome);
    let rms_vd = a.ideal.rms_input();
    json!({
        "experiment": exp.name,
        "source": run.metadata.source,
        "ideal_input": {
            "max_path_error_m": a.ideal.max_path_error(),
            "rms_v_d_n": rms_vd,
            "worst_condition_jjt": a.ideal.worst_condition.0,
            "worst_condition_t_s": a.ideal.worst_condition.1,
            "basis_margin": a.ideal.basis_margin,
        },
        "trials": a.trials.iter().zip(&outcome.metrics).map(|(t, m)| json!({
            "trial": t.trial,
            "rms_input_error": t.rms_input_error,
            "min_eigenvalue": t.min_eigenvalue.0,
            "min_eigenvalue_t_s": t.min_eigenvalue.1,
            "energy_final": t.energy_final,
            "dissipation": t.dissipation,
            "supply": t.supply,
            "passivity_residual": t.supply - t.energy_final - t.dissipation,
            "rms_error_m": m.rms_error_m,
        })).collect::<Vec<_>>(),
        "condition": {
            "phi": exp.learning.phi(),
            "phi_bound": exp.phi_bound(),
            "holds": exp.condition_holds(),
        },
        "warnings": run.metadata.warnings.iter().chain(&outcome.warnings).chain(&a.warnings).collect::<Vec<_>>(),
        "timing": { "simulate_s": outcome.simulate_s },
    })
}

/// Writes Fig. 13 (`<prefix>inputs`) and Fig. 14 (`<prefix>eigenvalues`) into `dir`.
pub fn write_figures(
    dir: &Path,
    run: &Run,
    a: &Analysis,
    stems: (&str, &str),
) -> Result<(), String> {
    let exp = run.experiment;
    let subtitle = run.metadata.title(&exp.name);
    let recs = &run.outcome.records;
    let shown = paper_trials(recs.len());
    let t_end = exp.motion.duration();
    let ideal = &a.ideal;
    let names = exp.robot.task().names();
    let m = names.len();
    let inputs: Vec<Channel> = (0..m)
        .map(|i| Channel {
            label: format!("v_{} (N)", names[i]),
            value: Box::new(move |r: &taskilc::TrialRecord, k| r.v[k][i]),
            desired: Some(Box::new(move |_: &taskilc::TrialRecord, k| ideal.v[k][i])),
            scale: 1.0,
            reference: None,
        })
        .collect();
    write_figure(
        &TimeFigure {
            heading: Heading::new(
                "Learned input v_n against the ideal input v_d",
                subtitle.clone(),
            ),
            records: recs,
            shown: shown.clone(),
            channels: inputs,
            motion_end: t_end,
            reference: "ideal v_d",
            shade: Vec::new(),
        },
        dir,
        stems.0,
    )?;
    let trials = &a.trials;
    let eig: Vec<Channel> = (0..m)
        .map(|i| Channel {
            label: match (i, m) {
                (0, _) => "smallest eigenvalue (N s/m)".to_string(),
                (i, m) if i + 1 == m => "largest eigenvalue (N s/m)".to_string(),
                _ => "middle eigenvalue (N s/m)".to_string(),
            },
            value: Box::new(move |r: &taskilc::TrialRecord, k| {
                trials[r.trial - 1].eigenvalues[k][i]
            }),
            desired: None,
            scale: 1.0,
            reference: None,
        })
        .collect();
    write_figure(
        &TimeFigure {
            heading: Heading::new(
                "Eigenvalues of (J+)^T C J+ along the motion",
                subtitle.clone(),
            ),
            records: recs,
            shown,
            channels: eig,
            motion_end: t_end,
            reference: "",
            shade: Vec::new(),
        },
        dir,
        stems.1,
    )
}
