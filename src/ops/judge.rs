//! The check-image request: `camsim check-image`, Python `check_image` and
//! `examples/judge_my_renderer.rs`.

use super::{ALPHA_RANGE, DEFAULT_ALPHA, DEFAULT_TOLERANCE, ParamError, TOLERANCE_RANGE};
use super::{check_range, check_spp};
use crate::io::SampleType;
use crate::oracle::{
    Accumulator, ExpectedImage, JudgeOptions, LayeredScene, RayPrecision, Verdict,
    check_image_with, integrate_image,
};

/// Judge an image of a layered scene against the oracle's exact per-pixel laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckImage {
    /// Samples per pixel of the image, in [1, 2^20] (independent sampling; docs/oracle.md for
    /// others).
    pub spp: u32,
    /// Family-wise significance level, in [1e-12, 0.5]; default 1e-4.
    pub alpha: f64,
    /// Relative tolerance of the oracle, in [1e-9, 1e-2]; default 1e-5. Not with a precomputed
    /// expected image, which carries its own.
    pub tolerance: Option<f64>,
    /// How the renderer summed its samples: f32 (Mitsuba 3, Cycles; the default) or f64.
    pub accumulator: Accumulator,
    /// Precision of the renderer's rays: f32 (the default) or f64.
    pub rays: RayPrecision,
    /// Seed of the randomised-PIT uniforms (any u64); default: a hash of the image's values.
    pub pit_seed: Option<u64>,
    /// Also fit the CoC scale (about 20 extra oracle evaluations); default on.
    pub fit: bool,
}

impl CheckImage {
    /// The request for an image of `spp` samples per pixel with every other field at its default.
    #[must_use]
    pub fn new(spp: u32) -> Self {
        Self {
            spp,
            alpha: DEFAULT_ALPHA,
            tolerance: None,
            accumulator: Accumulator::default(),
            rays: RayPrecision::default(),
            pit_seed: None,
            fit: true,
        }
    }

    /// Validate into the judge's options for an image whose R, G, B are stored as `sample_types`.
    pub fn options(&self, sample_types: [SampleType; 3]) -> Result<JudgeOptions, ParamError> {
        let spp = check_spp(self.spp)?;
        let alpha = check_range("alpha", self.alpha, ALPHA_RANGE)?;
        Ok(JudgeOptions {
            sample_types,
            accumulator: self.accumulator,
            rays: self.rays,
            pit_seed: self.pit_seed,
            ..JudgeOptions::new(spp, alpha)
        })
    }

    /// The oracle tolerance to integrate to, or an error when one is given with a precomputed
    /// expected image.
    pub fn tolerance(&self, precomputed: bool) -> Result<f64, ParamError> {
        match (self.tolerance, precomputed) {
            (Some(t), true) => Err(ParamError::new(
                "tolerance",
                "unset with a precomputed expected image (tolerance does not apply: it carries its own)",
                t,
            )),
            (t, _) => check_range("tolerance", t.unwrap_or(DEFAULT_TOLERANCE), TOLERANCE_RANGE),
        }
    }

    /// Judge `image` (`width`×`height` px, row-major RGB) of `scene`, against `expected` when
    /// given (its identity with the scene is the caller's to check) or a fresh integration.
    pub fn judge(
        &self,
        scene: &LayeredScene,
        image: &JudgedImage<'_>,
        expected: Option<&ExpectedImage>,
    ) -> Result<Verdict, ParamError> {
        let options = self.options(image.sample_types)?;
        let tolerance = self.tolerance(expected.is_some())?;
        let [w, h] = scene.camera.resolution_px;
        same_size("image", [image.width, image.height], [w, h])?;
        if image.rgb.len() != w as usize * h as usize {
            return Err(ParamError::new(
                "image",
                format!("{} RGB pixels ({w}x{h})", w as usize * h as usize),
                image.rgb.len(),
            ));
        }
        let integrated;
        let expected = match expected {
            Some(e) => {
                same_size("expected", [e.width, e.height], [w, h])?;
                e
            }
            None => {
                integrated = integrate_image(scene, tolerance);
                &integrated
            }
        };
        Ok(check_image_with(expected, image.rgb, &options))
    }
}

/// An image to judge: its size, its row-major RGB values and how they were stored.
#[derive(Debug, Clone, Copy)]
pub struct JudgedImage<'a> {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Row-major RGB, row 0 at the top.
    pub rgb: &'a [[f64; 3]],
    /// Sample type of the R, G, B channels in the file (f16 rounding is modelled).
    pub sample_types: [SampleType; 3],
}

fn same_size(field: &'static str, got: [u32; 2], scene: [u32; 2]) -> Result<(), ParamError> {
    if got == scene {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format!(
                "{}x{} px (the scene's camera.resolution_px)",
                scene[0], scene[1]
            ),
            format!("{}x{} px", got[0], got[1]),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bad_field_is_named_and_the_defaults_are_the_documented_ones() {
        let r = CheckImage::new(16);
        assert_eq!((r.alpha, r.tolerance(false), r.fit), (1e-4, Ok(1e-5), true));
        let types = [SampleType::F32; 3];
        let bad = [
            (CheckImage { spp: 0, ..r }, "spp"),
            (CheckImage { alpha: 0.6, ..r }, "alpha"),
            (
                CheckImage {
                    alpha: f64::NAN,
                    ..r
                },
                "alpha",
            ),
        ];
        for (req, field) in bad {
            assert_eq!(req.options(types).unwrap_err().field, field, "{req:?}");
        }
        let t = CheckImage {
            tolerance: Some(1e-3),
            ..r
        };
        assert_eq!(t.tolerance(false), Ok(1e-3));
        assert!(
            t.tolerance(true)
                .unwrap_err()
                .to_string()
                .contains("tolerance does not apply")
        );
        let t = CheckImage {
            tolerance: Some(0.1),
            ..r
        };
        assert_eq!(t.tolerance(false).unwrap_err().field, "tolerance");
        assert_eq!(
            same_size("image", [3, 2], [2, 3]).unwrap_err().got,
            "3x2 px"
        );
    }
}
