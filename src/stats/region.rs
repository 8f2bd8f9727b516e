//! The planar regions whose uniform density the χ² harness ([`super::chi2`]) tests samples
//! against, named here so that stats need not know where they come from (aperture shapes).

use crate::geometry::Rect;
use glam::DVec2;

/// A planar region whose uniform density the harness tests samples against (every
/// `sampling::aperture::ApertureShape` is one). Areas must be exact: the expected counts are
/// their ratios.
pub trait UniformRegion {
    /// Area of the region.
    fn area(&self) -> f64;
    /// Whether `p` lies in the closed region.
    fn contains(&self, p: DVec2) -> bool;
    /// Tight axis-aligned bounds.
    fn bounds(&self) -> Rect;
    /// Exact area of the region ∩ `rect`.
    fn area_in_rect(&self, rect: &Rect) -> f64;
}
