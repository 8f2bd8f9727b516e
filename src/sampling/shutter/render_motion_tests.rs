//! Motion blur: the edge of a moving rectangle matches the shutter curve's induced kernel
//! (`sampling::shutter::MotionBlurKernel`). χ² over the edge's columns, α = 1e-4, with power
//! twins (a wrong curve, a 10 % longer motion) that must be rejected.

use crate::camera::Camera;
use crate::image::Image;
use crate::render::{RenderOptions, render};
use crate::sampling::shutter::{MotionBlurKernel, Shutter};
use crate::scene::Scene;
use glam::DVec3;
use serde_json::json;
use statrs::distribution::{ChiSquared, ContinuousCDF};

const W: u32 = 48;
const H: u32 = 8;

fn moving_edge_scene(curve: serde_json::Value, seed: u64) -> Scene {
    // The rectangle lies on the focal plane (z = 2 m), so defocus adds no blur; its right image
    // edge starts near column 16 and moves right (world −x) during the 20 ms shutter.
    let x_edge = 0.234;
    let v = json!({
        "camera": {
            "resolution_px": [W, H], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
            "f_number": 2.0, "focus_distance_m": 2.0,
            "shutter": {"open_s": 0.0, "close_s": 0.02, "curve": curve}
        },
        "objects": [{
            "type": "rectangle", "center_m": [x_edge + 1.0, 0, 2.0], "u_m": [-1.0, 0, 0], "v_m": [0, 1.0, 0],
            "emission": [1, 1, 1], "velocity_m_per_s": [-17.5, 0, 0]
        }],
        "render": {"spp": 256, "seed": seed}
    });
    Scene::from_json_str(&v.to_string()).unwrap()
}

/// Image-space edge position at t = 0 (px) and velocity (px/s).
fn edge_track(scene: &Scene) -> (f64, f64) {
    let cam = Camera::new(&scene.camera);
    let obj = &scene.objects[0];
    let crate::scene::Shape::Rectangle { center, u, .. } = obj.shape else {
        unreachable!()
    };
    let edge = center + u; // u = −1 x: the edge at world x = x_edge
    let at = |t: f64| {
        let p: DVec3 = edge + obj.velocity_m_per_s * t;
        cam.film_from_camera(cam.camera_from_world(p)).unwrap().x
    };
    (at(0.0), at(1.0) - at(0.0))
}

/// Expected value of column `i`: `∫_i^{i+1} P(e0 + X > x) dx` with X the blur displacement.
fn expected_column(kernel: &MotionBlurKernel, e0: f64, i: u32) -> f64 {
    let n = 4000;
    (0..n)
        .map(|k| {
            let x = f64::from(i) + (k as f64 + 0.5) / n as f64;
            1.0 - kernel.cdf(x - e0)
        })
        .sum::<f64>()
        / n as f64
}

/// Column means over all rows and their variances.
fn columns(img: &Image) -> Vec<(f64, f64)> {
    (0..img.width)
        .map(|x| {
            let (mut m, mut v) = (0.0, 0.0);
            for y in 0..img.height {
                let i = img.index(x, y);
                m += f64::from(img.rgb[i][0]);
                v += f64::from(img.variance_of_mean[i][0]);
            }
            let n = f64::from(img.height);
            (m / n, v / (n * n))
        })
        .collect()
}

/// χ² statistic of the observed columns against `kernel`, and its degrees of freedom.
/// Columns where the prediction is exactly 0 or 1 must match exactly (no noise there).
fn chi2(cols: &[(f64, f64)], kernel: &MotionBlurKernel, e0: f64) -> (f64, usize, bool) {
    let (mut x2, mut dof, mut exact_ok) = (0.0, 0, true);
    for (i, &(m, v)) in cols.iter().enumerate() {
        let e = expected_column(kernel, e0, i as u32);
        if e <= 1e-12 || e >= 1.0 - 1e-12 {
            exact_ok &= (m - e.round()).abs() < 1e-6;
            continue;
        }
        x2 += (m - e).powi(2) / v.max(1e-12);
        dof += 1;
    }
    (x2, dof, exact_ok)
}

fn critical(dof: usize) -> f64 {
    ChiSquared::new(dof as f64).unwrap().inverse_cdf(1.0 - 1e-4)
}

fn kernel_for(scene: &Scene, velocity_px_per_s: f64) -> MotionBlurKernel {
    let sh: Shutter = scene.camera.shutter.clone().unwrap();
    MotionBlurKernel::new(sh, velocity_px_per_s, 0.0).unwrap()
}

#[test]
fn moving_edge_matches_the_box_and_triangle_shutter_kernels() {
    for (curve, seed) in [
        (json!({"type": "box"}), 11u64),
        (json!({"type": "triangle", "peak": 0.25}), 12),
    ] {
        let scene = moving_edge_scene(curve.clone(), seed);
        let (e0, vel) = edge_track(&scene);
        assert!(
            vel > 500.0 && vel < 700.0,
            "edge moves right ≈ 12 px in 20 ms: {vel} px/s"
        );
        let cols = columns(&render(&scene, &RenderOptions::default()));
        let (x2, dof, exact) = chi2(&cols, &kernel_for(&scene, vel), e0);
        assert!(
            exact,
            "{curve}: fully covered/uncovered columns must be exactly 1/0"
        );
        assert!(dof >= 10, "the ramp spans the motion: {dof} columns");
        assert!(
            x2 < critical(dof),
            "{curve}: χ² = {x2} ≥ {} (dof {dof})",
            critical(dof)
        );
        // Power twin 1: a motion 10 % longer is rejected.
        let (x2_long, d, _) = chi2(&cols, &kernel_for(&scene, vel * 1.1), e0);
        assert!(
            x2_long > critical(d),
            "{curve}: 10% longer motion not rejected ({x2_long})"
        );
    }
    // Power twin 2: the triangle-shutter image is not explained by the box kernel.
    let tri = moving_edge_scene(json!({"type": "triangle", "peak": 0.25}), 13);
    let (e0, vel) = edge_track(&tri);
    let cols = columns(&render(&tri, &RenderOptions::default()));
    let box_scene = moving_edge_scene(json!({"type": "box"}), 13);
    let (x2, d, _) = chi2(&cols, &kernel_for(&box_scene, vel), e0);
    assert!(
        x2 > critical(d),
        "box kernel not rejected for a triangle shutter ({x2})"
    );
}

#[test]
fn motion_channels_report_the_screen_motion_over_the_shutter() {
    let scene = moving_edge_scene(json!({"type": "box"}), 1);
    let (_, vel) = edge_track(&scene);
    let img = render(
        &scene,
        &RenderOptions {
            spp: Some(1),
            ..Default::default()
        },
    );
    // Column 5 is covered by the rectangle at shutter mid: motion = vel · 0.02 s, +u right.
    let i = img.index(5, 3);
    assert!((f64::from(img.motion_u_px[i]) - vel * 0.02).abs() < 1e-3);
    assert!(img.motion_v_px[i].abs() < 1e-4);
    assert!((img.depth_z_m[i] - 2.0).abs() < 1e-5);
    assert!(img.coc_px[i].abs() < 1e-4, "in focus");
    // Far right column: a miss.
    let j = img.index(W - 1, 3);
    assert!(img.depth_z_m[j].is_infinite() && img.distance_m[j].is_infinite());
    assert_eq!(img.motion_u_px[j], 0.0);
}
