//! The seed's real-time shader techniques, implemented as shaders compute them and measured
//! against camsim's exact answers (`papers/shader-techniques.md`):
//!
//! - [`hash`]: GPU hash functions and their quality table (χ², correlation, avalanche,
//!   `dieharder`).
//! - [`grain`]: the seed's hash grain and the Boolean grain model of Newson et al. 2017.

pub mod grain;
pub mod hash;
