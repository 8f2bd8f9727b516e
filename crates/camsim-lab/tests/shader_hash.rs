//! GPU hashes: value pins (checked against an independent Python transcription of the published
//! definitions), the quality battery on the winner, the sine hash's documented failures, and the
//! battery's power twins (one near threshold).

use camsim::stats::sidak::sidak;
use camsim_lab::shader::hash::quality::{
    BATTERY_TESTS, BatterySize, KeyGrid, TestOutcome, UnitField, battery, correlation, uniformity,
};
use camsim_lab::shader::hash::twins::{Leaky, LinearSeed, Quantized};
use camsim_lab::shader::hash::{HashKind, WINNER};

/// Rows run in this file: winner, sine, three twins (for the Šidák split).
const ROWS: usize = 5;

fn alpha1() -> f64 {
    sidak(1e-4, ROWS * BATTERY_TESTS)
}

fn rejected(tests: &[TestOutcome]) -> Vec<&str> {
    tests
        .iter()
        .filter(|t| t.p_value.is_nan() || t.p_value < alpha1())
        .map(|t| t.test.as_str())
        .collect()
}

#[test]
fn integer_hashes_match_an_independent_transcription() {
    // Keys (0,0,0), (1,2,3), (1919,1079,59999); values from a Python transcription (masking
    // every product to 32 bits) of Jarzynski & Olano 2020's listings and iq's Shadertoy hashes.
    let keys = [[0, 0, 0], [1, 2, 3], [1919, 1079, 59999]];
    let pins: [(HashKind, [u32; 3]); 7] = [
        (HashKind::Pcg, [2145236065, 3847790828, 4177807102]),
        (HashKind::Pcg3d, [2611992518, 4204755366, 2000193996]),
        (HashKind::Pcg4d, [251852841, 2485213663, 2240290015]),
        (HashKind::Xxhash32, [2783098233, 243197822, 2516705657]),
        (HashKind::Wang, [755367838, 2402413924, 1899777411]),
        (HashKind::Iqint3, [0, 383640312, 130316477]),
        (HashKind::HugoElias, [1990783229, 3950138851, 2942405845]),
    ];
    for (h, values) in pins {
        for (k, v) in keys.iter().zip(values) {
            assert_eq!(h.u32_of(*k), Some(v), "{} at {k:?}", h.name());
        }
    }
}

#[test]
fn sine_hash_has_only_eight_or_nine_bits() {
    // 43758.5453·|sin| ∈ [2^14, 2^15.4) for |sin| > 0.374: its f32 ulp is 2^-9 or 2^-8, so the
    // fraction has 8–9 bits. Every output is a multiple of 2^-9 whenever |sin| > 0.374.
    let mut coarse = 0;
    let n = 10_000;
    for i in 0..n {
        let u = HashKind::Sin.unit([i, 7 * i + 3, 0]);
        if (u * 512.0).fract() == 0.0 {
            coarse += 1;
        }
    }
    // P(|sin| > 0.374) = 1 − (2/π)·asin(0.374) ≈ 0.756 for a uniform phase.
    assert!(coarse as f64 > 0.70 * f64::from(n), "{coarse} of {n}");
}

#[test]
fn the_winner_passes_the_whole_battery() {
    let out = battery(&WINNER, BatterySize::REDUCED, 1);
    assert_eq!(out.len(), BATTERY_TESTS);
    assert!(rejected(&out).is_empty(), "{:?}", rejected(&out));
}

#[test]
fn the_sine_hash_fails_uniformity_everywhere_and_correlation_at_large_coordinates() {
    let out = battery(&HashKind::Sin, BatterySize::REDUCED, 1);
    let bad = rejected(&out);
    for expected in [
        "uniformity@0",
        "uniformity@4096",
        "corr(1,0,0)@1048576",
        "avalanche@0",
    ] {
        assert!(bad.contains(&expected), "{expected} not rejected: {bad:?}");
    }
    // At screen coordinates its neighbours are uncorrelated: the failure is resolution, not
    // correlation, until the coordinates grow.
    assert!(!bad.contains(&"corr(1,0,0)@0"), "{bad:?}");
}

#[test]
fn power_twins_are_caught_and_the_leaky_twin_sits_near_threshold() {
    let size = BatterySize::REDUCED;
    let n = f64::from(size.side).powi(2);
    // Lag-1 correlation ε = 7/√N: z ≈ 7 against a threshold of z ≈ 5.5.
    let leaky = Leaky {
        base: WINNER,
        epsilon: 7.0 / n.sqrt(),
    };
    let grid = KeyGrid::square(size.side, 0);
    let c = correlation(&leaky, grid, [1, 0, 0]);
    let z_threshold = 5.0;
    assert!(
        c.p_value < alpha1(),
        "leaky twin missed: z = {}",
        c.statistic
    );
    assert!(
        c.statistic < z_threshold + 4.0,
        "not near threshold: z = {}",
        c.statistic
    );
    // Its other neighbours stay clean: the test measures what it claims.
    assert!(correlation(&leaky, grid, [0, 1, 0]).p_value > alpha1());

    let quantized = Quantized {
        base: WINNER,
        bits: 12,
    };
    assert!(uniformity(&quantized, grid, 255).p_value < alpha1());
    assert!(correlation(&quantized, grid, [1, 0, 0]).p_value > alpha1());

    let lcg = LinearSeed;
    assert!(correlation(&lcg, grid, [1, 0, 0]).p_value < alpha1());
    assert!(correlation(&lcg, grid, [0, 0, 1]).p_value < alpha1());
    assert_eq!(lcg.label(), "twin:lcg(seed)");
}
