//! Sample generators: every value is a pure function of (seed, pixel, sample index, dimension),
//! so images are bitwise identical whatever the thread count or tile order.
//!
//! Dimensions: 0–1 film (within the pixel), 2–3 lens, 4 time, 5+2k / 6+2k the k-th area light.
//! Each 2-D pair (and the 1-D time) gets its own scramble key, so pairs are decorrelated from
//! one another and from neighbouring pixels. See `papers/renderer-conventions.md`.

use crate::sampling::rng::mix64;
use crate::scene::SamplerKind;
use glam::Vec2;

/// Index of the film pair.
pub const PAIR_FILM: u32 = 0;
/// Index of the lens pair.
pub const PAIR_LENS: u32 = 1;
/// Index of the time "pair" (only its first value is used).
pub const PAIR_TIME: u32 = 2;
/// Index of the first area-light pair.
pub const PAIR_LIGHT0: u32 = 3;

/// Per-pixel sample source.
#[derive(Debug, Clone, Copy)]
pub struct PixelSampler {
    kind: SamplerKind,
    pixel_key: u64,
    /// Keys of the film, lens and time pairs, precomputed.
    keys: [u64; 3],
    spp: u32,
    /// Side of the stratified grid, `floor(sqrt(spp))`.
    grid: u32,
}

/// A uniform f32 in [0, 1) from the top 24 bits.
#[inline]
fn unit(x: u64) -> f32 {
    (x >> 40) as f32 * (1.0 / (1u32 << 24) as f32)
}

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

impl PixelSampler {
    /// The sampler for pixel `(x, y)` of an image `width` wide.
    #[must_use]
    #[inline]
    pub fn new(kind: SamplerKind, seed: u64, x: u32, y: u32, width: u32, spp: u32) -> Self {
        let pixel = u64::from(y) * u64::from(width) + u64::from(x);
        let grid = (f64::from(spp).sqrt() as u32).max(1);
        let pixel_key = mix64(mix64(seed) ^ mix64(pixel.wrapping_add(0x5851_f42d_4c95_7f2d)));
        Self {
            kind,
            pixel_key,
            keys: [0, 1, 2].map(|p| Self::key_of(pixel_key, p)),
            spp,
            grid,
        }
    }

    #[inline]
    fn key_of(pixel_key: u64, pair: u32) -> u64 {
        mix64(pixel_key ^ (u64::from(pair) + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15))
    }

    #[inline]
    fn pair_key(&self, pair: u32) -> u64 {
        match self.keys.get(pair as usize) {
            Some(&k) => k,
            None => Self::key_of(self.pixel_key, pair),
        }
    }

    /// Independent uniform pair of (pixel, sample, pair): one 64-bit hash, whose top and bottom
    /// 24-bit fields are the two components (SplitMix64 output bits are all well mixed).
    #[inline]
    fn independent2(&self, sample: u32, pair: u32) -> Vec2 {
        let h = mix64(self.pair_key(pair) ^ u64::from(sample).wrapping_mul(0xd6e8_feb8_6659_fd93));
        Vec2::new(unit(h), unit(h << 40))
    }

    /// One independent uniform value (the first component of [`Self::independent2`]).
    #[inline]
    fn independent(&self, sample: u32, pair: u32) -> f32 {
        self.independent2(sample, pair).x
    }

    /// The 2-D point of `pair` for sample `sample`, in [0,1)².
    #[must_use]
    #[inline]
    pub fn pair(&self, sample: u32, pair: u32) -> Vec2 {
        match self.kind {
            SamplerKind::Independent => self.independent2(sample, pair),
            SamplerKind::Stratified => {
                let m = self.grid;
                if sample >= m * m {
                    return self.independent2(sample, pair);
                }
                let key = self.pair_key(pair) as u32;
                let s = permute(sample, m * m, key);
                let jitter = self.independent2(sample, pair);
                (Vec2::new((s % m) as f32, (s / m) as f32) + jitter) * (1.0 / m as f32)
            }
            SamplerKind::Sobol => {
                let seed = self.pair_key(pair) as u32;
                Vec2::new(
                    sobol_burley::sample(sample, 0, seed),
                    sobol_burley::sample(sample, 1, seed),
                )
            }
        }
    }

    /// The 1-D value of `pair` (used for time), stratified over `spp` strata where applicable.
    #[must_use]
    #[inline]
    pub fn single(&self, sample: u32, pair: u32) -> f32 {
        match self.kind {
            SamplerKind::Independent => self.independent(sample, pair),
            SamplerKind::Stratified => {
                let key = self.pair_key(pair) as u32;
                let s = permute(sample % self.spp, self.spp, key);
                ((s as f32 + self.independent(sample, pair)) / self.spp as f32)
                    .min(1.0 - f32::EPSILON / 2.0)
            }
            SamplerKind::Sobol => sobol_burley::sample(sample, 0, self.pair_key(pair) as u32),
        }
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
    fn stratified_pairs_fill_every_stratum_once() {
        let s = PixelSampler::new(SamplerKind::Stratified, 3, 5, 7, 64, 16);
        let mut count = [0u32; 16];
        for i in 0..16 {
            let p = s.pair(i, PAIR_LENS);
            assert!((0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y));
            count[(p.y * 4.0) as usize * 4 + (p.x * 4.0) as usize] += 1;
        }
        assert_eq!(count, [1; 16]);
    }

    #[test]
    fn values_stay_in_unit_interval() {
        for kind in [
            SamplerKind::Independent,
            SamplerKind::Stratified,
            SamplerKind::Sobol,
        ] {
            let s = PixelSampler::new(kind, 0, 1, 2, 8, 9);
            for i in 0..64 {
                let p = s.pair(i, PAIR_FILM);
                let t = s.single(i, PAIR_TIME);
                assert!((0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y));
                assert!((0.0..1.0).contains(&t), "{t}");
            }
        }
    }
}
