//! Film grain: every property of the seed's grain proved by a statistical test with its power
//! twins (UV-keyed, frame-constant, wrong curve, clamped, 8-bit), and the Boolean model of
//! Newson et al. 2017 against its analytic moments (coverage, covariance, filtered variance)
//! with its twins (linear λ, square grains, σ applied twice). The checks themselves live in
//! `camsim_lab::shader::grain::properties` (the suite runs the same ones).

use camsim_lab::shader::grain::SeedGrain;
use camsim_lab::shader::grain::boolean::{BooleanGrain, RadiusLaw};
use camsim_lab::shader::grain::properties::{
    GrainCheckSize, PropertyCheck, Role, boolean_grain_checks, seed_grain_checks,
};

fn assert_family(checks: &[PropertyCheck]) {
    let failed: Vec<&PropertyCheck> = checks.iter().filter(|c| !c.passed).collect();
    assert!(failed.is_empty(), "{failed:#?}");
    // Every property has a twin, and at least one twin sits near its threshold: rejected, but
    // with |z| within 6 of the critical value.
    let near = checks
        .iter()
        .filter(|c| c.role == Role::NearThresholdTwin)
        .collect::<Vec<_>>();
    assert!(!near.is_empty());
    for c in near {
        let z_crit = statrs_z(c.alpha);
        assert!(c.z.abs() < z_crit + 6.0, "not near threshold: {c:?}");
    }
    for c in checks.iter().filter(|c| c.role == Role::Model) {
        let prop = c.property.split(['[', '(']).next().unwrap().trim();
        assert!(
            checks
                .iter()
                .any(|t| t.role != Role::Model && t.property.starts_with(prop)),
            "no twin for {prop}"
        );
    }
}

/// Two-sided critical |z| at level `alpha`.
fn statrs_z(alpha: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().inverse_cdf(1.0 - alpha / 2.0)
}

#[test]
fn seed_grain_properties_hold_and_every_twin_is_caught() {
    let checks = seed_grain_checks(GrainCheckSize::STANDARD);
    assert_eq!(checks.iter().filter(|c| c.role == Role::Model).count(), 18);
    assert_family(&checks);
}

#[test]
fn boolean_grain_moments_hold_and_every_twin_is_caught() {
    let checks = boolean_grain_checks(GrainCheckSize::STANDARD);
    assert_eq!(checks.iter().filter(|c| c.role == Role::Model).count(), 14);
    assert_family(&checks);
}

#[test]
fn seed_grain_white_gets_none_and_the_clamp_bias_is_the_formula() {
    let g = SeedGrain::new(0.1).unwrap();
    assert_eq!(g.apply([1.0; 3], 5, 6, 64, 64, 9), [1.0; 3]);
    // The clamped variant's mean offset near black matches (a/2 − Y)²/(2a) within 5 SE.
    let clamped = g.with_clamp(true);
    let y = 0.01f32;
    let n = 1024 * 1024;
    let mean = (0..n)
        .map(|i| f64::from(clamped.apply([y; 3], i % 1024, i / 1024, 1024, 1024, 2)[0] - y))
        .sum::<f64>()
        / f64::from(n);
    let predicted = SeedGrain::clamp_bias(0.1, f64::from(y));
    let se = (SeedGrain::model_variance(0.1, f64::from(y)) / f64::from(n)).sqrt();
    assert!((mean - predicted).abs() < 5.0 * se, "{mean} vs {predicted}");
}

#[test]
fn boolean_render_is_reproducible_whatever_the_thread_count() {
    let g = BooleanGrain::new(RadiusLaw::Constant { radius_px: 0.2 }, 0.6, 32, 1.5, 9).unwrap();
    let grey: Vec<f32> = (0..12 * 8).map(|i| (i % 12) as f32 / 12.0).collect();
    let a = g.render_channel(&grey, 12, 8, 1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| g.render_channel(&grey, 12, 8, 1));
    assert_eq!(a, b);
    assert_eq!(a.len(), 18 * 12);
    let black = g.render_channel(&[0.0; 4], 2, 2, 0);
    assert!(black.iter().all(|v| *v == 0.0));
    // The progress hook (the CLI's bar) is told once per output row and changes nothing.
    let rows = std::sync::atomic::AtomicU32::new(0);
    let c = g.render_channel_with(&grey, 12, 8, 1, &|| {
        rows.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    });
    assert_eq!(c, a);
    assert_eq!(rows.into_inner(), 12);
}
