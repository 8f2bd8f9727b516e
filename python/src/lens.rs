//! `camsim.ThinLens` and `camsim.coc`: the thin-lens formulas with the CLI's names and units.

use crate::convert::{positive, to_py, value_error};
use crate::entry;
use camsim::optics::{Framing, ThinLens as Lens, coc_report};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A thin lens: `ThinLens(focal_length_mm=, f_number= | aperture_diameter_mm=, focus_distance_m=)`.
///
/// `focal_length_mm` > 0; exactly one of `f_number` > 0 or `aperture_diameter_mm` > 0;
/// `focus_distance_m` > the focal length (metres, from the lens plane). Depths are metres along
/// the optical axis; CoC diameters are millimetres on the sensor (papers/thin-lens-coc.md).
#[pyclass(name = "ThinLens", module = "camsim", frozen)]
pub struct ThinLens {
    lens: Lens,
}

fn lens_error(e: camsim::optics::ThinLensError) -> PyErr {
    value_error(e.to_string())
}

/// The default acceptable-sharpness CoC, millimetres (the CLI's `--coc-limit-mm` default).
const DEFAULT_COC_LIMIT_MM: f64 = 0.03;

#[pymethods]
impl ThinLens {
    #[new]
    #[pyo3(signature = (*, focal_length_mm, focus_distance_m, f_number=None, aperture_diameter_mm=None))]
    fn new(
        focal_length_mm: f64,
        focus_distance_m: f64,
        f_number: Option<f64>,
        aperture_diameter_mm: Option<f64>,
    ) -> PyResult<Self> {
        entry("ThinLens.__new__", || {
            let f_m = positive("focal_length_mm", focal_length_mm)? * 1e-3;
            let s1 = positive("focus_distance_m", focus_distance_m)?;
            let a_m = match (f_number, aperture_diameter_mm) {
                (Some(n), None) => f_m / positive("f_number", n)?,
                (None, Some(a)) => positive("aperture_diameter_mm", a)? * 1e-3,
                _ => {
                    return Err(PyTypeError::new_err(
                        "ThinLens() takes exactly one of f_number or aperture_diameter_mm",
                    ));
                }
            };
            Lens::new(f_m, a_m, s1)
                .map(|lens| Self { lens })
                .map_err(lens_error)
        })
    }

    /// Focal length f, millimetres.
    #[getter]
    fn focal_length_mm(&self) -> PyResult<f64> {
        entry("ThinLens.focal_length_mm", || {
            Ok(self.lens.focal_length_m() * 1e3)
        })
    }

    /// f-number N = f/A.
    #[getter]
    fn f_number(&self) -> PyResult<f64> {
        entry("ThinLens.f_number", || Ok(self.lens.f_number()))
    }

    /// Aperture diameter A, millimetres.
    #[getter]
    fn aperture_diameter_mm(&self) -> PyResult<f64> {
        entry("ThinLens.aperture_diameter_mm", || {
            Ok(self.lens.aperture_diameter_m() * 1e3)
        })
    }

    /// Focus distance S1 from the lens plane, metres.
    #[getter]
    fn focus_distance_m(&self) -> PyResult<f64> {
        entry("ThinLens.focus_distance_m", || {
            Ok(self.lens.focus_distance_m())
        })
    }

    /// Image distance v = f·S1/(S1 − f), millimetres (lens to sensor under physical framing).
    #[getter]
    fn image_distance_mm(&self) -> PyResult<f64> {
        entry("ThinLens.image_distance_mm", || {
            Ok(self.lens.image_distance_m() * 1e3)
        })
    }

    /// Magnification v/S1 at the focus distance.
    #[getter]
    fn magnification(&self) -> PyResult<f64> {
        entry("ThinLens.magnification", || Ok(self.lens.magnification()))
    }

    /// CoC diameter on the sensor for an object at `depth_m` (> 0, metres), millimetres:
    /// |A·f·(S2 − S1)/(S2·(S1 − f))|.
    #[pyo3(signature = (depth_m))]
    fn coc_diameter_mm(&self, depth_m: f64) -> PyResult<f64> {
        entry("ThinLens.coc_diameter_mm", || {
            Ok(self.lens.coc_diameter_m(positive("depth_m", depth_m)?) * 1e3)
        })
    }

    /// Signed CoC, millimetres: + behind the focal plane, − in front.
    #[pyo3(signature = (depth_m))]
    fn signed_coc_mm(&self, depth_m: f64) -> PyResult<f64> {
        entry("ThinLens.signed_coc_mm", || {
            Ok(self.lens.signed_coc_m(positive("depth_m", depth_m)?) * 1e3)
        })
    }

    /// Hyperfocal distance for the acceptable CoC `coc_limit_mm` (> 0, default 0.03), metres.
    #[pyo3(signature = (coc_limit_mm=DEFAULT_COC_LIMIT_MM))]
    fn hyperfocal_m(&self, coc_limit_mm: f64) -> PyResult<f64> {
        entry("ThinLens.hyperfocal_m", || {
            Ok(self
                .lens
                .hyperfocal_m(positive("coc_limit_mm", coc_limit_mm)? * 1e-3))
        })
    }

    /// Depth-of-field limits (near, far) for `coc_limit_mm` (> 0, default 0.03), metres; far is
    /// `inf` at or beyond the hyperfocal distance.
    #[pyo3(signature = (coc_limit_mm=DEFAULT_COC_LIMIT_MM))]
    fn dof_limits_m(&self, coc_limit_mm: f64) -> PyResult<(f64, f64)> {
        entry("ThinLens.dof_limits_m", || {
            let c = positive("coc_limit_mm", coc_limit_mm)? * 1e-3;
            Ok((self.lens.dof_near_m(c), self.lens.dof_far_m(c)))
        })
    }

    /// The lens as a dict of its four defining quantities and v.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        entry("ThinLens.to_dict", || {
            let d = PyDict::new(py);
            d.set_item("focal_length_mm", self.focal_length_mm()?)?;
            d.set_item("f_number", self.f_number()?)?;
            d.set_item("aperture_diameter_mm", self.aperture_diameter_mm()?)?;
            d.set_item("focus_distance_m", self.focus_distance_m()?)?;
            d.set_item("image_distance_mm", self.image_distance_mm()?)?;
            Ok(d)
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "camsim.ThinLens(focal_length_mm={:?}, f_number={:?}, focus_distance_m={:?})",
            self.lens.focal_length_m() * 1e3,
            self.lens.f_number(),
            self.lens.focus_distance_m()
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.lens == other.lens
    }
}

/// `camsim coc --json` as a dict (the same keys): the CoC, depth of field and framing of one lens
/// at one depth.
///
/// `focal_length_mm` > 0; `f_number` > 0; `focus_distance_m` > focal length (metres, from the lens
/// plane); `depth_m` > 0 (metres, along the optical axis); `sensor_width_mm` > 0 (default 36);
/// `width_px` ≥ 1 (default 1920); `coc_limit_mm` > 0 (acceptable CoC for hyperfocal and DoF
/// limits, default 0.03); `framing` `"physical"` (sensor at v, default) or `"focal-length"`
/// (sensor at f: Mitsuba 3, pbrt-v4, Cycles). `dof_far_m` is None beyond the hyperfocal distance.
/// `focus_m` is an alias of `focus_distance_m`.
#[pyfunction]
#[pyo3(signature = (*, focal_length_mm, f_number, focus_distance_m=None, depth_m, sensor_width_mm=36.0, width_px=1920, coc_limit_mm=DEFAULT_COC_LIMIT_MM, framing="physical", focus_m=None))]
#[allow(clippy::too_many_arguments)]
fn coc<'py>(
    py: Python<'py>,
    focal_length_mm: f64,
    f_number: f64,
    focus_distance_m: Option<f64>,
    depth_m: f64,
    sensor_width_mm: f64,
    width_px: u32,
    coc_limit_mm: f64,
    framing: &str,
    focus_m: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    entry("coc", || {
        // `focus_m` is the spelling of the package's published contract; the CLI's flag is now
        // `--focus-distance-m`. Both are accepted, one at a time.
        let s1 = match (focus_distance_m, focus_m) {
            (Some(_), Some(_)) => {
                return Err(PyTypeError::new_err(
                    "give focus_distance_m or its alias focus_m, not both",
                ));
            }
            (s1, alias) => s1.or(alias),
        };
        let Some(s1) = s1 else {
            return Err(PyTypeError::new_err(
                "coc() missing required keyword argument: 'focus_distance_m'",
            ));
        };
        let f_mm = positive("focal_length_mm", focal_length_mm)?;
        let n = positive("f_number", f_number)?;
        let s1 = positive("focus_distance_m", s1)?;
        let s2 = positive("depth_m", depth_m)?;
        let w_mm = positive("sensor_width_mm", sensor_width_mm)?;
        let c_mm = positive("coc_limit_mm", coc_limit_mm)?;
        if width_px == 0 {
            return Err(value_error("width_px must be an integer ≥ 1, got 0"));
        }
        let framing = match framing {
            "physical" => Framing::Physical,
            "focal-length" | "focal_length" => Framing::FocalLength,
            other => {
                return Err(value_error(format!(
                    "framing must be \"physical\" or \"focal-length\", got {other:?}"
                )));
            }
        };
        if s1 <= f_mm * 1e-3 {
            return Err(value_error(format!(
                "focus_distance_m must exceed the focal length ({} m), got {s1}",
                f_mm * 1e-3
            )));
        }
        let lens = Lens::from_f_number(f_mm * 1e-3, n, s1).map_err(lens_error)?;
        let report = coc_report(&lens, s2, w_mm * 1e-3, width_px, c_mm * 1e-3, framing);
        to_py(py, &report)
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ThinLens>()?;
    m.add_function(wrap_pyfunction!(coc, m)?)?;
    Ok(())
}
