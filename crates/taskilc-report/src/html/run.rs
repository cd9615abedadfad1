//! `report.html` of one `taskilc run`: the experiment's description as title, its verdict and
//! warnings, its player, the figures, the per-trial table and the parameters.

use super::page::{esc, head};
use super::player::PLAYER_FILE;
use super::tables::{findings, parameter_table, player_frame, trial_table};
use std::fmt::Write;
use taskilc_output::Run;

/// `report.html` of one `taskilc run`: the experiment's description as title, its verdict and
/// warnings, the figures `stems` (PNG linking to SVG), the per-trial table and the parameters.
pub fn report_html(run: &Run, stems: &[&str], player: bool) -> String {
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
    h.push_str("<h2>Parameters</h2>\n");
    parameter_table(&mut h, e, run.metadata);
    h.push_str("</body></html>\n");
    h
}
