//! What taskilc's robot refuses of a chain a reader built ([`ModelError`]), as a refusal of
//! the file naming the chain's joint and the body it moves: shared by the URDF and the MJCF
//! readers.

use crate::error::UrdfError;
use taskilc::ModelError;

/// `e` as the file's refusal: `kind` is what the file calls a moving body ("link" or "body"),
/// `bodies` the moving bodies' names base to tip (those of the joints that move them);
/// `at_joint(i, reason)` refuses the chain's joint `i`, `whole(reason)` the whole file.
pub(crate) fn robot_error(
    e: &ModelError,
    kind: &str,
    bodies: &[String],
    at_joint: impl Fn(usize, String) -> UrdfError,
    whole: impl Fn(String) -> UrdfError,
) -> UrdfError {
    let moved = |i: usize| {
        let name = bodies.get(i).map(String::as_str).unwrap_or_default();
        format!("the body it moves ({kind} {name:?} and what is fixed to it)")
    };
    let (index, reason) = match e {
        ModelError::NotPositive { index, value, .. } => (
            *index,
            format!(
                "{} has mass {value}: a moving body needs mass",
                moved(*index)
            ),
        ),
        ModelError::BadLink { index, reason } => (*index, format!("{}: {reason}", moved(*index))),
        ModelError::Negative { index, what, value } => (
            *index,
            format!("its {what} {value} must be finite and not negative"),
        ),
        other => return whole(other.to_string()),
    };
    if index < bodies.len() {
        at_joint(index, reason)
    } else {
        whole(e.to_string())
    }
}
