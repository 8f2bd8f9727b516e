//! The analytic image oracle: exact expected pixels, and their one-sample variance, for layered
//! fronto-parallel scenes (`papers/layered-oracle.md`).
//!
//! - [`layered`]: the scene class and the exact lens-space radiance integral at one film point.
//! - [`area`]: exact aperture ∩ rectangle areas.
//! - [`quadrature`]: adaptive Gauss–Kronrod, nested over film and time.
//! - [`image`]: per-pixel integration into an [`ExpectedImage`].
//! - [`montecarlo`]: a brute-force tracer of the same model, for cross-checks and power tests.

pub mod area;
pub mod exr_io;
pub mod image;
pub mod judge;
pub mod layered;
pub mod montecarlo;
pub mod quadrature;

pub use image::{ExpectedImage, integrate_image};
pub use layered::{
    ApertureGeom, FocusSurfaceKind, Layer, LayerEmission, LayeredCamera, LayeredScene, TimeDensity,
};
