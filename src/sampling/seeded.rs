//! The seeded aperture sample stream of `camsim sample aperture` (and the Python package's
//! `sample_aperture`): sample `i` of a run with seed `s` draws from its own generator
//! `keyed_rng(s, [APERTURE_STREAM, i])`, so any sample can be reproduced alone, in any order, on
//! any thread. Shutter times have the same kind of stream: `Shutter::stream_sample_s`.

use super::aperture::ApertureSampler;
use super::rng::keyed_rng;
use glam::DVec2;
use rand::RngExt;

/// Stream key that separates aperture samples from other uses of the same seed.
pub(crate) const APERTURE_STREAM: u64 = 0xA9E7_0000;

/// Aperture sample `i` of the run seeded `seed` (unit circumradius, the sampler's squeeze
/// applied) and the number of uniform pairs it consumed (1 except for rejection sampling).
#[must_use]
pub(crate) fn aperture_sample(sampler: &dyn ApertureSampler, seed: u64, i: u64) -> (DVec2, u64) {
    let mut rng = keyed_rng(seed, &[APERTURE_STREAM, i]);
    let mut tries = 0u64;
    let mut next = || {
        tries += 1;
        DVec2::new(rng.random(), rng.random())
    };
    let p = sampler.sample_with(&mut next);
    (p, tries)
}
