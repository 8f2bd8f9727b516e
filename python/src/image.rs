//! Images: `render`, `oracle`, `check_image` and `compare` (the CLI's `render`, `oracle`,
//! `check-image`, `compare`), numpy arrays in and out. Every keyword maps onto a field of a
//! `camsim::ops` request, which checks it and picks its default; a `None` keyword keeps the
//! request's default.

use crate::arrays::{FloatArray, float_array, to_numpy};
use crate::convert::{named, param_error, to_py, value_error};
use crate::scene::{Scene, scene_arg};
use crate::{compute, entry, guarded};
use camsim::io::SampleType;
use camsim::ops::{
    CheckImage, Compare, CompareImage, Diagnose, JudgedImage, Oracle, Precomputed,
    Render as RenderRequest, UnprovenPixels, Variance,
};
use camsim::oracle::pair::PairStatistic;
use camsim::oracle::{
    image::ExpectedImage, judge::Verdict, layered::LayeredScene, rounding::Accumulator,
};
use camsim::render::render as render_scene;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Render a scene with camsim's reference renderer; a dict of numpy planes (see `camsim.Render`).
/// `spp` in [1, 1048576], `seed` any u64, `sampler` independent|stratified|sobol (None: the
/// scene's `render` settings); `threads` in [1, 1024] (None: all cores); `allow_large` lifts the
/// budgets (2³² camera samples, 2²⁶ px).
#[pyfunction]
#[pyo3(signature = (scene, *, spp=None, seed=None, threads=None, sampler=None, allow_large=false))]
fn render<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    spp: Option<u32>,
    seed: Option<u64>,
    threads: Option<usize>,
    sampler: Option<String>,
    allow_large: bool,
) -> PyResult<Bound<'py, PyDict>> {
    entry("render", || {
        let scene = scene_arg(scene)?;
        let request = RenderRequest {
            spp,
            seed,
            threads,
            sampler: named(sampler.as_deref())?,
            allow_large,
        };
        let options = request.options().map_err(param_error)?;
        let s = scene.get();
        request.check_budget(&s.scene).map_err(param_error)?;
        let img = compute(py, || render_scene(&s.scene, &options))?;
        let (w, h) = (img.width as usize, img.height as usize);
        let flat3 = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
        let motion: Vec<f32> = img
            .motion_u_px
            .iter()
            .zip(&img.motion_v_px)
            .flat_map(|(u, v)| [*u, *v])
            .collect();
        let d = PyDict::new(py);
        d.set_item("rgb", to_numpy(py, flat3(&img.rgb), &[h, w, 3])?)?;
        d.set_item(
            "variance",
            to_numpy(py, flat3(&img.variance_of_mean), &[h, w, 3])?,
        )?;
        d.set_item("z", to_numpy(py, img.depth_z_m.clone(), &[h, w])?)?;
        d.set_item("distance", to_numpy(py, img.distance_m.clone(), &[h, w])?)?;
        d.set_item("motion", to_numpy(py, motion, &[h, w, 2])?)?;
        d.set_item("coc_px", to_numpy(py, img.coc_px.clone(), &[h, w])?)?;
        d.set_item("spp", img.meta.spp)?;
        d.set_item("seed", img.meta.seed)?;
        d.set_item("sampler", img.meta.sampler.name())?;
        d.set_item("render_time_s", img.meta.render_time_s)?;
        Ok(d)
    })
}

/// The exact expected image of a layered scene (`camsim oracle`): mean, one-sample variance and
/// fourth central moment per pixel, to a relative tolerance.
#[pyclass(name = "Expected", module = "camsim", frozen)]
pub struct Expected {
    image: ExpectedImage,
    /// `scene_sha256` of the scene it was integrated for (`check_image(expected=)` refuses
    /// another, as the CLI's `--expected`).
    scene_sha256: String,
}

fn plane3<'py>(py: Python<'py>, e: &ExpectedImage, v: &[[f64; 3]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    to_numpy(py, flat, &[e.height as usize, e.width as usize, 3])
}

#[pymethods]
impl Expected {
    /// Expected pixel values (mean radiance), float64 (H, W, 3), rows top to bottom.
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        entry("Expected.mean", || {
            plane3(py, &self.image, &self.image.mean)
        })
    }
    /// Variance of a one-sample estimate, float64 (H, W, 3); divide by N for an N-spp mean.
    #[getter]
    fn variance_1spp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        entry("Expected.variance_1spp", || {
            plane3(py, &self.image, &self.image.variance_1spp)
        })
    }
    /// Fourth central moment of a one-sample estimate, float64 (H, W, 3) (the judge's χ²
    /// calibration uses it).
    #[getter]
    fn central4_1spp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        entry("Expected.central4_1spp", || {
            let c4: Vec<[f64; 3]> = (0..self.image.mean.len())
                .map(|i| std::array::from_fn(|c| self.image.central4(i, c)))
                .collect();
            plane3(py, &self.image, &c4)
        })
    }
    /// Relative tolerance of every pixel integral.
    #[getter]
    fn tolerance(&self) -> PyResult<f64> {
        entry("Expected.tolerance", || Ok(self.image.tolerance))
    }
    /// Pixels where some integral hit the subdivision cap before the tolerance.
    #[getter]
    fn unconverged_pixels(&self) -> PyResult<usize> {
        entry("Expected.unconverged_pixels", || {
            Ok(self.image.unconverged_pixels)
        })
    }
    /// `(width, height)`, pixels.
    #[getter]
    fn resolution_px(&self) -> PyResult<(u32, u32)> {
        entry("Expected.resolution_px", || {
            Ok((self.image.width, self.image.height))
        })
    }
    /// The oracle as a dict of numpy arrays and scalars.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        entry("Expected.to_dict", || {
            let d = PyDict::new(py);
            d.set_item("mean", self.mean(py)?)?;
            d.set_item("variance_1spp", self.variance_1spp(py)?)?;
            d.set_item("central4_1spp", self.central4_1spp(py)?)?;
            d.set_item("tolerance", self.image.tolerance)?;
            d.set_item("unconverged_pixels", self.image.unconverged_pixels)?;
            d.set_item("resolution_px", self.resolution_px()?)?;
            Ok(d)
        })
    }
    fn __repr__(&self) -> String {
        format!(
            "camsim.Expected({}x{} px, tolerance {:e}, {} unconverged pixel(s))",
            self.image.width,
            self.image.height,
            self.image.tolerance,
            self.image.unconverged_pixels
        )
    }
}

/// `camsim oracle`: the exact expected image of a layered scene (fronto-parallel rectangles at
/// distinct depths, constant or checkerboard emission, in-plane motion, any aperture and shutter)
/// to relative `tolerance` in [1e-9, 1e-2] (None: 1e-6; absolute below 1 % of the brightest
/// radiance); `allow_large` lifts the 2²⁴-pixel budget. With `camera.chromatic`, one exact
/// layered scene per channel, merged so each channel carries its exact law
/// (`camsim::oracle::channels`). Other scenes raise `ValueError` naming the object and condition.
#[pyfunction]
#[pyo3(signature = (scene, *, tolerance=None, allow_large=false))]
fn oracle(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    tolerance: Option<f64>,
    allow_large: bool,
) -> PyResult<Expected> {
    entry("oracle", || {
        let scene = scene_arg(scene)?;
        let mut request = Oracle::default();
        request.tolerance = tolerance.unwrap_or(request.tolerance);
        request.allow_large = allow_large;
        let s = scene.get();
        let exact = s.exact()?;
        let image = compute(py, || request.integrate_exact(&exact))?.map_err(param_error)?;
        Ok(Expected {
            image,
            scene_sha256: s.sha256()?,
        })
    })
}

/// A float image argument of shape (H, W, 3) or (H, W, 4) (alpha ignored), finite.
pub(crate) struct RgbArg {
    width: u32,
    height: u32,
    rgb: Vec<[f64; 3]>,
    sample_type: SampleType,
}

impl RgbArg {
    pub(crate) fn new(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let a: FloatArray = float_array(name, obj, "of shape (H, W, 3) or (H, W, 4)")?;
        if a.shape.len() != 3 || !matches!(a.shape[2], 3 | 4) {
            return Err(value_error(format!(
                "{name} must have shape (H, W, 3) or (H, W, 4), got {:?}",
                a.shape
            )));
        }
        a.require_finite(name)?;
        let c = a.shape[2];
        Ok(Self {
            width: a.shape[1] as u32,
            height: a.shape[0] as u32,
            rgb: a.data.chunks_exact(c).map(|p| [p[0], p[1], p[2]]).collect(),
            sample_type: a.sample_type,
        })
    }

    /// An array records no accumulator: the request's default applies (`unknown`).
    pub(crate) fn judged(&self) -> JudgedImage<'_> {
        JudgedImage {
            width: self.width,
            height: self.height,
            rgb: &self.rgb,
            sample_types: [self.sample_type; 3],
            accumulator: None,
        }
    }
}

/// A serialised result as a dict, with the verdict's z image as a numpy array `z` (H, W, 3).
fn result_dict<'py, T: serde::Serialize>(
    py: Python<'py>,
    result: &T,
    verdict: Option<&Verdict>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = to_py(py, result)?.cast_into::<PyDict>()?;
    if let Some(v) = verdict {
        let z: Vec<f64> = v.z_image.iter().flatten().copied().collect();
        d.set_item(
            "z",
            to_numpy(py, z, &[v.height as usize, v.width as usize, 3])?,
        )?;
    }
    Ok(d)
}

/// The `expected=` keyword as a borrowed oracle.
pub(crate) fn expected_arg(expected: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Py<Expected>>> {
    expected
        .map(|e| {
            e.cast::<Expected>()
                .map(|e| e.clone().unbind())
                .map_err(|_| {
                    PyTypeError::new_err(
                        "expected must be a camsim.Expected (from camsim.oracle) or None",
                    )
                })
        })
        .transpose()
}

/// The keywords `check_image` and `check_replicates` share, as the request's fields: `None`
/// keeps the request's default.
#[allow(clippy::too_many_arguments)]
fn check_request(
    spp: u32,
    alpha: Option<f64>,
    tolerance: Option<f64>,
    accumulator: Option<&str>,
    rays: Option<&str>,
    pit_seed: Option<u64>,
    fit: Option<bool>,
    unproven_pixels: Option<&str>,
) -> PyResult<CheckImage> {
    let defaults = CheckImage::new(spp);
    Ok(CheckImage {
        alpha: alpha.unwrap_or(defaults.alpha),
        tolerance,
        accumulator: named(accumulator)?,
        rays: named(rays)?.unwrap_or(defaults.rays),
        pit_seed,
        fit: fit.unwrap_or(defaults.fit),
        unproven_pixels: unproven_pixels
            .map_or(Ok(defaults.unproven_pixels), str::parse::<UnprovenPixels>)
            .map_err(param_error)?,
        ..defaults
    })
}

/// `camsim check-image --replicates`: judge K ≥ 2 independent N-spp renders (any unbiased
/// sampler, QMC included) against the exact oracle (`camsim::ops::CheckReplicates`); the
/// serialised `ReplicateCheck` as a dict.
#[pyfunction]
#[pyo3(signature = (scene, replicates, *, spp, alpha=None, expected=None, tolerance=None, accumulator=None, rays=None, unproven_pixels=None))]
#[allow(clippy::too_many_arguments)]
fn check_replicates<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    replicates: &Bound<'py, PyList>,
    spp: u32,
    alpha: Option<f64>,
    expected: Option<&Bound<'py, PyAny>>,
    tolerance: Option<f64>,
    accumulator: Option<&str>,
    rays: Option<&str>,
    unproven_pixels: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("check_replicates", || {
        let request = check_request(
            spp,
            alpha,
            tolerance,
            accumulator,
            rays,
            None,
            None,
            unproven_pixels,
        )?
        .replicates();
        let expected = expected_arg(expected)?;
        request.validate(expected.is_some()).map_err(param_error)?;
        let (layered, sha) = judged_scene(scene)?;
        let images = replicates
            .iter()
            .enumerate()
            .map(|(k, obj)| RgbArg::new(&format!("rgb[{k}]"), &obj))
            .collect::<PyResult<Vec<_>>>()?;
        let judged: Vec<JudgedImage<'_>> = images.iter().map(RgbArg::judged).collect();
        let r = compute(py, || {
            let precomputed = expected.as_ref().map(|e| precomputed(e.get(), &sha));
            request
                .check(&layered, &judged, precomputed)
                .map(|j| j.result)
        })?
        .map_err(param_error)?;
        guarded(|| result_dict(py, &r, None))
    })
}

/// The `scene=` of a judge: in the oracle's exact class, and its `scene_sha256`.
pub(crate) fn judged_scene(scene: &Bound<'_, PyAny>) -> PyResult<(LayeredScene, String)> {
    let scene = scene_arg(scene)?;
    let s: &Scene = scene.get();
    Ok((s.layered()?, s.sha256()?))
}

pub(crate) fn precomputed<'e>(e: &'e Expected, scene_sha256: &'e str) -> Precomputed<'e> {
    Precomputed {
        expected: &e.image,
        computed_for_sha256: &e.scene_sha256,
        scene_sha256,
    }
}

/// `camsim check-image`: judge an N-spp image of a layered scene against the exact oracle
/// (`camsim::ops::CheckImage`); the serialised `ImageCheck` as a dict, plus the z image `z`.
///
/// `accumulator` names how the renderer summed a pixel's samples (`"f32"`, `"f64"`,
/// `"pairwise"`, `"kahan"` or `"unknown"`; None: `"unknown"`, the loosest, since an array
/// records none); `rays` its ray precision (`"f32"`, the default, or `"f64"`). `tolerance`
/// (None: 1e-5) is where the oracle's integration starts: the judge tightens it until the
/// oracle's error is negligible at `spp`. `fit` (None: on) also fits the CoC scale. With
/// `camera.chromatic` each channel is judged against its own lens's exact law and there is no
/// CoC fit (`coc_fit` None). `unproven_pixels` (None: `"judge"`): `"skip"` leaves the pixels
/// whose oracle error is an estimate out of the verdict (`oracle_proven` True), `"refuse"` raises
/// `ValueError` when there are any.
#[pyfunction]
#[pyo3(signature = (scene, rgb, *, spp, alpha=None, fit=None, expected=None, tolerance=None, accumulator=None, rays=None, pit_seed=None, unproven_pixels=None))]
#[allow(clippy::too_many_arguments)]
fn check_image<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    rgb: &Bound<'py, PyAny>,
    spp: u32,
    alpha: Option<f64>,
    fit: Option<bool>,
    expected: Option<&Bound<'py, PyAny>>,
    tolerance: Option<f64>,
    accumulator: Option<&str>,
    rays: Option<&str>,
    pit_seed: Option<u64>,
    unproven_pixels: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("check_image", || {
        let request = check_request(
            spp,
            alpha,
            tolerance,
            accumulator,
            rays,
            pit_seed,
            fit,
            unproven_pixels,
        )?;
        let expected = expected_arg(expected)?;
        request.validate(expected.is_some()).map_err(param_error)?;
        let scene = scene_arg(scene)?;
        let (exact, sha) = (scene.get().exact()?, scene.get().sha256()?);
        let image = RgbArg::new("rgb", rgb)?;
        let r = compute(py, || {
            let precomputed = expected.as_ref().map(|e| precomputed(e.get(), &sha));
            request
                .check_exact(&exact, &image.judged(), precomputed)
                .map(|j| j.result)
        })?
        .map_err(param_error)?;
        guarded(|| result_dict(py, &r, Some(&r.verdict)))
    })
}

/// `camsim check-image --diagnose`: fit the renderer's effective camera to an N-spp image of a
/// layered scene and name the parameter that differs (`camsim::ops::Diagnose`,
/// papers/diagnosis.md); the serialised `Diagnosis` as a dict. `only`: parameter names to try
/// (None: every one that applies).
#[pyfunction]
#[pyo3(signature = (scene, rgb, *, spp, alpha=None, search_tolerance=None, only=None))]
fn diagnose<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    rgb: &Bound<'py, PyAny>,
    spp: u32,
    alpha: Option<f64>,
    search_tolerance: Option<f64>,
    only: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("diagnose", || {
        let defaults = Diagnose::new(spp);
        let request = Diagnose {
            alpha: alpha.unwrap_or(defaults.alpha),
            search_tolerance: search_tolerance.unwrap_or(defaults.search_tolerance),
            only: only.unwrap_or_default(),
            ..defaults
        };
        request.validate().map_err(param_error)?;
        let scene = scene_arg(scene)?;
        let image = RgbArg::new("rgb", rgb)?;
        let d = compute(py, || {
            request.run(&scene.get().scene, &image.judged(), None)
        })?
        .map_err(param_error)?;
        guarded(|| result_dict(py, &d, None))
    })
}

/// One side of `compare`: the image and its one-sample variance (`var_a`), if given.
fn compare_side(
    name: &str,
    var_name: &str,
    image: &Bound<'_, PyAny>,
    var: Option<&Bound<'_, PyAny>>,
) -> PyResult<(RgbArg, Option<RgbArg>)> {
    let image = RgbArg::new(name, image)?;
    let var = var.map(|v| RgbArg::new(var_name, v)).transpose()?;
    Ok((image, var))
}

fn compare_image<'a>(
    image: &'a RgbArg,
    var: Option<&'a RgbArg>,
    accumulator: Accumulator,
) -> CompareImage<'a> {
    CompareImage {
        width: image.width,
        height: image.height,
        rgb: &image.rgb,
        variance: var.map(|v| Variance::OneSample(&v.rgb)),
        sample_types: [image.sample_type; 3],
        accumulator,
    }
}

/// A side's `accumulator_a` / `accumulator_b` keyword (`field`): None is `unknown` (an array
/// records none).
fn compare_accumulator(field: &'static str, name: Option<&str>) -> PyResult<Accumulator> {
    name.map_or(Ok(Accumulator::Unknown), |n| {
        n.parse::<Accumulator>()
            .map_err(|e| param_error(camsim::ops::ParamError { field, ..e }))
    })
}

/// `camsim compare`: the verdict for two renders of one scene, each with its one-sample variance
/// (`camsim::ops::Compare`); the serialised `Comparison` as a dict, plus the z image `z`.
/// `statistic`: `bounded` (None: the default; calibrated at every spp for samples in
/// `[0, sample_max]`; variances optional) or `normal` (approximate). `accumulator_a` /
/// `accumulator_b` name how each renderer summed a pixel's samples (`"f32"`, `"f64"`,
/// `"pairwise"`, `"kahan"` or `"unknown"`; None: `"unknown"`, the loosest, since an array records
/// none; the CLI reads each EXR's `camsim/accumulator`).
#[pyfunction]
#[pyo3(signature = (a, b, *, spp_a, spp_b, var_a=None, var_b=None, alpha=None,
    statistic=None, sample_max=None, scene=None, batches_a=None, batches_b=None,
    accumulator_a=None, accumulator_b=None))]
#[allow(clippy::too_many_arguments)]
fn compare<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    spp_a: u32,
    spp_b: u32,
    var_a: Option<&Bound<'py, PyAny>>,
    var_b: Option<&Bound<'py, PyAny>>,
    alpha: Option<f64>,
    statistic: Option<&str>,
    sample_max: Option<Vec<f64>>,
    scene: Option<&Bound<'py, PyAny>>,
    batches_a: Option<u32>,
    batches_b: Option<u32>,
    accumulator_a: Option<&str>,
    accumulator_b: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("compare", || {
        let (acc_a, acc_b) = (
            compare_accumulator("accumulator_a", accumulator_a)?,
            compare_accumulator("accumulator_b", accumulator_b)?,
        );
        let defaults = Compare::new(spp_a, spp_b);
        let request = Compare {
            alpha: alpha.unwrap_or(defaults.alpha),
            statistic: match statistic {
                Some(s) => s.parse::<PairStatistic>().map_err(param_error)?,
                None => defaults.statistic,
            },
            sample_max,
            batches_a,
            batches_b,
            ..defaults
        };
        request.validate().map_err(param_error)?;
        let layered = match scene {
            Some(obj) if request.needs_scene() => Some(scene_arg(obj)?.get().layered()?),
            _ => None,
        };
        let (ia, va) = compare_side("a", "var_a", a, var_a)?;
        let (ib, vb) = compare_side("b", "var_b", b, var_b)?;
        let r = compute(py, || {
            request.judge(
                &compare_image(&ia, va.as_ref(), acc_a),
                &compare_image(&ib, vb.as_ref(), acc_b),
                layered.as_ref(),
            )
        })?
        .map_err(param_error)?;
        guarded(|| result_dict(py, &r, Some(&r.verdict)))
    })
}

/// Read an EXR file (any renderer's: camsim, Mitsuba 3 `hdrfilm`, pbrt-v4, Blender): a dict of
/// channel name → float32 (H, W), rows top to bottom, as `camsim check-image` reads it.
#[pyfunction]
fn read_exr<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyDict>> {
    entry("read_exr", || {
        let img =
            compute(py, || camsim::io::read_exr(&path))?.map_err(|e| value_error(e.to_string()))?;
        let d = PyDict::new(py);
        for (name, plane) in img.channels {
            d.set_item(name, to_numpy(py, plane, &[img.height, img.width])?)?;
        }
        Ok(d)
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Expected>()?;
    m.add_function(wrap_pyfunction!(read_exr, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(oracle, m)?)?;
    m.add_function(wrap_pyfunction!(check_image, m)?)?;
    m.add_function(wrap_pyfunction!(diagnose, m)?)?;
    m.add_function(wrap_pyfunction!(check_replicates, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    Ok(())
}
