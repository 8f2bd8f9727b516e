//! The analytic image oracle: for layered fronto-parallel scenes, the exact probability of every
//! value one camera sample can return, per pixel, hence the exact expected image, its variance and
//! the exact law of an N-spp pixel mean (`papers/layered-oracle.md`).
//!
//! - [`layered`]: the scene class, its sample outcomes, the exact lens-space outcome areas at one
//!   film point, and each pixel's footprint (which outcomes it can reach).
//! - exact aperture ∩ rectangle areas: the aperture's own closed forms
//!   ([`crate::sampling::aperture::ApertureShape::area_in_rect`]) on [`crate::geometry::Rect`]s, and
//!   [`crate::geometry::subtract_rect_into`] for occlusion.
//! - [`crate::stats::quadrature`]: adaptive Gauss–Kronrod, nested over film and time.
//! - [`image`]: per-pixel integration into an [`ExpectedImage`]; [`channels`]: one layered scene
//!   per channel (chromatic aberration), merged into one image ([`ExactScene`]);
//!   [`distorted`]: static scenes under Brown–Conrady distortion, sub-cells with a proven bound.
//! - [`rounding`]: bounds on a renderer's accumulation error, one model per summation algorithm.
//! - [`law`]: the exact law of an N-sample mean of a finitely-valued sample.
//! - [`judge`](mod@judge): the calibrated verdict on an image ([`judge::check_image`]).
//! - `montecarlo` (test-only): a brute-force tracer of the same model, for cross-checks and power tests.
//! - [`mod@judge`]: an image against exact expectations; [`pair`]: two renders against each other;
//!   [`replicates`]: K independent renders with any unbiased sampler (QMC included).

pub(crate) mod binomial_tail;
pub(crate) mod bounded;
pub mod channels;
pub mod convert;
pub mod diagnose;
pub mod distorted;
mod estimate_census;
pub mod file;
pub mod image;
pub mod judge;
pub mod law;
pub mod layered;
pub(crate) mod lens_cells;
#[cfg(test)]
pub(crate) mod montecarlo;
pub(crate) mod motion_cells;
pub(crate) mod noise_scale;
pub(crate) mod oblique_cells;
pub mod pair;
pub mod profiles;
pub mod replicates;
pub(crate) mod rounded_cells;
pub mod rounding;
pub mod sequential;
pub(crate) mod sphere_cells;
pub(crate) mod sweep_events;
pub(crate) mod transpose;

pub(crate) use channels::ExactScene;
pub(crate) use convert::layered_from_scene;
pub(crate) use image::{ExpectedImage, Shortcuts, integrate_image, integrate_image_observed};
pub(crate) use judge::{Accumulator, RayPrecision, Verdict};
pub(crate) use layered::LayeredScene;
pub(crate) use replicates::{Direction, ReplicateVerdict, camera_alternatives, camera_directions};
#[cfg(test)]
pub(crate) use {
    image::{ErrorKind, integrate_image_with},
    judge::check_image,
    layered::LayerEmission,
};

#[cfg(test)]
mod accumulator_harness_tests;

#[cfg(test)]
mod channels_tests;

#[cfg(test)]
mod layered_tests;

#[cfg(test)]
mod motion_bound_tests;

#[cfg(test)]
mod renderer_tests;

#[cfg(test)]
mod tails_tests;
