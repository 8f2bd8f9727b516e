//! Property tests (proptest, fixed RNG seed) over aperture shapes, blades, rotation, squeeze,
//! sampling methods and seeds.

use crate::geometry::Rect;
use crate::sampling::aperture::{
    Aperture, ApertureError, ApertureSampler, ApertureShape, ApertureSpec, ConvexPolygon,
    RegularPolygon, RejectionSampler, RoundedPolygon, SamplerMethod, ShapeSpec,
};
use crate::sampling::rng::keyed_rng;
use glam::DVec2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::f64::consts::TAU;

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x00CA_5517),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Valid apertures: circle, regular polygon or rounded iris (3..=12 blades), any rotation,
/// squeeze in range.
fn valid_spec() -> impl Strategy<Value = ApertureSpec> {
    let shape = prop_oneof![
        Just(ShapeSpec::Circle),
        (3u32..=12, -720.0f64..720.0).prop_map(|(blades, rotation_deg)| ShapeSpec::Polygon {
            blades,
            rotation_deg
        }),
        (
            3u32..=12,
            -720.0f64..720.0,
            prop_oneof![Just(0.0), 0.01f64..=1.0]
        )
            .prop_map(|(blades, rotation_deg, roundness)| ShapeSpec::Rounded {
                blades,
                rotation_deg,
                roundness
            }),
    ];
    (shape, 0.25f64..4.0).prop_map(|(shape, squeeze)| ApertureSpec { shape, squeeze })
}

fn methods_for(a: &Aperture) -> Vec<SamplerMethod> {
    SamplerMethod::ALL
        .into_iter()
        .filter(|&m| a.sampler(m).is_ok())
        .collect()
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn polygon_constructor_is_ok_or_typed_error(
        blades in 0u32..2000,
        rotation_deg in prop::num::f64::ANY,
        squeeze in prop::num::f64::ANY,
    ) {
        let spec = ApertureSpec { shape: ShapeSpec::Polygon { blades, rotation_deg }, squeeze };
        match Aperture::new(&spec) {
            Ok(a) => {
                prop_assert!((3..=1024).contains(&blades));
                prop_assert!(rotation_deg.abs() <= 1e6 && (0.01..=100.0).contains(&squeeze));
                prop_assert!(a.area() > 0.0 && a.area().is_finite());
            }
            Err(ApertureError::BadBladeCount(b)) => prop_assert!(b == blades && !(3..=1024).contains(&b)),
            Err(ApertureError::NonFiniteRotation(_)) => prop_assert!(!rotation_deg.is_finite()),
            Err(ApertureError::RotationOutOfRange(_)) => prop_assert!(rotation_deg.abs() > 1e6),
            Err(ApertureError::BadSqueeze(_)) => prop_assert!(!(0.01..=100.0).contains(&squeeze)),
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }

    #[test]
    fn convex_constructor_is_ok_or_typed_error(
        vertices in prop::collection::vec((-2.0f64..2.0, -2.0f64..2.0), 0..9),
        poison in prop::option::of((0usize..9, prop::num::f64::ANY)),
    ) {
        let mut v: Vec<DVec2> = vertices.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        if let Some((i, x)) = poison && i < v.len() {
            v[i].x = x;
        }
        if let Ok(p) = ConvexPolygon::new(&v) {
            let r_max = p.vertices().iter().map(|q| q.length()).fold(0.0, f64::max);
            prop_assert!((r_max - 1.0).abs() < 1e-12);
            prop_assert!(crate::geometry::is_convex_ccw(p.vertices()));
            prop_assert!(p.area() > 0.0);
        }
    }

    #[test]
    fn samples_lie_in_the_support(spec in valid_spec(), seed in any::<u64>()) {
        let a = Aperture::new(&spec).unwrap();
        let b = a.bounds();
        for m in methods_for(&a) {
            let s = a.sampler(m).unwrap();
            let mut rng = keyed_rng(seed, &[m as u64]);
            for _ in 0..64 {
                let p = s.sample(&mut rng);
                prop_assert!(a.contains(p), "{} gave {p} outside {spec:?}", m.name());
                prop_assert!(a.pdf(p) > 0.0);
                prop_assert!(p.x >= b.min.x - 1e-12 && p.x <= b.max.x + 1e-12);
                prop_assert!(p.y >= b.min.y - 1e-12 && p.y <= b.max.y + 1e-12);
            }
        }
    }

    #[test]
    fn invert_map_round_trips(spec in valid_spec(), ux in 1e-6f64..1.0 - 1e-6, uy in 1e-6f64..1.0 - 1e-6) {
        let a = Aperture::new(&spec).unwrap();
        let u = DVec2::new(ux, uy);
        for m in methods_for(&a) {
            let s = a.sampler(m).unwrap();
            if let Some(p) = s.map(u) {
                let back = s.invert(p).expect("bijective samplers invert");
                prop_assert!((back - u).length() < 1e-7, "{}: {u} -> {p} -> {back}", m.name());
            }
        }
        let back = a.invert_uniform(a.map_uniform(u)).unwrap();
        prop_assert!((back - u).length() < 1e-7);
    }

    #[test]
    fn area_formulas_hold(blades in 3u32..=12, rotation_deg in -360.0f64..360.0, squeeze in 0.25f64..4.0) {
        let a = Aperture::regular_polygon(blades, rotation_deg, squeeze).unwrap();
        let closed = 0.5 * f64::from(blades) * (TAU / f64::from(blades)).sin() / squeeze;
        prop_assert!((a.area() - closed).abs() < 1e-13 * closed.max(1.0));
        prop_assert!((a.area_in_rect(&Rect::centered_square(200.0)) - closed).abs() < 1e-12);
        // The four quadrants partition the plane.
        let quads: f64 = [(-1.0, -1.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 0.0)]
            .iter()
            .map(|&(x, y)| a.area_in_rect(&Rect::new(DVec2::new(x, y) * 200.0, DVec2::new(x + 1.0, y + 1.0) * 200.0)))
            .sum();
        prop_assert!((quads - closed).abs() < 1e-12);
    }

    #[test]
    fn polygon_is_symmetric_under_a_blade_step(blades in 3u32..=12, rotation in -10.0f64..10.0) {
        let step = TAU / f64::from(blades);
        let p = RegularPolygon::new(blades, rotation).unwrap();
        let q = RegularPolygon::new(blades, rotation + step).unwrap();
        // q's vertex k is p's vertex k + 1.
        let (pv, qv) = (p.polygon().vertices(), q.polygon().vertices());
        for k in 0..pv.len() {
            prop_assert!((qv[k] - pv[(k + 1) % pv.len()]).length() < 1e-12);
        }
        prop_assert!((p.area() - q.area()).abs() < 1e-14);
        // Half a step is a different shape (unless rotated by a whole step).
        let h = RegularPolygon::new(blades, rotation + 0.5 * step).unwrap();
        let apex = pv[0] * (1.0 - 1e-9);
        prop_assert!(p.contains(apex) && !h.contains(apex));
    }
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn random_convex_polygons_build_sample_and_invert(
        mut angles in prop::collection::vec(0.0f64..TAU, 3..10),
        radius in 0.1f64..5.0,
        offset in (-0.5f64..0.5, -0.5f64..0.5),
        clockwise in any::<bool>(),
        seed in any::<u64>(),
    ) {
        angles.sort_by(f64::total_cmp);
        angles.dedup_by(|a, b| (*a - *b).abs() < 1e-2);
        prop_assume!(angles.len() >= 3 && angles[0] + TAU - angles[angles.len() - 1] >= 1e-2);
        let c = DVec2::new(offset.0, offset.1) * radius;
        let mut v: Vec<[f64; 2]> = angles.iter().map(|t| {
            let p = c + radius * DVec2::new(t.cos(), t.sin());
            [p.x, p.y]
        }).collect();
        if clockwise {
            v.reverse();
        }
        let a = Aperture::new(&ApertureSpec { shape: ShapeSpec::Convex { vertices: v }, squeeze: 1.0 })
            .expect("points on a circle in angular order form a convex polygon");
        let mut rng = keyed_rng(seed, &[]);
        for m in [SamplerMethod::Rejection, SamplerMethod::Fan] {
            let s = a.sampler(m).unwrap();
            for _ in 0..32 {
                let p = s.sample(&mut rng);
                prop_assert!(a.contains(p), "{} gave {p}", m.name());
            }
        }
        let u = DVec2::new(0.37, 0.61);
        prop_assert!((a.invert_uniform(a.map_uniform(u)).unwrap() - u).length() < 1e-7);
    }
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn rounded_polygons_are_ok_or_typed_error_and_sample_inside(
        blades in 0u32..40,
        rotation in -10.0f64..10.0,
        roundness in prop_oneof![Just(0.0), Just(1.0), -0.5f64..1.5, prop::num::f64::ANY],
        seed in any::<u64>(),
    ) {
        match RoundedPolygon::new(blades, rotation, roundness) {
            Ok(r) => {
                prop_assert!((3..=1024).contains(&blades));
                prop_assert!(roundness == 0.0 || (0.01..=1.0).contains(&roundness));
                let sharp = RegularPolygon::analytic_area(blades);
                prop_assert!(r.area() >= sharp - 1e-14 && r.area() <= std::f64::consts::PI + 1e-12);
                // One blade step later the shape is the same.
                let q = RoundedPolygon::new(blades, rotation + TAU / f64::from(blades), roundness).unwrap();
                prop_assert!((q.area() - r.area()).abs() < 1e-13);
                let s = RejectionSampler::new(r.clone());
                let mut rng = keyed_rng(seed, &[]);
                for _ in 0..32 {
                    let p = s.sample(&mut rng);
                    prop_assert!(r.contains(p) && q.contains(p));
                }
            }
            Err(ApertureError::BadBladeCount(_)) => prop_assert!(!(3..=1024).contains(&blades)),
            Err(ApertureError::BadRoundness(_)) => prop_assert!(!(roundness == 0.0 || (0.01..=1.0).contains(&roundness))),
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }
}

#[test]
fn pdf_integrates_to_one_by_midpoint_quadrature() {
    // Deterministic midpoint rule on a 600² grid over the bounds; error ~ perimeter·h.
    let specs = [
        ApertureSpec::default(),
        ApertureSpec {
            shape: ShapeSpec::Polygon {
                blades: 5,
                rotation_deg: 12.0,
            },
            squeeze: 1.4,
        },
        ApertureSpec {
            shape: ShapeSpec::Convex {
                vertices: vec![[1.0, 0.0], [0.0, 0.5], [-0.7, -0.2]],
            },
            squeeze: 0.8,
        },
    ];
    for spec in specs {
        let a = Aperture::new(&spec).unwrap();
        let b = a.bounds();
        let m = 600;
        let h = (b.max - b.min) / m as f64;
        let mut integral = 0.0;
        for j in 0..m {
            for i in 0..m {
                let p = b.min + (DVec2::new(i as f64, j as f64) + 0.5) * h;
                integral += a.pdf(p) * h.x * h.y;
            }
        }
        assert!((integral - 1.0).abs() < 5e-3, "{spec:?}: {integral}");
    }
}
