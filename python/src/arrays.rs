//! numpy arrays in and out: dtype, shape and finiteness checks that name the argument.

use numpy::{
    Element, PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A floating-point array read as contiguous f64, with its original shape.
pub(crate) struct FloatArray {
    /// Values, C order.
    pub data: Vec<f64>,
    /// The array's shape.
    pub shape: Vec<usize>,
    /// The dtype's rounding, for the judge's value slack (float16, float32 or float64).
    pub sample_type: camsim::io::SampleType,
}

/// Read `obj` (argument `name`) as a float array. `expected` describes the wanted shape for the
/// messages, e.g. "of shape (n, 2)". Non-arrays raise `TypeError`; other dtypes `ValueError`.
pub(crate) fn float_array(
    name: &str,
    obj: &Bound<'_, PyAny>,
    expected: &str,
) -> PyResult<FloatArray> {
    let py = obj.py();
    let arr = obj.cast::<PyUntypedArray>().map_err(|_| {
        let ty = obj
            .get_type()
            .name()
            .map_or_else(|_| "?".to_owned(), |n| n.to_string());
        PyTypeError::new_err(format!(
            "{name} must be a numpy.ndarray {expected}, got {ty} (use numpy.asarray)"
        ))
    })?;
    let dtype = arr.dtype();
    let dtype_name = dtype.str()?.to_string();
    if dtype.kind() != b'f' || !matches!(dtype.itemsize(), 2 | 4 | 8) {
        return Err(PyValueError::new_err(format!(
            "{name} must have dtype float16, float32 or float64, got {dtype_name}"
        )));
    }
    let shape = arr.shape().to_vec();
    let np = py.import("numpy")?;
    let contiguous = np.call_method1("ascontiguousarray", (arr, "float64"))?;
    let typed = contiguous.cast::<PyArrayDyn<f64>>()?;
    let data = typed.readonly().as_slice()?.to_vec();
    let sample_type = match dtype.itemsize() {
        2 => camsim::io::SampleType::F16,
        4 => camsim::io::SampleType::F32,
        _ => camsim::io::SampleType::F64,
    };
    Ok(FloatArray {
        data,
        shape,
        sample_type,
    })
}

impl FloatArray {
    /// Refuse NaN and ±∞, naming the first offending element by its index.
    pub fn require_finite(&self, name: &str) -> PyResult<()> {
        match self.data.iter().position(|x| !x.is_finite()) {
            None => Ok(()),
            Some(flat) => {
                let mut index = Vec::with_capacity(self.shape.len());
                let mut rest = flat;
                for d in self.shape.iter().rev() {
                    index.push(rest % d.max(&1));
                    rest /= d.max(&1);
                }
                index.reverse();
                let idx: Vec<String> = index.iter().map(usize::to_string).collect();
                Err(PyValueError::new_err(format!(
                    "{name} must be finite, got {} at index ({})",
                    self.data[flat],
                    idx.join(", ")
                )))
            }
        }
    }
}

/// A flat vector as a numpy array of `shape`.
pub(crate) fn to_numpy<'py, T: Element>(
    py: Python<'py>,
    data: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, data);
    Ok(flat.reshape(shape)?.into_any())
}
