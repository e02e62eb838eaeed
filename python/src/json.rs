//! JSON documents of the library (summaries, reports) as Python objects, through Python's own
//! `json` module, so a dict equals what `json.load` reads from the CLI's file.

use pyo3::prelude::*;

/// `value` as Python objects (dicts, lists, floats, ints, strings, None).
pub fn to_python<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    from_text(py, &value.to_string())
}

/// JSON text as Python objects.
pub fn from_text<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}
