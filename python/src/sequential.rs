//! `camsim.SequentialJudge`: the anytime-valid sequential judge of a progressive render
//! (`camsim::ops::SequentialJudge`, `papers/sequential-judge.md`).

use crate::convert::{named, param_error, to_py};
use crate::image::{RgbArg, expected_arg, judged_scene, precomputed};
use crate::{compute, entry};
use camsim::ops::SequentialCheck;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The running judgement of one scene; `update(rgb, spp)` after each pass returns the running
/// verdict as a dict.
#[pyclass(module = "camsim", name = "SequentialJudge", frozen)]
struct SequentialJudge {
    inner: std::sync::Mutex<camsim::ops::SequentialJudge>,
}

#[pymethods]
impl SequentialJudge {
    /// Start judging `scene`: every keyword is a field of `camsim::ops::SequentialCheck` (None
    /// keeps its default).
    #[new]
    #[pyo3(signature = (scene, *, alpha=None, pass_mean=None, detect_steps=None, max_spp=None,
        expected=None, tolerance=None, accumulator=None, rays=None, unproven_pixels=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scene: &Bound<'_, PyAny>,
        alpha: Option<f64>,
        pass_mean: Option<&str>,
        detect_steps: Option<f64>,
        max_spp: Option<u32>,
        expected: Option<&Bound<'_, PyAny>>,
        tolerance: Option<f64>,
        accumulator: Option<&str>,
        rays: Option<&str>,
        unproven_pixels: Option<&str>,
    ) -> PyResult<Self> {
        entry("SequentialJudge.__new__", || {
            let d = SequentialCheck::default();
            let request = SequentialCheck {
                alpha: alpha.unwrap_or(d.alpha),
                tolerance,
                accumulator: named(accumulator)?,
                rays: named(rays)?.unwrap_or(d.rays),
                pass_mean: named(pass_mean)?.unwrap_or(d.pass_mean),
                max_spp: max_spp.unwrap_or(d.max_spp),
                detect_steps: detect_steps.unwrap_or(d.detect_steps),
                unproven_pixels: named(unproven_pixels)?.unwrap_or(d.unproven_pixels),
            };
            let expected = expected_arg(expected)?;
            request.validate(expected.is_some()).map_err(param_error)?;
            let (layered, sha) = judged_scene(scene)?;
            let judge = compute(py, || {
                let pre = expected.as_ref().map(|e| precomputed(e.get(), &sha));
                camsim::ops::SequentialJudge::new(&layered, &request, pre)
            })?
            .map_err(param_error)?;
            Ok(Self {
                inner: std::sync::Mutex::new(judge),
            })
        })
    }

    /// Add a pass: `rgb` (H, W, 3|4) is the mean of `spp` samples (its own, or all so far with
    /// `pass_mean="running"`); returns the running verdict.
    fn update<'py>(
        &self,
        py: Python<'py>,
        rgb: &Bound<'py, PyAny>,
        spp: u32,
    ) -> PyResult<Bound<'py, PyDict>> {
        entry("SequentialJudge.update", || {
            let image = RgbArg::new("rgb", rgb)?;
            let v = compute(py, || {
                let mut judge = self
                    .inner
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                judge.update(&image.judged(), spp)
            })?
            .map_err(param_error)?;
            to_py(py, &v)?.cast_into::<PyDict>().map_err(Into::into)
        })
    }

    /// Samples per pixel judged so far.
    #[getter]
    fn spp(&self) -> PyResult<u64> {
        entry("SequentialJudge.spp", || {
            Ok(self
                .inner
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .spp())
        })
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SequentialJudge>()
}
