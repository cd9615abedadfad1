//! What a study run writes: each study's convergence figure (and its second figure),
//! `studies.json` with every number, and `report.html`.

use super::plan::{Quantity, STUDIES, second_stem};
use super::run::VariantOutcome;
use crate::canvas::convergence::ConvergenceFigure;
use crate::canvas::figure::write_figure;
use crate::canvas::frame::Heading;
use crate::html::page::{esc, head};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use taskilc_output::StagedDir;

/// The per-study figures, `studies.json` and `report.html`, in the staged folder, then moved
/// into place. Returns the folder.
pub fn write_studies(
    staged: StagedDir,
    outcomes: &[Vec<VariantOutcome>],
) -> Result<PathBuf, String> {
    let dir = staged.path();
    for (study, outs) in STUDIES.iter().zip(outcomes) {
        let series = |f: &dyn Fn(&VariantOutcome) -> Vec<f64>| {
            outs.iter().map(|o| (o.key(), f(o))).collect::<Vec<_>>()
        };
        write_figure(
            &ConvergenceFigure {
                heading: Heading::new(study.title, "true RMS endpoint error per trial"),
                series: series(&|o| o.metrics.iter().map(|m| m.rms_error_m).collect()),
                quantity: "RMS endpoint error (m)",
                log: true,
                first_trial: 1,
            },
            dir,
            study.slug,
        )?;
        if let Some(q) = study.second {
            let (stem, what, log) = match q {
                Quantity::Roughness => ("roughness", "RMS change of v between samples (N)", true),
                Quantity::Saturation => ("saturated", "time an actuator is saturated (s)", false),
            };
            write_figure(
                &ConvergenceFigure {
                    heading: Heading::new(study.title, what),
                    series: series(&|o| o.series(q)),
                    quantity: what,
                    log,
                    first_trial: 1,
                },
                dir,
                &format!("{}-{stem}", study.slug),
            )?;
        }
    }
    taskilc_output::write_json(&dir.join("studies.json"), &studies_json(outcomes))?;
    std::fs::write(dir.join("report.html"), report_html(outcomes))
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    staged.commit()
}

/// Every number of the studies, as JSON.
pub fn studies_json(outcomes: &[Vec<VariantOutcome>]) -> serde_json::Value {
    let studies: Vec<serde_json::Value> = STUDIES
        .iter()
        .zip(outcomes)
        .map(|(s, outs)| {
            json!({
                "study": s.slug,
                "title": s.title,
                "question": s.question,
                "variants": outs.iter().map(variant_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "studies": studies })
}

fn variant_json(o: &VariantOutcome) -> serde_json::Value {
    let m = &o.metrics;
    json!({
        "label": o.variant.label,
        "experiment": o.variant.preset,
        "overrides": o.variant.set,
        "trials_run": m.len(),
        "failure": o.failure,
        "warnings": o.warnings,
        "first_rms_error_m": m.first().map(|m| m.rms_error_m),
        "last_rms_error_m": m.last().map(|m| m.rms_error_m),
        "best_rms_error_m": m.iter().map(|m| m.rms_error_m).reduce(f64::min),
        "floor_rms_error_m": (!m.is_empty()).then(|| o.floor()),
        "rms_error_m": m.iter().map(|m| m.rms_error_m).collect::<Vec<_>>(),
        "measured_rms_error_m": m.iter().map(|m| m.measured.map(|e| e.rms_error_m)).collect::<Vec<_>>(),
        "max_torque_nm": m.iter().map(|m| m.max_torque_nm).collect::<Vec<_>>(),
        "saturation_s": m.iter().map(|m| m.saturation_s).collect::<Vec<_>>(),
        "v_roughness_n": o.roughness,
        "simulate_s": o.simulate_s,
    })
}

fn report_html(outcomes: &[Vec<VariantOutcome>]) -> String {
    let mut h = head("taskilc: studies");
    h.push_str(
        r#"<h1>Studies: a real robot is not the model, and the field's learning laws</h1>
<p>Five studies of the Lissajous experiment of Section III in an imperfect world: sensor noise,
a mismatched plant with friction, a digital controller, reset errors, saturating actuators.
Three of the field's learning laws in task space: on the Lissajous figure, on the hand-writing
circle, and the inverse-model law where the model is wrong.
Every experiment is built in (<code>taskilc run NAME</code>); every number is in
<a href="studies.json">studies.json</a>. The floor is the mean RMS error over the last tenth of
the trials.</p>
"#,
    );
    for (s, outs) in STUDIES.iter().zip(outcomes) {
        let _ = writeln!(
            h,
            r#"<h2 id="{0}">{1}</h2><p>{2}</p><figure><a href="{0}.svg"><img src="{0}.png" alt="{0}"></a></figure>"#,
            s.slug,
            esc(s.title),
            esc(s.question)
        );
        if let Some(stem) = second_stem(s) {
            let _ = writeln!(
                h,
                r#"<figure><a href="{stem}.svg"><img src="{stem}.png" alt="{stem}"></a></figure>"#
            );
        }
        h.push_str("<table><tr><th>experiment</th><th>built-in</th><th>trials</th><th>trial 1 (m)</th><th>last (m)</th><th>floor (m)</th><th>best (m)</th><th>largest torque (N m)</th><th>stopped</th></tr>\n");
        for o in outs {
            let m = &o.metrics;
            let cell = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3e}"));
            // the "built-in" cell is the command line that reproduces the variant
            // (`taskilc run NAME --set ...`, as the page's introduction says): data for the
            // reader of `taskilc studies`' page, not a message of this library
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td><code>{}{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(o.variant.label),
                o.variant.preset,
                o.variant
                    .set
                    .iter()
                    .map(|s| format!(" --set {s}"))
                    .collect::<String>(),
                m.len(),
                cell(m.first().map(|m| m.rms_error_m)),
                cell(m.last().map(|m| m.rms_error_m)),
                cell((!m.is_empty()).then(|| o.floor())),
                cell(m.iter().map(|m| m.rms_error_m).reduce(f64::min)),
                cell(m.iter().map(|m| m.max_torque_nm).reduce(f64::max)),
                o.failure.as_deref().map_or("-".into(), esc)
            );
        }
        h.push_str("</table>\n");
        let warnings: Vec<String> = outs
            .iter()
            .flat_map(|o| {
                o.warnings
                    .iter()
                    .map(|w| format!("{}: {w}", o.variant.label))
            })
            .collect();
        if !warnings.is_empty() {
            h.push_str("<ul>");
            for w in warnings {
                let _ = write!(h, "<li class=\"warn\">{}</li>", esc(&w));
            }
            h.push_str("</ul>\n");
        }
    }
    h.push_str("</body></html>\n");
    h
}

/// The folder a study run writes by default.
pub fn default_out() -> &'static Path {
    Path::new("out/studies")
}
