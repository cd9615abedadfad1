//! An experiment file loaded: read (TOML, its errors named by field path and line), overrides
//! applied, built ([`crate::build`]) and checked by the core ([`Loaded`]), with its parameters
//! flattened for reports ([`Metadata`]); the built-in experiments by name ([`preset`]).

use crate::build;
use crate::error::{self, InputError};
use crate::files::Files;
use crate::overrides::Override;
use crate::presets;
use crate::schema::shape::*;
use crate::schema::*;
use std::path::Path;
use taskilc::Experiment;

/// A parsed, built and checked experiment, with what the checks noticed but allowed.
#[derive(Debug)]
pub struct Loaded {
    /// The experiment, ready to run.
    pub experiment: Experiment,
    /// How it is integrated: RK4 substeps per sample and the stable step that chose them, as
    /// [`Experiment::check`] found them on loading.
    pub integration: taskilc::sim::step_size::Integration,
    /// The typed file content, overrides applied.
    pub spec: ExperimentSpec,
    /// Where it came from: a path or `<built-in NAME>`.
    pub source: String,
    /// One-line description from the file.
    pub description: String,
    /// The robot's joints' names, base to tip: its URDF or MJCF file's, else `q1`, `q2`, ...
    pub joint_names: Vec<String>,
    /// Conditions that do not stop a run but a user should know of.
    pub warnings: Vec<String>,
    /// Every parameter of the file, flattened, with where its value comes from.
    pub parameters: Vec<Parameter>,
    /// The overrides applied, as given (`learning.phi=6`).
    pub overrides: Vec<String>,
}

impl Loaded {
    /// The same loaded experiment with its core experiment replaced (a learning law given from
    /// outside the file, say): everything read from the file kept.
    pub fn with_experiment(&self, experiment: Experiment) -> Loaded {
        Loaded {
            experiment,
            integration: self.integration,
            spec: self.spec.clone(),
            source: self.source.clone(),
            description: self.description.clone(),
            joint_names: self.joint_names.clone(),
            warnings: self.warnings.clone(),
            parameters: self.parameters.clone(),
            overrides: self.overrides.clone(),
        }
    }

    /// The one line that reports a run of this experiment that stopped: a trial that failed
    /// numerically (with what to try), or the refused experiment, prefixed by its source. What
    /// the command line prints and the Python module raises.
    pub fn run_error_message(&self, e: &taskilc::RunError) -> String {
        match e {
            taskilc::RunError::Simulation(_) => format!(
                "{}: {e} (if the motion needs such speeds, raise simulation.max_joint_speed_radps; else the closed loop is unstable: try gentler gains, a smaller learning.phi, or more simulation.substeps)",
                self.source
            ),
            _ => format!("{}: {e}", self.source),
        }
    }

    /// What the run's files and reports say of this experiment besides the experiment itself:
    /// its source, description, parameters, overrides and warnings, copied.
    pub fn metadata(&self) -> Metadata {
        Metadata {
            source: self.source.clone(),
            description: self.description.clone(),
            parameters: self.parameters.clone(),
            overrides: self.overrides.clone(),
            warnings: self.warnings.clone(),
        }
    }
}

/// What a run's files and reports say of an experiment besides the experiment itself: where it
/// came from, its description, its parameters as given with where each value comes from, the
/// overrides applied, and what was noticed before it ran. A loaded file's is
/// [`Loaded::metadata`]; an experiment built in code has [`Metadata::in_code`], or one filled
/// in by hand.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metadata {
    /// Where the experiment came from, in messages and reports: a path, `<built-in NAME>`, or
    /// a name given to one built in code.
    pub source: String,
    /// A one-line description; empty for none (its reports and figures then show its name).
    pub description: String,
    /// Every parameter, flattened, with where its value comes from: `summary.json`'s
    /// `parameters`, `derived` and `reconstructed`, and the reports' table of parameters.
    pub parameters: Vec<Parameter>,
    /// The overrides applied, as given (`learning.phi=6`).
    pub overrides: Vec<String>,
    /// Conditions that do not stop a run but a user should know of, found before it ran.
    pub warnings: Vec<String>,
}

impl Metadata {
    /// The metadata of an experiment built in code, called `source` in messages and reports:
    /// no description, no parameters of a file, no overrides, and the warnings of its check
    /// ([`Experiment::warnings_with`] of the `integration` [`Experiment::check`] returned).
    pub fn in_code(
        source: impl Into<String>,
        experiment: &Experiment,
        integration: &taskilc::sim::step_size::Integration,
    ) -> Self {
        Metadata {
            source: source.into(),
            warnings: experiment.warnings_with(integration),
            ..Metadata::default()
        }
    }

    /// The title of the experiment's reports and the second line of its figures' headings:
    /// the description, or `name` (the experiment's) when there is none.
    pub fn title(&self, name: &str) -> String {
        if self.description.is_empty() {
            name.to_string()
        } else {
            self.description.clone()
        }
    }
}

/// One parameter of an experiment file, for reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Dotted path, e.g. `control.zeta1`.
    pub path: String,
    /// The value as written (TOML syntax).
    pub value: String,
    /// `"derived"`, `"reconstructed"`, `"override"` (set by an override), or `""` (as given).
    pub origin: &'static str,
}

/// Experiment text and the name it goes by in messages.
#[derive(Clone, Debug)]
pub struct Source {
    /// The TOML text.
    pub text: String,
    /// A path, or `<built-in NAME>`.
    pub name: String,
    /// Where the files it names (a URDF robot) are found.
    pub files: Files,
}

impl Source {
    /// Reads a file.
    pub fn file(path: &Path) -> Result<Self, InputError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            let why = match e.kind() {
                std::io::ErrorKind::NotFound => "no such file".to_string(),
                _ => e.to_string(),
            };
            InputError::about(
                &shown,
                "",
                format!("cannot read the experiment file: {why}"),
            )
        })?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        Ok(Self {
            text,
            name: shown,
            files: Files::Dir(dir),
        })
    }

    /// A built-in experiment by name ([`presets::all_names`]).
    pub fn preset(name: &str) -> Result<Self, InputError> {
        presets::text(name)
            .map(|text| Self {
                text: text.to_string(),
                name: presets::source_name(name),
                files: Files::BuiltIn,
            })
            .ok_or_else(|| {
                InputError::new(
                    "preset",
                    "name",
                    format!("{name:?}"),
                    format!(
                        "no such built-in experiment (there are {})",
                        presets::all_names().join(", ")
                    ),
                )
            })
    }

    /// A file if `arg` names one, else a built-in experiment of that name; the default
    /// experiment ([`presets::DEFAULT`]) for `None`.
    pub fn resolve(arg: Option<&Path>) -> Result<Self, InputError> {
        match arg {
            None => Self::preset(presets::DEFAULT),
            Some(p) if !p.exists() && presets::text(&p.to_string_lossy()).is_some() => {
                Self::preset(&p.to_string_lossy())
            }
            Some(p) => Self::file(p).map_err(|mut e| {
                if !p.exists() {
                    e.reason.push_str(&format!(
                        ", nor a built-in experiment ({})",
                        presets::all_names().join(", ")
                    ));
                }
                e
            }),
        }
    }

    /// Parses, applies `overrides`, builds and checks.
    pub fn load(&self, overrides: &[Override]) -> Result<Loaded, InputError> {
        parse_in(&self.text, &self.name, overrides, &self.files)
    }

    /// [`load`](Self::load) with overrides that give the same experiment as an earlier load's
    /// but for its learning (`learning.*`), whose [`Loaded::integration`] is `integration`:
    /// checked by [`taskilc::Experiment::check_reusing`], without the stable-step estimate and
    /// the path's reach, which the learning has no part in. Cases of a sweep over learning
    /// gains are loaded so.
    pub fn load_reusing(
        &self,
        overrides: &[Override],
        integration: taskilc::sim::step_size::Integration,
    ) -> Result<Loaded, InputError> {
        parse_checked(
            &self.text,
            &self.name,
            overrides,
            &self.files,
            Some(integration),
        )
    }
}

/// Reads and checks an experiment file, a built-in experiment's name, or the default when `None`.
pub fn load(path: Option<&Path>, overrides: &[Override]) -> Result<Loaded, InputError> {
    Source::resolve(path)?.load(overrides)
}

/// Parses and checks experiment text; `source` names it in messages.
pub fn parse(text: &str, source: &str) -> Result<Loaded, InputError> {
    parse_with(text, source, &[])
}

/// Parses experiment text, applies the overrides in order, builds and checks; files it names
/// are relative to the current folder.
pub fn parse_with(text: &str, source: &str, overrides: &[Override]) -> Result<Loaded, InputError> {
    parse_in(text, source, overrides, &Files::Dir(".".into()))
}

/// [`parse_with`], the files it names found in `files`.
pub fn parse_in(
    text: &str,
    source: &str,
    overrides: &[Override],
    files: &Files,
) -> Result<Loaded, InputError> {
    parse_checked(text, source, overrides, files, None)
}

/// [`parse_in`], checked with a `known` integration as [`Source::load_reusing`] has it.
fn parse_checked(
    text: &str,
    source: &str,
    overrides: &[Override],
    files: &Files,
    known: Option<taskilc::sim::step_size::Integration>,
) -> Result<Loaded, InputError> {
    let mut table: toml::Table =
        toml::from_str(text).map_err(|e| error::from_toml(source, &e, Some(text), None))?;
    for o in overrides {
        o.apply(&mut table).map_err(|mut e| {
            // the override that cannot be applied, in the file it applies to
            e.file = source.to_string();
            e
        })?;
    }
    let spec = read_spec(text, &table, source, overrides)?;
    let parameters = parameters(&table, &spec.provenance, overrides, source)?;
    let (experiment, integration, mut warnings, joint_names) =
        build::experiment(&spec, source, files, known)?;
    warnings.extend(experiment.warnings_with(&integration));
    Ok(Loaded {
        integration,
        warnings,
        experiment,
        description: spec.description.clone(),
        joint_names,
        spec,
        source: source.to_string(),
        parameters,
        overrides: overrides.iter().map(|o| o.text.clone()).collect(),
    })
}

/// The typed spec: the robot kind and the path table are read first, then the whole file as
/// the shape they select, so that serde refuses a field that shape does not have, with its line.
fn read_spec(
    text: &str,
    table: &toml::Table,
    source: &str,
    overrides: &[Override],
) -> Result<ExperimentSpec, InputError> {
    let kind = table
        .get("robot")
        .and_then(|r| r.get("kind"))
        .and_then(|k| k.as_str());
    if let Some(k) = kind
        && !["planar", "serial", "urdf", "mjcf"].contains(&k)
    {
        let mut e = InputError::new(
            source,
            "robot.kind",
            format!("{k:?}"),
            "must be \"planar\", \"serial\", \"urdf\" or \"mjcf\"",
        );
        if let Some(o) = overrides.iter().find(|o| o.path == "robot.kind") {
            e.set_by = Some(Box::new(o.text.clone()));
        } else {
            // the `kind = ...` line of the [robot] table
            e.line = text.find("[robot]").and_then(|start| {
                let rest = &text[start..];
                let at = rest.find("\nkind").map(|i| start + i + 1)?;
                Some(text[..at].matches('\n').count() + 1)
            });
        }
        return Err(e);
    }
    let paths: Vec<&str> = match table.get("motion").and_then(|m| m.as_table()) {
        Some(m) => [
            "lissajous",
            "polyline",
            "circle",
            "waypoints",
            "csv",
            "text",
            "svg",
        ]
        .into_iter()
        .filter(|k| m.contains_key(*k))
        .collect(),
        None => vec!["lissajous"], // serde reports the missing [motion]
    };
    if paths.len() > 1 {
        return Err(InputError::about(
            source,
            "motion",
            format!(
                "more than one path table ({}); keep one",
                paths
                    .iter()
                    .map(|p| format!("[motion.{p}]"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    let Some(&path) = paths.first() else {
        return Err(InputError::about(
            source,
            "motion",
            "missing the path, a [motion.lissajous], [motion.polyline], [motion.circle], [motion.waypoints], [motion.csv], [motion.text] or [motion.svg] table",
        ));
    };
    let read = Reader {
        text,
        table,
        source,
        overrides,
    };
    match kind {
        Some("serial") => read.with_robot::<SerialRobotSpec>(path),
        Some("urdf") => read.with_robot::<UrdfRobotSpec>(path),
        Some("mjcf") => read.with_robot::<MjcfRobotSpec>(path),
        _ => read.with_robot::<PlanarRobotSpec>(path),
    }
}

struct Reader<'a> {
    text: &'a str,
    table: &'a toml::Table,
    source: &'a str,
    overrides: &'a [Override],
}

impl Reader<'_> {
    /// The file as the shape of robot `R` and the path table `path`.
    fn with_robot<R>(&self, path: &str) -> Result<ExperimentSpec, InputError>
    where
        R: serde::de::DeserializeOwned + Into<RobotSpec>,
    {
        match path {
            "lissajous" => self.shape::<R, LissajousMotion>(),
            "polyline" => self.shape::<R, PolylineMotion>(),
            "waypoints" => self.shape::<R, WaypointsMotion>(),
            "csv" => self.shape::<R, CsvMotion>(),
            "text" => self.shape::<R, TextMotion>(),
            "svg" => self.shape::<R, SvgMotion>(),
            _ => self.shape::<R, CircleMotion>(),
        }
    }

    /// Deserialises the file as `FileShape<R, M>`: from the text (errors get their line) when
    /// nothing was overridden, else from the overridden table (errors in an overridden field
    /// say so).
    fn shape<R, M>(&self) -> Result<ExperimentSpec, InputError>
    where
        R: serde::de::DeserializeOwned + Into<RobotSpec>,
        M: serde::de::DeserializeOwned + Into<MotionSpec>,
    {
        let fail = |e: serde_path_to_error::Error<toml::de::Error>, text: Option<&str>| {
            let path = error::path_of(e.path());
            let path = (!path.is_empty() && path != "?").then_some(path);
            let mut err = error::from_toml(self.source, e.inner(), text, path.clone());
            if text.is_none() {
                let p = path.as_deref().unwrap_or("");
                if let Some(o) = self.overrides.iter().find(|o| o.path == p) {
                    err.value = taskilc::error::cut(&o.value_text);
                }
                if let Some(o) = self
                    .overrides
                    .iter()
                    .find(|o| p.starts_with(&o.path) || o.path.starts_with(p))
                {
                    err.set_by = Some(Box::new(o.text.clone()));
                }
            }
            err
        };
        let from_text = || -> Result<FileShape<R, M>, InputError> {
            let de = toml::Deserializer::parse(self.text)
                .map_err(|e| error::from_toml(self.source, &e, Some(self.text), None))?;
            serde_path_to_error::deserialize(de).map_err(|e| fail(e, Some(self.text)))
        };
        let file: FileShape<R, M> = if self.overrides.is_empty() {
            from_text()?
        } else {
            serde_path_to_error::deserialize(toml::Value::Table(self.table.clone())).map_err(
                |e| {
                    let err = fail(e, None);
                    // an error the overrides did not bring: the file's own, with its line
                    match from_text() {
                        Err(own) if own.path == err.path && err.set_by.is_none() => own,
                        _ => err,
                    }
                },
            )?
        };
        Ok(file.into())
    }
}

/// Flattens a TOML table into dotted paths and values.
fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, String)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(t) => flatten(&path, t, out),
            v => out.push((path, v.to_string())),
        }
    }
}

/// Every parameter with its origin; a provenance entry that names no parameter is refused.
fn parameters(
    table: &toml::Table,
    prov: &ProvenanceSpec,
    overrides: &[Override],
    source: &str,
) -> Result<Vec<Parameter>, InputError> {
    let mut flat = Vec::new();
    flatten("", table, &mut flat);
    flat.retain(|(p, _)| !p.starts_with("provenance.") && p != "name" && p != "description");
    for (entries, field) in [
        (&prov.derived, "provenance.derived"),
        (&prov.reconstructed, "provenance.reconstructed"),
    ] {
        for (i, p) in entries.iter().enumerate() {
            if !flat.iter().any(|(q, _)| q == p) {
                return Err(InputError::new(
                    source,
                    format!("{field}[{}]", i + 1),
                    format!("{p:?}"),
                    "names no parameter of this file",
                ));
            }
        }
    }
    let overridden = |path: &str| {
        overrides.iter().any(|o| {
            let top = o.path.split('[').next().unwrap_or(&o.path);
            top == path || top.starts_with(&format!("{path}."))
        })
    };
    Ok(flat
        .into_iter()
        .map(|(path, value)| {
            let origin = if overridden(&path) {
                "override"
            } else if prov.reconstructed.contains(&path) {
                "reconstructed"
            } else if prov.derived.contains(&path) {
                "derived"
            } else {
                ""
            };
            Parameter {
                path,
                value,
                origin,
            }
        })
        .collect())
}

/// A built-in experiment, parsed, built and checked.
pub fn preset(name: &str) -> Result<Loaded, InputError> {
    Source::preset(name)?.load(&[])
}

/// Every built-in experiment, in the paper's order.
pub fn all_presets() -> Vec<Loaded> {
    presets::NAMES
        .iter()
        .map(|n| preset(n).expect("the built-in experiments are valid"))
        .collect()
}
