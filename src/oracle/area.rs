//! Lens-space rectangles and the exact area of (aperture ∩ axis-aligned rectangle).
//!
//! The area formulas themselves live in [`crate::geometry`] (closed-form disk ∩ rectangle,
//! Sutherland–Hodgman clipping); this module adds the ellipse (squeezed disk) by axis scaling and
//! the exact rectangle difference used for occlusion (`papers/layered-oracle.md` §2).

use crate::geometry::{self, Rect, disk_rect_area};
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

impl LensRect {
    /// As the foundation's [`Rect`].
    #[must_use]
    pub fn to_rect(&self) -> Rect {
        Rect::new(DVec2::new(self.x0, self.y0), DVec2::new(self.x1, self.y1))
    }
}

/// Exact area of the ellipse `(x/rx)² + (y/ry)² ≤ 1` ∩ `r` (a disk when `rx = ry`): the foundation's
/// closed-form disk ∩ rectangle after scaling x by `ry/rx`.
#[must_use]
pub fn ellipse_rect_area(rx: f64, ry: f64, r: &LensRect) -> f64 {
    let k = ry / rx;
    let scaled = Rect::new(DVec2::new(r.x0 * k, r.y0), DVec2::new(r.x1 * k, r.y1));
    disk_rect_area(DVec2::ZERO, ry, &scaled) / k
}

/// Exact area of a convex polygon ∩ `r` (the foundation's Sutherland–Hodgman clipping).
#[must_use]
pub fn convex_polygon_rect_area(poly: &[DVec2], r: &LensRect) -> f64 {
    if r.is_empty() {
        return 0.0;
    }
    geometry::convex_polygon_rect_area(poly, &r.to_rect())
}

/// Area of a simple polygon (absolute value of the shoelace sum).
#[must_use]
pub fn polygon_area(v: &[DVec2]) -> f64 {
    geometry::polygon_signed_area(v).abs()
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
        assert!((ellipse_rect_area(1.0, 1.0, &rect(-2.0, 2.0, -2.0, 2.0)) - PI).abs() < 1e-14);
        assert!((ellipse_rect_area(1.0, 1.0, &rect(0.0, 2.0, -2.0, 2.0)) - PI / 2.0).abs() < 1e-14);
        assert!((ellipse_rect_area(1.0, 1.0, &rect(0.0, 2.0, 0.0, 2.0)) - PI / 4.0).abs() < 1e-14);
        // Inscribed square.
        let h = 0.5f64.sqrt();
        assert!((ellipse_rect_area(1.0, 1.0, &rect(-h, h, -h, h)) - 2.0).abs() < 1e-14);
        // Circular segment beyond x = 0.5: acos(0.5) − 0.5·√0.75.
        let seg = (0.5f64).acos() - 0.5 * 0.75f64.sqrt();
        assert!((ellipse_rect_area(1.0, 1.0, &rect(0.5, 3.0, -3.0, 3.0)) - seg).abs() < 1e-14);
        assert_eq!(ellipse_rect_area(1.0, 1.0, &rect(1.0, 3.0, -3.0, 3.0)), 0.0);
    }

    #[test]
    fn disk_rect_matches_a_fine_polygon() {
        let n = 20000;
        let poly: Vec<DVec2> = (0..n)
            .map(|k| DVec2::from_angle(2.0 * PI * k as f64 / n as f64))
            .collect();
        let scale = polygon_area(&poly) / PI;
        // A squeezed disk is the scaled disk.
        let e = ellipse_rect_area(0.5, 1.0, &rect(-0.15, 0.45, 0.2, 0.7));
        let squeezed: Vec<DVec2> = poly.iter().map(|p| DVec2::new(0.5 * p.x, p.y)).collect();
        let pe = convex_polygon_rect_area(&squeezed, &rect(-0.15, 0.45, 0.2, 0.7));
        assert!((e * scale - pe).abs() < 1e-7, "{e} vs {pe}");
        for r in [
            rect(-0.3, 0.9, 0.2, 0.7),
            rect(-1.2, -0.1, -0.95, 0.4),
            rect(0.6, 0.8, -0.7, 0.7),
        ] {
            let d = ellipse_rect_area(1.0, 1.0, &r);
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
