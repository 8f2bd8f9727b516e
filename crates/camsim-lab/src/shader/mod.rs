//! The seed's real-time shader techniques, implemented as shaders compute them and measured
//! against camsim's exact answers (`papers/shader-techniques.md`):
//!
//! - [`hash`]: GPU hash functions and their quality table (χ², correlation, avalanche,
//!   `dieharder`).
//! - [`grain`]: the seed's hash grain and the Boolean grain model of Newson et al. 2017.
//! - [`post`]: post-process depth of field and velocity-buffer motion blur.
//! - [`accumulate`]: accumulation depth of field (the seed's multipass buffers).
//! - [`taa`]: the TAA-style hybrid: jittered frames accumulated in a history.
//! - [`study`]: the error studies behind `camsim validate --suite shader`.
//! - [`truth`]: exact pinhole buffers and exact answers from the layered oracle.

pub mod accumulate;
pub mod grain;
pub mod hash;
pub mod post;
pub mod study;
pub mod taa;
pub mod truth;
