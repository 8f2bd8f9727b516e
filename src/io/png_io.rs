//! 8-bit PNGs, all through one encoder ([`write_png8`]): render previews, signed heat maps
//! (z-scores), and grey or RGB plots that callers draw themselves.

use super::IoError;
use super::atomic::write_atomic;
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
#[must_use]
pub fn linear_to_srgb8(x: f32) -> u8 {
    let x = if x.is_nan() {
        0.0
    } else {
        f64::from(x).clamp(0.0, 1.0)
    };
    (srgb_transfer(x) * 255.0).round() as u8
}

/// Write the RGB mean as an 8-bit sRGB PNG (no exposure change, values clipped to `[0, 1]`).
pub fn write_png_preview(path: &Path, image: &Image) -> Result<(), IoError> {
    let mut data = Vec::with_capacity(image.rgb.len() * 3);
    for p in &image.rgb {
        data.extend(p.iter().map(|&c| linear_to_srgb8(c)));
    }
    write_png8(path, image.width, image.height, PngColor::Rgb, &data)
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
    let fmt = |e: png::EncodingError| IoError::Format {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    write_atomic(path, |w| {
        let mut enc = png::Encoder::new(w, width, height);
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
        writer.finish().map_err(fmt)
    })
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

    #[test]
    fn heat_map_is_white_at_zero_and_saturates_at_the_limit() {
        assert_eq!(heat_rgb8(0.0, 3.0), [255, 255, 255]);
        assert_eq!(heat_rgb8(1.5, 3.0), [255, 128, 128]);
        assert_eq!(heat_rgb8(-9.0, 3.0), [0, 0, 255]);
        assert_eq!(heat_rgb8(f64::NAN, 3.0), [0, 0, 0]);
    }
}
