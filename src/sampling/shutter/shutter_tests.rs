//! Shutter curves: analytic consistency (generic checker), proptest over parameters (fixed
//! RngSeed), KS goodness-of-fit per curve at α = 1e-4, and their power twins.

use crate::sampling::rng::{keyed_rng, u64_to_unit_f64};
use crate::sampling::shutter::{
    MotionBlurKernel, Shutter, ShutterCurve, Tabulated, Trapezoid, Triangle,
};
use crate::stats::consistency::{Tolerances, check_continuous};
use crate::stats::ks::{KsOutcome, ks_test, ks_test_cdf, two_level};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rand::Rng;
use rand::distr::Distribution;

/// Per-test level: family-wise 1e-4, Šidák over (an upper bound on) the tests of this file.
const ALPHA: f64 = 1e-4 / FAMILY as f64;
/// Upper bound on the statistical tests in this file (28 today); Bonferroni ≤ Šidák's level, so
/// each test is at least as strict as the Šidák share.
const FAMILY: usize = 32;
const N: usize = 100_000;

fn trapezoid(rise: f64, fall: f64) -> ShutterCurve {
    ShutterCurve::Trapezoid(Trapezoid::new(rise, fall).unwrap())
}

fn triangle(peak: f64) -> ShutterCurve {
    ShutterCurve::Triangle(Triangle::new(peak).unwrap())
}

fn tabulated(values: &[f64]) -> ShutterCurve {
    ShutterCurve::Tabulated(Tabulated::new(values.to_vec()).unwrap())
}

/// One curve of each kind, with asymmetric parameters so that mirror errors show.
fn curves() -> Vec<ShutterCurve> {
    vec![
        ShutterCurve::Box,
        triangle(0.5),
        triangle(0.2),
        trapezoid(0.1, 0.5),
        trapezoid(0.25, 0.25),
        trapezoid(0.0, 0.3),
        tabulated(&[0.0, 0.3, 1.0, 1.0, 0.8, 0.2, 0.0]),
        tabulated(&[0.0, 0.0, 2.0, 0.0, 5.0]),
    ]
}

fn samples<D: Distribution<f64>>(d: &D, seed: u64, n: usize) -> Vec<f64> {
    let mut rng = keyed_rng(seed, &[0x7133]);
    (0..n).map(|_| d.sample(&mut rng)).collect()
}

fn check_shutter(s: &Shutter) {
    let report = check_continuous(s, &s.breakpoints_s(), &Tolerances::default())
        .unwrap_or_else(|e| panic!("{s:?}: {e}"));
    assert!((report.total_mass - 1.0).abs() < 1e-9);
}

#[test]
fn every_curve_is_analytically_consistent() {
    for curve in curves() {
        check_shutter(&Shutter::new(-0.01, 0.03, curve).unwrap());
    }
}

#[test]
fn motion_blur_kernels_are_consistent_for_both_signs() {
    for curve in curves() {
        let s = Shutter::new(0.0, 0.02, curve).unwrap();
        for v in [750.0, -320.0] {
            let k = MotionBlurKernel::new(s.clone(), v, s.center_s()).unwrap();
            let m = k.as_moving().unwrap();
            let breaks: Vec<f64> = s
                .breakpoints_s()
                .iter()
                .map(|t| v * (t - s.center_s()))
                .collect();
            check_continuous(m, &breaks, &Tolerances::default())
                .unwrap_or_else(|e| panic!("{s:?} v={v}: {e}"));
        }
    }
}

#[test]
fn ks_accepts_every_curve() {
    for (i, curve) in curves().into_iter().enumerate() {
        let s = Shutter::new(0.5, 0.52, curve).unwrap();
        let out = ks_test(&samples(&s, 11 + i as u64, N), &s, ALPHA).unwrap();
        assert!(out.passed, "{:?}: {out:?}", s.curve());
    }
}

fn assert_rejects(out: KsOutcome, what: &str) {
    assert!(!out.passed, "power twin not rejected: {what}: {out:?}");
}

#[test]
fn power_twin_box_centred_on_close_is_rejected() {
    // The seed's formula with t_c = close_s instead of mid-shutter.
    let s = Shutter::new(0.0, 1.0 / 48.0, ShutterCurve::Box).unwrap();
    let mut rng = keyed_rng(3, &[0x7133]);
    let wrong: Vec<f64> = (0..N)
        .map(|_| s.close_s() + (u64_to_unit_f64(rng.next_u64()) - 0.5) * s.duration_s())
        .collect();
    assert_rejects(ks_test(&wrong, &s, ALPHA).unwrap(), "box centred on close");
    // A subtler one: centred a 1/20 of the duration late.
    let mut rng = keyed_rng(4, &[0x7133]);
    let late: Vec<f64> = (0..N)
        .map(|_| {
            s.center_s()
                + 0.05 * s.duration_s()
                + (u64_to_unit_f64(rng.next_u64()) - 0.5) * s.duration_s()
        })
        .collect();
    assert_rejects(ks_test(&late, &s, ALPHA).unwrap(), "box centred 5% late");
}

#[test]
fn power_twins_one_wrong_curve_per_kind() {
    let cases = [
        ("triangle sampled as box", ShutterCurve::Box, triangle(0.5)),
        ("triangle peak mirrored", triangle(0.8), triangle(0.2)),
        (
            "trapezoid rise/fall swapped",
            trapezoid(0.5, 0.1),
            trapezoid(0.1, 0.5),
        ),
        (
            "trapezoid sampled as box",
            ShutterCurve::Box,
            trapezoid(0.2, 0.2),
        ),
        (
            "tabulated reversed",
            tabulated(&[0.0, 0.2, 0.8, 1.0, 1.0, 0.3, 0.0]),
            tabulated(&[0.0, 0.3, 1.0, 1.0, 0.8, 0.2, 0.0]),
        ),
        ("box sampled as triangle", triangle(0.5), ShutterCurve::Box),
    ];
    for (i, (what, sampled, tested)) in cases.into_iter().enumerate() {
        let sampler = Shutter::new(0.0, 0.02, sampled).unwrap();
        let target = Shutter::new(0.0, 0.02, tested).unwrap();
        let out = ks_test(&samples(&sampler, 100 + i as u64, N), &target, ALPHA).unwrap();
        assert_rejects(out, what);
    }
}

#[test]
fn motion_blur_kernel_fits_displacements_and_rejects_flipped_velocity() {
    let s = Shutter::new(0.0, 0.02, triangle(0.25)).unwrap();
    let kernel = MotionBlurKernel::new(s.clone(), 600.0, s.open_s()).unwrap();
    let k = kernel.as_moving().unwrap();
    // Displacements made the way a renderer would: sample a time, move the point.
    let disp: Vec<f64> = samples(&s, 31, N)
        .iter()
        .map(|t| 600.0 * (t - s.open_s()))
        .collect();
    assert!(ks_test(&disp, k, ALPHA).unwrap().passed);
    let flipped = MotionBlurKernel::new(s.clone(), -600.0, s.close_s()).unwrap();
    assert_rejects(
        ks_test(&disp, flipped.as_moving().unwrap(), ALPHA).unwrap(),
        "velocity sign flipped",
    );
}

#[test]
fn two_level_ks_accepts_the_trapezoid_sampler() {
    let s = Shutter::new(0.0, 1.0, trapezoid(0.3, 0.1)).unwrap();
    let seeds: Vec<u64> = (0..64).collect();
    let out = two_level(
        &seeds,
        |seed| Ok(ks_test(&samples(&s, seed, 2000), &s, ALPHA)?.p_value),
        ALPHA,
    )
    .unwrap();
    assert!(out.passed, "{out:?}");
    // Twin: rise 0.36 instead of 0.3. Single runs of 2000 samples mostly pass at α (max cdf
    // error ≈ 0.03, √n·D ≈ 1.3); the p-values are not uniform, and the second level sees it.
    let wrong = Shutter::new(0.0, 1.0, trapezoid(0.36, 0.1)).unwrap();
    let single_passes = seeds
        .iter()
        .filter(|&&seed| {
            ks_test(&samples(&wrong, seed, 2000), &s, ALPHA)
                .unwrap()
                .passed
        })
        .count();
    assert!(single_passes > 48, "{single_passes} of 64 single runs pass");
    let twin = two_level(
        &seeds,
        |seed| Ok(ks_test(&samples(&wrong, seed, 2000), &s, ALPHA)?.p_value),
        ALPHA,
    )
    .unwrap();
    assert!(!twin.passed, "{twin:?}");
}

#[test]
fn samples_are_value_stable() {
    // Pinned: changing these is a value-breaking change for stored references.
    let s = Shutter::new(0.0, 1.0, trapezoid(0.2, 0.2)).unwrap();
    let mut rng = keyed_rng(42, &[7]);
    let first = s.sample_time_s(&mut rng);
    let mut again = keyed_rng(42, &[7]);
    assert_eq!(first.to_bits(), s.sample_time_s(&mut again).to_bits());
    let u = u64_to_unit_f64(keyed_rng(42, &[7]).next_u64());
    assert_eq!(first.to_bits(), s.inverse_cdf(u).to_bits());
}

fn curve_strategy() -> impl Strategy<Value = Result<ShutterCurve, String>> {
    prop_oneof![
        Just(Ok(ShutterCurve::Box)),
        (-0.2f64..1.2).prop_map(|p| Triangle::new(p)
            .map(ShutterCurve::Triangle)
            .map_err(|e| e.to_string())),
        (-0.1f64..1.1, -0.1f64..1.1).prop_map(|(r, f)| Trapezoid::new(r, f)
            .map(ShutterCurve::Trapezoid)
            .map_err(|e| e.to_string())),
        proptest::collection::vec(-0.2f64..3.0, 0..24).prop_map(|v| Tabulated::new(v)
            .map(ShutterCurve::Tabulated)
            .map_err(|e| e.to_string())),
    ]
}

fn config() -> Config {
    Config {
        cases: 96,
        rng_seed: RngSeed::Fixed(0x5107_7E12),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn constructors_never_panic(a in proptest::num::f64::ANY, b in proptest::num::f64::ANY) {
        let _ = Triangle::new(a);
        let _ = Trapezoid::new(a, b);
        let _ = Tabulated::new(vec![a, b]);
        if let Ok(s) = Shutter::new(a, b, ShutterCurve::Box) {
            prop_assert!(s.duration_s() > 0.0);
        }
        let _ = crate::sampling::shutter::exposure_s_from_shutter_angle(a, b);
    }

    #[test]
    fn every_valid_shutter_is_consistent_and_samples_in_support(
        curve in curve_strategy(),
        open_s in -5.0f64..5.0,
        duration_s in 1e-4f64..2.0,
        seed in any::<u64>(),
    ) {
        let Ok(curve) = curve else { return Ok(()); };
        let s = Shutter::new(open_s, open_s + duration_s, curve).unwrap();
        check_continuous(&s, &s.breakpoints_s(), &Tolerances::default())
            .map_err(|e| TestCaseError::fail(format!("{s:?}: {e}")))?;
        let mut rng = keyed_rng(seed, &[]);
        for _ in 0..256 {
            let t = s.sample_time_s(&mut rng);
            prop_assert!(t >= s.open_s() && t <= s.close_s(), "t = {t} outside {s:?}");
        }
        for k in 0..=32 {
            let u = k as f64 / 32.0;
            prop_assert!((s.cdf(s.inverse_cdf(u)) - u).abs() < 1e-9);
        }
    }
}

#[test]
fn ks_against_a_closure_cdf_matches_the_trait_form() {
    let s = Shutter::new(0.0, 1.0, triangle(0.3)).unwrap();
    let xs = samples(&s, 5, 5000);
    let a = ks_test(&xs, &s, ALPHA).unwrap();
    let b = ks_test_cdf(&xs, |t| s.cdf(t), 0.0, 1.0, ALPHA).unwrap();
    assert_eq!(a, b);
}

#[test]
fn cli_sample_stream_is_pinned() {
    // Value-stability tier: `camsim sample shutter --curve trapezoid --rise 0.2 --fall 0.2
    // --open-s 0 --close-s 1 --seed 42` prints `Shutter::stream_sample_s(42, i)` (checked against the
    // binary in crates/camsim-cli/tests/cli_pins.rs). A change here is a value-breaking change.
    let s = Shutter::new(0.0, 1.0, trapezoid(0.2, 0.2)).unwrap();
    let got: Vec<f64> = (0..3).map(|i| s.stream_sample_s(42, i)).collect();
    assert_eq!(
        got,
        [0.5152637425452133, 0.6992860087367557, 0.12690101737666712]
    );
    // The stream is per-sample seeded: sample 2 alone equals sample 2 of the stream.
    assert_eq!(s.stream_sample_s(42, 2).to_bits(), got[2].to_bits());
}
