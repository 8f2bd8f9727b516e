//! Deliberately broken fields: the power twins of the hash battery. Each is a real failure mode
//! of shader hashes, made tunable so that one of them sits near the detection threshold.

use super::HashKind;
use super::quality::UnitField;

/// A hash whose value at a fraction `epsilon` of keys repeats its left neighbour's (a "leaky"
/// tile or a reused register): the lag-(1, 0, 0) correlation is `epsilon`, nothing else changes
/// much. With `epsilon` a few standard errors `1/√N` the correlation test sits at its threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leaky {
    /// The hash underneath.
    pub base: HashKind,
    /// Fraction of keys that copy their left neighbour, in [0, 1].
    pub epsilon: f64,
}

impl UnitField for Leaky {
    fn label(&self) -> String {
        format!("twin:leaky({},{})", self.base.name(), self.epsilon)
    }
    fn unit(&self, k: [u32; 3]) -> f32 {
        // An independent coin from the same hash on a scrambled frame coordinate.
        let coin = f64::from(self.base.unit([k[0], k[1], k[2] ^ 0x9E37_79B9]));
        if coin < self.epsilon {
            self.base.unit([k[0].wrapping_sub(1), k[1], k[2]])
        } else {
            self.base.unit(k)
        }
    }
}

/// A hash whose float keeps only `bits` bits (a half-float render target, or a hash with a
/// short period): uniform at coarse bins, wrong at fine ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Quantized {
    /// The hash underneath.
    pub base: HashKind,
    /// Bits kept, 1..=24.
    pub bits: u32,
}

impl UnitField for Quantized {
    fn label(&self) -> String {
        format!("twin:quantized({},{} bits)", self.base.name(), self.bits)
    }
    fn unit(&self, k: [u32; 3]) -> f32 {
        let scale = (1u32 << self.bits) as f32;
        (self.base.unit(k) * scale).floor() / scale
    }
}

/// No hash at all: the linear congruential step of a linear seed,
/// `lcg(19x + 47y + 101z + 131)` (the "seed" linearisation of Jarzynski & Olano 2020 with their
/// `lcg`): correlated neighbours and no avalanche.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinearSeed;

impl UnitField for LinearSeed {
    fn label(&self) -> String {
        "twin:lcg(seed)".into()
    }
    fn unit(&self, k: [u32; 3]) -> f32 {
        let s = 19u32
            .wrapping_mul(k[0])
            .wrapping_add(47u32.wrapping_mul(k[1]))
            .wrapping_add(101u32.wrapping_mul(k[2]))
            .wrapping_add(131);
        let h = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (h >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}
