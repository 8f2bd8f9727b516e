//! Sample generators: every value is a pure function of (seed, pixel, sample index, dimension),
//! so images are bitwise identical whatever the thread count or tile order.
//!
//! Dimensions: 0–1 film (within the pixel), 2–3 lens, 4 time, 5+2k / 6+2k the k-th area light.
//! Independent and stratified: each 2-D pair (and the 1-D time) gets its own scramble key, so
//! pairs are decorrelated from one another and from neighbouring pixels.
//! Sobol: (film x, film y, lens u, lens v) is ONE 4-D Owen-scrambled Sobol point (dimensions 0–3
//! of `sobol_burley`, computed 4 lanes at once), so the 4-D pixel × lens projection that depth of
//! field integrates is stratified jointly; time is a separately scrambled 1-D van der Corput
//! sequence; each light pair is its own seeded Sobol pair. See `papers/renderer-conventions.md`.

use crate::sampling::rng::mix64;
use crate::scene::SamplerKind;
use glam::{Mat4, Vec2, Vec4};
use sobol_burley::parts::{Int4, hash, hash_int4, owen_scramble_int4_rev, owen_scramble_rev};
use std::sync::LazyLock;

/// Index of the film pair.
pub const PAIR_FILM: u32 = 0;
/// Index of the lens pair.
pub const PAIR_LENS: u32 = 1;
/// Index of the time "pair" (only its first value is used).
pub const PAIR_TIME: u32 = 2;
/// Index of the first area-light pair.
pub const PAIR_LIGHT0: u32 = 3;

/// Samples per Sobol block: `sobol_burley` supports indices below 2^16 per seed; sample `i` uses
/// index `i mod 2^16` of the sequence seeded for block `i / 2^16` (blocks are independent
/// scrambles, each a full net), so any `spp` works and nothing panics.
pub const SOBOL_BLOCK: u32 = 1 << 16;

/// The first four Sobol dimensions (Joe–Kuo direction numbers, as in `sobol_burley`), as two
/// byte-indexed XOR tables over the bit-reversed index: `sobol(r) = lo[r >> 24] ^ hi[(r >> 16) & 255]`
/// by linearity over GF(2). Equal to `sobol_burley::parts::sobol_int4_rev(r, 0)` (tested); 8 KiB,
/// L1-resident, instead of a loop over the index's set bits.
#[repr(C, align(16))]
struct SobolTable4 {
    lo: [[u32; 4]; 256],
    hi: [[u32; 4]; 256],
}

impl std::fmt::Debug for SobolTable4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SobolTable4 { 2 × 256 rows }")
    }
}

static SOBOL_TABLE4: LazyLock<SobolTable4> = LazyLock::new(|| {
    let rows = |shift: u32| {
        std::array::from_fn(|c| {
            <[u32; 4]>::from(sobol_burley::parts::sobol_int4_rev((c as u32) << shift, 0))
        })
    };
    SobolTable4 {
        lo: rows(24),
        hi: rows(16),
    }
});

/// Per-seed constants of `sobol_burley::sample_4d(·, 0, seed)`, hoisted out of the sample loop.
#[derive(Debug, Clone, Copy)]
struct Sobol4Keys {
    index_scramble: u32,
    value_scramble: Int4,
}

impl Sobol4Keys {
    /// The same constants `sobol_burley::sample_4d` derives from `seed` (dimension set 0).
    fn new(seed: u32) -> Self {
        let s = seed.wrapping_mul(0x9c8f_2d3b);
        let lanes = [0x912f_69ba, 0x174f_18ab, 0x691e_72ca, 0xb40c_c1b8].map(|c: u32| s ^ c);
        Self {
            index_scramble: hash(seed ^ 0x79c6_8e4a),
            value_scramble: hash_int4(Int4::from(lanes)),
        }
    }

    /// Point `index` (< 2^16) of the 4-D sequence: bitwise equal to `sample_4d(index, 0, seed)`.
    #[inline(always)]
    fn sample(&self, table: &SobolTable4, index: u32) -> [f32; 4] {
        // Burley (2020) §4: shuffle the index by Owen-scrambling its reversed bits.
        let r = owen_scramble_rev(index.reverse_bits(), self.index_scramble);
        let lo = table.lo[(r >> 24) as usize];
        let hi = table.hi[((r >> 16) & 0xff) as usize];
        let sobol = Int4::from(lo) ^ Int4::from(hi);
        owen_scramble_int4_rev(sobol, self.value_scramble)
            .reverse_bits()
            .to_f32_norm()
    }
}

impl Sobol4Keys {
    /// Points `first..first + 4` (all < 2^16), one row each: the index shuffle runs on four
    /// lanes at once; bitwise equal to four calls of [`Self::sample`].
    #[inline(always)]
    fn sample4(&self, table: &SobolTable4, first: u32) -> [[f32; 4]; 4] {
        let index = Int4::from([first, first + 1, first + 2, first + 3]);
        let scramble = Int4::from([self.index_scramble; 4]);
        let r: [u32; 4] = owen_scramble_int4_rev(index.reverse_bits(), scramble).into();
        r.map(|r| {
            let lo = table.lo[(r >> 24) as usize];
            let hi = table.hi[((r >> 16) & 0xff) as usize];
            owen_scramble_int4_rev(Int4::from(lo) ^ Int4::from(hi), self.value_scramble)
                .reverse_bits()
                .to_f32_norm()
        })
    }
}

/// [`Sobol4Keys::sample4`] with SSE4.1 `pmulld` and SSSE3 `pshufb` bit reversal, for CPUs that
/// have them (detected at run time; the baseline x86-64 target lacks both, so `sobol_burley`'s
/// `Int4` emulates the 32-bit multiply and reverses bits in five mask-and-shift rounds). Pure
/// integer arithmetic: bitwise equal to the portable path (tested), so images do not depend on
/// the CPU.
#[cfg(target_arch = "x86_64")]
mod sobol_sse41 {
    use super::{Sobol4Keys, SobolTable4};
    use glam::Vec4;
    use std::arch::x86_64::{
        __m128i, _mm_add_epi32, _mm_and_si128, _mm_castsi128_ps, _mm_mullo_epi32, _mm_or_si128,
        _mm_set1_epi8, _mm_set1_epi32, _mm_set1_ps, _mm_setr_epi8, _mm_setr_epi32,
        _mm_shuffle_epi8, _mm_slli_epi16, _mm_srli_epi16, _mm_srli_epi32, _mm_sub_ps,
        _mm_xor_si128,
    };

    /// Whether this CPU runs [`sample4`].
    pub(super) fn available() -> bool {
        std::arch::is_x86_feature_detected!("sse4.1")
            && std::arch::is_x86_feature_detected!("ssse3")
    }

    /// `sobol_burley::parts::owen_scramble_rev` on four lanes.
    #[inline]
    #[target_feature(enable = "sse4.1")]
    fn owen4(mut n: __m128i, s: __m128i) -> __m128i {
        n = _mm_xor_si128(n, _mm_mullo_epi32(n, _mm_set1_epi32(0x3d20_adea)));
        n = _mm_add_epi32(n, s);
        n = _mm_mullo_epi32(n, _mm_or_si128(_mm_srli_epi32(s, 16), _mm_set1_epi32(1)));
        n = _mm_xor_si128(n, _mm_mullo_epi32(n, _mm_set1_epi32(0x0552_6c56)));
        _mm_xor_si128(n, _mm_mullo_epi32(n, _mm_set1_epi32(0x53a2_2864)))
    }

    /// `u32::reverse_bits` on four lanes: nibble lookup within bytes, then byte swap per lane.
    #[inline]
    #[target_feature(enable = "ssse3")]
    fn reverse4(v: __m128i) -> __m128i {
        let lut = _mm_setr_epi8(0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15);
        let nib = _mm_set1_epi8(0x0f);
        let lo = _mm_and_si128(v, nib);
        let hi = _mm_and_si128(_mm_srli_epi16(v, 4), nib);
        let bytes = _mm_or_si128(
            _mm_slli_epi16(_mm_shuffle_epi8(lut, lo), 4),
            _mm_shuffle_epi8(lut, hi),
        );
        let swap = _mm_setr_epi8(3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12);
        _mm_shuffle_epi8(bytes, swap)
    }

    /// Rows of points `first..first + 4` (all < 2^16), as [`Sobol4Keys::sample4`].
    #[target_feature(enable = "sse4.1,ssse3")]
    pub(super) fn sample4(keys: &Sobol4Keys, table: &SobolTable4, first: u32) -> [Vec4; 4] {
        let i = first as i32;
        let index = _mm_setr_epi32(i, i + 1, i + 2, i + 3);
        let shuffled = owen4(reverse4(index), _mm_set1_epi32(keys.index_scramble as i32));
        // SAFETY: __m128i and [u32; 4] have the same size; every bit pattern is valid.
        let r: [u32; 4] = unsafe { std::mem::transmute(shuffled) };
        let value_scramble: [u32; 4] = keys.value_scramble.into();
        // SAFETY: as above.
        let value_scramble: __m128i = unsafe { std::mem::transmute(value_scramble) };
        r.map(|r| {
            let lo = table.lo[(r >> 24) as usize];
            let hi = table.hi[((r >> 16) & 0xff) as usize];
            // SAFETY: as above.
            let sobol: __m128i = unsafe {
                std::mem::transmute([lo[0] ^ hi[0], lo[1] ^ hi[1], lo[2] ^ hi[2], lo[3] ^ hi[3]])
            };
            let bits = reverse4(owen4(sobol, value_scramble));
            // sobol_burley::parts::u32_to_f32_norm: 23 bits into [1, 2), minus 1.
            let one = _mm_or_si128(_mm_srli_epi32(bits, 9), _mm_set1_epi32(0x3f80_0000));
            Vec4::from(_mm_sub_ps(_mm_castsi128_ps(one), _mm_set1_ps(1.0)))
        })
    }
}

/// Owen-scrambled van der Corput point `index` in [0, 1): the base-2 radical inverse of the index
/// (its bit reversal, so in the reversed domain the index itself) under the same hash-based
/// nested scramble `sobol_burley` uses. Any `index` < 2^32; each aligned block of 2^k
/// consecutive indices puts one point in each of 2^k equal strata.
#[inline(always)]
fn owen_vdc(index: u32, scramble: u32) -> f32 {
    sobol_burley::parts::u32_to_f32_norm(owen_scramble_rev(index, scramble).reverse_bits())
}

/// Whether the SSE4.1/SSSE3 Sobol kernel can run here (cached by the detection macro).
fn sobol_sse41_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        sobol_sse41::available()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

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
    /// Sobol: the film × lens sequence of block 0.
    sobol4: Sobol4Keys,
    /// Sobol: the time scramble.
    time_scramble: u32,
    sobol_table: &'static SobolTable4,
    /// Whether the SSE4.1 Sobol kernel runs on this CPU.
    sobol_sse41: bool,
}

/// A uniform f32 in [0, 1) from the top 24 bits.
#[inline]
fn unit(x: u64) -> f32 {
    // Through u32 → f32: a cheap signed 32-bit conversion instead of a u64 one.
    ((x >> 40) as u32) as f32 * (1.0 / (1u32 << 24) as f32)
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
        let keys = [0, 1, 2].map(|p| Self::key_of(pixel_key, p));
        Self {
            kind,
            pixel_key,
            keys,
            spp,
            grid,
            sobol4: Sobol4Keys::new(Self::sobol_seed(keys[0], 0)),
            time_scramble: hash(keys[PAIR_TIME as usize] as u32),
            sobol_table: &SOBOL_TABLE4,
            sobol_sse41: kind == SamplerKind::Sobol && sobol_sse41_available(),
        }
    }

    /// The `sobol_burley` seed of a pair's sequence in Sobol block `block`.
    #[inline]
    fn sobol_seed(pair_key: u64, block: u32) -> u32 {
        if block == 0 {
            pair_key as u32
        } else {
            mix64(pair_key ^ u64::from(block).wrapping_mul(0xa076_1d64_78bd_642f)) as u32
        }
    }

    /// Film offset within the pixel and lens sample of sample `sample`, both in [0,1)².
    /// Sobol: one 4-D point, so film and lens are stratified jointly.
    #[must_use]
    #[inline(always)]
    pub fn film_lens(&self, sample: u32) -> (Vec2, Vec2) {
        match self.kind {
            SamplerKind::Sobol => {
                let [fx, fy, lu, lv] = self.sobol_film_lens(sample);
                (Vec2::new(fx, fy), Vec2::new(lu, lv))
            }
            _ => (self.pair(sample, PAIR_FILM), self.pair(sample, PAIR_LENS)),
        }
    }

    /// The Sobol 4-D film × lens point `[film x, film y, lens u, lens v]` of `sample`.
    #[inline(always)]
    fn sobol_film_lens(&self, sample: u32) -> [f32; 4] {
        let block = sample / SOBOL_BLOCK;
        let index = sample % SOBOL_BLOCK;
        if block == 0 {
            self.sobol4.sample(self.sobol_table, index)
        } else {
            Sobol4Keys::new(Self::sobol_seed(self.keys[0], block)).sample(self.sobol_table, index)
        }
    }

    /// Film and lens samples of four consecutive samples `first..first+4`, lane-transposed:
    /// `[film x, film y, lens u, lens v]`, each with one lane per sample.
    #[must_use]
    #[inline(always)]
    pub fn film_lens4(&self, first: u32) -> [Vec4; 4] {
        let rows: [Vec4; 4] = if self.kind == SamplerKind::Sobol && first < SOBOL_BLOCK - 3 {
            self.sobol_rows4(first)
        } else {
            std::array::from_fn(|k| {
                let (f, l) = self.film_lens(first + k as u32);
                Vec4::new(f.x, f.y, l.x, l.y)
            })
        };
        // Rows are samples; the transpose (SSE shuffles) makes rows dimensions.
        let t = Mat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose();
        [t.x_axis, t.y_axis, t.z_axis, t.w_axis]
    }

    /// Sobol rows of samples `first..first + 4` (block 0), through the fastest kernel this CPU has.
    #[inline(always)]
    fn sobol_rows4(&self, first: u32) -> [Vec4; 4] {
        #[cfg(target_arch = "x86_64")]
        if self.sobol_sse41 {
            // SAFETY: `sobol_sse41` is set only when the CPU has SSE4.1 and SSSE3.
            return unsafe { sobol_sse41::sample4(&self.sobol4, self.sobol_table, first) };
        }
        self.sobol4
            .sample4(self.sobol_table, first)
            .map(Vec4::from_array)
    }

    /// The time sample of `sample`, in [0, 1).
    #[must_use]
    #[inline]
    pub fn time(&self, sample: u32) -> f32 {
        match self.kind {
            SamplerKind::Independent => self.independent(sample, PAIR_TIME),
            SamplerKind::Stratified => {
                let key = self.pair_key(PAIR_TIME) as u32;
                let s = permute(sample % self.spp, self.spp, key);
                ((s as f32 + self.independent(sample, PAIR_TIME)) / self.spp as f32)
                    .min(1.0 - f32::EPSILON / 2.0)
            }
            SamplerKind::Sobol => owen_vdc(sample, self.time_scramble),
        }
    }

    /// The 2-D sample of area light `k` for sample `sample`, in [0,1)².
    #[must_use]
    #[inline]
    pub fn light(&self, sample: u32, k: u32) -> Vec2 {
        self.pair(sample, PAIR_LIGHT0 + k)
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
    #[inline(always)]
    fn independent2(&self, sample: u32, pair: u32) -> Vec2 {
        let h = mix64(self.pair_key(pair) ^ u64::from(sample).wrapping_mul(0xd6e8_feb8_6659_fd93));
        Vec2::new(unit(h), unit(h << 40))
    }

    /// One independent uniform value (the first component of [`Self::independent2`]).
    #[inline]
    fn independent(&self, sample: u32, pair: u32) -> f32 {
        self.independent2(sample, pair).x
    }

    /// The 2-D point of `pair` for sample `sample`, in [0,1)² (Sobol: the pair's own sequence,
    /// dimensions 0–1; the renderer takes film and lens from [`Self::film_lens`] instead).
    #[must_use]
    #[inline(always)]
    fn pair(&self, sample: u32, pair: u32) -> Vec2 {
        match self.kind {
            SamplerKind::Independent => self.independent2(sample, pair),
            _ => self.structured_pair(sample, pair),
        }
    }

    /// Stratified and Sobol pairs (kept out of line so the independent case inlines).
    #[inline(never)]
    fn structured_pair(&self, sample: u32, pair: u32) -> Vec2 {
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
                let seed = Self::sobol_seed(self.pair_key(pair), sample / SOBOL_BLOCK);
                let [u, v, _, _] = sobol_burley::sample_4d(sample % SOBOL_BLOCK, 0, seed);
                Vec2::new(u, v)
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lane-by-lane comparisons read clearer with an index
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
            for i in (0..64).chain(SOBOL_BLOCK - 2..SOBOL_BLOCK + 2) {
                let (f, l) = s.film_lens(i);
                let t = s.time(i);
                let q = s.light(i, 0);
                for v in [f.x, f.y, l.x, l.y, t, q.x, q.y] {
                    assert!((0.0..1.0).contains(&v), "{kind:?} sample {i}: {v}");
                }
            }
        }
    }

    #[test]
    fn table_sobol_equals_sobol_burley_sample_4d_bitwise() {
        for seed in [0u32, 1, 0xdead_beef, 123_456_789] {
            let keys = Sobol4Keys::new(seed);
            for i in (0..4096).chain([40_000, SOBOL_BLOCK - 1]) {
                let ours = keys.sample(&SOBOL_TABLE4, i).map(f32::to_bits);
                let theirs = sobol_burley::sample_4d(i, 0, seed).map(f32::to_bits);
                assert_eq!(ours, theirs, "seed {seed} index {i}");
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse41_sobol_kernel_equals_the_portable_one_bitwise() {
        if !sobol_sse41::available() {
            return; // nothing to compare on this CPU; the portable path is the one in use
        }
        for seed in [0u32, 7, 0x8000_0001] {
            let keys = Sobol4Keys::new(seed);
            for first in (0..2048).chain([SOBOL_BLOCK - 4]) {
                // SAFETY: available() checked above.
                let fast = unsafe { sobol_sse41::sample4(&keys, &SOBOL_TABLE4, first) };
                let portable = keys.sample4(&SOBOL_TABLE4, first);
                for k in 0..4 {
                    assert_eq!(
                        fast[k].to_array().map(f32::to_bits),
                        portable[k].map(f32::to_bits),
                        "seed {seed} sample {}",
                        first + k as u32
                    );
                }
            }
        }
    }

    #[test]
    fn film_lens4_is_the_transpose_of_film_lens() {
        for kind in [
            SamplerKind::Independent,
            SamplerKind::Stratified,
            SamplerKind::Sobol,
        ] {
            let s = PixelSampler::new(kind, 9, 3, 4, 16, 64);
            for first in (0..64)
                .step_by(4)
                .chain([SOBOL_BLOCK - 4, SOBOL_BLOCK - 2, 70_000])
            {
                let rows = s.film_lens4(first);
                for k in 0..4 {
                    let (f, l) = s.film_lens(first + k as u32);
                    let lane = [rows[0][k], rows[1][k], rows[2][k], rows[3][k]].map(f32::to_bits);
                    let one = [f.x, f.y, l.x, l.y].map(f32::to_bits);
                    assert_eq!(lane, one, "{kind:?} first {first} lane {k}");
                }
            }
        }
    }

    /// Occupancy of `cells` equal cells by the first `n` points of `coord` (a cell index).
    fn occupancy(n: u32, cells: usize, coord: impl Fn(u32) -> usize) -> Vec<u32> {
        let mut count = vec![0u32; cells];
        (0..n).for_each(|i| count[coord(i)] += 1);
        count
    }

    /// Whether `pts` (2^m points) projected on dimensions `(a, b)` is a (t, m, 2)-net in base 2:
    /// every elementary box `2^-i × 2^-(m-t-i)` holds exactly 2^t points.
    fn is_net(pts: &[[f32; 4]], a: usize, b: usize, m: u32, t: u32) -> bool {
        let k = m - t;
        (0..=k).all(|ea| {
            let eb = k - ea;
            let c = occupancy(pts.len() as u32, 1 << k, |i| {
                let p = pts[i as usize];
                let x = (p[a] * (1u32 << ea) as f32) as usize;
                let y = (p[b] * (1u32 << eb) as f32) as usize;
                (x << eb) | y
            });
            c.iter().all(|&n| n == 1 << t)
        })
    }

    #[test]
    fn sobol_film_lens_projections_are_nets_and_time_is_stratified() {
        // 2^m samples of one pixel. Every 1-D projection: one point per 2^-m stratum. 2-D
        // projections of Sobol dimensions 0–3 (Joe–Kuo numbers) are (t, m, 2)-nets with the
        // t-values below (measured for m = 4, 6, 8, 10 and pinned here): film (0, 1) always
        // t = 0; film × lens and lens × lens t ≤ 2. Time: one point per 2^-m stratum.
        const T: [(u32, [u32; 6]); 4] = [
            (4, [0, 0, 2, 1, 1, 0]),
            (6, [0, 1, 1, 1, 0, 1]),
            (8, [0, 1, 1, 1, 2, 1]),
            (10, [0, 1, 2, 1, 1, 1]),
        ];
        for (m, t_of_pair) in T {
            let n = 1u32 << m;
            for pixel in 0..4 {
                let s = PixelSampler::new(SamplerKind::Sobol, 42, pixel, 1, 8, n);
                let pts: Vec<[f32; 4]> = (0..n)
                    .map(|i| {
                        let (f, l) = s.film_lens(i);
                        [f.x, f.y, l.x, l.y]
                    })
                    .collect();
                for d in 0..4 {
                    let c = occupancy(n, n as usize, |i| (pts[i as usize][d] * n as f32) as usize);
                    assert_eq!(c, vec![1; n as usize], "m {m} dimension {d}");
                }
                let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
                for ((a, b), t) in pairs.into_iter().zip(t_of_pair) {
                    assert!(
                        is_net(&pts, a, b, m, t),
                        "m {m} projection ({a}, {b}) t {t}"
                    );
                }
                let c = occupancy(n, n as usize, |i| (s.time(i) * n as f32) as usize);
                assert_eq!(c, vec![1; n as usize], "m {m} time");
            }
        }
        // Power twin: independent points are not a (0, 8, 2)-net.
        let s = PixelSampler::new(SamplerKind::Independent, 42, 0, 1, 8, 256);
        let pts: Vec<[f32; 4]> = (0..256)
            .map(|i| {
                let (f, l) = s.film_lens(i);
                [f.x, f.y, l.x, l.y]
            })
            .collect();
        assert!(!is_net(&pts, 0, 1, 8, 0));
    }

    /// |Pearson correlation| of two sample streams over `n` samples × 64 pixels, in units of
    /// its null standard deviation 1/√N.
    fn correlation_z(
        kind: SamplerKind,
        n: u32,
        pick: impl Fn(&PixelSampler, u32) -> (f32, f32),
    ) -> f64 {
        let (mut sx, mut sy, mut sxx, mut syy, mut sxy, mut m) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for pixel in 0..64 {
            let s = PixelSampler::new(kind, 5, pixel % 8, pixel / 8, 8, n);
            for i in 0..n {
                let (x, y) = pick(&s, i);
                let (x, y) = (f64::from(x), f64::from(y));
                sx += x;
                sy += y;
                sxx += x * x;
                syy += y * y;
                sxy += x * y;
                m += 1.0;
            }
        }
        let cov = sxy / m - sx / m * sy / m;
        let r = cov / ((sxx / m - (sx / m).powi(2)) * (syy / m - (sy / m).powi(2))).sqrt();
        r.abs() * m.sqrt()
    }

    #[test]
    fn sobol_dimensions_and_neighbour_pixels_are_decorrelated() {
        // z < 5: two-sided p < 6e-7 per pair under independence (N = 64 × 1024).
        let n = 1024;
        type Pick = fn(&PixelSampler, u32) -> (f32, f32);
        let pairs: [(&str, Pick); 6] = [
            ("film x / lens u", |s, i| {
                (s.film_lens(i).0.x, s.film_lens(i).1.x)
            }),
            ("film y / lens v", |s, i| {
                (s.film_lens(i).0.y, s.film_lens(i).1.y)
            }),
            ("film x / time", |s, i| (s.film_lens(i).0.x, s.time(i))),
            ("lens u / time", |s, i| (s.film_lens(i).1.x, s.time(i))),
            ("time / light u", |s, i| (s.time(i), s.light(i, 0).x)),
            ("lens u / light u", |s, i| {
                (s.film_lens(i).1.x, s.light(i, 0).x)
            }),
        ];
        for (name, pick) in pairs {
            let z = correlation_z(SamplerKind::Sobol, n, pick);
            assert!(z < 5.0, "{name}: z = {z}");
        }
        // Neighbouring pixels: the same sample index must not give correlated lens points.
        let z = correlation_z(SamplerKind::Sobol, n, |s, i| {
            let right = PixelSampler::new(SamplerKind::Sobol, 5, 100, 100, 8, 1024);
            (s.film_lens(i).1.x, right.film_lens(i).1.x)
        });
        assert!(z < 5.0, "neighbour pixels: z = {z}");
    }

    #[test]
    fn decorrelation_check_rejects_a_correlated_stream() {
        // Power twin: time taken from the lens stream, as a sampler that reused a scramble would.
        let z = correlation_z(SamplerKind::Sobol, 1024, |s, i| {
            (
                s.film_lens(i).1.x,
                s.film_lens(i).1.x * 0.9 + s.time(i) * 0.1,
            )
        });
        assert!(z > 5.0, "z = {z}");
    }

    /// P(a · U > c) for U uniform on [0, 1)^4: the sum of scaled uniforms' CDF by
    /// inclusion–exclusion, `F(s) = Σ_J (−1)^|J| (s − Σ_J b)₊ⁿ / (n! Π b)`, after flipping the
    /// negative coefficients (`aU = |a|(1 − U) + a`).
    fn half_space_volume(a: [f64; 4], c: f64) -> f64 {
        let b = a.map(f64::abs);
        let s = c - a.iter().map(|&x| x.min(0.0)).sum::<f64>();
        let mut cdf = 0.0;
        for j in 0u32..16 {
            let shift: f64 = (0..4).filter(|k| j >> k & 1 == 1).map(|k| b[k]).sum();
            let sign = if j.count_ones() % 2 == 0 { 1.0 } else { -1.0 };
            cdf += sign * (s - shift).max(0.0).powi(4);
        }
        1.0 - cdf / (24.0 * b.iter().product::<f64>())
    }

    /// RMSE over 256 pixels of the estimated volume of a 4-D half-space over (film, lens): a
    /// defocused edge, the integrand of a blurred straight edge seen through a square lens.
    fn edge_rmse(kind: SamplerKind, spp: u32) -> f64 {
        let a = [1.0, 0.3, 2.0, -0.7];
        let c = 1.4;
        let exact = half_space_volume(a, c);
        let mse: f64 = (0..256)
            .map(|p| {
                let s = PixelSampler::new(kind, 11, p % 16, p / 16, 16, spp);
                let hits = (0..spp)
                    .filter(|&i| {
                        let (f, l) = s.film_lens(i);
                        let u = [f.x, f.y, l.x, l.y].map(f64::from);
                        (0..4).map(|k| a[k] * u[k]).sum::<f64>() > c
                    })
                    .count();
                (hits as f64 / f64::from(spp) - exact).powi(2)
            })
            .sum::<f64>()
            / 256.0;
        mse.sqrt()
    }

    /// Least-squares slope of log RMSE against log spp.
    fn error_slope(kind: SamplerKind) -> (f64, f64) {
        let ladder = [16u32, 64, 256, 1024];
        let pts: Vec<(f64, f64)> = ladder
            .iter()
            .map(|&n| (f64::from(n).ln(), edge_rmse(kind, n).ln()))
            .collect();
        let (mx, my) = (
            pts.iter().map(|p| p.0).sum::<f64>() / 4.0,
            pts.iter().map(|p| p.1).sum::<f64>() / 4.0,
        );
        let num: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let den: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        (num / den, pts[3].1.exp())
    }

    #[test]
    fn half_space_volume_is_exact() {
        // Symmetry, the corner simplices (volume s⁴/(4! Π b)) and the empty/full cases.
        let close = |a: [f64; 4], c: f64, want: f64| {
            let got = half_space_volume(a, c);
            assert!((got - want).abs() < 1e-12, "{a:?} {c}: {got} vs {want}");
        };
        close([1.0; 4], 2.0, 0.5);
        close([1.0; 4], 3.0, 1.0 / 24.0);
        close([1.0; 4], 1.0, 1.0 - 1.0 / 24.0);
        close([1.0, -1.0, 1.0, -1.0], 0.0, 0.5);
        close([2.0, 1.0, 1.0, 1.0], 4.5, 0.5f64.powi(4) / 48.0);
        close([1.0; 4], 4.0, 0.0);
        close([1.0; 4], 0.0, 1.0);
    }

    #[test]
    fn sobol_error_on_a_defocused_edge_falls_faster_than_independent() {
        // Discontinuous 4-D integrand: randomised QMC gives RMSE ~ N^(−1/2 − 1/(2·4)) = N^−0.625,
        // independent sampling N^−0.5. Each RMSE is over 256 pixels (≈ 4.4 % relative noise,
        // slope noise ≈ 0.015): the −0.56 threshold sits ~4σ from either law.
        let (sobol, sobol_rmse) = error_slope(SamplerKind::Sobol);
        let (indep, indep_rmse) = error_slope(SamplerKind::Independent);
        assert!(sobol < -0.56, "Sobol slope {sobol}");
        // Power twin: the same harness on the independent sampler does not pass.
        assert!(indep > -0.56, "independent slope {indep}");
        assert!(
            sobol_rmse < 0.5 * indep_rmse,
            "{sobol_rmse} vs {indep_rmse} at 1024 spp"
        );
    }
}
