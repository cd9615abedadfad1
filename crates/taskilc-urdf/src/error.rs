//! A refused URDF or MJCF file: the file, the element, the value, what is wrong.

/// Why a URDF or MJCF file could not be made into a robot: the file, the element (`joint
/// "elbow"`, `link "forearm"`, `body "arm"/geom[1]` for an unnamed one, or empty for the whole
/// file), the value and the reason, each on one line (a control character in any of them, such
/// as a line break a value holds, is written escaped, as `\n`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.line())]
pub struct UrdfError {
    /// The file, as the user named it (for MJCF, the included file the element is in).
    pub file: String,
    /// The element: `joint "NAME"`, `link "NAME"`, `body "NAME"`, a place such as
    /// `worldbody/body[0]/joint[1]`, or empty.
    pub element: String,
    /// The offending value as text, or empty.
    pub value: String,
    /// What is wrong.
    pub reason: String,
}

impl UrdfError {
    pub(crate) fn new(
        file: &str,
        element: impl Into<String>,
        value: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        let mut value: String = value.into();
        if value.chars().count() > 80 {
            value = value.chars().take(77).collect::<String>() + "...";
        }
        // the pieces of input echoed as every front end echoes them: on one line, a long
        // file name or element cut with its length
        UrdfError {
            file: taskilc::error::shown(file),
            element: taskilc::error::shown(&element.into()),
            value: one_line(&value),
            reason: taskilc::error::shown_reason(&reason.into()),
        }
    }

    /// The one-line message.
    pub fn line(&self) -> String {
        let mut out = format!("{}: ", self.file);
        if !self.element.is_empty() {
            out.push_str(&self.element);
            if !self.value.is_empty() {
                out.push_str(" = ");
                out.push_str(&self.value);
            }
            out.push_str(": ");
        }
        out.push_str(&self.reason);
        out
    }
}

/// `text` on one line: every control character (a line break, a tab, an escape, C1 codes) and
/// the Unicode line and paragraph separators written as Rust escapes (`\n`, `\u{1b}`), the
/// rest as it is ([`taskilc::error::one_line`], shared by every front end).
pub(crate) fn one_line(text: &str) -> String {
    taskilc::error::one_line(text)
}
