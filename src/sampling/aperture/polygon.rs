//! Polygonal apertures: any convex polygon, and the regular n-bladed iris.

use super::error::{ApertureError, MAX_BLADES, MAX_ROTATION_DEG};
use super::shape::{Aabb2, ApertureShape, CONTAINS_TOLERANCE};
use crate::geometry::{Rect, convex_polygon_rect_area, polygon_signed_area};
use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// A strictly convex polygon, counter-clockwise, scaled to unit circumradius about the origin.
///
/// Uniform density `p(x) = 1/A` inside, with `A` the shoelace area.
///
/// [`ConvexPolygon::new`] accepts vertices in either orientation (clockwise input is reversed),
/// then scales them about the origin (the optical axis; the polygon is not re-centred) so that the
/// farthest vertex lies at distance 1. The origin need not be inside the polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<DVec2>,
    area: f64,
    bounds: Aabb2,
}

impl ConvexPolygon {
    /// Validate and normalise a convex polygon.
    ///
    /// Errors: fewer than 3 vertices, a non-finite coordinate, zero area, a reflex or straight
    /// vertex, or a boundary that winds more than once.
    // Negated comparisons on purpose: NaN must fail the check.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn new(vertices: &[DVec2]) -> Result<Self, ApertureError> {
        if vertices.len() < 3 {
            return Err(ApertureError::TooFewVertices(vertices.len()));
        }
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(ApertureError::NonFiniteVertex(i));
        }
        let scale = vertices.iter().map(|v| v.length()).fold(0.0, f64::max);
        if !(scale > 0.0) {
            return Err(ApertureError::ZeroArea);
        }
        let mut v: Vec<DVec2> = vertices.iter().map(|&p| p / scale).collect();
        let signed = polygon_signed_area(&v);
        if !(signed.abs() > 1e-12) {
            return Err(ApertureError::ZeroArea);
        }
        if signed < 0.0 {
            v.reverse();
        }
        check_strictly_convex(&v)?;
        Ok(Self::from_ccw_unchecked(v))
    }

    /// Build from vertices already known to be strictly convex, CCW and of unit circumradius.
    fn from_ccw_unchecked(vertices: Vec<DVec2>) -> Self {
        let area = polygon_signed_area(&vertices);
        let min = vertices.iter().fold(DVec2::INFINITY, |m, &p| m.min(p));
        let max = vertices.iter().fold(DVec2::NEG_INFINITY, |m, &p| m.max(p));
        Self {
            vertices,
            area,
            bounds: Aabb2 { min, max },
        }
    }

    /// Vertices, counter-clockwise, unit circumradius.
    #[must_use]
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Number of vertices.
    #[must_use]
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Always false: a valid polygon has at least 3 vertices.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Edge `k` as `(start, end)`.
    #[must_use]
    pub fn edge(&self, k: usize) -> (DVec2, DVec2) {
        let n = self.vertices.len();
        (self.vertices[k % n], self.vertices[(k + 1) % n])
    }
}

/// Every turn strictly left (relative tolerance) and total turning exactly 2π.
// Negated comparisons on purpose: NaN must fail the check.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn check_strictly_convex(v: &[DVec2]) -> Result<(), ApertureError> {
    let n = v.len();
    let mut winding = 0.0;
    for k in 0..n {
        let e0 = v[(k + 1) % n] - v[k];
        let e1 = v[(k + 2) % n] - v[(k + 1) % n];
        let cross = e0.perp_dot(e1);
        if !(cross > 1e-12 * e0.length() * e1.length()) {
            return Err(ApertureError::NotConvex((k + 1) % n));
        }
        winding += cross.atan2(e0.dot(e1));
    }
    if (winding - TAU).abs() > 1e-6 {
        return Err(ApertureError::SelfIntersecting);
    }
    Ok(())
}

impl ApertureShape for ConvexPolygon {
    fn area(&self) -> f64 {
        self.area
    }
    fn contains(&self, p: DVec2) -> bool {
        (0..self.vertices.len()).all(|k| {
            let (a, b) = self.edge(k);
            let e = b - a;
            e.perp_dot(p - a) >= -CONTAINS_TOLERANCE * e.length()
        })
    }
    fn bounds(&self) -> Aabb2 {
        self.bounds
    }
    fn area_in_rect(&self, rect: &Rect) -> f64 {
        convex_polygon_rect_area(&self.vertices, rect)
    }
    fn name(&self) -> &'static str {
        "convex polygon"
    }
}

/// A regular `n`-bladed iris of unit circumradius.
///
/// Vertex `k` lies at angle `rotation + 2πk/n`, so at rotation 0 vertex 0 is on `+x`.
/// Area `A = (n/2)·sin(2π/n)`; density `1/A` inside.
///
/// **Cycles convention.** Cycles' `regular_polygon_sample` builds corner `k`'s triangle with
/// vertices at `bladesrotation + (2k ± 1)π/n`, i.e. at `bladesrotation = 0` an *edge midpoint* is
/// on `+x`. Hence camsim `rotation = cycles_bladesrotation + π/n`
/// ([`RegularPolygon::from_cycles`], [`RegularPolygon::cycles_blades_rotation_rad`]).
/// Blender passes `camera.dof.aperture_rotation` to `bladesrotation` unchanged.
#[derive(Debug, Clone, PartialEq)]
pub struct RegularPolygon {
    blades: u32,
    rotation_rad: f64,
    polygon: ConvexPolygon,
}

impl RegularPolygon {
    /// An `n`-bladed iris, `3 ≤ blades ≤ MAX_BLADES`, rotated by `rotation_rad` (finite,
    /// counter-clockwise, radians, magnitude ≤ 1e6° in radians: beyond it the blade angles
    /// `rotation + 2π·k/n` round together).
    pub fn new(blades: u32, rotation_rad: f64) -> Result<Self, ApertureError> {
        if !(3..=MAX_BLADES).contains(&blades) {
            return Err(ApertureError::BadBladeCount(blades));
        }
        if !rotation_rad.is_finite() {
            return Err(ApertureError::NonFiniteRotation(rotation_rad));
        }
        if rotation_rad.abs() > MAX_ROTATION_DEG.to_radians() {
            return Err(ApertureError::RotationOutOfRange(rotation_rad.to_degrees()));
        }
        let vertices = (0..blades)
            .map(|k| {
                let a = rotation_rad + TAU * f64::from(k) / f64::from(blades);
                DVec2::new(a.cos(), a.sin())
            })
            .collect();
        Ok(Self {
            blades,
            rotation_rad,
            polygon: ConvexPolygon::from_ccw_unchecked(vertices),
        })
    }

    /// The iris Cycles samples for `blades` and `bladesrotation` (radians).
    pub fn from_cycles(
        blades: u32,
        cycles_blades_rotation_rad: f64,
    ) -> Result<Self, ApertureError> {
        if !(3..=MAX_BLADES).contains(&blades) {
            return Err(ApertureError::BadBladeCount(blades));
        }
        Self::new(blades, cycles_blades_rotation_rad + PI / f64::from(blades))
    }

    /// Number of blades `n`.
    #[must_use]
    pub fn blades(&self) -> u32 {
        self.blades
    }

    /// Rotation of vertex 0 from `+x`, radians.
    #[must_use]
    pub(crate) fn rotation_rad(&self) -> f64 {
        self.rotation_rad
    }

    /// The equivalent Cycles `bladesrotation`: `rotation − π/n`.
    #[must_use]
    pub fn cycles_blades_rotation_rad(&self) -> f64 {
        self.rotation_rad - PI / f64::from(self.blades)
    }

    /// Closed-form area `(n/2)·sin(2π/n)`.
    #[must_use]
    pub(crate) fn analytic_area(blades: u32) -> f64 {
        let n = f64::from(blades);
        0.5 * n * (TAU / n).sin()
    }

    /// Acceptance rate of rejection sampling from the circumscribed unit disk:
    /// `A/π = (n/2π)·sin(2π/n)`.
    #[must_use]
    pub fn rejection_acceptance_rate(blades: u32) -> f64 {
        Self::analytic_area(blades) / PI
    }

    /// The polygon.
    #[must_use]
    pub fn polygon(&self) -> &ConvexPolygon {
        &self.polygon
    }
}

impl ApertureShape for RegularPolygon {
    fn area(&self) -> f64 {
        self.polygon.area()
    }
    fn contains(&self, p: DVec2) -> bool {
        self.polygon.contains(p)
    }
    fn bounds(&self) -> Aabb2 {
        self.polygon.bounds()
    }
    fn area_in_rect(&self, rect: &Rect) -> f64 {
        self.polygon.area_in_rect(rect)
    }
    fn name(&self) -> &'static str {
        "regular polygon"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_area_matches_closed_form() {
        for n in 3..=12 {
            let p = RegularPolygon::new(n, 0.2).unwrap();
            assert!((p.area() - RegularPolygon::analytic_area(n)).abs() < 1e-14);
        }
        assert!(
            (RegularPolygon::rejection_acceptance_rate(6) - 3.0 * 3f64.sqrt() / (2.0 * PI)).abs()
                < 1e-15
        );
    }

    #[test]
    fn vertex_zero_on_plus_x_and_cycles_edge_midpoint() {
        let p = RegularPolygon::new(5, 0.0).unwrap();
        assert!((p.polygon().vertices()[0] - DVec2::X).length() < 1e-15);
        // Cycles rotation 0: the edge between vertices at ±π/n has its midpoint on +x.
        let c = RegularPolygon::from_cycles(5, 0.0).unwrap();
        let v = c.polygon().vertices();
        let mid = 0.5 * (v[0] + v[4]);
        assert!(mid.y.abs() < 1e-15 && mid.x > 0.0, "{mid}");
        assert!(c.cycles_blades_rotation_rad().abs() < 1e-15);
    }

    #[test]
    fn convex_polygon_validation() {
        let tri = [
            DVec2::new(2.0, 0.0),
            DVec2::new(0.0, 2.0),
            DVec2::new(-2.0, -2.0),
        ];
        let p = ConvexPolygon::new(&tri).unwrap();
        let max_r = p.vertices().iter().map(|v| v.length()).fold(0.0, f64::max);
        assert!((max_r - 1.0).abs() < 1e-15);
        let mut cw = tri;
        cw.reverse();
        assert_eq!(ConvexPolygon::new(&cw).unwrap().area(), p.area());
        assert_eq!(
            ConvexPolygon::new(&tri[..2]),
            Err(ApertureError::TooFewVertices(2))
        );
        let nan = [DVec2::ZERO, DVec2::new(f64::NAN, 0.0), DVec2::Y];
        assert_eq!(
            ConvexPolygon::new(&nan),
            Err(ApertureError::NonFiniteVertex(1))
        );
        let line = [DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0)];
        assert_eq!(ConvexPolygon::new(&line), Err(ApertureError::ZeroArea));
        let dart = [
            DVec2::new(-1.0, -1.0),
            DVec2::new(0.0, -0.2),
            DVec2::new(1.0, -1.0),
            DVec2::Y,
        ];
        assert!(matches!(
            ConvexPolygon::new(&dart),
            Err(ApertureError::NotConvex(_))
        ));
        assert_eq!(
            RegularPolygon::new(2, 0.0),
            Err(ApertureError::BadBladeCount(2))
        );
        assert!(matches!(
            RegularPolygon::new(6, f64::INFINITY),
            Err(ApertureError::NonFiniteRotation(_))
        ));
        // At 1e306 rad every blade angle rounds to one value: a point, not a polygon.
        assert!(matches!(
            RegularPolygon::new(6, 1e306),
            Err(ApertureError::RotationOutOfRange(_))
        ));
    }
}
