//! `camsim._native`: the Python bindings of camsim (PyO3 + rust-numpy).
//!
//! Every function here is a thin adapter: it checks its arguments with the CLI's names, units and
//! wording, calls the same library code as the `camsim` command line, and returns plain Python
//! values (dicts, tuples, numpy arrays) that `python/camsim/__init__.py` wraps in result classes.
//! Long computations run without the GIL ([`compute`]); a Rust panic becomes
//! `camsim.InternalError`, never an abort.

mod arrays;
mod convert;
mod image;
mod lens;
mod samples;
mod scene;

use pyo3::create_exception;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

create_exception!(
    _native,
    InternalError,
    PyRuntimeError,
    "A bug in camsim: Rust code panicked. The message says where; please report it."
);

/// The panic payload as text.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_owned())
}

fn internal_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    InternalError::new_err(format!(
        "camsim internal error (Rust panic): {}",
        panic_message(payload.as_ref())
    ))
}

/// Run `f` with the GIL released (other Python threads run meanwhile), turning a panic into
/// [`InternalError`].
pub(crate) fn compute<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(internal_error)
}

/// Run `f` (which needs the GIL), turning a panic into [`InternalError`].
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| Err(internal_error(p)))
}

/// Panics on purpose, inside [`compute`]: the test that no panic crosses the FFI boundary.
#[pyfunction]
fn _panic_for_test(py: Python<'_>) -> PyResult<()> {
    compute(py, || {
        panic!("deliberate panic (camsim._native._panic_for_test)")
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    lens::register(m)?;
    samples::register(m)?;
    scene::register(m)?;
    image::register(m)?;
    Ok(())
}
