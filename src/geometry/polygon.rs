//! Convex polygons: shoelace area, convexity test, Sutherland–Hodgman clipping.

use super::Rect;
use glam::DVec2;

/// The closed half-plane `{p : normal · p ≤ offset}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    /// Outward normal (need not be unit length).
    pub normal: DVec2,
    /// Offset along `normal`.
    pub offset: f64,
}

impl HalfPlane {
    /// Signed distance-like value: ≤ 0 inside.
    #[must_use]
    #[inline]
    pub fn eval(&self, p: DVec2) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// Signed area by the shoelace formula: positive for counter-clockwise vertex order.
///
/// `A = ½ Σ_k (x_k y_{k+1} − x_{k+1} y_k)`.
#[must_use]
pub fn polygon_signed_area(poly: &[DVec2]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut twice = 0.0;
    for (k, &a) in poly.iter().enumerate() {
        let b = poly[(k + 1) % poly.len()];
        twice += a.perp_dot(b);
    }
    0.5 * twice
}

/// Whether `poly` is a strictly convex polygon in counter-clockwise order (every turn strictly
/// left, total turning 2π, so no self-intersection).
#[must_use]
pub fn is_convex_ccw(poly: &[DVec2]) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let mut winding = 0.0;
    for k in 0..n {
        let a = poly[k];
        let b = poly[(k + 1) % n];
        let c = poly[(k + 2) % n];
        let (e0, e1) = (b - a, c - b);
        if e0.perp_dot(e1) <= 0.0 {
            return false;
        }
        winding += e0.perp_dot(e1).atan2(e0.dot(e1));
    }
    // Turning angles of a simple convex polygon sum to exactly 2π; a star-shaped winding gives 4π+.
    (winding - std::f64::consts::TAU).abs() < 1e-6
}

/// Clip a convex polygon by a half-plane (one Sutherland–Hodgman stage). Orientation is kept.
#[must_use]
pub fn clip_convex_by_half_plane(poly: &[DVec2], plane: &HalfPlane) -> Vec<DVec2> {
    let n = poly.len();
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..n {
        let a = poly[k];
        let b = poly[(k + 1) % n];
        let (da, db) = (plane.eval(a), plane.eval(b));
        if da <= 0.0 {
            out.push(a);
        }
        // Edge crosses the boundary strictly: add the crossing point.
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            let t = da / (da - db);
            out.push(a + (b - a) * t);
        }
    }
    out
}

/// Clip a convex polygon by an axis-aligned rectangle (four Sutherland–Hodgman stages).
#[must_use]
pub fn clip_convex_by_rect(poly: &[DVec2], rect: &Rect) -> Vec<DVec2> {
    let planes = [
        HalfPlane {
            normal: DVec2::new(-1.0, 0.0),
            offset: -rect.min.x,
        },
        HalfPlane {
            normal: DVec2::new(1.0, 0.0),
            offset: rect.max.x,
        },
        HalfPlane {
            normal: DVec2::new(0.0, -1.0),
            offset: -rect.min.y,
        },
        HalfPlane {
            normal: DVec2::new(0.0, 1.0),
            offset: rect.max.y,
        },
    ];
    let mut out = poly.to_vec();
    for plane in &planes {
        if out.len() < 3 {
            return Vec::new();
        }
        out = clip_convex_by_half_plane(&out, plane);
    }
    out
}

/// Exact area of a convex polygon (either orientation) intersected with a rectangle.
#[must_use]
pub fn convex_polygon_rect_area(poly: &[DVec2], rect: &Rect) -> f64 {
    if rect.is_empty() {
        return 0.0;
    }
    polygon_signed_area(&clip_convex_by_rect(poly, rect)).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn regular(n: usize, rot: f64) -> Vec<DVec2> {
        (0..n)
            .map(|k| {
                let a = rot + TAU * k as f64 / n as f64;
                DVec2::new(a.cos(), a.sin())
            })
            .collect()
    }

    #[test]
    fn shoelace_of_regular_polygon_matches_formula() {
        for n in 3..=12 {
            let expect = 0.5 * n as f64 * (TAU / n as f64).sin();
            let a = polygon_signed_area(&regular(n, 0.3));
            assert!((a - expect).abs() < 1e-14, "n={n}: {a} vs {expect}");
            let mut cw = regular(n, 0.3);
            cw.reverse();
            assert!((polygon_signed_area(&cw) + expect).abs() < 1e-14);
        }
    }

    #[test]
    fn convexity_test() {
        assert!(is_convex_ccw(&regular(6, 0.0)));
        let mut cw = regular(6, 0.0);
        cw.reverse();
        assert!(!is_convex_ccw(&cw));
        // Pentagram: every turn is left but it winds twice.
        let star: Vec<DVec2> = (0..5)
            .map(|k| {
                let a = TAU * (2 * k) as f64 / 5.0;
                DVec2::new(a.cos(), a.sin())
            })
            .collect();
        assert!(!is_convex_ccw(&star));
        let collinear = [DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0), DVec2::Y];
        assert!(!is_convex_ccw(&collinear));
    }

    #[test]
    fn clipped_square_known_values() {
        let sq = Rect::centered_square(1.0).corners();
        let r = Rect::new(DVec2::new(0.5, -3.0), DVec2::new(3.0, 0.25));
        assert!((convex_polygon_rect_area(&sq, &r) - 0.5 * 1.25).abs() < 1e-15);
        // Diamond |x|+|y| ≤ 1 in the first quadrant has area 1/2.
        let diamond = [DVec2::X, DVec2::Y, -DVec2::X, -DVec2::Y];
        let q = Rect::new(DVec2::ZERO, DVec2::splat(5.0));
        assert!((convex_polygon_rect_area(&diamond, &q) - 0.5).abs() < 1e-15);
        // Disjoint.
        let far = Rect::new(DVec2::splat(2.0), DVec2::splat(3.0));
        assert_eq!(convex_polygon_rect_area(&diamond, &far), 0.0);
    }

    #[test]
    fn partition_of_rect_sums_to_polygon_area() {
        let poly = regular(7, 0.123);
        let total = polygon_signed_area(&poly);
        let sum: f64 = Rect::centered_square(1.0)
            .grid_cells(13)
            .map(|cell| convex_polygon_rect_area(&poly, &cell))
            .sum();
        assert!((sum - total).abs() < 1e-13, "{sum} vs {total}");
    }
}
