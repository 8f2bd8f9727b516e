//! validate keeps its word (#8 §E), reduced: the statistical groups of `camsim validate` at
//! α = 0.05 over 8 base seeds raise a false alarm on a number of seeds consistent with a rate
//! ≤ α (binomial tail ≥ 1e-4), with every twin rejected and every exact check passing. The twin:
//! the same p-values under the old bookkeeping (α handed to every check) false-alarm on far more
//! seeds, and the binomial tail says so. The full measurement (every group, ≥ 40 seeds) is
//! `camsim validate --alpha 0.05 --seed 201 --false-alarm-seeds 40`.

use camsim_lab::validate::ValidateOptions;
use camsim_lab::validate::false_alarm::{binomial_upper_tail, measure};

#[test]
fn validate_false_alarm_rate_is_within_alpha_and_the_old_bookkeeping_is_caught() {
    let alpha = 0.05;
    let options = ValidateOptions {
        alpha,
        seeds_per_check: 1,
        groups: vec!["aperture".into(), "shutter".into(), "poisson".into()],
        ..ValidateOptions::default()
    };
    let seeds: Vec<u64> = (201..209).collect();
    let run = measure(&options, &seeds);
    print!("{}", run.table());
    assert!(
        run.fit_checks >= 30,
        "{} goodness-of-fit checks",
        run.fit_checks
    );
    assert!(
        run.binomial_p >= 1e-4,
        "{} of {} seeds false-alarmed at α = {alpha}: p = {:e}",
        run.failing_seeds,
        seeds.len(),
        run.binomial_p
    );
    for r in &run.seeds {
        assert!(
            r.twin_misses.is_empty(),
            "seed {}: {:?}",
            r.seed,
            r.twin_misses
        );
        assert!(
            r.exact_failures.is_empty(),
            "seed {}: {:?}",
            r.seed,
            r.exact_failures
        );
    }
    // Twin: each check at the family level (every group's checks at α, as the oracle group did).
    let old = run
        .seeds
        .iter()
        .filter(|r| r.smallest_fit_p < alpha)
        .count();
    let old_p = binomial_upper_tail(old as u64, seeds.len() as u64, alpha);
    println!(
        "old bookkeeping: {old} of {} seeds false-alarm, binomial p = {old_p:.3e}",
        seeds.len()
    );
    assert!(
        old_p < 1e-4,
        "{old} seeds: the test cannot tell the old bookkeeping apart"
    );
}
