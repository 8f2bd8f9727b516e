//! The first four `sobol_burley` dimensions as lookup tables, and the per-seed constants of its
//! `sample_4d`: a fork of that crate's internals that stays bitwise equal to it (tested here and
//! pinned by the exact dependency version `sobol_burley = "=0.5.0"`).

use sobol_burley::parts::{Int4, hash, hash_int4, owen_scramble_int4_rev, owen_scramble_rev};
use std::sync::LazyLock;

/// The first four Sobol dimensions (Joe–Kuo direction numbers, as in `sobol_burley`), as two
/// byte-indexed XOR tables over the bit-reversed index: `sobol(r) = lo[r >> 24] ^ hi[(r >> 16) & 255]`
/// by linearity over GF(2). Equal to `sobol_burley::parts::sobol_int4_rev(r, 0)` for every
/// index below 2^16 (tested); 8 KiB, L1-resident, instead of a loop over the index's set bits.
#[repr(C, align(16))]
pub(crate) struct SobolTable4 {
    pub(crate) lo: [[u32; 4]; 256],
    pub(crate) hi: [[u32; 4]; 256],
}

impl std::fmt::Debug for SobolTable4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SobolTable4 { 2 × 256 rows }")
    }
}

impl SobolTable4 {
    /// The unscrambled Sobol point of bit-reversed index `r` (< 2^16 before reversal).
    #[inline(always)]
    pub(crate) fn lookup(&self, r: u32) -> [u32; 4] {
        let lo = self.lo[(r >> 24) as usize];
        let hi = self.hi[((r >> 16) & 0xff) as usize];
        std::array::from_fn(|d| lo[d] ^ hi[d])
    }
}

/// The one table, built on first use.
pub(crate) static SOBOL_TABLE4: LazyLock<SobolTable4> = LazyLock::new(|| {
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
pub(crate) struct Sobol4Keys {
    pub(crate) index_scramble: u32,
    pub(crate) value_scramble: Int4,
}

impl Sobol4Keys {
    /// The same constants `sobol_burley::sample_4d` derives from `seed` (dimension set 0).
    pub(crate) fn new(seed: u32) -> Self {
        let s = seed.wrapping_mul(0x9c8f_2d3b);
        let lanes = [0x912f_69ba, 0x174f_18ab, 0x691e_72ca, 0xb40c_c1b8].map(|c: u32| s ^ c);
        Self {
            index_scramble: hash(seed ^ 0x79c6_8e4a),
            value_scramble: hash_int4(Int4::from(lanes)),
        }
    }

    /// Point `index` (< 2^16) of the 4-D sequence: bitwise equal to `sample_4d(index, 0, seed)`.
    #[inline(always)]
    pub(crate) fn sample(&self, table: &SobolTable4, index: u32) -> [f32; 4] {
        // Burley (2020) §4: shuffle the index by Owen-scrambling its reversed bits.
        let r = owen_scramble_rev(index.reverse_bits(), self.index_scramble);
        self.scramble_point(table.lookup(r))
    }

    /// Points `first..first + 4` (all < 2^16), one row each: the index shuffle runs on four
    /// lanes at once; bitwise equal to four calls of [`Self::sample`].
    #[inline(always)]
    pub(crate) fn sample4(&self, table: &SobolTable4, first: u32) -> [[f32; 4]; 4] {
        let index = Int4::from([first, first + 1, first + 2, first + 3]);
        let scramble = Int4::from([self.index_scramble; 4]);
        let r: [u32; 4] = owen_scramble_int4_rev(index.reverse_bits(), scramble).into();
        r.map(|r| self.scramble_point(table.lookup(r)))
    }

    /// Owen-scramble an unscrambled point and convert it to `[0, 1)⁴`.
    #[inline(always)]
    fn scramble_point(&self, sobol: [u32; 4]) -> [f32; 4] {
        owen_scramble_int4_rev(Int4::from(sobol), self.value_scramble)
            .reverse_bits()
            .to_f32_norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_sobol_equals_sobol_burley_sample_4d_bitwise() {
        for seed in [0u32, 1, 0xdead_beef, 123_456_789] {
            let keys = Sobol4Keys::new(seed);
            for i in (0..4096).chain([40_000, (1 << 16) - 1]) {
                let ours = keys.sample(&SOBOL_TABLE4, i).map(f32::to_bits);
                let theirs = sobol_burley::sample_4d(i, 0, seed).map(f32::to_bits);
                assert_eq!(ours, theirs, "seed {seed} index {i}");
            }
        }
    }

    #[test]
    fn four_lane_index_shuffle_equals_one_at_a_time() {
        let keys = Sobol4Keys::new(0x1234_5678);
        for first in (0..1024).step_by(4).chain([(1 << 16) - 4]) {
            let rows = keys.sample4(&SOBOL_TABLE4, first);
            for (k, row) in rows.iter().enumerate() {
                let one = keys.sample(&SOBOL_TABLE4, first + k as u32);
                assert_eq!(row.map(f32::to_bits), one.map(f32::to_bits), "{first}+{k}");
            }
        }
    }
}
