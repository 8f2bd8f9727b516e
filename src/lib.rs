//! camsim: a physically-based camera simulation research crate.
//!
//! The folders read like the architecture:
//! - [`optics`]: thin-lens formulas (image distance, circle of confusion, depth of field, framing).
//! - [`sampling`]: aperture shapes and samplers, shutter time distributions, Poisson-disk sets, seeded RNGs.
//! - [`geometry`]: exact planar areas and clipping used by the χ² harness and the oracle.
//! - [`stats`]: the χ² and KS harnesses, Šidák correction, two-level tests.
//! - [`camera`], [`scene`], [`render`]: the reference renderer.
//! - [`oracle`]: exact expected images for layered scenes.
//! - [`io`], [`export`]: EXR/PNG/JSON output and exporters to Mitsuba 3, pbrt-v4 and Cycles.
//! - [`dataset`]: reference datasets: specs, resumable sharded builds, manifests, verify, merge.
//! - `cli` (default feature `cli`), [`validate`]: the `camsim` command line and its validation
//!   suite. Build with `default-features = false` for the library alone (no clap, no indicatif).

#![warn(missing_docs)]

pub mod camera;
#[cfg(feature = "cli")]
pub mod cli;
pub mod dataset;
pub mod export;
pub mod geometry;
pub mod io;
pub mod lanes;
pub mod optics;
pub mod oracle;
mod param;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod shader;
pub mod stats;
mod tagged;
pub mod validate;
