//! The seeded sample streams of `camsim sample aperture|shutter` (and the Python package's
//! `sample_aperture`/`sample_shutter`): sample `i` of a run with seed `s` draws from its own
//! generator `keyed_rng(s, [STREAM, i])`, so any sample can be reproduced alone, in any order, on
//! any thread.

use super::aperture::ApertureSampler;
use super::rng::{keyed_rng, u64_to_unit_f64};
use super::shutter::Shutter;
use glam::DVec2;
use rand::{Rng, RngExt};

/// Stream key that separates aperture samples from other uses of the same seed.
pub const APERTURE_STREAM: u64 = 0xA9E7_0000;

/// Stream key of shutter times (`b"SHUT"`).
pub const SHUTTER_KEY: u64 = 0x5348_5554;

/// Aperture sample `i` of the run seeded `seed` (unit circumradius, the sampler's squeeze
/// applied) and the number of uniform pairs it consumed (1 except for rejection sampling).
#[must_use]
pub fn aperture_sample(sampler: &dyn ApertureSampler, seed: u64, i: u64) -> (DVec2, u64) {
    let mut rng = keyed_rng(seed, &[APERTURE_STREAM, i]);
    let mut tries = 0u64;
    let mut next = || {
        tries += 1;
        DVec2::new(rng.random(), rng.random())
    };
    let p = sampler.sample_with(&mut next);
    (p, tries)
}

/// Shutter time `i` of the run seeded `seed`, seconds: `inverse_cdf(u_i)` with `u_i` from
/// `keyed_rng(seed, [SHUTTER_KEY, i])`.
#[must_use]
pub fn shutter_sample(shutter: &Shutter, seed: u64, i: u64) -> f64 {
    let mut rng = keyed_rng(seed, &[SHUTTER_KEY, i]);
    shutter.inverse_cdf(u64_to_unit_f64(rng.next_u64()))
}
