//! [`sample8`]: eight film × lens points at once with AVX2, dimension-major, for the 8-lane
//! packets. The same integer operations as [`super::sse41::sample4`] on twice the lanes (two
//! points per register, each point's four dimensions in one 128-bit half), then one in-lane
//! 4 × 4 transpose: bitwise equal to the portable path (tested), so images do not depend on
//! the CPU or the packet width.

use super::table::{Sobol4Keys, SobolTable4};
use std::arch::x86_64::{
    __m128i, __m256, __m256i, _mm256_add_epi32, _mm256_and_si256, _mm256_castsi256_ps,
    _mm256_mullo_epi32, _mm256_or_si256, _mm256_set_m128i, _mm256_set1_epi8, _mm256_set1_epi32,
    _mm256_set1_ps, _mm256_setr_epi8, _mm256_setr_epi32, _mm256_shuffle_epi8, _mm256_shuffle_ps,
    _mm256_slli_epi16, _mm256_srli_epi16, _mm256_srli_epi32, _mm256_sub_ps, _mm256_unpackhi_ps,
    _mm256_unpacklo_ps, _mm256_xor_si256,
};

/// Whether this CPU runs [`sample8`] (cached by the detection macro).
pub(crate) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// `sobol_burley::parts::owen_scramble_rev` on eight lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn owen8(mut n: __m256i, s: __m256i) -> __m256i {
    n = _mm256_xor_si256(n, _mm256_mullo_epi32(n, _mm256_set1_epi32(0x3d20_adea)));
    n = _mm256_add_epi32(n, s);
    n = _mm256_mullo_epi32(
        n,
        _mm256_or_si256(_mm256_srli_epi32(s, 16), _mm256_set1_epi32(1)),
    );
    n = _mm256_xor_si256(n, _mm256_mullo_epi32(n, _mm256_set1_epi32(0x0552_6c56)));
    _mm256_xor_si256(n, _mm256_mullo_epi32(n, _mm256_set1_epi32(0x53a2_2864)))
}

/// `u32::reverse_bits` on eight lanes: nibble lookup within bytes, then byte swap per lane
/// (`pshufb` works within each 128-bit half, so both tables are given twice).
#[inline]
#[target_feature(enable = "avx2")]
fn reverse8(v: __m256i) -> __m256i {
    let lut = _mm256_setr_epi8(
        0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15, 0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5,
        13, 3, 11, 7, 15,
    );
    let nib = _mm256_set1_epi8(0x0f);
    let lo = _mm256_and_si256(v, nib);
    let hi = _mm256_and_si256(_mm256_srli_epi16(v, 4), nib);
    let bytes = _mm256_or_si256(
        _mm256_slli_epi16(_mm256_shuffle_epi8(lut, lo), 4),
        _mm256_shuffle_epi8(lut, hi),
    );
    let swap = _mm256_setr_epi8(
        3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8,
        15, 14, 13, 12,
    );
    _mm256_shuffle_epi8(bytes, swap)
}

/// Points `first..first + 8` (all < 2^16) of the 4-D sequence, dimension-major: `out[d][k]` is
/// dimension `d` of point `first + k`, bitwise [`Sobol4Keys::sample`].
#[target_feature(enable = "avx2")]
pub(crate) fn sample8(keys: &Sobol4Keys, table: &SobolTable4, first: u32) -> [[f32; 8]; 4] {
    let i = first as i32;
    let index = _mm256_add_epi32(
        _mm256_set1_epi32(i),
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
    );
    let shuffled = owen8(
        reverse8(index),
        _mm256_set1_epi32(keys.index_scramble as i32),
    );
    // SAFETY: __m256i and [u32; 8] have the same size; every bit pattern is valid.
    let r: [u32; 8] = unsafe { std::mem::transmute(shuffled) };
    let vs: [u32; 4] = keys.value_scramble.into();
    // SAFETY: as above ([u32; 4] and __m128i).
    let vs = unsafe { std::mem::transmute::<[u32; 4], __m128i>(vs) };
    let value_scramble = _mm256_set_m128i(vs, vs);
    // Row j: point j in the low half, point j + 4 in the high half, four dimensions each.
    let mut rows = [_mm256_set1_ps(0.0); 4];
    for (j, row) in rows.iter_mut().enumerate() {
        *row = scrambled_pair(table.lookup(r[j]), table.lookup(r[j + 4]), value_scramble);
    }
    // In-lane 4 × 4 transpose: dimension d of points 0–3 in the low half, 4–7 in the high.
    let t0 = _mm256_unpacklo_ps(rows[0], rows[1]);
    let t1 = _mm256_unpackhi_ps(rows[0], rows[1]);
    let t2 = _mm256_unpacklo_ps(rows[2], rows[3]);
    let t3 = _mm256_unpackhi_ps(rows[2], rows[3]);
    let dims = [
        _mm256_shuffle_ps::<0x44>(t0, t2),
        _mm256_shuffle_ps::<0xee>(t0, t2),
        _mm256_shuffle_ps::<0x44>(t1, t3),
        _mm256_shuffle_ps::<0xee>(t1, t3),
    ];
    // SAFETY: [__m256; 4] and [[f32; 8]; 4] have the same size; every bit pattern is valid.
    unsafe { std::mem::transmute::<[__m256; 4], [[f32; 8]; 4]>(dims) }
}

/// Two unscrambled points (low and high half) Owen-scrambled and converted to `[0, 1)⁴` each.
#[inline]
#[target_feature(enable = "avx2")]
fn scrambled_pair(lo: [u32; 4], hi: [u32; 4], value_scramble: __m256i) -> __m256 {
    // SAFETY: [u32; 4] and __m128i have the same size; every bit pattern is valid.
    let (lo, hi) = unsafe {
        (
            std::mem::transmute::<[u32; 4], __m128i>(lo),
            std::mem::transmute::<[u32; 4], __m128i>(hi),
        )
    };
    let bits = reverse8(owen8(_mm256_set_m128i(hi, lo), value_scramble));
    // sobol_burley::parts::u32_to_f32_norm: 23 bits into [1, 2), minus 1.
    let one = _mm256_or_si256(_mm256_srli_epi32(bits, 9), _mm256_set1_epi32(0x3f80_0000));
    _mm256_sub_ps(_mm256_castsi256_ps(one), _mm256_set1_ps(1.0))
}

#[cfg(test)]
mod tests {
    use super::super::table::SOBOL_TABLE4;
    use super::*;

    #[test]
    fn avx2_sobol_kernel_equals_the_portable_one_bitwise() {
        if !available() {
            return; // nothing to compare on this CPU; the 4-lane kernels are the ones in use
        }
        for seed in [0u32, 7, 0x8000_0001, 0xdead_beef] {
            let keys = Sobol4Keys::new(seed);
            for first in (0..4096).step_by(8).chain([(1 << 16) - 8, 40_001]) {
                // SAFETY: available() checked above.
                let fast = unsafe { sample8(&keys, &SOBOL_TABLE4, first) };
                for (k, s) in (first..first + 8).enumerate() {
                    let one = keys.sample(&SOBOL_TABLE4, s);
                    for (d, (lanes, want)) in fast.iter().zip(one).enumerate() {
                        assert_eq!(
                            lanes[k].to_bits(),
                            want.to_bits(),
                            "seed {seed} sample {s} dimension {d}"
                        );
                    }
                }
            }
        }
    }
}
