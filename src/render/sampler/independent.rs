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

/// [`pair`] of samples `first..first + 8` for two pairs at once (film, lens) on AVX2, as four
/// 8-lane rows `[pair 0 x, pair 0 y, pair 1 x, pair 1 y]`. Integer arithmetic and exact
/// conversions only: bitwise equal to [`pair`] (tested).
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn pairs8(keys: [u64; 2], first: u32) -> [[f32; 8]; 4] {
    use std::arch::x86_64::*;
    // Lane-wise u64 × constant, wrapping: lo·lo + ((hi·lo + lo·hi) << 32). Plain functions
    // (not closures) with `inline(always)`, so they inline into this AVX2 function.
    #[inline(always)]
    fn mul(a: __m256i, c: u64) -> __m256i {
        // SAFETY: reached only from `pairs8`, which runs with AVX2.
        unsafe {
            let clo = _mm256_set1_epi64x((c & 0xffff_ffff) as i64);
            let chi = _mm256_set1_epi64x((c >> 32) as i64);
            let cross = _mm256_add_epi64(
                _mm256_mul_epu32(_mm256_srli_epi64::<32>(a), clo),
                _mm256_mul_epu32(a, chi),
            );
            _mm256_add_epi64(_mm256_mul_epu32(a, clo), _mm256_slli_epi64::<32>(cross))
        }
    }
    #[inline(always)]
    fn mix(z: __m256i) -> __m256i {
        // SAFETY: as `mul`.
        unsafe {
            let z = _mm256_add_epi64(z, _mm256_set1_epi64x(0x9E37_79B9_7F4A_7C15u64 as i64));
            let z = mul(
                _mm256_xor_si256(z, _mm256_srli_epi64::<30>(z)),
                0xBF58_476D_1CE4_E5B9,
            );
            let z = mul(
                _mm256_xor_si256(z, _mm256_srli_epi64::<27>(z)),
                0x94D0_49BB_1331_11EB,
            );
            _mm256_xor_si256(z, _mm256_srli_epi64::<31>(z))
        }
    }
    let f = i64::from(first);
    let idx = [
        _mm256_setr_epi64x(f, f + 1, f + 2, f + 3),
        _mm256_setr_epi64x(f + 4, f + 5, f + 6, f + 7),
    ];
    let scale = _mm256_set1_ps(1.0 / (1u32 << 24) as f32);
    // The low 32 bits of each u64 lane of a and b, as 8 lanes (a's four, then b's).
    let even = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
    let pack = |a: __m256i, b: __m256i| {
        _mm256_permute2x128_si256::<0x20>(
            _mm256_permutevar8x32_epi32(a, even),
            _mm256_permutevar8x32_epi32(b, even),
        )
    };
    let low24 = _mm256_set1_epi64x(0xff_ffff);
    let mut out = [[0.0f32; 8]; 4];
    for (p, &key) in keys.iter().enumerate() {
        let k = _mm256_set1_epi64x(key as i64);
        let h = [
            mix(_mm256_xor_si256(k, mul(idx[0], 0xd6e8_feb8_6659_fd93))),
            mix(_mm256_xor_si256(k, mul(idx[1], 0xd6e8_feb8_6659_fd93))),
        ];
        let hi = pack(_mm256_srli_epi64::<40>(h[0]), _mm256_srli_epi64::<40>(h[1]));
        let lo = pack(_mm256_and_si256(h[0], low24), _mm256_and_si256(h[1], low24));
        for (row, v) in [(2 * p, hi), (2 * p + 1, lo)] {
            let x = _mm256_mul_ps(_mm256_cvtepi32_ps(v), scale);
            // SAFETY: same size, every bit pattern valid.
            out[row] = unsafe { std::mem::transmute::<__m256, [f32; 8]>(x) };
        }
    }
    out
}

/// [`pair`] of samples `first..first + 16` for two pairs at once (film, lens) on AVX-512 (F and
/// DQ's 64-bit multiply), as four 16-lane rows like [`pairs8`]'s. Bitwise equal to [`pair`]
/// (tested).
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
pub(super) fn pairs16(keys: [u64; 2], first: u32) -> [[f32; 16]; 4] {
    use std::arch::x86_64::*;
    #[inline(always)]
    fn mul(a: __m512i, c: u64) -> __m512i {
        // SAFETY: reached only from `pairs16`, which runs with AVX-512F and DQ.
        unsafe { _mm512_mullo_epi64(a, _mm512_set1_epi64(c as i64)) }
    }
    #[inline(always)]
    fn mix(z: __m512i) -> __m512i {
        // SAFETY: as `mul`.
        unsafe {
            let z = _mm512_add_epi64(z, _mm512_set1_epi64(0x9E37_79B9_7F4A_7C15u64 as i64));
            let z = mul(
                _mm512_xor_si512(z, _mm512_srli_epi64::<30>(z)),
                0xBF58_476D_1CE4_E5B9,
            );
            let z = mul(
                _mm512_xor_si512(z, _mm512_srli_epi64::<27>(z)),
                0x94D0_49BB_1331_11EB,
            );
            _mm512_xor_si512(z, _mm512_srli_epi64::<31>(z))
        }
    }
    let f = i64::from(first);
    let idx = [
        _mm512_setr_epi64(f, f + 1, f + 2, f + 3, f + 4, f + 5, f + 6, f + 7),
        _mm512_setr_epi64(f + 8, f + 9, f + 10, f + 11, f + 12, f + 13, f + 14, f + 15),
    ];
    let scale = _mm512_set1_ps(1.0 / (1u32 << 24) as f32);
    let low24 = _mm512_set1_epi64(0xff_ffff);
    let mut out = [[0.0f32; 16]; 4];
    for (p, &key) in keys.iter().enumerate() {
        let k = _mm512_set1_epi64(key as i64);
        let h = [
            mix(_mm512_xor_si512(k, mul(idx[0], 0xd6e8_feb8_6659_fd93))),
            mix(_mm512_xor_si512(k, mul(idx[1], 0xd6e8_feb8_6659_fd93))),
        ];
        // The low 32 bits of each u64 lane, a's eight then b's: truncating u64 → u32 moves.
        let pack = |a: __m512i, b: __m512i| {
            let (a, b) = (_mm512_cvtepi64_epi32(a), _mm512_cvtepi64_epi32(b));
            _mm512_inserti64x4::<1>(_mm512_castsi256_si512(a), b)
        };
        let hi = pack(_mm512_srli_epi64::<40>(h[0]), _mm512_srli_epi64::<40>(h[1]));
        let lo = pack(_mm512_and_si512(h[0], low24), _mm512_and_si512(h[1], low24));
        for (row, v) in [(2 * p, hi), (2 * p + 1, lo)] {
            let x = _mm512_mul_ps(_mm512_cvtepi32_ps(v), scale);
            // SAFETY: same size, every bit pattern valid.
            out[row] = unsafe { std::mem::transmute::<__m512, [f32; 16]>(x) };
        }
    }
    out
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    #[test]
    fn avx2_pairs_equal_the_scalar_ones_bitwise() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        for keys in [[0u64, 1], [0x1234_5678_9abc_def0, u64::MAX]] {
            for first in [0u32, 8, 1000, u32::MAX - 7] {
                // SAFETY: AVX2 checked above.
                let rows = unsafe { pairs8(keys, first) };
                for (p, &key) in keys.iter().enumerate() {
                    let lanes = rows[2 * p].iter().zip(&rows[2 * p + 1]);
                    for (k, (x, y)) in lanes.enumerate() {
                        let v = pair(key, first + k as u32);
                        assert_eq!((x.to_bits(), y.to_bits()), (v.x.to_bits(), v.y.to_bits()));
                    }
                }
            }
        }
    }

    #[test]
    fn avx512_pairs_equal_the_scalar_ones_bitwise() {
        if !crate::lanes::avx512_available() {
            return;
        }
        for keys in [[0u64, 1], [0x1234_5678_9abc_def0, u64::MAX]] {
            for first in [0u32, 16, 1000, u32::MAX - 15] {
                // SAFETY: AVX-512F and DQ checked above.
                let rows = unsafe { pairs16(keys, first) };
                for (p, &key) in keys.iter().enumerate() {
                    let lanes = rows[2 * p].iter().zip(&rows[2 * p + 1]);
                    for (k, (x, y)) in lanes.enumerate() {
                        let v = pair(key, first + k as u32);
                        assert_eq!((x.to_bits(), y.to_bits()), (v.x.to_bits(), v.y.to_bits()));
                    }
                }
            }
        }
    }
}
