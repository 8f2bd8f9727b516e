//! Exact planar geometry in f64 (glam `DVec2`): axis-aligned rectangles, convex polygons and
//! their clipping, and the closed-form area of a disk ∩ rectangle.
//!
//! Used by the χ² harness (`stats::chi2`) for exact expected counts per histogram cell, and by the
//! oracle for lens-space areas. Nothing here samples or approximates: every area is a closed form
//! (shoelace on an exactly clipped polygon; antiderivative of `sqrt(r² − x²)` for disks).
//! Derivations: `papers/chi2-harness.md`.

mod disk;
mod polygon;
mod rect;

pub(crate) use disk::circle_chord_antiderivative;
pub(crate) use disk::disk_convex_polygon_area;
pub(crate) use disk::disk_rect_area;
pub(crate) use polygon::convex_polygon_rect_area;
pub use polygon::is_convex_ccw;
pub(crate) use polygon::polygon_signed_area;
pub(crate) use polygon::{HalfPlane, clip_convex_by_half_plane, clip_convex_by_rect};
pub use rect::{Rect, subtract_rect_into};

#[cfg(test)]
mod props_tests;
