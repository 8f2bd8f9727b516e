//! validate's own false-alarm rate: the whole suite run over many base seeds at one family level.
//!
//! A seed *false-alarms* when any goodness-of-fit check fails on it (they all test true nulls),
//! so with one Šidák split over `m` independent checks the probability of a failing seed is
//! `1 − (1 − α₁)^m = α`. [`measure`] counts failing seeds and gives the binomial tail of that
//! count under rate α; twins that were not rejected (power misses) and exact or uncalibrated
//! checks that failed are counted apart, since neither is a false alarm. `camsim validate --false-alarm-seeds K`
//! runs it; `tests/validate_false_alarm.rs` runs a reduced version.

use super::{CheckKind, Report, ValidateOptions, fit_count, plan, run_plans, sidak};
use serde::Serialize;

/// One base seed's run, reduced to what failed.
#[derive(Debug, Clone, Serialize)]
pub struct SeedRun {
    /// The base seed.
    pub seed: u64,
    /// Goodness-of-fit checks that failed: false alarms.
    pub false_alarms: Vec<String>,
    /// Power twins and domain twins that were not rejected.
    pub twin_misses: Vec<String>,
    /// Exact and uncalibrated checks that failed or could not run (neither is a false alarm of
    /// the α split).
    pub exact_failures: Vec<String>,
    /// The smallest p-value of the goodness-of-fit checks that have one: the seed false-alarms
    /// at any per-check level above it.
    pub smallest_fit_p: f64,
}

/// The suite over many base seeds.
#[derive(Debug, Clone, Serialize)]
pub struct FalseAlarmRun {
    /// Family-wise level of every run.
    pub family_alpha: f64,
    /// The level each goodness-of-fit check ran at.
    pub per_check_alpha: f64,
    /// Goodness-of-fit checks per run.
    pub fit_checks: usize,
    /// One entry per base seed, in order.
    pub seeds: Vec<SeedRun>,
    /// Seeds with at least one false alarm.
    pub failing_seeds: usize,
    /// `P(X ≥ failing_seeds)` for `X ~ Binomial(seeds, family_alpha)`: small when validate raises
    /// more false alarms than its α allows.
    pub binomial_p: f64,
}

fn names(report: &Report, kinds: &[CheckKind]) -> Vec<String> {
    report
        .failures()
        .filter(|c| kinds.contains(&c.kind))
        .map(|c| format!("{}/{}", c.group, c.name))
        .collect()
}

/// Run the suite of `options` once per base seed in `seeds` (the options' own seed is ignored),
/// with the one Šidák split of [`run`](super::run).
#[must_use]
pub fn measure(options: &ValidateOptions, seeds: &[u64]) -> FalseAlarmRun {
    measure_at(options, seeds, None)
}

/// [`measure`] with every goodness-of-fit check at `per_check_alpha` instead of the Šidák share
/// (`None`): with `Some(options.alpha)` it reproduces the old bookkeeping that handed the family
/// level to each check.
#[must_use]
pub fn measure_at(
    options: &ValidateOptions,
    seeds: &[u64],
    per_check_alpha: Option<f64>,
) -> FalseAlarmRun {
    let mut runs = Vec::with_capacity(seeds.len());
    let (mut fits, mut alpha1) = (0, options.alpha);
    for &seed in seeds {
        let opts = ValidateOptions {
            seed,
            ..options.clone()
        };
        let plans = plan(&opts);
        fits = fit_count(&plans);
        alpha1 = per_check_alpha.unwrap_or_else(|| sidak(options.alpha, fits));
        let report = run_plans(plans, options.alpha, alpha1, fits, &super::NoProgress);
        runs.push(SeedRun {
            seed,
            false_alarms: names(&report, &[CheckKind::GoodnessOfFit]),
            twin_misses: names(&report, &[CheckKind::PowerTwin, CheckKind::DomainTwin]),
            exact_failures: names(&report, &[CheckKind::Exact, CheckKind::Uncalibrated]),
            smallest_fit_p: report
                .checks
                .iter()
                .filter(|c| c.kind == CheckKind::GoodnessOfFit)
                .filter_map(|c| c.p_value)
                .fold(1.0, f64::min),
        });
    }
    let failing = runs.iter().filter(|r| !r.false_alarms.is_empty()).count();
    FalseAlarmRun {
        family_alpha: options.alpha,
        per_check_alpha: alpha1,
        fit_checks: fits,
        binomial_p: binomial_upper_tail(failing as u64, runs.len() as u64, options.alpha),
        failing_seeds: failing,
        seeds: runs,
    }
}

/// `P(X ≥ k)` for `X ~ Binomial(n, p)`.
#[must_use]
pub fn binomial_upper_tail(k: u64, n: u64, p: f64) -> f64 {
    use statrs::distribution::{Binomial, DiscreteCDF};
    if k == 0 {
        return 1.0;
    }
    Binomial::new(p, n).map_or(f64::NAN, |b| b.sf(k - 1))
}

impl FalseAlarmRun {
    /// A table for people: one line per seed that failed anything, then the summary.
    #[must_use]
    pub fn table(&self) -> String {
        let mut s = String::new();
        for r in &self.seeds {
            if r.false_alarms.is_empty() && r.twin_misses.is_empty() && r.exact_failures.is_empty()
            {
                continue;
            }
            s += &format!(
                "seed {}: false alarms {:?}; twins not rejected {:?}; exact failures {:?}\n",
                r.seed, r.false_alarms, r.twin_misses, r.exact_failures
            );
        }
        let misses = self
            .seeds
            .iter()
            .filter(|r| !r.twin_misses.is_empty())
            .count();
        s += &format!(
            "{} of {} base seeds raised a false alarm at family α = {} ({} goodness-of-fit checks \
             at α₁ = {:.3e}); P(≥ that many | rate α) = {:.3e}. Seeds with a twin not rejected: \
             {misses}.\n",
            self.failing_seeds,
            self.seeds.len(),
            self.family_alpha,
            self.fit_checks,
            self.per_check_alpha,
            self.binomial_p
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binomial_tail_is_exact() {
        assert_eq!(binomial_upper_tail(0, 10, 0.05), 1.0);
        // P(X ≥ 1) = 1 − 0.95^10.
        assert!((binomial_upper_tail(1, 10, 0.05) - (1.0 - 0.95f64.powi(10))).abs() < 1e-12);
        // P(X ≥ 10) = 0.05^10.
        assert!((binomial_upper_tail(10, 10, 0.05) / 0.05f64.powi(10) - 1.0).abs() < 1e-9);
    }
}
