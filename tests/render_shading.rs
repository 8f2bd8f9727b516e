//! SDF sphere tracing vs the analytic sphere, and direct lighting of diffuse surfaces against
//! closed forms. α = 1e-4, power twins included.

use camsim::image::Image;
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use serde_json::{Value, json};
use statrs::distribution::{ChiSquared, ContinuousCDF};

const Z_CRIT: f64 = 3.890_592;

fn sphere_scene(object: Value, seed: u64) -> Scene {
    let v = json!({
        "camera": {"resolution_px": [32, 32], "sensor_width_mm": 6.0, "focal_length_mm": 50.0,
                   "f_number": 1.4, "focus_distance_m": 2.0},
        "background": [0.2, 0.2, 0.2],
        "objects": [object],
        "render": {"spp": 256, "seed": seed}
    });
    Scene::from_json_str(&v.to_string()).unwrap()
}

/// χ² of two independent renders over pixels with any variance; pixels with none must agree.
fn two_sample_chi2(a: &Image, b: &Image) -> (f64, usize, usize) {
    let (mut x2, mut dof, mut mismatched) = (0.0, 0, 0);
    for i in 0..a.rgb.len() {
        let (ma, mb) = (f64::from(a.rgb[i][0]), f64::from(b.rgb[i][0]));
        let v = f64::from(a.variance_of_mean[i][0]) + f64::from(b.variance_of_mean[i][0]);
        if v > 0.0 {
            x2 += (ma - mb).powi(2) / v;
            dof += 1;
        } else if ma != mb {
            mismatched += 1;
        }
    }
    (x2, dof, mismatched)
}

#[test]
fn sdf_sphere_renders_like_the_analytic_sphere() {
    let analytic = json!({"type": "sphere", "center_m": [0.05, 0, 3], "radius_m": 0.06, "emission": [1, 1, 1]});
    let sdf = |r: f64| {
        json!({"type": "sdf", "emission": [1, 1, 1],
               "sdf": {"type": "sphere", "center_m": [0.05, 0, 3], "radius_m": r}})
    };
    let a = render(&sphere_scene(analytic, 1), &RenderOptions::default());
    let b = render(&sphere_scene(sdf(0.06), 2), &RenderOptions::default());
    let (x2, dof, bad) = two_sample_chi2(&a, &b);
    let crit = ChiSquared::new(dof as f64).unwrap().inverse_cdf(1.0 - 1e-4);
    assert!(
        dof > 20,
        "the sphere's blurred rim spans many pixels ({dof})"
    );
    assert_eq!(bad, 0, "noise-free pixels must agree exactly");
    assert!(x2 < crit, "χ² = {x2} ≥ {crit} (dof {dof})");
    // Power twin: an SDF sphere 3 % larger is told apart.
    let c = render(
        &sphere_scene(sdf(0.06 * 1.03), 2),
        &RenderOptions::default(),
    );
    let (x2_big, dof_big, bad_big) = two_sample_chi2(&a, &c);
    let crit_big = ChiSquared::new(dof_big as f64)
        .unwrap()
        .inverse_cdf(1.0 - 1e-4);
    assert!(
        x2_big > crit_big || bad_big > 0,
        "3% larger SDF sphere not rejected ({x2_big})"
    );
}

/// A grey plane (albedo 0.8, normal +y) seen from above; the image centre sees the origin.
fn lit_plane(light: Value, spp: u32) -> Image {
    let v = json!({
        "camera": {"resolution_px": [8, 8], "sensor_width_mm": 1.0, "focal_length_mm": 50.0,
                   "f_number": 16.0, "focus_distance_m": 2.828,
                   "position_m": [0, 2, -2], "look_at_m": [0, 0, 0]},
        "objects": [{"type": "plane", "point_m": [0, 0, 0], "normal": [0, 1, 0], "albedo": [0.8, 0.8, 0.8]}],
        "lights": [light],
        "render": {"spp": spp, "seed": 5}
    });
    render(
        &Scene::from_json_str(&v.to_string()).unwrap(),
        &RenderOptions::default(),
    )
}

/// Mean and standard error of the four central pixels.
fn centre(img: &Image) -> (f64, f64) {
    let (mut m, mut v) = (0.0, 0.0);
    for (x, y) in [(3, 3), (3, 4), (4, 3), (4, 4)] {
        let i = img.index(x, y);
        m += f64::from(img.rgb[i][1]) / 4.0;
        v += f64::from(img.variance_of_mean[i][1]) / 16.0;
    }
    (m, v.sqrt())
}

#[test]
fn point_and_directional_lights_follow_lambert() {
    // Point light 1 m above the origin, I = 2 W/sr: E = I/d² = 2, L = ρE/π.
    let (m, _) = centre(&lit_plane(
        json!({"type": "point", "position_m": [0, 1, 0], "intensity": [2, 2, 2]}),
        4,
    ));
    let want = 0.8 * 2.0 / std::f64::consts::PI;
    assert!((m - want).abs() < 2e-3 * want, "{m} vs {want}");
    // Directional light at 60° from the normal, E⊥ = 1: E = cos 60° = 0.5.
    let dir = json!([0.0, -0.5, 3f64.sqrt() / 2.0]);
    let (m, _) = centre(&lit_plane(
        json!({"type": "directional", "direction": dir, "irradiance": [1, 1, 1]}),
        4,
    ));
    let want = 0.8 * 0.5 / std::f64::consts::PI;
    assert!((m - want).abs() < 1e-4, "{m} vs {want}");
    // From below the horizon: no light.
    let (m, _) = centre(&lit_plane(
        json!({"type": "directional", "direction": [0, 1, 0], "irradiance": [1, 1, 1]}),
        4,
    ));
    assert_eq!(m, 0.0);
}

/// Irradiance under the corner of an `a × b` rectangle of radiance 1 parallel to the receiver at
/// height h: `E = π·F` with the corner form factor
/// `F = 1/(2π)·[A/√(1+A²)·atan(B/√(1+A²)) + B/√(1+B²)·atan(A/√(1+B²))]`, `A = a/h`, `B = b/h`.
fn corner_irradiance(a: f64, b: f64, h: f64) -> f64 {
    let (aa, bb) = (a / h, b / h);
    let s = |p: f64, q: f64| p / (1.0 + p * p).sqrt() * (q / (1.0 + p * p).sqrt()).atan();
    0.5 * (s(aa, bb) + s(bb, aa))
}

#[test]
fn rectangle_light_matches_the_form_factor() {
    let light = json!({"type": "rectangle", "center_m": [0, 1, 0], "u_m": [0.25, 0, 0], "v_m": [0, 0, 0.25],
                       "radiance": [1, 1, 1]});
    let (m, se) = centre(&lit_plane(light, 4096));
    // Below the centre: four corner rectangles of 0.25 × 0.25 at h = 1.
    let e = 4.0 * corner_irradiance(0.25, 0.25, 1.0);
    let want = 0.8 * e / std::f64::consts::PI;
    let z = (m - want) / se;
    assert!(z.abs() < Z_CRIT, "{m} ± {se} vs {want} (z = {z})");
    // Power twin: a prediction 5 % off is rejected.
    assert!(((m - 1.05 * want) / se).abs() > Z_CRIT);
    // The light faces down (u × v = −y): flipped, it lights nothing.
    let flipped = json!({"type": "rectangle", "center_m": [0, 1, 0], "u_m": [0, 0, 0.25], "v_m": [0.25, 0, 0],
                         "radiance": [1, 1, 1]});
    assert_eq!(centre(&lit_plane(flipped, 16)).0, 0.0);
}
