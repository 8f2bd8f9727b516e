//! The diagnosis request: `camsim check-image --diagnose` and Python `camsim.diagnose`
//! ([`crate::oracle::diagnose`], `papers/diagnosis.md`).

use super::judge::JudgedImage;
use super::{ALPHA_RANGE, DEFAULT_ALPHA, DEFAULT_TOLERANCE, ParamError, check_range, check_spp};
use crate::oracle::diagnose::{DiagnoseOptions, Diagnosis, PARAMETERS, diagnose};
use crate::oracle::judge::integrate_resolved;
use crate::oracle::{ExpectedImage, layered_from_scene};
use crate::scene::Scene;

/// Fit the renderer's effective camera to an image and name the parameter that differs.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnose {
    /// Samples per pixel of the image, in [1, 2^20] (independent sampling).
    pub spp: u32,
    /// Family-wise level over every parameter tested, in [1e-12, 0.5]; default 1e-4 (the
    /// judge's).
    pub alpha: f64,
    /// Relative tolerance of the oracle during the search, in [1e-9, 1e-2]; default 1e-3. The
    /// p-values use oracles at the judge's resolved tolerance whatever it is.
    pub search_tolerance: f64,
    /// The parameters to try, by name (`PARAMETERS`); empty (the default): every one that
    /// applies to the scene.
    pub only: Vec<String>,
}

/// The default search tolerance of [`Diagnose`].
pub const DIAGNOSE_SEARCH_TOLERANCE: f64 = 1e-3;

impl Diagnose {
    /// The request for an `spp`-spp image with the defaults.
    #[must_use]
    pub fn new(spp: u32) -> Self {
        Self {
            spp,
            alpha: DEFAULT_ALPHA,
            search_tolerance: DIAGNOSE_SEARCH_TOLERANCE,
            only: Vec::new(),
        }
    }

    /// Check the fields that need no image.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.options().map(|_| ())
    }

    /// The validated options of the diagnosis.
    pub(crate) fn options(&self) -> Result<DiagnoseOptions, ParamError> {
        Ok(DiagnoseOptions {
            spp: check_spp(self.spp)?,
            alpha: check_range("alpha", self.alpha, ALPHA_RANGE)?,
            search_tolerance: check_range(
                "search_tolerance",
                self.search_tolerance,
                super::TOLERANCE_RANGE,
            )?,
            only: self
                .only
                .iter()
                .map(|n| parameter_from_name(n))
                .collect::<Result<_, _>>()?,
        })
    }

    /// Diagnose `image` of `scene`; `expected` is the scene's oracle when the caller has one
    /// (check-image's), else it is integrated to the judge's resolution.
    pub fn run(
        &self,
        scene: &Scene,
        image: &JudgedImage<'_>,
        expected: Option<&ExpectedImage>,
    ) -> Result<Diagnosis, ParamError> {
        let o = self.options()?;
        let layered = layered_from_scene(scene).map_err(|e| {
            ParamError::new("scene", "a layered scene (the oracle's exact class)", e)
        })?;
        let [w, h] = layered.camera.resolution_px;
        let pixels = w as usize * h as usize;
        if [image.width, image.height] != [w, h] || image.rgb.len() != pixels {
            return Err(ParamError::new(
                "image",
                format!("{w}x{h} px (the scene's camera.resolution_px)"),
                format!("{}x{} px", image.width, image.height),
            ));
        }
        super::check_oracle_budget(w, h, false)?;
        let owned;
        let expected = match expected {
            Some(e) => e,
            None => {
                owned = integrate_resolved(&layered, DEFAULT_TOLERANCE, o.spp).map_err(|e| {
                    ParamError::new("tolerance", "a scene the oracle resolves at this spp", e)
                })?;
                &owned
            }
        };
        diagnose(scene, image.rgb, expected, &o)
            .map_err(|e| ParamError::new("scene", "a layered scene", e))
    }
}

/// The parameter named `name` ([`PARAMETERS`]).
pub(crate) fn parameter_from_name(name: &str) -> Result<&'static str, ParamError> {
    PARAMETERS.into_iter().find(|p| *p == name).ok_or_else(|| {
        ParamError::new(
            "only",
            super::judge::one_of(PARAMETERS),
            format!("{name:?}"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_ranges() {
        let d = Diagnose::new(64);
        assert_eq!((d.alpha, d.search_tolerance), (1e-4, 1e-3));
        assert!(d.validate().is_ok());
        let bad = Diagnose {
            alpha: 0.9,
            ..d.clone()
        };
        assert_eq!(bad.validate().unwrap_err().field, "alpha");
        let bad = Diagnose {
            search_tolerance: 0.5,
            ..d.clone()
        };
        assert_eq!(bad.validate().unwrap_err().field, "search_tolerance");
        let bad = Diagnose {
            only: vec!["aperture".into()],
            ..d
        };
        assert_eq!(bad.validate().unwrap_err().field, "only");
        assert_eq!(Diagnose::new(0).validate().unwrap_err().field, "spp");
    }
}
