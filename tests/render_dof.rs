//! Depth of field: a small emitter's blur matches the signed CoC and the aperture's orientation
//! (point reflection in front of focus). Statistical: fixed seeds, α = 1e-4 two-sided per test
//! (|z| < 3.891), each with a power twin that must reject a deliberately wrong prediction.

use camsim::camera::Camera;
use camsim::image::Image;
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use glam::DVec2;
use serde_json::json;

/// Two-sided α = 1e-4 normal quantile.
const Z_CRIT: f64 = 3.890_592;

const W: u32 = 56;
const SPP: u32 = 1024;

/// A tiny on-axis emitting sphere at depth `z_m`, radius `rho_m`, black background.
fn emitter_scene(z_m: f64, rho_m: f64, aperture: serde_json::Value, seed: u64) -> Scene {
    let v = json!({
        "camera": {
            "resolution_px": [W, W], "sensor_width_mm": 3.5, "focal_length_mm": 50.0,
            "f_number": 1.0, "focus_distance_m": 2.0, "aperture": aperture
        },
        "objects": [{ "type": "sphere", "center_m": [0, 0, z_m], "radius_m": rho_m, "emission": [1, 1, 1] }],
        "render": { "spp": SPP, "seed": seed }
    });
    Scene::from_json_str(&v.to_string()).unwrap()
}

/// Radiance-weighted moment `Σ I·g(p) / Σ I` about the image centre and its delta-method
/// standard error from the per-pixel variance of the mean (pixels are independent).
fn weighted_moment(img: &Image, g: impl Fn(DVec2) -> f64) -> (f64, f64) {
    let c = DVec2::new(f64::from(img.width) / 2.0, f64::from(img.height) / 2.0);
    let (mut n, mut d, mut vn, mut vd, mut cov) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for y in 0..img.height {
        for x in 0..img.width {
            let i = img.index(x, y);
            let (m, v) = (
                f64::from(img.rgb[i][1]),
                f64::from(img.variance_of_mean[i][1]),
            );
            // Camera-up coordinates: +x right, +y up (image rows run down).
            let p = DVec2::new(f64::from(x) + 0.5 - c.x, c.y - (f64::from(y) + 0.5));
            let gp = g(p);
            n += m * gp;
            d += m;
            vn += v * gp * gp;
            vd += v;
            cov += v * gp;
        }
    }
    let r = n / d;
    let var = (vn - 2.0 * r * cov + r * r * vd) / (d * d);
    (r, var.sqrt())
}

/// The degree-5 harmonic `Im((x + iy)⁵)`: the lowest moment that sees a pentagon's orientation
/// (a regular n-gon's moments of degree < n are rotation invariant). Odd under point reflection;
/// harmonic, so the sphere's disk image and the pixel box add nothing to its mean.
fn h5(p: DVec2) -> f64 {
    let (x, y) = (p.x, p.y);
    5.0 * x.powi(4) * y - 10.0 * x * x * y.powi(3) + y.powi(5)
}

/// `E|u|²` and `E[h5(u)]` over the unit-circumradius aperture, by a midpoint grid through its
/// exact uniform map.
fn aperture_moments(cam: &Camera) -> (f64, f64) {
    let n = 600;
    let (mut m2, mut m3) = (0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let u = DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            let p = cam.aperture().map_uniform(u);
            m2 += p.length_squared();
            m3 += h5(p);
        }
    }
    let k = (n * n) as f64;
    (m2 / k, m3 / k)
}

/// Sphere image radius, px (pinhole from the lens centre).
fn sphere_radius_px(cam: &Camera, z: f64, rho: f64) -> f64 {
    rho / (z * z - rho * rho).sqrt() * cam.sensor_distance_m() / cam.pixel_pitch_m()
}

fn signed_coc_px(s: &Scene, z: f64) -> f64 {
    let c = &s.camera;
    c.framing
        .signed_coc_px(&c.lens, z, c.sensor_width_m, c.width_px)
}

/// Predicted `E|p|²`, px²: aperture scaled to the CoC, convolved with the sphere's own disk
/// image and the unit pixel box (variances add: `r_s²/2` and `2·1/12`).
fn predicted_m2(coc_px: f64, ap_m2: f64, r_s: f64) -> f64 {
    (coc_px / 2.0).powi(2) * ap_m2 + 0.5 * r_s * r_s + 2.0 / 12.0
}

fn check_blur_diameter(z: f64, rho: f64, seed: u64) {
    let s = emitter_scene(z, rho, json!({"shape": "circle"}), seed);
    let cam = Camera::new(&s.camera);
    let (ap_m2, _) = aperture_moments(&cam);
    assert!((ap_m2 - 0.5).abs() < 1e-4, "unit disk E|u|² = 1/2");
    let coc = signed_coc_px(&s, z);
    let r_s = sphere_radius_px(&cam, z, rho);
    let img = render(&s, &RenderOptions::default());
    let (m2, se) = weighted_moment(&img, |p| p.length_squared());
    let z_ok = (m2 - predicted_m2(coc, ap_m2, r_s)) / se;
    assert!(
        z_ok.abs() < Z_CRIT,
        "depth {z}: E|p|² = {m2} ± {se}, predicted {} (CoC {coc} px), z = {z_ok}",
        predicted_m2(coc, ap_m2, r_s)
    );
    // Power twin: a CoC 5% off must be rejected.
    for wrong in [coc * 1.05, coc * 0.95] {
        let z_bad = (m2 - predicted_m2(wrong, ap_m2, r_s)) / se;
        assert!(
            z_bad.abs() > Z_CRIT,
            "depth {z}: 5%-off CoC not rejected (z = {z_bad})"
        );
    }
}

#[test]
fn blur_diameter_matches_signed_coc_behind_focus() {
    check_blur_diameter(4.0, 0.008, 1);
}

#[test]
fn blur_diameter_matches_signed_coc_in_front_of_focus() {
    check_blur_diameter(1.3, 0.0025, 2);
}

/// A pentagon with a vertex up: behind focus the bokeh points up, in front it is point-reflected
/// and points down. The statistic is the radiance-weighted mean of [`h5`].
#[test]
fn pentagon_bokeh_is_point_reflected_in_front_of_focus() {
    let pentagon = json!({"shape": "polygon", "blades": 5, "rotation_deg": 90.0});
    for (z, rho, seed) in [(4.0, 0.008, 3u64), (1.3, 0.0025, 4)] {
        let s = emitter_scene(z, rho, pentagon.clone(), seed);
        let cam = Camera::new(&s.camera);
        let (_, ap_m3) = aperture_moments(&cam);
        assert!(
            ap_m3 > 0.01,
            "vertex-up pentagon has positive E[h5]: {ap_m3}"
        );
        let coc = signed_coc_px(&s, z);
        // Blur = aperture scaled by the *signed* CoC/2 (negative = reflected).
        let predicted = (coc / 2.0).powi(5) * ap_m3;
        let img = render(&s, &RenderOptions::default());
        let (m3, se) = weighted_moment(&img, h5);
        let z_ok = (m3 - predicted) / se;
        assert!(
            z_ok.abs() < Z_CRIT,
            "depth {z}: E[h5] = {m3} ± {se}, predicted {predicted}, z = {z_ok}"
        );
        // Power twin: the unreflected (wrong-orientation) prediction must be rejected.
        let z_bad = (m3 + predicted) / se;
        assert!(
            z_bad.abs() > Z_CRIT,
            "depth {z}: orientation not resolved (z = {z_bad})"
        );
    }
}
