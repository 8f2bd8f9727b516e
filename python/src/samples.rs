//! Aperture and shutter samplers and their judges: `sample_aperture`, `check_samples`,
//! `sample_shutter`, `check_shutter_samples` (the CLI's `sample` and `check-samples`).

use crate::arrays::{float_array, to_numpy};
use crate::convert::{count_in, in_range, to_py, value_error};
use crate::{compute, entry, guarded};
use camsim::sampling::aperture::{Aperture, ApertureShape, ApertureSpec, SamplerMethod, ShapeSpec};
use camsim::sampling::seeded::aperture_sample;
use camsim::sampling::shutter::{
    RollingShutter, Shutter, ShutterCurve, Tabulated, Trapezoid, Triangle, check_shutter_times,
};
use camsim::stats::chi2::{Chi2Config, chi2_uniform_2d};
use glam::DVec2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Largest `n` of `sample_aperture` (the CLI's `--n` bound).
const MAX_APERTURE_SAMPLES: u64 = 1_000_000_000;
/// Largest `n` of `sample_shutter`.
const MAX_SHUTTER_SAMPLES: u64 = 100_000_000;

/// The aperture keywords shared by `sample_aperture` and `check_samples` (the CLI's
/// `--shape/--blades/--rotation-deg/--roundness/--squeeze/--vertices`).
struct ShapeArgs {
    shape: String,
    blades: Option<u32>,
    rotation_deg: Option<f64>,
    roundness: Option<f64>,
    squeeze: f64,
    vertices: Option<Vec<[f64; 2]>>,
}

impl ShapeArgs {
    fn build(&self) -> PyResult<Aperture> {
        let unused = |name: &str, used: bool| {
            if used {
                Err(value_error(format!(
                    "{name} does not apply to shape={:?}",
                    self.shape
                )))
            } else {
                Ok(())
            }
        };
        let rotation_deg = self.rotation_deg.unwrap_or(0.0);
        let shape = match self.shape.as_str() {
            "circle" => {
                unused("blades", self.blades.is_some())?;
                unused("rotation_deg", self.rotation_deg.is_some())?;
                unused("roundness", self.roundness.is_some())?;
                unused("vertices", self.vertices.is_some())?;
                ShapeSpec::Circle
            }
            "polygon" => {
                unused("vertices", self.vertices.is_some())?;
                let blades = self.blades.unwrap_or(6);
                match self.roundness {
                    None => ShapeSpec::Polygon {
                        blades,
                        rotation_deg,
                    },
                    // Aperture::new checks the range (0 or [0.01, 1]).
                    Some(roundness) => ShapeSpec::Rounded {
                        blades,
                        rotation_deg,
                        roundness,
                    },
                }
            }
            "convex" => {
                unused("blades", self.blades.is_some())?;
                unused("rotation_deg", self.rotation_deg.is_some())?;
                unused("roundness", self.roundness.is_some())?;
                let vertices = self.vertices.clone().ok_or_else(|| {
                    value_error("shape=\"convex\" needs vertices=[(x1, y1), (x2, y2), ...]")
                })?;
                ShapeSpec::Convex { vertices }
            }
            other => {
                return Err(value_error(format!(
                    "shape must be \"circle\", \"polygon\" or \"convex\", got {other:?}"
                )));
            }
        };
        Aperture::new(&ApertureSpec {
            shape,
            squeeze: self.squeeze,
        })
        .map_err(|e| value_error(format!("shape={:?}: {e}", self.shape)))
    }
}

fn method_from(name: &str) -> PyResult<SamplerMethod> {
    SamplerMethod::ALL
        .into_iter()
        .find(|m| m.name() == name || m.name().replace('-', "_") == name)
        .ok_or_else(|| {
            let names: Vec<&str> = SamplerMethod::ALL.iter().map(|m| m.name()).collect();
            value_error(format!(
                "method must be one of {}, got {name:?}",
                names.join(", ")
            ))
        })
}

/// `n` seeded points from an aperture sampler (`camsim sample aperture`, bitwise the same points):
/// float64 (n, 2) in lens-plane units of unit circumradius, squeeze applied; with `return_tries`,
/// also the number of uniform pairs consumed (rejection sampling's cost).
///
/// Keywords (the CLI's flags): `shape` `"circle"`, `"polygon"` or `"convex"`; `blades` in
/// [3, 1024] (polygon, default 6); `rotation_deg` (polygon, degrees, default 0: vertex 0 on +x);
/// `roundness` 0 or in [0.01, 1] (polygon: rounded blades); `squeeze` in [0.01, 100] (anamorphic,
/// x divided by it; default 1); `vertices` [(x, y), ...] (convex, ≥ 3, strictly convex).
/// `method` `"polar"`, `"polar-linear"` (the deliberately wrong r = u, for power tests),
/// `"concentric"`, `"rejection"` or `"fan"` (default: the shape's exact sampler); `n` in
/// [1, 10⁹]; `seed` any u64 (sample i depends on (seed, i) only).
#[pyfunction]
#[pyo3(signature = (*, shape, blades=None, rotation_deg=None, roundness=None, squeeze=1.0, vertices=None, method=None, n, seed, return_tries=false))]
#[allow(clippy::too_many_arguments)]
fn sample_aperture<'py>(
    py: Python<'py>,
    shape: String,
    blades: Option<u32>,
    rotation_deg: Option<f64>,
    roundness: Option<f64>,
    squeeze: f64,
    vertices: Option<Vec<[f64; 2]>>,
    method: Option<String>,
    n: u64,
    seed: u64,
    return_tries: bool,
) -> PyResult<Bound<'py, PyAny>> {
    entry("sample_aperture", || {
        let aperture = ShapeArgs {
            shape,
            blades,
            rotation_deg,
            roundness,
            squeeze,
            vertices,
        }
        .build()?;
        let n = count_in("n", n, 1, MAX_APERTURE_SAMPLES)?;
        let method = match method {
            Some(m) => method_from(&m)?,
            None => aperture.default_method(),
        };
        let sampler = aperture
            .sampler(method)
            .map_err(|e| value_error(format!("method: {e}")))?;
        let (flat, tries) = compute(py, || {
            let mut flat = Vec::with_capacity(2 * n as usize);
            let mut tries = 0u64;
            for i in 0..n {
                let (p, t) = aperture_sample(sampler.as_ref(), seed, i);
                flat.extend([p.x, p.y]);
                tries += t;
            }
            (flat, tries)
        })?;
        let points = to_numpy(py, flat, &[n as usize, 2])?;
        if return_tries {
            Ok((points, tries).into_pyobject(py)?.into_any())
        } else {
            Ok(points)
        }
    })
}

/// Rejection sampling's acceptance rate for an aperture: its unsqueezed area over π (the unit
/// disk); `(n/2π)·sin(2π/n)` for a regular n-gon.
///
/// Keywords (the CLI's flags): `shape` `"circle"`, `"polygon"` or `"convex"`; `blades` in
/// [3, 1024] (polygon, default 6); `rotation_deg` (polygon, degrees, default 0: vertex 0 on +x);
/// `roundness` 0 or in [0.01, 1] (polygon: rounded blades); `squeeze` in [0.01, 100] (anamorphic,
/// x divided by it; default 1); `vertices` [(x, y), ...] (convex, ≥ 3, strictly convex).
#[pyfunction]
#[pyo3(signature = (*, shape, blades=None, rotation_deg=None, roundness=None, squeeze=1.0, vertices=None))]
fn acceptance_rate(
    shape: String,
    blades: Option<u32>,
    rotation_deg: Option<f64>,
    roundness: Option<f64>,
    squeeze: f64,
    vertices: Option<Vec<[f64; 2]>>,
) -> PyResult<f64> {
    entry("acceptance_rate", || {
        let aperture = ShapeArgs {
            shape,
            blades,
            rotation_deg,
            roundness,
            squeeze,
            vertices,
        }
        .build()?;
        Ok(aperture.area() * aperture.squeeze() / std::f64::consts::PI)
    })
}

/// The exact 2D χ² uniformity test of another program's aperture points (`check-samples aperture`).
#[pyfunction]
#[pyo3(signature = (points, *, shape, blades=None, rotation_deg=None, roundness=None, squeeze=1.0, vertices=None, resolution=31, alpha=1e-4, tests=1))]
#[allow(clippy::too_many_arguments)]
fn check_samples<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    shape: String,
    blades: Option<u32>,
    rotation_deg: Option<f64>,
    roundness: Option<f64>,
    squeeze: f64,
    vertices: Option<Vec<[f64; 2]>>,
    resolution: usize,
    alpha: f64,
    tests: usize,
) -> PyResult<Bound<'py, PyAny>> {
    entry("check_samples", || {
        let aperture = ShapeArgs {
            shape,
            blades,
            rotation_deg,
            roundness,
            squeeze,
            vertices,
        }
        .build()?;
        if resolution.is_multiple_of(2) || !(3..=1001).contains(&resolution) {
            return Err(value_error(format!(
                "resolution must be an odd integer in [3, 1001], got {resolution}"
            )));
        }
        let alpha = in_range("alpha", alpha, f64::MIN_POSITIVE, 0.5)?;
        if tests == 0 {
            return Err(value_error("tests must be an integer ≥ 1, got 0"));
        }
        let pts = float_array("points", points, "of shape (n, 2)")?;
        if pts.shape.len() != 2 || pts.shape[1] != 2 || pts.shape[0] == 0 {
            return Err(value_error(format!(
                "points must have shape (n, 2) with n ≥ 1, got {:?}",
                pts.shape
            )));
        }
        pts.require_finite("points")?;
        let samples: Vec<DVec2> = pts
            .data
            .chunks_exact(2)
            .map(|p| DVec2::new(p[0], p[1]))
            .collect();
        let config = Chi2Config {
            resolution,
            alpha,
            test_count: tests,
            min_expected: 5.0,
            dump_dir: None,
            label: "check-samples-aperture".into(),
        };
        let outcome = compute(py, || chi2_uniform_2d(&aperture, &samples, &config))?
            .map_err(|e| value_error(format!("points: {e}")))?;
        guarded(|| to_py(py, &outcome))
    })
}

/// The shutter keywords shared by `sample_shutter` and `check_shutter_samples`.
struct ShutterArgs {
    curve: String,
    open_s: f64,
    close_s: f64,
    peak: f64,
    rise: f64,
    fall: f64,
    values: Option<Vec<f64>>,
    readout_s: Option<f64>,
    rows: Option<u32>,
    row: Option<u32>,
}

impl ShutterArgs {
    fn build(&self) -> PyResult<Shutter> {
        let bad = |name: &str, e: &dyn std::fmt::Display| value_error(format!("{name}: {e}"));
        let curve = match self.curve.as_str() {
            "box" => ShutterCurve::Box,
            "triangle" => {
                ShutterCurve::Triangle(Triangle::new(self.peak).map_err(|e| bad("peak", &e))?)
            }
            "trapezoid" => ShutterCurve::Trapezoid(
                Trapezoid::new(self.rise, self.fall).map_err(|e| bad("rise/fall", &e))?,
            ),
            "tabulated" => ShutterCurve::Tabulated(
                Tabulated::new(self.values.clone().unwrap_or_default())
                    .map_err(|e| bad("values", &e))?,
            ),
            other => {
                return Err(value_error(format!(
                    "curve must be \"box\", \"triangle\", \"trapezoid\" or \"tabulated\", got {other:?}"
                )));
            }
        };
        let base = Shutter::new(self.open_s, self.close_s, curve)
            .map_err(|e| bad("open_s/close_s", &e))?;
        match (self.readout_s, self.rows, self.row) {
            (Some(readout_s), Some(rows), Some(row)) => {
                let rs = RollingShutter::new(base, readout_s, rows)
                    .map_err(|e| bad("readout_s/rows", &e))?;
                rs.row_shutter(row).map_err(|e| bad("row", &e))
            }
            (None, None, None) => Ok(base),
            _ => Err(value_error(
                "readout_s, rows and row go together (a rolling-shutter row): give all three or none",
            )),
        }
    }
}

/// `n` seeded shutter times, seconds: float64 (n,), bitwise the values of `camsim sample shutter`.
///
/// Keywords (the CLI's flags): `curve` `"box"` (default), `"triangle"` (`peak` in [0, 1], default
/// 0.5), `"trapezoid"` (`rise`, `fall` in [0, 1], rise + fall ≤ 1) or `"tabulated"` (`values`:
/// ≥ 2 finite values ≥ 0 on evenly spaced knots, pdf ∝ curve); `open_s` < `close_s`, seconds;
/// a rolling-shutter row: `readout_s` ≥ 0 seconds, `rows` ≥ 1, `row` in [0, rows) (all three or
/// none); `n` in [1, 10⁸]; `seed` any u64 (default 0).
#[pyfunction]
#[pyo3(signature = (*, curve="box".to_owned(), open_s, close_s, peak=0.5, rise=0.0, fall=0.0, values=None, readout_s=None, rows=None, row=None, n, seed=0))]
#[allow(clippy::too_many_arguments)]
fn sample_shutter<'py>(
    py: Python<'py>,
    curve: String,
    open_s: f64,
    close_s: f64,
    peak: f64,
    rise: f64,
    fall: f64,
    values: Option<Vec<f64>>,
    readout_s: Option<f64>,
    rows: Option<u32>,
    row: Option<u32>,
    n: u64,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    entry("sample_shutter", || {
        let shutter = ShutterArgs {
            curve,
            open_s,
            close_s,
            peak,
            rise,
            fall,
            values,
            readout_s,
            rows,
            row,
        }
        .build()?;
        let n = count_in("n", n, 1, MAX_SHUTTER_SAMPLES)?;
        let times = compute(py, || {
            (0..n)
                .map(|i| shutter.stream_sample_s(seed, i))
                .collect::<Vec<f64>>()
        })?;
        to_numpy(py, times, &[n as usize])
    })
}

/// KS test of another program's shutter times against a curve (`check-samples shutter`).
#[pyfunction]
#[pyo3(signature = (times, *, curve="box".to_owned(), open_s, close_s, peak=0.5, rise=0.0, fall=0.0, values=None, readout_s=None, rows=None, row=None, alpha=1e-4))]
#[allow(clippy::too_many_arguments)]
fn check_shutter_samples<'py>(
    py: Python<'py>,
    times: &Bound<'py, PyAny>,
    curve: String,
    open_s: f64,
    close_s: f64,
    peak: f64,
    rise: f64,
    fall: f64,
    values: Option<Vec<f64>>,
    readout_s: Option<f64>,
    rows: Option<u32>,
    row: Option<u32>,
    alpha: f64,
) -> PyResult<Bound<'py, PyAny>> {
    entry("check_shutter_samples", || {
        let shutter = ShutterArgs {
            curve,
            open_s,
            close_s,
            peak,
            rise,
            fall,
            values,
            readout_s,
            rows,
            row,
        }
        .build()?;
        let alpha = in_range("alpha", alpha, f64::MIN_POSITIVE, 0.5)?;
        let t = float_array("times", times, "of shape (n,)")?;
        if t.shape.len() != 1 || t.shape[0] < 2 {
            return Err(value_error(format!(
                "times must have shape (n,) with n ≥ 2, got {:?}",
                t.shape
            )));
        }
        t.require_finite("times")?;
        let report = compute(py, || check_shutter_times(&t.data, &shutter, alpha))?
            .map_err(|e| value_error(format!("times: {e}")))?;
        let d: Bound<'py, PyDict> = to_py(py, &report)?.cast_into()?;
        d.set_item("open_s", shutter.open_s())?;
        d.set_item("close_s", shutter.close_s())?;
        Ok(d.into_any())
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sample_aperture, m)?)?;
    m.add_function(wrap_pyfunction!(acceptance_rate, m)?)?;
    m.add_function(wrap_pyfunction!(check_samples, m)?)?;
    m.add_function(wrap_pyfunction!(sample_shutter, m)?)?;
    m.add_function(wrap_pyfunction!(check_shutter_samples, m)?)?;
    Ok(())
}
