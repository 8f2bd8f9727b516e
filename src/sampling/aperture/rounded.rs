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
pub(crate) const MIN_ROUNDNESS: f64 = 0.01;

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
/// Sample it exactly with `RoundedFanSampler` (one pair in, one point out), or with
/// [`super::RejectionSampler`] (it lies in the unit disk).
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

    fn name(&self) -> &'static str {
        "rounded polygon"
    }
}

/// Exact one-pair sampler of a [`RoundedPolygon`] (roundness > 0): a fan of curved sectors.
///
/// Sector `k` is the region swept from the origin by arc `k`, parametrised by its angle `ψ` about
/// its centre `c`: `q(ψ) = c + R(cos ψ, sin ψ)`, `ψ ∈ [ψ_a, ψ_a + 2α]`. The swept area is
/// `S(ψ) = ½[R²(ψ − ψ_a) + R(c.x(sin ψ − sin ψ_a) − c.y(cos ψ − cos ψ_a))]` (from `dA = ½ q × dq`;
/// evaluated as triangle + segment, `½ q(ψ_a) × q(ψ) + ½R²(Δ − sin Δ)`, to avoid cancellation).
/// `u1` picks sector `k = ⌊n·u1⌋` (all sectors have area `A/n`) and `u' = n·u1 − k`; `ψ` solves
/// `S(ψ) = u'·S(ψ_a + 2α)` (a Kepler-type equation; `S' = ½R(R + c·e(ψ)) ≥ ½R(a + s) > 0`, so
/// safeguarded Newton converges to machine precision); the point is `sqrt(u2)·q(ψ)`. For a region
/// star-shaped about the origin this radial warp is area-preserving, so the map is uniform.
/// Inverse: `q` is where the ray through `p` meets arc `k`, `u2 = |p|²/|q|²`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RoundedFanSampler {
    shape: RoundedPolygon,
}

impl RoundedFanSampler {
    /// Exact sampler of `shape`; `None` if its roundness is 0 (use the polygon's fan sampler).
    #[must_use]
    pub(crate) fn new(shape: RoundedPolygon) -> Option<Self> {
        shape.arc.map(|_| Self { shape })
    }

    /// The shape.
    #[must_use]
    pub(crate) fn shape(&self) -> &RoundedPolygon {
        &self.shape
    }

    fn arc(&self) -> Arc {
        self.shape.arc.expect("constructed with an arc")
    }

    fn blades(&self) -> f64 {
        f64::from(self.shape.polygon.blades())
    }

    /// Centre, start angle ψ_a and half-angle α of arc `k`.
    fn arc_frame(&self, k: usize) -> (DVec2, f64, f64) {
        let c = self.arc();
        let normal = self.shape.edge_normal(k);
        let alpha = (c.half_chord / c.radius).min(1.0).asin();
        (
            normal * (c.apothem + c.sagitta - c.radius),
            normal.to_angle() - alpha,
            alpha,
        )
    }

    /// `S(ψ)` written as triangle `(0, q(ψ_a), q(ψ))` plus the circular segment `½R²(Δ − sin Δ)`,
    /// which avoids the cancellation of the two large terms of the direct form when `R ≫ 1`.
    fn swept(&self, centre: DVec2, psi_a: f64, psi: f64) -> f64 {
        let r = self.arc().radius;
        let q_a = centre + r * DVec2::from_angle(psi_a);
        let q = centre + r * DVec2::from_angle(psi);
        0.5 * q_a.perp_dot(q) + 0.5 * r * r * delta_minus_sin(psi - psi_a)
    }

    fn solve_psi(&self, centre: DVec2, psi_a: f64, alpha: f64, fraction: f64) -> f64 {
        let r = self.arc().radius;
        let psi_b = psi_a + 2.0 * alpha;
        let target = fraction * self.swept(centre, psi_a, psi_b);
        let (mut lo, mut hi) = (psi_a, psi_b);
        let mut psi = psi_a + fraction * 2.0 * alpha;
        for _ in 0..60 {
            let f = self.swept(centre, psi_a, psi) - target;
            if f > 0.0 {
                hi = psi;
            } else {
                lo = psi;
            }
            let slope = 0.5 * r * (r + centre.dot(DVec2::from_angle(psi)));
            let mut next = psi - f / slope;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - psi).abs() <= 1e-15 * (1.0 + psi.abs()) {
                return next;
            }
            psi = next;
        }
        psi
    }
}

/// `Δ − sin Δ`, by its Taylor series for small `Δ` (where the difference would cancel).
fn delta_minus_sin(d: f64) -> f64 {
    if d.abs() < 0.1 {
        let d2 = d * d;
        d * d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0)))
    } else {
        d - d.sin()
    }
}

impl super::ApertureSampler for RoundedFanSampler {
    fn name(&self) -> &'static str {
        "fan"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next_uniform())
            .expect("the rounded fan map is total")
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let n = self.blades();
        let k = ((u.x * n).floor()).clamp(0.0, n - 1.0);
        let fraction = (u.x * n - k).clamp(0.0, 1.0);
        let (centre, psi_a, alpha) = self.arc_frame(k as usize);
        let psi = self.solve_psi(centre, psi_a, alpha, fraction);
        let q = centre + self.arc().radius * DVec2::from_angle(psi);
        Some(u.y.sqrt() * q)
    }
    fn invert(&self, p: DVec2) -> Option<DVec2> {
        if !self.shape.contains(p) {
            return None;
        }
        let len = p.length();
        if len == 0.0 {
            return Some(DVec2::ZERO);
        }
        let n = self.blades();
        let step = std::f64::consts::TAU / n;
        let phi =
            (p.to_angle() - self.shape.polygon.rotation_rad()).rem_euclid(std::f64::consts::TAU);
        let k = (phi / step).floor().clamp(0.0, n - 1.0);
        let (centre, psi_a, alpha) = self.arc_frame(k as usize);
        let d = p / len;
        let r = self.arc().radius;
        let dc = d.dot(centre);
        let t = dc + (dc * dc - centre.length_squared() + r * r).max(0.0).sqrt();
        let q = t * d;
        // Unwrap ψ into the arc's range.
        let mid = psi_a + alpha;
        let psi = mid + ((q - centre).to_angle() - mid + PI).rem_euclid(std::f64::consts::TAU) - PI;
        let total = self.swept(centre, psi_a, psi_a + 2.0 * alpha);
        let fraction = (self.swept(centre, psi_a, psi) / total).clamp(0.0, 1.0);
        Some(DVec2::new(
            (k + fraction) / n,
            (len * len / (t * t)).clamp(0.0, 1.0),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::aperture::ApertureSampler;

    #[test]
    fn rounded_fan_maps_inside_and_inverts() {
        for (n, roundness) in [(3, 0.3), (6, 0.5), (7, 1.0), (12, 0.01)] {
            let shape = RoundedPolygon::new(n, 0.37, roundness).unwrap();
            let s = RoundedFanSampler::new(shape.clone()).unwrap();
            // Sector areas add up to the shape's area.
            let (c, psi_a, alpha) = s.arc_frame(0);
            let sector = s.swept(c, psi_a, psi_a + 2.0 * alpha);
            assert!(
                (sector * f64::from(n) - shape.area()).abs() < 1e-13,
                "n={n}"
            );
            for i in 1..40 {
                for j in 1..40 {
                    let u = DVec2::new(i as f64 / 40.0 + 1e-4, j as f64 / 40.0);
                    let p = s.map(u).unwrap();
                    assert!(shape.contains(p), "{u} -> {p}");
                    let back = s.invert(p).unwrap();
                    assert!((back - u).length() < 1e-9, "n={n}: {u} -> {p} -> {back}");
                }
            }
        }
        assert!(RoundedFanSampler::new(RoundedPolygon::new(6, 0.0, 0.0).unwrap()).is_none());
    }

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
            let sum: f64 = s
                .bounds()
                .grid_cells(15)
                .map(|cell| s.area_in_rect(&cell))
                .sum();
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
