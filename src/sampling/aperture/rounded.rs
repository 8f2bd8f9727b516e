//! A regular iris with rounded blades: each edge replaced by a circular arc through its two
//! vertices, bulging outwards, blended from the polygon (roundness 0) to its circumcircle
//! (roundness 1).

use super::error::{ApertureError, MAX_BLADES};
use super::polygon::RegularPolygon;
use super::shape::{Aabb2, ApertureShape, CONTAINS_TOLERANCE};
use crate::geometry::{
    HalfPlane, Rect, clip_convex_by_half_plane, convex_polygon_rect_area, disk_convex_polygon_area,
};
use glam::DVec2;
use std::f64::consts::PI;

/// Smallest non-zero roundness accepted (below it the arc radius exceeds ~100 circumradii and
/// the exact area formulas lose digits).
pub const MIN_ROUNDNESS: f64 = 0.01;

/// A regular `n`-bladed iris whose edges are circular arcs (unit circumradius).
///
/// Edge `k` (between vertices `k` and `k+1`, half-chord `h = sin(π/n)`, apothem `a = cos(π/n)`)
/// becomes the arc of sagitta `s = roundness·(1 − a)`, radius `R = (h² + s²)/(2s)`, centred on
/// the edge's inward normal at distance `a + s − R` from the origin. Roundness 1 gives the unit
/// disk (`R = 1`, centre 0). The shape is the polygon plus `n` circular segments of half-angle
/// `α = asin(h/R)`:
///
/// `A = (n/2)·sin(2π/n) + n·R²·(α − sin α cos α)`, density `1/A` inside.
///
/// Sample it with [`super::RejectionSampler`] (it lies in the unit disk); there is no exact
/// one-pair map here (the segment's area law has no closed-form inverse).
#[derive(Debug, Clone, PartialEq)]
pub struct RoundedPolygon {
    polygon: RegularPolygon,
    roundness: f64,
    /// `None` when roundness is 0 (straight edges).
    arc: Option<Arc>,
    area: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Arc {
    sagitta: f64,
    radius: f64,
    half_chord: f64,
    apothem: f64,
}

impl RoundedPolygon {
    /// `blades ∈ [3, 1024]`, finite `rotation_rad` (vertex 0 at that angle), `roundness` = 0 or in
    /// `[MIN_ROUNDNESS, 1]`.
    pub fn new(blades: u32, rotation_rad: f64, roundness: f64) -> Result<Self, ApertureError> {
        if !(3..=MAX_BLADES).contains(&blades) {
            return Err(ApertureError::BadBladeCount(blades));
        }
        if !(roundness == 0.0 || (MIN_ROUNDNESS..=1.0).contains(&roundness)) {
            return Err(ApertureError::BadRoundness(roundness));
        }
        let polygon = RegularPolygon::new(blades, rotation_rad)?;
        let n = f64::from(blades);
        let (half_chord, apothem) = ((PI / n).sin(), (PI / n).cos());
        let arc = (roundness > 0.0).then(|| {
            let sagitta = roundness * (1.0 - apothem);
            Arc {
                sagitta,
                radius: (half_chord * half_chord + sagitta * sagitta) / (2.0 * sagitta),
                half_chord,
                apothem,
            }
        });
        let segments = arc.map_or(0.0, |c| {
            let alpha = (c.half_chord / c.radius).min(1.0).asin();
            n * c.radius * c.radius * (alpha - alpha.sin() * alpha.cos())
        });
        Ok(Self {
            area: polygon.area() + segments,
            polygon,
            roundness,
            arc,
        })
    }

    /// Roundness in `{0} ∪ [0.01, 1]`.
    #[must_use]
    pub fn roundness(&self) -> f64 {
        self.roundness
    }

    /// The underlying sharp polygon.
    #[must_use]
    pub fn polygon(&self) -> &RegularPolygon {
        &self.polygon
    }

    /// Outward unit normal of edge `k`.
    fn edge_normal(&self, k: usize) -> DVec2 {
        let (a, b) = self.polygon.polygon().edge(k);
        (a + b).normalize()
    }
}

impl ApertureShape for RoundedPolygon {
    fn area(&self) -> f64 {
        self.area
    }

    /// Inside every edge's half-plane, or beyond edge `k` but under its arc: with `d` the height
    /// above the chord and `t` the offset along it, `d ≤ (h² − t²)/(sqrt(R² − t²) + R − s)` (the
    /// arc height, in a form that stays accurate for large `R`).
    fn contains(&self, p: DVec2) -> bool {
        let Some(c) = self.arc else {
            return self.polygon.contains(p);
        };
        (0..self.polygon.polygon().len()).all(|k| {
            let n = self.edge_normal(k);
            let d = p.dot(n) - c.apothem;
            if d <= CONTAINS_TOLERANCE {
                return true;
            }
            let t = p.perp_dot(n).abs();
            if t > c.half_chord {
                return false;
            }
            let height = (c.half_chord * c.half_chord - t * t)
                / ((c.radius * c.radius - t * t).sqrt() + c.radius - c.sagitta);
            d <= height + CONTAINS_TOLERANCE
        })
    }

    fn bounds(&self) -> Aabb2 {
        if self.arc.is_none() {
            return self.polygon.bounds();
        }
        // Per arc: its endpoints, plus each axis-extreme point of its circle that lies within the
        // arc's angular range.
        let mut min = DVec2::INFINITY;
        let mut max = DVec2::NEG_INFINITY;
        let c = self.arc.expect("checked");
        for k in 0..self.polygon.polygon().len() {
            let n = self.edge_normal(k);
            let centre = n * (c.apothem + c.sagitta - c.radius);
            let (a, b) = self.polygon.polygon().edge(k);
            for v in [a, b] {
                min = min.min(v);
                max = max.max(v);
            }
            let (phi_a, phi_b) = ((a - centre).to_angle(), (b - centre).to_angle());
            let span = (phi_b - phi_a).rem_euclid(std::f64::consts::TAU);
            for axis_angle in [0.0, PI / 2.0, PI, 1.5 * PI] {
                if (axis_angle - phi_a).rem_euclid(std::f64::consts::TAU) <= span {
                    let q = centre + c.radius * DVec2::from_angle(axis_angle);
                    min = min.min(q);
                    max = max.max(q);
                }
            }
        }
        Aabb2::new(min, max)
    }

    /// Polygon ∩ rect (clipping) plus, per edge, disk_k ∩ (rect ∩ the half-plane beyond edge k)
    /// (edge-wise disk–triangle decomposition). Segments are disjoint from the polygon and from
    /// each other, so the sum is exact.
    fn area_in_rect(&self, rect: &Rect) -> f64 {
        let sharp = convex_polygon_rect_area(self.polygon.polygon().vertices(), rect);
        let Some(c) = self.arc else { return sharp };
        let corners = rect.corners();
        let segments: f64 = (0..self.polygon.polygon().len())
            .map(|k| {
                let n = self.edge_normal(k);
                let beyond = HalfPlane {
                    normal: -n,
                    offset: -c.apothem,
                };
                let piece = clip_convex_by_half_plane(&corners, &beyond);
                let centre = n * (c.apothem + c.sagitta - c.radius);
                disk_convex_polygon_area(centre, c.radius, &piece)
            })
            .sum();
        sharp + segments
    }

    fn kind(&self) -> &'static str {
        "rounded polygon"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roundness_blends_polygon_to_circle() {
        let sharp = RoundedPolygon::new(6, 0.2, 0.0).unwrap();
        assert!((sharp.area() - RegularPolygon::analytic_area(6)).abs() < 1e-15);
        let disk = RoundedPolygon::new(6, 0.2, 1.0).unwrap();
        assert!((disk.area() - PI).abs() < 1e-13, "{}", disk.area());
        let mid = RoundedPolygon::new(6, 0.2, 0.5).unwrap();
        assert!(mid.area() > sharp.area() && mid.area() < PI);
        // The disk version contains points just inside the unit circle between vertices.
        let between = DVec2::from_angle(0.2 + PI / 6.0) * (1.0 - 1e-9);
        assert!(disk.contains(between) && !sharp.contains(between));
        assert_eq!(
            RoundedPolygon::new(6, 0.0, 0.001),
            Err(ApertureError::BadRoundness(0.001))
        );
        assert!(RoundedPolygon::new(6, 0.0, f64::NAN).is_err());
    }

    #[test]
    fn cell_areas_partition_and_match_area() {
        for (n, r) in [(3, 0.3), (5, 0.01), (6, 0.5), (9, 1.0), (12, 0.8)] {
            let s = RoundedPolygon::new(n, 0.1, r).unwrap();
            let b = s.bounds();
            let m = 15;
            let size = (b.max - b.min) / m as f64;
            let mut sum = 0.0;
            for j in 0..m {
                for i in 0..m {
                    let lo = b.min + DVec2::new(i as f64, j as f64) * size;
                    sum += s.area_in_rect(&Rect::new(lo, lo + size));
                }
            }
            assert!(
                (sum - s.area()).abs() < 1e-11,
                "n={n} r={r}: {sum} vs {}",
                s.area()
            );
            assert!((s.area_in_rect(&Rect::centered_square(2.0)) - s.area()).abs() < 1e-12);
        }
    }

    #[test]
    fn midpoint_quadrature_matches_area_and_bounds_are_tight() {
        let s = RoundedPolygon::new(5, 0.3, 0.6).unwrap();
        let b = s.bounds();
        let m = 800;
        let h = (b.max - b.min) / m as f64;
        let mut inside = 0usize;
        let mut hull_min = DVec2::INFINITY;
        let mut hull_max = DVec2::NEG_INFINITY;
        for j in 0..m {
            for i in 0..m {
                let p = b.min + (DVec2::new(i as f64, j as f64) + 0.5) * h;
                if s.contains(p) {
                    inside += 1;
                    hull_min = hull_min.min(p);
                    hull_max = hull_max.max(p);
                }
            }
        }
        let quad = inside as f64 * h.x * h.y;
        assert!((quad - s.area()).abs() < 5e-3, "{quad} vs {}", s.area());
        assert!((hull_min - b.min).abs().max_element() < 2.0 * h.max_element());
        assert!((hull_max - b.max).abs().max_element() < 2.0 * h.max_element());
    }
}
