//! The files of learning on a real robot: a trial's log as a robot's driver writes it (CSV:
//! `t, q1.., qdot1..`, optionally the task position `x, y..`, velocity `xdot, ydot..`, the
//! contact force `lambda_n` and the torques `u1..`), and a feedforward (CSV: `t, v_x, v_y..,
//! force_correction_n`, the trial CSV's names; a file with the column's old name `sigma` is read
//! too), read and written; and [`learn`], the update between trials from those files.
//!
//! A trial CSV that `taskilc run` writes is a log too: its `x`, `y` (or, in an imperfect
//! world, `x_meas`, `y_meas`, what the controller measured) are the measured position.

use crate::json::metrics_json;
use nalgebra::Vector3;
use std::path::Path;
use taskilc::online::logs::{Learned, TrialLog};
use taskilc::{Experiment, ExperimentError};
use taskilc_experiment::InputError;

/// A CSV's header and rows of numbers.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path, what: &str) -> Result<Self, InputError> {
        let shown = path.display().to_string();
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(|e| {
                InputError::about(
                    &shown,
                    "",
                    format!("cannot read the {what}: {}", io_reason(&e)),
                )
            })?;
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| {
                InputError::about(&shown, "", format!("cannot read the {what}'s header: {e}"))
            })?
            .iter()
            .map(str::to_string)
            .collect();
        if let Some(j) = (1..header.len()).find(|&j| header[..j].contains(&header[j])) {
            return Err(InputError::new(
                &shown,
                format!("{what} header"),
                format!("{:?}", header[j]),
                "names a column twice",
            ));
        }
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let line = i + 2;
            let record = record.map_err(|e| {
                let mut err = InputError::about(&shown, "", format!("malformed row: {e}"));
                err.line = Some(line);
                err
            })?;
            let row = (record.iter().enumerate())
                .map(|(j, cell)| {
                    cell.parse::<f64>().map_err(|_| {
                        let mut err = InputError::new(
                            &shown,
                            format!("{}[{}]", header.get(j).map_or("?", String::as_str), i + 1),
                            format!("{cell:?}"),
                            "is not a number",
                        );
                        err.line = Some(line);
                        err
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }
}

fn io_reason(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::Io(io) if io.kind() == std::io::ErrorKind::NotFound => {
            "no such file".into()
        }
        _ => e.to_string(),
    }
}

/// Reads a trial log for `exp` (columns by name, in any order, others ignored).
pub fn read_log(path: &Path, exp: &Experiment) -> Result<TrialLog, InputError> {
    let shown = path.display().to_string();
    let table = Table::read(path, "trial log")?;
    let dof = exp.robot.dof();
    let task = exp.robot.task().names();
    let needed = || {
        format!(
            "the log needs t, q1..q{dof}, qdot1..qdot{dof}; optionally {}, {}, lambda_n, u1..u{dof}",
            task.join(", "),
            task.iter()
                .map(|c| format!("{c}dot"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let missing = |name: &str| {
        InputError::about(
            &shown,
            format!("log.{name}"),
            format!("missing column ({})", needed()),
        )
    };
    for prefix in ["q", "qdot", "u"] {
        let extra = format!("{prefix}{}", dof + 1);
        if table.header.contains(&extra) {
            return Err(InputError::about(
                &shown,
                format!("log.{extra}"),
                format!("the experiment's robot has {dof} joints: is this another robot's log?"),
            ));
        }
    }
    let t = table.column("t").ok_or_else(|| missing("t"))?;
    let joints = |prefix: &str, required: bool| -> Result<Option<Vec<f64>>, InputError> {
        let cols: Vec<Option<Vec<f64>>> = (1..=dof)
            .map(|i| table.column(&format!("{prefix}{i}")))
            .collect();
        if cols.iter().all(Option::is_none) && !required {
            return Ok(None);
        }
        if let Some(i) = cols.iter().position(Option::is_none) {
            return Err(missing(&format!("{prefix}{}", i + 1)));
        }
        let cols: Vec<Vec<f64>> = cols.into_iter().map(|c| c.expect("present")).collect();
        Ok(Some(
            (0..t.len())
                .flat_map(|k| cols.iter().map(move |c| c[k]))
                .collect(),
        ))
    };
    let q = joints("q", true)?.expect("required");
    let qdot = joints("qdot", true)?.expect("required");
    let u = joints("u", false)?;
    // a measured column (`x_meas`, as `taskilc run` writes in an imperfect world) before the
    // plain one
    let task_signal = |suffix: &str| -> Result<Option<Vec<Vector3<f64>>>, InputError> {
        let cols: Vec<Option<Vec<f64>>> = task
            .iter()
            .map(|c| {
                table
                    .column(&format!("{c}{suffix}_meas"))
                    .or_else(|| table.column(&format!("{c}{suffix}")))
            })
            .collect();
        if cols.iter().all(Option::is_none) {
            return Ok(None);
        }
        if let Some(i) = cols.iter().position(Option::is_none) {
            return Err(missing(&format!("{}{suffix}", task[i])));
        }
        Ok(Some(
            (0..t.len())
                .map(|k| {
                    let mut x = Vector3::zeros();
                    for (j, c) in cols.iter().enumerate() {
                        x[j] = c.as_ref().expect("present")[k];
                    }
                    x
                })
                .collect(),
        ))
    };
    Ok(TrialLog {
        x: task_signal("")?,
        xdot: task_signal("dot")?,
        lambda: table.column("lambda_n"),
        u,
        t,
        q,
        qdot,
    })
}

/// The feedforward file's column of the force correction σ_n (N, eq. 27), named as in the
/// trial CSV.
pub const FORCE_CORRECTION: &str = "force_correction_n";

/// The force correction's column in the feedforward files written before it took the trial
/// CSV's name; still read.
pub const FORCE_CORRECTION_OLD: &str = "sigma";

/// A feedforward file's v (N) and σ_n (N; zeros when the column is absent), checked against
/// `exp`'s grid. σ_n is the column `force_correction_n`, or in an older file `sigma` (a file
/// with both is refused).
pub fn read_feedforward(
    path: &Path,
    exp: &Experiment,
) -> Result<(Vec<Vector3<f64>>, Vec<f64>), InputError> {
    let shown = path.display().to_string();
    let table = Table::read(path, "feedforward")?;
    let task = exp.robot.task().names();
    let missing = |name: String| {
        InputError::about(
            &shown,
            format!("feedforward.{name}"),
            format!(
                "missing column (a feedforward has {})",
                feedforward_columns(exp).join(", ")
            ),
        )
    };
    let t = table.column("t").ok_or_else(|| missing("t".into()))?;
    let core = |e: ExperimentError| InputError::from_core(&shown, e);
    check_grid(&t, exp).map_err(core)?;
    let cols = task
        .iter()
        .map(|c| {
            table
                .column(&format!("v_{c}"))
                .ok_or_else(|| missing(format!("v_{c}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let v: Vec<Vector3<f64>> = (0..t.len())
        .map(|k| {
            let mut x = Vector3::zeros();
            for (j, c) in cols.iter().enumerate() {
                x[j] = c[k];
            }
            x
        })
        .collect();
    let sigma = match (
        table.column(FORCE_CORRECTION),
        table.column(FORCE_CORRECTION_OLD),
    ) {
        (Some(_), Some(_)) => {
            return Err(InputError::about(
                &shown,
                format!("feedforward.{FORCE_CORRECTION_OLD}"),
                format!(
                    "the force correction twice: {FORCE_CORRECTION} and its old name \
                     {FORCE_CORRECTION_OLD} (keep {FORCE_CORRECTION})"
                ),
            ));
        }
        (Some(s), None) | (None, Some(s)) => s,
        (None, None) => vec![0.0; t.len()],
    };
    taskilc::learning::check_feedforward(&v, exp.samples(), task.len())
        .map_err(|e| core(e.into()))?;
    taskilc::learning::check_force_correction(&sigma, exp.samples(), exp.contact.is_some())
        .map_err(|e| core(e.into()))?;
    Ok((v, sigma))
}

/// A feedforward's time base against the grid (as a log's: one row per sample at k dt).
fn check_grid(t: &[f64], exp: &Experiment) -> Result<(), ExperimentError> {
    let log = TrialLog {
        t: t.to_vec(),
        ..TrialLog::default()
    };
    // the log check names `log.t`; a feedforward's is `feedforward.t`
    match exp.check_log_times(&log.t) {
        Ok(()) => Ok(()),
        Err(e) => {
            let mut e = ExperimentError::from(e);
            e.path = e.path.replacen("log.t", "feedforward.t", 1);
            Err(e)
        }
    }
}

/// The columns of a feedforward file for `exp`: `t, v_x, v_y.., force_correction_n`.
pub fn feedforward_columns(exp: &Experiment) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    c.extend(exp.robot.task().names().iter().map(|n| format!("v_{n}")));
    c.push(FORCE_CORRECTION.into());
    c
}

/// The feedforward file's text: one row per grid sample, the shortest text that reads back to
/// the same number.
pub fn feedforward_csv(exp: &Experiment, v: &[Vector3<f64>], sigma: &[f64]) -> String {
    let m = exp.robot.task().dim();
    let mut out = feedforward_columns(exp).join(",");
    out.push('\n');
    let mut buf = ryu::Buffer::new();
    for (k, x) in v.iter().enumerate() {
        out.push_str(buf.format(k as f64 * exp.dt));
        for c in x.iter().take(m) {
            out.push(',');
            out.push_str(buf.format(*c));
        }
        out.push(',');
        out.push_str(buf.format(sigma.get(k).copied().unwrap_or(0.0)));
        out.push('\n');
    }
    out
}

/// Writes `text` to `path` whole or not at all (a temporary file beside it, then a rename).
pub fn write_file_atomically(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), String> {
    let fail = |e: std::io::Error| format!("{}: cannot write: {e}", path.display());
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => ".".into(),
    };
    if path.is_dir() {
        return Err(format!("{}: is a folder, not a file", path.display()));
    }
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().to_string());
    let tmp = dir.join(format!(".{name}.{}.partial", std::process::id()));
    std::fs::write(&tmp, contents).map_err(fail)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e)
    })
}

/// The learning update between trials from files: the log of trial `trial`, run with the
/// feedforward in `feedforward` (None: zeros, the first trial), gives the next feedforward.
pub fn learn(
    exp: &Experiment,
    log: &Path,
    feedforward: Option<&Path>,
    trial: usize,
) -> Result<Learned, InputError> {
    let trial_log = read_log(log, exp)?;
    let (v, sigma) = match feedforward {
        Some(path) => read_feedforward(path, exp)?,
        None => (vec![Vector3::zeros(); exp.samples()], Vec::new()),
    };
    exp.learn_from_log(&trial_log, &v, &sigma, trial)
        .map_err(|e| InputError::from_core(&log.display().to_string(), e))
}

/// What `learn` reports of the logged trial, as summary.json's per-trial entry.
pub fn learned_json(learned: &Learned) -> serde_json::Value {
    metrics_json(&learned.metrics)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A feedforward of `exp`'s grid with v = (k, -k) and σ_n = k / 2 at sample k, as
    /// `feedforward_csv` writes it, then with the force correction's column named `column`.
    fn feedforward_file(exp: &Experiment, dir: &Path, column: &str) -> std::path::PathBuf {
        let n = exp.samples();
        let v: Vec<Vector3<f64>> = (0..n)
            .map(|k| Vector3::new(k as f64, -(k as f64), 0.0))
            .collect();
        let sigma: Vec<f64> = (0..n).map(|k| k as f64 / 2.0).collect();
        let text = feedforward_csv(exp, &v, &sigma);
        let (header, rows) = text.split_once('\n').unwrap();
        let header = header.replace(FORCE_CORRECTION, column);
        let path = dir.join(format!("ff-{}.csv", column.replace(',', "+")));
        std::fs::write(&path, format!("{header}\n{rows}")).unwrap();
        path
    }

    #[test]
    fn the_force_correction_is_read_by_its_name_and_its_old_one() {
        let exp = taskilc_experiment::preset("handwriting-circle")
            .unwrap()
            .experiment;
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(
            feedforward_columns(&exp),
            ["t", "v_x", "v_y", "force_correction_n"]
        );
        let new = feedforward_file(&exp, dir.path(), FORCE_CORRECTION);
        assert!(
            std::fs::read_to_string(&new)
                .unwrap()
                .starts_with("t,v_x,v_y,force_correction_n\n")
        );
        let (v, sigma) = read_feedforward(&new, &exp).unwrap();
        assert_eq!(sigma[3], 1.5);
        assert_eq!(v[3], Vector3::new(3.0, -3.0, 0.0));
        // a file written before the rename: `sigma`, the same numbers
        let old = feedforward_file(&exp, dir.path(), FORCE_CORRECTION_OLD);
        assert_eq!(read_feedforward(&old, &exp).unwrap(), (v, sigma));
        // both names: refused, not one of them picked
        let both = feedforward_file(&exp, dir.path(), "force_correction_n,sigma");
        let text = std::fs::read_to_string(&both).unwrap();
        let text: String = (text.lines())
            .map(|l| match l.rsplit_once(',') {
                Some((_, last)) if !l.starts_with('t') => format!("{l},{last}\n"),
                _ => format!("{l}\n"),
            })
            .collect();
        std::fs::write(&both, text).unwrap();
        let err = read_feedforward(&both, &exp).unwrap_err().to_string();
        assert!(
            err.contains("feedforward.sigma") && err.contains("the force correction twice"),
            "{err}"
        );
    }
}
