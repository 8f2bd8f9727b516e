//! The figures of an image verdict (`check-image --out`, `compare --out`): the two images and
//! the signed per-pixel score side by side, each with its colour bar, and the histogram of the
//! per-entry p-values against the uniform count a correct image gives.

use super::{ColourScale, HeatFigure, HeatPanel, Histogram, Raster, write_figure};
use camsim::io::IoError;
use camsim::oracle::judge::Verdict;
use std::path::{Path, PathBuf};

/// Rec. 709 luminance of linear RGB.
fn luminance(c: &[f64; 3]) -> f64 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// The channel score of largest magnitude, signed.
fn worst_score(z: &[f64; 3]) -> f64 {
    z.iter()
        .copied()
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(0.0)
}

/// Two-sided p of a normal score (the judge's scores are `Φ⁻¹` of their p-values).
fn two_sided_p(z: f64) -> f64 {
    statrs::function::erf::erfc(z.abs() / std::f64::consts::SQRT_2)
}

/// Bins of the p-value histogram: an expected count per bin ≥ 5 down to 12 × 12 images.
const P_BINS: usize = 20;

/// Write `verdict.png/svg` (`names[0]` | `names[1]` | signed score) and `pvalues.png/svg`.
///
/// # Errors
/// The OS's, or a drawing failure.
pub fn write_verdict_figures(
    dir: &Path,
    v: &Verdict,
    images: [&[[f64; 3]]; 2],
    names: [&str; 2],
) -> Result<Vec<PathBuf>, IoError> {
    let grid = (v.width as usize, v.height as usize);
    let lum: Vec<Vec<f64>> = images
        .iter()
        .map(|im| im.iter().map(luminance).collect())
        .collect();
    let hi = lum
        .iter()
        .flatten()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-12);
    let scale = ColourScale::Sequential { lo: 0.0, hi };
    let luminance_panel = |k: usize| {
        HeatPanel::image(
            names[k],
            grid,
            Raster::Scalar {
                values: lum[k].clone(),
                scale,
                bar_label: "luminance Y (linear, scene radiance units)".into(),
            },
        )
    };
    let limit = v.z_threshold.max(1.0);
    let score = HeatPanel::image(
        &format!("signed score (fails beyond ±{limit:.2})"),
        grid,
        Raster::Scalar {
            values: v.z_image.iter().map(worst_score).collect(),
            scale: ColourScale::Diverging { limit },
            bar_label: "worst-channel score z (σ)".into(),
        },
    );
    let verdict = if v.passed { "PASS" } else { "FAIL" };
    let fig = HeatFigure {
        title: format!(
            "{verdict}: {} of {} pixels below the per-pixel level {:.2e}",
            v.failing_pixels,
            v.z_image.len(),
            v.pixel_level
        ),
        panels: vec![luminance_panel(0), luminance_panel(1), score],
        plot_px: 300,
    };
    let mut paths = write_figure(&dir.join("verdict"), &fig)?.to_vec();
    let p: Vec<f64> = v
        .z_image
        .iter()
        .flatten()
        .map(|&z| two_sided_p(z))
        .collect();
    let hist = Histogram {
        title: format!("Per-entry p-values ({} entries, 3 per pixel)", p.len()),
        x_label: "two-sided p-value of the entry's score (1)".into(),
        range: (0.0, 1.0),
        counts: Histogram::of(&p, (0.0, 1.0), P_BINS),
        expected: Some((
            p.len() as f64 / P_BINS as f64,
            "uniform: a correct image".into(),
        )),
        size: (640, 420),
    };
    paths.extend(write_figure(&dir.join("pvalues"), &hist)?);
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_score_of_1_96_has_p_0_05_and_the_worst_channel_keeps_its_sign() {
        let p = two_sided_p(1.959_963_984_540_054);
        assert!((p - 0.05).abs() < 1e-9, "{p}");
        assert_eq!(worst_score(&[0.5, -2.0, 1.0]), -2.0);
        assert!((luminance(&[1.0, 1.0, 1.0]) - 1.0).abs() < 1e-12);
    }
}
