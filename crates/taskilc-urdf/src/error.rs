//! A refused URDF file: the file, the element, the value, what is wrong.

/// Why a URDF file could not be made into a robot: the file, the element (`joint "elbow"`,
/// `link "forearm"`, or empty for the whole file), the value and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.line())]
pub struct UrdfError {
    /// The URDF file, as the user named it.
    pub file: String,
    /// The element: `joint "NAME"`, `link "NAME"`, or empty.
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
        UrdfError {
            file: file.to_string(),
            element: element.into(),
            value,
            reason: reason.into(),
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
