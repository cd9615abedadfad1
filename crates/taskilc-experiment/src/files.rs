//! Where an experiment's other files come from: the folder of its file, or the built-in
//! robots embedded with the presets.

use crate::presets;

/// Where the files an experiment names (`robot.file`) are found.
#[derive(Clone, Debug, PartialEq)]
pub enum Files {
    /// Relative paths are relative to this folder (the experiment file's); absolute ones are
    /// taken as they are.
    Dir(std::path::PathBuf),
    /// The built-in experiments' robots (`experiments/robots/*.urdf`, embedded).
    BuiltIn,
}

impl Files {
    /// The folder on disk the file `name` lies in (where the files it names are found);
    /// `None` for a built-in file.
    pub fn folder_of(&self, name: &str) -> Option<std::path::PathBuf> {
        let path = match self {
            Files::Dir(dir) if dir.as_os_str() != "." => dir.join(name),
            Files::Dir(_) => std::path::PathBuf::from(name),
            Files::BuiltIn if std::path::Path::new(name).is_absolute() => name.into(),
            Files::BuiltIn => return None,
        };
        Some(match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        })
    }

    /// The text of the file `name` and how it is named in messages.
    pub fn read(&self, name: &str) -> Result<(String, String), String> {
        match self {
            Files::Dir(dir) => {
                let path = if dir.as_os_str() == "." {
                    std::path::PathBuf::from(name)
                } else {
                    dir.join(name)
                };
                let shown = path.display().to_string();
                std::fs::read_to_string(&path)
                    .map(|text| (text, shown.clone()))
                    .map_err(|e| match e.kind() {
                        std::io::ErrorKind::NotFound => format!("no such file ({shown})"),
                        _ => format!("cannot read {shown}: {e}"),
                    })
            }
            Files::BuiltIn if std::path::Path::new(name).is_absolute() => {
                Files::Dir("/".into()).read(name)
            }
            Files::BuiltIn => presets::robot_file(name)
                .map(|text| (text.to_string(), format!("<built-in {name}>")))
                .ok_or_else(|| {
                    format!(
                        "no such built-in file (there are {})",
                        presets::ROBOTS.map(|(n, _)| n).join(", ")
                    )
                }),
        }
    }
}
