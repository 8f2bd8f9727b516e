//! Judging an image against exact expectations: per-pixel z-scores with a Šidák threshold, a
//! calibrated global χ², and a fitted CoC scale (`papers/layered-oracle.md` §5).

use super::image::{ExpectedImage, integrate_image};
use super::layered::LayeredScene;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// Mitsuba 3's render-test rule: at least this fraction of pixels must pass.
pub const REQUIRED_PASS_FRACTION: f64 = 0.9975;

/// Entries whose N-sample mean has kurtosis above this (far from normal: rare-event pixels at the
/// fringe of a blur) are judged by their z-score only, not in the global χ², whose reference
/// distribution they would make meaningless.
pub const MAX_GLOBAL_KURTOSIS: f64 = 4.0;

/// A pixel entry (one channel of one pixel) and its z-score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelZ {
    /// Column, from the left.
    pub x: u32,
    /// Row, from the top.
    pub y: u32,
    /// Channel 0..3 (R, G, B).
    pub channel: usize,
    /// The image's value.
    pub value: f64,
    /// The expected value.
    pub expected: f64,
    /// `(value − expected) / standard error`; ±∞ if the standard error is 0 and they differ.
    pub z: f64,
}

/// The verdict on one image.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Family-wise significance level.
    pub alpha: f64,
    /// Šidák-corrected per-entry two-sided z threshold.
    pub z_threshold: f64,
    /// Fraction of pixels whose three channels all pass.
    pub pass_fraction: f64,
    /// The worst entries by |z| (up to 10).
    pub worst: Vec<PixelZ>,
    /// Per-channel z-score images, row-major (0 where the standard error is 0 and values agree).
    pub z_image: Vec<[f64; 3]>,
    /// Global statistic `Σ z²` per channel.
    pub chi2: [f64; 3],
    /// Entries contributing to each channel's `Σ z²`.
    pub dof: [usize; 3],
    /// Global p-value (Šidák-combined over the three channels).
    pub p_value: f64,
    /// Pass: `pass_fraction ≥ 99.75 %` and `p_value ≥ alpha`.
    pub passed: bool,
}

/// Inputs for one comparison, all row-major RGB with the same length.
#[derive(Debug, Clone, Copy)]
pub struct Comparison<'a> {
    /// Image width, pixels.
    pub width: u32,
    /// The image under test.
    pub value: &'a [[f64; 3]],
    /// Its expected value.
    pub expected: &'a [[f64; 3]],
    /// The variance of `value − expected` (e.g. one-sample variance / N).
    pub variance: &'a [[f64; 3]],
    /// Optional kurtosis κ = μ₄/σ⁴ of each entry's distribution (for the χ² calibration); `None`
    /// assumes normal entries (κ = 3).
    pub kurtosis: Option<&'a [[f64; 3]]>,
}

/// Standard-normal two-sided critical value for a per-entry level `alpha1`.
fn two_sided_z(alpha1: f64) -> f64 {
    let n = Normal::standard();
    -n.inverse_cdf(0.5 * alpha1)
}

/// Judge one comparison at family-wise level `alpha` (in (0, 1)).
///
/// The global test: per channel, `T = Σ z²` has mean `m` and variance `V = Σ E[z⁴] − 1 =
/// Σ (κ_i − 1)` (exact for a sum of independent entries with known κ); it is referred to the
/// moment-matched scaled `a·χ²(ν)`, `a = V/(2m)`, `ν = 2m²/V` (Satterthwaite), upper tail.
#[must_use]
pub fn judge(c: &Comparison<'_>, alpha: f64) -> Verdict {
    let n = c.value.len();
    let height = if c.width == 0 {
        0
    } else {
        (n / c.width as usize) as u32
    };
    let alpha1 = crate::stats::sidak::sidak(alpha, 3 * n);
    let z_threshold = two_sided_z(alpha1);
    let mut z_image = Vec::with_capacity(n);
    let mut all: Vec<PixelZ> = Vec::with_capacity(3 * n);
    let mut passing = 0usize;
    let mut chi2 = [0.0; 3];
    let mut var_t = [0.0; 3];
    let mut dof = [0usize; 3];
    for i in 0..n {
        let mut zs = [0.0; 3];
        let mut ok = true;
        for ch in 0..3 {
            let d = c.value[i][ch] - c.expected[i][ch];
            let v = c.variance[i][ch];
            let z = if v > 0.0 {
                d / v.sqrt()
            } else if d.abs() <= 1e-9 * (1.0 + c.expected[i][ch].abs()) {
                0.0
            } else {
                f64::INFINITY * d.signum()
            };
            if !z.is_finite() || z.abs() > z_threshold {
                ok = false;
            }
            let kappa = c.kurtosis.map_or(3.0, |k| k[i][ch]);
            if v > 0.0 && kappa <= MAX_GLOBAL_KURTOSIS {
                chi2[ch] += z * z;
                var_t[ch] += (kappa - 1.0).max(1e-12);
                dof[ch] += 1;
            }
            zs[ch] = z;
            all.push(PixelZ {
                x: (i % c.width as usize) as u32,
                y: (i / c.width as usize) as u32,
                channel: ch,
                value: c.value[i][ch],
                expected: c.expected[i][ch],
                z,
            });
        }
        passing += usize::from(ok);
        z_image.push(zs);
    }
    all.sort_by(|a, b| b.z.abs().total_cmp(&a.z.abs()));
    all.truncate(10);
    let p_min = (0..3)
        .map(|ch| upper_tail_p(chi2[ch], dof[ch], var_t[ch]))
        .fold(1.0_f64, f64::min);
    let p_value = 1.0 - (1.0 - p_min).powi(3);
    let pass_fraction = if n == 0 {
        0.0
    } else {
        passing as f64 / n as f64
    };
    Verdict {
        width: c.width,
        height,
        alpha,
        z_threshold,
        pass_fraction,
        worst: all,
        z_image,
        chi2,
        dof,
        p_value,
        passed: n > 0 && pass_fraction >= REQUIRED_PASS_FRACTION && p_value >= alpha,
    }
}

/// Upper-tail p of `T` under the moment-matched scaled χ² with mean `m` and variance `v`.
fn upper_tail_p(t: f64, m: usize, v: f64) -> f64 {
    if m == 0 {
        return if t == 0.0 { 1.0 } else { 0.0 };
    }
    if !t.is_finite() {
        return 0.0;
    }
    let m = m as f64;
    let a = v / (2.0 * m);
    let nu = 2.0 * m * m / v;
    match ChiSquared::new(nu) {
        Ok(d) => 1.0 - d.cdf(t / a),
        Err(_) => 0.0,
    }
}

/// Relative rounding of an image stored as f32 (EXR float channels).
pub const F32_ROUNDING: f64 = 1.0 / 16_777_216.0;

/// Comparison inputs from an oracle image for an N-spp render.
///
/// Variance of `value − expected`: `σ²/N + δ²`, where `δ` = the oracle's error bound plus f32
/// rounding of the value, so that noiseless (uniform) pixels compare at the precision actually
/// available. Kurtosis of the N-sample mean: `3 + (κ₁ − 3)/N`; entries whose variance is
/// dominated by `δ²` get `+∞` (left out of the global χ²).
#[must_use]
pub fn oracle_errors(expected: &ExpectedImage, spp: u32) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let n = f64::from(spp);
    let mut var = Vec::with_capacity(expected.mean.len());
    let mut kurt = Vec::with_capacity(expected.mean.len());
    for i in 0..expected.mean.len() {
        let (v, c4) = (expected.variance[i], expected.central4[i]);
        let mut vi = [0.0; 3];
        let mut ki = [f64::INFINITY; 3];
        for c in 0..3 {
            let delta = expected.mean_error_bound(i, c) + F32_ROUNDING * expected.mean[i][c].abs();
            let mc = v[c] / n;
            vi[c] = mc + delta * delta;
            if mc > 100.0 * delta * delta {
                ki[c] = 3.0 + (c4[c] / (v[c] * v[c]) - 3.0) / n;
            }
        }
        var.push(vi);
        kurt.push(ki);
    }
    (var, kurt)
}

/// Judge an `spp`-sample `image` against the oracle image `expected` at family level `alpha`.
#[must_use]
pub fn check_image(expected: &ExpectedImage, image: &[[f64; 3]], spp: u32, alpha: f64) -> Verdict {
    let (var, kurt) = oracle_errors(expected, spp);
    judge(
        &Comparison {
            width: expected.width,
            value: image,
            expected: &expected.mean,
            variance: &var,
            kurtosis: Some(&kurt),
        },
        alpha,
    )
}

/// The aperture (hence CoC) scale that best explains an image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CocFit {
    /// Fitted scale `s`: the image looks like the scene rendered with every CoC multiplied by `s`.
    pub scale: f64,
    /// `Σ z²` (all channels) at the fitted scale.
    pub chi2_at_fit: f64,
    /// `Σ z²` at scale 1 (the scene as specified).
    pub chi2_at_one: f64,
    /// Whether the image constrains the scale: `Σ z²` rises by more than 1 within ±10 % of `s`.
    pub identifiable: bool,
}

fn chi2_for_scale(
    scene: &LayeredScene,
    image: &[[f64; 3]],
    spp: u32,
    scale: f64,
    tolerance: f64,
) -> f64 {
    let mut s = scene.clone();
    s.camera.aperture_radius_m *= scale;
    let e = integrate_image(&s, tolerance);
    let floor = 1e-9 * scene.max_radiance().powi(2);
    let n = f64::from(spp);
    image
        .iter()
        .zip(e.mean.iter().zip(&e.variance))
        .map(|(v, (m, var))| {
            (0..3)
                .map(|c| (v[c] - m[c]).powi(2) * n / var[c].max(floor))
                .sum::<f64>()
        })
        .sum()
}

/// Fit the CoC scale in `[0.25, 2.5]` by golden-section search on `Σ z²` (oracle at `tolerance`).
#[must_use]
pub fn fit_coc_scale(scene: &LayeredScene, image: &[[f64; 3]], spp: u32, tolerance: f64) -> CocFit {
    let f = |s: f64| chi2_for_scale(scene, image, spp, s, tolerance);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (0.25_f64, 2.5_f64);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > 2e-3 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let scale = 0.5 * (a + b);
    let chi2_at_fit = fc.min(fd);
    let rise = f(scale * 1.1).min(f(scale / 1.1)) - chi2_at_fit;
    CocFit {
        scale,
        chi2_at_fit,
        chi2_at_one: f(1.0),
        identifiable: rise > 1.0,
    }
}
