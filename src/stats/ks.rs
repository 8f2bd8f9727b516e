//! One-sample Kolmogorov–Smirnov test and the two-level (KS of KS p-values) helper.
//!
//! The statistic and p-value come from statrs' `stats_tests::ks_test::ks_onesample`, which takes
//! any `ContinuousCDF<f64, f64>`, so it applies directly to every distribution here (and to an
//! arbitrary closure through `FnCdf`). The p-value is statrs' `TwoSidedAsymptotic`:
//! Kolmogorov's limit law `P(√n·D > x) = 2·Σ_{k≥1} (−1)^{k−1} e^{−2k²x²}`. For finite `n`,
//! `√n·D_n` is stochastically smaller than the limit, so the asymptotic p-value is slightly
//! conservative (too large) for small `n`; use `n ≳ 100` (statrs documents ~5 digits for
//! n > 140).
//!
//! The two-level test draws `K` independent sample sets (one seed each), computes `K` p-values,
//! and tests them against U(0, 1) with the same KS test. It catches samplers whose every single
//! run passes but whose p-values are not uniform (too good or systematically marginal).

use statrs::distribution::ContinuousCDF;
use statrs::statistics::{Max, Min};
use statrs::stats_tests::NaNPolicy;
use statrs::stats_tests::ks_test::{KSOneSampleAlternativeMethod, KSTestError, ks_onesample};
use thiserror::Error;

/// The result of a goodness-of-fit test.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct KsOutcome {
    /// The KS statistic `D = sup |F_n − F|`.
    pub statistic: f64,
    /// Asymptotic two-sided p-value.
    pub p_value: f64,
    /// Significance level used for the verdict.
    pub alpha: f64,
    /// `p_value ≥ alpha`.
    pub passed: bool,
    /// Number of samples (first level) or of p-values (two-level).
    pub n: usize,
}

/// Why a KS test could not run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KsError {
    /// Fewer than two samples (or p-values): no empirical distribution to compare.
    #[error("KS test needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NonFiniteSample {
        /// Index of the sample.
        index: usize,
        /// The sample.
        value: f64,
    },
    /// The significance level is not in `(0, 1)`.
    #[error("alpha must be in (0, 1), got {0}")]
    BadAlpha(f64),
    /// statrs's own KS test refused the input (its message).
    #[error("statrs KS test failed: {0}")]
    Statrs(String),
}

impl From<KSTestError> for KsError {
    fn from(e: KSTestError) -> Self {
        KsError::Statrs(e.to_string())
    }
}

/// An arbitrary CDF as a statrs `ContinuousCDF` on `[min, max]` (may be infinite).
pub(crate) struct FnCdf<F: Fn(f64) -> f64> {
    cdf: F,
    min: f64,
    max: f64,
}

impl<F: Fn(f64) -> f64> FnCdf<F> {
    /// Wrap `cdf` with support `[min, max]`.
    pub(crate) fn new(cdf: F, min: f64, max: f64) -> Self {
        FnCdf { cdf, min, max }
    }
}

impl<F: Fn(f64) -> f64> Min<f64> for FnCdf<F> {
    fn min(&self) -> f64 {
        self.min
    }
}

impl<F: Fn(f64) -> f64> Max<f64> for FnCdf<F> {
    fn max(&self) -> f64 {
        self.max
    }
}

impl<F: Fn(f64) -> f64> ContinuousCDF<f64, f64> for FnCdf<F> {
    fn cdf(&self, x: f64) -> f64 {
        (self.cdf)(x)
    }
}

fn check_alpha(alpha: f64) -> Result<f64, KsError> {
    if alpha > 0.0 && alpha < 1.0 {
        Ok(alpha)
    } else {
        Err(KsError::BadAlpha(alpha))
    }
}

/// One-sample two-sided KS test of `samples` against `dist` at level `alpha`.
/// Non-finite samples are an error (a sampler that returns NaN fails loudly, not silently).
pub(crate) fn ks_test<D: ContinuousCDF<f64, f64>>(
    samples: &[f64],
    dist: &D,
    alpha: f64,
) -> Result<KsOutcome, KsError> {
    let alpha = check_alpha(alpha)?;
    if samples.len() < 2 {
        return Err(KsError::TooFewSamples(samples.len()));
    }
    if let Some((index, &value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(KsError::NonFiniteSample { index, value });
    }
    let (statistic, p_value) = ks_onesample(
        samples.to_vec(),
        dist,
        KSOneSampleAlternativeMethod::TwoSidedAsymptotic,
        NaNPolicy::Error,
    )?;
    Ok(KsOutcome {
        statistic,
        p_value,
        alpha,
        passed: p_value >= alpha,
        n: samples.len(),
    })
}

/// KS test against an arbitrary CDF closure with support `[min, max]`.
pub fn ks_test_cdf<F: Fn(f64) -> f64>(
    samples: &[f64],
    cdf: F,
    min: f64,
    max: f64,
    alpha: f64,
) -> Result<KsOutcome, KsError> {
    ks_test(samples, &FnCdf::new(cdf, min, max), alpha)
}

/// Two-level test: for each of `seeds`, `run(seed)` returns a first-level p-value; the
/// p-values are KS-tested against U(0, 1) at level `alpha`. Use ≥ 50 seeds.
pub fn two_level<F>(seeds: &[u64], mut run: F, alpha: f64) -> Result<KsOutcome, KsError>
where
    F: FnMut(u64) -> Result<f64, KsError>,
{
    let p_values = seeds
        .iter()
        .map(|&s| run(s))
        .collect::<Result<Vec<_>, _>>()?;
    ks_test_cdf(&p_values, |p| p.clamp(0.0, 1.0), 0.0, 1.0, alpha)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::rng::{keyed_rng, u64_to_unit_f64};
    use crate::stats::sidak::sidak;
    use rand::Rng;
    use statrs::distribution::Uniform;

    fn uniforms(seed: u64, n: usize, warp: impl Fn(f64) -> f64) -> Vec<f64> {
        let mut rng = keyed_rng(seed, &[0x5157]);
        (0..n)
            .map(|_| warp(u64_to_unit_f64(rng.next_u64())))
            .collect()
    }

    #[test]
    fn accepts_uniform_and_rejects_squared_uniform() {
        let u = Uniform::new(0.0, 1.0).unwrap();
        let ok = ks_test(&uniforms(1, 20_000, |x| x), &u, 1e-4).unwrap();
        assert!(ok.passed, "{ok:?}");
        let bad = ks_test(&uniforms(1, 20_000, |x| x * x), &u, 1e-4).unwrap();
        assert!(!bad.passed && bad.p_value < 1e-12, "{bad:?}");
    }

    #[test]
    fn two_level_accepts_uniform_and_rejects_slight_bias() {
        let seeds: Vec<u64> = (0..64).collect();
        let cdf = |x: f64| x.clamp(0.0, 1.0);
        let fair = two_level(
            &seeds,
            |s| Ok(ks_test_cdf(&uniforms(s, 2000, |x| x), cdf, 0.0, 1.0, 1e-4)?.p_value),
            1e-4,
        )
        .unwrap();
        assert!(fair.passed, "{fair:?}");
        // x^1.08: every single run usually passes at 1e-4, the p-value distribution does not.
        let biased = two_level(
            &seeds,
            |s| Ok(ks_test_cdf(&uniforms(s, 2000, |x| x.powf(1.08)), cdf, 0.0, 1.0, 1e-4)?.p_value),
            1e-4,
        )
        .unwrap();
        assert!(!biased.passed, "{biased:?}");
    }

    #[test]
    fn rejects_bad_input() {
        let u = Uniform::new(0.0, 1.0).unwrap();
        assert_eq!(ks_test(&[0.5], &u, 0.01), Err(KsError::TooFewSamples(1)));
        assert!(matches!(
            ks_test(&[0.5, f64::NAN], &u, 0.01),
            Err(KsError::NonFiniteSample { index: 1, .. })
        ));
        assert_eq!(ks_test(&[0.1, 0.5], &u, 0.0), Err(KsError::BadAlpha(0.0)));
        assert!((sidak(0.01, 1) - 0.01).abs() < 1e-15);
    }
}
