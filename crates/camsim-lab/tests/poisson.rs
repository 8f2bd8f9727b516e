//! Poisson-disk sets: what the seed's constant really is, the Bridson generator's guarantees
//! (proptest, fixed RngSeed), the optimised disk kernel, and the power spectrum.

use camsim::sampling::rng::{keyed_rng, u64_to_unit_f64};
use camsim_lab::poisson::{
    CoverageDecision, DISK_KERNEL_16, DISK_KERNEL_16_RHO, Domain, PoissonError, SEED_POISSON_16,
    annulus_offset, bridson, bridson_with_count, decide_coverage, hexagonal_spacing, min_distance,
    radial_power_spectrum, relative_radius,
};
use glam::DVec2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rand::Rng;

fn seed_points() -> Vec<DVec2> {
    SEED_POISSON_16
        .iter()
        .map(|&[x, y]| DVec2::new(x, y))
        .collect()
}

#[test]
fn seed_set_spacing_and_relative_radius() {
    let pts = seed_points();
    let d = min_distance(&pts);
    // Closest pair: points 3 and 11.
    assert!((d - pts[3].distance(pts[11])).abs() < 1e-15);
    assert!((d - 0.458_723_324_671_741_6).abs() < 1e-12, "d_min = {d}");
    // In its domain [−1, 1]² (A = 4): d_max = √(8/(16√3)) = 0.537285, ρ = 0.8538.
    assert!((hexagonal_spacing(4.0, 16) - 0.537_284_965_911_771).abs() < 1e-12);
    let rho = relative_radius(&pts, Domain::Square);
    assert!((rho - 0.853_780_309_845_985_5).abs() < 1e-9, "rho = {rho}");
}

#[test]
fn seed_set_lives_in_the_square_not_the_disk() {
    let pts = seed_points();
    assert!(pts.iter().all(|p| Domain::Square.contains(*p)));
    let outside: Vec<usize> = (0..16)
        .filter(|&i| !Domain::Disk.contains(pts[i]))
        .collect();
    assert_eq!(outside.len(), 8, "outside the unit circle: {outside:?}");
    let r_max = pts.iter().map(|p| p.length()).fold(0.0, f64::max);
    assert!(
        (r_max - 1.233_932_133_415_369).abs() < 1e-12,
        "max radius {r_max}"
    );
    let c_max = pts
        .iter()
        .map(|p| p.x.abs().max(p.y.abs()))
        .fold(0.0, f64::max);
    assert_eq!(c_max, 0.997_065_07);
}

#[test]
fn disk_kernel_beats_the_seed_and_stays_in_the_disk() {
    let pts: Vec<DVec2> = DISK_KERNEL_16
        .iter()
        .map(|&[x, y]| DVec2::new(x, y))
        .collect();
    assert_eq!(pts.len(), 16);
    assert!(pts.iter().all(|p| p.length_squared() <= 1.0));
    let rho = relative_radius(&pts, Domain::Disk);
    assert!((rho - DISK_KERNEL_16_RHO).abs() < 1e-12);
    let seed_rho = relative_radius(&seed_points(), Domain::Square);
    assert!(rho > seed_rho + 0.2, "kernel ρ {rho} vs seed ρ {seed_rho}");
}

fn check_guarantees(domain: Domain, radius: f64, seed: u64) -> Result<(), TestCaseError> {
    let set = bridson(domain, radius, seed).unwrap();
    prop_assert!(
        set.points.iter().all(|p| domain.contains(*p)),
        "point outside {domain:?}"
    );
    let d = min_distance(&set.points);
    prop_assert!(d >= radius, "spacing {d} < r = {radius}");
    // The probe lattice gives a lower bound (`measured_radius`) and an upper bound on the largest
    // empty circle; only the upper bound can prove the guarantee.
    let decision = decide_coverage(
        &set.points,
        domain,
        1.5 * radius,
        radius / 8.0,
        radius / 64.0,
    );
    prop_assert!(
        matches!(decision, CoverageDecision::Within { .. }),
        "coverage not proven ≤ 1.5 r: {decision:?}"
    );
    Ok(())
}

fn config() -> Config {
    Config {
        cases: 24,
        rng_seed: RngSeed::Fixed(0xB21D_5011),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn bridson_sets_are_spaced_contained_and_covering(
        disk in any::<bool>(),
        radius in 0.04f64..0.5,
        seed in any::<u64>(),
    ) {
        let domain = if disk { Domain::Disk } else { Domain::Square };
        check_guarantees(domain, radius, seed)?;
    }

    #[test]
    fn generator_inputs_never_panic(radius in proptest::num::f64::ANY, n in 0usize..4, seed in any::<u64>()) {
        match bridson(Domain::Disk, radius, seed) {
            Ok(set) => prop_assert!(!set.points.is_empty()),
            Err(e) => prop_assert!(matches!(e, PoissonError::BadRadius { .. }), "{e}"),
        }
        if n == 0 {
            prop_assert!(bridson_with_count(Domain::Square, n, seed).is_err());
        }
    }
}

#[test]
fn coverage_check_catches_a_hole() {
    // Power twin of the coverage property: carve a hole of radius 1.6 r around the sample nearest
    // the origin; the coverage check must now exceed 1.5 r.
    let r = 0.1;
    let set = bridson(Domain::Square, r, 9).unwrap();
    let centre = *set
        .points
        .iter()
        .min_by(|a, b| a.length().total_cmp(&b.length()))
        .unwrap();
    let holed: Vec<DVec2> = set
        .points
        .iter()
        .copied()
        .filter(|p| p.distance(centre) >= 1.6 * r)
        .collect();
    let decide =
        |points: &[DVec2]| decide_coverage(points, Domain::Square, 1.5 * r, r / 8.0, r / 64.0);
    assert!(matches!(
        decide(&set.points),
        CoverageDecision::Within { .. }
    ));
    assert!(matches!(decide(&holed), CoverageDecision::Exceeds { .. }));
}

#[test]
fn exact_counts_and_reproducibility() {
    for (domain, n) in [(Domain::Disk, 16), (Domain::Square, 100), (Domain::Disk, 1)] {
        let a = bridson_with_count(domain, n, 5).unwrap();
        assert_eq!(a.points.len(), n);
        let b = bridson_with_count(domain, n, 5).unwrap();
        assert_eq!(a, b, "same seed must give the same set");
    }
    let a = bridson(Domain::Square, 0.1, 1).unwrap();
    let b = bridson(Domain::Square, 0.1, 2).unwrap();
    assert_ne!(a.points, b.points);
    assert!(matches!(
        bridson(Domain::Square, 0.0, 1),
        Err(PoissonError::BadRadius { .. })
    ));
    assert!(matches!(
        bridson_with_count(Domain::Square, 0, 1),
        Err(PoissonError::BadCount { .. })
    ));
}

#[test]
fn bridson_relative_radius_is_in_the_published_range() {
    // Bridson sets are "maximal-ish" dart-throwing sets: Lagae & Dutré report ρ ≈ 0.65–0.8 for
    // such methods (hexagonal packing is 1, white noise ≈ 0).
    let rhos: Vec<f64> = (0..8)
        .map(|s| {
            let set = bridson(Domain::Square, 0.05, s).unwrap();
            relative_radius(&set.points, Domain::Square)
        })
        .collect();
    println!("Bridson r = 0.05 square, ρ per seed: {rhos:?}");
    for rho in &rhos {
        assert!((0.6..0.9).contains(rho), "ρ = {rho}");
    }
}

fn white_noise(n: usize, seed: u64) -> Vec<DVec2> {
    let mut rng = keyed_rng(seed, &[0x3417E]);
    (0..n)
        .map(|_| {
            DVec2::new(
                2.0 * u64_to_unit_f64(rng.next_u64()) - 1.0,
                2.0 * u64_to_unit_f64(rng.next_u64()) - 1.0,
            )
        })
        .collect()
}

#[test]
fn power_spectrum_is_blue_and_white_noise_is_flat() {
    let r = 0.08;
    let sets: Vec<Vec<DVec2>> = (0..8)
        .map(|s| bridson(Domain::Square, r, s).unwrap().points)
        .collect();
    let n = sets[0].len();
    let white: Vec<Vec<DVec2>> = (0..8).map(|s| white_noise(n, s)).collect();
    let blue = radial_power_spectrum(&sets, Domain::Square, 40);
    let flat = radial_power_spectrum(&white, Domain::Square, 40);
    let low = |bins: &[camsim_lab::poisson::SpectrumBin]| {
        let sel: Vec<f64> = bins
            .iter()
            .filter(|b| b.frequency <= 0.3 / r)
            .map(|b| b.power)
            .collect();
        sel.iter().sum::<f64>() / sel.len() as f64
    };
    let high = |bins: &[camsim_lab::poisson::SpectrumBin]| {
        let sel: Vec<f64> = bins
            .iter()
            .filter(|b| b.frequency >= 1.4 / r)
            .map(|b| b.power)
            .collect();
        sel.iter().sum::<f64>() / sel.len() as f64
    };
    println!("spectrum (f, P_poisson, P_white):");
    for (b, w) in blue.iter().zip(&flat) {
        println!("{:5.1} {:.3} {:.3}", b.frequency, b.power, w.power);
    }
    assert!(
        low(&blue) < 0.25,
        "Poisson low-frequency power {}",
        low(&blue)
    );
    assert!(
        (0.75..1.25).contains(&low(&flat)),
        "white low-frequency power {}",
        low(&flat)
    );
    assert!(
        high(&blue) > 0.7,
        "Poisson high-frequency power {}",
        high(&blue)
    );
}

#[test]
fn bridson_output_is_pinned() {
    // Value-stability tier: `camsim poisson --radius 0.1 --domain square --seed 1`.
    let set = bridson(Domain::Square, 0.1, 1).unwrap();
    assert_eq!(set.points.len(), 270);
    assert_eq!(set.filled, 2);
    assert_eq!(
        set.points[0],
        DVec2::new(-0.9212556988622758, 0.9086698744123207)
    );
}

// ---- the candidate law: Bridson's annulus sampler ------------------------------------------
//
// The statistical part of the generator: candidates are drawn uniformly by area in the annulus
// r ≤ ρ ≤ 2r around their parent. `v = (ρ²/r² − 1)/3` must be U(0, 1) and so must the angle
// `θ/2π`; both are KS-tested. Family-wise α = 1e-4 over the tests below (Bonferroni).

const ANNULUS_ALPHA: f64 = 1e-4 / 8.0;
const ANNULUS_N: usize = 100_000;

/// (radial uniform, angular uniform) of `n` candidate offsets whose radial input is `u^(1+warp)`.
fn annulus_uniforms(n: usize, seed: u64, warp: f64) -> (Vec<f64>, Vec<f64>) {
    let r = 0.08;
    let mut rng = keyed_rng(seed, &[0xA22]);
    (0..n)
        .map(|_| {
            let (u, w) = (
                u64_to_unit_f64(rng.next_u64()),
                u64_to_unit_f64(rng.next_u64()),
            );
            let p = annulus_offset(r, u.powf(1.0 + warp), w);
            let v = (p.length_squared() / (r * r) - 1.0) / 3.0;
            let theta = p.y.atan2(p.x).rem_euclid(std::f64::consts::TAU);
            (v, theta / std::f64::consts::TAU)
        })
        .unzip()
}

fn uniform_ks(xs: &[f64]) -> camsim::stats::ks::KsOutcome {
    camsim::stats::ks::ks_test_cdf(xs, |x| x.clamp(0.0, 1.0), 0.0, 1.0, ANNULUS_ALPHA).unwrap()
}

/// Warp of the radial uniform in the near-threshold twin: `P(V ≤ v) = v^(1/(1+d))`, a maximal cdf
/// error of about d/e ≈ 0.012 against a critical D of about 0.0075 at N = 100 000.
const NEAR_ANNULUS_WARP: f64 = 0.033;

#[test]
fn annulus_candidates_are_uniform_by_area_and_a_near_threshold_warp_is_caught() {
    let (v, a) = annulus_uniforms(ANNULUS_N, 1, 0.0);
    let (rv, ra) = (uniform_ks(&v), uniform_ks(&a));
    println!(
        "annulus radial D = {:.5} p = {:.3e}; angle D = {:.5} p = {:.3e}",
        rv.statistic, rv.p_value, ra.statistic, ra.p_value
    );
    assert!(rv.passed && ra.passed, "{rv:?} {ra:?}");
    // The classic error, ρ uniform in [r, 2r] instead of ρ² (uniform by area), is caught.
    let mut rng = keyed_rng(2, &[0xA22]);
    let linear: Vec<f64> = (0..ANNULUS_N)
        .map(|_| {
            let rho = 1.0 + u64_to_unit_f64(rng.next_u64());
            (rho * rho - 1.0) / 3.0
        })
        .collect();
    assert!(!uniform_ks(&linear).passed);
    // Near-threshold twin: rejected at d, not at d/2 (same seed).
    let (full, _) = annulus_uniforms(ANNULUS_N, 3, NEAR_ANNULUS_WARP);
    let (half, _) = annulus_uniforms(ANNULUS_N, 3, 0.5 * NEAR_ANNULUS_WARP);
    let (of, oh) = (uniform_ks(&full), uniform_ks(&half));
    println!(
        "near-threshold annulus twin u^{}: D = {:.5}, p = {:.3e}; half: D = {:.5}, p = {:.3e} (N = {ANNULUS_N}, α₁ = {ANNULUS_ALPHA:.2e})",
        1.0 + NEAR_ANNULUS_WARP,
        of.statistic,
        of.p_value,
        oh.statistic,
        oh.p_value
    );
    assert!(!of.passed, "{of:?}");
    assert!(oh.passed, "{oh:?}");
}

#[test]
fn two_level_annulus_candidates() {
    let seeds: Vec<u64> = (0..64).map(|k| 100 + k).collect();
    for (what, pick) in [("radial", 0usize), ("angle", 1)] {
        let out = camsim::stats::ks::two_level(
            &seeds,
            |seed| {
                let (v, a) = annulus_uniforms(2000, seed, 0.0);
                Ok(uniform_ks(if pick == 0 { &v } else { &a }).p_value)
            },
            ANNULUS_ALPHA,
        )
        .unwrap();
        println!(
            "two-level annulus {what}: D = {:.4}, p = {:.3e}",
            out.statistic, out.p_value
        );
        assert!(out.passed, "{what}: {out:?}");
    }
}
