//! Shards and their files, resuming, and the merge into the results.
//!
//! Shard K of N runs the cases whose number is K modulo N. It appends one JSON line per finished
//! case to `shard-K-of-N.jsonl`, after a first line with the sweep's fingerprint (flushed as it
//! goes: a sweep stopped half-way resumes where it was, skipping the cases already there; an
//! edited sweep is refused rather than mixed in) and, when every one of its cases is done, writes the
//! manifest `shard-K-of-N.json` (the sweep's fingerprint, K, N, the number of cases). The merge
//! reads the N manifests and lines, checks that they are complete and of the same sweep, and
//! writes `results.csv`, `cases.json` and (with the `parquet` feature) `results.parquet`
//! sorted by case: the same bytes whether the sweep ran whole or in shards.
//!
//! A job array's task finds its shard with [`Shard::resolve`]: its index from the cluster, the
//! number of shards from what the user states or the output folder records, never only from
//! the size of the array that happens to run (one task resubmitted alone is an array of one).

use crate::run::{CERTIFICATE_COLUMNS, CaseCertificate, CaseResult, METRICS};
use crate::spec::Sweep;
use serde_json::json;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

/// Why no shard could be read, in this crate's terms; a front end names its own options (the
/// command line's `--shard` and `--shard-count`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShardError {
    /// Not `K/N` with `0 <= K < N`: the text, and the cluster's variables it was made of.
    NotKOfN {
        /// The text as given, or as the variables make it.
        text: String,
        /// The job array it came from, if not given.
        from: Option<JobArray>,
    },
    /// `SLURM_ARRAY_TASK_ID` is set but `SLURM_ARRAY_TASK_COUNT` is not.
    NoSlurmCount,
    /// `JOB_COMPLETION_INDEX` is set, but the Job's completions (the number of shards) were not
    /// given.
    NoJobCount,
    /// A job array's index that is not a shard of the number of shards: the index as its
    /// variable holds it, the count and where the count came from.
    NotAShard {
        /// The index, as text.
        index: String,
        /// The job array it came from.
        array: JobArray,
        /// The number of shards.
        n: usize,
        /// Where that number came from.
        count: Count,
    },
    /// The number of shards contradicts the one the output folder's files record (a shard
    /// of another count would never merge with them).
    Contradicts {
        /// This run's number of shards.
        n: usize,
        /// Where it came from.
        count: Count,
        /// The folder's.
        recorded: usize,
        /// A file of the folder that records it.
        file: PathBuf,
    },
    /// The output folder's shard files are of two counts, or the folder cannot be read: one
    /// line.
    Folder(String),
}

/// Where a run's number of shards came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Count {
    /// Given with the shard, as `K/N`.
    Shard,
    /// Given by the caller (the command line's `--shard-count`).
    Given,
    /// Recorded by the output folder's shard files (`shard-K-of-N.json`, `.jsonl`).
    Folder,
    /// The size of the Slurm array that runs (`SLURM_ARRAY_TASK_COUNT`): the last resort, as
    /// an array resubmitted for one failed task has one task.
    ArraySize,
    /// None given and no job array: the whole sweep, one shard.
    Whole,
}

impl Count {
    /// This crate's words for it.
    pub fn describe(self) -> &'static str {
        match self {
            Count::Shard => "as given",
            Count::Given => "the number of shards given",
            Count::Folder => "as the output folder records",
            Count::ArraySize => "the size of the job array, SLURM_ARRAY_TASK_COUNT",
            Count::Whole => "the whole sweep",
        }
    }
}

impl JobArray {
    /// The variable holding a task's index.
    pub fn index_variable(self) -> &'static str {
        match self {
            JobArray::Slurm => "SLURM_ARRAY_TASK_ID",
            JobArray::Kubernetes => "JOB_COMPLETION_INDEX",
        }
    }
}

/// A cluster's job array, whose variables give a shard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobArray {
    /// Slurm's `SLURM_ARRAY_TASK_ID` of `SLURM_ARRAY_TASK_COUNT`.
    Slurm,
    /// Kubernetes' `JOB_COMPLETION_INDEX` of the Job's completions.
    Kubernetes,
}

impl std::fmt::Display for ShardError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardError::NotKOfN { text, from } => {
                write!(f, "shard {text}: must be K/N with 0 <= K < N, e.g. 0/4")?;
                match from {
                    Some(JobArray::Slurm) => {
                        write!(f, " (from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT)")
                    }
                    Some(JobArray::Kubernetes) => {
                        write!(f, " (from JOB_COMPLETION_INDEX and the Job's completions)")
                    }
                    None => Ok(()),
                }
            }
            ShardError::NoSlurmCount => {
                write!(
                    f,
                    "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not"
                )
            }
            ShardError::NoJobCount => write!(
                f,
                "JOB_COMPLETION_INDEX is set: give the Job's completions, the number of shards"
            ),
            ShardError::NotAShard {
                index,
                array,
                n,
                count,
            } => write!(
                f,
                "{} = {index}: not a shard of {n} ({}): must be 0 to {}",
                array.index_variable(),
                count.describe(),
                n.saturating_sub(1)
            ),
            ShardError::Contradicts {
                n,
                count,
                recorded,
                file,
            } => write!(
                f,
                "{n} shards ({}) contradicts the output folder, whose {} is of {recorded}: \
                 run {recorded} shards there, or use another output folder",
                count.describe(),
                file.display()
            ),
            ShardError::Folder(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for ShardError {}

/// Why a shard did not run, in this crate's terms.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShardRunError {
    /// The output folder holds another sweep's files (their fingerprint differs): what it
    /// holds, as one line; the fix is another folder.
    AnotherSweep(String),
    /// Anything else, on one line: a file that could not be read or written, a case refused.
    Other(String),
}

impl std::fmt::Display for ShardRunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardRunError::AnotherSweep(what) => write!(f, "{what}: use another output folder"),
            ShardRunError::Other(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for ShardRunError {}

impl From<String> for ShardRunError {
    fn from(message: String) -> Self {
        ShardRunError::Other(message)
    }
}

impl From<ShardRunError> for String {
    fn from(e: ShardRunError) -> Self {
        e.to_string()
    }
}

/// One slice of a sweep: K of N, from 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub k: usize,
    /// Shards in all.
    pub n: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    /// `K/N`, with K < N.
    pub fn parse(text: &str) -> Result<Self, ShardError> {
        let bad = || ShardError::NotKOfN {
            text: text.to_string(),
            from: None,
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Self { k, n })
    }

    /// The shard a cluster's job array gives: `SLURM_ARRAY_TASK_ID` of
    /// `SLURM_ARRAY_TASK_COUNT`, or Kubernetes' `JOB_COMPLETION_INDEX` of `count` (the Job's
    /// completions, given by the caller); `None` when neither is set.
    pub fn from_env(
        var: &dyn Fn(&str) -> Option<String>,
        count: Option<usize>,
    ) -> Result<Option<Self>, ShardError> {
        let of = |text: String, array: JobArray| {
            Self::parse(&text)
                .map(Some)
                .map_err(|_| ShardError::NotKOfN {
                    text,
                    from: Some(array),
                })
        };
        if let Some(id) = var("SLURM_ARRAY_TASK_ID") {
            let n = var("SLURM_ARRAY_TASK_COUNT").ok_or(ShardError::NoSlurmCount)?;
            return of(format!("{id}/{n}"), JobArray::Slurm);
        }
        if let Some(id) = var("JOB_COMPLETION_INDEX") {
            let n = count.ok_or(ShardError::NoJobCount)?;
            return of(format!("{id}/{n}"), JobArray::Kubernetes);
        }
        Ok(None)
    }

    /// The shard to run into `dir`: `given` (`K/N`) if any; else a job array's task, whose
    /// index is `SLURM_ARRAY_TASK_ID` (or Kubernetes' `JOB_COMPLETION_INDEX`) and whose number
    /// of shards is, in order, `count` (what the user states), the one `dir`'s shard files
    /// record (all must agree), and for Slurm only the size of the array that runs
    /// (`SLURM_ARRAY_TASK_COUNT`: a task resubmitted alone is an array of one, so this is
    /// the last resort); else the whole sweep. A number of shards that contradicts `dir`'s
    /// files is refused, whichever way it came: such a shard would never merge with them.
    /// Returns the shard and where its number came from.
    pub fn resolve(
        given: Option<Shard>,
        count: Option<usize>,
        var: &dyn Fn(&str) -> Option<String>,
        dir: &Path,
    ) -> Result<(Self, Count), ShardError> {
        let recorded = recorded_count(dir)?;
        let index = [JobArray::Slurm, JobArray::Kubernetes]
            .into_iter()
            .find_map(|a| var(a.index_variable()).map(|i| (a, i)));
        let (shard, from) = match (given, index) {
            (Some(s), _) => (s, Count::Shard),
            (None, Some((array, index))) => {
                let (n, from) = match (count, &recorded, array) {
                    (Some(n), _, _) => (n, Count::Given),
                    (None, Some((n, _)), _) => (*n, Count::Folder),
                    (None, None, JobArray::Slurm) => {
                        let n = var("SLURM_ARRAY_TASK_COUNT").ok_or(ShardError::NoSlurmCount)?;
                        let n = n.trim().parse().map_err(|_| ShardError::NotKOfN {
                            text: format!("{index}/{n}"),
                            from: Some(JobArray::Slurm),
                        })?;
                        (n, Count::ArraySize)
                    }
                    (None, None, JobArray::Kubernetes) => return Err(ShardError::NoJobCount),
                };
                let k = index
                    .trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&k| k < n)
                    .ok_or(ShardError::NotAShard {
                        index,
                        array,
                        n,
                        count: from,
                    })?;
                (Shard { k, n }, from)
            }
            (None, None) => (Shard::ALL, Count::Whole),
        };
        match recorded {
            Some((recorded, file)) if recorded != shard.n => Err(ShardError::Contradicts {
                n: shard.n,
                count: from,
                recorded,
                file,
            }),
            _ => Ok((shard, from)),
        }
    }

    /// The cases of this shard among `cases`.
    pub fn cases(&self, cases: usize) -> Vec<usize> {
        (self.k..cases).step_by(self.n).collect()
    }

    fn stem(&self) -> String {
        format!("shard-{}-of-{}", self.k, self.n)
    }

    /// Its lines file in `dir`.
    pub fn lines(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.jsonl", self.stem()))
    }

    /// Its manifest in `dir`.
    pub fn manifest(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.json", self.stem()))
    }
}

/// The number of shards the shard files in `dir` record in their names
/// (`shard-K-of-N.json` and `.jsonl`), with one of those files; `None` when there are none
/// (or no `dir`). Files of two counts are refused.
pub fn recorded_count(dir: &Path) -> Result<Option<(usize, PathBuf)>, ShardError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(ShardError::Folder(format!("{}: {e}", dir.display()))),
    };
    let mut found: Option<(usize, PathBuf)> = None;
    let mut names: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    names.sort();
    for path in names {
        let Some(n) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(shard_file_count)
        else {
            continue;
        };
        match &found {
            Some((m, first)) if *m != n => {
                return Err(ShardError::Folder(format!(
                    "{}: holds shards of {m} ({}) and of {n} ({}): they never merge; remove \
                     one count's files",
                    dir.display(),
                    first.display(),
                    path.display()
                )));
            }
            Some(_) => {}
            None => found = Some((n, path)),
        }
    }
    Ok(found)
}

/// N of a file named `shard-K-of-N.json` or `shard-K-of-N.jsonl`.
fn shard_file_count(name: &str) -> Option<usize> {
    let stem = name
        .strip_suffix(".jsonl")
        .or_else(|| name.strip_suffix(".json"))?;
    let (k, n) = stem.strip_prefix("shard-")?.split_once("-of-")?;
    let (k, n): (usize, usize) = (k.parse().ok()?, n.parse().ok()?);
    (k < n).then_some(n)
}

/// Reads the finished cases of a lines file; a line cut short (a stopped run) is skipped.
pub fn read_lines(path: &Path) -> Result<Vec<CaseResult>, String> {
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let mut out = Vec::new();
    for line in std::io::BufReader::new(file).lines() {
        let line = line.map_err(|e| format!("{}: {e}", path.display()))?;
        if let Some(c) = serde_json::from_str(&line)
            .ok()
            .as_ref()
            .and_then(CaseResult::from_json)
        {
            out.push(c);
        }
    }
    Ok(out)
}

/// Runs shard `shard` of `sweep` into `dir`, skipping the cases its lines file already holds;
/// `progress(done, total)` after each case. Returns the number of cases run now.
pub fn run_shard(
    sweep: &Sweep,
    shard: Shard,
    dir: &Path,
    jobs: Option<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<usize, ShardRunError> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let lines = shard.lines(dir);
    // the lines file starts with the sweep's fingerprint: finished cases of an edited sweep
    // are not mixed with this one's
    let header = json!({ "sweep": sweep.fingerprint() }).to_string();
    if let Some(first) = first_line(&lines)?
        && first != header
    {
        return Err(ShardRunError::AnotherSweep(format!(
            "{}: holds cases of another sweep (its fingerprint differs; the sweep file or its base changed)",
            lines.display()
        )));
    }
    let done: std::collections::HashSet<usize> = read_lines(&lines)?.iter().map(|c| c.id).collect();
    // a manifest of another sweep in this folder: refuse rather than mix
    if let Some(m) = read_manifest(&shard.manifest(dir))?
        && m["sweep"] != sweep.fingerprint()
    {
        return Err(ShardRunError::AnotherSweep(format!(
            "{}: belongs to another sweep (its fingerprint differs)",
            shard.manifest(dir).display()
        )));
    }
    let all = shard.cases(sweep.cases());
    let todo: Vec<usize> = all
        .iter()
        .copied()
        .filter(|id| !done.contains(id))
        .collect();
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&lines)
        .map_err(|e| format!("{}: {e}", lines.display()))?;
    let mut file = std::io::BufWriter::new(file);
    if first_line(&lines)?.is_none() {
        writeln!(file, "{header}")
            .and_then(|_| file.flush())
            .map_err(|e| format!("{}: {e}", lines.display()))?;
    }
    let writer = std::sync::Mutex::new((file, done.len(), None::<String>));
    crate::run::run_cases(sweep, &todo, jobs, &|c: CaseResult| {
        let mut w = writer.lock().expect("no panics");
        let line = c.to_json().to_string();
        if let Err(e) = writeln!(w.0, "{line}").and_then(|_| w.0.flush()) {
            w.2.get_or_insert(format!("{}: {e}", lines.display()));
        }
        w.1 += 1;
        progress(w.1, all.len());
    })?;
    let (_, count, failure) = writer.into_inner().expect("no panics");
    if let Some(e) = failure {
        return Err(e.into());
    }
    debug_assert_eq!(count, all.len());
    let manifest = json!({
        "sweep": sweep.fingerprint(),
        "file": std::path::absolute(&sweep.name).map_or(sweep.name.clone(), |p| p.display().to_string()),
        "shard": shard.k,
        "shards": shard.n,
        "cases": all.len(),
        "total_cases": sweep.cases(),
    });
    write_atomically(
        &shard.manifest(dir),
        format!(
            "{}\n",
            serde_json::to_string_pretty(&manifest).expect("JSON")
        )
        .as_bytes(),
    )?;
    Ok(todo.len())
}

/// The first line of a lines file, `None` when it is missing or empty.
fn first_line(path: &Path) -> Result<Option<String>, String> {
    match std::fs::File::open(path) {
        Ok(f) => {
            let mut line = String::new();
            std::io::BufReader::new(f)
                .read_line(&mut line)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            Ok((!line.is_empty()).then(|| line.trim_end().to_string()))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

fn read_manifest(path: &Path) -> Result<Option<serde_json::Value>, String> {
    match std::fs::read_to_string(path) {
        Ok(t) => serde_json::from_str(&t)
            .map(Some)
            .map_err(|e| format!("{}: not a shard manifest: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder, renamed into place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let tmp = path.with_extension("partial");
    std::fs::write(&tmp, bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes `path` through a buffered temporary file renamed into place.
fn write_streamed(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), String> {
    let tmp = path.with_extension("partial");
    let fail = |e: std::io::Error| format!("{}: {e}", path.display());
    let file = std::fs::File::create(&tmp).map_err(fail)?;
    let mut w = std::io::BufWriter::new(file);
    write(&mut w).and_then(|_| w.flush()).map_err(fail)?;
    drop(w);
    std::fs::rename(&tmp, path).map_err(fail)
}

/// Checks that `dir` holds every shard of one sweep, complete, and returns their cases sorted,
/// with the sweep's columns (from the cases' parameters' file names).
pub fn collect(dir: &Path, sweep: &Sweep) -> Result<Vec<CaseResult>, String> {
    let entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"))
        })
        .collect();
    if entries.is_empty() {
        return Err(format!(
            "{}: no shard manifests (shard-K-of-N.json): nothing to merge",
            dir.display()
        ));
    }
    let mut n = None;
    let mut seen = std::collections::BTreeSet::new();
    for p in &entries {
        let m = read_manifest(p)?.expect("listed");
        if m["sweep"] != sweep.fingerprint() {
            return Err(format!(
                "{}: a shard of another sweep (its fingerprint differs from {}'s)",
                p.display(),
                sweep.name
            ));
        }
        let (k, shards) = (
            m["shard"].as_u64().unwrap_or(u64::MAX) as usize,
            m["shards"].as_u64().unwrap_or(0) as usize,
        );
        if *n.get_or_insert(shards) != shards {
            return Err(format!(
                "{}: a shard of {shards}, the others of {}",
                p.display(),
                n.unwrap_or(0)
            ));
        }
        seen.insert(k);
    }
    let n = n.unwrap_or(1);
    let missing: Vec<String> = (0..n)
        .filter(|k| !seen.contains(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "{}: shards {} of {n} are missing or unfinished (no shard-K-of-{n}.json): run them, then merge again",
            dir.display(),
            missing.join(", ")
        ));
    }
    let mut cases = Vec::new();
    for k in 0..n {
        let shard = Shard { k, n };
        let mut lines = read_lines(&shard.lines(dir))?;
        lines.sort_by_key(|c| c.id);
        lines.dedup_by_key(|c| c.id);
        if lines.len() != shard.cases(sweep.cases()).len() {
            return Err(format!(
                "{}: holds {} cases, the shard has {}",
                shard.lines(dir).display(),
                lines.len(),
                shard.cases(sweep.cases()).len()
            ));
        }
        cases.extend(lines);
    }
    cases.sort_by_key(|c| c.id);
    Ok(cases)
}

/// A float as the shortest text that reads back to it; empty for NaN (pandas reads it as NaN).
fn num(x: f64) -> String {
    if x.is_finite() {
        let mut b = ryu_like(x);
        if b == "-0.0" {
            b = "0.0".into();
        }
        b
    } else {
        String::new()
    }
}

fn ryu_like(x: f64) -> String {
    // Rust's shortest round-trip formatting
    let s = format!("{x:?}");
    s
}

/// A CSV field: quoted (quotes doubled) where it holds a comma, a quote or a line break.
pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The value of a swept column as CSV text: numbers as numbers, strings bare.
fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => num(*x),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// The results table as CSV: one row per case and trial (a case that stopped has a last row
/// for the trial that failed, its metrics empty; a refused case one row of trial 0).
pub fn results_csv(sweep: &Sweep, cases: &[CaseResult]) -> String {
    let mut out = Vec::new();
    write_results_csv(&mut out, sweep, cases).expect("writing to memory");
    String::from_utf8(out).expect("UTF-8")
}

/// [`results_csv`] written to `w` row by row.
pub fn write_results_csv(
    w: &mut impl Write,
    sweep: &Sweep,
    cases: &[CaseResult],
) -> std::io::Result<()> {
    let mut out = String::new();
    let mut header = vec!["case".to_string()];
    header.extend(sweep.columns());
    header.extend(["trial", "status"].map(String::from));
    header.extend(METRICS.map(String::from));
    header.push("converged".into());
    if sweep.certify {
        header.extend(CERTIFICATE_COLUMNS.map(String::from));
    }
    header.push("message".into());
    out.push_str(
        &header
            .iter()
            .map(|h| csv_field(h))
            .collect::<Vec<_>>()
            .join(","),
    );
    out.push('\n');
    for c in cases {
        let lead: Vec<String> = std::iter::once(c.id.to_string())
            .chain(c.values.iter().map(|v| csv_field(&value_text(v))))
            .collect();
        let converged = c.converged.map_or(String::new(), |b| b.to_string());
        let mut rows: Vec<(usize, &str, Option<&[f64; METRICS.len()]>, &str)> = c
            .trials
            .iter()
            .enumerate()
            .map(|(i, r)| (i + 1, "ok", Some(r), ""))
            .collect();
        if c.status != "ok" {
            let trial = if c.status == "invalid" {
                0
            } else {
                c.trials.len() + 1
            };
            rows.push((
                trial,
                c.status.as_str(),
                None,
                c.message.as_deref().unwrap_or(""),
            ));
        }
        for (trial, status, metrics, message) in rows {
            let mut fields = lead.clone();
            fields.push(trial.to_string());
            fields.push(status.to_string());
            match metrics {
                Some(m) => fields.extend(m.iter().map(|&x| num(x))),
                None => fields.extend(METRICS.iter().map(|_| String::new())),
            }
            fields.push(converged.clone());
            if sweep.certify {
                fields.extend(certificate_fields(
                    c.certificate.as_ref(),
                    metrics.map(|_| trial),
                ));
            }
            fields.push(csv_field(message));
            out.push_str(&fields.join(","));
            out.push('\n');
        }
        w.write_all(out.as_bytes())?;
        out.clear();
    }
    w.write_all(out.as_bytes())
}

/// A certifying sweep's fields of one row ([`CERTIFICATE_COLUMNS`]); the predicted error only
/// on a simulated trial's row.
fn certificate_fields(c: Option<&CaseCertificate>, trial: Option<usize>) -> [String; 5] {
    let Some(c) = c else {
        return Default::default();
    };
    let predicted = trial.and_then(|t| c.predicted_at(t));
    [
        csv_field(&c.convergence),
        num(c.spectral_radius),
        num(c.norm),
        c.predicts_convergence()
            .map_or(String::new(), |b| b.to_string()),
        predicted.map_or(String::new(), num),
    ]
}

/// `cases.json` written to `w` case by case: the sweep, its columns, and each case's swept
/// values, status and the parameters it sets as resolved.
pub fn write_cases_json(
    w: &mut impl Write,
    sweep: &Sweep,
    cases: &[CaseResult],
) -> std::io::Result<()> {
    let columns = sweep.columns();
    let toml_json = |v: &toml::Value| serde_json::to_value(v).unwrap_or(serde_json::Value::Null);
    let head = json!({ "sweep": sweep.name, "base": sweep.base.name, "columns": columns });
    let head = serde_json::to_string(&head).expect("JSON");
    // {"sweep": .., "base": .., "columns": [..], "cases": [ one line per case ]}
    writeln!(w, "{},\n\"cases\": [", &head[..head.len() - 1])?;
    for (i, c) in cases.iter().enumerate() {
        let case = json!({
            "case": c.id,
            "values": columns.iter().zip(&c.values).map(|(k, v)| (k.clone(), toml_json(v))).collect::<serde_json::Map<_, _>>(),
            "status": c.status,
            "message": c.message,
            "converged": c.converged,
            "parameters": c.parameters.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
        });
        let mut case = case;
        if let Some(cert) = &c.certificate {
            case["certificate"] = cert.to_json();
        }
        let sep = if i + 1 < cases.len() { "," } else { "" };
        writeln!(w, "{case}{sep}")?;
    }
    writeln!(w, "]}}")
}

/// Merges the shards in `dir` into `results.csv` and `cases.json` there (each written whole or
/// not at all). Returns the cases.
pub fn merge(dir: &Path, sweep: &Sweep) -> Result<Vec<CaseResult>, String> {
    let cases = collect(dir, sweep)?;
    write_streamed(&dir.join("results.csv"), |w| {
        write_results_csv(w, sweep, &cases)
    })?;
    write_streamed(&dir.join("cases.json"), |w| {
        write_cases_json(w, sweep, &cases)
    })?;
    #[cfg(feature = "parquet")]
    write_atomically(
        &dir.join("results.parquet"),
        &crate::parquet_out::results_parquet(sweep, &cases)?,
    )?;
    Ok(cases)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |v| {
            vars.iter()
                .find(|(k, _)| *k == v)
                .map(|(_, x)| x.to_string())
        }
    }

    fn touch(dir: &Path, names: &[&str]) {
        for n in names {
            std::fs::write(dir.join(n), "").unwrap();
        }
    }

    #[test]
    fn a_task_resubmitted_alone_takes_its_count_from_the_folder_or_the_user() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // `sbatch --array=2`: an array of one task, 2
        let alone = [
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
        ];
        // a fresh folder and no count stated: the array's size, which 2 is not a shard of
        let e = Shard::resolve(None, None, &env(&alone), d).unwrap_err();
        assert!(
            matches!(
                e,
                ShardError::NotAShard {
                    n: 1,
                    count: Count::ArraySize,
                    ..
                }
            ),
            "{e:?}"
        );
        // stated: 2 of 4
        assert_eq!(
            Shard::resolve(None, Some(4), &env(&alone), d).unwrap(),
            (Shard { k: 2, n: 4 }, Count::Given)
        );
        // the folder of the first array (task 2 cancelled half-way: its lines, no manifest)
        touch(
            d,
            &[
                "shard-0-of-4.json",
                "shard-0-of-4.jsonl",
                "shard-2-of-4.jsonl",
                "results.csv",
                "shard-1-of-4.partial",
            ],
        );
        assert_eq!(
            Shard::resolve(None, None, &env(&alone), d).unwrap(),
            (Shard { k: 2, n: 4 }, Count::Folder)
        );
        assert_eq!(recorded_count(d).unwrap().unwrap().0, 4);
        // a count that contradicts the folder, however it came, is refused
        for (given, count, vars) in [
            (None, Some(8), &alone[..]),
            (Some(Shard { k: 0, n: 2 }), None, &[][..]),
            (None, None, &[][..]),
        ] {
            let e = Shard::resolve(given, count, &env(vars), d).unwrap_err();
            assert!(
                matches!(e, ShardError::Contradicts { recorded: 4, .. }),
                "{e:?}"
            );
            let text = e.to_string();
            assert!(text.contains("shard-0-of-4.json"), "{text}");
        }
        // a folder of two counts is refused too
        touch(d, &["shard-1-of-8.jsonl"]);
        let e = Shard::resolve(None, Some(4), &env(&alone), d).unwrap_err();
        assert!(matches!(e, ShardError::Folder(_)), "{e:?}");
    }

    #[test]
    fn a_whole_array_and_kubernetes_still_shard_as_before() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let full = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::resolve(None, None, &env(&full), d).unwrap(),
            (Shard { k: 3, n: 4 }, Count::ArraySize)
        );
        assert_eq!(
            Shard::resolve(None, None, &env(&[]), d).unwrap(),
            (Shard::ALL, Count::Whole)
        );
        let k8s = [("JOB_COMPLETION_INDEX", "1")];
        assert_eq!(
            Shard::resolve(None, Some(2), &env(&k8s), d).unwrap(),
            (Shard { k: 1, n: 2 }, Count::Given)
        );
        assert_eq!(
            Shard::resolve(None, None, &env(&k8s), d).unwrap_err(),
            ShardError::NoJobCount
        );
        let e = Shard::resolve(None, Some(4), &env(&[("SLURM_ARRAY_TASK_ID", "4")]), d);
        assert!(
            matches!(e, Err(ShardError::NotAShard { n: 4, .. })),
            "{e:?}"
        );
    }
}
