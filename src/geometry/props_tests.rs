//! Property tests (fixed seed) for the exact planar geometry the χ² harness and oracle rely on.

use crate::geometry::{
    Rect, convex_polygon_rect_area, disk_convex_polygon_area, disk_rect_area, polygon_signed_area,
};
use glam::DVec2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 512,
        rng_seed: RngSeed::Fixed(0x6E0_0001),
        failure_persistence: None,
        ..Config::default()
    }
}

fn rect() -> impl Strategy<Value = Rect> {
    (-3.0f64..3.0, -3.0f64..3.0, 0.0f64..4.0, 0.0f64..4.0)
        .prop_map(|(x, y, w, h)| Rect::new(DVec2::new(x, y), DVec2::new(x + w, y + h)))
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn two_disk_closed_forms_agree(cx in -2.0f64..2.0, cy in -2.0f64..2.0, r in 0.01f64..3.0, rect in rect()) {
        let c = DVec2::new(cx, cy);
        let a = disk_rect_area(c, r, &rect);
        let b = disk_convex_polygon_area(c, r, &rect.corners());
        prop_assert!((a - b).abs() < 1e-12 * (1.0 + r * r), "{a} vs {b}");
        prop_assert!(a >= 0.0 && a <= rect.area().min(std::f64::consts::PI * r * r) + 1e-12);
    }

    #[test]
    fn splitting_a_rect_adds_up(cx in -1.0f64..1.0, cy in -1.0f64..1.0, r in 0.05f64..2.0, rect in rect(), f in 0.0f64..1.0, n in 3usize..9, rot in 0.0f64..6.3) {
        let c = DVec2::new(cx, cy);
        let xs = rect.min.x + f * (rect.max.x - rect.min.x);
        let left = Rect::new(rect.min, DVec2::new(xs, rect.max.y));
        let right = Rect::new(DVec2::new(xs, rect.min.y), rect.max);
        let whole = disk_rect_area(c, r, &rect);
        prop_assert!((disk_rect_area(c, r, &left) + disk_rect_area(c, r, &right) - whole).abs() < 1e-12);
        let poly: Vec<DVec2> = (0..n).map(|k| c + r * DVec2::from_angle(rot + std::f64::consts::TAU * k as f64 / n as f64)).collect();
        let pw = convex_polygon_rect_area(&poly, &rect);
        let ps = convex_polygon_rect_area(&poly, &left) + convex_polygon_rect_area(&poly, &right);
        prop_assert!((pw - ps).abs() < 1e-12);
        prop_assert!(pw <= polygon_signed_area(&poly) + 1e-12);
    }
}
