//! Aperture shapes and the samplers that map uniform `[0,1)²` onto them.
//!
//! Conventions (see README "Conventions"):
//! - Every shape has unit circumradius before it is scaled by the physical aperture radius.
//! - Coordinates are lens-plane coordinates `(x, y)`: `+x` is camera right as seen from behind the
//!   lens looking along the optical axis; `+y` is camera up.
//! - A regular polygon at rotation 0 has vertex `k` at angle `2πk/n`, so vertex 0 lies on `+x`.

mod samplers;
mod shape;

pub use samplers::{ApertureSampler, ConcentricDisk, PolarDisk};
pub use shape::{Aabb2, ApertureShape, Circle};
