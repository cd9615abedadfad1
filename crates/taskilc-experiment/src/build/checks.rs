//! The small checks the builders share: finite lists, and why a value is refused.

use crate::error::InputError;

/// Refuses the first non-finite entry of `values`, at `field[i]` (from 1).
pub(super) fn finite(source: &str, field: &str, values: &[f64]) -> Result<(), InputError> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(InputError::new(
            source,
            format!("{field}[{}]", i + 1),
            values[i],
            "must be finite",
        )),
        None => Ok(()),
    }
}

/// Why a value that must be positive was refused: not finite, or not positive.
pub(super) fn positive_reason(value: f64) -> &'static str {
    if value.is_finite() {
        "must be positive"
    } else {
        "must be finite"
    }
}
