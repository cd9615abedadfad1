//! Arrays from Python arguments: any sequence or numpy array of real numbers, converted to
//! float64, its shape checked, a refusal an ExperimentError naming the argument.

use crate::errors;
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;

/// The argument as a float64 array of any shape: (its shape, its values in C order).
fn float_array(
    py: Python<'_>,
    source: &str,
    name: &str,
    obj: &Bound<'_, PyAny>,
) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let refuse = |why: String| {
        let shown = shown(obj);
        errors::argument(py, source, taskilc::ExperimentError::new(name, shown, why))
    };
    let numpy = py.import("numpy")?;
    let is_complex = numpy
        .call_method1("iscomplexobj", (obj,))
        .and_then(|b| b.extract::<bool>())
        .unwrap_or(false);
    if is_complex {
        return Err(refuse("must be real numbers, not complex".into()));
    }
    if obj.is_none() {
        return Err(refuse("is not an array of numbers".into()));
    }
    // asarray keeps a 0-d array 0-d (ascontiguousarray would make it 1-d)
    let array = numpy
        .call_method1("asarray", (obj, "float64"))
        .and_then(|a| {
            numpy
                .call_method1("ascontiguousarray", (&a,))
                .map(|c| (a, c))
        })
        .map(|(a, c)| {
            let shape: Vec<usize> = a
                .getattr("shape")
                .and_then(|s| s.extract())
                .unwrap_or_default();
            (shape, c)
        });
    let (shape, array) = array.map_err(|e| refuse(format!("is not an array of numbers ({e})")))?;
    let array = array
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| refuse("is not an array of numbers".into()))?;
    let values = array.to_vec().map_err(|e| refuse(e.to_string()))?;
    Ok((shape, values))
}

/// A 1-D array (of `n` numbers, said in the refusal; the length is checked by the caller).
pub fn vector(
    py: Python<'_>,
    source: &str,
    name: &str,
    obj: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<Vec<f64>> {
    let (shape, values) = float_array(py, source, name, obj)?;
    if shape.len() != 1 {
        return Err(errors::argument(
            py,
            source,
            taskilc::ExperimentError::new(
                name,
                shown(obj),
                format!("must be a 1-D array of {n} numbers, not of shape {shape:?}"),
            ),
        ));
    }
    Ok(values)
}

/// A 2-D array of shape (`rows`, `cols`).
pub fn matrix(
    py: Python<'_>,
    source: &str,
    name: &str,
    obj: &Bound<'_, PyAny>,
    (rows, cols): (usize, usize),
    what: &str,
) -> PyResult<Vec<f64>> {
    let (shape, values) = float_array(py, source, name, obj)?;
    if shape != [rows, cols] {
        return Err(errors::argument(
            py,
            source,
            taskilc::ExperimentError::new(
                name,
                format!("an array of shape {shape:?}"),
                format!("must have shape ({rows}, {cols}): {what}"),
            ),
        ));
    }
    Ok(values)
}

/// The argument's repr on one line (the core cuts a long one).
fn shown(obj: &Bound<'_, PyAny>) -> String {
    let repr = obj
        .repr()
        .map_or_else(|_| "?".to_string(), |r| r.to_string());
    repr.split_whitespace().collect::<Vec<_>>().join(" ")
}
