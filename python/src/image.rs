//! Images: `render`, `oracle`, `check_image` and `compare` (the CLI's `render`, `oracle`,
//! `check-image`, `compare`), numpy arrays in and out.

use crate::arrays::{FloatArray, float_array, to_numpy};
use crate::convert::{in_range, value_error};
use crate::scene::{Scene, scene_arg};
use crate::{compute, entry, guarded};
use camsim::io::SampleType;
use camsim::oracle::judge::{
    Accumulator, JudgeOptions, RayPrecision, ResolutionError, Verdict, check_image_with,
    integrate_resolved,
};
use camsim::oracle::pair::{BoundedOptions, PairStatistic, RenderPair};
use camsim::oracle::{
    ExpectedImage, ReplicateVerdict, camera_directions, check_replicates as check_replicates_judge,
    fit_coc_scale, integrate_image,
};
use camsim::render::{RenderOptions, render as render_scene};
use camsim::scene::{MAX_SPP, SamplerKind};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Largest `spp` the judges accept (the CLI's `--spp` bound for check-image and compare).
const MAX_JUDGE_SPP: u32 = 1 << 20;

fn judge_spp(name: &str, spp: u32) -> PyResult<u32> {
    if spp == 0 || spp > MAX_JUDGE_SPP {
        Err(value_error(format!(
            "{name} must be in 1..=1048576, got {spp}"
        )))
    } else {
        Ok(spp)
    }
}

/// Render a scene with camsim's reference renderer; a dict of numpy planes (see `camsim.Render`).
/// `spp` in [1, 1048576], `seed` any u64, `sampler` independent|stratified|sobol (None: the
/// scene's `render` settings); `threads` in [1, 1024] (None: all cores).
#[pyfunction]
#[pyo3(signature = (scene, *, spp=None, seed=None, threads=None, sampler=None))]
fn render<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    spp: Option<u32>,
    seed: Option<u64>,
    threads: Option<usize>,
    sampler: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("render", || {
        let scene = scene_arg(scene)?;
        if let Some(n) = spp
            && !(1..=MAX_SPP).contains(&n)
        {
            return Err(value_error(format!(
                "spp must be an integer in [1, {MAX_SPP}], got {n}"
            )));
        }
        if let Some(t) = threads
            && !(1..=1024).contains(&t)
        {
            return Err(value_error(format!(
                "threads must be an integer in [1, 1024], got {t}"
            )));
        }
        let sampler = match sampler.as_deref() {
            None => None,
            Some("independent") => Some(SamplerKind::Independent),
            Some("stratified") => Some(SamplerKind::Stratified),
            Some("sobol") => Some(SamplerKind::Sobol),
            Some(other) => {
                return Err(value_error(format!(
                    "sampler must be \"independent\", \"stratified\" or \"sobol\", got {other:?}"
                )));
            }
        };
        let options = RenderOptions {
            spp,
            seed,
            sampler,
            threads,
            progress: None,
            ..RenderOptions::default()
        };
        let s = scene.get();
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
    /// The JSON of the scene it was integrated for (`check_image(expected=)` refuses another).
    scene_json: String,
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
/// to relative `tolerance` in [1e-9, 1e-2] (default 1e-6; absolute below 1 % of the brightest
/// radiance). Other scenes raise `ValueError` naming the object and condition.
#[pyfunction]
#[pyo3(signature = (scene, *, tolerance=1e-6))]
fn oracle(py: Python<'_>, scene: &Bound<'_, PyAny>, tolerance: f64) -> PyResult<Expected> {
    entry("oracle", || {
        let scene = scene_arg(scene)?;
        let tol = in_range("tolerance", tolerance, 1e-9, 1e-2)?;
        let s = scene.get();
        let layered = s.layered()?;
        let image = compute(py, || integrate_image(&layered, tol))?;
        Ok(Expected {
            image,
            scene_json: s.json.clone(),
        })
    })
}

/// An image argument of shape (H, W, 3) or (H, W, 4) (alpha ignored) as row-major RGB.
fn rgb_arg(
    name: &str,
    obj: &Bound<'_, PyAny>,
    width: u32,
    height: u32,
) -> PyResult<(Vec<[f64; 3]>, SampleType)> {
    let a: FloatArray = float_array(name, obj, "of shape (H, W, 3) or (H, W, 4)")?;
    if a.shape.len() != 3 || !matches!(a.shape[2], 3 | 4) {
        return Err(value_error(format!(
            "{name} must have shape (H, W, 3) or (H, W, 4), got {:?}",
            a.shape
        )));
    }
    let (h, w) = (a.shape[0], a.shape[1]);
    if (w, h) != (width as usize, height as usize) {
        return Err(value_error(format!(
            "{name}: image is {w}x{h} px but the scene's camera.resolution_px is [{width}, {height}]"
        )));
    }
    a.require_finite(name)?;
    let c = a.shape[2];
    let rgb = a.data.chunks_exact(c).map(|p| [p[0], p[1], p[2]]).collect();
    Ok((rgb, a.sample_type))
}

fn verdict_dict<'py>(py: Python<'py>, v: &Verdict) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("passed", v.passed)?;
    d.set_item("pass_fraction", v.pass_fraction)?;
    d.set_item("p_value", v.p_value)?;
    d.set_item("alpha", v.alpha)?;
    d.set_item("z_threshold", v.z_threshold)?;
    d.set_item("pixel_level", v.pixel_level)?;
    d.set_item("min_pixel_p", v.min_pixel_p)?;
    d.set_item("failing_pixels", v.failing_pixels)?;
    d.set_item(
        "chi2",
        v.channels.iter().map(|c| c.statistic).collect::<Vec<_>>(),
    )?;
    d.set_item("dof", v.channels.iter().map(|c| c.dof).collect::<Vec<_>>())?;
    let z: Vec<f64> = v.z_image.iter().flatten().copied().collect();
    d.set_item(
        "z",
        to_numpy(py, z, &[v.height as usize, v.width as usize, 3])?,
    )?;
    let worst = PyList::empty(py);
    for w in &v.worst {
        let e = PyDict::new(py);
        e.set_item("x", w.x)?;
        e.set_item("y", w.y)?;
        e.set_item("channel", ["R", "G", "B"][w.channel])?;
        e.set_item("value", w.value)?;
        e.set_item("expected", w.expected)?;
        e.set_item("p_value", w.p_value)?;
        e.set_item("z", w.score)?;
        worst.append(e)?;
    }
    d.set_item("worst", worst)?;
    Ok(d)
}

/// The `expected=` and `tolerance=` arguments of the judges: a precomputed oracle of this scene,
/// or the tolerance (default 1e-5, in [1e-9, 1e-2]) to integrate one at.
fn expected_arg(
    s: &Scene,
    expected: Option<&Bound<'_, PyAny>>,
    tolerance: Option<f64>,
) -> PyResult<(Option<Py<Expected>>, f64)> {
    let expected: Option<Py<Expected>> = match expected {
        None => None,
        Some(e) => Some(
            e.cast::<Expected>()
                .map_err(|_| {
                    PyTypeError::new_err(
                        "expected must be a camsim.Expected (from camsim.oracle) or None",
                    )
                })?
                .clone()
                .unbind(),
        ),
    };
    if expected.is_some() && tolerance.is_some() {
        return Err(value_error(
            "tolerance does not apply with expected= (the oracle carries its own)",
        ));
    }
    if let Some(e) = &expected
        && e.get().scene_json != s.json
    {
        return Err(value_error(
            "expected was computed for another scene (camsim.oracle(scene) of this scene is needed)",
        ));
    }
    let tol = in_range("tolerance", tolerance.unwrap_or(1e-5), 1e-9, 1e-2)?;
    Ok((expected, tol))
}

/// The arguments check_image and check_replicates share, validated once.
struct JudgeArgs {
    spp: u32,
    alpha: f64,
    expected: Option<Py<Expected>>,
    tol: f64,
    layered: camsim::oracle::LayeredScene,
    size: [u32; 2],
    accumulator: Accumulator,
    rays: RayPrecision,
}

fn judge_args(
    scene: &Bound<'_, PyAny>,
    spp: u32,
    alpha: f64,
    expected: Option<&Bound<'_, PyAny>>,
    tolerance: Option<f64>,
    accumulator: &str,
    rays: &str,
) -> PyResult<JudgeArgs> {
    let (accumulator, rays) = renderer_model(accumulator, rays)?;
    let scene = scene_arg(scene)?;
    let s: &Scene = scene.get();
    let spp = judge_spp("spp", spp)?;
    let alpha = in_range("alpha", alpha, 1e-12, 0.5)?;
    let (expected, tol) = expected_arg(s, expected, tolerance)?;
    Ok(JudgeArgs {
        spp,
        alpha,
        expected,
        tol,
        layered: s.layered()?,
        size: s.resolution(),
        accumulator,
        rays,
    })
}

/// `camsim check-image --replicates`: judge K ≥ 2 independent N-spp renders (any unbiased
/// sampler, QMC included) against the exact oracle (`camsim::oracle::replicates`).
#[pyfunction]
#[pyo3(signature = (scene, replicates, *, spp, alpha=1e-4, expected=None, tolerance=None, accumulator="unknown", rays="f32"))]
#[allow(clippy::too_many_arguments)]
fn check_replicates<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    replicates: &Bound<'py, PyList>,
    spp: u32,
    alpha: f64,
    expected: Option<&Bound<'py, PyAny>>,
    tolerance: Option<f64>,
    accumulator: &str,
    rays: &str,
) -> PyResult<Bound<'py, PyDict>> {
    entry("check_replicates", || {
        let JudgeArgs {
            spp,
            alpha,
            expected,
            tol,
            layered,
            size: [w, h],
            accumulator,
            rays,
        } = judge_args(scene, spp, alpha, expected, tolerance, accumulator, rays)?;
        if replicates.len() < 2 {
            return Err(value_error(format!(
                "rgb must be a list of at least 2 replicate images, got {}",
                replicates.len()
            )));
        }
        let mut images = Vec::with_capacity(replicates.len());
        // The coarsest dtype of any replicate sets the rounding slack.
        let mut coarsest = SampleType::F64;
        for (k, obj) in replicates.iter().enumerate() {
            let (image, st) = rgb_arg(&format!("rgb[{k}]"), &obj, w, h)?;
            if st.rounding(1.0) > coarsest.rounding(1.0) {
                coarsest = st;
            }
            images.push(image);
        }
        let v = compute(py, || {
            let integrated;
            let e: &ExpectedImage = match &expected {
                Some(e) => &e.get().image,
                None => {
                    integrated = integrate_image(&layered, tol);
                    &integrated
                }
            };
            let directions = camera_directions(&layered, e, 1e-4);
            let options = JudgeOptions {
                sample_types: [coarsest; 3],
                accumulator,
                rays,
                ..JudgeOptions::new(spp, alpha)
            };
            check_replicates_judge(e, &directions, &images, &options)
        })?
        .map_err(|e| value_error(e.to_string()))?;
        guarded(|| replicate_verdict_dict(py, &v))
    })
}

fn replicate_verdict_dict<'py>(
    py: Python<'py>,
    v: &ReplicateVerdict,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("passed", v.passed)?;
    d.set_item("replicates", v.replicates)?;
    d.set_item("spp", v.spp)?;
    d.set_item("alpha", v.alpha)?;
    d.set_item("entry_level", v.entry_level)?;
    d.set_item("failing_entries", v.failing_entries)?;
    d.set_item("direction_p", v.direction_p)?;
    d.set_item("direction_level", v.direction_level)?;
    d.set_item("directions_skipped", v.directions_skipped)?;
    let worst = PyList::empty(py);
    for w in &v.worst {
        let e = PyDict::new(py);
        e.set_item("x", w.x)?;
        e.set_item("y", w.y)?;
        e.set_item("channel", ["R", "G", "B"][w.channel])?;
        e.set_item("mean", w.mean)?;
        e.set_item("expected", w.expected)?;
        e.set_item("p_value", w.p_value)?;
        worst.append(e)?;
    }
    d.set_item("worst", worst)?;
    let directions = PyList::empty(py);
    for t in &v.directions {
        let e = PyDict::new(py);
        e.set_item("name", &t.name)?;
        e.set_item("mean", t.mean)?;
        e.set_item("sd", t.sd)?;
        e.set_item("slack", t.slack)?;
        e.set_item("t", t.t)?;
        e.set_item("dof", t.dof)?;
        e.set_item("p_value", t.p_value)?;
        directions.append(e)?;
    }
    d.set_item("directions", directions)?;
    Ok(d)
}

/// The `accumulator=` and `rays=` keywords: how the renderer summed a pixel's samples and the
/// precision of its rays.
fn renderer_model(accumulator: &str, rays: &str) -> PyResult<(Accumulator, RayPrecision)> {
    let acc = Accumulator::from_name(accumulator).ok_or_else(|| {
        value_error(format!(
            "accumulator must be one of \"f32\", \"f64\", \"pairwise\", \"kahan\", \"unknown\", got {accumulator:?}"
        ))
    })?;
    let rays = match rays {
        "f32" => RayPrecision::F32,
        "f64" => RayPrecision::F64,
        other => {
            return Err(value_error(format!(
                "rays must be \"f32\" or \"f64\", got {other:?}"
            )));
        }
    };
    Ok((acc, rays))
}

/// `camsim check-image`: judge an N-spp image of a layered scene against the exact oracle.
#[pyfunction]
///
/// `accumulator` names how the renderer summed a pixel's samples (`"f32"`, `"f64"`,
/// `"pairwise"`, `"kahan"` or `"unknown"`, the loosest; default `"unknown"`); `rays` its ray
/// precision (`"f32"`, default, or `"f64"`). `tolerance` (default 1e-5) is where the oracle's
/// integration starts: the judge tightens it until the oracle's error is negligible at `spp`.
#[pyo3(signature = (scene, rgb, *, spp, alpha=1e-4, fit=false, expected=None, tolerance=None, accumulator="unknown", rays="f32"))]
#[allow(clippy::too_many_arguments)]
fn check_image<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    rgb: &Bound<'py, PyAny>,
    spp: u32,
    alpha: f64,
    fit: bool,
    expected: Option<&Bound<'py, PyAny>>,
    tolerance: Option<f64>,
    accumulator: &str,
    rays: &str,
) -> PyResult<Bound<'py, PyDict>> {
    entry("check_image", || {
        let JudgeArgs {
            spp,
            alpha,
            expected,
            tol,
            layered,
            size: [w, h],
            accumulator,
            rays,
        } = judge_args(scene, spp, alpha, expected, tolerance, accumulator, rays)?;
        let (image, sample_type) = rgb_arg("rgb", rgb, w, h)?;
        let (v, coc_fit) = compute(py, || {
            let integrated;
            let e: &ExpectedImage = match &expected {
                Some(e) => &e.get().image,
                None => {
                    integrated = integrate_resolved(&layered, tol, spp)?;
                    &integrated
                }
            };
            let options = JudgeOptions {
                sample_types: [sample_type; 3],
                accumulator,
                rays,
                ..JudgeOptions::new(spp, alpha)
            };
            let v = check_image_with(e, &image, &options);
            let coc_fit = fit.then(|| fit_coc_scale(&layered, &image, spp, 1e-3));
            Ok::<_, ResolutionError>((v, coc_fit))
        })?
        .map_err(|e| value_error(format!("tolerance {tol:e}: {e}")))?;
        guarded(|| {
            let d = verdict_dict(py, &v)?;
            d.set_item("spp", spp)?;
            match coc_fit {
                Some(f) => {
                    let fd = PyDict::new(py);
                    fd.set_item("scale", f.scale)?;
                    fd.set_item("identifiable", f.identifiable)?;
                    fd.set_item("chi2_at_fit", f.chi2_at_fit)?;
                    fd.set_item("chi2_at_one", f.chi2_at_one)?;
                    d.set_item("coc_scale", f.identifiable.then_some(f.scale))?;
                    d.set_item("coc_fit", fd)?;
                }
                None => {
                    d.set_item("coc_scale", py.None())?;
                    d.set_item("coc_fit", py.None())?;
                }
            }
            Ok(d)
        })
    })
}

/// Variance of a render's pixel mean from its one-sample variance.
fn variance_of_mean(
    name: &str,
    obj: &Bound<'_, PyAny>,
    spp: u32,
    width: u32,
    height: u32,
) -> PyResult<Vec<[f64; 3]>> {
    let (v, _) = rgb_arg(name, obj, width, height)?;
    if let Some(bad) = v.iter().flatten().find(|x| **x < 0.0) {
        return Err(value_error(format!(
            "{name} must be ≥ 0 (a variance), got {bad}"
        )));
    }
    let n = f64::from(spp);
    Ok(v.into_iter().map(|p| p.map(|x| x / n)).collect())
}

/// The per-sample bound of `compare`: `sample_max` (one number or three), else the scene's.
fn sample_max_arg(
    sample_max: Option<Vec<f64>>,
    scene: Option<&Bound<'_, PyAny>>,
) -> PyResult<[f64; 3]> {
    if let Some(v) = sample_max {
        return BoundedOptions::sample_max_from("sample_max", &v)
            .map_err(|e| value_error(e.to_string()));
    }
    if let Some(obj) = scene {
        let scene = scene_arg(obj)?;
        let s: &Scene = scene.get();
        return Ok(s.layered()?.max_radiance_rgb());
    }
    Err(value_error(
        "statistic='bounded' needs the per-sample radiance bound: pass sample_max= (one number or \
         [R, G, B]) or scene= (a layered scene), or statistic='normal' (approximate)",
    ))
}

fn batches_arg(name: &str, batches: Option<u32>, spp: u32) -> PyResult<u32> {
    match batches {
        None => Ok(spp),
        Some(k) if (2..=MAX_JUDGE_SPP).contains(&k) => Ok(k),
        Some(k) => Err(value_error(format!(
            "{name} must be in 2..=1048576, got {k}"
        ))),
    }
}

/// `camsim compare`: the verdict for two renders of one scene, each with its one-sample variance
/// (`oracle::pair::RenderPair`, as the CLI). `statistic`: `bounded` (default; calibrated at every
/// spp for samples in `[0, sample_max]`; variances optional) or `normal` (approximate).
#[pyfunction]
#[pyo3(signature = (a, b, *, spp_a, spp_b, var_a=None, var_b=None, alpha=1e-4,
    statistic="bounded", sample_max=None, scene=None, batches_a=None, batches_b=None))]
#[allow(clippy::too_many_arguments)]
fn compare<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    spp_a: u32,
    spp_b: u32,
    var_a: Option<&Bound<'py, PyAny>>,
    var_b: Option<&Bound<'py, PyAny>>,
    alpha: f64,
    statistic: &str,
    sample_max: Option<Vec<f64>>,
    scene: Option<&Bound<'py, PyAny>>,
    batches_a: Option<u32>,
    batches_b: Option<u32>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("compare", || {
        let spp_a = judge_spp("spp_a", spp_a)?;
        let spp_b = judge_spp("spp_b", spp_b)?;
        let alpha = in_range("alpha", alpha, 1e-12, 0.5)?;
        let bounded = match statistic {
            "bounded" => Some(BoundedOptions::new(
                [
                    batches_arg("batches_a", batches_a, spp_a)?,
                    batches_arg("batches_b", batches_b, spp_b)?,
                ],
                sample_max_arg(sample_max, scene)?,
            )),
            "normal" => None,
            other => {
                return Err(value_error(format!(
                    "statistic must be 'bounded' or 'normal', got {other:?}"
                )));
            }
        };
        let fa = float_array("a", a, "of shape (H, W, 3) or (H, W, 4)")?;
        if fa.shape.len() != 3 {
            return Err(value_error(format!(
                "a must have shape (H, W, 3) or (H, W, 4), got {:?}",
                fa.shape
            )));
        }
        let (h, w) = (fa.shape[0] as u32, fa.shape[1] as u32);
        let size_of =
            |name: &str, arr: &Bound<'py, PyAny>| -> PyResult<(Vec<[f64; 3]>, SampleType)> {
                rgb_arg(name, arr, w, h).map_err(|e| {
                    if e.is_instance_of::<pyo3::exceptions::PyValueError>(py) {
                        value_error(
                            e.value(py)
                                .to_string()
                                .replace("the scene's camera.resolution_px is", "a is [W, H] ="),
                        )
                    } else {
                        e
                    }
                })
            };
        let (ra, ta) = size_of("a", a)?;
        let (rb, tb) = size_of("b", b)?;
        let var =
            |name: &str, v: Option<&Bound<'py, PyAny>>, spp: u32| -> PyResult<Vec<[f64; 3]>> {
                match v {
                    Some(v) => variance_of_mean(name, v, spp, w, h),
                    None if bounded.is_some() => Ok(vec![[f64::INFINITY; 3]; ra.len()]),
                    None => Err(value_error(format!(
                        "{name} is required with statistic='normal'"
                    ))),
                }
            };
        let va = var("var_a", var_a, spp_a)?;
        let vb = var("var_b", var_b, spp_b)?;
        let pair =
            RenderPair::new(w, &ra, &va, &rb, &vb).map_err(|e| value_error(e.to_string()))?;
        let pv = match bounded {
            Some(mut o) => {
                o.sample_types = [[ta; 3], [tb; 3]];
                compute(py, || pair.judge_bounded(alpha, &o))?
                    .map_err(|e| value_error(format!("{e} (check sample_max / scene)")))?
            }
            None => compute(py, || pair.judge_normal(alpha))?,
        };
        let d = verdict_dict(py, &pv.verdict)?;
        d.set_item("mean_z2_noisy", pv.mean_z2_noisy)?;
        d.set_item(
            "statistic",
            match pv.statistic {
                PairStatistic::Bounded => "bounded",
                PairStatistic::Normal => "normal",
            },
        )?;
        Ok(d)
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
    m.add_function(wrap_pyfunction!(check_replicates, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    Ok(())
}
