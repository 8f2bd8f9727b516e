use pyo3::prelude::*;

#[pymodule]
mod _native {
    use numpy::{PyArray1, PyArrayMethods};
    use pyo3::prelude::*;

    #[pyfunction]
    fn hello<'py>(py: Python<'py>, n: usize) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, vec![1.0; n])
    }
    #[pyfunction]
    fn s(a: numpy::PyReadonlyArray1<'_, f64>) -> f64 {
        a.as_array().sum()
    }
}
