//! Output folders that appear whole or not at all, and the CSV and JSON files of a run.

use std::io::Write;
use std::path::{Path, PathBuf};
use taskilc::TrialRecord;

/// A folder being written: files go to a hidden sibling, which replaces the target only on
/// [`commit`](Self::commit). Dropped uncommitted, it is removed, so a failed run leaves nothing.
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl StagedDir {
    /// Prepares to write `target`. Refuses a target that exists and is not an earlier output of
    /// this tool (no `summary.json` in it), so that a mistyped `--out` cannot remove user files.
    pub fn new(target: &Path, marker: &str) -> Result<Self, String> {
        if target.exists() {
            let ours = target.is_dir()
                && (target.join(marker).is_file() || dir_is_empty(target).unwrap_or(false));
            if !ours {
                return Err(format!(
                    "{}: exists and is not an earlier taskilc output (no {marker}); choose another --out",
                    target.display()
                ));
            }
        }
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            let _ = std::fs::remove_dir_all(&staging);
        }
        std::fs::create_dir_all(&staging).map_err(|e| {
            format!(
                "{}: cannot create the output folder: {e}",
                staging.display()
            )
        })?;
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// The folder being written.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Moves the finished folder into place, replacing an earlier output.
    pub fn commit(mut self) -> Result<PathBuf, String> {
        let fail = |e: std::io::Error| {
            format!(
                "{}: cannot move the output into place: {e}",
                self.target.display()
            )
        };
        if self.target.exists() {
            let old = self.staging.with_extension("old");
            std::fs::rename(&self.target, &old).map_err(fail)?;
            std::fs::rename(&self.staging, &self.target).map_err(fail)?;
            let _ = std::fs::remove_dir_all(&old);
        } else {
            std::fs::rename(&self.staging, &self.target).map_err(fail)?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

fn dir_is_empty(p: &Path) -> std::io::Result<bool> {
    Ok(std::fs::read_dir(p)?.next().is_none())
}

/// A float as the shortest text that reads back to the same value.
fn num(buf: &mut ryu::Buffer, x: f64) -> &[u8] {
    // shortest text that reads back to the same value (Ryu), e.g. 0.075, 1.2e-7
    if x.is_finite() {
        buf.format_finite(x).as_bytes()
    } else if x.is_nan() {
        b"NaN"
    } else if x > 0.0 {
        b"inf"
    } else {
        b"-inf"
    }
}

/// Writes one trial as CSV: `t, x, y, xd, yd, xdot, ydot, q1..qn, qd1..qdn, v1, v2, u1..un`.
pub fn write_trial_csv(path: &Path, rec: &TrialRecord) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| fail(&e))?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let n = rec.dof;
    let mut header: Vec<String> = ["t", "x", "y", "xd", "yd", "xdot", "ydot"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    header.extend((1..=n).map(|i| format!("q{i}")));
    header.extend((1..=n).map(|i| format!("qd{i}")));
    header.extend(["v1".to_string(), "v2".to_string()]);
    header.extend((1..=n).map(|i| format!("u{i}")));
    let contact = rec.lambda_d.is_some();
    if contact {
        header.extend(["lambda".to_string(), "sigma".to_string(), "phi".to_string()]);
    }
    w.write_record(&header).map_err(|e| fail(&e))?;
    // one reusable buffer per number, fields written straight through: no allocation per row
    let mut buf = ryu::Buffer::new();
    let mut row: Vec<f64> = Vec::with_capacity(header.len());
    for k in 0..rec.len() {
        row.clear();
        let (x, xd, xdot, v) = (rec.x[k], rec.xd[k], rec.xdot[k], rec.v[k]);
        row.extend([rec.t[k], x.x, x.y, xd.x, xd.y, xdot.x, xdot.y]);
        row.extend_from_slice(rec.q_at(k));
        row.extend_from_slice(rec.qd_at(k));
        row.extend([v.x, v.y]);
        row.extend_from_slice(rec.u_at(k));
        if contact {
            row.extend([rec.lambda[k], rec.sigma[k], rec.phi[k]]);
        }
        for &value in &row {
            w.write_field(num(&mut buf, value)).map_err(|e| fail(&e))?;
        }
        w.write_record(None::<&[u8]>).map_err(|e| fail(&e))?;
    }
    w.flush().map_err(|e| fail(&e))?;
    Ok(())
}

/// Writes a JSON value, pretty-printed, with a trailing newline.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let mut f = std::fs::File::create(path).map_err(|e| fail(&e))?;
    serde_json::to_writer_pretty(&mut f, value).map_err(|e| fail(&e))?;
    f.write_all(b"\n").map_err(|e| fail(&e))
}
