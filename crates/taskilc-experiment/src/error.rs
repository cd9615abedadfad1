//! A refused experiment: which file, which field, which value, why, and where in the file.

/// The file an override that cannot be read is refused in: a front end names it its own way
/// ([`InputError::line_naming_overrides`]).
pub const OVERRIDE_SOURCE: &str = "<override>";

/// A refused experiment file (or override): one line naming the file, the field path as a person
/// reads it in the file (list positions count from 1, as joints are numbered), the value and the
/// reason, with the line when it is known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.line_text())]
pub struct InputError {
    /// The file, `<built-in NAME>`, or `<override>` for an override that cannot be read.
    pub file: String,
    /// Field path, e.g. `robot.joints[2].inertia_kgm2`; empty for a syntax error.
    pub path: String,
    /// The refused value as text, or empty.
    pub value: String,
    /// What is wrong.
    pub reason: String,
    /// Line in the file, when known.
    pub line: Option<usize>,
    /// The override that set the refused value, as given (`learning.phi=6`); `None` for a value
    /// as the file has it. Boxed, to keep the error small.
    pub set_by: Option<Box<String>>,
}

impl InputError {
    /// A refusal of `path = value` in `source`.
    pub fn new(
        source: &str,
        path: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            file: source.to_string(),
            path: path.into(),
            value: taskilc::error::cut(&value.to_string()),
            reason: reason.into(),
            line: None,
            set_by: None,
        }
    }

    /// A refusal about a field or table with no single value.
    pub fn about(source: &str, path: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::new(source, path, "", reason)
    }

    /// The core's refusal of a built experiment, in `source`.
    pub fn from_core(source: &str, e: impl Into<taskilc::ExperimentError>) -> Self {
        let e: taskilc::ExperimentError = e.into();
        Self {
            file: source.to_string(),
            path: e.path,
            value: taskilc::error::cut_long(&e.value),
            reason: e.reason,
            line: None,
            set_by: None,
        }
    }

    /// The line as a front end shows it, naming overrides as it takes them: `flag` (the command
    /// line's `--set`) as the file of an override that cannot be read, and in "(set by `flag`
    /// `learning.phi=6`)". [`Display`](std::fmt::Display) gives the line in this crate's terms.
    pub fn line_naming_overrides(&self, flag: &str) -> String {
        self.line_with(Some(flag))
    }

    fn line_text(&self) -> String {
        self.line_with(None)
    }

    /// The line, overrides named by `flag`, else as `<override>` and "the override". Every
    /// piece of input it echoes (the file, the path, the value, the override, a text the reason
    /// quotes) is on one line, control characters escaped (`\u{1b}`), and cut at a readable
    /// length saying how long it was ([`taskilc::error::shown`]).
    fn line_with(&self, flag: Option<&str>) -> String {
        use taskilc::error::{shown, shown_reason};
        let file = match flag {
            Some(flag) if self.file == OVERRIDE_SOURCE => flag,
            _ => self.file.as_str(),
        };
        let mut out = format!("{}: ", shown(file));
        if !self.path.is_empty() {
            out.push_str(&shown(&self.path));
            if !self.value.is_empty() {
                out.push_str(" = ");
                out.push_str(&shown(&self.value));
            }
            out.push_str(": ");
        }
        out.push_str(&shown_reason(&self.reason));
        if let Some(o) = &self.set_by {
            let by = flag.unwrap_or("the override");
            out.push_str(&format!(" (set by {by} {})", shown(o)));
        }
        if let Some(l) = self.line {
            out.push_str(&format!(" (line {l})"));
        }
        out
    }
}

/// A field path from serde's, with list positions counted from 1.
pub(crate) fn path_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Seq { index } => out.push_str(&format!("[{}]", index + 1)),
            Segment::Map { key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Enum { variant } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(variant);
            }
            Segment::Unknown => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push('?');
            }
        }
    }
    out
}

/// One line from a TOML error at `path` (if known): the offending text as value, the message,
/// the line (a syntax error at the end of the file gets the last line).
pub(crate) fn from_toml(
    source: &str,
    e: &toml::de::Error,
    text: Option<&str>,
    path: Option<String>,
) -> InputError {
    let msg = e.message().trim().replace('\n', " ");
    let (mut value, mut line) = (String::new(), None);
    if let (Some(span), Some(text)) = (e.span(), text) {
        let start = span.start.min(text.len());
        line = Some(text[..start].matches('\n').count() + 1);
        if span.end <= text.len() {
            let snippet = text[span.clone()].trim();
            let is_value_error =
                !msg.starts_with("missing field") && !msg.starts_with("unknown field");
            if is_value_error && path.is_some() && !snippet.contains('\n') {
                value = snippet.to_string();
            }
        }
        if start == text.len() && text.ends_with('\n') {
            // the end of the file: the last line that has text
            line = Some(text.trim_end().matches('\n').count() + 1);
        }
    }
    let mut err = InputError::new(source, path.unwrap_or_default(), value, msg);
    err.line = line;
    err
}
