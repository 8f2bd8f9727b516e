//! `camsim.project`: the chief-ray film position of world points (the CLI's `camsim project`).

use crate::convert::param_error;
use crate::entry;
use crate::scene::scene_arg;
use camsim::ops::{Project, Projected};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};

/// Where each world point's chief ray lands on the film, the scene camera's distortion applied:
/// a list with one `(u, v)` tuple (continuous film pixels from the top-left corner, rows down) or
/// the string `"outside"` (behind the lens, beyond the distortion's fold, or off the image) per
/// point. `points_m`: a sequence of `(x, y, z)` world points, metres (1 to 10⁶, finite).
/// `per_channel` (default False): each item is instead a tuple of three such positions, the R, G
/// and B chief rays (`camera.chromatic`'s lateral magnification applied; three equal positions
/// without it).
#[pyfunction]
#[pyo3(signature = (scene, points_m, *, per_channel=false))]
fn project<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    points_m: Vec<[f64; 3]>,
    per_channel: bool,
) -> PyResult<Bound<'py, PyList>> {
    entry("project", || {
        let scene = scene_arg(scene)?;
        let request = Project { points_m };
        let out = crate::compute(py, || request.run(&scene.get().scene))?.map_err(param_error)?;
        let items: Vec<Bound<'py, PyAny>> = out
            .iter()
            .map(|p| {
                if per_channel {
                    let [r, g, b] = p.film_px_rgb.unwrap_or([p.film_px; 3]);
                    let t = (position(py, r)?, position(py, g)?, position(py, b)?);
                    Ok(t.into_pyobject(py)?.into_any())
                } else {
                    position(py, p.film_px)
                }
            })
            .collect::<PyResult<_>>()?;
        PyList::new(py, items)
    })
}

/// `(u, v)` or `"outside"`.
fn position(py: Python<'_>, p: Projected) -> PyResult<Bound<'_, PyAny>> {
    match p {
        Projected::Inside([u, v]) => Ok((u, v).into_pyobject(py)?.into_any()),
        Projected::Outside(_) => Ok(PyString::new(py, "outside").into_any()),
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(project, m)?)?;
    Ok(())
}
