//! 8-bit PNGs, all through one encoder ([`write_png8`]): render previews, signed heat maps
//! (z-scores), and grey or RGB plots that callers draw themselves.

use super::IoError;
use super::atomic::write_bytes_atomic;
use crate::image::Image;
use std::path::Path;

/// The sRGB transfer function (IEC 61966-2-1): linear `x ∈ [0,1]` → encoded value in `[0,1]`:
/// `12.92·x` for `x ≤ 0.0031308`, else `1.055·x^(1/2.4) − 0.055`.
#[must_use]
pub(crate) fn srgb_transfer(x: f64) -> f64 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear value → 8-bit sRGB code, clamped to `[0, 1]` first (NaN → 0), rounded to nearest.
///
/// Looked up, not computed: the code of `x` is the number of 255 thresholds at or below `x`
/// (each the smallest f32 whose code by the formula reaches the next value), bitwise the formula
/// `round(255 · srgb(clamp(x, 0, 1)))` (a `powf` per value was half of a preview's cost).
#[must_use]
pub fn linear_to_srgb8(x: f32) -> u8 {
    // NaN and every x below the first threshold (negatives, −0) count none: code 0.
    srgb8_thresholds().partition_point(|&t| t <= x) as u8
}

/// [`linear_to_srgb8`] by the formula: the definition its table is built from.
#[must_use]
fn linear_to_srgb8_formula(x: f32) -> u8 {
    let x = if x.is_nan() {
        0.0
    } else {
        f64::from(x).clamp(0.0, 1.0)
    };
    (srgb_transfer(x) * 255.0).round() as u8
}

/// Entry `k − 1` is the smallest f32 whose [`linear_to_srgb8_formula`] code is at least `k`
/// (`k = 1..=255`), found by bisection over the bit patterns of `[0, 1]` (where non-negative f32
/// order as their bits). The formula's code never decreases with `x` (checked on every f32 in
/// `[0, 1]`, `srgb8_table_is_the_formula_on_every_f32`), so `x` has code `k` exactly when `k`
/// entries are `≤ x`.
fn srgb8_thresholds() -> &'static [f32; 255] {
    static TABLE: std::sync::OnceLock<[f32; 255]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        std::array::from_fn(|i| {
            let (mut lo, mut hi) = (0u32, 1f32.to_bits());
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if usize::from(linear_to_srgb8_formula(f32::from_bits(mid))) > i {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            f32::from_bits(lo)
        })
    })
}

/// Write the RGB mean as an 8-bit sRGB PNG (no exposure change, values clipped to `[0, 1]`).
pub fn write_png_preview(path: &Path, image: &Image) -> Result<(), IoError> {
    write_bytes_atomic(path, &png_preview_bytes(path, image)?)
}

/// The bytes [`write_png_preview`] writes (`path` names the file in errors).
pub(crate) fn png_preview_bytes(path: &Path, image: &Image) -> Result<Vec<u8>, IoError> {
    let mut data = Vec::with_capacity(image.rgb.len() * 3);
    for p in &image.rgb {
        data.extend(p.iter().map(|&c| linear_to_srgb8(c)));
    }
    png8_bytes(path, image.width, image.height, PngColor::Rgb, &data)
}

/// The heat-map colour of `v`: white at 0, fading to red for positive and blue for negative
/// values, saturated at `|v| ≥ limit`; black for NaN.
pub(crate) fn heat_rgb8(v: f64, limit: f64) -> [u8; 3] {
    if v.is_nan() {
        return [0, 0, 0];
    }
    let u = (v / limit).clamp(-1.0, 1.0);
    let fade = (255.0 * (1.0 - u.abs())).round() as u8;
    if u >= 0.0 {
        [255, fade, fade]
    } else {
        [fade, fade, 255]
    }
}

/// Write a diverging heat map of signed `values` (row-major, row 0 at the top; blue negative, red
/// positive, white 0, saturating at `|v| = limit`, black NaN) as an 8-bit sRGB PNG, atomically.
pub fn write_heat_png(
    path: &Path,
    width: u32,
    height: u32,
    values: &[f64],
    limit: f64,
) -> Result<(), IoError> {
    let data: Vec<u8> = values.iter().flat_map(|&v| heat_rgb8(v, limit)).collect();
    write_png8(path, width, height, PngColor::Rgb, &data)
}

/// The pixel layout of 8-bit PNG data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PngColor {
    /// One byte a pixel (0 = black).
    Grey,
    /// Three bytes a pixel: R, G, B.
    Rgb,
}

/// Write 8-bit sRGB-tagged `data` (row-major, row 0 at the top, `color` bytes a pixel) as a PNG,
/// atomically. A `data` length that does not match `width × height` is a format error.
pub fn write_png8(
    path: &Path,
    width: u32,
    height: u32,
    color: PngColor,
    data: &[u8],
) -> Result<(), IoError> {
    write_bytes_atomic(path, &png8_bytes(path, width, height, color, data)?)
}

/// The bytes [`write_png8`] writes (`path` names the file in errors).
fn png8_bytes(
    path: &Path,
    width: u32,
    height: u32,
    color: PngColor,
    data: &[u8],
) -> Result<Vec<u8>, IoError> {
    let fmt = |e: png::EncodingError| IoError::Format {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, width, height);
    enc.set_color(match color {
        PngColor::Grey => png::ColorType::Grayscale,
        PngColor::Rgb => png::ColorType::Rgb,
    });
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    enc.add_text_chunk("Software".into(), super::provenance::PNG_SOFTWARE.into())
        .map_err(fmt)?;
    let mut writer = enc.write_header().map_err(fmt)?;
    writer.write_image_data(data).map_err(fmt)?;
    writer.finish().map_err(fmt)?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_linear_is_188_not_128() {
        assert_eq!(linear_to_srgb8(0.5), 188);
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(2.0), 255);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        // Linear segment: 0.002 · 12.92 · 255 = 6.59 → 7.
        assert_eq!(linear_to_srgb8(0.002), 7);
        // The two pieces meet at the breakpoint.
        let b = 0.003_130_8;
        assert!((12.92 * b - (1.055 * f64::powf(b, 1.0 / 2.4) - 0.055)).abs() < 1e-6);
    }

    /// Values that tell a table from the formula: each threshold and its 256 f32 neighbours on
    /// either side, the special values and 2²⁰ bit patterns spread over `[0, 1]`.
    fn srgb8_probes() -> impl Iterator<Item = f32> {
        let near = srgb8_thresholds().iter().flat_map(|t| {
            let b = t.to_bits();
            (b.saturating_sub(256)..=b + 256).map(f32::from_bits)
        });
        let special = [
            f32::NAN,
            -f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            0.0,
            -1.0,
        ];
        let spread = (0..1u32 << 20).map(|i| f32::from_bits(i * (1f32.to_bits() >> 20)));
        let beyond = [
            1.0,
            1.0 + f32::EPSILON,
            2.0,
            f32::MAX,
            f32::MIN_POSITIVE,
            1e-45,
        ];
        near.chain(special).chain(spread).chain(beyond)
    }

    fn first_disagreement(code: impl Fn(f32) -> u8) -> Option<f32> {
        srgb8_probes().find(|&x| code(x) != linear_to_srgb8_formula(x))
    }

    #[test]
    fn srgb8_table_is_the_formula_near_every_threshold() {
        let t = srgb8_thresholds();
        assert!(t.windows(2).all(|w| w[0] < w[1]), "thresholds increase");
        assert_eq!(first_disagreement(linear_to_srgb8), None);
        // Power twin: one threshold one f32 step off is caught.
        let mut off = *t;
        off[100] = f32::from_bits(off[100].to_bits() + 1);
        let shifted = |x: f32| off.partition_point(|&b| b <= x) as u8;
        assert_eq!(first_disagreement(shifted), Some(t[100]));
    }

    /// Every f32 in `[0, 1]` (1.07·10⁹ values, minutes): the monotonicity the table rests
    /// on. Run once per libm: `cargo test --release -p camsim --lib srgb8 -- --ignored`.
    #[test]
    #[ignore = "minutes (310 s at load 20); run when libm or the formula changes"]
    fn srgb8_table_is_the_formula_on_every_f32() {
        let bad = (0..=1f32.to_bits())
            .map(f32::from_bits)
            .find(|&x| linear_to_srgb8(x) != linear_to_srgb8_formula(x));
        assert_eq!(bad, None);
    }

    #[test]
    fn heat_map_is_white_at_zero_and_saturates_at_the_limit() {
        assert_eq!(heat_rgb8(0.0, 3.0), [255, 255, 255]);
        assert_eq!(heat_rgb8(1.5, 3.0), [255, 128, 128]);
        assert_eq!(heat_rgb8(-9.0, 3.0), [0, 0, 255]);
        assert_eq!(heat_rgb8(f64::NAN, 3.0), [0, 0, 0]);
    }
}
