//! Where an experiment's other files come from: the folder of its file, or the built-in
//! robots embedded with the presets.

use crate::presets;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Where the files an experiment names (`robot.file`) are found.
#[derive(Clone, Debug, PartialEq)]
pub enum Files {
    /// Relative paths are relative to this folder (the experiment file's); absolute ones are
    /// taken as they are.
    Dir(PathBuf),
    /// The built-in experiments' robots (`experiments/robots/*.urdf`, embedded).
    BuiltIn,
}

/// The largest file an experiment may name (64 MiB): beyond it, refused unread.
pub(crate) const MAX_FILE_BYTES: u64 = 64 << 20;

impl Files {
    /// Where the file `name` lies on disk; `None` for a built-in file.
    fn path_of(&self, name: &str) -> Option<PathBuf> {
        match self {
            Files::Dir(dir) if dir.as_os_str() != "." => Some(dir.join(name)),
            Files::Dir(_) => Some(PathBuf::from(name)),
            Files::BuiltIn if Path::new(name).is_absolute() => Some(name.into()),
            Files::BuiltIn => None,
        }
    }

    /// The folder on disk the file `name` lies in (where the files it names are found);
    /// `None` for a built-in file.
    pub fn folder_of(&self, name: &str) -> Option<PathBuf> {
        let path = self.path_of(name)?;
        Some(match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        })
    }

    /// The text of the file `name` and how it is named in messages: a regular file (a FIFO or
    /// a device is refused, never waited on) of at most 64 MiB (`MAX_FILE_BYTES`), in UTF-8.
    pub fn read(&self, name: &str) -> Result<(String, String), String> {
        let Some(path) = self.path_of(name) else {
            return presets::robot_file(name)
                .map(|text| (text.to_string(), format!("<built-in {name}>")))
                .ok_or_else(|| {
                    format!(
                        "no such built-in file (there are {})",
                        presets::ROBOTS.map(|(n, _)| n).join(", ")
                    )
                });
        };
        let shown = path.display().to_string();
        let io = |e: std::io::Error| match e.kind() {
            std::io::ErrorKind::NotFound => format!("no such file ({shown})"),
            _ => format!("cannot read {shown}: {e}"),
        };
        let meta = std::fs::metadata(&path).map_err(io)?;
        if !meta.is_file() {
            return Err(format!("{shown} is not a regular file"));
        }
        let mut bytes = Vec::new();
        std::fs::File::open(&path)
            .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
            .map_err(io)?;
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(format!(
                "{shown} is larger than {} MiB: not read",
                MAX_FILE_BYTES >> 20
            ));
        }
        let text = String::from_utf8(bytes).map_err(|_| format!("{shown} is not UTF-8 text"))?;
        Ok((text, shown))
    }
}
