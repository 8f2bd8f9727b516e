//! The shutter cases' own tests (moved with them from the library's
//! `src/sampling/shutter/shutter_tests.rs`, same assertions and levels): the cases behave as
//! declared, the library's rolling-shutter row fits the independent closed form
//! [`RollingRowTrapezoid`], and the near-threshold twins bracket the KS test's detection threshold.

// The cases' curve constructors (they panic on invalid parameters, as these tests' did).
use super::{
    ROLLING, RollingRowTrapezoid, tab as tabulated, trap as trapezoid, tri as triangle,
    validation_cases,
};
use camsim::sampling::rng::keyed_rng;
use camsim::sampling::shutter::{RollingShutter, Shutter, ShutterCurve};
use camsim::stats::ks::{KsOutcome, ks_test_cdf, two_level};
use rand::distr::Distribution;

/// Per-test level: the library's shutter test file's, family-wise 1e-4 Šidák over (an upper bound
/// on) that file's tests as it was when these tests were part of it (32), so that moving them
/// changed no test's level.
const ALPHA: f64 = 1e-4 / FAMILY as f64;
/// Upper bound on the statistical tests of the shutter test files; Bonferroni ≤ Šidák's level, so
/// each test is at least as strict as the Šidák share.
const FAMILY: usize = 32;
const N: usize = 100_000;

fn samples<D: Distribution<f64>>(d: &D, seed: u64, n: usize) -> Vec<f64> {
    let mut rng = keyed_rng(seed, &[0x7133]);
    (0..n).map(|_| d.sample(&mut rng)).collect()
}

fn assert_rejects(out: KsOutcome, what: &str) {
    assert!(!out.passed, "power twin not rejected: {what}: {out:?}");
}

#[test]
fn validation_cases_behave_as_declared() {
    // The cases `camsim validate` runs: fits must pass, twins must be rejected.
    let cases = validation_cases();
    assert!(cases.iter().any(|c| c.expect_reject) && cases.iter().any(|c| !c.expect_reject));
    for (i, case) in cases.iter().enumerate() {
        let out = case.ks(&case.samples(1000 + i as u64, N), ALPHA).unwrap();
        assert_eq!(out.passed, !case.expect_reject, "{}: {out:?}", case.name);
    }
}

#[test]
fn rolling_shutter_rows_fit_an_independent_closed_form_and_reversed_readout_is_rejected() {
    // The sampler is the library's row shutter; the target is written from the conventions
    // (row 0 on top, δ(r) = R·r/(rows − 1)) without RollingShutter.
    let target = RollingRowTrapezoid {
        open_s: 0.0,
        duration_s: 0.01,
        rise: 0.2,
        fall: 0.1,
        readout_s: 0.03,
        rows: 1080,
        row: 200,
    };
    let cdf = |t: f64| target.cdf(t);
    let base = Shutter::new(0.0, 0.01, trapezoid(0.2, 0.1)).unwrap();
    let rs = RollingShutter::new(base, 0.03, 1080).unwrap();
    let times = samples(&rs.row_shutter(200).unwrap(), 21, N);
    let fit = ks_test_cdf(&times, cdf, 0.0, 0.05, ALPHA).unwrap();
    assert!(fit.passed, "{fit:?}");
    // Twin: the readout runs bottom to top (row r gets the offset of row rows−1−r).
    let flipped = samples(&rs.row_shutter(1079 - 200).unwrap(), 22, N);
    assert_rejects(
        ks_test_cdf(&flipped, cdf, 0.0, 0.05, ALPHA).unwrap(),
        "rolling readout reversed",
    );
    // The closed form itself: the row's median sits δ(200) after the base's median.
    let delay = 0.03 * 200.0 / 1079.0;
    let base_median = rs.base().inverse_cdf(0.5);
    assert!((cdf(base_median + delay) - 0.5).abs() < 1e-12);
}

// ---- near-threshold twins -------------------------------------------------------------------
//
// One per curve (box, triangle, trapezoid, tabulated, rolling row). The maximal cdf error of each
// is about 0.009–0.013, against a critical KS D of 0.0082 at N = 100 000 and α₁ = 3.1e-6
// (power ≈ 0.99–1 by the normal approximation of √N·D at its argmax); half of each error
// (D ≈ 0.006–0.007) has power ≤ 0.15. The test asserts both on one seed per curve: the
// threshold lies in (d/2, d].

/// Box: shifted late by this fraction of the exposure. The cdf error is this constant over the
/// whole plateau, so the empirical process's one-sided supremum W (`P(W > w) = e^(−2w²)`) adds
/// to it: √N·D ≈ 2.85 + W against 2.59 (power ≈ 1); at d/2, 1.42 + W (power ≈ 0.07).
const NEAR_BOX_SHIFT: f64 = 0.009;
/// Triangle: the peak 0.5 moved later by this fraction of the exposure (D ≈ 0.0128).
const NEAR_TRIANGLE_PEAK_SHIFT: f64 = 0.013;
/// Trapezoid: the rise 0.1 made longer by this fraction of the exposure (D ≈ 0.0098). Like the
/// box and rolling twins, its cdf error is spread over the plateau, so W adds to it (at 0.02 the
/// half-strength copy was rejected on this seed, p = 2.5e-6).
const NEAR_TRAPEZOID_RISE_ERROR: f64 = 0.015;
/// Tabulated: the fifth table value too large by this relative error (D ≈ 0.0125).
const NEAR_TABULATED_VALUE_ERROR: f64 = 0.09;
/// Rolling: the readout too long by this relative error, row 200 of 1080 (D ≈ 0.0094, a shift of
/// the row's exposure; at 0.04 the half-strength copy was rejected on this seed, p = 2.8e-6).
const NEAR_ROLLING_READOUT_ERROR: f64 = 0.03;

/// A twin: its name, the shutter it samples and the cdf it is tested against.
type Twin = (String, Shutter, Box<dyn Fn(f64) -> f64>);

/// Every near-threshold twin with its errors × `scale`.
fn near_threshold_twins(scale: f64) -> Vec<Twin> {
    let exposure = |curve| Shutter::new(0.0, 1.0 / 48.0, curve).unwrap();
    let table = [0.0, 0.3, 1.0, 1.0, 0.8, 0.2, 0.0];
    let mut heavier = table;
    heavier[4] *= 1.0 + scale * NEAR_TABULATED_VALUE_ERROR;
    let boxed = exposure(ShutterCurve::Box);
    let target = |s: Shutter| -> Box<dyn Fn(f64) -> f64> { Box::new(move |t| s.cdf(t)) };
    let base = exposure(trapezoid(0.2, 0.1));
    let readout = 0.03 * (1.0 + scale * NEAR_ROLLING_READOUT_ERROR);
    let row = RollingShutter::new(base, readout, 1080)
        .unwrap()
        .row_shutter(200)
        .unwrap();
    // The suite's rolling row: 1080 rows, 30 ms readout, row 200, trapezoid(0.2, 0.1) over 1/48 s.
    let rolling = ROLLING;
    vec![
        (
            format!("box {:.2}% late", 100.0 * scale * NEAR_BOX_SHIFT),
            boxed
                .shifted(scale * NEAR_BOX_SHIFT * boxed.duration_s())
                .unwrap(),
            target(boxed.clone()),
        ),
        (
            format!(
                "triangle peak 0.5 as {}",
                0.5 + scale * NEAR_TRIANGLE_PEAK_SHIFT
            ),
            exposure(triangle(0.5 + scale * NEAR_TRIANGLE_PEAK_SHIFT)),
            target(exposure(triangle(0.5))),
        ),
        (
            format!(
                "trapezoid rise 0.1 as {}",
                0.1 + scale * NEAR_TRAPEZOID_RISE_ERROR
            ),
            exposure(trapezoid(0.1 + scale * NEAR_TRAPEZOID_RISE_ERROR, 0.5)),
            target(exposure(trapezoid(0.1, 0.5))),
        ),
        (
            format!(
                "tabulated value 4 {:.2}% heavy",
                100.0 * scale * NEAR_TABULATED_VALUE_ERROR
            ),
            exposure(tabulated(&heavier)),
            target(exposure(tabulated(&table))),
        ),
        (
            format!(
                "rolling readout {}% long",
                100.0 * scale * NEAR_ROLLING_READOUT_ERROR
            ),
            row,
            Box::new(move |t| rolling.cdf(t)),
        ),
    ]
}

#[test]
fn near_threshold_twins_are_rejected_and_half_of_each_error_passes() {
    let full = near_threshold_twins(1.0);
    let half = near_threshold_twins(0.5);
    let mut wrong = Vec::new();
    for (i, ((name, sampled, cdf), (half_name, half_sampled, half_cdf))) in
        full.iter().zip(&half).enumerate()
    {
        let seed = 5000 + i as u64;
        let ks = |s: &Shutter, cdf: &dyn Fn(f64) -> f64| {
            let times = samples(s, seed, N);
            ks_test_cdf(&times, cdf, f64::NEG_INFINITY, f64::INFINITY, ALPHA).unwrap()
        };
        let (of, oh) = (
            ks(sampled, cdf.as_ref()),
            ks(half_sampled, half_cdf.as_ref()),
        );
        println!(
            "near-threshold {name}: D = {:.5}, p = {:.3e} | {half_name}: D = {:.5}, p = {:.3e}              (N = {N}, α₁ = {ALPHA:.2e})",
            of.statistic, of.p_value, oh.statistic, oh.p_value
        );
        if of.passed {
            wrong.push(format!("{name}: not rejected: {of:?}"));
        }
        if !oh.passed {
            wrong.push(format!(
                "{half_name}: the half-strength twin is rejected too: {oh:?}"
            ));
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

#[test]
fn two_level_every_curve_and_the_rolling_row() {
    // The KS p-values of 64 seeds × 2000 times of each correct case are U(0, 1). Every case
    // samples by inversion and KS is invariant under the monotone map, so with shared seeds all
    // cases would give the same p-values: each case gets its own seeds.
    let cases = validation_cases();
    let fits: Vec<_> = cases.iter().filter(|c| !c.expect_reject).collect();
    assert!(fits.len() >= 6);
    for (i, case) in fits.into_iter().enumerate() {
        let seeds: Vec<u64> = (0..64).map(|k| 7000 + 100 * i as u64 + k).collect();
        let out = two_level(
            &seeds,
            |seed| Ok(case.ks(&case.samples(seed, 2000), ALPHA)?.p_value),
            ALPHA,
        )
        .unwrap();
        println!(
            "two-level {}: KS D = {:.4} over {} p-values, p = {:.3e}",
            case.name, out.statistic, out.n, out.p_value
        );
        assert!(out.passed, "{}: {out:?}", case.name);
    }
}
