//! The stratified (jittered) sampler: each 2-D pair puts the first `m²` samples
//! (`m = floor(√spp)`) one per cell of an `m × m` grid, in an order shuffled per pair by Kensler's
//! permutation, with an independent jitter inside the cell; samples past `m²` are independent.
//! Time: one sample per `1/spp` stratum, shuffled and jittered the same way.

use super::independent;
use glam::Vec2;

/// Kensler's (2013) hash-based permutation of `0..n`: bijective for any `n`, keyed by `key`.
#[inline]
fn permute(mut i: u32, n: u32, key: u32) -> u32 {
    let mut w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= key;
        i = i.wrapping_mul(0xe170893d);
        i ^= key >> 16;
        i ^= (i & w) >> 4;
        i ^= key >> 8;
        i = i.wrapping_mul(0x0929eb3f);
        i ^= key >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | (key >> 27));
        i = i.wrapping_mul(0x6935fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dcb303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e501cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    (i.wrapping_add(key)) % n
}

/// One pixel's stratification: `spp` and the grid side.
#[derive(Debug, Clone, Copy)]
pub(super) struct Stratified {
    spp: u32,
    /// Side of the grid, `floor(sqrt(spp))`.
    grid: u32,
}

impl Stratified {
    /// The strata of a pixel rendered with `spp` (≥ 1) samples.
    #[inline]
    pub(super) fn new(spp: u32) -> Self {
        Self {
            spp,
            grid: (f64::from(spp).sqrt() as u32).max(1),
        }
    }

    /// Point `sample` of the pair keyed by `pair_key`, in [0, 1)².
    #[inline]
    pub(super) fn pair(&self, pair_key: u64, sample: u32) -> Vec2 {
        let m = self.grid;
        let jitter = independent::pair(pair_key, sample);
        if sample >= m * m {
            return jitter;
        }
        let s = permute(sample, m * m, pair_key as u32);
        (Vec2::new((s % m) as f32, (s / m) as f32) + jitter) * (1.0 / m as f32)
    }

    /// The time sample of `sample` for the time pair keyed by `time_key`, in [0, 1).
    #[inline]
    pub(super) fn time(&self, time_key: u64, sample: u32) -> f32 {
        let s = permute(sample % self.spp, self.spp, time_key as u32);
        ((s as f32 + independent::value(time_key, sample)) / self.spp as f32)
            .min(1.0 - f32::EPSILON / 2.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_is_a_bijection() {
        for n in [1u32, 2, 7, 16, 100] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let j = permute(i, n, 12345) as usize;
                assert!(!seen[j]);
                seen[j] = true;
            }
        }
    }

    #[test]
    fn the_bijection_check_catches_a_map_with_a_collision() {
        // Power twin: a map that drops the `% n` wrap is not a bijection of 0..n.
        let broken = |i: u32, n: u32| (permute(i, n, 12345) + 1).min(n - 1);
        let n = 7;
        let mut seen = vec![false; n as usize];
        let collision = (0..n).any(|i| std::mem::replace(&mut seen[broken(i, n) as usize], true));
        assert!(collision);
    }
}
