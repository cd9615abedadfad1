//! Why something was refused: [`ExperimentError`] names a parameter by its path in the
//! experiment file format (`simulation.dt_s`, `robot.joints[2].mass_kg`; list positions count
//! from 1, as joints and links are numbered), its value and what it must be, so that a program
//! that builds an experiment in code and the command-line tool reading a file get the same
//! message. [`cut`] and [`list`] word the values.

/// Longest value text shown in a refusal (characters); longer values are cut.
const MAX_VALUE_CHARS: usize = 80;

/// Why an experiment was refused: which parameter (its path in the experiment file format),
/// its value as text (empty when the refusal is about a whole table), and what it must be.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.line())]
pub struct ExperimentError {
    /// Path of the parameter, e.g. `simulation.dt_s` or `robot.joints[2].mass_kg`.
    pub path: String,
    /// The refused value as text (cut to a readable length), or empty.
    pub value: String,
    /// What is wrong, e.g. `must be positive`.
    pub reason: String,
}

impl ExperimentError {
    /// A refusal of `path = value` for `reason`.
    pub fn new(
        path: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            path: path.into(),
            value: cut(&value.to_string()),
            reason: reason.into(),
        }
    }

    /// A refusal about a whole table or a relation, with no single value.
    pub fn about(path: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            value: String::new(),
            reason: reason.into(),
        }
    }

    /// `path = value: reason`, or `path: reason` without a value.
    pub fn line(&self) -> String {
        if self.value.is_empty() {
            format!("{}: {}", self.path, self.reason)
        } else {
            format!("{} = {}: {}", self.path, self.value, self.reason)
        }
    }
}

/// `text`, cut to 80 characters with an ellipsis, for values shown in refusals.
pub fn cut(text: &str) -> String {
    if text.chars().count() <= MAX_VALUE_CHARS {
        text.to_string()
    } else {
        let head: String = text.chars().take(MAX_VALUE_CHARS - 1).collect();
        format!("{head}…")
    }
}

/// A list of numbers as the experiment file writes it, `[a, b, c]`.
pub fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", items.join(", "))
}
