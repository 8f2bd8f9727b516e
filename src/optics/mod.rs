//! Thin-lens optics: image distance, circle of confusion, depth of field, framing and the focus
//! surface.
//!
//! All lengths are metres unless the name says otherwise. Depths are measured along the optical
//! axis from the lens plane.

mod chromatic;
mod distortion;
mod focus;
mod framing;
pub mod lens_system;
pub mod raytrace;
mod report;
mod thin_lens;
pub mod vignetting;

pub use chromatic::{Chromatic, ChromaticError, ChromaticSpec, LongitudinalSpec};
pub use distortion::{Distortion, DistortionError, DistortionSpec};
pub use focus::FocusSurface;
pub use framing::Framing;
pub use report::{CocReport, coc_report};
pub use thin_lens::{ThinLens, ThinLensError};
pub(crate) use vignetting::{Vignetting, VignettingSpec};

#[cfg(test)]
mod coc_tests;

#[cfg(test)]
mod optiland_tests;

#[cfg(test)]
mod optiland_dispersion_tests;
