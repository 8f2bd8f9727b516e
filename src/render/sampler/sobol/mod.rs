//! The Owen-scrambled Sobol sampler (Burley 2020, through `sobol_burley`):
//! - (film x, film y, lens u, lens v) is ONE 4-D point, dimensions 0–3 of `sobol_burley`, so the
//!   4-D pixel × lens projection that depth of field integrates is stratified jointly;
//! - time is a separately scrambled 1-D van der Corput sequence (`owen_vdc`);
//! - every other pair (area lights) is dimensions 0–1 of its own seeded sequence.
//!
//! `sobol_burley` supports indices below 2^16 per seed; sample `i` uses index `i mod 2^16` of the
//! sequence seeded for block `i / 2^16` ([`SOBOL_BLOCK`]), so any `spp` works and nothing panics.
//!
//! Speed: [`table`] turns the Sobol matrix–vector product into two table lookups and hoists the
//! per-seed constants; [`sse41`] runs the index shuffle and scrambles on four lanes.

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod sse41;
mod table;

use crate::sampling::rng::mix64;
use glam::{Vec2, Vec4};
use sobol_burley::parts::{hash, owen_scramble_rev};
use table::{SOBOL_TABLE4, Sobol4Keys, SobolTable4};

/// Samples per Sobol block: `sobol_burley` supports indices below 2^16 per seed; sample `i` uses
/// index `i mod 2^16` of the sequence seeded for block `i / 2^16` (blocks are independent
/// scrambles, each a full net), so any `spp` works and nothing panics.
pub const SOBOL_BLOCK: u32 = 1 << 16;

/// Owen-scrambled van der Corput point `index` in [0, 1): the base-2 radical inverse of the index
/// (its bit reversal, so in the reversed domain the index itself) under the same hash-based
/// nested scramble `sobol_burley` uses. Any `index` < 2^32; each aligned block of 2^k
/// consecutive indices puts one point in each of 2^k equal strata.
#[inline(always)]
fn owen_vdc(index: u32, scramble: u32) -> f32 {
    sobol_burley::parts::u32_to_f32_norm(owen_scramble_rev(index, scramble).reverse_bits())
}

/// Whether the SSE4.1/SSSE3 Sobol kernel can run here (cached by the detection macro).
fn sse41_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        sse41::available()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the AVX2 Sobol kernel can run here (cached by the detection macro).
fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        avx2::available()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The `sobol_burley` seed of a pair's sequence in Sobol block `block`.
#[inline]
fn block_seed(pair_key: u64, block: u32) -> u32 {
    if block == 0 {
        pair_key as u32
    } else {
        mix64(pair_key ^ u64::from(block).wrapping_mul(0xa076_1d64_78bd_642f)) as u32
    }
}

/// One pixel's Sobol state: the film × lens sequence of block 0 and the time scramble.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sobol {
    /// Key of the film × lens sequence (seeds every block).
    film_lens_key: u64,
    /// The film × lens sequence of block 0.
    film_lens0: Sobol4Keys,
    /// The time scramble.
    time_scramble: u32,
    table: &'static SobolTable4,
    /// Whether the SSE4.1 kernel runs on this CPU.
    sse41: bool,
    /// Whether the AVX2 kernel runs on this CPU.
    avx2: bool,
}

impl Sobol {
    /// The state for a pixel whose film × lens and time pairs have keys `film_lens_key` and
    /// `time_key`; `detect` asks whether the SSE4.1 kernel may run.
    #[inline]
    pub(super) fn new(film_lens_key: u64, time_key: u64, detect: bool) -> Self {
        Self {
            film_lens_key,
            film_lens0: Sobol4Keys::new(block_seed(film_lens_key, 0)),
            time_scramble: hash(time_key as u32),
            table: &SOBOL_TABLE4,
            sse41: detect && sse41_available(),
            avx2: detect && avx2_available(),
        }
    }

    /// The 4-D film × lens point `[film x, film y, lens u, lens v]` of `sample`.
    #[inline(always)]
    pub(super) fn film_lens(&self, sample: u32) -> [f32; 4] {
        let block = sample / SOBOL_BLOCK;
        let index = sample % SOBOL_BLOCK;
        if block == 0 {
            self.film_lens0.sample(self.table, index)
        } else {
            Sobol4Keys::new(block_seed(self.film_lens_key, block)).sample(self.table, index)
        }
    }

    /// Rows of samples `first..first + 4` when all four are in block 0, through the fastest
    /// kernel this CPU has; `None` otherwise (the caller takes them one at a time).
    #[inline(always)]
    pub(super) fn film_lens_rows4(&self, first: u32) -> Option<[Vec4; 4]> {
        self.rows4(&self.film_lens0, first)
    }

    /// Samples `first..first + 8`, dimension-major (`[film x, film y, lens u, lens v]`, one
    /// value per sample), through the AVX2 kernel when this CPU has it and all eight are in
    /// block 0; `None` otherwise. Bitwise the values of [`Self::film_lens`].
    #[inline(always)]
    pub(super) fn film_lens8(&self, first: u32) -> Option<[[f32; 8]; 4]> {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 && first < SOBOL_BLOCK - 7 {
            // SAFETY: `avx2` is set only when the CPU has AVX2.
            return Some(unsafe { avx2::sample8(&self.film_lens0, self.table, first) });
        }
        let _ = first;
        None
    }

    /// Rows of samples `first..first + 4` of the block-0 sequence `keys` when all four are in
    /// block 0 (as [`Self::film_lens_rows4`]); `None` otherwise.
    #[inline(always)]
    fn rows4(&self, keys: &Sobol4Keys, first: u32) -> Option<[Vec4; 4]> {
        if first >= SOBOL_BLOCK - 3 {
            return None;
        }
        #[cfg(target_arch = "x86_64")]
        if self.sse41 {
            // SAFETY: `sse41` is set only when the CPU has SSE4.1 and SSSE3.
            return Some(unsafe { sse41::sample4(keys, self.table, first) });
        }
        Some(keys.sample4(self.table, first).map(Vec4::from_array))
    }

    /// Points `first..first + u.len()` of the pair keyed by `pair_key` (each bitwise
    /// [`Self::pair`]) into `u` and `v`, four at a time where they lie in block 0.
    #[inline]
    pub(super) fn pairs_into(&self, pair_key: u64, first: u32, u: &mut [f32], v: &mut [f32]) {
        let keys = Sobol4Keys::new(block_seed(pair_key, 0));
        let mut s = first;
        for (qu, qv) in u.chunks_mut(4).zip(v.chunks_mut(4)) {
            match self.rows4(&keys, s).filter(|_| qu.len() == 4) {
                Some(rows) => {
                    for ((u, v), r) in qu.iter_mut().zip(qv.iter_mut()).zip(rows) {
                        (*u, *v) = (r.x, r.y);
                    }
                }
                None => {
                    for (k, (u, v)) in qu.iter_mut().zip(qv.iter_mut()).enumerate() {
                        let p = Self::pair(pair_key, s + k as u32);
                        (*u, *v) = (p.x, p.y);
                    }
                }
            }
            s += qu.len() as u32;
        }
    }

    /// The time sample of `sample`, in [0, 1).
    #[inline]
    pub(super) fn time(&self, sample: u32) -> f32 {
        owen_vdc(sample, self.time_scramble)
    }

    /// Point `sample` of the 2-D sequence keyed by `pair_key` (dimensions 0–1).
    #[inline]
    pub(super) fn pair(pair_key: u64, sample: u32) -> Vec2 {
        let seed = block_seed(pair_key, sample / SOBOL_BLOCK);
        let [u, v, _, _] = sobol_burley::sample_4d(sample % SOBOL_BLOCK, 0, seed);
        Vec2::new(u, v)
    }
}
