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
    pub(crate) fn centered_square(half: f64) -> Self {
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

    /// The smallest rectangle holding both `a` and `b`, whichever corners they are.
    #[must_use]
    pub fn from_corners(a: DVec2, b: DVec2) -> Self {
        Self::new(a.min(b), a.max(b))
    }

    /// The smallest rectangle holding every point (empty, `min = +∞`, for no points).
    #[must_use]
    pub fn bounding(points: &[DVec2]) -> Self {
        points
            .iter()
            .fold(Self::new(DVec2::INFINITY, DVec2::NEG_INFINITY), |r, &p| {
                Self::new(r.min.min(p), r.max.max(p))
            })
    }

    /// Centre `(min + max) / 2`.
    #[must_use]
    pub fn center(&self) -> DVec2 {
        0.5 * (self.min + self.max)
    }

    /// The rectangle moved by `offset`.
    #[must_use]
    pub(crate) fn translated(&self, offset: DVec2) -> Rect {
        Rect::new(self.min + offset, self.max + offset)
    }

    /// The rectangle with both corners multiplied by `s` (componentwise); a negative factor
    /// reorders the corners, so the result is never spuriously empty.
    #[must_use]
    pub fn scaled(&self, s: DVec2) -> Rect {
        Rect::from_corners(self.min * s, self.max * s)
    }

    /// Cell `(i, j)` of the `res × res` grid over this rectangle: column `i` along x and row `j`
    /// along y, both from `min`, each in `0..res`. Neighbouring cells share their edges exactly and
    /// the last ones end at `max`, so the cells tile the rectangle without gaps or overlaps.
    #[must_use]
    pub(crate) fn grid_cell(&self, res: usize, i: usize, j: usize) -> Rect {
        let size = self.max - self.min;
        let edge = |k: usize, axis: usize| {
            if k == res {
                self.max[axis]
            } else {
                self.min[axis] + size[axis] * (k as f64 / res as f64)
            }
        };
        Rect::new(
            DVec2::new(edge(i, 0), edge(j, 1)),
            DVec2::new(edge(i + 1, 0), edge(j + 1, 1)),
        )
    }

    /// Every cell of the `res × res` grid ([`Self::grid_cell`]), row by row: `j` outer, `i` inner.
    pub(crate) fn grid_cells(&self, res: usize) -> impl Iterator<Item = Rect> + '_ {
        (0..res).flat_map(move |j| (0..res).map(move |i| self.grid_cell(res, i, j)))
    }

    /// The lower and upper edge along `axis` (0 = x, 1 = y).
    #[must_use]
    pub fn edges(&self, axis: usize) -> [f64; 2] {
        [self.min[axis], self.max[axis]]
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

/// `a \ b` as at most four disjoint rectangles, pushed onto `out` (nothing for an empty `a`).
///
/// The bands below and above `a ∩ b` span `a`'s full width; the left and right pieces fill the
/// middle band. Exact: the pieces' edges are `a`'s and `b`'s own coordinates, so the areas sum to
/// `area(a) − area(a ∩ b)` up to one rounding per piece (`papers/layered-oracle.md` §2).
pub fn subtract_rect_into(a: &Rect, b: &Rect, out: &mut Vec<Rect>) {
    if a.is_empty() {
        return;
    }
    let i = a.intersect(b);
    if i.is_empty() {
        out.push(*a);
        return;
    }
    let parts = [
        Rect::new(a.min, DVec2::new(a.max.x, i.min.y)),
        Rect::new(DVec2::new(a.min.x, i.max.y), a.max),
        Rect::new(DVec2::new(a.min.x, i.min.y), DVec2::new(i.min.x, i.max.y)),
        Rect::new(DVec2::new(i.max.x, i.min.y), DVec2::new(a.max.x, i.max.y)),
    ];
    out.extend(parts.into_iter().filter(|p| !p.is_empty()));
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

    #[test]
    fn subtraction_pieces_are_disjoint_and_sum_to_the_difference() {
        let a = Rect::new(DVec2::new(0.0, 0.0), DVec2::new(4.0, 3.0));
        let b = Rect::new(DVec2::new(1.0, -1.0), DVec2::new(2.0, 1.5));
        let mut out = Vec::new();
        subtract_rect_into(&a, &b, &mut out);
        assert_eq!(out.len(), 3, "{out:?}");
        let total: f64 = out.iter().map(Rect::area).sum();
        assert!((total - (12.0 - 1.5)).abs() < 1e-14);
        for (i, p) in out.iter().enumerate() {
            assert!(p.intersect(&b).is_empty());
            for q in &out[i + 1..] {
                assert!(p.intersect(q).is_empty());
            }
        }
        // Disjoint: `a` itself; covered: nothing; empty `a`: nothing.
        let far = Rect::new(DVec2::splat(10.0), DVec2::splat(11.0));
        out.clear();
        subtract_rect_into(&a, &far, &mut out);
        assert_eq!(out, vec![a]);
        out.clear();
        subtract_rect_into(&b.intersect(&a), &a, &mut out);
        assert!(out.is_empty());
        subtract_rect_into(&Rect::new(DVec2::ONE, DVec2::ZERO), &far, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn corners_bounds_and_moves() {
        let r = Rect::from_corners(DVec2::new(2.0, -1.0), DVec2::new(-1.0, 3.0));
        assert_eq!(r, Rect::new(DVec2::new(-1.0, -1.0), DVec2::new(2.0, 3.0)));
        assert_eq!(
            Rect::bounding(&[DVec2::new(2.0, -1.0), DVec2::new(-1.0, 3.0), DVec2::ZERO]),
            r
        );
        assert!(Rect::bounding(&[]).is_empty());
        assert_eq!(r.center(), DVec2::new(0.5, 1.0));
        assert_eq!(r.translated(DVec2::ONE).min, DVec2::new(0.0, 0.0));
        assert_eq!(r.scaled(DVec2::new(-2.0, 1.0)).min, DVec2::new(-4.0, -1.0));
        assert_eq!(r.edges(1), [-1.0, 3.0]);
    }
}
