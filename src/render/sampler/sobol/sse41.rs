//! [`Sobol4Keys::sample4`] with SSE4.1 `pmulld` and SSSE3 `pshufb` bit reversal, for CPUs that
//! have them (detected at run time; the baseline x86-64 target lacks both, so `sobol_burley`'s
//! `Int4` emulates the 32-bit multiply and reverses bits in five mask-and-shift rounds). Pure
//! integer arithmetic: bitwise equal to the portable path (tested), so images do not depend on
//! the CPU.

use super::table::{Sobol4Keys, SobolTable4};
use glam::Vec4;
use std::arch::x86_64::{
    __m128i, _mm_add_epi32, _mm_and_si128, _mm_castsi128_ps, _mm_mullo_epi32, _mm_or_si128,
    _mm_set1_epi8, _mm_set1_epi32, _mm_set1_ps, _mm_setr_epi8, _mm_setr_epi32, _mm_shuffle_epi8,
    _mm_slli_epi16, _mm_srli_epi16, _mm_srli_epi32, _mm_sub_ps, _mm_xor_si128,
};

/// Whether this CPU runs [`sample4`] (cached by the detection macro).
pub(crate) fn available() -> bool {
    std::arch::is_x86_feature_detected!("sse4.1") && std::arch::is_x86_feature_detected!("ssse3")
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
pub(crate) fn sample4(keys: &Sobol4Keys, table: &SobolTable4, first: u32) -> [Vec4; 4] {
    let i = first as i32;
    let index = _mm_setr_epi32(i, i + 1, i + 2, i + 3);
    let shuffled = owen4(reverse4(index), _mm_set1_epi32(keys.index_scramble as i32));
    // SAFETY: __m128i and [u32; 4] have the same size; every bit pattern is valid.
    let r: [u32; 4] = unsafe { std::mem::transmute(shuffled) };
    let value_scramble: [u32; 4] = keys.value_scramble.into();
    // SAFETY: as above.
    let value_scramble: __m128i = unsafe { std::mem::transmute(value_scramble) };
    r.map(|r| {
        // SAFETY: as above.
        let sobol: __m128i = unsafe { std::mem::transmute(table.lookup(r)) };
        let bits = reverse4(owen4(sobol, value_scramble));
        // sobol_burley::parts::u32_to_f32_norm: 23 bits into [1, 2), minus 1.
        let one = _mm_or_si128(_mm_srli_epi32(bits, 9), _mm_set1_epi32(0x3f80_0000));
        Vec4::from(_mm_sub_ps(_mm_castsi128_ps(one), _mm_set1_ps(1.0)))
    })
}

#[cfg(test)]
mod tests {
    use super::super::table::SOBOL_TABLE4;
    use super::*;

    #[test]
    fn sse41_sobol_kernel_equals_the_portable_one_bitwise() {
        if !available() {
            return; // nothing to compare on this CPU; the portable path is the one in use
        }
        for seed in [0u32, 7, 0x8000_0001] {
            let keys = Sobol4Keys::new(seed);
            for first in (0..2048).chain([(1 << 16) - 4]) {
                // SAFETY: available() checked above.
                let fast = unsafe { sample4(&keys, &SOBOL_TABLE4, first) };
                let portable = keys.sample4(&SOBOL_TABLE4, first);
                for (k, (f, p)) in fast.iter().zip(portable).enumerate() {
                    assert_eq!(
                        f.to_array().map(f32::to_bits),
                        p.map(f32::to_bits),
                        "seed {seed} sample {}",
                        first + k as u32
                    );
                }
            }
        }
    }
}
