//! Shutter group: a KS test per curve (and rolling-shutter row), and each curve's power twin,
//! each at the suite's per-check level `α₁`.

use super::shutter_cases::{ShutterCase, validation_cases};
use super::{CheckKind, Outcome, Planned, case_seed};

const GROUP: &str = "shutter";

/// Samples per KS test.
pub const SAMPLES: usize = 100_000;

/// The KS test of one case's samples for `seed` at level `alpha1`.
#[must_use]
pub fn outcome(case: &ShutterCase, seed: u64, alpha1: f64) -> Outcome {
    let samples = case.samples(seed, SAMPLES);
    match case.ks(&samples, alpha1) {
        Ok(o) => Outcome::PValue {
            statistic: o.statistic,
            p_value: o.p_value,
            detail: format!("KS D over {SAMPLES} times against {}", case.target.name()),
        },
        Err(e) => Outcome::Error(format!("KS could not run: {e}")),
    }
}

/// Plan the shutter group: every case × `seeds`.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64, seeds: u32) {
    for case in validation_cases() {
        let kind = if case.expect_reject {
            CheckKind::PowerTwin
        } else {
            CheckKind::GoodnessOfFit
        };
        for s in 0..seeds {
            let name = format!("{}/seed={s}", case.name);
            let seed = case_seed(base_seed, GROUP, &name);
            let case = case.clone();
            plans.push(Planned::new(GROUP, name, kind, move |alpha1| {
                outcome(&case, seed, alpha1)
            }));
        }
    }
}
