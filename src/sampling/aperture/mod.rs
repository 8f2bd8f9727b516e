//! Aperture shapes and the samplers that map uniform `[0,1)²` onto them.
//!
//! # API note for the renderer and the oracle
//! ```
//! use camsim::sampling::aperture::{Aperture, ApertureShape, ApertureSpec, SamplerMethod};
//! use glam::DVec2;
//! // Parse the JSON description, validate it (typed `ApertureError` on bad input).
//! let spec: ApertureSpec = serde_json::from_str(
//!     r#"{"shape": "polygon", "blades": 6, "rotation_deg": 0, "squeeze": 1.0}"#,
//! ).unwrap();
//! let aperture = Aperture::new(&spec).unwrap();
//! // Exact bijective default map (concentric for the circle, triangle fan for polygons, squeeze
//! // applied): one uniform pair in, one lens point out, unit circumradius. Multiply by the
//! // physical aperture radius yourself.
//! let p: DVec2 = aperture.map_uniform(DVec2::new(0.3, 0.7));
//! assert!(aperture.contains(p));
//! // Exact areas for the oracle: `area()`, `area_in_rect(&Rect)`, `vertices()` (after squeeze).
//! assert!((aperture.pdf(p) - 1.0 / aperture.area()).abs() < 1e-15);
//! // Rounded blades: {"shape": "rounded", "blades": 7, "roundness": 0.5}; convex:
//! // {"shape": "convex", "vertices": [[1, 0], [0, 1], [-1, -1]], "squeeze": 1.2}.
//! // Any other method as a boxed `ApertureSampler`.
//! let rejection = aperture.sampler(SamplerMethod::Rejection).unwrap();
//! assert_eq!(rejection.name(), "rejection");
//! ```
//!
//! Conventions (see README "Conventions"):
//! - Every shape has unit circumradius before it is scaled by the physical aperture radius.
//! - Coordinates are lens-plane coordinates `(x, y)`: `+x` is camera right as seen from behind the
//!   lens looking along the optical axis; `+y` is camera up.
//! - A regular polygon at rotation 0 has vertex `k` at angle `2πk/n`, so vertex 0 lies on `+x`.
//!   Cycles puts an edge midpoint on `+x` at `bladesrotation = 0`: camsim rotation =
//!   Cycles `bladesrotation + π/n`.
//! - Squeeze = Cycles' `aperture_ratio`: `x` is divided by it (`bokeh.x *= 1/aperture_ratio` in
//!   Cycles' `camera_sample_aperture`), `y` is unchanged.

mod error;
mod polygon;
mod rounded;
mod samplers;
mod shape;
mod spec;

pub use error::ApertureError;
pub(crate) use error::{MAX_BLADES, MAX_ROTATION_DEG, MAX_SQUEEZE, MIN_SQUEEZE};
pub use polygon::{ConvexPolygon, RegularPolygon};
pub(crate) use rounded::MIN_ROUNDNESS;
pub use rounded::RoundedPolygon;
#[cfg(test)]
pub(crate) use samplers::ConcentricDisk;
pub use samplers::{ApertureSampler, FanSampler, PolarLinearDisk, RejectionSampler};

pub use shape::{ApertureShape, Circle};
pub use spec::{Aperture, ApertureSpec, SamplerMethod, ShapeSpec};

#[cfg(test)]
mod props_tests;
