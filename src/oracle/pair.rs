//! Judging two renders of one scene against each other when no oracle exists (`camsim compare`,
//! camsim against the stored Mitsuba references): each render brings the variance of its pixel
//! mean, and the per-entry z-score is judged by [`judge()`](super::judge::judge).
//!
//! The z-score of an entry (one channel of one pixel) is
//! `z = (a − b) / √(var_a + var_b + floor²)`, with the rounding floor
//! `floor = 4e-6·max(|a|, |b|) + 1e-9`: renderers accumulate in f32, so pixels without sampling
//! noise (a uniform background) still differ by ~1e-6 relative between two renderers. Entries
//! whose variance is within that floor carry no sampling noise; they are judged by their z-score
//! but left out of the global statistics (the judge's χ² and [`PairVerdict::mean_z2_noisy`]).

use super::judge::{Comparison, Verdict, judge};

/// Relative part of the rounding floor on the standard error of a difference (f32 accumulation).
pub const RELATIVE_ROUNDING_FLOOR: f64 = 4e-6;
/// Absolute part of the rounding floor, in the images' radiance units.
pub const ABSOLUTE_ROUNDING_FLOOR: f64 = 1e-9;

/// Why two renders cannot be compared.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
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
}

/// The verdict on a pair of renders.
#[derive(Debug, Clone, PartialEq)]
pub struct PairVerdict {
    /// The judge's verdict on `a` against `b` (per-entry z, pass fraction, global χ²).
    pub verdict: Verdict,
    /// Mean z² over the entries with sampling noise (variance above the rounding floor). ≈ 1 when
    /// both variances are right; far above 1 where z is not Gaussian (rare hits on tiny
    /// emitters). 0 if no entry is noisy.
    pub mean_z2_noisy: f64,
}

/// The rounding floor on the standard error of `a − b` (see the module doc).
#[must_use]
pub fn rounding_floor(a: f64, b: f64) -> f64 {
    RELATIVE_ROUNDING_FLOOR * a.abs().max(b.abs()) + ABSOLUTE_ROUNDING_FLOOR
}

impl<'a> RenderPair<'a> {
    /// A pair of `width`-pixel-wide renders `a` and `b` with the variances of their pixel means.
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
        })
    }

    /// Judge `a` against `b` at family-wise level `alpha` (in (0, 1)).
    #[must_use]
    pub fn judge(&self, alpha: f64) -> PairVerdict {
        let n = self.a.len();
        let mut variance = Vec::with_capacity(n);
        let mut kurtosis = Vec::with_capacity(n);
        let mut noisy = Vec::with_capacity(n);
        for i in 0..n {
            let (mut v, mut k, mut is_noisy) = ([0.0; 3], [f64::INFINITY; 3], [false; 3]);
            for c in 0..3 {
                let floor = rounding_floor(self.a[i][c], self.b[i][c]);
                let sampling = self.var_a[i][c] + self.var_b[i][c];
                v[c] = sampling + floor * floor;
                is_noisy[c] = sampling > floor * floor;
                if is_noisy[c] {
                    k[c] = 3.0;
                }
            }
            variance.push(v);
            kurtosis.push(k);
            noisy.push(is_noisy);
        }
        let verdict = judge(
            &Comparison {
                width: self.width,
                value: self.a,
                expected: self.b,
                variance: &variance,
                kurtosis: Some(&kurtosis),
            },
            alpha,
        );
        let (mut z2, mut count) = (0.0, 0usize);
        for (z, noisy) in verdict.z_image.iter().zip(&noisy) {
            for c in 0..3 {
                if noisy[c] {
                    z2 += z[c] * z[c];
                    count += 1;
                }
            }
        }
        PairVerdict {
            verdict,
            mean_z2_noisy: z2 / count.max(1) as f64,
        }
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

    #[test]
    fn noiseless_pixels_pass_within_f32_rounding_and_fail_beyond_it() {
        let n = 64;
        let zero = vec![[0.0; 3]; n];
        let a = vec![[0.5; 3]; n];
        let rounded = vec![[0.5 * (1.0 + 1e-6); 3]; n];
        let v = RenderPair::new(8, &a, &zero, &rounded, &zero)
            .unwrap()
            .judge(1e-4);
        assert_eq!(v.verdict.pass_fraction, 1.0);
        assert_eq!(v.mean_z2_noisy, 0.0, "no entry has sampling noise");
        // Power twin: a 1e-4 relative offset is 25 floors, far beyond any threshold.
        let off = vec![[0.5 * (1.0 + 1e-4); 3]; n];
        let v = RenderPair::new(8, &a, &zero, &off, &zero)
            .unwrap()
            .judge(1e-4);
        assert_eq!(v.verdict.pass_fraction, 0.0);
    }

    #[test]
    fn mean_z2_is_one_for_right_variances_and_catches_a_bias() {
        let (n, var) = (4096, 1e-4);
        let a = noisy(n, 1.0, var, 1);
        let b = noisy(n, 1.0, var, 2);
        let v_ab = vec![[var; 3]; n];
        let v = RenderPair::new(64, &a, &v_ab, &b, &v_ab)
            .unwrap()
            .judge(1e-4);
        // 3·4096 entries: the mean of z² has standard deviation √(2/12288) ≈ 0.013.
        assert!((v.mean_z2_noisy - 1.0).abs() < 0.06, "{}", v.mean_z2_noisy);
        assert!(v.verdict.passed, "{:?}", v.verdict.p_value);
        // Power twin near threshold: a bias of 0.5 σ_diff in every entry lifts mean z² to 1.25.
        let biased = noisy(n, 1.0 + 0.5 * (2.0 * var).sqrt(), var, 2);
        let v = RenderPair::new(64, &a, &v_ab, &biased, &v_ab)
            .unwrap()
            .judge(1e-4);
        assert!(v.mean_z2_noisy > 1.15, "{}", v.mean_z2_noisy);
        assert!(!v.verdict.passed, "global χ² must reject a 0.5σ bias");
    }
}
