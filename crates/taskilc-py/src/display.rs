//! The notebook displays' bridge: the HTML of an object is written in Python
//! (`taskilc._display`), where HTML is easiest to write and to read.

use pyo3::prelude::*;

/// The notebook display of `obj`: the HTML the function `name` of `taskilc._display` makes of
/// it (written in Python, where HTML is easiest to write and to read).
pub fn html(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<String> {
    py.import("taskilc._display")?
        .call_method1(name, (obj,))?
        .extract()
}
