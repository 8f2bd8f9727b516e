//! Lens-space rectangles and the exact area of (aperture ∩ axis-aligned rectangle).
//!
//! - Disk: closed form by inclusion–exclusion over signed corner quadrants (`papers/layered-oracle.md` §2).
//! - Ellipse (squeezed disk): the disk formula after scaling the axes.
//! - Convex polygon: Sutherland–Hodgman clipping against the rectangle, then the shoelace formula.

use glam::DVec2;

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]` in lens-plane coordinates, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LensRect {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl LensRect {
    /// Whether the rectangle has zero (or negative) area.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !(self.x1 > self.x0 && self.y1 > self.y0)
    }
    /// Intersection (possibly empty).
    #[must_use]
    pub fn intersect(&self, o: &LensRect) -> LensRect {
        LensRect {
            x0: self.x0.max(o.x0),
            x1: self.x1.min(o.x1),
            y0: self.y0.max(o.y0),
            y1: self.y1.min(o.y1),
        }
    }
    /// Area, metres².
    #[must_use]
    pub fn area(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            (self.x1 - self.x0) * (self.y1 - self.y0)
        }
    }
    /// `self \ o` as at most four disjoint rectangles, pushed onto `out`.
    pub fn subtract_into(&self, o: &LensRect, out: &mut Vec<LensRect>) {
        let i = self.intersect(o);
        if i.is_empty() {
            out.push(*self);
            return;
        }
        // Bands below and above the intersection span the full width; left/right fill the middle.
        let parts = [
            LensRect { y1: i.y0, ..*self },
            LensRect { y0: i.y1, ..*self },
            LensRect {
                x1: i.x0,
                y0: i.y0,
                y1: i.y1,
                ..*self
            },
            LensRect {
                x0: i.x1,
                y0: i.y0,
                y1: i.y1,
                ..*self
            },
        ];
        out.extend(parts.into_iter().filter(|p| !p.is_empty()));
    }
    /// Whether `p` lies in the closed rectangle.
    #[must_use]
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.x0 && p.x <= self.x1 && p.y >= self.y0 && p.y <= self.y1
    }
}

/// `∫₀ˣ √(1 − s²) ds` for `x ∈ [0, 1]`.
fn unit_circle_segment_integral(x: f64) -> f64 {
    0.5 * (x * (1.0 - x * x).max(0.0).sqrt() + x.asin())
}

/// Area of the unit disk ∩ `[0, x] × [0, y]` for `x, y ≥ 0`.
fn unit_disk_quadrant_box(x: f64, y: f64) -> f64 {
    let (x, y) = (x.min(1.0), y.min(1.0));
    if x * x + y * y <= 1.0 {
        return x * y;
    }
    // √(1 − s²) ≥ y exactly for s ≤ xs; beyond it the circle bounds the box.
    let xs = (1.0 - y * y).max(0.0).sqrt();
    xs * y + unit_circle_segment_integral(x) - unit_circle_segment_integral(xs)
}

/// Signed area of the unit disk ∩ the box spanned by the origin and `(x, y)`.
fn unit_disk_signed_corner(x: f64, y: f64) -> f64 {
    let s = x.signum() * y.signum();
    s * unit_disk_quadrant_box(x.abs(), y.abs())
}

/// Exact area of the unit disk (centre 0) ∩ `r`, by inclusion–exclusion over the four corners.
#[must_use]
pub fn unit_disk_rect_area(r: &LensRect) -> f64 {
    if r.is_empty() {
        return 0.0;
    }
    let c = |x: f64, y: f64| unit_disk_signed_corner(x.clamp(-1.0, 1.0), y.clamp(-1.0, 1.0));
    (c(r.x1, r.y1) - c(r.x0, r.y1) - c(r.x1, r.y0) + c(r.x0, r.y0)).max(0.0)
}

/// Exact area of the ellipse `(x/rx)² + (y/ry)² ≤ 1` ∩ `r` (a disk when `rx = ry`).
#[must_use]
pub fn ellipse_rect_area(rx: f64, ry: f64, r: &LensRect) -> f64 {
    let scaled = LensRect {
        x0: r.x0 / rx,
        x1: r.x1 / rx,
        y0: r.y0 / ry,
        y1: r.y1 / ry,
    };
    rx * ry * unit_disk_rect_area(&scaled)
}

/// Shoelace area of a simple polygon (counter-clockwise positive).
#[must_use]
pub fn polygon_area(v: &[DVec2]) -> f64 {
    let n = v.len();
    (0..n).map(|i| v[i].perp_dot(v[(i + 1) % n])).sum::<f64>() * 0.5
}

/// Clip `poly` to the half-plane `sign·(p[axis] − c) ≤ 0` (Sutherland–Hodgman, one edge).
fn clip_half_plane(poly: &[DVec2], axis: usize, c: f64, sign: f64, out: &mut Vec<DVec2>) {
    out.clear();
    let n = poly.len();
    let d = |p: DVec2| sign * (p[axis] - c);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (da, db) = (d(a), d(b));
        if da <= 0.0 {
            out.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
}

/// Exact area of a convex polygon ∩ `r`: clip against the four sides, then shoelace.
#[must_use]
pub fn convex_polygon_rect_area(poly: &[DVec2], r: &LensRect) -> f64 {
    if r.is_empty() {
        return 0.0;
    }
    let mut a: Vec<DVec2> = poly.to_vec();
    let mut b = Vec::with_capacity(poly.len() + 4);
    for (axis, c, sign) in [(0, r.x0, -1.0), (0, r.x1, 1.0), (1, r.y0, -1.0), (1, r.y1, 1.0)] {
        clip_half_plane(&a, axis, c, sign, &mut b);
        std::mem::swap(&mut a, &mut b);
        if a.len() < 3 {
            return 0.0;
        }
    }
    polygon_area(&a).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> LensRect {
        LensRect { x0, x1, y0, y1 }
    }

    #[test]
    fn disk_rect_special_cases() {
        assert!((unit_disk_rect_area(&rect(-2.0, 2.0, -2.0, 2.0)) - PI).abs() < 1e-14);
        assert!((unit_disk_rect_area(&rect(0.0, 2.0, -2.0, 2.0)) - PI / 2.0).abs() < 1e-14);
        assert!((unit_disk_rect_area(&rect(0.0, 2.0, 0.0, 2.0)) - PI / 4.0).abs() < 1e-14);
        // Inscribed square.
        let h = 0.5f64.sqrt();
        assert!((unit_disk_rect_area(&rect(-h, h, -h, h)) - 2.0).abs() < 1e-14);
        // Circular segment beyond x = 0.5: acos(0.5) − 0.5·√0.75.
        let seg = (0.5f64).acos() - 0.5 * 0.75f64.sqrt();
        assert!((unit_disk_rect_area(&rect(0.5, 3.0, -3.0, 3.0)) - seg).abs() < 1e-14);
        assert_eq!(unit_disk_rect_area(&rect(1.0, 3.0, -3.0, 3.0)), 0.0);
    }

    #[test]
    fn disk_rect_matches_a_fine_polygon() {
        let n = 20000;
        let poly: Vec<DVec2> = (0..n)
            .map(|k| DVec2::from_angle(2.0 * PI * k as f64 / n as f64))
            .collect();
        let scale = polygon_area(&poly) / PI;
        for r in [
            rect(-0.3, 0.9, 0.2, 0.7),
            rect(-1.2, -0.1, -0.95, 0.4),
            rect(0.6, 0.8, -0.7, 0.7),
        ] {
            let d = unit_disk_rect_area(&r);
            let p = convex_polygon_rect_area(&poly, &r);
            assert!((d * scale - p).abs() < 1e-7, "{r:?}: {d} vs {p}");
        }
    }

    #[test]
    fn subtraction_pieces_are_disjoint_and_sum_to_the_difference() {
        let a = rect(0.0, 4.0, 0.0, 3.0);
        let b = rect(1.0, 2.0, -1.0, 1.5);
        let mut out = Vec::new();
        a.subtract_into(&b, &mut out);
        let total: f64 = out.iter().map(LensRect::area).sum();
        assert!((total - (12.0 - 1.5)).abs() < 1e-14);
        for (i, p) in out.iter().enumerate() {
            assert!(p.intersect(&b).is_empty());
            for q in &out[i + 1..] {
                assert!(p.intersect(q).is_empty());
            }
        }
    }
}
