//! Shutter group: a KS test per curve (and rolling-shutter row), and each curve's power twin.

use super::{CheckKind, CheckResult, sidak};
use crate::sampling::shutter::validation_cases;
use crate::stats::ks::ks_test;

/// Samples per KS test: large enough that every twin in `validation_cases` is rejected.
const SAMPLES: usize = 100_000;

pub fn shutter(out: &mut Vec<CheckResult>, family_alpha: f64, base_seed: u64, seeds: u32) {
    let cases = validation_cases();
    let alpha = sidak(family_alpha, cases.len() * seeds as usize);
    for (index, case) in cases.iter().enumerate() {
        for s in 0..seeds {
            let seed =
                crate::sampling::rng::hash_keys(base_seed, &[0x5348, index as u64, u64::from(s)]);
            let samples = case.samples(seed, SAMPLES);
            let kind = if case.expect_reject {
                CheckKind::PowerTwin
            } else {
                CheckKind::GoodnessOfFit
            };
            let name = format!("{}/seed={s}", case.name);
            match ks_test(&samples, &case.target, alpha) {
                Ok(o) => out.push(CheckResult::statistical(
                    "shutter",
                    name,
                    kind,
                    o.statistic,
                    o.p_value,
                    alpha,
                    format!(
                        "KS D over {SAMPLES} times against {}",
                        case.target.curve().name()
                    ),
                )),
                Err(e) => out.push(CheckResult::exact(
                    "shutter",
                    name,
                    f64::INFINITY,
                    0.0,
                    format!("KS could not run: {e}"),
                )),
            }
        }
    }
}
