//! Exit-pupil bounds clip no transmitting ray.
//!
//! Judge (an exact law): draw `N` points uniformly over the square that holds the whole rear
//! element and count those whose ray from the film point passes the lens but lie outside the
//! bounds. Correct bounds give exactly 0 (no false alarm is possible); a count of 0 in `N`
//! bounds the transmitted fraction the bounds could miss below `ln(1/α)/N` at confidence
//! `1 − α` (α = 1e-4: 9.21/N). The power twin, the bounds shrunk by 5 %, must give a count > 0.
//! A second check: the weight's mean at the film centre is 1 (its normalisation).

use camsim::optics::lens_system::illumination::{Curves, PANELS};
use camsim::optics::lens_system::{BoundsResolution, ExitPupilBounds, LensSystem, film_sample};
use camsim::sampling::rng::keyed_rng;
use glam::{DVec2, DVec3};
use rand::RngExt;
use statrs::distribution::{ContinuousCDF, Normal};
use std::path::Path;

const SAMPLES: usize = 30_000;

fn lens(name: &str) -> LensSystem {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/lenses")
        .join(name);
    LensSystem::from_file(&p).unwrap()
}

/// Film points (mm) up to `r_max`, some between the radii the bounds traced and off the +x axis.
fn film_points(r_max: f64) -> Vec<DVec2> {
    [
        (0.0, 0.0),
        (0.13, 0.3),
        (0.31, 1.9),
        (0.52, 2.6),
        (0.74, 4.0),
        (0.9, -1.0),
        (0.99, 2.2),
    ]
    .iter()
    .map(|&(t, phi): &(f64, f64)| t * r_max * DVec2::new(phi.cos(), phi.sin()))
    .collect()
}

/// Per film point: (passing samples, passing samples outside `bounds`, outside `twin`).
fn outside_counts(
    lens: &LensSystem,
    bounds: &ExitPupilBounds,
    twin: &ExitPupilBounds,
    r_max: f64,
) -> Vec<[u32; 3]> {
    let film_z = bounds.film_z_mm();
    let r = lens.rear_search_radius_mm(film_z, r_max);
    film_points(r_max)
        .into_iter()
        .map(|p| {
            let mut rng = keyed_rng(11, &[p.x.to_bits(), p.y.to_bits()]);
            let film = DVec3::new(p.x, p.y, film_z);
            let mut counts = [0u32; 3];
            for _ in 0..SAMPLES {
                let x = DVec2::splat(-r) + 2.0 * r * DVec2::new(rng.random(), rng.random());
                if lens.ray_from_film(film, x).is_some() {
                    counts[0] += 1;
                    counts[1] += u32::from(!bounds.contains(p, x));
                    counts[2] += u32::from(!twin.contains(p, x));
                }
            }
            counts
        })
        .collect()
}

#[test]
fn exit_pupil_bounds_clip_no_transmitting_ray_and_the_shrunk_twin_is_caught() {
    // Film half-diagonals: 36 × 24 mm for the double-Gauss, a 2/3" (8.8 × 6.6 mm) sensor for
    // the fisheye.
    for (name, r_max) in [("dgauss.50mm.dat", 21.7), ("fisheye.10mm.dat", 5.5)] {
        let lens = lens(name);
        let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
        let bounds = ExitPupilBounds::new(&lens, film_z, r_max, BoundsResolution::default());
        let counts = outside_counts(&lens, &bounds, &bounds.scaled(0.95), r_max);
        eprintln!("{name}: [passing, outside bounds, outside bounds x 0.95] = {counts:?}");
        assert!(
            counts.iter().all(|c| c[0] > 0 && c[1] == 0),
            "{name}: {counts:?}"
        );
        assert!(
            counts.iter().any(|c| c[2] > 0),
            "{name}: the shrunk twin passed: {counts:?}"
        );
    }
}

#[test]
fn the_film_centre_weight_averages_to_one() {
    // The weight is normalised by the exact axial integral, so its mean at the centre is 1.
    let lens = lens("dgauss.50mm.dat");
    let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
    let bounds = ExitPupilBounds::new(&lens, film_z, 21.7, BoundsResolution::default());
    let e0 = lens.axial_irradiance_sr(film_z);
    let mut rng = keyed_rng(3, &[]);
    let n = 40_000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let u = DVec2::new(rng.random(), rng.random());
        let (_, w) = film_sample(&lens, &bounds, e0, DVec2::ZERO, u);
        s += w;
        s2 += w * w;
    }
    let m = s / n as f64;
    let se = ((s2 / n as f64 - m * m) / n as f64).sqrt();
    eprintln!("centre weight mean {m:.5} ± {se:.5}");
    assert!((m - 1.0).abs() < 5.0 * se, "{m} ± {se}");
}

#[test]
fn the_renderer_weight_matches_the_exact_relative_illumination_and_the_shrunk_twin_does_not() {
    // Judge: z = (MC mean − exact)/SE at each film point, two-sided, Šidák α = 1e-4 over the
    // points; the exact value's own error (panels 32 vs 64) is below 1e-4 and far below SE.
    let lens = lens("dgauss.50mm.dat");
    let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
    let bounds = ExitPupilBounds::new(&lens, film_z, 21.7, BoundsResolution::default());
    let twin = bounds.scaled(0.95);
    let e0 = lens.axial_irradiance_sr(film_z);
    let r = lens.rear_search_radius_mm(film_z, 21.7);
    let points = film_points(21.7);
    let per_test = camsim::stats::sidak::sidak_per_test_alpha(1e-4, points.len()).unwrap();
    let z_crit = Normal::standard().inverse_cdf(1.0 - per_test / 2.0);
    let (mut worst_ok, mut worst_twin) = (0.0f64, 0.0f64);
    for p in points {
        let film = DVec3::new(p.x, p.y, film_z);
        let centre = lens.passing_centre_mm(film, r).unwrap();
        let exact = lens.relative_illumination(film_z, p, centre, 32);
        let finer = lens.relative_illumination(film_z, p, centre, 64);
        assert!(
            (exact - finer).abs() < 1e-4,
            "quadrature error {exact} vs {finer}"
        );
        let z = |b: &ExitPupilBounds| {
            let mut rng = keyed_rng(5, &[p.x.to_bits(), p.y.to_bits()]);
            let n = 20_000;
            let (mut s, mut s2) = (0.0, 0.0);
            for _ in 0..n {
                let (_, w) = film_sample(&lens, b, e0, p, DVec2::new(rng.random(), rng.random()));
                s += w;
                s2 += w * w;
            }
            let m = s / f64::from(n);
            (m - exact) / ((s2 / f64::from(n) - m * m) / f64::from(n)).sqrt()
        };
        let (z_ok, z_twin) = (z(&bounds), z(&twin));
        eprintln!(
            "film {p:.2}: exact RI {exact:.5} (64 panels {finer:.5}); z {z_ok:.2}, twin z {z_twin:.2}"
        );
        worst_ok = worst_ok.max(z_ok.abs());
        worst_twin = worst_twin.max(z_twin.abs());
    }
    assert!(worst_ok < z_crit, "{worst_ok} >= {z_crit}");
    assert!(
        worst_twin > z_crit,
        "the shrunk twin passed: {worst_twin} <= {z_crit}"
    );
}

#[test]
fn the_stored_relative_illumination_curves_are_reproduced() {
    // Value stability of validation/lenses/relative_illumination.json (examples/lens_illumination.rs):
    // every second stored value recomputed about its stored centre, with its quadrature bound
    // (all 44 cost 3.5 s); all are checked for monotone fall-off and their bound.
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/lenses/relative_illumination.json");
    let stored: Curves = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(stored.curves.len(), 4);
    for c in &stored.curves {
        let lens = lens(&c.lens);
        assert!((lens.film_z_mm(f64::INFINITY).unwrap() - c.film_z_mm).abs() < 1e-9);
        assert_eq!((c.points.len(), c.panels), (11, PANELS));
        let mut previous = f64::INFINITY;
        for (k, p) in c.points.iter().enumerate() {
            let (ri, bound) = (p.relative_illumination, p.quadrature_difference);
            assert!(ri <= previous + 1e-12 && bound < 2.5e-5, "{} {p:?}", c.lens);
            previous = ri;
            if k % 2 == 1 {
                continue;
            }
            let centre = DVec2::from(p.passing_centre_mm.unwrap());
            let (ri, bound) =
                lens.relative_illumination_with_bound(c.film_z_mm, p.film_radius_mm, centre);
            assert!(
                (ri - p.relative_illumination).abs() < 1e-9
                    && (bound - p.quadrature_difference).abs() < 1e-9,
                "{} r = {}: {ri} ± {bound} vs stored {p:?}",
                c.lens,
                p.film_radius_mm
            );
        }
    }
}
