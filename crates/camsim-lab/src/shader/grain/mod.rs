//! Film grain (`papers/film-grain.md`):
//! - [`seed`]: the seed's per-pixel hash grain, exactly as described, with its power twins;
//! - [`boolean`]: the physically-based inhomogeneous Boolean model of Newson, Delon & Galerne
//!   (IPOL 2017), with its analytic moments.

pub mod boolean;
pub mod properties;
pub mod seed;

pub use boolean::{BooleanGrain, BooleanGrainError, RadiusLaw};
pub use seed::{LuminanceCurve, SeedGrain, SeedGrainError, SpatialKey, TimeKey, luminance};
