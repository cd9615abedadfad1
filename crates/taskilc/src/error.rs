//! Why something was refused: [`ExperimentError`] names a parameter by its path in the
//! experiment file format (`simulation.dt_s`, `robot.joints[2].mass_kg`; list positions count
//! from 1, as joints and links are numbered), its value and what it must be, so that a program
//! that builds an experiment in code and the command-line tool reading a file get the same
//! message. [`cut`] and [`list`] word the values; [`shown`], [`shown_reason`] and
//! [`one_line`] are how every front end echoes a piece of input: on one line, control
//! characters escaped, cut at a readable length saying how long it was.

/// Longest value text shown in a refusal (characters); longer values are cut.
const MAX_VALUE_CHARS: usize = 80;

/// Longest piece of input echoed whole in a message (characters): a longer file name, field
/// path, value or quoted text is [`cut`] to 80 characters saying its length.
pub const LONG_CHARS: usize = 200;

/// Longest reason shown whole (characters), once the long texts it quotes are cut.
const MAX_REASON_CHARS: usize = 2000;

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

    /// `path = value: reason`, or `path: reason` without a value; each piece [`shown`] (the
    /// reason by [`shown_reason`]).
    pub fn line(&self) -> String {
        let (path, reason) = (shown(&self.path), shown_reason(&self.reason));
        if self.value.is_empty() {
            format!("{path}: {reason}")
        } else {
            format!("{path} = {}: {reason}", shown(&self.value))
        }
    }
}

/// `text`, cut to 80 characters with an ellipsis, for values shown in refusals; a value longer
/// than [`LONG_CHARS`] also says how long it was, within the 80: its first 57 characters and
/// `… (1048576 characters)`. Cut on a character boundary.
pub fn cut(text: &str) -> String {
    // at most MAX_VALUE_CHARS + 1 characters counted unless the text is that long
    if text.len() <= MAX_VALUE_CHARS || text.chars().nth(MAX_VALUE_CHARS).is_none() {
        return text.to_string();
    }
    let n = text.chars().count();
    // the length said within the 80 characters
    let told = if n > LONG_CHARS {
        format!(" ({n} characters)")
    } else {
        String::new()
    };
    let head: String = text
        .chars()
        .take(MAX_VALUE_CHARS - 1 - told.chars().count())
        .collect();
    format!("{head}…{told}")
}

/// `text` whole if at most [`LONG_CHARS`] characters, else [`cut`] with its length.
pub fn cut_long(text: &str) -> String {
    if text.len() <= LONG_CHARS || text.chars().nth(LONG_CHARS).is_none() {
        text.to_string()
    } else {
        cut(text)
    }
}

/// A piece of input as a message echoes it (a file name, a field path, a value, a column's
/// name): [`cut_long`], then [`one_line`].
pub fn shown(text: &str) -> String {
    one_line(&cut_long(text))
}

/// A reason as a message shows it: each text it quotes (between backticks or double quotes,
/// as serde and TOML quote the input) longer than [`LONG_CHARS`] cut with its length, the
/// whole cut if still longer than 2000 characters, then [`one_line`].
pub fn shown_reason(text: &str) -> String {
    if text.len() <= LONG_CHARS {
        return one_line(text);
    }
    let mut out = String::with_capacity(text.len().min(4 * MAX_REASON_CHARS));
    let mut rest = text;
    while let Some(open) = rest.find(['`', '"']) {
        let quote = rest.as_bytes()[open];
        out.push_str(&rest[..=open]);
        let body = &rest[open + 1..];
        let Some(end) = closing(body, quote) else {
            out.push_str(body);
            rest = "";
            break;
        };
        out.push_str(&cut_long(&body[..end]));
        out.push(quote as char);
        rest = &body[end + 1..];
    }
    out.push_str(rest);
    if out.len() > MAX_REASON_CHARS && out.chars().nth(MAX_REASON_CHARS).is_some() {
        let n = out.chars().count();
        let head: String = out.chars().take(MAX_REASON_CHARS).collect();
        out = format!("{head}… ({n} characters)");
    }
    one_line(&out)
}

/// Where the quote `quote` closes in `body` (a double quote escaped by a backslash, as Rust's
/// `{:?}` writes it, does not close it).
fn closing(body: &str, quote: u8) -> Option<usize> {
    let bytes = body.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'\\' if quote == b'"' => i += 2,
            b if b == quote => return Some(i),
            _ => i += 1,
        }
    }
    None
}

/// `text` on one line: every control character (a line break, a tab, an escape, C0 and C1
/// codes, DEL) and the Unicode line and paragraph separators written as Rust escapes (`\n`,
/// `\u{1b}`), the rest as it is.
pub fn one_line(text: &str) -> String {
    let breaks = |c: char| c.is_control() || c == '\u{2028}' || c == '\u{2029}';
    if !text.chars().any(breaks) {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if breaks(c) {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A list of numbers as the experiment file writes it, `[a, b, c]`.
pub fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", items.join(", "))
}
