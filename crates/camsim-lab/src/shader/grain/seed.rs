//! The seed's film grain: additive per-pixel hash noise, stronger in shadows, new every frame,
//! keyed on pixel coordinates.
//!
//! As implemented (`papers/film-grain.md` §1): for pixel `(x, y)` of frame `f` with linear
//! colour `c` and Rec. 709 luminance `Y = 0.2126 R + 0.7152 G + 0.0722 B`,
//!
//! `c' = c + I·w(Y)·(h(x, y, f) − ½)`,   `w(Y) = 1 − clamp(Y, 0, 1)`,
//!
//! the same (monochrome) offset on all three channels, `h` the crate's winning hash
//! ([`crate::shader::hash::WINNER`]) as a float in `[0, 1)` with 24 bits. Hence
//! - mean: `E[c' − c] = −I·w(Y)·2⁻²⁵` (the 24-bit floor; no clamping, so nothing else);
//! - variance: `Var[c' − c] = I²·w(Y)²/12` (uniform noise of width `I·w`), 0 at `Y ≥ 1`;
//! - spatial and temporal correlation: those of the hash (none, `validation/shader/hash_table.md`).
//!
//! `I` is the intensity: 0.02–0.05 subtle, 0.1 and up stylised (the seed's ranges).

use crate::shader::hash::{HashKind, WINNER};

/// Rec. 709 / sRGB luminance of linear RGB.
#[must_use]
#[inline]
pub fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// How the hash is keyed in space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpatialKey {
    /// The pixel's integer coordinates (the seed's advice): grain at screen resolution.
    Pixel,
    /// Texture coordinates quantised to a `grid_px × grid_px` lattice,
    /// `floor((x + ½)/W · grid_px)`: grain at a fixed resolution whatever the screen's. The seed
    /// warns against it; kept as the power twin (neighbours share a cell when `grid_px < W`).
    Uv {
        /// Lattice cells per image width and height.
        grid_px: u32,
    },
}

/// How the hash is keyed in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeKey {
    /// The frame number (the seed's property "temporally varying").
    Frame,
    /// The same pattern every frame (power twin).
    Constant,
    /// A static overlay on a fraction of pixels: with probability `fraction` (a coin from an
    /// independent hash of the pixel) the pixel uses frame 0's value (power twin: frame-to-frame
    /// correlation `fraction²`).
    PartlyStatic {
        /// Fraction of pixels whose grain is frozen, in [0, 1].
        fraction: f32,
    },
}

/// Luminance weighting `w(Y)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LuminanceCurve {
    /// `1 − clamp(Y, 0, 1)` (the model).
    Linear,
    /// `(1 − clamp(Y, 0, 1))^p` (power twin for `p ≠ 1`).
    Power(f32),
    /// `1` (power twin: no luminance dependence).
    Flat,
}

impl LuminanceCurve {
    /// `w(Y)`.
    #[must_use]
    pub fn weight(self, y: f32) -> f32 {
        let d = 1.0 - y.clamp(0.0, 1.0);
        match self {
            LuminanceCurve::Linear => d,
            LuminanceCurve::Power(p) => d.powf(p),
            LuminanceCurve::Flat => 1.0,
        }
    }
}

/// Why a grain setting is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeedGrainError {
    /// Intensity outside [0, 1].
    #[error("intensity must be a finite number in [0, 1], got {0}")]
    Intensity(f32),
    /// UV grid of 0 cells.
    #[error("UV grid must have at least 1 cell, got 0")]
    EmptyGrid,
    /// Static fraction outside [0, 1].
    #[error("static fraction must be in [0, 1], got {0}")]
    Fraction(f32),
}

/// The seed's grain model with its keying choices (the defaults are the model; the other
/// variants are its power twins).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedGrain {
    intensity: f32,
    spatial: SpatialKey,
    time: TimeKey,
    curve: LuminanceCurve,
    hash: HashKind,
    clamp_output: bool,
    quantize_bits: Option<u32>,
    frame_offset: u32,
}

impl SeedGrain {
    /// The model with intensity `I ∈ [0, 1]` (0.02–0.05 subtle, ≥ 0.1 stylised): pixel keys,
    /// frame in the hash, linear luminance curve, the winning hash, no clamping.
    pub fn new(intensity: f32) -> Result<Self, SeedGrainError> {
        if !(intensity.is_finite() && (0.0..=1.0).contains(&intensity)) {
            return Err(SeedGrainError::Intensity(intensity));
        }
        Ok(Self {
            intensity,
            spatial: SpatialKey::Pixel,
            time: TimeKey::Frame,
            curve: LuminanceCurve::Linear,
            hash: WINNER,
            clamp_output: false,
            quantize_bits: None,
            frame_offset: 0,
        })
    }

    /// The same grain with another seed: frame `f` is hashed as `f + seed·0x9E3779B9` (wrapping),
    /// so seed 0 is the model and different seeds give different sequences.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.frame_offset = (seed as u32).wrapping_mul(0x9E37_79B9);
        self
    }

    /// The same grain with another spatial keying.
    pub fn with_spatial(mut self, spatial: SpatialKey) -> Result<Self, SeedGrainError> {
        if let SpatialKey::Uv { grid_px: 0 } = spatial {
            return Err(SeedGrainError::EmptyGrid);
        }
        self.spatial = spatial;
        Ok(self)
    }

    /// The same grain with another time keying.
    pub fn with_time(mut self, time: TimeKey) -> Result<Self, SeedGrainError> {
        if let TimeKey::PartlyStatic { fraction } = time
            && !(0.0..=1.0).contains(&fraction)
        {
            return Err(SeedGrainError::Fraction(fraction));
        }
        self.time = time;
        Ok(self)
    }

    /// The same grain with another luminance curve.
    #[must_use]
    pub fn with_curve(mut self, curve: LuminanceCurve) -> Self {
        self.curve = curve;
        self
    }

    /// The same grain with another hash.
    #[must_use]
    pub fn with_hash(mut self, hash: HashKind) -> Self {
        self.hash = hash;
        self
    }

    /// Clamp the output to `[0, 1]` (a display-referred shader): biased in deep shadows.
    #[must_use]
    pub fn with_clamp(mut self, clamp: bool) -> Self {
        self.clamp_output = clamp;
        self
    }

    /// Keep only `bits` bits of the noise (an 8-bit grain texture), `None` = all 24.
    #[must_use]
    pub fn with_quantized_noise(mut self, bits: Option<u32>) -> Self {
        self.quantize_bits = bits.map(|b| b.clamp(1, 24));
        self
    }

    /// Intensity `I`.
    #[must_use]
    pub fn intensity(&self) -> f32 {
        self.intensity
    }

    /// The noise `h − ½ ∈ [−½, ½)` at pixel `(x, y)` of a `width × height` image, frame `frame`.
    #[must_use]
    pub fn noise(&self, x: u32, y: u32, width: u32, height: u32, frame: u32) -> f32 {
        let (kx, ky) = match self.spatial {
            SpatialKey::Pixel => (x, y),
            SpatialKey::Uv { grid_px } => {
                let cell = |p: u32, n: u32| {
                    (((p as f32 + 0.5) / n as f32) * grid_px as f32).floor() as u32
                };
                (cell(x, width), cell(y, height))
            }
        };
        let frame = frame.wrapping_add(self.frame_offset);
        let kz = match self.time {
            TimeKey::Frame => frame,
            TimeKey::Constant => 0,
            TimeKey::PartlyStatic { fraction } => {
                let coin = self.hash.unit([kx, ky, 0x5EED_0000]);
                if coin < fraction { 0 } else { frame }
            }
        };
        let mut h = self.hash.unit([kx, ky, kz]);
        if let Some(b) = self.quantize_bits {
            let s = (1u32 << b) as f32;
            h = (h * s).floor() / s;
        }
        h - 0.5
    }

    /// Apply the grain to one pixel's linear colour.
    #[must_use]
    pub fn apply(
        &self,
        c: [f32; 3],
        x: u32,
        y: u32,
        width: u32,
        height: u32,
        frame: u32,
    ) -> [f32; 3] {
        let a = self.intensity * self.curve.weight(luminance(c));
        let n = a * self.noise(x, y, width, height, frame);
        c.map(|v| {
            let o = v + n;
            if self.clamp_output {
                o.clamp(0.0, 1.0)
            } else {
                o
            }
        })
    }

    /// Apply to a whole image (row-major RGB, row 0 at the top).
    #[must_use]
    pub fn apply_image(
        &self,
        rgb: &[[f32; 3]],
        width: u32,
        height: u32,
        frame: u32,
    ) -> Vec<[f32; 3]> {
        rgb.iter()
            .enumerate()
            .map(|(i, &c)| {
                let (x, y) = ((i % width as usize) as u32, (i / width as usize) as u32);
                self.apply(c, x, y, width, height, frame)
            })
            .collect()
    }

    /// The documented variance `I²·w(Y)²/12` of the offset at luminance `Y` (model curve).
    #[must_use]
    pub fn model_variance(intensity: f64, y: f64) -> f64 {
        let a = intensity * (1.0 - y.clamp(0.0, 1.0));
        a * a / 12.0
    }

    /// The documented mean offset `−I·w(Y)·2⁻²⁵` at luminance `Y` (model curve, 24-bit hash).
    #[must_use]
    pub fn model_bias(intensity: f64, y: f64) -> f64 {
        -intensity * (1.0 - y.clamp(0.0, 1.0)) * 2f64.powi(-25)
    }

    /// The bias of the clamped variant on a grey level `g ∈ [0, 1]` (offset uniform on
    /// `[−a/2, a/2]`, `a = I·(1 − g)`): `(a/2 − g)²/(2a)` when `g < a/2`, symmetric near 1, else 0
    /// (the continuous-noise limit).
    #[must_use]
    pub fn clamp_bias(intensity: f64, g: f64) -> f64 {
        let a = intensity * (1.0 - g.clamp(0.0, 1.0));
        if a <= 0.0 {
            return 0.0;
        }
        let low = if g < a / 2.0 {
            (a / 2.0 - g).powi(2) / (2.0 * a)
        } else {
            0.0
        };
        let high = if g > 1.0 - a / 2.0 {
            (g + a / 2.0 - 1.0).powi(2) / (2.0 * a)
        } else {
            0.0
        };
        low - high
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_validate() {
        assert!(SeedGrain::new(0.05).is_ok());
        assert_eq!(SeedGrain::new(1.5), Err(SeedGrainError::Intensity(1.5)));
        assert!(SeedGrain::new(f32::NAN).is_err());
        let g = SeedGrain::new(0.1).unwrap();
        assert_eq!(
            g.with_spatial(SpatialKey::Uv { grid_px: 0 }),
            Err(SeedGrainError::EmptyGrid)
        );
        assert!(
            g.with_time(TimeKey::PartlyStatic { fraction: 2.0 })
                .is_err()
        );
    }

    #[test]
    fn white_gets_no_grain_and_black_gets_full_width() {
        let g = SeedGrain::new(0.1).unwrap();
        assert_eq!(g.apply([1.0; 3], 3, 4, 16, 16, 0), [1.0; 3]);
        let o = g.apply([0.0; 3], 3, 4, 16, 16, 0);
        assert!(o[0].abs() <= 0.05 && o[0] == o[1] && o[1] == o[2]);
    }

    #[test]
    fn uv_keys_share_cells_when_the_grid_is_coarser_than_the_screen() {
        let g = SeedGrain::new(0.1)
            .unwrap()
            .with_spatial(SpatialKey::Uv { grid_px: 8 })
            .unwrap();
        // 16 px wide, 8 cells: pixels 0 and 1 share cell 0.
        assert_eq!(g.noise(0, 0, 16, 16, 0), g.noise(1, 0, 16, 16, 0));
        assert_ne!(g.noise(1, 0, 16, 16, 0), g.noise(2, 0, 16, 16, 0));
    }

    #[test]
    fn clamp_bias_formula_limits() {
        assert_eq!(SeedGrain::clamp_bias(0.1, 0.5), 0.0);
        // g = 0: a = I; bias = (a/2)²/(2a) = a/8.
        assert!((SeedGrain::clamp_bias(0.1, 0.0) - 0.1 / 8.0).abs() < 1e-15);
    }
}
