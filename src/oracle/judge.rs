//! Judging an image against the oracle's exact per-pixel laws (`papers/layered-oracle.md` §5,
//! `docs/oracle.md` "How the verdict is reached").
//!
//! One sample of a pixel returns one of finitely many radiances; the oracle gives each one's
//! probability, so one channel of an N-spp mean has a known law (`FiniteLaw`). The verdict has
//! two parts, each at level `α/2` (so the false-alarm rate is at most `α` by the union bound):
//!
//! 1. **Every pixel** (max test). Per entry (pixel × channel) the two-sided p-value
//!    `p = min(1, 2·min(P(X̄ ≥ x − δ), P(X̄ ≤ x + δ)))` under the least favourable law within the
//!    slack (below); per pixel `min(1, 3·min_c p_c)` (Bonferroni: the channels are dependent, one
//!    outcome sets all three); the pixels are independent, so the image fails when any pixel's
//!    p-value is below the Šidák level `1 − (1 − α/2)^{1/pixels}`.
//! 2. **The whole image** (global test). Per entry a randomised PIT (a deterministic hash-seeded
//!    uniform breaks the ties of the discrete law), exactly uniform under the oracle's law, turned
//!    into `z² = Φ⁻¹(1 − p_rand/2)²`, exactly χ²(1); per channel `T = Σ z²` ~ χ²(entries); the
//!    three channel p-values Bonferroni-combined; the image fails when that is below `α/2`.
//!
//! The slack comes from the file and the renderer, never from `--tolerance`:
//! - `δ` (value): rounding of the file's sample type ([`SampleType`]) plus the renderer's
//!   accumulation ([`Accumulator`]);
//! - `e` (law, total variation): the oracle's own error estimate plus the share of samples within
//!   the renderer's ray precision of an edge ([`RayPrecision`]); the p-values take the
//!   stochastically largest (upper tail) and smallest (lower tail) law within `e`.

use super::image::{ErrorKind, ExpectedImage, Shortcuts, integrate_image, integrate_image_with};
use super::law::{FiniteLaw, TailMethod};
use super::layered::LayeredScene;
use crate::sampling::rng::{hash_keys, u64_to_unit_f64};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

pub(crate) use super::rounding::Accumulator;
pub(crate) use crate::io::SampleType;

/// The precision of the renderer's rays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RayPrecision {
    /// f32 ray generation and intersection: directions off by up to `2⁻²²` rad (four f32 ulps).
    #[default]
    F32,
    /// f64 rays: `2⁻⁵⁰` rad.
    F64,
}

impl RayPrecision {
    /// Both precisions, in the order the CLI lists them.
    pub(crate) const ALL: [RayPrecision; 2] = [RayPrecision::F32, RayPrecision::F64];

    /// The name used by the CLI and Python (`f32`, `f64`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RayPrecision::F32 => "f32",
            RayPrecision::F64 => "f64",
        }
    }

    /// The angular error allowed, radians.
    #[must_use]
    pub(crate) fn angle_rad(self) -> f64 {
        match self {
            RayPrecision::F32 => super::image::REACH_DILATION_RAD,
            RayPrecision::F64 => 2f64.powi(-50),
        }
    }
}

/// What the judge assumes about the render beyond its samples per pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JudgeOptions {
    /// Samples per pixel, ≥ 1 (independent sampling assumed; see `docs/oracle.md` for others).
    pub spp: u32,
    /// Family-wise level, in (0, 1).
    pub alpha: f64,
    /// Sample type of the R, G, B channels in the file.
    pub sample_types: [SampleType; 3],
    /// How the renderer accumulates.
    pub accumulator: Accumulator,
    /// The renderer's ray precision.
    pub rays: RayPrecision,
    /// Seed of the randomised PIT's uniforms (any value). `None` (the default) derives it from a
    /// hash of the image's values, so renders judged one after another get independent uniforms
    /// and their global p-values are uniform over renders (`docs/oracle.md`).
    pub pit_seed: Option<u64>,
}

impl JudgeOptions {
    /// Defaults for an f32 EXR from an unknown renderer: `spp`, `alpha`, f32 samples, the loosest
    /// accumulation model ([`Accumulator::Unknown`]), f32 rays.
    #[must_use]
    pub fn new(spp: u32, alpha: f64) -> Self {
        Self {
            spp,
            alpha,
            sample_types: [SampleType::F32; 3],
            accumulator: Accumulator::Unknown,
            rays: RayPrecision::F32,
            pit_seed: None,
        }
    }
}

/// A tail method as its name (`exact:binomial`, ...) in a serialised verdict.
fn tail_method_name<S: serde::Serializer>(m: &Option<TailMethod>, s: S) -> Result<S::Ok, S::Error> {
    match m {
        Some(m) => s.serialize_some(&m.to_string()),
        None => s.serialize_none(),
    }
}

/// One entry (one channel of one pixel) of a verdict.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Entry {
    /// Column, from the left.
    pub x: u32,
    /// Row, from the top.
    pub y: u32,
    /// Channel 0..3 (R, G, B).
    pub channel: usize,
    /// The image's value.
    pub value: f64,
    /// The expected value.
    pub expected: f64,
    /// Two-sided p-value of the entry (conservative, not randomised).
    pub p_value: f64,
    /// What decided `p_value`: an exact tail or a proven upper bound on it (`None` for
    /// `compare`, whose entries have no exact law).
    #[serde(serialize_with = "tail_method_name")]
    pub method: Option<TailMethod>,
    /// The same as a signed normal score: `sign(value − expected)·Φ⁻¹(1 − p/2)` (±40 at p = 0).
    pub score: f64,
}

/// The global test of one channel.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ChannelTest {
    /// `Σ z²` over the entries in the test.
    pub statistic: f64,
    /// Entries in the test (the χ² degrees of freedom).
    pub dof: usize,
    /// Upper-tail χ²(dof) p-value (1 when no entry is in the test).
    pub p_value: f64,
}

/// The verdict on one image; serialised (JSON) without `z_image`, which the front-ends write as
/// an image (`zscore.exr`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Verdict {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Family-wise level.
    pub alpha: f64,
    /// Per-pixel level of the max test: `1 − (1 − α/2)^{1/pixels}`.
    pub pixel_level: f64,
    /// The per-entry normal score at which an entry alone fails the max test (for heat maps):
    /// `Φ⁻¹(1 − pixel_level/6)`.
    pub z_threshold: f64,
    /// Smallest pixel p-value (`min(1, 3·min_c p_c)`).
    pub min_pixel_p: f64,
    /// Pixels below the per-pixel level.
    pub failing_pixels: usize,
    /// Fraction of pixels at or above it (informational; the rule is `failing_pixels == 0`).
    pub pass_fraction: f64,
    /// The worst entries by p-value (up to 10).
    pub worst: Vec<Entry>,
    /// Per-entry signed normal scores, row-major.
    #[serde(skip)]
    pub z_image: Vec<[f64; 3]>,
    /// The global test per channel.
    pub channels: [ChannelTest; 3],
    /// Global p-value: `min(1, 3·min_c p_c)`.
    pub p_value: f64,
    /// Pass: no pixel below `pixel_level` and `p_value ≥ α/2`.
    pub passed: bool,
    /// Pixels left out of every statistic (`check-image --unproven-pixels skip`: those whose
    /// oracle error is an estimate); `pixel_level` and the global sums are over the others.
    pub skipped_pixels: usize,
}

/// The per-entry results a verdict is assembled from.
#[derive(Debug, Clone, Copy)]
pub(super) struct EntryResult {
    pub(super) p: f64,
    /// The tail computation behind `p`, when it comes from an exact law.
    pub(super) method: Option<TailMethod>,
    /// `z²` for the global test, when the entry is in it.
    pub(super) z2: Option<f64>,
}

/// Two-sided normal score of a p-value.
fn score_of(p: f64) -> f64 {
    if p >= 1.0 {
        return 0.0;
    }
    let n = Normal::standard();
    (-n.inverse_cdf((0.5 * p).max(1e-300))).min(40.0)
}

pub(super) fn assemble(
    width: u32,
    values: &[[f64; 3]],
    expected: &[[f64; 3]],
    entries: &[[EntryResult; 3]],
    alpha: f64,
) -> Verdict {
    assemble_without(width, values, expected, entries, alpha, &|_| false)
}

/// [`assemble`] over the pixels `i` with `!left_out(i)` only: the others get score 0 and enter
/// neither the max test (nor its Šidák count) nor the global sums.
fn assemble_without(
    width: u32,
    values: &[[f64; 3]],
    expected: &[[f64; 3]],
    entries: &[[EntryResult; 3]],
    alpha: f64,
    left_out: &(dyn Fn(usize) -> bool + Sync),
) -> Verdict {
    let height = if width == 0 {
        0
    } else {
        (entries.len() / width as usize) as u32
    };
    let skipped_pixels = (0..entries.len()).filter(|&i| left_out(i)).count();
    let n = entries.len() - skipped_pixels;
    let half = 0.5 * alpha;
    let pixel_level = if n == 0 {
        half
    } else {
        crate::stats::sidak::sidak(half, n)
    };
    let mut worst: Vec<Entry> = Vec::with_capacity(3 * n);
    let mut z_image = Vec::with_capacity(n);
    let mut failing = 0usize;
    let mut min_pixel_p = 1.0_f64;
    let mut stat = [0.0; 3];
    let mut dof = [0usize; 3];
    for (i, e) in entries.iter().enumerate() {
        if left_out(i) {
            z_image.push([0.0; 3]);
            continue;
        }
        let mut zs = [0.0; 3];
        let mut pmin = 1.0_f64;
        for c in 0..3 {
            let r = e[c];
            pmin = pmin.min(r.p);
            let d = values[i][c] - expected[i][c];
            let z = score_of(r.p);
            zs[c] = if d < 0.0 { -z } else { z };
            if let Some(z2) = r.z2 {
                stat[c] += z2;
                dof[c] += 1;
            }
            worst.push(Entry {
                x: (i % width as usize) as u32,
                y: (i / width as usize) as u32,
                channel: c,
                value: values[i][c],
                expected: expected[i][c],
                p_value: r.p,
                method: r.method,
                score: zs[c],
            });
        }
        let p_pixel = (3.0 * pmin).min(1.0);
        min_pixel_p = min_pixel_p.min(p_pixel);
        failing += usize::from(p_pixel < pixel_level);
        z_image.push(zs);
    }
    worst.sort_by(|a, b| {
        a.p_value
            .total_cmp(&b.p_value)
            .then(b.score.abs().total_cmp(&a.score.abs()))
    });
    worst.truncate(10);
    let channels: [ChannelTest; 3] = std::array::from_fn(|c| ChannelTest {
        statistic: stat[c],
        dof: dof[c],
        p_value: chi2_upper(stat[c], dof[c]),
    });
    let p_value = (3.0 * channels.iter().map(|t| t.p_value).fold(1.0_f64, f64::min)).min(1.0);
    Verdict {
        width,
        height,
        alpha,
        pixel_level,
        z_threshold: score_of(pixel_level / 3.0),
        min_pixel_p,
        failing_pixels: failing,
        pass_fraction: if n == 0 {
            0.0
        } else {
            (n - failing) as f64 / n as f64
        },
        worst,
        z_image,
        channels,
        p_value,
        passed: n > 0 && failing == 0 && p_value >= half,
        skipped_pixels,
    }
}

fn chi2_upper(t: f64, dof: usize) -> f64 {
    if dof == 0 {
        return 1.0;
    }
    if !t.is_finite() {
        return 0.0;
    }
    ChiSquared::new(dof as f64).map_or(0.0, |d| d.sf(t))
}

/// Value slack `δ` of one entry: the file's rounding and the renderer's accumulation of samples
/// whose mean absolute value is at most `abs_mean` (`papers/rounding-model.md` §2).
pub(super) fn value_slack(x: f64, abs_mean: f64, n: u32, st: SampleType, acc: Accumulator) -> f64 {
    // The f32 sample values themselves (colours rounded to f32) are part of every model.
    st.rounding(x) + acc.mean_slack(n, abs_mean) + 2f64.powi(-24) * abs_mean
}

/// The slacks of one entry.
#[derive(Debug, Clone, Copy)]
struct EntrySlack {
    /// Law slack `e` (total variation).
    law_tv: f64,
    /// Value slack `δ` of the observed value: a proven bound for this realisation.
    value: f64,
    /// Value slack at the expected mean, which decides (without looking at the value) whether
    /// the entry enters the global test.
    at_mean: f64,
}

/// Judge one entry: the channel's outcome values `values[k]` with probabilities `probs[k]`
/// (zero allowed: reachable but not in the nominal law), its slacks, the observed value `x` and
/// the PIT uniform `v`. It asks for two tails of each pushed law, which share most binomial
/// tails: call it inside `binomial_tail::sharing_tails` (the values are bitwise the same).
fn judge_entry(
    values: &[f64],
    probs: &[f64],
    slack: EntrySlack,
    n: u32,
    x: f64,
    v: f64,
) -> EntryResult {
    let (e, delta) = (slack.law_tv, slack.value);
    let refused = EntryResult {
        p: 0.0,
        method: None,
        z2: None,
    };
    if !x.is_finite() {
        return refused;
    }
    let Ok(law) = FiniteLaw::new(values.iter().copied().zip(probs.iter().copied())) else {
        return refused;
    };
    let up = law.pushed_up(e, values);
    let down = law.pushed_down(e, values);
    let nf = f64::from(n);
    let (s_lo, s_hi) = (nf * (x - delta), nf * (x + delta));
    let at_least = up.sum_upper_tail(n, s_lo, false);
    let at_most = down.sum_lower_tail(n, s_hi, false);
    let decided = if at_least.p <= at_most.p {
        at_least
    } else {
        at_most
    };
    let (at_least, at_most) = (at_least.p, at_most.p);
    let p = (2.0 * decided.p).min(1.0);
    // Global test: only where the randomised PIT is (near) exactly uniform.
    let var = law.variance();
    let z2 = if var > 0.0 {
        let sd_mean = (var / nf).sqrt();
        let vals = law.values();
        let lattice_ok =
            vals.len() == 2 && (vals[1] - vals[0]) / nf > 2.0 * slack.at_mean.max(delta);
        if lattice_ok || slack.at_mean <= 0.05 * sd_mean {
            let above = up.sum_upper_tail(n, s_hi, true).p;
            let below = down.sum_lower_tail(n, s_lo, true).p;
            let u_up = above + v * (at_least - above).max(0.0);
            let u_down = below + (1.0 - v) * (at_most - below).max(0.0);
            let pr = (2.0 * u_up.min(u_down)).min(1.0);
            let z = score_of(pr);
            Some(z * z)
        } else {
            None
        }
    } else {
        None
    };
    EntryResult {
        p,
        method: Some(decided.method),
        z2,
    }
}

/// A bound on the realised mean |sample| of a pixel observed at `x` whose outcomes have mean
/// absolute value `mean_abs`, smallest value `lowest` and largest |value| `largest_abs`: for
/// non-negative outcomes the pixel's own mean, so `max(|x|, E|X|)`, else `largest_abs`; raised by
/// 2⁻²² for the file's rounding of `x`.
pub(super) fn realised_abs_mean(x: f64, mean_abs: f64, lowest: f64, largest_abs: f64) -> f64 {
    let realised = if lowest >= 0.0 {
        x.abs().max(mean_abs)
    } else {
        largest_abs
    };
    realised * (1.0 + 2f64.powi(-22))
}

/// The slacks of channel `c` of a pixel with outcome values `values` (probabilities `probs`),
/// law slack `e` and observed value `x`. The accumulation bounds scale with the realised mean
/// absolute sample, which for non-negative values is the pixel's own mean, so `max(|x|, E|X|)`
/// bounds it (up to the file's rounding); with negative values, `max|v|`.
fn entry_slack(
    values: &[f64],
    probs: &[f64],
    e: f64,
    x: f64,
    n: u32,
    o: &JudgeOptions,
    c: usize,
) -> EntrySlack {
    let mean_abs: f64 = values.iter().zip(probs).map(|(v, p)| v.abs() * p).sum();
    let mean: f64 = values.iter().zip(probs).map(|(v, p)| v * p).sum();
    let lowest = values.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    let largest_abs = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let st = o.sample_types[c];
    EntrySlack {
        law_tv: e,
        value: value_slack(
            x,
            realised_abs_mean(x, mean_abs, lowest, largest_abs),
            n,
            st,
            o.accumulator,
        ),
        at_mean: value_slack(mean, mean_abs, n, st, o.accumulator),
    }
}

/// Judge an N-spp image of a scene against the oracle's exact laws, with [`JudgeOptions::new`]
/// defaults apart from the channels' `sample_type`.
#[must_use]
pub fn check_image(
    expected: &ExpectedImage,
    image: &[[f64; 3]],
    spp: u32,
    alpha: f64,
    sample_type: SampleType,
) -> Verdict {
    let mut o = JudgeOptions::new(spp, alpha);
    o.sample_types = [sample_type; 3];
    check_image_with(expected, image, &o)
}

/// Judge an image against the oracle's exact laws with explicit options.
#[must_use]
pub fn check_image_with(expected: &ExpectedImage, image: &[[f64; 3]], o: &JudgeOptions) -> Verdict {
    check_image_without(expected, image, o, &|_| false)
}

/// Whether pixel `i`'s oracle error is the quadrature's estimate, not a proven bound (a pixel
/// without a recorded kind counts as one).
#[must_use]
pub(crate) fn is_unproven(expected: &ExpectedImage, i: usize) -> bool {
    expected.error_kinds.get(i).is_none_or(|k| !k.is_bound())
}

/// [`check_image_with`] over the pixels `i` with `!left_out(i)` only ([`Verdict::skipped_pixels`]
/// counts the others). Valid at level `α` for any choice of pixels made without the image: each
/// part is the same test over fewer independent pixels; the choice costs power only.
#[must_use]
pub(crate) fn check_image_without(
    expected: &ExpectedImage,
    image: &[[f64; 3]],
    o: &JudgeOptions,
    left_out: &(dyn Fn(usize) -> bool + Sync),
) -> Verdict {
    use rayon::prelude::*;
    let n = o.spp.max(1);
    let angle = o.rays.angle_rad();
    let pit_seed = o.pit_seed.unwrap_or_else(|| image_pit_seed(image));
    let entries: Vec<[EntryResult; 3]> = (0..image.len().min(expected.mean.len()))
        .into_par_iter()
        .map(|i| {
            if left_out(i) {
                return [LEFT_OUT; 3];
            }
            let law = expected.pixel_law(i);
            let e = (expected.tv_error_estimate(i) + angle * expected.edge_sensitivity_per_rad[i])
                .min(1.0);
            std::array::from_fn(|c| {
                let values: Vec<f64> = law
                    .ids
                    .iter()
                    .map(|&id| expected.outcomes[id as usize][c])
                    .collect();
                let x = image[i][c];
                let slack = entry_slack(&values, law.probabilities, e, x, n, o, c);
                let v = u64_to_unit_f64(hash_keys(pit_seed, &[i as u64, c as u64]));
                super::binomial_tail::sharing_tails(|| {
                    judge_entry(&values, law.probabilities, slack, n, x, v)
                })
            })
        })
        .collect();
    let verdict = assemble_without(
        expected.width,
        image,
        &expected.mean,
        &entries,
        o.alpha,
        left_out,
    );
    // A size mismatch is the caller's error; judge what overlaps and fail.
    let passed = verdict.passed && image.len() == expected.mean.len();
    Verdict { passed, ..verdict }
}

/// The entry of a pixel left out of the verdict (never read by [`assemble_without`]).
const LEFT_OUT: EntryResult = EntryResult {
    p: 1.0,
    method: None,
    z2: None,
};

/// The oracle's resolution target at `N` spp: its error in an entry's mean at most this share of
/// the entry's standard error `√(Var X/N)`, so that it moves no p-value noticeably
/// (`papers/rounding-model.md` §4).
pub(crate) const ORACLE_RESOLUTION: f64 = 1e-3;

/// The tightest relative tolerance the judge integrates to on its own.
pub(crate) const TIGHTEST_TOLERANCE: f64 = 1e-11;

/// The oracle could not be integrated finely enough for the judge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the oracle's error is {ratio:.3} times its target ({ORACLE_RESOLUTION} of the smallest standard error at {spp} spp) even at tolerance {tolerance:e}"
)]
pub struct ResolutionError {
    /// The tolerance reached.
    pub tolerance: f64,
    /// `resolution_ratio` there (> 1).
    pub ratio: f64,
    /// Samples per pixel judged.
    pub spp: u32,
}

/// Share of a lattice step of the mean below which an entry's standard error is not counted
/// ([`resolution_ratio`]).
const STEP_FLOOR: f64 = 1e-2;

/// The largest ratio, over the entries with sampling noise, of the oracle's error in the entry's
/// mean (TV error `e` times the spread of the pixel's outcome values) to [`ORACLE_RESOLUTION`]
/// times the larger of the entry's standard error at `spp` and 1 % of a lattice step of the mean
/// (spread/`spp`); ≤ 1 when the oracle is resolved. The floor covers laws so concentrated that
/// their standard error is far below one step: there `e` moves a tail of the N-sample law by at
/// most `N·e` (total variation of a product), and the ratio ≤ 1 says `N·e` ≤ 1e-5.
#[must_use]
pub(crate) fn resolution_ratio(expected: &ExpectedImage, spp: u32) -> f64 {
    let n = f64::from(spp.max(1));
    (0..expected.mean.len())
        // A loose proven bound cannot be tightened: its pixel is judged conservatively.
        .filter(|&i| expected.error_kinds.get(i) != Some(&ErrorKind::LooseBound))
        .map(|i| {
            let law = expected.pixel_law(i);
            let e = expected.tv_error_estimate(i);
            (0..3)
                .map(|c| {
                    let var = expected.variance_1spp[i][c];
                    if var <= 0.0 || e <= 0.0 {
                        return 0.0;
                    }
                    let (lo, hi) = law.ids.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &id| {
                        let v = expected.outcomes[id as usize][c];
                        (lo.min(v), hi.max(v))
                    });
                    let spread = hi - lo;
                    e * spread / (ORACLE_RESOLUTION * (var / n).sqrt().max(STEP_FLOOR * spread / n))
                })
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

/// Integrate the oracle for judging an `spp`-spp image: from `start_tolerance` (the loosest the
/// caller allows), tightened until `resolution_ratio` ≤ 1, down to `TIGHTEST_TOLERANCE`. So the
/// verdict does not depend on the starting tolerance, only the work does.
///
/// Static pixels under a plane focus (polygon or elliptical aperture), and pixels whose one
/// reachable layer moves along film `x`, come in closed form with a proven rounding bound, far
/// below any target, whatever the tolerance; the others' errors are the quadrature's estimates
/// ([`ExpectedImage::estimated_error_pixels`] counts them), and only they need the tightening.
/// Static pixels under a sphere focus carry a proven bound that tightens with the tolerance
/// down to a subdivision cap; past it they are [`ErrorKind::LooseBound`]: left out of the
/// resolution target and judged with their bound as slack (conservative).
pub fn integrate_resolved(
    scene: &LayeredScene,
    start_tolerance: f64,
    spp: u32,
) -> Result<ExpectedImage, ResolutionError> {
    integrate_resolved_with(scene, start_tolerance, spp, Shortcuts::On)
}

/// [`integrate_resolved`] with the given [`Shortcuts`] (`QuadratureOnly`: the integration before
/// the closed form, for timing comparisons).
pub fn integrate_resolved_with(
    scene: &LayeredScene,
    start_tolerance: f64,
    spp: u32,
    shortcuts: Shortcuts,
) -> Result<ExpectedImage, ResolutionError> {
    resolve_tolerance(start_tolerance, spp, |t| {
        integrate_image_with(scene, t, shortcuts)
    })
}

/// `integrate` at tolerances tightened from `start_tolerance` until its image is resolved at
/// `spp` ([`integrate_resolved`]).
pub(crate) fn resolve_tolerance(
    start_tolerance: f64,
    spp: u32,
    integrate: impl Fn(f64) -> ExpectedImage,
) -> Result<ExpectedImage, ResolutionError> {
    let mut tolerance = start_tolerance.max(TIGHTEST_TOLERANCE);
    loop {
        let e = integrate(tolerance);
        let ratio = resolution_ratio(&e, spp);
        if ratio <= 1.0 {
            return Ok(e);
        }
        if tolerance <= TIGHTEST_TOLERANCE {
            return Err(ResolutionError {
                tolerance,
                ratio,
                spp,
            });
        }
        // Error estimates fall at least linearly with the tolerance; aim a little past the target.
        tolerance = (tolerance * (0.5 / ratio).min(0.1)).max(TIGHTEST_TOLERANCE);
    }
}

/// The PIT seed of an image judged without an explicit one: a hash of every value's bits. A
/// function of the data, but the hash decorrelates it from the law's ties, so over renders the
/// uniforms behave as fresh draws, while one file always gets the same verdict.
#[must_use]
pub(crate) fn image_pit_seed(image: &[[f64; 3]]) -> u64 {
    let bits: Vec<u64> = image.iter().flatten().map(|v| v.to_bits()).collect();
    hash_keys(0x5049_5453_4545_4421, &bits)
}

/// The aperture (hence CoC) scale that best explains an image.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CocFit {
    /// Fitted scale `s`: the image looks like the scene rendered with every CoC multiplied by `s`.
    pub scale: f64,
    /// `Σ z²` (all channels) at the fitted scale.
    pub chi2_at_fit: f64,
    /// `Σ z²` at scale 1 (the scene as specified).
    pub chi2_at_one: f64,
    /// Whether the image constrains the scale: `Σ z²` rises by more than 1 within ±10 % of `s`.
    pub identifiable: bool,
}

fn chi2_for_scale(
    scene: &LayeredScene,
    image: &[[f64; 3]],
    spp: u32,
    scale: f64,
    tolerance: f64,
) -> f64 {
    let mut s = scene.clone();
    s.camera.aperture_radius_m *= scale;
    let e = integrate_image(&s, tolerance);
    let floor = 1e-9 * scene.max_radiance().powi(2);
    let n = f64::from(spp);
    image
        .iter()
        .zip(e.mean.iter().zip(&e.variance_1spp))
        .map(|(v, (m, var))| {
            (0..3)
                .map(|c| (v[c] - m[c]).powi(2) * n / var[c].max(floor))
                .sum::<f64>()
        })
        .sum()
}

/// Fit the CoC scale in `[0.25, 2.5]` by golden-section search on `Σ z²` (oracle at `tolerance`).
#[must_use]
pub(crate) fn fit_coc_scale(
    scene: &LayeredScene,
    image: &[[f64; 3]],
    spp: u32,
    tolerance: f64,
) -> CocFit {
    let f = |s: f64| chi2_for_scale(scene, image, spp, s, tolerance);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (0.25_f64, 2.5_f64);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > 2e-3 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let scale = 0.5 * (a + b);
    let chi2_at_fit = fc.min(fd);
    let rise = f(scale * 1.1).min(f(scale / 1.1)) - chi2_at_fit;
    CocFit {
        scale,
        chi2_at_fit,
        chi2_at_one: f(1.0),
        identifiable: rise > 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_float_rounding_covers_its_grid() {
        // 0.8 stored as f16 is 0.7998046875: within the f16 slack of 0.8, not within the f32 one.
        let x = 0.799_804_687_5;
        assert!((0.8 - x) <= SampleType::F16.rounding(x));
        assert!((0.8 - x) > SampleType::F32.rounding(x));
        assert_eq!(SampleType::U32.rounding(7.0), 0.5);
    }

    /// No law slack, value slack `delta`, for the observed value and at the mean alike.
    fn slack(delta: f64) -> EntrySlack {
        EntrySlack {
            law_tv: 0.0,
            value: delta,
            at_mean: delta,
        }
    }

    #[test]
    fn a_single_rare_sample_is_not_an_outlier_under_the_exact_law() {
        // Bright outcome with probability 1 %, 16 spp, one bright sample: mean 0.1 + 0.9/16.
        // Under the normal approximation z ≈ 3.4; exactly, P(≥ 1 of 16) = 0.149.
        let x = 0.1 + 0.9 / 16.0;
        let r = judge_entry(&[0.1, 1.0], &[0.99, 0.01], slack(1e-9), 16, x, 0.5);
        let want = 2.0 * (1.0 - 0.99f64.powi(16));
        assert!((r.p - want).abs() < 1e-12, "{} vs {want}", r.p);
        // Its randomised PIT z² is finite, and the noiseless law has no global contribution.
        assert!(r.z2.is_some_and(f64::is_finite));
        assert!(
            judge_entry(&[0.3], &[1.0], slack(1e-9), 16, 0.3, 0.5)
                .z2
                .is_none()
        );
    }

    #[test]
    fn the_default_pit_seed_follows_the_image() {
        let a = [[0.25, 0.5, 1.0], [0.0, 0.0, 0.0]];
        let mut b = a;
        b[1][2] = f64::from_bits(1);
        assert_eq!(image_pit_seed(&a), image_pit_seed(&a));
        assert_ne!(image_pit_seed(&a), image_pit_seed(&b), "one bit apart");
    }

    #[test]
    fn randomised_pit_is_exactly_uniform_for_a_binomial_law() {
        // Sum over every outcome of the mean, weighted by its probability, of P(p_rand ≤ a): = a.
        let (q, n) = (0.3_f64, 5u32);
        for a in [0.01, 0.1, 0.37, 0.9] {
            let mut mass = 0.0;
            for b in 0..=n {
                let pmf = statrs::function::factorial::binomial(u64::from(n), u64::from(b))
                    * q.powi(b as i32)
                    * (1.0 - q).powi((n - b) as i32);
                let x = (0.2 * f64::from(n - b) + 0.7 * f64::from(b)) / f64::from(n);
                // P over V of p_rand ≤ a, by a fine grid of V.
                let grid = 2000;
                let hits = (0..grid)
                    .filter(|k| {
                        let v = (f64::from(*k) + 0.5) / f64::from(grid);
                        let r = judge_entry(&[0.2, 0.7], &[1.0 - q, q], slack(1e-12), n, x, v);
                        let z = r.z2.unwrap().sqrt();
                        2.0 * Normal::standard().sf(z) <= a
                    })
                    .count();
                mass += pmf * hits as f64 / f64::from(grid);
            }
            assert!((mass - a).abs() < 2e-3, "a = {a}: {mass}");
        }
    }
}
