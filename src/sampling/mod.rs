//! Sampling distributions: apertures, shutters, Poisson-disk sets, and the seeded RNGs they draw from.

pub mod aperture;
pub mod rng;
pub(crate) mod seeded;
pub mod shutter;
