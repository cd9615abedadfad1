//! The parts of a report about one experiment: what the run says (its verdict and warnings),
//! its animated player in a frame, the per-trial table and the table of parameters.

use super::page::esc;
use std::fmt::Write;
use taskilc::Experiment;
use taskilc_output::{Metadata, Outcome, Run};

/// The run's animated player in its own frame, with a link to open it alone.
pub(crate) fn player_frame(h: &mut String, src: &str) {
    let _ = writeln!(
        h,
        r#"<figure class="player"><iframe src="{src}" title="animated player" loading="lazy"></iframe><figcaption>Watch it learn: the arm at each frame, trial by trial (<a href="{src}">open the player on its own</a>; seek with <code>#trial=3&amp;t=1.25</code>).</figcaption></figure>"#
    );
}

/// The per-trial table: path errors, and with contact Section IV's force error, least contact
/// force, constraint violation and joint clearance; for a pen that lifts between strokes the
/// force is over the strokes, and the path error on them, the touch-downs, how late the pen
/// was and the lift-offs inside strokes follow.
pub(crate) fn trial_table(h: &mut String, o: &Outcome) {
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
pub(crate) fn parameter_table(h: &mut String, e: &Experiment, metadata: &Metadata) {
    h.push_str("<div class=\"scroll\"><table><tr><th class=\"l\">parameter</th><th class=\"l\">value</th><th class=\"l\">origin</th></tr>\n");
    for p in &metadata.parameters {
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

/// What the run says: its verdict (a run that a trial stopped marked as a warning) and every
/// warning.
pub(crate) fn findings(h: &mut String, run: &Run) {
    let (metadata, o) = (run.metadata, run.outcome);
    if let Some(v) = run.verdict() {
        let class = if v.stopped.is_some() {
            " class=\"warn\""
        } else {
            ""
        };
        let _ = writeln!(h, "<p{class}><b>{}</b></p>", esc(&v.describe()));
    }
    let warnings: Vec<&String> = metadata.warnings.iter().chain(&o.warnings).collect();
    if !warnings.is_empty() {
        h.push_str("<ul>");
        for w in warnings {
            let _ = write!(h, "<li class=\"warn\">{}</li>", esc(w));
        }
        h.push_str("</ul>\n");
    }
}
