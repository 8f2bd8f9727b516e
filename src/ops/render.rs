//! Render and oracle requests: `camsim render|bench|oracle`, Python `render` and `oracle`.

use super::judge::named_in;
use super::{MAX_SPP, ParamError, TOLERANCE_RANGE, check_range};
use crate::oracle::{ExactScene, ExpectedImage, LayeredScene, Shortcuts, integrate_image_observed};
use crate::render::RenderOptions;
use crate::scene::SamplerKind;
use std::str::FromStr;

/// Largest number of worker threads a request may ask for.
pub const MAX_THREADS: usize = 1024;

/// The sampling settings of a render; each `None` keeps the scene's own (`render.spp`, ...).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Render {
    /// Samples per pixel, in [1, 2^20]; default: the scene's `render.spp`.
    pub spp: Option<u32>,
    /// Seed (any u64); default: the scene's `render.seed`.
    pub seed: Option<u64>,
    /// Worker threads, in [1, 1024]; default: all cores.
    pub threads: Option<usize>,
    /// Pixel sampler; default: the scene's `render.sampler`.
    pub sampler: Option<SamplerKind>,
    /// Go over [`super::MAX_CAMERA_SAMPLES`] and [`super::MAX_RENDER_PIXELS`]; default `false`.
    pub allow_large: bool,
}

impl Render {
    /// Refuse, before anything is allocated, a render of `scene` over the budgets
    /// ([`super::check_render_budget`]) unless `allow_large`.
    pub fn check_budget(&self, scene: &crate::scene::Scene) -> Result<(), ParamError> {
        let spp = self.spp.unwrap_or(scene.render.spp);
        let (w, h) = (scene.camera.width_px, scene.camera.height_px);
        super::check_render_budget(w, h, spp, self.allow_large)
    }

    /// Validate into render options (no progress reporting, automatic SIMD width).
    pub fn options(&self) -> Result<RenderOptions, ParamError> {
        if let Some(n) = self.spp.filter(|n| !(1..=MAX_SPP).contains(n)) {
            return Err(ParamError::new(
                "spp",
                format!("an integer in [1, {MAX_SPP}]"),
                n,
            ));
        }
        if let Some(t) = self.threads.filter(|t| !(1..=MAX_THREADS).contains(t)) {
            return Err(ParamError::new(
                "threads",
                format!("an integer in [1, {MAX_THREADS}]"),
                t,
            ));
        }
        Ok(RenderOptions {
            spp: self.spp,
            seed: self.seed,
            sampler: self.sampler,
            threads: self.threads,
            ..RenderOptions::default()
        })
    }
}

/// The pixel sampler named `name` ([`SamplerKind::name`]: `independent`, `stratified`, `sobol`).
impl FromStr for SamplerKind {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        let all = [Self::Independent, Self::Stratified, Self::Sobol];
        named_in("sampler", name, all, Self::name)
    }
}

/// The oracle's default relative tolerance for a stored expected image (`camsim oracle`): one
/// decade tighter than the judge's own ([`super::DEFAULT_TOLERANCE`]), since a stored image is
/// judged against many times.
pub const ORACLE_DEFAULT_TOLERANCE: f64 = 1e-6;

/// An exact expected image of a layered scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oracle {
    /// Relative tolerance of every outcome probability (absolute below 1e-3), in [1e-9, 1e-2];
    /// default 1e-6.
    pub tolerance: f64,
    /// Take the constant-footprint and single-outcome shortcuts (default); `false` integrates
    /// every pixel and piece in full (slow; the reference the shortcuts are tested against).
    pub shortcuts: bool,
    /// Go over [`super::MAX_ORACLE_PIXELS`]; default `false`.
    pub allow_large: bool,
}

impl Default for Oracle {
    fn default() -> Self {
        Self {
            tolerance: ORACLE_DEFAULT_TOLERANCE,
            shortcuts: true,
            allow_large: false,
        }
    }
}

impl Oracle {
    /// Check every field that needs no scene (the tolerance), so that a front-end names a bad one
    /// before it reads the scene.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("tolerance", self.tolerance, TOLERANCE_RANGE).map(drop)
    }

    /// Validate and integrate.
    pub fn integrate(&self, scene: &LayeredScene) -> Result<ExpectedImage, ParamError> {
        self.integrate_observed(scene, &|_, _| {})
    }

    /// [`Oracle::integrate`], calling `progress(pixels done, pixels)` as pixels finish (from
    /// worker threads); the image is the same.
    pub(crate) fn integrate_observed(
        &self,
        scene: &LayeredScene,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<ExpectedImage, ParamError> {
        let (tolerance, shortcuts) = self.checked(scene.camera.resolution_px)?;
        Ok(integrate_image_observed(
            scene, tolerance, shortcuts, progress,
        ))
    }

    /// Validate and integrate a scene of any exact class (per channel with chromatic aberration,
    /// [`crate::oracle::channels`]).
    pub fn integrate_exact(&self, scene: &ExactScene) -> Result<ExpectedImage, ParamError> {
        self.integrate_exact_observed(scene, &|_, _| {})
    }

    /// [`Oracle::integrate_exact`] with progress as `Oracle::integrate_observed` (per channel:
    /// each pixel is reported once per channel, [`ExactScene::scene_count`] times in all).
    pub fn integrate_exact_observed(
        &self,
        scene: &ExactScene,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<ExpectedImage, ParamError> {
        let (tolerance, shortcuts) = self.checked(scene.resolution_px())?;
        Ok(scene.integrate_observed(tolerance, shortcuts, progress))
    }

    fn checked(&self, [w, h]: [u32; 2]) -> Result<(f64, Shortcuts), ParamError> {
        self.validate()?;
        super::check_oracle_budget(w, h, self.allow_large)?;
        let shortcuts = if self.shortcuts {
            Shortcuts::On
        } else {
            Shortcuts::Off
        };
        Ok((self.tolerance, shortcuts))
    }
}

/// What `camsim oracle --json` reports about an expected image.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OracleSummary {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Layers of the scene.
    pub layers: usize,
    /// Distinct sample outcomes of the scene.
    pub outcomes: usize,
    /// The relative tolerance it was integrated to.
    pub tolerance: f64,
    /// Pixels whose quadrature hit its subdivision cap before the tolerance.
    pub unconverged_pixels: usize,
}

impl OracleSummary {
    /// The summary of `expected`, integrated from `scene`.
    #[must_use]
    pub fn new(scene: &LayeredScene, expected: &ExpectedImage) -> Self {
        Self::with_layers(scene.layers.len(), expected)
    }

    /// The summary of `expected`, integrated from `scene` (any exact class).
    #[must_use]
    pub fn of_exact(scene: &ExactScene, expected: &ExpectedImage) -> Self {
        Self::with_layers(scene.layer_count(), expected)
    }

    fn with_layers(layers: usize, expected: &ExpectedImage) -> Self {
        Self {
            width: expected.width,
            height: expected.height,
            layers,
            outcomes: expected.outcomes.len(),
            tolerance: expected.tolerance,
            unconverged_pixels: expected.unconverged_pixels,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_fields_out_of_range_are_named_and_none_keeps_the_scene() {
        let bad = [
            (
                Render {
                    spp: Some(0),
                    ..Render::default()
                },
                "spp",
            ),
            (
                Render {
                    spp: Some(MAX_SPP + 1),
                    ..Render::default()
                },
                "spp",
            ),
            (
                Render {
                    threads: Some(0),
                    ..Render::default()
                },
                "threads",
            ),
            (
                Render {
                    threads: Some(MAX_THREADS + 1),
                    ..Render::default()
                },
                "threads",
            ),
        ];
        for (r, field) in bad {
            assert_eq!(r.options().err().unwrap().field, field, "{r:?}");
        }
        let o = Render {
            spp: Some(MAX_SPP),
            threads: Some(1),
            ..Render::default()
        }
        .options()
        .unwrap();
        assert_eq!((o.spp, o.seed, o.threads), (Some(MAX_SPP), None, Some(1)));
        assert_eq!("sobol".parse::<SamplerKind>(), Ok(SamplerKind::Sobol));
        assert_eq!(
            "halton".parse::<SamplerKind>().unwrap_err().to_string(),
            "sampler must be one of \"independent\", \"stratified\", \"sobol\", got \"halton\""
        );
    }
}
