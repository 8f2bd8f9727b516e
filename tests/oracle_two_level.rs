//! Two-level test of check-image's global χ² (issue 8 §4: over 20 validate seeds the old
//! Satterthwaite χ² never gave `oracle_polygon_near` a p below 0.10; KS against U(0, 1):
//! p = 1.6e-6). With the randomised PIT each channel's `Σ z²` is exactly χ²(entries) under the
//! oracle's law and independent PIT uniforms, so over K seeds of correct renders (each judged with
//! the default PIT seed, a hash of the image) its p-values are U(0, 1) at any spp: KS must accept them at 16 spp, where a
//! normal approximation is worst. The twin, a render whose aperture is 5 % too large, passes the
//! single verdicts at α = 1e-4 but piles its p-values near 0: the same KS must reject it.

use camsim::io::SampleType;
use camsim::optics::ThinLens;
use camsim::oracle::judge::{JudgeOptions, check_image_with};
use camsim::oracle::{
    convert::layered_from_scene,
    image::{ExpectedImage, integrate_image},
};
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use camsim::stats::ks::ks_test_cdf;
use camsim::stats::sidak::sidak;

const SEEDS: u64 = 64;
const SPP: u32 = 16;
/// Family level of the three per-channel KS tests (Šidák-split).
const ALPHA: f64 = 1e-4;
/// Relative aperture error of the twin.
/// Relative aperture error of the twin: near the two-level threshold (measured: 64/64 single
/// verdicts pass, KS p = 8.6e-6 against the per-channel level 3.3e-5; at 3 %, KS p = 0.03).
const TWIN_APERTURE_ERROR: f64 = 0.05;

fn scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/oracle_polygon_near.json"
    );
    Scene::load(std::path::Path::new(path)).expect("test scene loads")
}

/// Per channel, the global χ² p-values of `SEEDS` renders of `rendered` judged against
/// `expected`; and how many of the single verdicts (at α = 1e-4) passed. With `fixed_pit` every
/// verdict uses PIT seed 0 (`--pit-seed 0`), else the default seed hashed from the image.
fn global_p_values(
    expected: &ExpectedImage,
    rendered: &Scene,
    base: u64,
    fixed_pit: bool,
) -> ([Vec<f64>; 3], u64) {
    let mut p: [Vec<f64>; 3] = Default::default();
    let mut passed = 0;
    for k in 0..SEEDS {
        let img = render(
            rendered,
            &RenderOptions {
                spp: Some(SPP),
                seed: Some(base + k),
                ..RenderOptions::default()
            },
        );
        let rgb: Vec<[f64; 3]> = img.rgb.iter().map(|x| x.map(f64::from)).collect();
        let mut o = JudgeOptions::new(SPP, 1e-4);
        o.sample_types = [SampleType::F32; 3];
        if fixed_pit {
            o.pit_seed = Some(0);
        }
        let v = check_image_with(expected, &rgb, &o);
        passed += u64::from(v.passed);
        for (c, t) in v.channels.iter().enumerate() {
            assert!(t.dof > 100, "channel {c}: only {} entries", t.dof);
            p[c].push(t.p_value);
        }
    }
    (p, passed)
}

/// Smallest KS p-value (against U(0, 1)) over the channels, and whether all three pass at the
/// Šidák share of [`ALPHA`].
fn uniformity(p: &[Vec<f64>; 3]) -> (f64, bool) {
    let alpha1 = sidak(ALPHA, 3);
    p.iter().fold((1.0, true), |(min, ok), v| {
        let o = ks_test_cdf(v, |x| x.clamp(0.0, 1.0), 0.0, 1.0, alpha1).expect("KS runs");
        (min.min(o.p_value), ok && o.passed)
    })
}

#[test]
fn global_chi2_p_values_are_uniform_over_seeds_and_a_5_percent_aperture_error_is_not() {
    let s = scene();
    let expected = integrate_image(&layered_from_scene(&s).unwrap(), 1e-5);
    let (p, passed) = global_p_values(&expected, &s, 8100, false);
    let (ks_p, ok) = uniformity(&p);
    println!("correct, {SPP} spp: {passed}/{SEEDS} verdicts pass; KS p (worst channel) {ks_p:.3e}");
    assert!(
        ok,
        "correct renders: global p-values not uniform, KS p = {ks_p:e}"
    );
    // Measured, not asserted: with one PIT seed for every render (`--pit-seed 0`, the default
    // before the seed was hashed from the image) the uniforms are fixed per entry and the p-values are uniform only on average over PIT seeds
    // (KS p = 2.5e-8 here, mean p 0.47–0.71 by channel): see docs/oracle.md.
    let (p, _) = global_p_values(&expected, &s, 8100, true);
    println!(
        "same renders, PIT seed 0 for all: KS p {:.3e}",
        uniformity(&p).0
    );

    let lens = s.camera.lens;
    let mut wide = s.clone();
    wide.camera.lens = ThinLens::new(
        lens.focal_length_m(),
        (1.0 + TWIN_APERTURE_ERROR) * lens.aperture_diameter_m(),
        lens.focus_distance_m(),
    )
    .unwrap();
    let (p, passed) = global_p_values(&expected, &wide, 8200, false);
    let (ks_p, ok) = uniformity(&p);
    println!(
        "aperture +{}%, {SPP} spp: {passed}/{SEEDS} verdicts pass; KS p (worst channel) {ks_p:.3e}",
        100.0 * TWIN_APERTURE_ERROR
    );
    assert!(!ok, "the two-level test misses the twin: KS p = {ks_p:e}");
    assert!(
        passed >= SEEDS / 2,
        "the twin is caught by single verdicts ({passed}/{SEEDS} pass): too gross for a two-level twin"
    );
}
