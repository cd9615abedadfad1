//! Output folders that appear whole or not at all.

use std::path::{Path, PathBuf};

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
                    "{}: exists and is not an earlier taskilc output (no {marker}); choose another output folder",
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
