//! `report.html` of one `taskilc run`: the experiment's description as title, its verdict and
//! warnings, its player, the figures, the per-trial table, the convergence certificate when
//! asked (`run --certify`) and the parameters.

use super::page::{esc, head};
use super::player::PLAYER_FILE;
use super::tables::{findings, parameter_table, player_frame, trial_table};
use std::fmt::Write;
use taskilc::analysis::certificate::{Certificate, Convergence};
use taskilc_output::Run;

/// `report.html` of one `taskilc run`: the experiment's description as title, its verdict and
/// warnings, the figures `stems` (PNG linking to SVG), the per-trial table, the certificate
/// (with the figures its writer wrote beside it) and the parameters.
pub fn report_html(
    run: &Run,
    stems: &[&str],
    player: bool,
    certificate: Option<&Certificate>,
) -> String {
    let (e, o) = (run.experiment, run.outcome);
    let title = run.metadata.title(&e.name);
    let mut h = head(&title);
    let _ = writeln!(
        h,
        "<h1>{}</h1><p>Experiment <code>{}</code> from <code>{}</code>: {} trials, {:.3} s of compute. Data: <a href=\"summary.json\">summary.json</a> and the trial CSVs.</p>",
        esc(&title),
        esc(&e.name),
        esc(&run.metadata.source),
        o.metrics.len(),
        o.simulate_s
    );
    findings(&mut h, run);
    if player {
        player_frame(&mut h, PLAYER_FILE);
    }
    for stem in stems {
        let _ = writeln!(
            h,
            r#"<figure><a href="{stem}.svg"><img src="{stem}.png" alt="{stem}"></a></figure>"#
        );
    }
    h.push_str("<h2>Trials</h2>\n");
    trial_table(&mut h, o);
    if let Some(c) = certificate {
        certificate_section(&mut h, c);
    }
    h.push_str("<h2>Parameters</h2>\n");
    parameter_table(&mut h, e, run.metadata);
    h.push_str("</body></html>\n");
    h
}

/// The certificate's section: its verdict, its numbers, and the predicted-against-simulated
/// figure, whose files `write_certificate_figures` wrote beside the report.
fn certificate_section(h: &mut String, c: &Certificate) {
    let class = match c.convergence {
        Convergence::Diverges => " class=\"warn\"",
        _ => "",
    };
    let _ = writeln!(
        h,
        "<h2>Convergence certificate</h2>\n<p{class}><b>{}</b></p>\n<p>The trial-to-trial map of the learning, linearised about trial {} ({} controller samples; replayed to {:.1e} m). Data: <a href=\"certificate.json\">certificate.json</a>. A local certificate: it holds for deviations small enough that the arm stays near that trial's motion.</p>",
        esc(&c.verdict()),
        c.trial,
        c.points,
        c.replay_error_m
    );
    let number = |x: Option<f64>| x.map_or("none".to_string(), |x| format!("{x:.4}"));
    h.push_str("<table><tr><th class=\"l\">quantity</th><th>value</th></tr>\n");
    let mut row = |name: &str, value: String| {
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td></tr>",
            esc(name),
            esc(&value)
        );
    };
    row("spectral radius of E", format!("{:.4}", c.spectral_radius));
    row("2-norm of E", format!("{:.4}", c.norm));
    row(
        "trials per tenfold fall (asymptotic rate)",
        number(c.trials_per_decade.0),
    );
    row(
        "trials per tenfold fall (at most, when monotone)",
        number(c.trials_per_decade.1),
    );
    row(
        "Appendix A's bound on Phi",
        format!("{:.4}", c.appendix_a_bound),
    );
    if let Some(b) = &c.phi {
        row("largest Phi, monotone", number(b.monotone));
        row("largest Phi, asymptotic", number(b.asymptotic));
    }
    if let Some(b) = &c.force_gain {
        row("largest force gain, monotone", number(b.monotone));
        row("largest force gain, asymptotic", number(b.asymptotic));
    }
    if let Some(r) = &c.robustness {
        row("smallest plant mass scale kept", number(r.low));
        row("largest plant mass scale kept", number(r.high));
    }
    if let Some(n) = c.departs_at {
        row(
            "simulation leaves the prediction (10 %) at trial",
            n.to_string(),
        );
    }
    h.push_str("</table>\n");
    if !c.predicted.is_empty() {
        h.push_str(r#"<figure><a href="certificate-prediction.svg"><img src="certificate-prediction.png" alt="certificate-prediction"></a></figure>"#);
        h.push('\n');
    }
}
