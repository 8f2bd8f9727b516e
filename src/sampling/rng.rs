//! Portable, seedable random numbers.
//!
//! Results never depend on a thread RNG or on `StdRng` (whose algorithm may change between rand
//! releases). Every generator here is PCG (`rand_pcg`, a value-stable algorithm) seeded from a
//! hash of the user seed and the sample's own keys (pixel, sample index, dimension, ...), so the
//! same inputs give bitwise-identical streams whatever the thread count.

use rand::SeedableRng;
pub use rand_pcg::Pcg64Mcg as CamsimRng;

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
#[must_use]
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Hash a seed and a list of keys into one 64-bit value; order matters.
#[must_use]
#[inline]
pub fn hash_keys(seed: u64, keys: &[u64]) -> u64 {
    keys.iter().fold(mix64(seed), |h, &k| mix64(h ^ mix64(k)))
}

/// A 64-bit key for a name (FNV-1a over its UTF-8 bytes), for use in [`hash_keys`]: lets a
/// seed be derived from (base seed, case name) rather than from small indices.
#[must_use]
pub fn hash_str(name: &str) -> u64 {
    name.bytes().fold(0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01B3)
    })
}

/// A generator for one seed and one stream of keys, e.g. `keyed_rng(seed, &[pixel, sample])`.
#[must_use]
pub fn keyed_rng(seed: u64, keys: &[u64]) -> CamsimRng {
    CamsimRng::seed_from_u64(hash_keys(seed, keys))
}

/// A uniform f64 in [0, 1) from 53 random bits.
#[must_use]
#[inline]
pub fn u64_to_unit_f64(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform f32 in [0, 1) from 24 random bits.
#[must_use]
#[inline]
#[cfg(test)]
pub(crate) fn u32_to_unit_f32(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn keyed_streams_are_value_stable() {
        // Pinned values: changing them is a value-breaking change for every stored reference.
        // SplitMix64's first output from state 0 is the published 0xE220A8397B1DCDAF.
        assert_eq!(mix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(mix64(1), 0x910A_2DEC_8902_5CC1);
        assert_eq!(hash_keys(0, &[]), 0xE220_A839_7B1D_CDAF);
        assert_eq!(hash_keys(0, &[1, 2]), 0xA675_EE67_55C0_7EE5);
        assert_eq!(hash_keys(42, &[7]), 0xED97_1DCF_21BB_5A4C);
        let mut rng = keyed_rng(0, &[1, 2]);
        assert_eq!(
            [rng.next_u64(), rng.next_u64(), rng.next_u64()],
            [
                0x3305_E5B9_F1CB_5F51,
                0x45BC_B734_2F39_F4A7,
                0x951F_E38E_F8CB_7967
            ]
        );
        // Key order matters.
        assert_eq!(keyed_rng(0, &[2, 1]).next_u64(), 0x2EF3_862E_0ACD_A7D3);
    }

    #[test]
    fn name_keys_are_fnv1a() {
        // Published FNV-1a 64 values: the offset basis for "", 0xAF63DC4C8601EC8C for "a".
        assert_eq!(hash_str(""), 0xCBF2_9CE4_8422_2325);
        assert_eq!(hash_str("a"), 0xAF63_DC4C_8601_EC8C);
        assert_eq!(hash_str("aperture"), 0xB47E_0DE6_3E6B_0169);
    }

    #[test]
    fn unit_conversions_stay_below_one() {
        assert!(u64_to_unit_f64(u64::MAX) < 1.0);
        assert!(u32_to_unit_f32(u32::MAX) < 1.0);
        assert_eq!(u64_to_unit_f64(0), 0.0);
        assert_eq!(
            u64_to_unit_f64(0x9E37_79B9_7F4A_7C15),
            0.618_033_988_749_894_8
        );
        assert_eq!(u32_to_unit_f32(0x9E37_79B9), 0.618_033_95);
    }
}
