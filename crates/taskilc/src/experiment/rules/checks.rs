//! The small checks every rule is made of: a value positive, zero or more, finite, at most a
//! limit, below the Nyquist frequency, one per joint; angles shown in degrees.

use crate::error::{ExperimentError, list};

pub(super) fn positive(path: &str, value: f64) -> Result<(), ExperimentError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ExperimentError::new(path, value, "must be positive"))
    }
}

pub(super) fn non_negative(path: &str, value: f64) -> Result<(), ExperimentError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ExperimentError::new(
            path,
            value,
            "must be zero or positive",
        ))
    }
}

pub(super) fn finite(path: &str, value: f64) -> Result<(), ExperimentError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ExperimentError::new(path, value, "must be finite"))
    }
}

/// One entry per joint of `path`, each non-negative and finite.
pub(super) fn per_joint(
    path: &str,
    values: &[f64],
    n: usize,
    rule: fn(&str, f64) -> Result<(), ExperimentError>,
) -> Result<(), ExperimentError> {
    if values.len() != n {
        return Err(ExperimentError::new(
            path,
            list(values),
            format!("has {} entries, the robot has {n} joints", values.len()),
        ));
    }
    for (i, &v) in values.iter().enumerate() {
        rule(&format!("{path}[{}]", i + 1), v)?;
    }
    Ok(())
}

pub(super) fn at_most(path: &str, value: f64, limit: f64) -> Result<(), ExperimentError> {
    if value > limit {
        return Err(ExperimentError::new(
            path,
            value,
            format!("must be at most {limit}: beyond, the posture is no longer the experiment's"),
        ));
    }
    Ok(())
}

/// A frequency of a signal sampled at `2 nyquist` Hz must be below `nyquist`.
pub(super) fn below_nyquist(path: &str, f: f64, nyquist: f64) -> Result<(), ExperimentError> {
    if f >= nyquist {
        return Err(ExperimentError::new(
            path,
            f,
            format!(
                "must be below the Nyquist frequency {nyquist} Hz of the {} Hz samples it filters",
                2.0 * nyquist
            ),
        ));
    }
    Ok(())
}

pub(super) fn degrees(q: &[f64]) -> Vec<f64> {
    q.iter().map(|q| q.to_degrees()).collect()
}
