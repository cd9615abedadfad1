//! `benchmark.html`: the open benchmark's leaderboard as a page, the summary per law, the places
//! of every law in every task and world coloured, and per task the convergence of every law in
//! the ideal world (`figures/convergence-<task>.png` and `.svg`) above its full tables.

use crate::canvas::convergence::ConvergenceFigure;
use crate::canvas::figure::write_figure;
use crate::canvas::frame::Heading;
use crate::html::page::{esc, head};
use std::path::Path;
use taskilc_sweep::benchmark::Cell;
use taskilc_sweep::benchmark::board::{COLUMNS, groups, summary};

/// The background of a place among `n`: green for the first, through yellow, to red for the
/// last.
fn colour(place: usize, n: usize) -> String {
    let f = if n <= 1 {
        0.0
    } else {
        (place - 1) as f64 / (n - 1) as f64
    };
    // hue 120 (green) to 0 (red)
    format!("hsl({:.0}, 70%, 80%)", 120.0 * (1.0 - f))
}

/// Writes `benchmark.html` and its figures into `dir`: `title_line` under the heading (the
/// version and the run's settings), `laws` in the summary's order.
pub fn write_report(
    dir: &Path,
    title_line: &str,
    cells: &[Cell],
    laws: &[String],
) -> Result<(), String> {
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| format!("{}: {e}", figures.display()))?;
    let mut h = head("taskilc benchmark");
    h.push_str(&format!(
        "<h1>taskilc benchmark {}</h1>\n<p>{}</p>\n",
        taskilc_sweep::benchmark::VERSION,
        esc(title_line)
    ));
    h.push_str("<h2>Summary per law</h2>\n<table><tr><th class=\"l\">law</th><th>first places</th><th>mean place</th><th>error fell tenfold</th><th>cells placed</th><th>failed</th></tr>\n");
    for s in summary(cells, laws) {
        h.push_str(&format!(
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&s.law),
            s.wins,
            s.mean_place.map_or("-".into(), |m| format!("{m:.2}")),
            s.tenfold,
            s.placed,
            s.failed
        ));
    }
    h.push_str("</table>\n");
    // the places: a law per row, a task and world per column
    let groups = groups(cells);
    h.push_str("<h2>Places</h2>\n<p>1 is the best of the laws of a task and world; × failed (a trial ran away), – not applicable.</p>\n<div class=\"scroll\"><table><tr><th class=\"l\">law</th>");
    for (t, w) in &groups {
        h.push_str(&format!("<th>{}<br>{}</th>", esc(t), esc(w)));
    }
    h.push_str("</tr>\n");
    for law in laws {
        h.push_str(&format!("<tr><td class=\"l\">{}</td>", esc(law)));
        for (t, w) in &groups {
            let here: Vec<&Cell> = cells
                .iter()
                .filter(|c| &c.task == t && &c.world == w)
                .collect();
            let placed = here.iter().filter(|c| c.place.is_some()).count();
            match here.iter().find(|c| &c.law == law) {
                Some(c) if c.status == "failed" => h.push_str(&format!(
                    "<td style=\"background:#bbb\" title=\"{}\">×</td>",
                    esc(&c.note)
                )),
                Some(c) => match c.place {
                    Some(p) => h.push_str(&format!(
                        "<td style=\"background:{}\">{p}</td>",
                        colour(p, placed)
                    )),
                    None => h.push_str(&format!("<td title=\"{}\">–</td>", esc(&c.note))),
                },
                None => h.push_str("<td></td>"),
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table></div>\n");
    let mut tasks: Vec<String> = Vec::new();
    for (t, _) in &groups {
        if !tasks.contains(t) {
            tasks.push(t.clone());
        }
    }
    for task in &tasks {
        h.push_str(&format!("<h2>{}</h2>\n", esc(task)));
        let ideal: Vec<(String, Vec<f64>)> = cells
            .iter()
            .filter(|c| &c.task == task && c.world == "ideal" && !c.rms_m.is_empty())
            .map(|c| (c.law.clone(), c.rms_m.clone()))
            .collect();
        if !ideal.is_empty() {
            let stem = format!("convergence-{task}");
            write_figure(
                &ConvergenceFigure {
                    heading: Heading::new(
                        "Convergence in the ideal world",
                        format!(
                            "taskilc benchmark {}: {task}",
                            taskilc_sweep::benchmark::VERSION
                        ),
                    ),
                    series: ideal,
                    quantity: "RMS endpoint error (m)",
                    log: true,
                    first_trial: 1,
                },
                &figures,
                &stem,
            )?;
            h.push_str(&format!(
                "<figure><img src=\"figures/{stem}.png\" alt=\"convergence of every law on {t} in the ideal world\"><figcaption>The RMS endpoint error of every trial, every law, {t} in the ideal world.</figcaption></figure>\n",
                t = esc(task)
            ));
        }
        for (t, w) in groups.iter().filter(|(t, _)| t == task) {
            h.push_str(&format!(
                "<h3>{} in the {} world</h3>\n<div class=\"scroll\"><table><tr><th>place</th><th class=\"l\">law</th><th class=\"l\">status</th>",
                esc(t),
                esc(w)
            ));
            for c in COLUMNS {
                h.push_str(&format!("<th>{c}</th>"));
            }
            h.push_str("</tr>\n");
            let mut here: Vec<&Cell> = cells
                .iter()
                .filter(|c| &c.task == t && &c.world == w)
                .collect();
            here.sort_by_key(|c| c.place.unwrap_or(usize::MAX));
            for c in here {
                h.push_str(&format!(
                    "<tr><td>{}</td><td class=\"l\">{}</td><td class=\"l\" title=\"{}\">{}</td>",
                    c.place.map_or("–".into(), |p| p.to_string()),
                    esc(&c.law),
                    esc(&c.note),
                    esc(&c.status)
                ));
                for v in taskilc_sweep::benchmark::board::values(&c.metrics) {
                    h.push_str(&format!(
                        "<td>{}</td>",
                        v.filter(|x| !x.is_nan())
                            .map_or("–".into(), |x| format!("{x:.3e}"))
                    ));
                }
                h.push_str("</tr>\n");
            }
            h.push_str("</table></div>\n");
        }
    }
    h.push_str("<p>Definitions of the tasks, worlds, laws' rules, metrics and ranking: docs/benchmark.md of taskilc.</p>\n</body></html>\n");
    let page = dir.join("benchmark.html");
    taskilc_sweep::shard::write_atomically(&page, h.as_bytes())
}
