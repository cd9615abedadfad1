//! The paper's report: every experiment of the paper, its figures under their captions, per-trial
//! tables and the parameters used, as `report.html` with PNG and SVG figures.

use crate::analysis;
use crate::animate::write_player;
use crate::canvas::convergence::ConvergenceFigure;
use crate::canvas::figure::write_figure;
use crate::canvas::frame::Heading;
use crate::figures::{self, Kind};
use crate::html;
use std::path::PathBuf;
use std::time::Instant;
use taskilc_output::{self as output, Run};

/// (figure number, experiment index, kind, file slug, the paper's caption)
pub const FIGURES: [(u32, usize, Kind, &str, &str); 13] = [
    (
        3,
        0,
        Kind::Paths,
        "lissajous-paths",
        "Endpoint trajectories and the initial and final postures of the arm (trials 1, 3, 10).",
    ),
    (
        4,
        0,
        Kind::PathPanels,
        "lissajous-path-panels",
        "Endpoint trajectories.",
    ),
    (
        5,
        0,
        Kind::Position,
        "lissajous-position",
        "Time responses of the endpoint position.",
    ),
    (
        6,
        0,
        Kind::Velocity,
        "lissajous-velocity",
        "Time responses of the endpoint velocity.",
    ),
    (
        7,
        0,
        Kind::Joints,
        "lissajous-joints",
        "Time responses of the joint angles, including the second after T = 2 s: the joints still move at trials 1 and 3 and are at rest by trial 10.",
    ),
    (
        8,
        1,
        Kind::Paths,
        "lissajous-posture2-paths",
        "Endpoint trajectories and the initial and final postures of the arm when a different initial posture (q(0) = (18.84, 78.83, 38.88, 65.13) deg) is set.",
    ),
    (
        9,
        2,
        Kind::Paths,
        "triangle-paths",
        "Transient responses when a desired trajectory of triangle figure is given (D-type learning, eq. 3).",
    ),
    (
        9,
        2,
        Kind::Position,
        "triangle-position",
        "Transient responses when a desired trajectory of triangle figure is given: endpoint position against time.",
    ),
    (
        10,
        3,
        Kind::Paths,
        "triangle-pi-paths",
        "Transient responses when a desired trajectory of triangle figure is given and the learning update law of PI-type (eq. 23, Psi = 4.0) is used.",
    ),
    (
        10,
        3,
        Kind::Position,
        "triangle-pi-position",
        "The same, endpoint position against time.",
    ),
    (
        11,
        4,
        Kind::Paths,
        "handwriting-circle-top",
        "Endpoint trajectories and the initial and final postures of the robot, seen from above: the pen on the paper for trials 1, 3, 10.",
    ),
    (
        11,
        4,
        Kind::Side,
        "handwriting-circle-side",
        "The same robot seen from the side, in the plane of its arm: the posture stays natural and the 3rd joint never touches the paper.",
    ),
    (
        12,
        4,
        Kind::Contact,
        "handwriting-circle-responses",
        "Transient responses in the case of movement by the hand-writing robot: x, y and the pressing force lambda against time for each trial, lambda_d dashed.",
    ),
];

/// How long writing the report took.
#[derive(Clone, Copy, Debug)]
pub struct PaperTimes {
    /// Data files (CSV, JSON) (s).
    pub data_s: f64,
    /// Figures and the report (s).
    pub figures_s: f64,
}

/// The marker file of a report folder: an output folder holding it may be replaced.
pub const MARKER: &str = "report.html";

/// Writes the report of the paper's experiments, `runs` in the order of
/// `taskilc_experiment::presets::NAMES`, into `staged` (made with [`MARKER`]): figures, each
/// experiment's data in a subfolder named after it, Figs. 13-14 from Section II's theory on
/// the Lissajous experiment, and `report.html`. The folder appears only when everything is
/// written.
pub fn write_paper(
    staged: output::StagedDir,
    runs: &[Run],
) -> Result<(PathBuf, PaperTimes), String> {
    let simulate_s: f64 = runs.iter().map(|r| r.outcome.simulate_s).sum();
    let dir = staged.path();
    let started = Instant::now();
    for run in runs {
        let sub = dir.join(&run.experiment.name);
        std::fs::create_dir(&sub).map_err(|e| format!("{}: {e}", sub.display()))?;
        output::write_data(&sub, run)?;
        write_player(&sub)?;
    }
    let data_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let mut figures = Vec::new();
    for (number, index, kind, slug, caption) in FIGURES {
        let stem = format!("fig{number:02}-{slug}");
        figures::draw(kind, &runs[index], dir, &stem)?;
        figures.push((number, stem, caption, runs[index].experiment.name.clone()));
    }
    // Section II's theory on the Lissajous experiment (Figs. 13-14)
    let lissajous = &runs[0];
    let ideal = analysis::ideal_of(lissajous.experiment, lissajous.metadata)?;
    let theory = analysis::analyze(lissajous.experiment, ideal, lissajous.outcome);
    analysis::write_figures(
        dir,
        lissajous,
        &theory,
        ("fig13-lissajous-inputs", "fig14-lissajous-eigenvalues"),
    )?;
    output::write_json(
        &dir.join(&lissajous.experiment.name).join("analysis.json"),
        &analysis::analysis_json(lissajous, &theory),
    )?;
    figures.push((
        13,
        "fig13-lissajous-inputs".into(),
        "Transient responses of the ILC term v_n = (v_n1, v_n2)^T: the learned input approaches the ideal input v_d of eqs. 11 and 30-31 (dashed).",
        lissajous.experiment.name.clone(),
    ));
    figures.push((
        14,
        "fig14-lissajous-eigenvalues".into(),
        "Transient behaviours of the eigenvalues of (J_n^+)^T C J_n^+, whose positive definiteness the convergence proof assumes (Appendix A).",
        lissajous.experiment.name.clone(),
    ));
    write_figure(
        &ConvergenceFigure {
            heading: Heading::new(
                "RMS endpoint error per trial",
                "every experiment of the paper",
            ),
            quantity: "RMS endpoint error (m)",
            log: true,
            first_trial: 1,
            series: runs
                .iter()
                .map(|r| {
                    (
                        r.experiment.name.clone(),
                        r.outcome.metrics.iter().map(|m| m.rms_error_m).collect(),
                    )
                })
                .collect(),
        },
        dir,
        "convergence",
    )?;
    let figures_s = started.elapsed().as_secs_f64();
    let html = html::paper::report_html(runs, &figures, simulate_s);
    std::fs::write(dir.join("report.html"), html).map_err(|e| format!("{}: {e}", dir.display()))?;
    let final_dir = staged.commit()?;
    Ok((final_dir, PaperTimes { data_s, figures_s }))
}
