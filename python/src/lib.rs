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
mod lens_system;
mod project;
mod samples;
mod scene;
mod sequential;

use pyo3::create_exception;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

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

/// The entry point a test armed to panic once ([`_arm_panic_for_test`]); `ANY_ARMED` keeps the
/// unarmed path to one relaxed load.
static ARMED: Mutex<Option<String>> = Mutex::new(None);
static ANY_ARMED: AtomicBool = AtomicBool::new(false);

/// Every entry point [`entry`] names, in the order of the modules: the Python test arms each
/// in turn and checks that the module exposes no public callable outside this list.
pub(crate) const ENTRY_POINTS: &[&str] = &[
    "ThinLens.__new__",
    "lens_info",
    "ThinLens.focal_length_mm",
    "ThinLens.f_number",
    "ThinLens.aperture_diameter_mm",
    "ThinLens.focus_distance_m",
    "ThinLens.image_distance_mm",
    "ThinLens.magnification",
    "ThinLens.coc_diameter_mm",
    "ThinLens.signed_coc_mm",
    "ThinLens.hyperfocal_m",
    "ThinLens.dof_limits_m",
    "ThinLens.to_dict",
    "coc",
    "sample_aperture",
    "acceptance_rate",
    "check_samples",
    "sample_shutter",
    "check_shutter_samples",
    "Scene.from_json",
    "Scene.from_dict",
    "Scene.resolution_px",
    "Scene.is_layered",
    "Scene.to_json",
    "Scene.to_dict",
    "load_scene",
    "export_mitsuba",
    "render",
    "Expected.mean",
    "Expected.variance_1spp",
    "Expected.central4_1spp",
    "Expected.tolerance",
    "Expected.unconverged_pixels",
    "Expected.resolution_px",
    "Expected.to_dict",
    "oracle",
    "check_image",
    "check_replicates",
    "diagnose",
    "SequentialJudge.__new__",
    "SequentialJudge.update",
    "SequentialJudge.spp",
    "compare",
    "read_exr",
    "project",
];

/// Panic if a test armed `name` (then disarm): run inside the unwind guard, so the panic takes
/// the same path a real bug in the entry point would.
fn panic_if_armed(name: &str) {
    if !ANY_ARMED.load(Ordering::Relaxed) {
        return;
    }
    let mut armed = ARMED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if armed.as_deref() == Some(name) {
        *armed = None;
        ANY_ARMED.store(false, Ordering::Relaxed);
        drop(armed);
        panic!("deliberate panic in {name} (camsim._native._arm_panic_for_test)");
    }
}

/// The body of the Python entry point `name`: a panic in it becomes [`InternalError`] (PyO3's
/// own `PanicException` is a `BaseException`, which `except Exception` misses).
pub(crate) fn entry<T>(name: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    guarded(|| {
        panic_if_armed(name);
        f()
    })
}

/// Make the next call of entry point `name` panic inside its guard (tests only).
#[pyfunction]
fn _arm_panic_for_test(name: String) -> PyResult<()> {
    if !ENTRY_POINTS.contains(&name.as_str()) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "no entry point {name:?}"
        )));
    }
    *ARMED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(name);
    ANY_ARMED.store(true, Ordering::Relaxed);
    Ok(())
}

/// The names [`entry`] guards.
#[pyfunction]
fn _entry_points() -> Vec<&'static str> {
    ENTRY_POINTS.to_vec()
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
    m.add_function(wrap_pyfunction!(_arm_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(_entry_points, m)?)?;
    lens::register(m)?;
    lens_system::register(m)?;
    samples::register(m)?;
    scene::register(m)?;
    image::register(m)?;
    project::register(m)?;
    sequential::register(m)?;
    Ok(())
}
