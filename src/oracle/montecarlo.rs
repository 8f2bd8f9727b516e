//! A brute-force Monte Carlo tracer for layered scenes: one ray per sample, nearest layer hit.
//!
//! It shares no area code with the exact oracle, only the camera model, so it checks the lens-space
//! construction independently; its `lens_scale_per_depth` hook renders deliberately broken lenses
//! for the power tests (for example the seed reference's CoC, which is the true CoC times
//! `ρ(z) = seed_variant_coc(z) / |signed_coc(z)|`: a lens whose aperture is rescaled by `ρ(z)` for
//! rays that end at depth `z`).

use super::layered::LayeredScene;
use crate::sampling::rng::{keyed_rng, u64_to_unit_f64};
use glam::DVec2;
use rand::Rng;
use rayon::prelude::*;

/// A Monte Carlo render: per-pixel mean and the variance of that mean, RGB, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct McImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Pixel means.
    pub mean: Vec<[f64; 3]>,
    /// Unbiased sample variance of each pixel mean (sample variance / N).
    pub variance_of_mean: Vec<[f64; 3]>,
}

fn unit<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    u64_to_unit_f64(rng.next_u64())
}

/// Render `spp` samples per pixel with seed `seed`. `lens_scale_per_depth(z)` multiplies the lens
/// offset of rays tested against depth `z` (1 for a correct thin lens).
pub(crate) fn render_layered(
    scene: &LayeredScene,
    spp: u32,
    seed: u64,
    lens_scale_per_depth: &(dyn Fn(f64) -> f64 + Sync),
) -> McImage {
    let [w, h] = scene.camera.resolution_px;
    let pixels: Vec<(u32, u32)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).collect();
    let stats: Vec<([f64; 3], [f64; 3])> = pixels
        .par_iter()
        .map(|&(x, y)| pixel(scene, x, y, spp, seed, lens_scale_per_depth))
        .collect();
    McImage {
        width: w,
        height: h,
        mean: stats.iter().map(|s| s.0).collect(),
        variance_of_mean: stats.iter().map(|s| s.1).collect(),
    }
}

fn pixel(
    scene: &LayeredScene,
    x: u32,
    y: u32,
    spp: u32,
    seed: u64,
    scale: &(dyn Fn(f64) -> f64 + Sync),
) -> ([f64; 3], [f64; 3]) {
    let mut sum = [0.0; 3];
    let mut sum2 = [0.0; 3];
    for s in 0..spp {
        let mut rng = keyed_rng(seed, &[u64::from(x), u64::from(y), u64::from(s)]);
        let l = sample_radiance(scene, x, y, &mut rng, scale);
        for c in 0..3 {
            sum[c] += l[c];
            sum2[c] += l[c] * l[c];
        }
    }
    let n = f64::from(spp);
    let mean = sum.map(|v| v / n);
    let var = std::array::from_fn(|c| {
        if spp > 1 {
            ((sum2[c] - n * mean[c] * mean[c]) / (n - 1.0)).max(0.0) / n
        } else {
            0.0
        }
    });
    (mean, var)
}

fn sample_radiance<R: Rng + ?Sized>(
    scene: &LayeredScene,
    x: u32,
    y: u32,
    rng: &mut R,
    scale: &(dyn Fn(f64) -> f64 + Sync),
) -> [f64; 3] {
    let cam = &scene.camera;
    let px = f64::from(x) + unit(rng);
    let py = f64::from(y) + unit(rng);
    let b = cam.aperture_bounds_m();
    let lens = loop {
        let p = DVec2::new(
            b.min.x + unit(rng) * (b.max.x - b.min.x),
            b.min.y + unit(rng) * (b.max.y - b.min.y),
        );
        if cam.aperture_contains_m(p) {
            break p;
        }
    };
    let t = sample_time(scene, rng)
        + cam
            .rolling
            .as_ref()
            .map_or(0.0, |r| r.clamped_row_offset_s(y));
    let q = cam.film_point_m(px, py);
    let s1 = cam.focal_depth_m(q);
    for layer in &scene.layers {
        let z = layer.depth_m;
        let hit = lens * (scale(z) * (1.0 - z / s1)) + q * (z / cam.sensor_distance_m);
        let o = layer.velocity_m_per_s * t;
        if layer.rect_m.translated(o).contains(hit) {
            return layer.radiance_at(hit, t);
        }
    }
    scene.background
}

/// Rejection sampling of the piecewise-linear shutter density.
fn sample_time<R: Rng + ?Sized>(scene: &LayeredScene, rng: &mut R) -> f64 {
    let Some(time) = &scene.camera.time else {
        return 0.0;
    };
    let (a, b) = time.support_s();
    let top = time.max_pdf();
    loop {
        let t = a + unit(rng) * (b - a);
        if unit(rng) * top <= time.pdf(t) {
            return t;
        }
    }
}
