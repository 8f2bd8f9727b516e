//! Aperture and shutter samplers and their judges: `sample_aperture`, `check_samples`,
//! `sample_shutter`, `check_shutter_samples` (the CLI's `sample` and `check-samples`).

use crate::arrays::{float_array, to_numpy};
use crate::convert::{in_range, param_error, to_py, value_error};
use crate::{compute, entry, guarded};
use camsim::ops::{
    ApertureOutline, ApertureParams, ApertureSamples, ShutterCurveName, ShutterParams,
    ShutterSamples, acceptance_rate as aperture_acceptance_rate,
};
use camsim::sampling::aperture::SamplerMethod;
use camsim::sampling::shutter::check_shutter_times;
use camsim::stats::chi2::{Chi2Config, chi2_uniform_2d};
use glam::DVec2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The aperture keywords shared by `sample_aperture`, `acceptance_rate` and `check_samples` (the
/// CLI's `--shape/--blades/--rotation-deg/--roundness/--squeeze/--vertices`) as the library's
/// request, which checks them.
fn aperture_params(
    shape: &str,
    blades: Option<u32>,
    rotation_deg: Option<f64>,
    roundness: Option<f64>,
    squeeze: f64,
    vertices: Option<Vec<[f64; 2]>>,
) -> PyResult<ApertureParams> {
    Ok(ApertureParams {
        shape: shape.parse::<ApertureOutline>().map_err(param_error)?,
        blades,
        rotation_deg,
        roundness,
        squeeze,
        vertices,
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
        let method = method.map(|m| m.parse::<SamplerMethod>()).transpose();
        let draw = ApertureSamples {
            aperture: aperture_params(&shape, blades, rotation_deg, roundness, squeeze, vertices)?,
            method: method.map_err(param_error)?,
            n,
            seed,
        }
        .draw()
        .map_err(param_error)?;
        let (flat, tries) = compute(py, || {
            let mut flat = Vec::with_capacity(2 * n as usize);
            let mut tries = 0u64;
            for (p, t) in draw.points() {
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
        let params = aperture_params(&shape, blades, rotation_deg, roundness, squeeze, vertices)?;
        Ok(aperture_acceptance_rate(
            &params.aperture().map_err(param_error)?,
        ))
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
        let params = aperture_params(&shape, blades, rotation_deg, roundness, squeeze, vertices)?;
        let aperture = params.aperture().map_err(param_error)?;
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

/// The shutter keywords shared by `sample_shutter` and `check_shutter_samples` as the library's
/// request, which checks them.
#[allow(clippy::too_many_arguments)]
fn shutter_params(
    curve: &str,
    open_s: f64,
    close_s: f64,
    peak: f64,
    rise: f64,
    fall: f64,
    values: Option<Vec<f64>>,
    readout_s: Option<f64>,
    rows: Option<u32>,
    row: Option<u32>,
) -> PyResult<ShutterParams> {
    Ok(ShutterParams {
        curve: curve.parse::<ShutterCurveName>().map_err(param_error)?,
        open_s,
        close_s,
        peak,
        rise,
        fall,
        values: values.unwrap_or_default(),
        readout_s,
        rows,
        row,
    })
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
        let params = shutter_params(
            &curve, open_s, close_s, peak, rise, fall, values, readout_s, rows, row,
        )?;
        let request = ShutterSamples {
            shutter: params,
            n,
            seed,
        };
        let times = request.times_s().map_err(param_error)?;
        let times = compute(py, || times.collect::<Vec<f64>>())?;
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
        let params = shutter_params(
            &curve, open_s, close_s, peak, rise, fall, values, readout_s, rows, row,
        )?;
        let shutter = params.shutter().map_err(param_error)?;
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
