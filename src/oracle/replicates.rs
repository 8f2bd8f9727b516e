//! Judging K independent replicate renders of a scene against the oracle's exact expected image,
//! valid whatever the sampler does within a render (QMC, stratified, blue noise, any correlation
//! between pixels): `papers/replicate-judge.md`.
//!
//! The only assumptions are that the K renders are independent and identically distributed (one
//! renderer, K seeds) and that each is unbiased: `E[X_k] = μ`, the oracle's [`ExpectedImage`]. A
//! replicate's pixel value is then a mean of samples whose values are among the pixel's reachable
//! outcomes, so it lies in `[lo, hi]`, their smallest and largest value. Two tests share `α`:
//!
//! 1. **Every entry** (proven, level `α/2`, or `α` without directions). Per entry (pixel ×
//!    channel) the mean of the K replicate values against `μ` by Hoeffding's inequality (1963,
//!    Thm 2) or by Bernstein's with the Bhatia–Davis variance bound `(hi − μ)(μ − lo)` (2000),
//!    whichever is tighter at the design level (a choice made from `μ`, `K` and the level alone);
//!    Bonferroni over all entries, so any dependence between pixels is allowed.
//! 2. **Camera directions** (calibration measured, level `α/2`). For each direction `w` (the
//!    expected image's change under a small change of one camera parameter, divided by a fixed
//!    variance, [`camera_directions`]) the replicate statistics `S_k = Σ w·(X_k − μ)` are i.i.d.
//!    with mean 0 under H0 whatever the within-render dependence; a two-sided one-sample Student
//!    t test over k, Bonferroni over the directions. Student's law is exact only for normal `S_k`;
//!    `S_k` sums hundreds of pixels, and the false-alarm rate is measured
//!    (`validation/replicates/`), not proven.

use super::image::{ExpectedImage, integrate_image};
use super::judge::{JudgeOptions, realised_abs_mean, value_slack};
use super::layered::{LayeredScene, TimeDensity};
use crate::sampling::aperture::{Aperture, ShapeSpec};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Below this many samples per pixel the direction tests are not run and only the proven entry test
/// decides: at 4 spp they over-rejected (6.7 % at α = 1 %, `validation/replicates/calibration.md`),
/// from 16 spp up every measured rate was within its interval of α.
pub const MIN_DIRECTION_SPP: u32 = 16;

/// Relative step of the aperture-radius direction.
pub(crate) const APERTURE_STEP: f64 = 0.02;
/// Relative step of the focus-distance direction.
pub(crate) const FOCUS_STEP: f64 = 0.02;
/// Step of the blade-rotation direction, degrees.
pub(crate) const ROTATION_STEP_DEG: f64 = 2.0;

/// Why replicates cannot be judged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplicateError {
    /// At least two replicates are needed to estimate the spread of the directional statistics.
    #[error("at least 2 replicates are needed, got {0}")]
    TooFewReplicates(usize),
    /// Every replicate must have the expected image's pixel count.
    #[error("replicate {index} has {got} pixels, the scene has {want}")]
    SizeMismatch {
        /// 0-based replicate index.
        index: usize,
        /// Its pixel count.
        got: usize,
        /// The scene's.
        want: usize,
    },
    /// The directions must have the expected image's pixel count.
    #[error("direction {name} has {got} weights, the scene has {want} pixels")]
    BadDirection {
        /// The direction's name.
        name: String,
        /// Its weight count.
        got: usize,
        /// The scene's pixel count.
        want: usize,
    },
    /// Samples per pixel in 1..=1048576.
    #[error("spp must be in 1..=1048576, got {0}")]
    BadSpp(u32),
    /// The family-wise level must lie in (0, 1).
    #[error("alpha must be in (0, 1), got {0}")]
    BadAlpha(f64),
}

/// A fixed linear functional of an image: `S = Σ_{p,c} w[p][c]·(x[p][c] − μ[p][c])`.
#[derive(Debug, Clone, PartialEq)]
pub struct Direction {
    /// What it is sensitive to, e.g. `aperture radius`.
    pub name: String,
    /// Weights, row-major RGB, with the expected image's pixel count.
    pub weights: Vec<[f64; 3]>,
}

impl Direction {
    /// The direction of the change `alternative − expected`, each entry divided by the one-sample
    /// variance plus a tenth of its channel's image mean (so that near-noiseless pixels, where a
    /// QMC sampler's error may be far from the i.i.d. one, do not take all the weight): the score
    /// direction of an i.i.d. sampler, regularised. Scaled so the largest |w| is 1.
    #[must_use]
    pub(crate) fn from_change(
        name: &str,
        expected: &ExpectedImage,
        alternative: &ExpectedImage,
    ) -> Self {
        let n = expected.mean.len().max(1) as f64;
        let mean_var: [f64; 3] =
            std::array::from_fn(|c| expected.variance_1spp.iter().map(|v| v[c]).sum::<f64>() / n);
        let mut weights: Vec<[f64; 3]> = expected
            .mean
            .iter()
            .zip(&alternative.mean)
            .zip(&expected.variance_1spp)
            .map(|((m, a), v)| {
                std::array::from_fn(|c| {
                    let floor = 0.1 * mean_var[c] + 1e-12 * m[c].abs().max(a[c].abs()).max(1e-12);
                    (a[c] - m[c]) / (v[c] + floor)
                })
            })
            .collect();
        let max = weights
            .iter()
            .flatten()
            .fold(0.0_f64, |m, w| m.max(w.abs()));
        if max > 0.0 && max.is_finite() {
            for w in weights.iter_mut().flatten() {
                *w /= max;
            }
        }
        Self {
            name: name.to_owned(),
            weights,
        }
    }
}

/// The scene with its aperture rotated by `deg` (`None` for shapes without a rotation).
fn rotated(scene: &LayeredScene, deg: f64) -> Option<LayeredScene> {
    let mut spec = scene.camera.aperture.spec().clone();
    match &mut spec.shape {
        ShapeSpec::Polygon { rotation_deg, .. } | ShapeSpec::Rounded { rotation_deg, .. } => {
            *rotation_deg += deg;
        }
        ShapeSpec::Circle | ShapeSpec::Convex { .. } => return None,
    }
    let mut s = scene.clone();
    s.camera.aperture = Aperture::new(&spec).ok()?;
    Some(s)
}

/// The other shutter family on the same support: a triangle for a box (constant density), else
/// a box. `None` for an instantaneous exposure.
fn other_shutter(time: &TimeDensity) -> Option<TimeDensity> {
    let (open, close) = time.support_s();
    let k = time.knots();
    let is_box = k
        .iter()
        .all(|&(_, v)| (v - k[0].1).abs() <= 1e-12 * k[0].1.abs());
    if is_box {
        TimeDensity::from_knots(vec![(open, 0.0), (0.5 * (open + close), 1.0), (close, 0.0)])
    } else {
        TimeDensity::uniform(open, close)
    }
}

/// The camera changes the directions stand for (`papers/replicate-judge.md` §3): aperture radius
/// +2 %, focus distance +2 %, blade rotation +2° (polygonal irises), and the other shutter family
/// (box ↔ triangle, timed exposures), each as its name and the changed scene.
#[must_use]
pub(crate) fn camera_alternatives(scene: &LayeredScene) -> Vec<(&'static str, LayeredScene)> {
    let mut alternatives: Vec<(&'static str, LayeredScene)> = Vec::new();
    let mut s = scene.clone();
    s.camera.aperture_radius_m *= 1.0 + APERTURE_STEP;
    alternatives.push(("aperture radius", s));
    let mut s = scene.clone();
    s.camera.focus_distance_m *= 1.0 + FOCUS_STEP;
    alternatives.push(("focus distance", s));
    if let Some(s) = rotated(scene, ROTATION_STEP_DEG) {
        alternatives.push(("blade rotation", s));
    }
    if let Some(t) = scene.camera.time.as_ref().and_then(other_shutter) {
        let mut s = scene.clone();
        s.camera.time = Some(t);
        alternatives.push(("shutter curve", s));
    }
    alternatives
}

/// The directions of the errors renderers make (`camera_alternatives`), each from one extra
/// oracle integration at `tolerance`.
#[must_use]
pub fn camera_directions(
    scene: &LayeredScene,
    expected: &ExpectedImage,
    tolerance: f64,
) -> Vec<Direction> {
    camera_alternatives(scene)
        .into_iter()
        .map(|(name, s)| Direction::from_change(name, expected, &integrate_image(&s, tolerance)))
        .filter(|d| d.weights.iter().flatten().any(|w| *w != 0.0))
        .collect()
}

/// One entry's test on the mean of the replicates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EntryTest {
    /// Column, from the left.
    pub x: u32,
    /// Row, from the top.
    pub y: u32,
    /// Channel 0..3.
    pub channel: usize,
    /// Mean of the replicate values.
    pub mean: f64,
    /// Expected value.
    pub expected: f64,
    /// Two-sided p-value (Hoeffding or Bernstein–Bhatia–Davis, `entry_p_value`).
    pub p_value: f64,
}

/// One direction's t test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DirectionTest {
    /// The direction's name.
    pub name: String,
    /// Mean over the replicates of `S_k`.
    pub mean: f64,
    /// Sample standard deviation of `S_k` (K − 1 denominator).
    pub sd: f64,
    /// Bound on `|E S|` from the file's rounding and the oracle's error, subtracted from `|mean|`.
    pub slack: f64,
    /// `max(|mean| − slack, 0)·√K / sd`.
    pub t: f64,
    /// Degrees of freedom, K − 1.
    pub dof: usize,
    /// Two-sided Student-t p-value.
    pub p_value: f64,
}

/// The verdict on K replicates.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReplicateVerdict {
    /// Replicates judged.
    pub replicates: usize,
    /// Samples per pixel of each.
    pub spp: u32,
    /// Family-wise level.
    pub alpha: f64,
    /// Per-entry level: the entry test's share of α over 3 × pixels (Bonferroni).
    pub entry_level: f64,
    /// Entries below it.
    pub failing_entries: usize,
    /// The worst entries by p-value (up to 10).
    pub worst: Vec<EntryTest>,
    /// One t test per direction.
    pub directions: Vec<DirectionTest>,
    /// `min(1, J·min_j p_j)` over the J directions (1 without directions).
    pub direction_p: f64,
    /// The directions' share of α (α/2, or 0 without directions).
    pub direction_level: f64,
    /// The direction tests were given but not run, because `spp < MIN_DIRECTION_SPP`.
    pub directions_skipped: bool,
    /// No entry below `entry_level` and `direction_p ≥ direction_level`.
    pub passed: bool,
    /// Pixels left out of both tests (`--unproven-pixels skip`); `entry_level` is over the others.
    pub skipped_pixels: usize,
}

/// The Bhatia–Davis bound `m(1 − m)` on the variance of a law on `[0, 1]`, maximised over the means
/// `m ∈ [mu − mu_slack, mu + mu_slack]` the slack allows (`papers/replicate-judge.md` §4).
#[must_use]
pub(crate) fn bernstein_variance_bound(mu: f64, mu_slack: f64) -> f64 {
    let (lo, hi) = ((mu - mu_slack).max(0.0), (mu + mu_slack).min(1.0));
    let m = 0.5_f64.clamp(lo.min(hi), hi.max(lo));
    (m * (1.0 - m)).max(0.0)
}

/// Two-sided p-value of a mean of `k` i.i.d. values in `[0, 1]` lying `excess` (≥ 0, units of the
/// range, slack already subtracted) from their mean, known to within `mu_slack` of `mu` ∈ [0, 1].
/// Hoeffding, `2·exp(−2k x²)`, or Bernstein with the Bhatia–Davis variance bound `v`
/// ([`bernstein_variance_bound`]), `2·exp(−k x²/(2v + 2x/3))`: the one with the smaller threshold
/// at `design_level`, chosen before the data (so either way the p-value is valid).
#[must_use]
pub(crate) fn entry_p_value(
    k: usize,
    mu: f64,
    mu_slack: f64,
    excess: f64,
    design_level: f64,
) -> f64 {
    if excess.is_nan() {
        return 0.0;
    }
    if excess <= 0.0 {
        return 1.0;
    }
    let kf = k as f64;
    let v = bernstein_variance_bound(mu, mu_slack);
    let t = (2.0 / design_level).ln();
    let x_hoeffding = (t / (2.0 * kf)).sqrt();
    // Bernstein's threshold: the positive root of k x² = t(2v + 2x/3).
    let b = 2.0 * t / (3.0 * kf);
    let x_bernstein = 0.5 * (b + (b * b + 8.0 * v * t / kf).sqrt());
    let exponent = if x_bernstein < x_hoeffding {
        kf * excess * excess / (2.0 * v + 2.0 * excess / 3.0)
    } else {
        2.0 * kf * excess * excess
    };
    (2.0 * (-exponent).exp()).min(1.0)
}

/// Judge K ≥ 2 replicate renders (`replicates[k]` row-major RGB) of the scene whose oracle is
/// `expected`, each at `options.spp`, with `directions` from [`camera_directions`] (empty for the
/// proven entry test alone). `options.pit_seed` is unused.
pub fn check_replicates(
    expected: &ExpectedImage,
    directions: &[Direction],
    replicates: &[Vec<[f64; 3]>],
    options: &JudgeOptions,
) -> Result<ReplicateVerdict, ReplicateError> {
    check_replicates_without(expected, directions, replicates, options, &|_| false)
}

/// [`check_replicates`] over the pixels `i` with `!left_out(i)` only: the others enter neither
/// the entry test (nor its Bonferroni count) nor any direction's sum. Valid for any choice made
/// without the images; it costs power only.
pub(crate) fn check_replicates_without(
    expected: &ExpectedImage,
    directions: &[Direction],
    replicates: &[Vec<[f64; 3]>],
    options: &JudgeOptions,
    left_out: &dyn Fn(usize) -> bool,
) -> Result<ReplicateVerdict, ReplicateError> {
    let k = replicates.len();
    if k < 2 {
        return Err(ReplicateError::TooFewReplicates(k));
    }
    if options.spp == 0 || options.spp > 1 << 20 {
        return Err(ReplicateError::BadSpp(options.spp));
    }
    if !(options.alpha > 0.0 && options.alpha < 1.0) {
        return Err(ReplicateError::BadAlpha(options.alpha));
    }
    let pixels = expected.mean.len();
    for (index, r) in replicates.iter().enumerate() {
        if r.len() != pixels {
            return Err(ReplicateError::SizeMismatch {
                index,
                got: r.len(),
                want: pixels,
            });
        }
    }
    for d in directions {
        if d.weights.len() != pixels {
            return Err(ReplicateError::BadDirection {
                name: d.name.clone(),
                got: d.weights.len(),
                want: pixels,
            });
        }
    }
    let directions_skipped = !directions.is_empty() && options.spp < MIN_DIRECTION_SPP;
    let directions = if directions_skipped { &[] } else { directions };
    let direction_level = if directions.is_empty() {
        0.0
    } else {
        0.5 * options.alpha
    };
    let skipped_pixels = (0..pixels).filter(|&i| left_out(i)).count();
    let entry_level =
        (options.alpha - direction_level) / (3 * (pixels - skipped_pixels).max(1)) as f64;
    let angle = options.rays.angle_rad();
    let kf = k as f64;
    let width = expected.width.max(1) as usize;
    let mut entries = Vec::with_capacity(3 * pixels);
    // Per entry: the slack δ on |E X − μ| (file rounding, accumulation, oracle error).
    let mut slack = vec![[0.0_f64; 3]; pixels];
    for i in (0..pixels).filter(|&i| !left_out(i)) {
        let law = expected.pixel_law(i);
        let tv =
            (expected.tv_error_estimate(i) + angle * expected.edge_sensitivity_per_rad[i]).min(1.0);
        for c in 0..3 {
            let (mut lo, mut hi, mut mean_abs) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            for (&id, &p) in law.ids.iter().zip(law.probabilities) {
                let v = expected.outcomes[id as usize][c];
                lo = lo.min(v);
                hi = hi.max(v);
                mean_abs += p * v.abs();
            }
            let range = (hi - lo).max(0.0);
            let values = replicates.iter().map(|r| r[i][c]);
            let delta = values
                .clone()
                .map(|x| {
                    value_slack(
                        x,
                        realised_abs_mean(x, mean_abs, lo, lo.abs().max(hi.abs())),
                        options.spp,
                        options.sample_types[c],
                        options.accumulator,
                    )
                })
                .fold(0.0_f64, f64::max);
            let mu = expected.mean[i][c];
            let d = delta + tv * range + expected.mean_error_estimate(i, c);
            slack[i][c] = d;
            let outside = values.clone().any(|x| !(x >= lo - d && x <= hi + d));
            let mean = values.sum::<f64>() / kf;
            let p = if outside {
                0.0
            } else if range <= 0.0 {
                if (mean - mu).abs() <= d { 1.0 } else { 0.0 }
            } else {
                let excess = ((mean - mu).abs() - d) / range;
                let m = ((mu - lo) / range).clamp(0.0, 1.0);
                entry_p_value(k, m, d / range, excess, entry_level)
            };
            entries.push(EntryTest {
                x: (i % width) as u32,
                y: (i / width) as u32,
                channel: c,
                mean,
                expected: mu,
                p_value: p,
            });
        }
    }
    let failing_entries = entries.iter().filter(|e| e.p_value < entry_level).count();
    entries.sort_by(|a, b| a.p_value.total_cmp(&b.p_value));
    entries.truncate(10);
    let tests: Vec<DirectionTest> = directions
        .iter()
        .map(|d| direction_test(&judged_only(d, left_out), expected, &slack, replicates))
        .collect();
    let min_p = tests.iter().map(|t| t.p_value).fold(1.0_f64, f64::min);
    let direction_p = (min_p * tests.len().max(1) as f64).min(1.0);
    Ok(ReplicateVerdict {
        replicates: k,
        spp: options.spp,
        alpha: options.alpha,
        entry_level,
        failing_entries,
        worst: entries,
        direction_p,
        direction_level,
        directions_skipped,
        passed: failing_entries == 0 && (tests.is_empty() || direction_p >= direction_level),
        directions: tests,
        skipped_pixels,
    })
}

/// `d` with weight 0 on the pixels left out.
fn judged_only(d: &Direction, left_out: &dyn Fn(usize) -> bool) -> Direction {
    let weights = d
        .weights
        .iter()
        .enumerate()
        .map(|(i, w)| if left_out(i) { [0.0; 3] } else { *w })
        .collect();
    Direction {
        name: d.name.clone(),
        weights,
    }
}

fn direction_test(
    d: &Direction,
    expected: &ExpectedImage,
    slack: &[[f64; 3]],
    replicates: &[Vec<[f64; 3]>],
) -> DirectionTest {
    let k = replicates.len();
    let kf = k as f64;
    let s: Vec<f64> = replicates
        .iter()
        .map(|r| {
            r.iter()
                .zip(&expected.mean)
                .zip(&d.weights)
                .map(|((x, m), w)| (0..3).map(|c| w[c] * (x[c] - m[c])).sum::<f64>())
                .sum()
        })
        .collect();
    let bias: f64 = d
        .weights
        .iter()
        .zip(slack)
        .map(|(w, e)| (0..3).map(|c| w[c].abs() * e[c]).sum::<f64>())
        .sum();
    let mean = s.iter().sum::<f64>() / kf;
    let sd = (s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (kf - 1.0)).sqrt();
    let excess = (mean.abs() - bias).max(0.0);
    let (t, p) = if !mean.is_finite() || !sd.is_finite() {
        (f64::INFINITY, 0.0)
    } else if excess <= 0.0 {
        (0.0, 1.0)
    } else if sd <= 0.0 {
        (f64::INFINITY, 0.0)
    } else {
        let t = excess * kf.sqrt() / sd;
        let p = StudentsT::new(0.0, 1.0, kf - 1.0).map_or(0.0, |st| (2.0 * st.sf(t)).min(1.0));
        (t, p)
    };
    DirectionTest {
        name: d.name.clone(),
        mean,
        sd,
        slack: bias,
        t,
        dof: k - 1,
        p_value: p,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::rng::keyed_rng;
    use rand::RngExt;

    #[test]
    fn entry_p_value_is_super_uniform_on_rare_and_fair_two_point_laws() {
        // Replicate means of a two-point law (value 1 with probability q), the worst case for a
        // bound on [0, 1]: P(p ≤ level) ≤ level + 4 binomial σ, at every design level tried.
        let trials = 20_000u32;
        for (q, k) in [(0.02, 4usize), (0.02, 16), (0.5, 4), (0.5, 16), (0.2, 8)] {
            let mut rng = keyed_rng(11, &[(q * 100.0) as u64, k as u64]);
            for level in [0.05, 0.2, 0.5] {
                let mut hits = 0u32;
                for _ in 0..trials {
                    let m = (0..k).filter(|_| rng.random::<f64>() < q).count() as f64 / k as f64;
                    let p = entry_p_value(k, q, 0.0, (m - q).abs(), level);
                    hits += u32::from(p <= level);
                }
                let rate = f64::from(hits) / f64::from(trials);
                let sigma = (level * (1.0 - level) / f64::from(trials)).sqrt();
                assert!(
                    rate <= level + 4.0 * sigma,
                    "q {q}, K {k}, level {level}: {rate}"
                );
            }
        }
    }

    #[test]
    fn entry_p_value_closed_forms() {
        // Fair coin, K = 8: Bhatia–Davis v = 1/4 never beats Hoeffding, p = 2·exp(−2·8·0.3²).
        let p = entry_p_value(8, 0.5, 0.0, 0.3, 1e-3);
        assert!((p - 2.0 * (-16.0f64 * 0.09).exp()).abs() < 1e-15);
        // A dark pixel (μ = 0.01), K = 16: Bernstein, p = 2·exp(−16x²/(2v + 2x/3)).
        let (v, x) = (0.01 * 0.99, 0.2);
        let p = entry_p_value(16, 0.01, 0.0, x, 1e-3);
        assert!((p - 2.0 * (-16.0 * x * x / (2.0 * v + 2.0 * x / 3.0)).exp()).abs() < 1e-15);
    }

    #[test]
    fn bernstein_variance_bound_is_the_largest_over_the_slack_interval() {
        assert!((bernstein_variance_bound(0.01, 0.0) - 0.01 * 0.99).abs() < 1e-15);
        assert!((bernstein_variance_bound(0.01, 0.1) - 0.11 * 0.89).abs() < 1e-15);
        assert!((bernstein_variance_bound(0.99, 0.005) - 0.985 * 0.015).abs() < 1e-15);
        assert_eq!(bernstein_variance_bound(0.45, 0.1), 0.25);
        assert_eq!(bernstein_variance_bound(0.0, 0.0), 0.0);
    }

    #[test]
    fn direction_test_matches_a_hand_computed_t() {
        // One pixel, weight 1 on R; replicates 0.1, 0.3, 0.2, 0.4 about μ = 0.
        let law = super::super::image::PixelResult {
            ids: vec![0, 1],
            probabilities: vec![1.0, 0.0],
            errors: vec![0.0, 0.0],
            edge_sensitivity_per_rad: 0.0,
            converged: true,
            error_kind: super::super::image::ErrorKind::Bound,
        };
        let e = ExpectedImage::from_pixel_laws(1, 1, vec![[0.0; 3], [1.0; 3]], vec![law], 0.0);
        let d = Direction {
            name: "r".into(),
            weights: vec![[1.0, 0.0, 0.0]],
        };
        let reps: Vec<Vec<[f64; 3]>> = [0.1, 0.3, 0.2, 0.4]
            .iter()
            .map(|&v| vec![[v, 0.0, 0.0]])
            .collect();
        let t = direction_test(&d, &e, &[[0.0; 3]], &reps);
        // mean 0.25, sd = √(0.05/3), t = 0.25·2/sd = 3.873, two-sided p(t₃) = 0.03047.
        assert!((t.t - 0.25 * 2.0 / (0.05f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((t.p_value - 0.030_466).abs() < 1e-5, "{}", t.p_value);
        assert_eq!(t.dof, 3);
    }
}
