//! Requests: the one place where the rules about what a caller may ask for live (ranges,
//! defaults, what goes with what), shared by every front-end.
//!
//! Each request is a struct of flat, public fields whose names are the shared vocabulary of the
//! command line (`--rotation-deg`) and the Python keywords (`rotation_deg`). A request is
//! validated once, by its own method, which returns the library object it describes or a
//! [`ParamError`] naming the field, the values it allows and the value it got. The front-ends only
//! spell names: the CLI maps flags to fields ([`ParamError::flag`]), Python maps keywords.
//!
//! - [`ApertureParams`], [`ApertureSamples`]: an aperture, and seeded points on it.
//! - [`ShutterParams`], [`ShutterSamples`]: a shutter (or one rolling-shutter row), and seeded
//!   times on it.
//! - [`CheckImage`]: judge a [`JudgedImage`] of a layered scene against the exact oracle;
//!   [`CheckReplicates`]: K ≥ 2 independent renders, any unbiased sampler;
//!   [`SequentialCheck`] / [`SequentialJudge`]: the passes of a progressive render, anytime-valid.
//! - [`Diagnose`]: fit the renderer's effective camera to an image and name the parameter that
//!   differs from the scene's.
//! - [`Project`]: the chief-ray film position of world points, distortion applied.
//! - [`Compare`]: two renders of one scene against each other, when no oracle exists.
//! - [`LensInfo`]: a lens file's cardinal points, pupils and f-numbers.
//! - [`Render`]: the sampling settings of a render; [`Oracle`]: an exact expected image.
//! - Budgets refused before allocating: [`MAX_CAMERA_SAMPLES`], [`MAX_RENDER_PIXELS`],
//!   [`MAX_ORACLE_PIXELS`] (lifted by `allow_large`).
//! - The domains: [`MAX_SPP`], [`TOLERANCE_RANGE`], [`ALPHA_RANGE`], [`MAX_APERTURE_SAMPLES`],
//!   [`MAX_SHUTTER_SAMPLES`].

mod budget;
mod compare;
mod diagnose;
mod judge;
mod lens;
mod project;
mod render;
mod sequential;

pub use budget::{
    MAX_CAMERA_SAMPLES, MAX_EXACT_FRAME_PIXELS, MAX_ORACLE_PIXELS, MAX_RENDER_PIXELS,
};
pub use budget::{check_exact_frames_budget, check_oracle_budget, check_render_budget};
pub use compare::{Compare, CompareImage, Comparison, Variance};
pub use diagnose::{DIAGNOSE_SEARCH_TOLERANCE, Diagnose};
pub use judge::{
    CheckImage, CheckReplicates, ImageCheck, JudgeModel, Judged, JudgedImage, Precomputed,
    ReplicateCheck, UnprovenPixels,
};
mod samples;

pub use lens::{LensInfo, LensInfoError, LensInfoReport};
pub use project::{MAX_PROJECT_POINTS, Project, Projected, Projection, project_point};

pub use render::{MAX_THREADS, ORACLE_DEFAULT_TOLERANCE, Oracle, OracleSummary, Render};
pub use samples::{
    ApertureDraw, ApertureOutline, ApertureParams, ApertureSamples, DEFAULT_BLADES, acceptance_rate,
};
pub use samples::{ShutterCurveName, ShutterParams, ShutterSamples};
pub use sequential::{
    DEFAULT_SEQUENTIAL_MAX_SPP, DETECT_STEPS_RANGE, SequentialCheck, SequentialJudge,
};

/// Largest samples per pixel of a render or of an image to judge (`2^20`).
pub const MAX_SPP: u32 = crate::scene::MAX_SPP;
/// Relative tolerance of the oracle's integration, `[min, max]`: tighter than 1e-9 is below the
/// quadrature's f64 floor, looser than 1e-2 no longer bounds the judge's error (docs/oracle.md).
pub const TOLERANCE_RANGE: [f64; 2] = [1e-9, 1e-2];
/// The oracle's default relative tolerance.
pub const DEFAULT_TOLERANCE: f64 = 1e-5;
/// Family-wise significance level of a judge, `[min, max]`.
pub const ALPHA_RANGE: [f64; 2] = [1e-12, 0.5];
/// A judge's default family-wise significance level.
pub const DEFAULT_ALPHA: f64 = 1e-4;
/// Largest number of aperture points one request draws.
pub const MAX_APERTURE_SAMPLES: u64 = 1_000_000_000;
/// Largest number of shutter times one request draws.
pub const MAX_SHUTTER_SAMPLES: u64 = 100_000_000;

/// A request field outside its domain: `{field} must be {allowed}, got {got}`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, serde::Serialize)]
#[error("{field} must be {allowed}, got {got}")]
pub struct ParamError {
    /// The field, as the Python keyword spells it (`rotation_deg`); two fields that are wrong
    /// together are joined by `/` (`open_s/close_s`).
    pub field: &'static str,
    /// What the field allows, in words (`an integer in [3, 1024]`).
    pub allowed: String,
    /// The value it got, as text.
    pub got: String,
}

impl ParamError {
    /// A field's error.
    pub fn new(field: &'static str, allowed: impl Into<String>, got: impl ToString) -> Self {
        Self {
            field,
            allowed: allowed.into(),
            got: got.to_string(),
        }
    }

    /// The field as the command line spells it: `rotation_deg` → `--rotation-deg`,
    /// `open_s/close_s` → `--open-s/--close-s`.
    #[must_use]
    pub fn flag(&self) -> String {
        self.field
            .split('/')
            .map(|f| format!("--{}", f.replace('_', "-")))
            .collect::<Vec<_>>()
            .join("/")
    }

    /// The message with the command line's spelling of the field.
    #[must_use]
    pub fn flag_message(&self) -> String {
        format!("{} must be {}, got {}", self.flag(), self.allowed, self.got)
    }
}

/// `value` if it is finite and in `[min, max]`.
pub(crate) fn check_range(
    field: &'static str,
    value: f64,
    [min, max]: [f64; 2],
) -> Result<f64, ParamError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(
            field,
            format!("a finite number in [{min}, {max}]"),
            value,
        ))
    }
}

/// `value` if it is in `[min, max]`.
pub(crate) fn check_count(
    field: &'static str,
    value: u64,
    min: u64,
    max: u64,
) -> Result<u64, ParamError> {
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(
            field,
            format!("an integer in [{min}, {max}]"),
            value,
        ))
    }
}

/// `spp` if it is in `1..=MAX_SPP`.
pub(crate) fn check_spp(spp: u32) -> Result<u32, ParamError> {
    if (1..=MAX_SPP).contains(&spp) {
        Ok(spp)
    } else {
        Err(ParamError::new("spp", format!("in 1..={MAX_SPP}"), spp))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_field_in_both_spellings() {
        let e = check_range("rotation_deg", f64::NAN, [0.0, 1.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "rotation_deg must be a finite number in [0, 1], got NaN"
        );
        assert_eq!(
            e.flag_message(),
            "--rotation-deg must be a finite number in [0, 1], got NaN"
        );
        assert_eq!(
            ParamError::new("open_s/close_s", "", 0).flag(),
            "--open-s/--close-s"
        );
    }

    #[test]
    fn domains_include_their_ends_and_nothing_outside() {
        for (v, ok) in [
            (1e-9, true),
            (1e-2, true),
            (0.011, false),
            (9e-10, false),
            (f64::INFINITY, false),
        ] {
            assert_eq!(
                check_range("tolerance", v, TOLERANCE_RANGE).is_ok(),
                ok,
                "{v}"
            );
        }
        assert!(check_spp(0).is_err() && check_spp(MAX_SPP + 1).is_err());
        assert_eq!(check_spp(MAX_SPP), Ok(MAX_SPP));
        assert_eq!(
            check_spp(0).unwrap_err().to_string(),
            "spp must be in 1..=1048576, got 0"
        );
        assert!(check_count("n", 0, 1, 5).is_err() && check_count("n", 5, 1, 5).is_ok());
    }
}

#[cfg(test)]
mod unproven_tests;
