//! The paper's report: every experiment of the paper, its figures under their captions, per-trial
//! tables and the parameters used, as `report.html` with PNG and SVG figures.

use crate::figures::{self, Kind};
use crate::{analysis, plot};
use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;
use taskilc_experiment::Loaded;
use taskilc_output::{self as output, Outcome};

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

/// Writes the report of the paper's experiments, `loaded` in the order of
/// [`taskilc_experiment::presets::NAMES`] with their `outcomes`, into `staged` (made with
/// [`MARKER`]): figures, each experiment's data in a subfolder named after it, Figs. 13-14 from
/// Section II's theory on the Lissajous experiment, and `report.html`. The folder appears only
/// when everything is written.
pub fn write_paper(
    staged: output::StagedDir,
    loaded: &[Loaded],
    outcomes: &[Outcome],
) -> Result<(PathBuf, PaperTimes), String> {
    let simulate_s: f64 = outcomes.iter().map(|o| o.simulate_s).sum();
    let dir = staged.path();
    let started = Instant::now();
    for (l, o) in loaded.iter().zip(outcomes) {
        let sub = dir.join(&l.experiment.name);
        std::fs::create_dir(&sub).map_err(|e| format!("{}: {e}", sub.display()))?;
        output::write_data(&sub, l, o)?;
        crate::animation::write_player(&sub)?;
    }
    let data_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let mut figures = Vec::new();
    for (number, index, kind, slug, caption) in FIGURES {
        let stem = format!("fig{number:02}-{slug}");
        figures::draw(kind, &loaded[index], &outcomes[index], dir, &stem)?;
        figures.push((number, stem, caption, loaded[index].experiment.name.clone()));
    }
    // Section II's theory on the Lissajous experiment (Figs. 13-14)
    let ideal = analysis::ideal_of(&loaded[0])?;
    let theory = analysis::analyze(&loaded[0], ideal, &outcomes[0]);
    analysis::write_figures(
        dir,
        &loaded[0],
        &outcomes[0],
        &theory,
        ("fig13-lissajous-inputs", "fig14-lissajous-eigenvalues"),
    )?;
    output::write_json(
        &dir.join(&loaded[0].experiment.name).join("analysis.json"),
        &analysis::analysis_json(&loaded[0], &outcomes[0], &theory),
    )?;
    figures.push((
        13,
        "fig13-lissajous-inputs".into(),
        "Transient responses of the ILC term v_n = (v_n1, v_n2)^T: the learned input approaches the ideal input v_d of eqs. 11 and 30-31 (dashed).",
        loaded[0].experiment.name.clone(),
    ));
    figures.push((
        14,
        "fig14-lissajous-eigenvalues".into(),
        "Transient behaviours of the eigenvalues of (J_n^+)^T C J_n^+, whose positive definiteness the convergence proof assumes (Appendix A).",
        loaded[0].experiment.name.clone(),
    ));
    plot::write_figure(
        &plot::ConvergenceFigure {
            heading: crate::frame::Heading::new(
                "RMS endpoint error per trial",
                "every experiment of the paper",
            ),
            quantity: "RMS endpoint error (m)",
            log: true,
            series: loaded
                .iter()
                .zip(outcomes)
                .map(|(l, o)| {
                    (
                        l.experiment.name.clone(),
                        o.metrics.iter().map(|m| m.rms_error_m).collect(),
                    )
                })
                .collect(),
        },
        dir,
        "convergence",
    )?;
    let figures_s = started.elapsed().as_secs_f64();
    let html = report_html(loaded, outcomes, &figures, simulate_s);
    std::fs::write(dir.join("report.html"), html).map_err(|e| format!("{}: {e}", dir.display()))?;
    let final_dir = staged.commit()?;
    Ok((final_dir, PaperTimes { data_s, figures_s }))
}

/// The run's animated player in its own frame, with a link to open it alone.
fn player_frame(h: &mut String, src: &str) {
    let _ = writeln!(
        h,
        r#"<figure class="player"><iframe src="{src}" title="animated player" loading="lazy"></iframe><figcaption>Watch it learn: the arm at each frame, trial by trial (<a href="{src}">open the player on its own</a>; seek with <code>#trial=3&amp;t=1.25</code>).</figcaption></figure>"#
    );
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page's head: a viewport for phones, tables that scroll sideways inside their box.
pub(crate) fn head(title: &str) -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{}</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }}
figure {{ margin: 2em 0; }} figure img {{ max-width: 100%; height: auto; border: 1px solid #ddd; }}
figcaption {{ margin-top: .4em; }} .scroll {{ overflow-x: auto; }}
.player iframe {{ width: 100%; height: 760px; border: 1px solid #ddd; }}
@media (max-width: 640px) {{ .player iframe {{ height: 1180px; }} }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td, th {{ border: 1px solid #ccc; padding: .25em .6em; text-align: right; }}
th {{ background: #f3f3f3; }} td.l, th.l {{ text-align: left; }}
.rec {{ background: #fff1c9; }} .der {{ background: #e3f1ff; }} .warn {{ color: #a40000; }}
</style></head><body>
"#,
        esc(title)
    )
}

/// The per-trial table: path errors, and with contact Section IV's force error, least contact
/// force, constraint violation and joint clearance; for a pen that lifts between strokes the
/// force is over the strokes, and the path error on them, the touch-downs, how late the pen
/// was and the lift-offs inside strokes follow.
fn trial_table(h: &mut String, o: &Outcome) {
    let contact = o.metrics.first().is_some_and(|m| m.contact.is_some());
    let pen = o.metrics.first().is_some_and(|m| m.pen.is_some());
    h.push_str("<div class=\"scroll\"><table><tr><th>trial</th><th>RMS error (m)</th><th>max error (m)</th><th>final error (m)</th><th>RMS velocity error (m/s)</th><th>joint speed after T (rad/s)</th>");
    if contact {
        h.push_str("<th>RMS force error (N)</th><th>min λ (N)</th><th>max |φ| (m)</th><th>min joint height (m)</th><th>lift-off at (s)</th>");
    }
    if pen {
        h.push_str("<th>RMS error on strokes (m)</th><th>touch-downs</th><th>pen late by (s)</th><th>lift-offs in strokes</th>");
    }
    h.push_str("</tr>\n");
    for m in &o.metrics {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{:.3e}</td><td>{:.3e}</td><td>{:.3e}</td><td>{:.3e}</td><td>{:.2e}</td>",
            m.trial,
            m.rms_error_m,
            m.max_error_m,
            m.final_error_m,
            m.rms_velocity_error_mps,
            m.max_joint_speed_after_t_radps
        );
        if let Some(c) = m.contact {
            let lift = c.first_lift_off_t_s.map_or("—".to_string(), |t| {
                format!("<span class=\"warn\">{t:.3}</span>")
            });
            let _ = write!(
                h,
                "<td>{:.3e}</td><td>{:.4}</td><td>{:.1e}</td><td>{:.4}</td><td>{lift}</td>",
                c.rms_force_error_n,
                c.min_lambda_n,
                c.max_constraint_violation_m,
                c.min_joint_height_m
            );
        }
        if let Some(p) = m.pen {
            let lifts = if p.unplanned_lift_offs == 0 {
                "0".to_string()
            } else {
                format!("<span class=\"warn\">{}</span>", p.unplanned_lift_offs)
            };
            let _ = write!(
                h,
                "<td>{:.3e}</td><td>{}</td><td>{:.3}</td><td>{lifts}</td>",
                p.rms_stroke_error_m, p.touch_downs, p.max_delay_s
            );
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table></div>\n");
}

/// The parameters of the experiment, with their origin, and what was computed from them.
fn parameter_table(h: &mut String, l: &Loaded) {
    let e = &l.experiment;
    h.push_str("<div class=\"scroll\"><table><tr><th class=\"l\">parameter</th><th class=\"l\">value</th><th class=\"l\">origin</th></tr>\n");
    for p in &l.parameters {
        let class = match p.origin {
            "reconstructed" => " class=\"rec\"",
            "derived" => " class=\"der\"",
            _ => "",
        };
        let _ = writeln!(
            h,
            "<tr{class}><td class=\"l\"><code>{}</code></td><td class=\"l\"><code>{}</code></td><td class=\"l\">{}</td></tr>",
            esc(&p.path),
            esc(&p.value),
            if p.origin.is_empty() {
                "given"
            } else {
                p.origin
            }
        );
    }
    let _ = writeln!(
        h,
        "<tr><td class=\"l\">damping c_i (eq. 21)</td><td class=\"l\"><code>{:.4?}</code></td><td class=\"l\">computed</td></tr>",
        e.damping_values().to_vec()
    );
    let _ = writeln!(
        h,
        "<tr><td class=\"l\">0 &lt; Phi &lt; 2 zeta1 sqrt(k)</td><td class=\"l\">{} &lt; {:.4}: {}</td><td class=\"l\">computed</td></tr></table></div>",
        e.learning.phi(),
        e.phi_bound(),
        if e.condition_holds() {
            "holds"
        } else {
            "does not hold"
        }
    );
}

/// What the run says: its verdict and every warning.
fn findings(h: &mut String, l: &Loaded, o: &Outcome) {
    if let Some(v) = o.verdict() {
        let _ = writeln!(h, "<p><b>{}</b></p>", esc(&v.describe(&o.metrics)));
    }
    let warnings: Vec<&String> = l.warnings.iter().chain(&o.warnings).collect();
    if !warnings.is_empty() {
        h.push_str("<ul>");
        for w in warnings {
            let _ = write!(h, "<li class=\"warn\">{}</li>", esc(w));
        }
        h.push_str("</ul>\n");
    }
}

/// `report.html` of one `taskilc run`: the experiment's description as title, its verdict and
/// warnings, the figures `stems` (PNG linking to SVG), the per-trial table and the parameters.
pub fn run_report_html(l: &Loaded, o: &Outcome, stems: &[&str], player: bool) -> String {
    let e = &l.experiment;
    let title = if l.description.is_empty() {
        e.name.clone()
    } else {
        l.description.clone()
    };
    let mut h = head(&title);
    let _ = writeln!(
        h,
        "<h1>{}</h1><p>Experiment <code>{}</code> from <code>{}</code>: {} trials, {:.3} s of compute. Data: <a href=\"summary.json\">summary.json</a> and the trial CSVs.</p>",
        esc(&title),
        esc(&e.name),
        esc(&l.source),
        o.metrics.len(),
        o.simulate_s
    );
    findings(&mut h, l, o);
    if player {
        player_frame(&mut h, crate::animation::PLAYER_FILE);
    }
    for stem in stems {
        let _ = writeln!(
            h,
            r#"<figure><a href="{stem}.svg"><img src="{stem}.png" alt="{stem}"></a></figure>"#
        );
    }
    h.push_str("<h2>Trials</h2>\n");
    trial_table(&mut h, o);
    h.push_str("<h2>Parameters</h2>\n");
    parameter_table(&mut h, l);
    h.push_str("</body></html>\n");
    h
}

fn report_html(
    loaded: &[Loaded],
    outcomes: &[Outcome],
    figures: &[(u32, String, &str, String)],
    simulate_s: f64,
) -> String {
    let mut h = head("taskilc: the paper's experiments");
    let _ = write!(
        h,
        r#"<h1>Iterative learning of specified motions in task space: the paper's experiments</h1>
<p>Reproduced by taskilc: Section III (planar four-joint arm: Lissajous figure, a second
posture, triangle with D- and PI-type learning) and Section IV (hand-writing robot: a circle on
the paper with a commanded pressing force). Simulation and learning took {simulate_s:.3} s of
compute. Values the paper lost and the project reconstructed are marked
<span class="rec">reconstructed</span>; values that follow from the paper's own numbers,
<span class="der">derived</span>.</p>
"#
    );
    h.push_str("<h2>Figures</h2>\n");
    for (number, stem, caption, name) in figures {
        let _ = writeln!(
            h,
            r#"<figure id="{stem}"><a href="{stem}.svg"><img src="{stem}.png" alt="Fig. {number}"></a>
<figcaption><b>Fig. {number}.</b> {} <i>(experiment {}; <a href="{stem}.svg">SVG</a>, <a href="{stem}.png">PNG</a>)</i></figcaption></figure>"#,
            esc(caption),
            esc(name)
        );
    }
    h.push_str(
        r#"<figure id="convergence"><a href="convergence.svg"><img src="convergence.png" alt="convergence"></a>
<figcaption><b>Convergence.</b> RMS endpoint error against trial, every experiment (<a href="convergence.svg">SVG</a>, <a href="convergence.png">PNG</a>).</figcaption></figure>
"#,
    );
    h.push_str("<h2>Experiments</h2>\n");
    for (l, o) in loaded.iter().zip(outcomes) {
        let e = &l.experiment;
        let _ = writeln!(
            h,
            r#"<h3 id="{0}">{0}</h3><p>{1} Source: <code>{2}</code>; data: <a href="{0}/summary.json">summary.json</a>, <a href="{0}/trial-01.csv">trial-01.csv</a> ... one CSV per trial.</p>"#,
            esc(&e.name),
            esc(&l.description),
            esc(&l.source)
        );
        findings(&mut h, l, o);
        player_frame(
            &mut h,
            &format!("{}/{}", e.name, crate::animation::PLAYER_FILE),
        );
        trial_table(&mut h, o);
        parameter_table(&mut h, l);
    }
    h.push_str("</body></html>\n");
    h
}
