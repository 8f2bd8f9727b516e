//! Argument checks with the CLI's wording, and JSON values as Python objects.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `name` must be finite and > 0 (the CLI's `check_positive`, with the keyword's name).
pub(crate) fn positive(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be a finite number > 0, got {value}"
        )))
    }
}

/// `name` must be finite and in `[min, max]` (the CLI's `check_range`).
pub(crate) fn in_range(name: &str, value: f64, min: f64, max: f64) -> PyResult<f64> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be a finite number in [{min}, {max}], got {value}"
        )))
    }
}

/// A request's bad field as a `ValueError`, spelled as its keyword (`rotation_deg must be ...`).
pub(crate) fn param_error(e: camsim::ops::ParamError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An optional keyword that names a value (`accumulator="f64"`), parsed by the type's `FromStr`
/// (the `camsim::ops` vocabulary): None stays None, a bad name is its `ValueError`.
pub(crate) fn named<T: std::str::FromStr<Err = camsim::ops::ParamError>>(
    name: Option<&str>,
) -> PyResult<Option<T>> {
    name.map(str::parse).transpose().map_err(param_error)
}

/// A `ValueError` with `message`.
pub(crate) fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// A JSON value as the equivalent Python object (dict, list, float, int, str, bool, None).
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, json_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// Any serialisable value as a Python object, through its JSON form.
pub(crate) fn to_py<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &v)
}
