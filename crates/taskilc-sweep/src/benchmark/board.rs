//! The leaderboard: one row per cell (task, world, law) with its status, its place among the
//! laws of its task and world and every metric of [`CellMetrics`]; a summary per law; written
//! as CSV, Markdown and (with the `parquet` feature) Parquet, byte for byte the same for the same
//! cells.

use super::metrics::{CellMetrics, places};
use crate::run::CaseResult;
use crate::shard::csv_field;

/// One cell of the leaderboard.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The task's name.
    pub task: String,
    /// The world's name.
    pub world: String,
    /// The law's name.
    pub law: String,
    /// `ok`; `failed` (a trial ran away or stopped); `not-applicable` (the law does not apply to the
    /// task in this world: a model-based law where the trial cannot be linearised).
    pub status: String,
    /// The place among the laws of the task and world (1 the best); none for `not-applicable`.
    pub place: Option<usize>,
    /// The metrics of the trials that ran.
    pub metrics: CellMetrics,
    /// Why it failed or does not apply.
    pub note: String,
    /// Each trial's RMS endpoint error e_n (m), from trial 1.
    pub rms_m: Vec<f64>,
}

impl Cell {
    /// A cell whose law or world does not apply to its task, with the reason.
    pub fn not_applicable(task: &str, world: &str, law: &str, why: &str) -> Self {
        Self {
            task: task.into(),
            world: world.into(),
            law: law.into(),
            status: "not-applicable".into(),
            place: None,
            metrics: CellMetrics::default(),
            note: why.into(),
            rms_m: Vec::new(),
        }
    }
}

/// The leaderboard's columns after task, world, law, place and status (and before note).
pub const COLUMNS: [&str; 13] = [
    "trials_run",
    "first_rms_m",
    "rms_at_10_m",
    "rms_at_30_m",
    "final_rms_m",
    "trials_to_tenfold",
    "rises",
    "peak_transient",
    "self_motion_radps",
    "max_torque_nm",
    "force_rms_n",
    "lift_offs",
    "measured_rms_m",
];

/// The values of [`COLUMNS`], none where absent.
pub fn values(m: &CellMetrics) -> [Option<f64>; COLUMNS.len()] {
    let int = |x: Option<usize>| x.map(|n| n as f64);
    [
        Some(m.trials_run as f64),
        m.first_rms_m,
        m.rms_at_10_m,
        m.rms_at_30_m,
        m.final_rms_m,
        int(m.trials_to_tenfold),
        Some(m.rises as f64),
        m.peak_transient,
        m.self_motion_radps,
        m.max_torque_nm,
        m.force_rms_n,
        int(m.lift_offs),
        m.measured_rms_m,
    ]
}

/// Whether column `i` of [`COLUMNS`] holds counts.
fn is_count(i: usize) -> bool {
    matches!(
        COLUMNS[i],
        "trials_run" | "trials_to_tenfold" | "rises" | "lift_offs"
    )
}

/// The cells of one task from its sweep's cases (world and law the first two values of each),
/// not yet placed ([`place`]).
pub fn cells(task: &str, cases: &[CaseResult]) -> Vec<Cell> {
    cases
        .iter()
        .map(|c| {
            let text = |i: usize| {
                c.values
                    .get(i)
                    .and_then(|v| v.as_str())
                    .unwrap_or("")
                    .to_string()
            };
            let status = match c.status.as_str() {
                "ok" => "ok",
                "invalid" => "not-applicable",
                _ => "failed",
            };
            Cell {
                task: task.to_string(),
                world: text(0),
                law: text(1),
                status: status.into(),
                place: None,
                metrics: CellMetrics::from_rows(&c.trials),
                note: c.message.clone().unwrap_or_default(),
                rms_m: rms_of(&c.trials),
            }
        })
        .collect()
}

/// The (task, world) pairs of `cells`, each once, in the order they first appear.
pub fn groups(cells: &[Cell]) -> Vec<(String, String)> {
    let mut g: Vec<(String, String)> = Vec::new();
    for c in cells {
        let k = (c.task.clone(), c.world.clone());
        if !g.contains(&k) {
            g.push(k);
        }
    }
    g
}

/// Each trial's RMS error from a sweep row of [`METRICS`](crate::METRICS).
pub fn rms_of(rows: &[[f64; crate::METRICS.len()]]) -> Vec<f64> {
    let at = crate::METRICS
        .iter()
        .position(|m| *m == "rms_error_m")
        .expect("a metric of the sweep");
    rows.iter().map(|r| r[at]).collect()
}

/// Sorts cells by task, world and law, each in the order given (a name not given last).
pub fn sort(cells: &mut [Cell], tasks: &[String], worlds: &[String], laws: &[String]) {
    let at = |names: &[String], x: &str| names.iter().position(|n| n == x).unwrap_or(usize::MAX);
    cells.sort_by_key(|c| (at(tasks, &c.task), at(worlds, &c.world), at(laws, &c.law)));
}

/// Places every cell among the laws of its task and world by [`CellMetrics::rank_key`]; a
/// failed cell shares the last place, however many failed; an `not-applicable` cell has none. The cells'
/// order is kept.
pub fn place(cells: &mut [Cell]) {
    for (t, w) in groups(cells) {
        let at: Vec<usize> = (0..cells.len())
            .filter(|&i| {
                cells[i].task == t && cells[i].world == w && cells[i].status != "not-applicable"
            })
            .collect();
        let keys: Vec<_> = at
            .iter()
            .map(|&i| cells[i].metrics.rank_key(cells[i].status != "ok"))
            .collect();
        for (&i, p) in at.iter().zip(places(&keys)) {
            cells[i].place = Some(if cells[i].status == "ok" { p } else { at.len() });
        }
    }
}

/// A number as the tables write it: Rust's shortest exact form; empty when absent or NaN.
fn num(x: Option<f64>) -> String {
    match x {
        Some(v) if !v.is_nan() => format!("{v}"),
        _ => String::new(),
    }
}

/// `leaderboard.csv`.
pub fn csv(cells: &[Cell]) -> String {
    let mut out = String::from("task,world,law,place,status,");
    out.push_str(&COLUMNS.join(","));
    out.push_str(",note\n");
    for c in cells {
        let mut f = vec![
            c.task.clone(),
            c.world.clone(),
            c.law.clone(),
            c.place.map_or(String::new(), |p| p.to_string()),
            c.status.clone(),
        ];
        f.extend(values(&c.metrics).iter().map(|&v| num(v)));
        f.push(c.note.clone());
        let f: Vec<String> = f.iter().map(|s| csv_field(s)).collect();
        out.push_str(&f.join(","));
        out.push('\n');
    }
    out
}

/// Per law: first places, the mean place over the cells it was placed in, the cells whose error
/// fell tenfold, the cells placed and failed.
pub struct LawSummary {
    /// The law.
    pub law: String,
    /// Cells placed first.
    pub wins: usize,
    /// Mean place over the cells placed.
    pub mean_place: Option<f64>,
    /// Cells whose error fell tenfold.
    pub tenfold: usize,
    /// Cells placed (ok or failed).
    pub placed: usize,
    /// Cells failed.
    pub failed: usize,
}

/// The summary of every law in `laws`' order.
pub fn summary(cells: &[Cell], laws: &[String]) -> Vec<LawSummary> {
    laws.iter()
        .map(|law| {
            let mine: Vec<&Cell> = cells.iter().filter(|c| &c.law == law).collect();
            let placed: Vec<usize> = mine.iter().filter_map(|c| c.place).collect();
            LawSummary {
                law: law.clone(),
                wins: placed.iter().filter(|&&p| p == 1).count(),
                mean_place: (!placed.is_empty())
                    .then(|| placed.iter().sum::<usize>() as f64 / placed.len() as f64),
                tenfold: mine
                    .iter()
                    .filter(|c| c.status == "ok" && c.metrics.trials_to_tenfold.is_some())
                    .count(),
                placed: placed.len(),
                failed: mine.iter().filter(|c| c.status == "failed").count(),
            }
        })
        .collect()
}

/// A metric for the Markdown tables: three significant digits; a dash when absent.
fn short(x: Option<f64>, count: bool) -> String {
    match x {
        Some(v) if v.is_nan() => "-".into(),
        Some(v) if count => format!("{v:.0}"),
        Some(v) => format!("{v:.3e}"),
        None => "-".into(),
    }
}

/// `leaderboard.md`: the summary per law, then for each task and world its laws in place order
/// with the full metrics; `head` goes first (the version and the run's settings).
pub fn markdown(head: &str, cells: &[Cell], laws: &[String]) -> String {
    let mut out = String::from(head);
    out.push_str("\n## Summary per law\n\n");
    out.push_str("| law | first places | mean place | error fell tenfold | cells placed | failed |\n|---|---|---|---|---|---|\n");
    for s in summary(cells, laws) {
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            s.law,
            s.wins,
            s.mean_place.map_or("-".into(), |m| format!("{m:.2}")),
            s.tenfold,
            s.placed,
            s.failed
        ));
    }
    let mut task = String::new();
    for (t, w) in groups(cells) {
        if t != task {
            out.push_str(&format!("\n## {t}\n"));
            task = t.clone();
        }
        out.push_str(&format!(
            "\n### {t} in the {w} world\n\n| place | law | status |"
        ));
        for c in COLUMNS {
            out.push_str(&format!(" {c} |"));
        }
        out.push_str("\n|---|---|---|");
        out.push_str(&"---|".repeat(COLUMNS.len()));
        out.push('\n');
        let mut here: Vec<&Cell> = cells
            .iter()
            .filter(|c| c.task == t && c.world == w)
            .collect();
        here.sort_by_key(|c| c.place.unwrap_or(usize::MAX));
        for c in here {
            out.push_str(&format!(
                "| {} | {} | {} |",
                c.place.map_or("-".into(), |p| p.to_string()),
                c.law,
                c.status
            ));
            for (i, v) in values(&c.metrics).iter().enumerate() {
                out.push_str(&format!(" {} |", short(*v, is_count(i))));
            }
            out.push('\n');
        }
    }
    out
}

/// `leaderboard.parquet`: the CSV's table, column for column, nulls where the CSV is empty.
#[cfg(feature = "parquet")]
pub fn parquet(cells: &[Cell]) -> Result<Vec<u8>, String> {
    use crate::parquet_out::{Column, table_parquet};
    let text =
        |f: &dyn Fn(&Cell) -> String| Column::Text(cells.iter().map(|c| Some(f(c))).collect());
    let mut names: Vec<String> = ["task", "world", "law"].map(String::from).to_vec();
    let mut data = vec![
        text(&|c| c.task.clone()),
        text(&|c| c.world.clone()),
        text(&|c| c.law.clone()),
    ];
    names.push("place".into());
    data.push(Column::Double(
        cells.iter().map(|c| c.place.map(|p| p as f64)).collect(),
    ));
    names.push("status".into());
    data.push(text(&|c| c.status.clone()));
    for (i, name) in COLUMNS.iter().enumerate() {
        names.push(name.to_string());
        data.push(Column::Double(
            cells
                .iter()
                .map(|c| values(&c.metrics)[i].filter(|x| !x.is_nan()))
                .collect(),
        ));
    }
    names.push("note".into());
    data.push(Column::Text(
        cells
            .iter()
            .map(|c| (!c.note.is_empty()).then(|| c.note.clone()))
            .collect(),
    ));
    table_parquet("leaderboard", &names, data)
}
