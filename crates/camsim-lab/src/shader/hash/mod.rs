//! Hash functions for stochastic shading, as GPUs compute them, and the measurements that say
//! which ones are fit for film grain and which for aperture and time sampling
//! (`papers/jarzynski-olano-2020-gpu-hashes.md`).
//!
//! - [`functions`]: the hashes (sine, PCG, pcg3d, pcg4d, xxhash32, Wang, iqint3, Hugo Elias).
//! - [`HashKind`]: one name per hash and one way to key it with a pixel and a frame.
//! - [`quality`]: χ² uniformity, serial and neighbour correlation, avalanche, large coordinates.
//! - [`stream`]: the byte stream fed to Debian's `dieharder`.
//!
//! Every hash here takes a 3-D integer key `(x, y, z)`: pixel column, pixel row and frame (or
//! sample index). It returns the float a shader would use, in `[0, 1)`, with 24 bits of
//! resolution at most: integer hashes as `(h >> 8)·2⁻²⁴` (the exact conversion; the common
//! `float(h)/float(0xffffffff)` rounds the top 128 values to 1.0), the sine hash as its `fract`.

pub mod functions;
pub mod quality;
pub mod stream;
pub mod table;
pub mod twins;

use functions::{
    hugo_elias, iqint3, pcg, pcg3d, pcg4d, sin_hash, sin_hash_fast, wang, xxhash32_3d,
};
use serde::Serialize;

/// The hash that film grain and every shader-style sampler in camsim use: it passes every test
/// of the quality table (`validation/shader/hash_table.md`), including `dieharder`, and needs one
/// call for three outputs.
pub const WINNER: HashKind = HashKind::Pcg3d;

/// One of the hashes under study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HashKind {
    /// `fract(sin(dot(p, k))·43758.5453)` on the pixel centre `(x + ½, y + ½, z)`, f32, libm sine.
    Sin,
    /// The same with a GPU-style fast sine (f32 range reduction).
    SinFast,
    /// PCG, nested: `pcg(x + pcg(y + pcg(z)))`.
    Pcg,
    /// `pcg3d(x, y, z).x`.
    Pcg3d,
    /// `pcg4d(x, y, z, 0).x`.
    Pcg4d,
    /// `xxhash32(x, y, z)` (three-lane form of Jarzynski & Olano 2020).
    Xxhash32,
    /// Wang, nested: `wang(x + wang(y + wang(z)))`.
    Wang,
    /// iqint3, nested for the frame: `iqint3(iqint3(x, y), z)`.
    Iqint3,
    /// Hugo Elias / iq "Integer Hash - I", nested like [`HashKind::Pcg`].
    HugoElias,
}

impl HashKind {
    /// Every hash, in table order.
    pub const ALL: [HashKind; 9] = [
        HashKind::Sin,
        HashKind::SinFast,
        HashKind::Pcg,
        HashKind::Pcg3d,
        HashKind::Pcg4d,
        HashKind::Xxhash32,
        HashKind::Wang,
        HashKind::Iqint3,
        HashKind::HugoElias,
    ];

    /// Short name (`sin`, `pcg3d`, ...), as on the command line.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            HashKind::Sin => "sin",
            HashKind::SinFast => "sin-fast",
            HashKind::Pcg => "pcg",
            HashKind::Pcg3d => "pcg3d",
            HashKind::Pcg4d => "pcg4d",
            HashKind::Xxhash32 => "xxhash32",
            HashKind::Wang => "wang",
            HashKind::Iqint3 => "iqint3",
            HashKind::HugoElias => "hugo-elias",
        }
    }

    /// The hash named `name` (see [`Self::name`]).
    #[must_use]
    pub fn from_name(name: &str) -> Option<HashKind> {
        Self::ALL.into_iter().find(|h| h.name() == name)
    }

    /// Whether the hash works on floats (its output has at most 24 significant bits and depends
    /// on f32 rounding of the key).
    #[must_use]
    pub const fn is_float(self) -> bool {
        matches!(self, HashKind::Sin | HashKind::SinFast)
    }

    /// The 32-bit output of an integer hash for key `k`; `None` for the float hashes.
    #[must_use]
    #[inline]
    pub fn u32_of(self, k: [u32; 3]) -> Option<u32> {
        let [x, y, z] = k;
        Some(match self {
            HashKind::Sin | HashKind::SinFast => return None,
            HashKind::Pcg => pcg(x.wrapping_add(pcg(y.wrapping_add(pcg(z))))),
            HashKind::Pcg3d => pcg3d(k)[0],
            HashKind::Pcg4d => pcg4d([x, y, z, 0])[0],
            HashKind::Xxhash32 => xxhash32_3d(k),
            HashKind::Wang => wang(x.wrapping_add(wang(y.wrapping_add(wang(z))))),
            HashKind::Iqint3 => iqint3([iqint3([x, y]), z]),
            HashKind::HugoElias => {
                hugo_elias(x.wrapping_add(hugo_elias(y.wrapping_add(hugo_elias(z)))))
            }
        })
    }

    /// The float in `[0, 1)` a shader gets for key `k` (module docs).
    #[must_use]
    #[inline]
    pub fn unit(self, k: [u32; 3]) -> f32 {
        match self {
            HashKind::Sin => clamp_below_one(sin_hash(pixel_centre(k))),
            HashKind::SinFast => clamp_below_one(sin_hash_fast(pixel_centre(k))),
            _ => {
                let h = self.u32_of(k).unwrap_or_default();
                (h >> 8) as f32 * (1.0 / 16_777_216.0)
            }
        }
    }

    /// The 24 bits that reach the float: `floor(unit·2²⁴)`.
    #[must_use]
    #[inline]
    pub fn bits24(self, k: [u32; 3]) -> u32 {
        (self.unit(k) * 16_777_216.0) as u32
    }
}

/// `(x + ½, y + ½, z)` as f32: `gl_FragCoord` of the pixel, and the frame.
#[inline]
fn pixel_centre(k: [u32; 3]) -> [f32; 3] {
    [k[0] as f32 + 0.5, k[1] as f32 + 0.5, k[2] as f32]
}

/// `fract` can round to exactly 1.0 for tiny negative inputs; keep the documented range.
#[inline]
fn clamp_below_one(u: f32) -> f32 {
    if u >= 1.0 {
        1.0 - f32::EPSILON / 2.0
    } else {
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_units_stay_in_range() {
        for h in HashKind::ALL {
            assert_eq!(HashKind::from_name(h.name()), Some(h));
            for i in 0..1000u32 {
                let u = h.unit([i, i.wrapping_mul(7), i / 3]);
                assert!((0.0..1.0).contains(&u), "{} gave {u}", h.name());
                assert!(h.bits24([i, 1, 2]) < 1 << 24);
            }
        }
        assert_eq!(HashKind::from_name("nope"), None);
    }

    #[test]
    fn integer_hashes_keep_their_top_24_bits() {
        for h in HashKind::ALL.into_iter().filter(|h| !h.is_float()) {
            let k = [12, 34, 56];
            assert_eq!(h.bits24(k), h.u32_of(k).unwrap() >> 8);
        }
        assert_eq!(HashKind::Sin.u32_of([1, 2, 3]), None);
    }
}
