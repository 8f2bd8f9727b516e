//! Per-pixel integration: the box pixel filter and the shutter time, by nested adaptive
//! Gauss–Kronrod quadrature of the exact lens-space moments.
//!
//! Pixel `(i, j)` (column `i` from the left, row `j` from the top) is
//!
//! `I = ∫_j^{j+1} dy ∫_i^{i+1} dx ∫ w(t) E_L[L(x, y, L, t)] dt`,
//!
//! the expectation of a one-sample estimate that draws the film point uniformly in the pixel, the
//! lens point uniformly in the aperture and the time from the shutter density `w` (ray weight 1).
//! The same integral of `E_L[L^p]` gives the raw moments of that estimate, hence its variance
//! `E[L²] − I²` exactly (`papers/layered-oracle.md` §3).

use super::layered::{LayeredScene, MOMENTS, Scratch, TimeDensity, moment_index};
use crate::stats::quadrature::{Tolerance, integrate};
use rayon::prelude::*;

/// Pixels darker than this fraction of the scene's brightest radiance get an absolute, not a
/// relative, error bound: `tolerance · DARK_FLOOR · L_max`.
pub const DARK_FLOOR: f64 = 1e-2;

/// Absolute floor (in units of `L_max^p`) of the central-moment pass: variances below
/// `tolerance · VARIANCE_FLOOR · L_max²` are resolved to that absolute accuracy only.
pub const VARIANCE_FLOOR: f64 = 1e-4;

/// Exact expected image of a one-sample-per-pixel estimator, with its moments.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectedImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Expected pixel value (the mean radiance), RGB, row-major from the top-left.
    pub mean: Vec<[f64; 3]>,
    /// Variance of a one-sample estimate, RGB (divide by N for the variance of an N-spp mean).
    pub variance: Vec<[f64; 3]>,
    /// Fourth central moment of a one-sample estimate, RGB (for the χ² calibration).
    pub central4: Vec<[f64; 3]>,
    /// The relative tolerance the image was integrated to.
    pub tolerance: f64,
    /// The scene's brightest radiance (sets the absolute error floor of dark pixels).
    pub max_radiance: f64,
    /// Number of pixels where some 1D integral hit the subdivision cap before its tolerance.
    pub unconverged_pixels: usize,
}

impl ExpectedImage {
    /// Row-major index of pixel `(x, y)`.
    #[must_use]
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// Bound on the absolute error of `mean[i][c]`: `tolerance·max(|I|, DARK_FLOOR·L_max)`.
    #[must_use]
    pub fn mean_error_bound(&self, i: usize, c: usize) -> f64 {
        self.tolerance * self.mean[i][c].abs().max(DARK_FLOOR * self.max_radiance)
    }
}

/// Integrate every pixel to relative tolerance `tolerance` (see [`DARK_FLOOR`]).
///
/// The tolerance is split evenly across the nested levels (film y, film x, time), each level
/// using `tolerance/3`, so that the inner errors, which enter the outer integrals linearly, keep the
/// total within `tolerance`.
#[must_use]
pub fn integrate_image(scene: &LayeredScene, tolerance: f64) -> ExpectedImage {
    let [w, h] = scene.camera.resolution_px;
    let pixels: Vec<(u32, u32)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).collect();
    let results: Vec<([f64; 3], [f64; MOMENTS], bool)> = pixels
        .par_iter()
        .map_init(Scratch::default, |s, &(x, y)| {
            // Pass 1: the mean. Pass 2: central moments about it, so that small variances keep
            // their relative accuracy (no E[L²] − E[L]² cancellation).
            let (raw, ok1) = pixel_moments(scene, x, y, tolerance, [0.0; 3], DARK_FLOOR, s);
            let mean = [raw[0], raw[4], raw[8]];
            let (central, ok2) = pixel_moments(scene, x, y, tolerance, mean, VARIANCE_FLOOR, s);
            (mean, central, ok1 && ok2)
        })
        .collect();
    let mut img = ExpectedImage {
        width: w,
        height: h,
        mean: Vec::with_capacity(results.len()),
        variance: Vec::with_capacity(results.len()),
        central4: Vec::with_capacity(results.len()),
        tolerance,
        max_radiance: scene.max_radiance(),
        unconverged_pixels: 0,
    };
    for (mean, m, ok) in results {
        let mut var = [0.0; 3];
        let mut c4 = [0.0; 3];
        for c in 0..3 {
            // Moments about the pass-1 mean, corrected for the residual offset d = E[L − mean].
            let d = m[moment_index(c, 1)];
            let (m2, m3, m4) = (
                m[moment_index(c, 2)],
                m[moment_index(c, 3)],
                m[moment_index(c, 4)],
            );
            var[c] = (m2 - d * d).max(0.0);
            c4[c] = (m4 - 4.0 * d * m3 + 6.0 * d * d * m2 - 3.0 * d.powi(4)).max(0.0);
        }
        img.mean.push(mean);
        img.variance.push(var);
        img.central4.push(c4);
        img.unconverged_pixels += usize::from(!ok);
    }
    img
}

/// Raw moments `E[L^p]` of the one-sample estimate at pixel `(x, y)`, and whether all converged.
fn pixel_moments(
    scene: &LayeredScene,
    x: u32,
    y: u32,
    tolerance: f64,
    shift: [f64; 3],
    floor: f64,
    s: &mut Scratch,
) -> ([f64; MOMENTS], bool) {
    let l_max = scene.max_radiance();
    let norm: [f64; MOMENTS] = std::array::from_fn(|i| l_max.powi(-((i % 4) as i32 + 1)));
    let level = Tolerance {
        abs: tolerance * floor / 3.0,
        rel: tolerance / 3.0,
    };
    // A rolling shutter shifts this row's density by the row's readout delay.
    let time = scene
        .camera
        .row_time(y)
        .unwrap_or_else(|| TimeDensity::uniform(0.0, 1.0).expect("a valid box"));
    let (t0, t1) = time.support_s();
    let knots: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
    let moving = scene.has_motion() && scene.camera.time.is_some();
    // Static scenes do not depend on t; an instantaneous shutter samples t = 0.
    let t_mid = if scene.camera.time.is_some() {
        0.5 * (t0 + t1)
    } else {
        0.0
    };
    let mut all_ok = true;
    let (x0, y0) = (f64::from(x), f64::from(y));
    // Film kinks are known for layers that do not move along that axis; time is innermost.
    let x_breaks = scene.film_breakpoints_px(0, x0, x0 + 1.0, t_mid);
    let y_breaks = scene.film_breakpoints_px(1, y0, y0 + 1.0, t_mid);
    let time_breaks = |px: f64, py: f64| {
        let mut b = scene.time_breakpoints_s(px, py, t0, t1);
        b.extend_from_slice(&knots);
        b.sort_by(f64::total_cmp);
        b
    };
    let outer = integrate(
        |py| {
            let row = integrate(
                |px| {
                    if !moving {
                        let mut m = scene.lens_moments_with(px, py, t_mid, shift, s);
                        for (a, n) in m.iter_mut().zip(&norm) {
                            *a *= n;
                        }
                        return m;
                    }
                    let e = integrate(
                        |t| {
                            let w = time.pdf(t);
                            let mut m = scene.lens_moments_with(px, py, t, shift, s);
                            for (a, n) in m.iter_mut().zip(&norm) {
                                *a *= n * w;
                            }
                            m
                        },
                        t0,
                        t1,
                        &time_breaks(px, py),
                        level,
                    );
                    all_ok &= e.converged;
                    e.value
                },
                x0,
                x0 + 1.0,
                &x_breaks,
                level,
            );
            all_ok &= row.converged;
            row.value
        },
        y0,
        y0 + 1.0,
        &y_breaks,
        level,
    );
    all_ok &= outer.converged;
    let mut m = outer.value;
    for (a, n) in m.iter_mut().zip(&norm) {
        *a /= n;
    }
    (m, all_ok)
}
