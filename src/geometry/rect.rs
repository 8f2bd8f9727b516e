//! Axis-aligned rectangles.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A closed axis-aligned rectangle `[min.x, max.x] × [min.y, max.y]`.
///
/// A rectangle with `min > max` on either axis is empty (area 0); constructors do not reorder.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rect {
    /// Lower-left corner (smallest x and y).
    pub min: DVec2,
    /// Upper-right corner (largest x and y).
    pub max: DVec2,
}

impl Rect {
    /// The rectangle with corners `min` and `max`.
    #[must_use]
    pub const fn new(min: DVec2, max: DVec2) -> Self {
        Self { min, max }
    }

    /// The square `[-half, half]²`.
    #[must_use]
    pub fn centered_square(half: f64) -> Self {
        Self::new(DVec2::splat(-half), DVec2::splat(half))
    }

    /// Side lengths, clamped at zero for empty rectangles.
    #[must_use]
    pub fn size(&self) -> DVec2 {
        (self.max - self.min).max(DVec2::ZERO)
    }

    /// Area (0 if empty).
    #[must_use]
    pub fn area(&self) -> f64 {
        let s = self.size();
        s.x * s.y
    }

    /// Whether the rectangle has zero area.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !(self.max.x > self.min.x && self.max.y > self.min.y)
    }

    /// Whether `p` lies in the closed rectangle.
    #[must_use]
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Intersection with another rectangle (possibly empty).
    #[must_use]
    pub fn intersect(&self, other: &Rect) -> Rect {
        Rect::new(self.min.max(other.min), self.max.min(other.max))
    }

    /// Corners in counter-clockwise order starting at `min`.
    #[must_use]
    pub fn corners(&self) -> [DVec2; 4] {
        [
            self.min,
            DVec2::new(self.max.x, self.min.y),
            self.max,
            DVec2::new(self.min.x, self.max.y),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_and_emptiness() {
        let r = Rect::new(DVec2::new(-1.0, 0.0), DVec2::new(2.0, 0.5));
        assert_eq!(r.area(), 1.5);
        assert!(!r.is_empty());
        let e = Rect::new(DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0));
        assert_eq!(e.area(), 0.0);
        assert!(e.is_empty());
        assert!(r.contains(DVec2::new(2.0, 0.5)));
        assert!(!r.contains(DVec2::new(2.0001, 0.5)));
    }
}
