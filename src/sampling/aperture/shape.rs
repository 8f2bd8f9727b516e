//! Aperture shapes: area, containment, uniform pdf, bounds and exact area within a rectangle.

use crate::geometry::{Rect, disk_rect_area};
use glam::DVec2;

/// An axis-aligned box in the lens plane (the shared [`crate::geometry::Rect`]).
pub(crate) type Aabb2 = crate::geometry::Rect;

/// Slack allowed by `contains` (in circumradius units) so that points a sampler puts exactly on
/// the boundary are not rejected because of one rounding step.
pub(crate) const CONTAINS_TOLERANCE: f64 = 1e-12;

/// A planar aperture shape of unit circumradius (before scaling and squeeze).
pub trait ApertureShape: Send + Sync + std::fmt::Debug {
    /// Area of the shape, in units of circumradius².
    fn area(&self) -> f64;
    /// Whether `p` lies in the closed shape (up to `CONTAINS_TOLERANCE`).
    fn contains(&self, p: DVec2) -> bool;
    /// Uniform density over the shape: `1/area` inside, 0 outside.
    fn pdf(&self, p: DVec2) -> f64 {
        if self.contains(p) {
            1.0 / self.area()
        } else {
            0.0
        }
    }
    /// Tight axis-aligned bounds.
    fn bounds(&self) -> Aabb2;
    /// Exact area of the shape ∩ `rect` (closed form, no sampling). The χ² harness integrates the
    /// uniform pdf over each histogram cell with it.
    fn area_in_rect(&self, rect: &Rect) -> f64;
    /// Short name for reports (`circle`, `polygon`, ...).
    fn name(&self) -> &'static str {
        "shape"
    }
}

// The χ² harness (below sampling) tests samples against any aperture shape's uniform density.
impl<S: ApertureShape + ?Sized> crate::stats::chi2::UniformRegion for S {
    fn area(&self) -> f64 {
        ApertureShape::area(self)
    }
    fn contains(&self, p: DVec2) -> bool {
        ApertureShape::contains(self, p)
    }
    fn bounds(&self) -> Rect {
        ApertureShape::bounds(self)
    }
    fn area_in_rect(&self, rect: &Rect) -> f64 {
        ApertureShape::area_in_rect(self, rect)
    }
}

/// The unit disk.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Circle;

impl ApertureShape for Circle {
    fn area(&self) -> f64 {
        std::f64::consts::PI
    }
    fn contains(&self, p: DVec2) -> bool {
        p.length_squared() <= 1.0 + 2.0 * CONTAINS_TOLERANCE
    }
    fn bounds(&self) -> Aabb2 {
        Aabb2 {
            min: DVec2::splat(-1.0),
            max: DVec2::splat(1.0),
        }
    }
    fn area_in_rect(&self, rect: &Rect) -> f64 {
        disk_rect_area(DVec2::ZERO, 1.0, rect)
    }
    fn name(&self) -> &'static str {
        "circle"
    }
}
