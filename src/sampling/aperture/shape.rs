//! Aperture shapes: area, containment, uniform pdf and bounds.

use glam::DVec2;

/// An axis-aligned box in the lens plane (the shared [`crate::geometry::Rect`]).
pub type Aabb2 = crate::geometry::Rect;

/// A planar aperture shape of unit circumradius (before scaling).
pub trait ApertureShape: Send + Sync + std::fmt::Debug {
    /// Area of the shape, in units of circumradius².
    fn area(&self) -> f64;
    /// Whether `p` lies in the closed shape.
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
}

/// The unit disk.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Circle;

impl ApertureShape for Circle {
    fn area(&self) -> f64 {
        std::f64::consts::PI
    }
    fn contains(&self, p: DVec2) -> bool {
        p.length_squared() <= 1.0
    }
    fn bounds(&self) -> Aabb2 {
        Aabb2 {
            min: DVec2::splat(-1.0),
            max: DVec2::splat(1.0),
        }
    }
}
