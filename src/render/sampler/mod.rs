//! Sample generators: every value is a pure function of (seed, pixel, sample index, dimension),
//! so images are bitwise identical whatever the thread count or tile order.
//!
//! Dimensions come in pairs; pair `p` is dimensions `2p` and `2p + 1`:
//! - pair `PAIR_FILM` (dimensions 0–1): film offset within the pixel;
//! - pair `PAIR_LENS` (dimensions 2–3): lens sample;
//! - pair `PAIR_TIME` (dimension 4; dimension 5 is unused): time sample;
//! - pair `PAIR_LIGHT0`` + k` (dimensions `6 + 2k`, `7 + 2k`): the k-th area light.
//!
//! Each pair (and the 1-D time) gets its own scramble key from the pixel's key, so pairs are
//! decorrelated from one another and from neighbouring pixels. The three samplers, one per file
//! as pbrt-v4 gives each its own class:
//! - `independent.rs`: i.i.d. hashes;
//! - `stratified.rs`: jittered `⌊√spp⌋²` grid per pair, jittered `1/spp` strata in time;
//! - `sobol/`: film × lens as ONE 4-D Owen-scrambled Sobol point (dimensions 0–3 of
//!   `sobol_burley`), so the 4-D pixel × lens projection that depth of field integrates is
//!   stratified jointly; time a separately scrambled van der Corput sequence; each light pair
//!   its own seeded Sobol pair.
//!
//! See `papers/renderer-conventions.md`; quality tests (nets, strata, decorrelation, error
//! slopes) are in `sampler_tests.rs`.

mod independent;
mod sobol;
mod stratified;

use crate::lanes::Lanes;
use crate::sampling::rng::mix64;
use crate::scene::SamplerKind;
use glam::{Mat4, Vec2, Vec4};
use sobol::Sobol;
use stratified::Stratified;

/// Index of the film pair.
pub(crate) const PAIR_FILM: u32 = 0;
/// Index of the lens pair.
pub(crate) const PAIR_LENS: u32 = 1;
/// Index of the time "pair" (only its first value is used).
pub(crate) const PAIR_TIME: u32 = 2;
/// Index of the first area-light pair.
pub(crate) const PAIR_LIGHT0: u32 = 3;

/// Per-sample source for one pixel.
#[derive(Debug, Clone, Copy)]
pub struct PixelSampler {
    kind: SamplerKind,
    pixel_key: u64,
    /// Keys of the film, lens and time pairs, precomputed.
    keys: [u64; 3],
    stratified: Stratified,
    sobol: Sobol,
}

impl PixelSampler {
    /// The sampler for pixel `(x, y)` of an image `width` wide, rendered with `spp` samples.
    #[must_use]
    #[inline]
    pub fn new(kind: SamplerKind, seed: u64, x: u32, y: u32, width: u32, spp: u32) -> Self {
        let pixel = u64::from(y) * u64::from(width) + u64::from(x);
        let pixel_key = mix64(mix64(seed) ^ mix64(pixel.wrapping_add(0x5851_f42d_4c95_7f2d)));
        let keys = [0, 1, 2].map(|p| Self::key_of(pixel_key, p));
        Self {
            kind,
            pixel_key,
            keys,
            stratified: Stratified::new(spp),
            sobol: Sobol::new(
                keys[PAIR_FILM as usize],
                keys[PAIR_TIME as usize],
                kind == SamplerKind::Sobol,
            ),
        }
    }

    /// Film offset within the pixel and lens sample of sample `sample`, both in [0,1)².
    /// Sobol: one 4-D point, so film and lens are stratified jointly.
    #[must_use]
    #[inline(always)]
    pub fn film_lens(&self, sample: u32) -> (Vec2, Vec2) {
        match self.kind {
            SamplerKind::Sobol => {
                let [fx, fy, lu, lv] = self.sobol.film_lens(sample);
                (Vec2::new(fx, fy), Vec2::new(lu, lv))
            }
            _ => (self.pair(sample, PAIR_FILM), self.pair(sample, PAIR_LENS)),
        }
    }

    /// Film and lens samples of four consecutive samples `first..first+4`, lane-transposed:
    /// `[film x, film y, lens u, lens v]`, each with one lane per sample.
    #[must_use]
    #[inline(always)]
    pub fn film_lens4(&self, first: u32) -> [Vec4; 4] {
        let fast = match self.kind {
            SamplerKind::Sobol => self.sobol.film_lens_rows4(first),
            _ => None,
        };
        let rows = fast.unwrap_or_else(|| {
            std::array::from_fn(|k| {
                let (f, l) = self.film_lens(first + k as u32);
                Vec4::new(f.x, f.y, l.x, l.y)
            })
        });
        // Rows are samples; the transpose (SSE shuffles) makes rows dimensions.
        let t = Mat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose();
        [t.x_axis, t.y_axis, t.z_axis, t.w_axis]
    }

    /// Film and lens samples of `L::N` consecutive samples from `first` (a run of
    /// [`Self::film_lens4`] groups, or the independent sampler's 8- and 16-lane hashes),
    /// lane-transposed as there.
    #[inline(always)]
    pub(crate) fn film_lens_n<L: Lanes>(&self, first: u32) -> [L; 4] {
        #[cfg(target_arch = "x86_64")]
        if L::N == 16 && self.kind == SamplerKind::Independent {
            let keys = [PAIR_FILM, PAIR_LENS].map(|p| self.keys[p as usize]);
            // SAFETY: 16-lane packets exist only on the AVX-512 path (`crate::lanes`).
            let r = unsafe { independent::pairs16(keys, first) };
            return [
                L::load(&r[0]),
                L::load(&r[1]),
                L::load(&r[2]),
                L::load(&r[3]),
            ];
        }
        #[cfg(target_arch = "x86_64")]
        if L::N == 8 && self.kind == SamplerKind::Independent {
            let keys = [PAIR_FILM, PAIR_LENS].map(|p| self.keys[p as usize]);
            // SAFETY: 8-lane packets exist only on the AVX2 path (`crate::lanes`).
            let r = unsafe { independent::pairs8(keys, first) };
            // No closures over lanes here (see `Bvh::traverse_n`).
            return [
                L::load(&r[0]),
                L::load(&r[1]),
                L::load(&r[2]),
                L::load(&r[3]),
            ];
        }
        if L::N == 8
            && self.kind == SamplerKind::Sobol
            && let Some(r) = self.sobol.film_lens8(first)
        {
            // No closures over lanes here (see `Bvh::traverse_n`).
            return [
                L::load(&r[0]),
                L::load(&r[1]),
                L::load(&r[2]),
                L::load(&r[3]),
            ];
        }
        let q0 = self.film_lens4(first);
        if L::N == 4 {
            return [
                L::from_quads(&q0[0..1]),
                L::from_quads(&q0[1..2]),
                L::from_quads(&q0[2..3]),
                L::from_quads(&q0[3..4]),
            ];
        }
        let q1 = self.film_lens4(first + 4);
        if L::N == 8 {
            return [
                L::from_quads(&[q0[0], q1[0]]),
                L::from_quads(&[q0[1], q1[1]]),
                L::from_quads(&[q0[2], q1[2]]),
                L::from_quads(&[q0[3], q1[3]]),
            ];
        }
        let q2 = self.film_lens4(first + 8);
        let q3 = self.film_lens4(first + 12);
        [
            L::from_quads(&[q0[0], q1[0], q2[0], q3[0]]),
            L::from_quads(&[q0[1], q1[1], q2[1], q3[1]]),
            L::from_quads(&[q0[2], q1[2], q2[2], q3[2]]),
            L::from_quads(&[q0[3], q1[3], q2[3], q3[3]]),
        ]
    }

    /// The time sample of `sample`, in [0, 1).
    #[must_use]
    #[inline]
    pub fn time(&self, sample: u32) -> f32 {
        let key = self.keys[PAIR_TIME as usize];
        match self.kind {
            SamplerKind::Independent => independent::value(key, sample),
            SamplerKind::Stratified => self.stratified.time(key, sample),
            SamplerKind::Sobol => self.sobol.time(sample),
        }
    }

    /// The 2-D sample of area light `k` for sample `sample`, in [0,1)².
    #[must_use]
    #[inline]
    pub fn light(&self, sample: u32, k: u32) -> Vec2 {
        self.pair(sample, PAIR_LIGHT0 + k)
    }

    /// The pairs of area light `k` for samples `first..first + u.len()` into `u` and `v`, each
    /// bitwise [`Self::light`] (Sobol: four samples at a time through the film × lens kernel).
    #[inline]
    pub(crate) fn lights_into(&self, first: u32, k: u32, u: &mut [f32], v: &mut [f32]) {
        let key = self.pair_key(PAIR_LIGHT0 + k);
        if self.kind == SamplerKind::Sobol {
            return self.sobol.pairs_into(key, first, u, v);
        }
        for ((s, u), v) in (first..).zip(u).zip(v) {
            let p = match self.kind {
                SamplerKind::Stratified => self.stratified.pair(key, s),
                _ => independent::pair(key, s),
            };
            (*u, *v) = (p.x, p.y);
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

    /// The 2-D point of `pair` for sample `sample`, in [0,1)² (Sobol: the pair's own sequence,
    /// dimensions 0–1; the renderer takes film and lens from [`Self::film_lens`] instead).
    #[inline(always)]
    fn pair(&self, sample: u32, pair: u32) -> Vec2 {
        match self.kind {
            SamplerKind::Independent => independent::pair(self.pair_key(pair), sample),
            _ => self.structured_pair(sample, pair),
        }
    }

    /// Stratified and Sobol pairs (kept out of line so the independent case inlines).
    #[inline(never)]
    fn structured_pair(&self, sample: u32, pair: u32) -> Vec2 {
        let key = self.pair_key(pair);
        match self.kind {
            SamplerKind::Independent => independent::pair(key, sample),
            SamplerKind::Stratified => self.stratified.pair(key, sample),
            SamplerKind::Sobol => Sobol::pair(key, sample),
        }
    }
}

#[cfg(test)]
mod sampler_tests;
