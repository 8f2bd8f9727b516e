//! Settles the circle-of-confusion formula by brute-force thin-lens ray tracing.
//!
//! For each configuration: trace rays from aperture-rim and interior points through the focus-plane
//! point of a sensor position, intersect them with the plane at S2, project the hits back to the
//! sensor, and measure the spread. The crate's `signed_coc_m` must match to 1e-9 relative; the
//! seed's formula must not (where the two differ).

use crate::optics::raytrace::{measured_spread_m, point_source_footprint};
use crate::optics::{Framing, ThinLens};
use glam::{DVec2, DVec3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

const FOCAL_LENGTHS_M: [f64; 4] = [0.024, 0.050, 0.100, 0.200];
const F_NUMBERS: [f64; 3] = [1.4, 4.0, 16.0];
const FOCUS_IN_FOCAL_LENGTHS: [f64; 5] = [2.0, 3.0, 10.0, 40.0, 100.0];
const DEPTH_IN_FOCUS_DISTANCES: [f64; 6] = [0.3, 0.7, 0.95, 1.05, 2.0, 50.0];

/// Rim points at even angles (so antipodal pairs exist) plus random interior points.
fn aperture_points(radius_m: f64, seed: u64) -> Vec<DVec2> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let rim = (0..64).map(|k| {
        let phi = std::f64::consts::TAU * f64::from(k) / 64.0;
        radius_m * DVec2::new(phi.cos(), phi.sin())
    });
    let interior: Vec<DVec2> = (0..64)
        .map(|_| {
            let (r, phi): (f64, f64) = (
                rng.random::<f64>().sqrt(),
                rng.random::<f64>() * std::f64::consts::TAU,
            );
            radius_m * r * DVec2::new(phi.cos(), phi.sin())
        })
        .collect();
    rim.chain(interior).collect()
}

fn grid() -> impl Iterator<Item = (ThinLens, f64)> {
    FOCAL_LENGTHS_M.into_iter().flat_map(|f| {
        F_NUMBERS.into_iter().flat_map(move |n| {
            FOCUS_IN_FOCAL_LENGTHS.into_iter().flat_map(move |k| {
                let lens = ThinLens::from_f_number(f, n, k * f).unwrap();
                DEPTH_IN_FOCUS_DISTANCES
                    .into_iter()
                    .map(move |d| (lens, d * k * f))
            })
        })
    })
}

fn rel_err(measured: f64, predicted: f64) -> f64 {
    (measured - predicted).abs() / measured.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn ray_traced_spread_confirms_the_crates_coc_on_and_off_axis() {
    for (i, (lens, depth)) in grid().enumerate() {
        let points = aperture_points(lens.aperture_radius_m(), i as u64);
        for sensor in [DVec2::ZERO, DVec2::new(0.012, -0.008)] {
            let measured = measured_spread_m(&lens, Framing::Physical, sensor, &points, depth);
            let err = rel_err(measured, lens.coc_diameter_m(depth));
            assert!(
                err < 1e-9,
                "{lens:?} S2={depth}: traced {measured}, formula {}",
                lens.coc_diameter_m(depth)
            );
        }
    }
}

#[test]
fn ray_tracing_refutes_the_seed_formula_near_macro() {
    // Power twin of the test above: the same measurement must reject the seed's variant where it
    // differs. At S1 = 2f and S2 = 50·S1 the two formulas differ by ~2×.
    let mut worst: f64 = 0.0;
    for (i, (lens, depth)) in grid().enumerate() {
        let points = aperture_points(lens.aperture_radius_m(), i as u64);
        let measured = measured_spread_m(&lens, Framing::Physical, DVec2::ZERO, &points, depth);
        worst = worst.max(rel_err(measured, lens.seed_variant_coc_m(depth)));
    }
    assert!(
        worst > 0.45,
        "seed variant's worst error over the grid was only {worst}"
    );
    let macro_lens = ThinLens::from_f_number(0.05, 2.0, 0.1).unwrap();
    let depth = 5.0;
    let points = aperture_points(macro_lens.aperture_radius_m(), 7);
    let measured = measured_spread_m(&macro_lens, Framing::Physical, DVec2::ZERO, &points, depth);
    let ratio = macro_lens.seed_variant_coc_m(depth) / measured;
    assert!(
        (ratio - 0.5).abs() < 0.02,
        "seed/true at S1 = 2f, S2 = 100f: {ratio}"
    );
}

#[test]
fn seed_formula_agrees_only_where_it_should() {
    // Its ratio to the truth is S2(S1−f)/(S1(S2−f)): → 1 when both depths ≫ f.
    let lens = ThinLens::from_f_number(0.024, 2.0, 20.0).unwrap();
    let depth = 40.0;
    let ratio = lens.seed_variant_coc_m(depth) / lens.coc_diameter_m(depth);
    let predicted = depth * (20.0 - 0.024) / (20.0 * (depth - 0.024));
    assert!((ratio - predicted).abs() < 1e-12);
    assert!((ratio - 1.0).abs() < 1e-3);
}

#[test]
fn point_source_footprint_is_the_aperture_scaled_by_minus_signed_coc() {
    // Forward view: a point source's rays land on the sensor at −p·c/A around its in-focus image.
    // Behind focus (c > 0) the spot is the aperture point-reflected; in front it is upright.
    let lens = ThinLens::from_f_number(0.05, 2.0, 2.0).unwrap();
    let points = aperture_points(lens.aperture_radius_m(), 3);
    for depth in [1.0, 1.5, 3.0, 8.0] {
        let object = DVec3::new(0.1, -0.05, depth);
        let hits = point_source_footprint(&lens, object, &points);
        let centre = point_source_footprint(&lens, object, &[DVec2::ZERO])[0];
        for (p, h) in points.iter().zip(&hits) {
            let offset = lens.sensor_blur_offset_m([p.x, p.y], depth);
            let want = centre + DVec2::new(offset[0], offset[1]);
            assert!(
                h.distance(want) < 1e-12,
                "S2={depth}: landed {h}, predicted {want}"
            );
        }
        let k = -lens.signed_coc_m(depth) / lens.aperture_diameter_m();
        assert_eq!(
            k < 0.0,
            depth > lens.focus_distance_m(),
            "reflection iff behind focus"
        );
    }
}

#[test]
fn coc_in_pixels_matches_tracing_under_both_framings() {
    let lens = ThinLens::from_f_number(0.085, 1.8, 0.6).unwrap();
    let (width_m, width_px) = (0.036, 1000);
    let points = aperture_points(lens.aperture_radius_m(), 11);
    for depth in [0.4, 0.9, 5.0] {
        for framing in [Framing::Physical, Framing::FocalLength] {
            let traced_px = measured_spread_m(&lens, framing, DVec2::ZERO, &points, depth)
                * f64::from(width_px)
                / width_m;
            let px = framing.signed_coc_px(&lens, depth, width_m, width_px).abs();
            assert!(
                rel_err(traced_px, px) < 1e-9,
                "{framing:?} S2={depth}: {traced_px} vs {px}"
            );
        }
    }
    // Focal-length framing is the physical picture scaled by f/v (angle of view grows).
    let ratio = Framing::FocalLength.signed_coc_px(&lens, 5.0, width_m, width_px)
        / Framing::Physical.signed_coc_px(&lens, 5.0, width_m, width_px);
    assert!((ratio - lens.focal_length_m() / lens.image_distance_m()).abs() < 1e-12);
    assert!(
        Framing::FocalLength.angle_of_view_rad(&lens, width_m)
            > Framing::Physical.angle_of_view_rad(&lens, width_m)
    );
}
