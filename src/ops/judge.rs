//! The check-image requests: `camsim check-image` (with and without `--replicates`), Python
//! `check_image` and `examples/judge_my_renderer.rs`.

use super::{ALPHA_RANGE, DEFAULT_ALPHA, DEFAULT_TOLERANCE, ParamError, TOLERANCE_RANGE};
use super::{check_range, check_spp};
use crate::io::SampleType;
use crate::oracle::judge::{
    CocFit, JudgeOptions, ResolutionError, check_image_without, fit_coc_scale, integrate_resolved,
    is_unproven, resolution_ratio,
};
use crate::oracle::noise_scale::{NoiseScaleMismatch, noise_scale_mismatch};
use crate::oracle::replicates::check_replicates_without;
use crate::oracle::{
    Accumulator, ExactScene, ExpectedImage, LayeredScene, RayPrecision, ReplicateVerdict, Verdict,
    camera_directions,
};
use std::borrow::Cow;
use std::str::FromStr;

/// Judge an image of a layered scene against the oracle's exact per-pixel laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckImage {
    /// Samples per pixel of the image, in [1, 2^20] (independent sampling; docs/oracle.md for
    /// others).
    pub spp: u32,
    /// Family-wise significance level, in [1e-12, 0.5]; default 1e-4.
    pub alpha: f64,
    /// Loosest relative tolerance of the oracle, in [1e-9, 1e-2]; default 1e-5. The judge tightens
    /// the integration from there until the oracle's error is negligible at `spp`. Not with a
    /// precomputed expected image, which carries its own.
    pub tolerance: Option<f64>,
    /// How the renderer summed its samples; default: what the image records
    /// ([`JudgedImage::accumulator`]), else [`Accumulator::Unknown`] (the loosest).
    pub accumulator: Option<Accumulator>,
    /// Precision of the renderer's rays; default f32.
    pub rays: RayPrecision,
    /// Seed of the randomised-PIT uniforms (any u64); default: a hash of the image's values.
    pub pit_seed: Option<u64>,
    /// Also fit the CoC scale (about 20 extra oracle evaluations at tolerance 1e-3); default on.
    pub fit: bool,
    /// What to do with pixels whose oracle error is the quadrature's estimate, not a proven
    /// bound; default [`UnprovenPixels::Judge`].
    pub unproven_pixels: UnprovenPixels,
}

/// Judge K ≥ 2 independent renders of a layered scene, by any unbiased sampler (QMC included),
/// against the oracle ([`crate::oracle::replicates`]): [`CheckImage`]'s fields without the PIT
/// seed and the CoC fit, which do not apply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckReplicates {
    /// Samples per pixel of each replicate, in [1, 2^20].
    pub spp: u32,
    /// Family-wise significance level, in [1e-12, 0.5]; default 1e-4.
    pub alpha: f64,
    /// As [`CheckImage::tolerance`].
    pub tolerance: Option<f64>,
    /// As [`CheckImage::accumulator`]; replicates that record different ones are refused.
    pub accumulator: Option<Accumulator>,
    /// Precision of the renderer's rays; default f32.
    pub rays: RayPrecision,
    /// As [`CheckImage::unproven_pixels`].
    pub unproven_pixels: UnprovenPixels,
}

/// What a judge does with the pixels whose oracle error is the quadrature's a-posteriori
/// estimate, not a proven bound (error kind `Estimate`: a layer moving under a sphere focus, or a pixel
/// past a closed form's budget; `docs/oracle.md`, "The oracle's error").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnprovenPixels {
    /// Judge them with the estimate as if it were a bound (the verdict then rests on it).
    #[default]
    Judge,
    /// Leave them out of every statistic: the verdict's oracle errors are all proven; it cannot
    /// raise a false alarm the full verdict would not risk, it only costs power.
    Skip,
    /// Refuse to judge an image with any such pixel.
    Refuse,
}

impl UnprovenPixels {
    /// Every mode, in the order the CLI lists them.
    pub const ALL: [UnprovenPixels; 3] = [Self::Judge, Self::Skip, Self::Refuse];

    /// The name used by the CLI and Python (`judge`, `skip`, `refuse`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Judge => "judge",
            Self::Skip => "skip",
            Self::Refuse => "refuse",
        }
    }
}

/// The mode named `name` ([`UnprovenPixels::name`]).
impl FromStr for UnprovenPixels {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        named_in("unproven_pixels", name, Self::ALL, Self::name)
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
    /// The accumulator the file records (its `camsim/accumulator` attribute), if any.
    pub accumulator: Option<&'a str>,
}

/// A stored oracle of a scene (`camsim oracle --out`, Python `camsim.oracle`) to judge against
/// instead of integrating one; refused unless it was computed for the judged scene.
#[derive(Debug, Clone, Copy)]
pub struct Precomputed<'a> {
    /// The expected image.
    pub expected: &'a ExpectedImage,
    /// [`crate::io::scene_sha256`] of the scene it was computed for.
    pub computed_for_sha256: &'a str,
    /// [`crate::io::scene_sha256`] of the scene being judged.
    pub scene_sha256: &'a str,
}

/// What the judge assumed about the renderer and the oracle, shared by both results.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JudgeModel {
    /// Samples per pixel judged.
    pub spp: u32,
    /// Pixels of the image (of each replicate).
    pub pixels: usize,
    /// Storage of R, G, B (the coarsest over replicates): `f16`, `f32`, `u32` or `f64`.
    pub sample_types: [&'static str; 3],
    /// The accumulation model ([`Accumulator::name`]).
    pub accumulator: &'static str,
    /// The ray precision ([`RayPrecision::name`]).
    pub rays: &'static str,
    /// The relative tolerance the oracle was integrated to.
    pub oracle_tolerance: f64,
    /// The oracle's error over the judge's target at `spp` (`resolution_ratio`; ≤ 1 unless a
    /// coarser precomputed oracle was given).
    pub oracle_resolution: f64,
    /// Pixels of the oracle whose error is the quadrature's estimate, not a proven bound
    /// ([`ExpectedImage::estimated_error_pixels`](crate::oracle::ExpectedImage)), whether judged
    /// or skipped (`unproven_pixels`): `oracle_proven` says whether any entered the verdict.
    pub oracle_estimated_pixels: usize,
    /// Pixels whose proven bound stayed above the judge's target (a sphere focus past its
    /// subdivision cap, [`ExpectedImage::loose_bound_pixels`](crate::oracle::ExpectedImage)):
    /// judged conservatively, with the bound as slack.
    pub oracle_loose_bound_pixels: usize,
    /// The request's [`UnprovenPixels`] mode (`judge`, `skip`, `refuse`).
    pub unproven_pixels: &'static str,
    /// Every oracle error that entered the verdict is a proven bound: no pixel with an estimated
    /// error was judged (none in the image, or all skipped). The verdict's other assumptions
    /// (renderer model, PIT seed) are listed in `docs/oracle.md`, "What is proven and what is
    /// measured".
    pub oracle_proven: bool,
}

/// The result of [`CheckImage`]: the verdict, the model it assumed and the CoC fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ImageCheck {
    /// The verdict (serialised flat, without its z image).
    #[serde(flatten)]
    pub verdict: Verdict,
    /// What was assumed.
    #[serde(flatten)]
    pub model: JudgeModel,
    /// The CoC-scale fit, when [`CheckImage::fit`] is on.
    pub coc_fit: Option<CocFit>,
    /// The image's noise is far from what `spp` predicts (a wrong spp, not a wrong lens); the
    /// fit's scale then means nothing. Only with the fit.
    pub noise_mismatch: Option<NoiseScaleMismatch>,
    /// The fitted CoC scale when it means something (fit on, identifiable, no noise mismatch):
    /// 1.05 reads "your CoC is 5 % too large".
    pub(crate) coc_scale: Option<f64>,
}

/// The result of [`CheckReplicates`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReplicateCheck {
    /// The verdict (serialised flat).
    #[serde(flatten)]
    pub verdict: ReplicateVerdict,
    /// What was assumed.
    #[serde(flatten)]
    pub model: JudgeModel,
}

/// A result and the expected image it was judged against (integrated, or the precomputed one).
#[derive(Debug, Clone)]
pub struct Judged<'e, R> {
    /// The result.
    pub result: R,
    /// The expected image.
    pub expected: Cow<'e, ExpectedImage>,
}

/// The oracle's error target of the fit: Σz² at trial scales needs no finer oracle than this.
const FIT_TOLERANCE: f64 = 1e-3;
/// The oracle tolerance of the camera directions of the replicate judge.
const DIRECTION_TOLERANCE: f64 = 1e-4;

impl CheckImage {
    /// The request for an image of `spp` samples per pixel with every other field at its default.
    #[must_use]
    pub fn new(spp: u32) -> Self {
        Self {
            spp,
            alpha: DEFAULT_ALPHA,
            tolerance: None,
            accumulator: None,
            rays: RayPrecision::default(),
            pit_seed: None,
            fit: true,
            unproven_pixels: UnprovenPixels::Judge,
        }
    }

    fn common(&self) -> Common {
        self.replicates().common()
    }

    /// The replicate request with this request's shared fields (the PIT seed and the fit do not
    /// apply to replicates).
    #[must_use]
    pub fn replicates(&self) -> CheckReplicates {
        CheckReplicates {
            spp: self.spp,
            alpha: self.alpha,
            tolerance: self.tolerance,
            accumulator: self.accumulator,
            rays: self.rays,
            unproven_pixels: self.unproven_pixels,
        }
    }

    /// Check the fields that need no image (spp, alpha, tolerance; `precomputed`: an expected
    /// image will be given), so a front-end can refuse bad flags before reading files.
    /// [`CheckImage::check`] checks them again.
    pub fn validate(&self, precomputed: bool) -> Result<(), ParamError> {
        self.common().fields(precomputed).map(|_| ())
    }

    /// Judge `image` of `scene` against `precomputed` when given, else a fresh integration.
    pub fn check<'e>(
        &self,
        scene: &LayeredScene,
        image: &JudgedImage<'_>,
        precomputed: Option<Precomputed<'e>>,
    ) -> Result<Judged<'e, ImageCheck>, ParamError> {
        self.check_subject(Subject::One(scene), image, precomputed)
    }

    /// Judge `image` of a scene in any exact class: as [`CheckImage::check`] for one layered
    /// scene; with chromatic aberration against each channel's exact law
    /// ([`crate::oracle::channels`]), without the CoC fit (one lens scale does not describe three
    /// lenses: `coc_fit` is None).
    pub fn check_exact<'e>(
        &self,
        scene: &ExactScene,
        image: &JudgedImage<'_>,
        precomputed: Option<Precomputed<'e>>,
    ) -> Result<Judged<'e, ImageCheck>, ParamError> {
        let subject = match scene.layered() {
            Some(one) => Subject::One(one),
            None => Subject::Exact(scene),
        };
        self.check_subject(subject, image, precomputed)
    }

    fn check_subject<'e>(
        &self,
        subject: Subject<'_>,
        image: &JudgedImage<'_>,
        precomputed: Option<Precomputed<'e>>,
    ) -> Result<Judged<'e, ImageCheck>, ParamError> {
        let (mut options, model) = self.common().prepare(subject, &[*image], precomputed)?;
        options.pit_seed = self.pit_seed;
        let expected = model.expected;
        let skip = self.unproven_pixels == UnprovenPixels::Skip;
        let verdict = check_image_without(&expected, image.rgb, &options, &|i| {
            skip && is_unproven(&expected, i)
        });
        let fit_scene = match subject {
            Subject::One(scene) if self.fit => Some(scene),
            _ => None,
        };
        let (coc_fit, noise_mismatch) = if let Some(scene) = fit_scene {
            let fit = fit_coc_scale(scene, image.rgb, options.spp, FIT_TOLERANCE);
            // The entries with sampling noise (the verdict's global degrees of freedom): a
            // noiseless entry adds 0 to Σz², so counting it would read a right render as "less
            // noisy".
            let noisy_entries = verdict.channels.iter().map(|t| t.dof).sum();
            let noise = noise_scale_mismatch(fit.chi2_at_fit, noisy_entries, options.spp);
            (Some(fit), noise)
        } else {
            (None, None)
        };
        let coc_scale = coc_fit
            .filter(|f| f.identifiable && noise_mismatch.is_none())
            .map(|f| f.scale);
        Ok(Judged {
            result: ImageCheck {
                verdict,
                model: model.summary,
                coc_fit,
                noise_mismatch,
                coc_scale,
            },
            expected,
        })
    }
}

/// What a judge integrates: one layered scene, or a scene of any exact class.
#[derive(Clone, Copy)]
enum Subject<'a> {
    One(&'a LayeredScene),
    Exact(&'a ExactScene),
}

impl Subject<'_> {
    fn resolution_px(self) -> [u32; 2] {
        match self {
            Self::One(s) => s.camera.resolution_px,
            Self::Exact(s) => s.resolution_px(),
        }
    }

    fn integrate_resolved(
        self,
        tolerance: f64,
        spp: u32,
    ) -> Result<ExpectedImage, ResolutionError> {
        match self {
            Self::One(s) => integrate_resolved(s, tolerance, spp),
            Self::Exact(s) => s.integrate_resolved(tolerance, spp),
        }
    }
}

impl CheckReplicates {
    /// The request for replicates of `spp` samples per pixel with every other field at its
    /// default.
    #[must_use]
    pub fn new(spp: u32) -> Self {
        CheckImage::new(spp).replicates()
    }

    /// As [`CheckImage::validate`].
    pub fn validate(&self, precomputed: bool) -> Result<(), ParamError> {
        self.common().fields(precomputed).map(|_| ())
    }

    fn common(&self) -> Common {
        let Self {
            spp,
            alpha,
            tolerance,
            accumulator,
            rays,
            unproven_pixels,
        } = *self;
        Common {
            spp,
            alpha,
            tolerance,
            accumulator,
            rays,
            unproven_pixels,
        }
    }

    /// Judge the `replicates` (K ≥ 2, one size) of `scene` against `precomputed` when given, else
    /// a fresh integration.
    pub fn check<'e>(
        &self,
        scene: &LayeredScene,
        replicates: &[JudgedImage<'_>],
        precomputed: Option<Precomputed<'e>>,
    ) -> Result<Judged<'e, ReplicateCheck>, ParamError> {
        if replicates.len() < 2 {
            return Err(ParamError::new(
                "replicates",
                "at least 2 images (independent renders)",
                replicates.len(),
            ));
        }
        let (options, model) =
            self.common()
                .prepare(Subject::One(scene), replicates, precomputed)?;
        let expected = model.expected;
        let directions = camera_directions(scene, &expected, DIRECTION_TOLERANCE);
        let images: Vec<Vec<[f64; 3]>> = replicates.iter().map(|r| r.rgb.to_vec()).collect();
        let skip = self.unproven_pixels == UnprovenPixels::Skip;
        let left_out = |i| skip && is_unproven(&expected, i);
        let verdict =
            check_replicates_without(&expected, &directions, &images, &options, &left_out)
                .map_err(|e| ParamError::new("replicates", "independent renders of one size", e))?;
        Ok(Judged {
            result: ReplicateCheck {
                verdict,
                model: model.summary,
            },
            expected,
        })
    }
}

/// The fields both requests share.
struct Common {
    spp: u32,
    alpha: f64,
    tolerance: Option<f64>,
    accumulator: Option<Accumulator>,
    rays: RayPrecision,
    unproven_pixels: UnprovenPixels,
}

/// The oracle a judge runs against, and its summary.
struct Prepared<'e> {
    expected: Cow<'e, ExpectedImage>,
    summary: JudgeModel,
}

impl Common {
    /// Validate every field, the images against the scene and the oracle; then integrate the
    /// oracle unless one is given. The images' coarsest sample type sets the rounding slack.
    fn prepare<'e>(
        &self,
        scene: Subject<'_>,
        images: &[JudgedImage<'_>],
        precomputed: Option<Precomputed<'e>>,
    ) -> Result<(JudgeOptions, Prepared<'e>), ParamError> {
        let (spp, alpha, tolerance) = self.fields(precomputed.is_some())?;
        let [w, h] = scene.resolution_px();
        for image in images {
            same_image_size([w, h], image)?;
        }
        super::check_oracle_budget(w, h, false).map_err(|e| {
            ParamError::new(
                "image",
                format!(
                    "at most {} px (MAX_ORACLE_PIXELS); judge a crop",
                    super::MAX_ORACLE_PIXELS
                ),
                e.got,
            )
        })?;
        let accumulator = match self.accumulator {
            Some(a) => a,
            None => recorded_accumulator(images)?,
        };
        let sample_types: [SampleType; 3] = std::array::from_fn(|c| {
            images
                .iter()
                .map(|i| i.sample_types[c])
                .max_by(|a, b| a.rounding(1.0).total_cmp(&b.rounding(1.0)))
                .unwrap_or_default()
        });
        let expected = match precomputed {
            Some(p) => Cow::Borrowed(checked_precomputed([w, h], p)?),
            None => Cow::Owned(
                scene
                    .integrate_resolved(tolerance, spp)
                    .map_err(|e| unresolved(tolerance, &e))?,
            ),
        };
        let unproven = checked_unproven(self.unproven_pixels, &expected)?;
        let options = JudgeOptions {
            sample_types,
            accumulator,
            rays: self.rays,
            ..JudgeOptions::new(spp, alpha)
        };
        let summary = JudgeModel {
            spp,
            pixels: images.first().map_or(0, |i| i.rgb.len()),
            sample_types: sample_types.map(SampleType::name),
            accumulator: accumulator.name(),
            rays: self.rays.name(),
            oracle_tolerance: expected.tolerance,
            oracle_resolution: resolution_ratio(&expected, spp),
            oracle_estimated_pixels: unproven,
            oracle_loose_bound_pixels: expected.loose_bound_pixels(),
            unproven_pixels: self.unproven_pixels.name(),
            oracle_proven: unproven == 0 || self.unproven_pixels == UnprovenPixels::Skip,
        };
        Ok((options, Prepared { expected, summary }))
    }

    /// The validated spp, alpha and starting tolerance.
    fn fields(&self, precomputed: bool) -> Result<(u32, f64, f64), ParamError> {
        let spp = check_spp(self.spp)?;
        let alpha = check_range("alpha", self.alpha, ALPHA_RANGE)?;
        Ok((spp, alpha, self.start_tolerance(precomputed)?))
    }

    /// The tolerance to start integrating at, or an error when one is given with a precomputed
    /// expected image.
    fn start_tolerance(&self, precomputed: bool) -> Result<f64, ParamError> {
        match (self.tolerance, precomputed) {
            (Some(t), true) => Err(ParamError::new(
                "tolerance",
                "unset with a precomputed expected image (tolerance does not apply: it carries its own)",
                t,
            )),
            (t, _) => check_range("tolerance", t.unwrap_or(DEFAULT_TOLERANCE), TOLERANCE_RANGE),
        }
    }
}

pub(super) fn unresolved(tolerance: f64, e: &ResolutionError) -> ParamError {
    ParamError::new(
        "tolerance",
        "a tolerance the oracle resolves at this spp (see docs/oracle.md)",
        format!("{tolerance:e}: {e}"),
    )
}

/// The accumulator the images record ([`Accumulator::Unknown`] where none does); images that
/// record different ones are refused, since one model must hold for all.
pub(super) fn recorded_accumulator<'a>(
    images: &[JudgedImage<'a>],
) -> Result<Accumulator, ParamError> {
    fn name<'a>(i: &JudgedImage<'a>) -> &'a str {
        i.accumulator.unwrap_or(Accumulator::Unknown.name())
    }
    let first = images.first().map_or(Accumulator::Unknown.name(), name);
    if let Some(other) = images.iter().map(name).find(|n| *n != first) {
        return Err(ParamError::new(
            "accumulator",
            format!("given when the images record different accumulators ({first:?}, {other:?})"),
            "none",
        ));
    }
    Accumulator::from_str(first).map_err(|e| ParamError {
        allowed: format!(
            "given when the image records an unknown one ({}: {})",
            crate::io::ACCUMULATOR_ATTRIBUTE,
            e.allowed
        ),
        got: "none".into(),
        ..e
    })
}

/// The accumulator named `name` ([`Accumulator::name`]).
impl FromStr for Accumulator {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        named_in("accumulator", name, Self::ALL, Self::name)
    }
}

/// The ray precision named `name` ([`RayPrecision::name`]).
impl FromStr for RayPrecision {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        named_in("rays", name, Self::ALL, Self::name)
    }
}

/// The one of `all` whose `name_of` is `name`, else `field`'s error listing every name.
pub(super) fn named_in<T: Copy, const N: usize>(
    field: &'static str,
    name: &str,
    all: [T; N],
    name_of: fn(T) -> &'static str,
) -> Result<T, ParamError> {
    all.into_iter()
        .find(|&t| name_of(t) == name)
        .ok_or_else(|| ParamError::new(field, one_of(all.map(name_of)), format!("{name:?}")))
}

/// `one of "a", "b", "c"`.
pub(super) fn one_of<const N: usize>(names: [&str; N]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    format!("one of {}", quoted.join(", "))
}

fn same_image_size([w, h]: [u32; 2], image: &JudgedImage<'_>) -> Result<(), ParamError> {
    same_size("image", [image.width, image.height], [w, h])?;
    if image.rgb.len() == w as usize * h as usize {
        Ok(())
    } else {
        Err(ParamError::new(
            "image",
            format!("{} RGB pixels ({w}x{h})", w as usize * h as usize),
            image.rgb.len(),
        ))
    }
}

pub(super) fn checked_precomputed<'e>(
    resolution_px: [u32; 2],
    p: Precomputed<'e>,
) -> Result<&'e ExpectedImage, ParamError> {
    if p.computed_for_sha256 != p.scene_sha256 {
        return Err(ParamError::new(
            "expected",
            format!(
                "an oracle of this scene (scene_sha256 {}, the {})",
                p.scene_sha256,
                crate::io::SCENE_HASH_NAME
            ),
            format!("one computed for scene_sha256 {}", p.computed_for_sha256),
        ));
    }
    let e = p.expected;
    same_size("expected", [e.width, e.height], resolution_px)?;
    Ok(e)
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

/// The number of pixels of `expected` with an estimated oracle error, or the error of a request
/// (in `mode`) that refuses them, or would skip every pixel.
pub(super) fn checked_unproven(
    mode: UnprovenPixels,
    expected: &ExpectedImage,
) -> Result<usize, ParamError> {
    let pixels = expected.mean.len();
    let unproven = (0..pixels).filter(|&i| is_unproven(expected, i)).count();
    let refused = |allowed: String| {
        Err(ParamError::new(
            "unproven_pixels",
            allowed,
            format!("{:?}", mode.name()),
        ))
    };
    match mode {
        UnprovenPixels::Refuse if unproven > 0 => refused(format!(
            "\"judge\" or \"skip\" for this scene: the oracle's error is the quadrature's estimate, not a proven bound, on {unproven} of {pixels} px (a layer moving under a sphere focus, or a pixel past a closed form's budget)"
        )),
        UnprovenPixels::Skip if unproven == pixels && pixels > 0 => refused(format!(
            "\"judge\" for this scene: the oracle's error is an estimate on all {pixels} px, so skipping them leaves nothing to judge"
        )),
        _ => Ok(unproven),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_documented_ones_and_names_parse() {
        let r = CheckImage::new(16);
        assert_eq!(
            (r.alpha, r.tolerance, r.accumulator, r.fit, r.pit_seed),
            (1e-4, None, None, true, None)
        );
        let c = r.common();
        assert_eq!(c.start_tolerance(false), Ok(1e-5));
        let t = Common {
            tolerance: Some(1e-3),
            ..c
        };
        assert_eq!(t.start_tolerance(false), Ok(1e-3));
        assert!(
            t.start_tolerance(true)
                .unwrap_err()
                .to_string()
                .contains("tolerance does not apply")
        );
        let t = Common {
            tolerance: Some(0.1),
            ..c
        };
        assert_eq!(t.start_tolerance(false).unwrap_err().field, "tolerance");
        assert_eq!(
            same_size("image", [3, 2], [2, 3]).unwrap_err().got,
            "3x2 px"
        );
        assert_eq!("kahan".parse::<Accumulator>(), Ok(Accumulator::Kahan));
        assert_eq!(
            "f16".parse::<Accumulator>().unwrap_err().to_string(),
            "accumulator must be one of \"f32\", \"f64\", \"pairwise\", \"kahan\", \"unknown\", got \"f16\""
        );
        assert_eq!("f64".parse::<RayPrecision>(), Ok(RayPrecision::F64));
        assert_eq!("f16".parse::<RayPrecision>().unwrap_err().field, "rays");
    }

    #[test]
    fn recorded_accumulators_must_agree_and_be_known() {
        let rgb = [[0.0; 3]];
        let image = |accumulator| JudgedImage {
            width: 1,
            height: 1,
            rgb: &rgb,
            sample_types: [SampleType::F32; 3],
            accumulator,
        };
        assert_eq!(
            recorded_accumulator(&[image(None)]),
            Ok(Accumulator::Unknown)
        );
        assert_eq!(
            recorded_accumulator(&[image(Some("f64")), image(Some("f64"))]),
            Ok(Accumulator::F64)
        );
        let e = recorded_accumulator(&[image(Some("f64")), image(None)]).unwrap_err();
        assert_eq!(e.field, "accumulator");
        assert!(e.allowed.contains("\"f64\", \"unknown\""), "{e}");
        let e = recorded_accumulator(&[image(Some("f17"))]).unwrap_err();
        assert!(e.allowed.contains("camsim/accumulator"), "{e}");
    }
}
