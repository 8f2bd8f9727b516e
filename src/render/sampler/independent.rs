//! The independent sampler: every value is a hash of (pixel, pair, sample index), so samples are
//! i.i.d. uniform and pairs decorrelated (each pair has its own key).

use crate::sampling::rng::mix64;
use glam::Vec2;

/// A uniform f32 in [0, 1) from the top 24 bits.
#[inline]
fn unit(x: u64) -> f32 {
    // Through u32 → f32: a cheap signed 32-bit conversion instead of a u64 one.
    ((x >> 40) as u32) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// Independent uniform pair of sample `sample` of the pair keyed by `pair_key`: one 64-bit hash,
/// whose top and bottom 24-bit fields are the two components (SplitMix64 output bits are all
/// well mixed).
#[inline(always)]
pub(super) fn pair(pair_key: u64, sample: u32) -> Vec2 {
    let h = mix64(pair_key ^ u64::from(sample).wrapping_mul(0xd6e8_feb8_6659_fd93));
    Vec2::new(unit(h), unit(h << 40))
}

/// One independent uniform value (the first component of [`pair`]).
#[inline]
pub(super) fn value(pair_key: u64, sample: u32) -> f32 {
    pair(pair_key, sample).x
}
