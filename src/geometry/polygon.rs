//! Convex polygons: shoelace area, convexity test, Sutherland–Hodgman clipping.

use super::Rect;
use glam::DVec2;

/// The closed half-plane `{p : normal · p ≤ offset}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HalfPlane {
    /// Outward normal (need not be unit length).
    pub(crate) normal: DVec2,
    /// Offset along `normal`.
    pub(crate) offset: f64,
}

impl HalfPlane {
    /// Signed distance-like value: ≤ 0 inside.
    #[must_use]
    #[inline]
    pub(crate) fn eval(&self, p: DVec2) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// Signed area by the shoelace formula: positive for counter-clockwise vertex order.
///
/// `A = ½ Σ_k (x_k y_{k+1} − x_{k+1} y_k)`.
#[must_use]
pub(crate) fn polygon_signed_area(poly: &[DVec2]) -> f64 {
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
pub(crate) fn clip_convex_by_half_plane(poly: &[DVec2], plane: &HalfPlane) -> Vec<DVec2> {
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
pub(crate) fn clip_convex_by_rect(poly: &[DVec2], rect: &Rect) -> Vec<DVec2> {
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
pub(crate) fn convex_polygon_rect_area(poly: &[DVec2], rect: &Rect) -> f64 {
    if rect.is_empty() {
        return 0.0;
    }
    if poly.len() + 4 > STACK_VERTICES {
        return polygon_signed_area(&clip_convex_by_rect(poly, rect)).abs();
    }
    // The same four Sutherland–Hodgman stages in stack buffers (the oracle calls this millions of
    // times): bitwise the same result as `clip_convex_by_rect`, without allocating.
    let mut bufs = [[DVec2::ZERO; STACK_VERTICES]; 2];
    let [first, second] = &mut bufs;
    first[..poly.len()].copy_from_slice(poly);
    let (mut a, mut b) = (first, second);
    let mut n = poly.len();
    let planes = [
        (DVec2::new(-1.0, 0.0), -rect.min.x),
        (DVec2::new(1.0, 0.0), rect.max.x),
        (DVec2::new(0.0, -1.0), -rect.min.y),
        (DVec2::new(0.0, 1.0), rect.max.y),
    ];
    for (normal, offset) in planes {
        if n < 3 {
            return 0.0;
        }
        let plane = HalfPlane { normal, offset };
        // Each vertex's side once; a stage with every vertex inside keeps the polygon as it is.
        let mut side = [0.0; STACK_VERTICES];
        for (d, p) in side.iter_mut().zip(&a[..n]) {
            *d = plane.eval(*p);
        }
        if side[..n].iter().all(|&d| d <= 0.0) {
            continue;
        }
        let mut m = 0;
        for k in 0..n {
            let (p, q) = (a[k], a[(k + 1) % n]);
            let (dp, dq) = (side[k], side[(k + 1) % n]);
            if dp <= 0.0 {
                b[m] = p;
                m += 1;
            }
            if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
                let t = dp / (dp - dq);
                b[m] = p + (q - p) * t;
                m += 1;
            }
        }
        std::mem::swap(&mut a, &mut b);
        n = m;
    }
    polygon_signed_area(&a[..n]).abs()
}

/// Vertex capacity of the allocation-free clipping path (each stage adds at most one vertex).
const STACK_VERTICES: usize = 24;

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
    fn skipped_stages_keep_the_stack_clipping_bitwise_equal_to_the_allocating_path() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(23);
        for n in [3, 5, 6, 9] {
            let p = regular(n, 0.11 * n as f64);
            let b = 1.0 + 1e-15;
            for _ in 0..5_000 {
                // Edges inside, outside and exactly on the polygon's extremes (identity stages).
                let mut edge = |lo: bool| match rng.random_range(0..4) {
                    0 if lo => -b,
                    0 => b,
                    1 => p.iter().map(|v| v.x).fold(
                        if lo { f64::INFINITY } else { f64::NEG_INFINITY },
                        if lo { f64::min } else { f64::max },
                    ),
                    _ => rng.random_range(-1.2..1.2),
                };
                let (x0, x1, y0, y1) = (edge(true), edge(false), edge(true), edge(false));
                let r = Rect::new(
                    DVec2::new(x0.min(x1), y0.min(y1)),
                    DVec2::new(x0.max(x1), y0.max(y1)),
                );
                let slow = polygon_signed_area(&clip_convex_by_rect(&p, &r)).abs();
                assert_eq!(
                    convex_polygon_rect_area(&p, &r).to_bits(),
                    slow.to_bits(),
                    "n={n} {r:?}"
                );
            }
        }
    }

    #[test]
    fn stack_clipping_equals_the_allocating_path_bitwise() {
        let rects = [
            Rect::new(DVec2::new(-0.3, -2.0), DVec2::new(0.9, 0.4)),
            Rect::new(DVec2::new(-2.0, -2.0), DVec2::new(2.0, 2.0)),
            Rect::new(DVec2::new(0.5, 0.5), DVec2::new(0.6, 0.55)),
            Rect::new(DVec2::new(3.0, 0.0), DVec2::new(4.0, 1.0)),
        ];
        for n in [3, 5, 7, 12] {
            let p = regular(n, 0.37);
            for r in &rects {
                let slow = polygon_signed_area(&clip_convex_by_rect(&p, r)).abs();
                assert_eq!(
                    convex_polygon_rect_area(&p, r).to_bits(),
                    slow.to_bits(),
                    "n={n} {r:?}"
                );
            }
        }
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
