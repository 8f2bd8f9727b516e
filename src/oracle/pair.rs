//! Judging two renders of one scene against each other when no oracle exists (`camsim compare`,
//! camsim against the stored Mitsuba and Cycles references). Two statistics:
//!
//! - [`RenderPair::judge_bounded`] (the default of `camsim compare`): calibrated at every spp.
//!   Every sample is assumed in `[0, M_c]` per channel; each entry's difference gets a
//!   distribution-free p-value from Bernstein's inequality with empirical-variance upper bounds
//!   (`super::bounded`, `papers/render-pair-test.md`), Hoeffding's without variances. The
//!   verdict has check-image's two parts at `α/2` each: every pixel (Bonferroni over channels,
//!   Šidák over pixels) and the image-wide mean difference per channel (the same bound over all
//!   pixels; Bonferroni over channels).
//! - [`RenderPair::judge_normal`]: the per-entry normal z of the difference and the global χ²
//!   (approximate: false-alarms at low spp, `validation/compare_false_alarm.md`).
//!
//! Both allow a value slack per entry for rounding, from the one model check-image uses
//! ([`super::rounding`], `papers/rounding-model.md`): each file's sample type, and each
//! renderer's accumulation of its spp samples under its summation algorithm ([`PairRounding`]),
//! so pixels without sampling noise (a uniform background) do not fail on last-digit differences
//! at any spp.

use super::bounded::{MeanDifference, Side};
use super::judge::{ChannelTest, EntryResult, Verdict, assemble, realised_abs_mean, value_slack};
use super::rounding::Accumulator;
use crate::io::SampleType;

/// How each of the two renders' pixel means was rounded: the model of [`super::rounding`] that
/// check-image uses, per image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairRounding {
    /// Samples each renderer summed per pixel in one sum (the spp; for a mean of batch means, the
    /// spp of one batch), ≥ 1.
    pub spp: [u32; 2],
    /// How each image stores R, G, B.
    pub sample_types: [[SampleType; 3]; 2],
    /// How each renderer summed its samples (default [`Accumulator::Unknown`]: recursive f32).
    pub accumulators: [Accumulator; 2],
}

impl PairRounding {
    /// `spp` samples per pixel summed by renderers of unknown accumulation, stored as f32.
    #[must_use]
    pub fn new(spp: [u32; 2]) -> Self {
        Self {
            spp,
            sample_types: [[SampleType::F32; 3]; 2],
            accumulators: [Accumulator::Unknown; 2],
        }
    }

    /// Bound on the rounding in `a − b` (channel `c`, pixel means `a` and `b` of non-negative
    /// samples): each image's storage and accumulation bound at its own value, as check-image's
    /// value slack (`papers/rounding-model.md` §2).
    #[must_use]
    pub fn slack(&self, a: f64, b: f64, c: usize) -> f64 {
        let one = |i: usize, x: f64| {
            let abs_mean = realised_abs_mean(x, 0.0, 0.0, x.abs());
            value_slack(
                x,
                abs_mean,
                self.spp[i],
                self.sample_types[i][c],
                self.accumulators[i],
            )
        };
        one(0, a) + one(1, b)
    }
}

/// Why two renders cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PairError {
    /// The four planes do not all have `width × height` entries.
    #[error("the renders and their variances differ in size: {0:?} entries")]
    SizeMismatch([usize; 4]),
    /// The width is zero or does not divide the number of pixels.
    #[error("width {width} px does not divide {pixels} pixels")]
    BadWidth {
        /// The width given.
        width: u32,
        /// The number of pixels.
        pixels: usize,
    },
    /// A pixel mean outside `[0, M]` (beyond its rounding slack): the per-sample bound is wrong.
    #[error(
        "image {image} pixel ({x}, {y}) channel {channel}: mean {value} is outside [0, {bound}], the per-sample bound"
    )]
    OutsideSampleBound {
        /// `a` or `b`.
        image: char,
        /// Column.
        x: u32,
        /// Row.
        y: u32,
        /// Channel name.
        channel: &'static str,
        /// The pixel mean.
        value: f64,
        /// The bound `M` of that channel.
        bound: f64,
    },
    /// A per-sample bound that is negative or not finite, or a sample count of 0.
    #[error("bad bounded-test options: {0}")]
    BadOptions(String),
    /// The normal statistic was asked for with entries whose variance is +∞ (a 1-spp render):
    /// their z is 0 whatever the images hold, so they would pass unjudged.
    #[error(
        "{entries} of {total} entries have an infinite variance (R.var = +inf, as a 1-spp render \
         writes): the normal z of such an entry is 0 whatever the images hold, so it cannot be \
         judged; render with spp >= 2, or use --statistic bounded, which needs no variances"
    )]
    InfiniteVariance {
        /// Entries (pixel × channel) with a non-finite summed variance.
        entries: usize,
        /// All entries.
        total: usize,
    },
}

/// Which statistic judges a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PairStatistic {
    /// Distribution-free bounds for samples in `[0, M]` ([`RenderPair::judge_bounded`]).
    #[default]
    Bounded,
    /// Normal z and χ² ([`RenderPair::judge_normal`]; approximate).
    Normal,
}

/// What the bounded statistic assumes about the two renders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundedOptions {
    /// Independent samples behind each image's pixel mean and variance: the spp, or the number
    /// of batches when the variance comes from batch means (each batch mean is one sample in
    /// `[0, M]`). ≥ 1.
    pub samples: [u32; 2],
    /// Per-sample upper bound `M` per channel (radiance units, ≥ 0): every sample of both renders
    /// lies in `[0, M_c]`.
    pub sample_max: [f64; 3],
}

impl BoundedOptions {
    /// The per-sample bound from one value (every channel) or three (R, G, B), each finite and
    /// > 0; `name` is how the caller's user spells the option (e.g. `--sample-max`).
    pub(crate) fn sample_max_from(name: &str, values: &[f64]) -> Result<[f64; 3], PairError> {
        let m = match *values {
            [m] => [m; 3],
            [r, g, b] => [r, g, b],
            _ => {
                return Err(PairError::BadOptions(format!(
                    "{name} must be one number or R,G,B, got {} values",
                    values.len()
                )));
            }
        };
        if let Some(bad) = m.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return Err(PairError::BadOptions(format!(
                "{name} must be finite and > 0, got {bad}"
            )));
        }
        Ok(m)
    }

    /// `samples` and `sample_max`.
    #[must_use]
    pub fn new(samples: [u32; 2], sample_max: [f64; 3]) -> Self {
        Self {
            samples,
            sample_max,
        }
    }
}

/// Two renders of the same scene, each with the variance of its pixel mean; all planes row-major
/// RGB of one size.
#[derive(Debug, Clone, Copy)]
pub struct RenderPair<'a> {
    width: u32,
    a: &'a [[f64; 3]],
    var_a: &'a [[f64; 3]],
    b: &'a [[f64; 3]],
    var_b: &'a [[f64; 3]],
    rounding: PairRounding,
}

/// The verdict on a pair of renders.
#[derive(Debug, Clone, PartialEq)]
pub struct PairVerdict {
    /// The verdict on `a` against `b`. With [`PairStatistic::Bounded`], `verdict.channels[c]`
    /// holds the image-wide test: `statistic` = mean of `a − b` over the pixels, `dof` = pixels.
    pub verdict: Verdict,
    /// The statistic that produced it.
    pub statistic: PairStatistic,
    /// Mean z² over the entries with sampling noise (variance above the rounding floor). ≈ 1 when
    /// both variances are right; far above 1 where z is not Gaussian (rare hits on tiny
    /// emitters). 0 if no entry is noisy.
    pub mean_z2_noisy: f64,
}

/// One image's [`Side`] for channel `c` over the pixels `range`: its one-sample variances are
/// `samples ×` the variances of the mean, in units of `scale = M²` (`None` if any is not finite).
fn side(
    var_of_mean: &[[f64; 3]],
    samples: f64,
    c: usize,
    scale: f64,
    range: std::ops::Range<usize>,
) -> Side {
    let sum: f64 = var_of_mean[range].iter().map(|v| v[c] * samples).sum();
    Side {
        samples,
        variance_sum: sum.is_finite().then_some(sum / scale),
    }
}

impl<'a> RenderPair<'a> {
    /// A pair of `width`-pixel-wide renders `a` and `b` with the variances of their pixel means,
    /// each one sample per pixel stored as f32 until [`RenderPair::with_rounding`] says how they
    /// were made.
    pub fn new(
        width: u32,
        a: &'a [[f64; 3]],
        var_a: &'a [[f64; 3]],
        b: &'a [[f64; 3]],
        var_b: &'a [[f64; 3]],
    ) -> Result<Self, PairError> {
        let sizes = [a.len(), var_a.len(), b.len(), var_b.len()];
        if sizes.iter().any(|&n| n != a.len()) {
            return Err(PairError::SizeMismatch(sizes));
        }
        if width == 0 || !a.len().is_multiple_of(width as usize) {
            return Err(PairError::BadWidth {
                width,
                pixels: a.len(),
            });
        }
        Ok(Self {
            width,
            a,
            var_a,
            b,
            var_b,
            rounding: PairRounding::new([1, 1]),
        })
    }

    /// The pair with the renders' rounding model: their spp, storage and accumulators.
    #[must_use]
    pub fn with_rounding(self, rounding: PairRounding) -> Self {
        Self { rounding, ..self }
    }

    /// Entries (pixel × channel) whose summed variance `var_a + var_b` is not finite.
    #[must_use]
    pub(crate) fn infinite_variance_entries(&self) -> usize {
        self.var_a
            .iter()
            .zip(self.var_b)
            .flat_map(|(a, b)| (0..3).map(move |c| a[c] + b[c]))
            .filter(|v| !v.is_finite())
            .count()
    }

    /// [`RenderPair::judge_normal`], refusing a pair with any infinite variance
    /// ([`PairError::InfiniteVariance`]): the front-ends' entry point.
    pub(crate) fn judge_normal_checked(&self, alpha: f64) -> Result<PairVerdict, PairError> {
        match self.infinite_variance_entries() {
            0 => Ok(self.judge_normal(alpha)),
            entries => Err(PairError::InfiniteVariance {
                entries,
                total: 3 * self.a.len(),
            }),
        }
    }

    /// Judge `a` against `b` at family-wise level `alpha` (in (0, 1)) by normal z-scores
    /// (approximate; see the module doc).
    ///
    /// The global χ² counts only entries that carry information: those with sampling noise above
    /// the rounding floor. A noiseless entry's z is ~0 by construction, so counting it adds a degree
    /// of freedom and no statistic, which drowns a real shift (its own pixel test still judges it).
    /// An entry with infinite variance is not judged at all (p = 1);
    /// `RenderPair::judge_normal_checked` refuses such a pair.
    #[must_use]
    pub fn judge_normal(&self, alpha: f64) -> PairVerdict {
        use statrs::distribution::{ContinuousCDF, Normal};
        let entries: Vec<[EntryResult; 3]> = (0..self.a.len())
            .map(|i| {
                std::array::from_fn(|c| {
                    let (a, b) = (self.a[i][c], self.b[i][c]);
                    let d = a - b;
                    let sampling = self.var_a[i][c] + self.var_b[i][c];
                    if !d.is_finite() {
                        return EntryResult {
                            p: 0.0,
                            method: None,
                            z2: None,
                        };
                    }
                    if !sampling.is_finite() {
                        return EntryResult {
                            p: 1.0,
                            method: None,
                            z2: None,
                        };
                    }
                    let floor2 = self.rounding.slack(a, b, c).powi(2);
                    let z = d / (sampling + floor2).sqrt();
                    EntryResult {
                        p: (2.0 * Normal::standard().sf(z.abs())).min(1.0),
                        method: None,
                        z2: (sampling > floor2).then_some(z * z),
                    }
                })
            })
            .collect();
        let verdict = assemble(self.width, self.a, self.b, &entries, alpha);
        let (z2, count) = verdict
            .channels
            .iter()
            .fold((0.0, 0usize), |(s, n), t| (s + t.statistic, n + t.dof));
        PairVerdict {
            verdict,
            statistic: PairStatistic::Normal,
            mean_z2_noisy: z2 / count.max(1) as f64,
        }
    }

    /// Check that every pixel mean lies in `[−δ, M + δ]`.
    fn check_domain(&self, o: &BoundedOptions) -> Result<(), PairError> {
        let w = self.width as usize;
        for (image, plane) in [('a', self.a), ('b', self.b)] {
            let side = usize::from(image == 'b');
            for (i, px) in plane.iter().enumerate() {
                for c in 0..3 {
                    let (x, m) = (px[c], o.sample_max[c]);
                    let (a, b) = if side == 0 { (x, 0.0) } else { (0.0, x) };
                    let slack = self.rounding.slack(a, b, c);
                    if !(x >= -slack && x <= m + slack) {
                        return Err(PairError::OutsideSampleBound {
                            image,
                            x: (i % w) as u32,
                            y: (i / w) as u32,
                            channel: ["R", "G", "B"][c],
                            value: x,
                            bound: m,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Judge `a` against `b` at family-wise level `alpha` (in (0, 1)) by the bounded statistic:
    /// a false-alarm rate ≤ `alpha` at any sample count when every sample of both renders is
    /// i.i.d. per pixel in `[0, M_c]` (see the module doc). Errors if a pixel mean contradicts
    /// the bound.
    pub fn judge_bounded(&self, alpha: f64, o: &BoundedOptions) -> Result<PairVerdict, PairError> {
        if o.samples.contains(&0) {
            return Err(PairError::BadOptions("a sample count is 0".into()));
        }
        if let Some(m) = o.sample_max.iter().find(|m| !(m.is_finite() && **m >= 0.0)) {
            return Err(PairError::BadOptions(format!("per-sample bound {m}")));
        }
        self.check_domain(o)?;
        let (n, m) = (f64::from(o.samples[0]), f64::from(o.samples[1]));
        let slack = |i: usize, c: usize| self.rounding.slack(self.a[i][c], self.b[i][c], c);
        let sides = |c: usize, range: std::ops::Range<usize>| {
            let scale = o.sample_max[c] * o.sample_max[c];
            (
                side(self.var_a, n, c, scale, range.clone()),
                side(self.var_b, m, c, scale, range),
            )
        };
        // Design levels (fixed before the data): an entry's share of the every-pixel part, and a
        // channel's share of the global part.
        let px = self.a.len();
        let entry_level = crate::stats::sidak::sidak(0.5 * alpha, px.max(1)) / 3.0;
        let channel_level = alpha / 6.0;
        let p_of = |c: usize, d: f64, delta: f64, (a, b): (Side, Side), entries: usize| {
            let bound = o.sample_max[c];
            if bound == 0.0 {
                return if d.abs() <= delta { 1.0 } else { 0.0 };
            }
            let design = if entries == 1 {
                entry_level
            } else {
                channel_level
            };
            MeanDifference::designed_at(entries as f64, a, b, design)
                .p_value((d.abs() - delta) / bound)
        };
        let entries: Vec<[EntryResult; 3]> = (0..self.a.len())
            .map(|i| {
                std::array::from_fn(|c| {
                    let d = self.a[i][c] - self.b[i][c];
                    let s = sides(c, i..i + 1);
                    EntryResult {
                        p: p_of(c, d, slack(i, c), s, 1),
                        method: None,
                        z2: None,
                    }
                })
            })
            .collect();
        let mut verdict = assemble(self.width, self.a, self.b, &entries, alpha);
        verdict.channels = std::array::from_fn(|c| {
            let mean = (0..px).map(|i| self.a[i][c] - self.b[i][c]).sum::<f64>() / px as f64;
            let delta = (0..px).map(|i| slack(i, c)).sum::<f64>() / px as f64;
            let s = sides(c, 0..px);
            ChannelTest {
                statistic: mean,
                dof: px,
                p_value: p_of(c, mean, delta, s, px),
            }
        });
        let p_min = verdict
            .channels
            .iter()
            .map(|t| t.p_value)
            .fold(1.0_f64, f64::min);
        verdict.p_value = (3.0 * p_min).min(1.0);
        verdict.passed = px > 0 && verdict.failing_pixels == 0 && verdict.p_value >= 0.5 * alpha;
        let mean_z2_noisy = self.judge_normal(alpha).mean_z2_noisy;
        Ok(PairVerdict {
            verdict,
            statistic: PairStatistic::Bounded,
            mean_z2_noisy,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::rng::keyed_rng;
    use rand_distr::{Distribution, StandardNormal};

    /// `n` pixels of value `mean` plus Gaussian noise of variance `var` (seeded).
    fn noisy(n: usize, mean: f64, var: f64, seed: u64) -> Vec<[f64; 3]> {
        let mut rng = keyed_rng(seed, &[0x5041]);
        (0..n)
            .map(|_| {
                std::array::from_fn(|_| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    mean + var.sqrt() * z
                })
            })
            .collect()
    }

    #[test]
    fn sizes_must_agree() {
        let one = [[0.0; 3]];
        let two = [[0.0; 3]; 2];
        assert!(matches!(
            RenderPair::new(1, &one, &one, &two, &two),
            Err(PairError::SizeMismatch(_))
        ));
        assert!(matches!(
            RenderPair::new(0, &one, &one, &one, &one),
            Err(PairError::BadWidth { .. })
        ));
        assert!(RenderPair::new(2, &two, &two, &two, &two).is_ok());
    }

    /// Noiseless pixels at `a` against `b`, judged by the normal statistic with both renders
    /// summed as `acc` over `spp` samples.
    fn noiseless_normal(a: f64, b: f64, spp: u32, acc: Accumulator) -> PairVerdict {
        let n = 64;
        let zero = vec![[0.0; 3]; n];
        let (a, b) = (vec![[a; 3]; n], vec![[b; 3]; n]);
        let rounding = PairRounding {
            accumulators: [acc; 2],
            ..PairRounding::new([spp; 2])
        };
        RenderPair::new(8, &a, &zero, &b, &zero)
            .unwrap()
            .with_rounding(rounding)
            .judge_normal(1e-4)
    }

    #[test]
    fn noiseless_pixels_pass_within_the_rounding_model_and_fail_beyond_it() {
        let v = noiseless_normal(0.5, 0.5 * (1.0 + 1e-6), 64, Accumulator::F32);
        assert_eq!(v.verdict.pass_fraction, 1.0);
        assert_eq!(v.mean_z2_noisy, 0.0, "no entry has sampling noise");
        // The model grows with N like check-image's: a 1e-4 relative offset is within recursive
        // f32 sums of 4096 samples (bound ≈ 4095·u per image) …
        let off = 0.5 * (1.0 + 1e-4);
        assert_eq!(
            noiseless_normal(0.5, off, 4096, Accumulator::F32)
                .verdict
                .pass_fraction,
            1.0
        );
        // … and the twins: the same offset is caught when the renders summed in f64, or summed
        // 64 samples in f32 (the old fixed floor, 4e-6 relative, would have failed it at 4096).
        for (spp, acc) in [(4096, Accumulator::F64), (64, Accumulator::F32)] {
            let v = noiseless_normal(0.5, off, spp, acc);
            assert_eq!(v.verdict.pass_fraction, 0.0, "{spp} {acc:?}");
        }
    }

    /// One model: compare's slack of `a − b` is check-image's value slack of each image at its own
    /// value, for every accumulator and storage type.
    #[test]
    fn the_pair_slack_is_check_images_value_slack_of_each_image() {
        for acc in Accumulator::ALL {
            for st in [SampleType::F16, SampleType::F32] {
                let r = PairRounding {
                    spp: [256, 16384],
                    sample_types: [[st; 3], [SampleType::F32; 3]],
                    accumulators: [acc, Accumulator::F64],
                };
                let (a, b) = (0.3, 0.7);
                let own =
                    |x: f64, n, st, acc| value_slack(x, x * (1.0 + 2f64.powi(-22)), n, st, acc);
                let want = own(a, 256, st, acc) + own(b, 16384, SampleType::F32, Accumulator::F64);
                assert_eq!(r.slack(a, b, 1), want, "{acc:?} {st:?}");
            }
        }
    }

    #[test]
    fn normal_refuses_infinite_variances_that_would_pass_anything() {
        // A 1-spp render (R.var = +∞) against one with half its pixels blacked out.
        let n = 64;
        let a = vec![[0.5; 3]; n];
        let mut b = a.clone();
        b[..32].fill([0.0; 3]);
        let inf = vec![[f64::INFINITY; 3]; n];
        let pair = RenderPair::new(8, &a, &inf, &b, &inf).unwrap();
        assert_eq!(pair.infinite_variance_entries(), 3 * n);
        assert_eq!(
            pair.judge_normal_checked(1e-4),
            Err(PairError::InfiniteVariance {
                entries: 3 * n,
                total: 3 * n
            })
        );
        // The unchecked judge counts none of them in the global part.
        let v = pair.judge_normal(1e-4);
        assert_eq!(v.verdict.channels.map(|t| t.dof), [0; 3]);
        // Finite variances are judged.
        let zero = vec![[0.0; 3]; n];
        let finite = RenderPair::new(8, &a, &zero, &b, &zero).unwrap();
        assert!(!finite.judge_normal_checked(1e-4).unwrap().verdict.passed);
    }

    #[test]
    fn global_part_counts_only_noisy_entries_so_noiseless_ones_do_not_drown_a_shift() {
        // 4096 px of which 256 are noisy (768 entries): a 0.7 σ shift on the noisy ones lifts
        // their Σz² to ≈ 768·1.49 = 1144, ≈ 9.6 sd above 768. Counting the 11520 noiseless entries
        // as degrees of freedom (z ≈ 0) made it p = 1.
        let (n, noisy_px, var) = (4096, 256, 1e-4);
        let mut v_ab = vec![[0.0; 3]; n];
        v_ab[..noisy_px].fill([var; 3]);
        let mut a = vec![[1.0; 3]; n];
        a[..noisy_px].copy_from_slice(&noisy(noisy_px, 1.0, var, 3));
        let build = |shift: f64| {
            let mut b = vec![[1.0; 3]; n];
            b[..noisy_px].copy_from_slice(&noisy(noisy_px, 1.0 + shift, var, 4));
            b
        };
        let same = build(0.0);
        let v = RenderPair::new(64, &a, &v_ab, &same, &v_ab)
            .unwrap()
            .judge_normal(1e-4);
        assert!(v.verdict.passed, "{:?}", v.verdict.p_value);
        assert_eq!(v.verdict.channels.map(|t| t.dof), [noisy_px; 3]);
        // Power twin: the shift fails the global part, not any pixel.
        let shifted = build(0.7 * (2.0 * var).sqrt());
        let v = RenderPair::new(64, &a, &v_ab, &shifted, &v_ab)
            .unwrap()
            .judge_normal(1e-4);
        assert_eq!(v.verdict.failing_pixels, 0);
        assert!(!v.verdict.passed, "global p {}", v.verdict.p_value);
    }

    #[test]
    fn mean_z2_is_one_for_right_variances_and_catches_a_bias() {
        let (n, var) = (4096, 1e-4);
        let a = noisy(n, 1.0, var, 1);
        let b = noisy(n, 1.0, var, 2);
        let v_ab = vec![[var; 3]; n];
        let v = RenderPair::new(64, &a, &v_ab, &b, &v_ab)
            .unwrap()
            .judge_normal(1e-4);
        // 3·4096 entries: the mean of z² has standard deviation √(2/12288) ≈ 0.013.
        assert!((v.mean_z2_noisy - 1.0).abs() < 0.06, "{}", v.mean_z2_noisy);
        assert!(v.verdict.passed, "{:?}", v.verdict.p_value);
        // Power twin near threshold: a bias of 0.5 σ_diff in every entry lifts mean z² to 1.25.
        let biased = noisy(n, 1.0 + 0.5 * (2.0 * var).sqrt(), var, 2);
        let v = RenderPair::new(64, &a, &v_ab, &biased, &v_ab)
            .unwrap()
            .judge_normal(1e-4);
        assert!(v.mean_z2_noisy > 1.15, "{}", v.mean_z2_noisy);
        assert!(!v.verdict.passed, "global χ² must reject a 0.5σ bias");
    }

    #[test]
    fn the_sample_bound_takes_one_or_three_positive_values() {
        let from = |v: &[f64]| BoundedOptions::sample_max_from("M", v);
        assert_eq!(from(&[2.0]), Ok([2.0; 3]));
        assert_eq!(from(&[1.0, 2.0, 3.0]), Ok([1.0, 2.0, 3.0]));
        for bad in [&[1.0, 2.0][..], &[], &[0.0], &[-1.0, 1.0, 1.0], &[f64::NAN]] {
            assert!(
                matches!(from(bad), Err(PairError::BadOptions(_))),
                "{bad:?}"
            );
        }
    }

    fn bounded(n: u32, m: f64) -> BoundedOptions {
        BoundedOptions::new([n, n], [m; 3])
    }

    #[test]
    fn bounded_noiseless_pixels_pass_within_rounding_and_fail_beyond_it() {
        let n = 64;
        let zero = vec![[0.0; 3]; n];
        let a = vec![[0.5; 3]; n];
        let rounded = vec![[0.5 * (1.0 + 1e-6); 3]; n];
        let pair = RenderPair::new(8, &a, &zero, &rounded, &zero)
            .unwrap()
            .with_rounding(PairRounding::new([4096; 2]));
        let v = pair.judge_bounded(1e-4, &bounded(4096, 1.0)).unwrap();
        assert!(
            v.verdict.passed && v.verdict.min_pixel_p == 1.0,
            "{:?}",
            v.verdict.min_pixel_p
        );
        // f16 storage: 0.8 is stored as 0.7998046875, within the file's rounding.
        let (x, y) = (vec![[0.8; 3]; n], vec![[0.799_804_687_5; 3]; n]);
        let o = bounded(4096, 1.0);
        let mut rounding = PairRounding {
            accumulators: [Accumulator::F64; 2],
            ..PairRounding::new([4096; 2])
        };
        let pair = RenderPair::new(8, &x, &zero, &y, &zero).unwrap();
        assert!(
            !pair
                .with_rounding(rounding)
                .judge_bounded(1e-4, &o)
                .unwrap()
                .verdict
                .passed,
            "f32 slack is too small"
        );
        rounding.sample_types[1] = [SampleType::F16; 3];
        assert!(
            pair.with_rounding(rounding)
                .judge_bounded(1e-4, &o)
                .unwrap()
                .verdict
                .passed
        );
        // Power twin: a 1 % offset of a noiseless pixel at 1e6 samples is far beyond the bound.
        let off = vec![[0.505; 3]; n];
        let pair = RenderPair::new(8, &a, &zero, &off, &zero).unwrap();
        let v = pair.judge_bounded(1e-4, &bounded(1 << 20, 1.0)).unwrap();
        assert_eq!(v.verdict.failing_pixels, n);
    }

    #[test]
    fn bounded_refuses_means_outside_the_sample_bound() {
        let one = [[0.5; 3]];
        let pair = RenderPair::new(1, &one, &one, &one, &one).unwrap();
        assert!(matches!(
            pair.judge_bounded(1e-4, &bounded(16, 0.4)),
            Err(PairError::OutsideSampleBound { image: 'a', .. })
        ));
        let neg = [[-0.1, 0.0, 0.0]];
        let pair = RenderPair::new(1, &one, &one, &neg, &one).unwrap();
        assert!(matches!(
            pair.judge_bounded(1e-4, &bounded(16, 1.0)),
            Err(PairError::OutsideSampleBound {
                image: 'b',
                channel: "R",
                ..
            })
        ));
        assert!(matches!(
            pair.judge_bounded(1e-4, &bounded(0, 1.0)),
            Err(PairError::BadOptions(_))
        ));
    }

    /// `px` pixels of `n`-sample means of Bernoulli(q)·1, with their variances of the mean.
    fn bernoulli_image(px: usize, n: u32, q: f64, seed: u64) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        use rand::RngExt;
        let mut rng = keyed_rng(seed, &[0xBE]);
        let nf = f64::from(n);
        (0..px)
            .map(|_| {
                let k = (0..n).filter(|_| rng.random::<f64>() < q).count() as f64;
                let m = k / nf;
                let s2 = (k - nf * m * m) / (nf - 1.0);
                ([m; 3], [s2 / nf; 3])
            })
            .unzip()
    }

    #[test]
    fn bounded_global_part_catches_a_uniform_shift_the_pixels_miss() {
        // 1024 pixels, 256 samples of Bernoulli(0.3) against Bernoulli(0.3 + 0.02): every pixel
        // is within its bound, but the image-wide mean difference (σ ≈ 0.0013) is ~16σ.
        let (a, va) = bernoulli_image(1024, 256, 0.3, 1);
        let (b, vb) = bernoulli_image(1024, 256, 0.3, 2);
        let pair = RenderPair::new(32, &a, &va, &b, &vb).unwrap();
        let v = pair.judge_bounded(1e-4, &bounded(256, 1.0)).unwrap();
        assert!(v.verdict.passed, "correct pair: {:?}", v.verdict.p_value);
        let (c, vc) = bernoulli_image(1024, 256, 0.32, 2);
        let pair = RenderPair::new(32, &a, &va, &c, &vc).unwrap();
        let v = pair.judge_bounded(1e-4, &bounded(256, 1.0)).unwrap();
        assert_eq!(
            v.verdict.failing_pixels, 0,
            "a 0.02 shift is below every pixel's bound"
        );
        assert!(!v.verdict.passed, "global p {}", v.verdict.p_value);
        // Near its threshold (≈ 0.0065): a 0.01 shift (≈ 8σ) is caught, 0.004 (≈ 3σ) is not.
        let (d, vd) = bernoulli_image(1024, 256, 0.31, 2);
        let pair = RenderPair::new(32, &a, &va, &d, &vd).unwrap();
        assert!(
            !pair
                .judge_bounded(1e-4, &bounded(256, 1.0))
                .unwrap()
                .verdict
                .passed
        );
        let (e, ve) = bernoulli_image(1024, 256, 0.304, 2);
        let pair = RenderPair::new(32, &a, &va, &e, &ve).unwrap();
        assert!(
            pair.judge_bounded(1e-4, &bounded(256, 1.0))
                .unwrap()
                .verdict
                .passed
        );
    }
}
