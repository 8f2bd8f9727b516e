//! `camsim.lens_info`: a lens file's first-order numbers, the same request and keys as
//! `camsim lens info --json`.

use crate::convert::{param_error, to_py, value_error};
use crate::{compute, entry};
use camsim::ops::{LensInfo, LensInfoError};
use pyo3::prelude::*;

/// `camsim lens info LENS --json` as a dict: effective focal length `efl_mm`, `bfd_mm`,
/// `ffd_mm`, principal planes, `entrance_pupil_z_mm`/`_diameter_mm`, `exit_pupil_z_mm`/
/// `_diameter_mm`, `f_number`, `working_f_number`, `film_z_mm` (millimetres; positions from the
/// front vertex towards the film). `focus_distance_m` (metres from the front principal plane,
/// > the effective focal length; default None = infinity) sets `film_z_mm` and
/// `working_f_number`.
#[pyfunction]
#[pyo3(signature = (path, *, focus_distance_m=None))]
fn lens_info<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    focus_distance_m: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    entry("lens_info", || {
        let request = LensInfo {
            path,
            focus_distance_m,
        };
        let report = compute(py, || request.run())?.map_err(|e| match e {
            LensInfoError::Param(p) => param_error(p),
            LensInfoError::File(f) => value_error(f.to_string()),
        })?;
        to_py(py, &report)
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(lens_info, m)?)?;
    Ok(())
}
