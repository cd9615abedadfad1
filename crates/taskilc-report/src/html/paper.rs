//! `report.html` of the paper's report: every figure under its caption, then each experiment
//! with its findings, its player, the per-trial table and the parameters.

use super::page::{esc, head};
use super::player::PLAYER_FILE;
use super::tables::{findings, parameter_table, player_frame, trial_table};
use std::fmt::Write;
use taskilc_output::Run;

/// The paper's `report.html`: `figures` are (number, file stem, caption, experiment name) in
/// the report's order; `simulate_s` is the compute time of every experiment together (s).
pub(crate) fn report_html(
    runs: &[Run],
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
    for run in runs {
        let (e, o, about) = (run.experiment, run.outcome, run.metadata);
        let _ = writeln!(
            h,
            r#"<h3 id="{0}">{0}</h3><p>{1} Source: <code>{2}</code>; data: <a href="{0}/summary.json">summary.json</a>, <a href="{0}/trial-01.csv">trial-01.csv</a> ... one CSV per trial.</p>"#,
            esc(&e.name),
            esc(&about.description),
            esc(&about.source)
        );
        findings(&mut h, run);
        player_frame(&mut h, &format!("{}/{}", e.name, PLAYER_FILE));
        trial_table(&mut h, o);
        parameter_table(&mut h, e, about);
    }
    h.push_str("</body></html>\n");
    h
}
