//! A run's output folder read back: its `summary.json` and the trial CSVs it kept, for tools
//! that rebuild something from a finished run (`taskilc animate`).

use std::path::{Path, PathBuf};

/// A finished run's folder: its summary and the trials whose CSV it holds.
#[derive(Clone, Debug)]
pub struct RunFolder {
    /// The folder.
    pub dir: PathBuf,
    /// `summary.json`, parsed.
    pub summary: serde_json::Value,
    /// (trial number, its CSV), ascending by trial.
    pub trials: Vec<(usize, PathBuf)>,
}

/// Opens `dir` as a run folder: refused on one line if it is not one (no `summary.json`, or
/// one that is not a run's), or if its summary cannot be read.
pub fn open_run(dir: &Path) -> Result<RunFolder, String> {
    let shown = dir.display();
    if dir.is_file() {
        return Err(format!("{shown}: is a file, not a run folder"));
    }
    if !dir.is_dir() {
        return Err(format!("{shown}: no such folder"));
    }
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|_| {
        format!("{shown}: not a run folder (no summary.json; `taskilc run` writes one)")
    })?;
    let summary: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not valid JSON ({e})", path.display()))?;
    if summary.get("trials").and_then(|t| t.as_array()).is_none()
        || summary.pointer("/robot/dof").is_none()
    {
        return Err(format!(
            "{}: not a run's summary (no trials or robot)",
            path.display()
        ));
    }
    // the trial CSVs the run wrote: named as it names them, for trials it ran
    let total = summary["trials"].as_array().map_or(0, Vec::len);
    let mut trials = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| format!("{shown}: {e}"))? {
        let path = entry.map_err(|e| format!("{shown}: {e}"))?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let number = name
            .strip_prefix("trial-")
            .and_then(|n| n.strip_suffix(".csv"))
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|&n| (1..=total).contains(&n) && name == crate::trial_file(n, total));
        if let Some(n) = number.filter(|_| path.is_file()) {
            trials.push((n, path));
        }
    }
    trials.sort();
    Ok(RunFolder {
        dir: dir.to_path_buf(),
        summary,
        trials,
    })
}

/// Chosen rows of a trial CSV: the header's names and, for each row index asked for (0 is the
/// first row after the header), its numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Rows {
    /// Column names.
    pub names: Vec<String>,
    /// The rows asked for, in the order asked.
    pub rows: Vec<Vec<f64>>,
}

impl Rows {
    /// The position of the column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Reads the rows `wanted` (ascending indices, 0 the first after the header) of the CSV at
/// `path`, parsing only those. Refused if the file cannot be read, a wanted row is missing or
/// malformed (naming the file and line).
pub fn read_rows(path: &Path, wanted: &[usize]) -> Result<Rows, String> {
    let shown = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{shown}: {e}"))?;
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .ok_or_else(|| format!("{shown}: empty file"))?
        .split(',')
        .map(str::to_string)
        .collect();
    let mut rows = Vec::with_capacity(wanted.len());
    let mut want = wanted.iter().copied().peekable();
    for (k, line) in lines.enumerate() {
        let Some(&next) = want.peek() else { break };
        if k < next {
            continue;
        }
        let row: Vec<f64> = line
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("{shown}: line {}: not a row of numbers", k + 2))?;
        if let Some(bad) = row.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "{shown}: line {}: {} = {} is not a finite number",
                k + 2,
                names.get(bad).map_or("?", String::as_str),
                row[bad]
            ));
        }
        if row.len() != names.len() {
            return Err(format!(
                "{shown}: line {}: {} values for {} columns",
                k + 2,
                row.len(),
                names.len()
            ));
        }
        while want.peek() == Some(&k) {
            rows.push(row.clone());
            want.next();
        }
    }
    if let Some(k) = want.next() {
        return Err(format!(
            "{shown}: has no row {} (the run's grid has more samples)",
            k + 1
        ));
    }
    Ok(Rows { names, rows })
}
