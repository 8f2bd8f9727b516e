//! The sequential check-image request: `camsim check-image --sequential`, Python
//! `camsim.SequentialJudge` (`papers/sequential-judge.md`).

use super::judge::{
    UnprovenPixels, checked_precomputed, checked_unproven, named_in, recorded_accumulator,
    unresolved,
};
use super::{ALPHA_RANGE, DEFAULT_ALPHA, DEFAULT_TOLERANCE, ParamError, TOLERANCE_RANGE};
use super::{JudgedImage, Precomputed, check_range, check_spp};
use crate::oracle::judge::{JudgeOptions, integrate_resolved, is_unproven};
use crate::oracle::sequential::{PassMean, SequentialError, SequentialState, SequentialVerdict};
use crate::oracle::{
    Accumulator, Direction, ExpectedImage, LayeredScene, RayPrecision, camera_alternatives,
    integrate_image,
};
use std::str::FromStr;

/// Default largest total spp the oracle is resolved for (`max_spp`).
pub const DEFAULT_SEQUENTIAL_MAX_SPP: u32 = 1 << 16;
/// Range of `detect_steps`.
pub const DETECT_STEPS_RANGE: [f64; 2] = [0.01, 100.0];
/// The oracle tolerance of the alternatives behind the camera directions.
const DIRECTION_TOLERANCE: f64 = 1e-4;

/// Judge the passes of a progressive render of a layered scene, one pass at a time, with the
/// false-alarm rate at most `alpha` whenever the renderer stops ([`SequentialJudge`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequentialCheck {
    /// Family-wise level over every pass and stopping rule, in [1e-12, 0.5]; default 1e-4.
    pub alpha: f64,
    /// Loosest relative tolerance of the oracle, in [1e-9, 1e-2]; default 1e-5 (tightened until
    /// the oracle is resolved at `max_spp`).
    pub tolerance: Option<f64>,
    /// How the renderer summed its samples; default: what each pass records, else
    /// [`Accumulator::Unknown`].
    pub accumulator: Option<Accumulator>,
    /// Precision of the renderer's rays; default f32.
    pub rays: RayPrecision,
    /// What each pass's image is the mean of; default [`PassMean::Own`].
    pub pass_mean: PassMean,
    /// The largest total spp the oracle is resolved for, in [1, 2^20]; default 65536. More is
    /// still valid (the oracle's error is in the bound), only less powerful.
    pub max_spp: u32,
    /// The change, in direction steps (aperture radius 2 %, focus distance 2 %, blade rotation 2°,
    /// the other shutter curve), that must be found with 90 % probability before the verdict says
    /// pass; in [0.01, 100], default 1.
    pub detect_steps: f64,
    /// What to do with pixels whose oracle error is an estimate, not a proven bound (error kind `Estimate`);
    /// default [`UnprovenPixels::Judge`] (as [`super::CheckImage::unproven_pixels`]).
    pub unproven_pixels: UnprovenPixels,
}

impl Default for SequentialCheck {
    fn default() -> Self {
        Self {
            alpha: DEFAULT_ALPHA,
            tolerance: None,
            accumulator: None,
            rays: RayPrecision::default(),
            pass_mean: PassMean::default(),
            max_spp: DEFAULT_SEQUENTIAL_MAX_SPP,
            detect_steps: 1.0,
            unproven_pixels: UnprovenPixels::Judge,
        }
    }
}

/// A running sequential judgement of one scene: [`SequentialJudge::update`] after each pass.
#[derive(Debug, Clone)]
pub struct SequentialJudge {
    scene_size: [u32; 2],
    state: SequentialState,
    accumulator: Option<Accumulator>,
    expected: ExpectedImage,
}

/// The kind of pass image named `name` ([`PassMean::name`]).
impl FromStr for PassMean {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        named_in("pass_mean", name, Self::ALL, Self::name)
    }
}

impl SequentialCheck {
    /// Check every field that needs no scene (`precomputed`: an expected image will be given).
    pub fn validate(&self, precomputed: bool) -> Result<f64, ParamError> {
        check_range("alpha", self.alpha, ALPHA_RANGE)?;
        check_spp(self.max_spp).map_err(|e| ParamError {
            field: "max_spp",
            ..e
        })?;
        check_range("detect_steps", self.detect_steps, DETECT_STEPS_RANGE)?;
        match (self.tolerance, precomputed) {
            (Some(t), true) => Err(ParamError::new(
                "tolerance",
                "unset with a precomputed expected image (it carries its own)",
                t,
            )),
            (t, _) => check_range("tolerance", t.unwrap_or(DEFAULT_TOLERANCE), TOLERANCE_RANGE),
        }
    }
}

impl SequentialJudge {
    /// Start judging `scene`: the oracle (or `precomputed`, when given) and one oracle integration
    /// per camera direction.
    pub fn new(
        scene: &LayeredScene,
        request: &SequentialCheck,
        precomputed: Option<Precomputed<'_>>,
    ) -> Result<Self, ParamError> {
        let tolerance = request.validate(precomputed.is_some())?;
        let [w, h] = scene.camera.resolution_px;
        super::check_oracle_budget(w, h, false).map_err(|e| ParamError {
            field: "image",
            ..e
        })?;
        let expected = match precomputed {
            Some(p) => checked_precomputed(scene.camera.resolution_px, p)?.clone(),
            None => integrate_resolved(scene, tolerance, request.max_spp)
                .map_err(|e| unresolved(tolerance, &e))?,
        };
        checked_unproven(request.unproven_pixels, &expected)?;
        let skip = request.unproven_pixels == UnprovenPixels::Skip;
        let alternatives: Vec<(Direction, ExpectedImage)> = camera_alternatives(scene)
            .into_iter()
            .map(|(name, s)| {
                let alt = integrate_image(&s, DIRECTION_TOLERANCE);
                (Direction::from_change(name, &expected, &alt), alt)
            })
            .filter(|(d, _)| d.weights.iter().flatten().any(|w| *w != 0.0))
            .collect();
        let pairs: Vec<(Direction, &ExpectedImage)> =
            alternatives.iter().map(|(d, a)| (d.clone(), a)).collect();
        let state = SequentialState::new(
            &expected,
            &pairs,
            request.alpha,
            request.pass_mean,
            request.rays.angle_rad(),
            request.detect_steps,
            &|i| skip && is_unproven(&expected, i),
        )
        .map_err(state_error)?;
        Ok(Self {
            scene_size: [w, h],
            state,
            accumulator: request.accumulator,
            expected,
        })
    }

    /// The expected image judged against.
    #[must_use]
    pub fn expected(&self) -> &ExpectedImage {
        &self.expected
    }

    /// Samples per pixel so far.
    #[must_use]
    pub fn spp(&self) -> u64 {
        self.state.spp()
    }

    /// Add a pass of `spp` samples per pixel (its own, or the total so far for
    /// [`PassMean::Running`]) and return the running verdict.
    pub fn update(
        &mut self,
        image: &JudgedImage<'_>,
        spp: u32,
    ) -> Result<SequentialVerdict, ParamError> {
        let spp = check_spp(spp)?;
        check_size(image, self.scene_size)?;
        let accumulator = match self.accumulator {
            Some(a) => a,
            None => recorded_accumulator(std::slice::from_ref(image))?,
        };
        let options = JudgeOptions {
            sample_types: image.sample_types,
            accumulator,
            ..JudgeOptions::new(spp, 0.5)
        };
        self.state
            .update(image.rgb, u64::from(spp), &options)
            .map_err(state_error)
    }
}

/// `image` has the scene's size `[w, h]`.
fn check_size(image: &JudgedImage<'_>, [w, h]: [u32; 2]) -> Result<(), ParamError> {
    let pixels = w as usize * h as usize;
    if [image.width, image.height] != [w, h] || image.rgb.len() != pixels {
        return Err(ParamError::new(
            "image",
            format!("{w}x{h} px (the scene's camera.resolution_px)"),
            format!(
                "{}x{} px, {} RGB values",
                image.width,
                image.height,
                image.rgb.len()
            ),
        ));
    }
    Ok(())
}

fn state_error(e: SequentialError) -> ParamError {
    match e {
        SequentialError::SppNotIncreasing { got, previous } => ParamError::new(
            "spp",
            format!(
                "above the previous running-mean pass's {previous} (pass_mean \"running\": the total so far)"
            ),
            got,
        ),
        SequentialError::SizeMismatch { got, want } => {
            ParamError::new("image", format!("{want} RGB pixels"), got)
        }
        SequentialError::BadSpp(s) => ParamError::new("spp", "in 1..=1048576", s),
        SequentialError::BadAlpha(a) => ParamError::new("alpha", "in (0, 1)", a),
        SequentialError::BadDirection(d) => ParamError::new("direction", "one weight per pixel", d),
    }
}
