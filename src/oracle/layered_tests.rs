//! The layered-scene oracle: self-consistency, agreement with an independent Monte Carlo tracer,
//! the power of check-image against deliberately broken lenses and shutters, and precision.

use crate::geometry::Rect;
use crate::oracle::convert::time_density;
use crate::oracle::judge::{SampleType, check_image};
use crate::oracle::montecarlo::render_layered;
use crate::oracle::profiles::{
    defocused_edge_fraction, defocused_motion_edge_fraction, motion_edge_fraction, psf_image,
};
use crate::oracle::{
    ExpectedImage, LayerEmission, LayeredScene, integrate_image, layered_from_scene,
};
use crate::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
use crate::sampling::shutter::{Shutter, ShutterCurve, Trapezoid};
use crate::scene::Scene;
use glam::{DVec2, DVec3};

const ALPHA: f64 = 1e-4;

fn load(name: &str) -> LayeredScene {
    let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::load(std::path::Path::new(&path)).expect("test scene loads");
    layered_from_scene(&scene).expect("test scene is layered")
}

/// The convex aperture with these lens-plane vertices, metres: unit shape plus radius.
fn set_polygon_aperture(s: &mut LayeredScene, vertices_m: &[DVec2]) {
    let radius = vertices_m.iter().map(|v| v.length()).fold(0.0, f64::max);
    let shape = ShapeSpec::Convex {
        vertices: vertices_m
            .iter()
            .map(|v| (*v / radius).to_array())
            .collect(),
    };
    s.camera.aperture = Aperture::new(&ApertureSpec {
        shape,
        squeeze: 1.0,
    })
    .unwrap();
    s.camera.aperture_radius_m = radius;
}

/// The lens-plane vertices of a polygonal aperture, metres.
fn polygon_vertices_m(s: &LayeredScene) -> Vec<DVec2> {
    let r = s.camera.aperture_radius_m;
    s.camera
        .aperture
        .vertices()
        .unwrap()
        .iter()
        .map(|v| *v * r)
        .collect()
}

fn trapezoid_variant(mut s: LayeredScene) -> LayeredScene {
    let shutter = Shutter::new(
        0.0,
        0.02,
        ShutterCurve::Trapezoid(Trapezoid::new(0.25, 0.25).unwrap()),
    )
    .unwrap();
    s.camera.time = Some(time_density(&shutter).unwrap());
    s
}

fn max_abs_diff(a: &ExpectedImage, b: &ExpectedImage) -> f64 {
    a.mean
        .iter()
        .zip(&b.mean)
        .flat_map(|(x, y)| (0..3).map(move |c| (x[c] - y[c]).abs()))
        .fold(0.0, f64::max)
}

/// Box-filtered pinhole image: exact pixel-area coverage of each layer's projection, front to back
/// (valid for layers whose projections are nested or disjoint per pixel, as in the tests below).
fn box_filtered_pinhole(s: &LayeredScene) -> Vec<[f64; 3]> {
    let cam = &s.camera;
    let [w, h] = cam.resolution_px;
    let mut out = Vec::new();
    let sub = 64; // exact here: every edge below sits on a multiple of 1/64 px (checked by asserting).
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0; 3];
            for j in 0..sub {
                for i in 0..sub {
                    let px = f64::from(x) + (f64::from(i) + 0.5) / f64::from(sub);
                    let py = f64::from(y) + (f64::from(j) + 0.5) / f64::from(sub);
                    let q = cam.film_point_m(px, py);
                    let mut l = s.background;
                    for layer in &s.layers {
                        let p = q * (layer.depth_m / cam.sensor_distance_m);
                        if layer.rect_m.contains(p) {
                            l = layer.radiance_at(p, 0.0);
                            break;
                        }
                    }
                    for c in 0..3 {
                        acc[c] += l[c] / f64::from(sub * sub);
                    }
                }
            }
            out.push(acc);
        }
    }
    out
}

/// A small scene whose edges fall on a 1/64-px grid: a checkerboard exactly at the focus distance.
fn in_focus_scene() -> LayeredScene {
    let mut s = load("oracle_circle_far");
    s.camera.resolution_px = [12, 8];
    let pitch = s.camera.sensor_width_m / 12.0;
    let z = s.camera.focus_distance_m;
    let to_scene = |px: f64| px * pitch * z / s.camera.sensor_distance_m;
    let l = &mut s.layers[0];
    l.depth_m = z;
    l.rect_m = Rect::new(
        DVec2::new(to_scene(-3.25), to_scene(-2.5)),
        DVec2::new(to_scene(2.75), to_scene(1.5)),
    );
    if let LayerEmission::Checkerboard { size_m, .. } = &mut l.emission {
        *size_m = to_scene(1.5);
    }
    s
}

#[test]
fn oracle_in_focus_layer_equals_box_filtered_pinhole() {
    let s = in_focus_scene();
    let e = integrate_image(&s, 1e-6);
    let p = box_filtered_pinhole(&s);
    for (a, b) in e.mean.iter().zip(&p) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 2e-6, "{a:?} vs {b:?}");
        }
    }
    assert_eq!(e.unconverged_pixels, 0);
}

#[test]
fn oracle_vanishing_aperture_gives_the_pinhole_image() {
    let mut s = in_focus_scene();
    s.layers[0].depth_m *= 1.7; // out of focus, but the aperture is ~0
    let scale = 1.7;
    let r = &mut s.layers[0].rect_m;
    *r = Rect::new(r.min * scale, r.max * scale);
    if let LayerEmission::Checkerboard { size_m, .. } = &mut s.layers[0].emission {
        *size_m *= scale;
    }
    let pinhole = box_filtered_pinhole(&s);
    s.camera.aperture = Aperture::circle();
    s.camera.aperture_radius_m = 1e-12;
    let e = integrate_image(&s, 1e-6);
    for (a, b) in e.mean.iter().zip(&pinhole) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 2e-6, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn oracle_large_uniform_layer_gives_its_own_radiance() {
    let mut s = load("oracle_polygon_near");
    let l = &mut s.layers[0];
    l.rect_m = Rect::centered_square(10.0);
    let e = integrate_image(&s, 1e-6);
    for (m, v) in e.mean.iter().zip(&e.variance_1spp) {
        for c in 0..3 {
            assert!((m[c] - [2.0, 1.5, 1.0][c]).abs() < 1e-12);
            assert!(v[c] < 1e-12);
        }
    }
}

#[test]
fn oracle_is_invariant_under_aperture_rotation_by_its_symmetry() {
    let mut s = load("oracle_polygon_near");
    let rotate = |s: &LayeredScene, angle: f64| -> LayeredScene {
        let mut s = s.clone();
        let r = DVec2::from_angle(angle);
        let turned: Vec<DVec2> = polygon_vertices_m(&s)
            .iter()
            .map(|v| r.rotate(*v))
            .collect();
        set_polygon_aperture(&mut s, &turned);
        s
    };
    s.camera.resolution_px = [16, 12];
    let base = integrate_image(&s, 1e-6);
    let turned = integrate_image(&rotate(&s, std::f64::consts::TAU / 6.0), 1e-6);
    let half = integrate_image(&rotate(&s, std::f64::consts::TAU / 12.0), 1e-6);
    assert!(max_abs_diff(&base, &turned) < 1e-5);
    // Twin: a rotation that is not a symmetry changes the image.
    assert!(max_abs_diff(&base, &half) > 1e-3);
}

#[test]
fn oracle_polygon_converges_to_the_disk() {
    // A uniform rectangle in front of focus: every pixel near its edges sees the aperture shape.
    let mut s = load("oracle_polygon_near");
    s.camera.resolution_px = [16, 12];
    let r = s.camera.aperture_bounds_m().max.x;
    s.camera.aperture = Aperture::circle();
    s.camera.aperture_radius_m = r;
    let disk = integrate_image(&s, 1e-5);
    let mut diffs = Vec::new();
    for n in [6usize, 16, 48] {
        let mut p = s.clone();
        let vertices: Vec<DVec2> = (0..n)
            .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / n as f64) * r)
            .collect();
        set_polygon_aperture(&mut p, &vertices);
        diffs.push(max_abs_diff(&disk, &integrate_image(&p, 1e-5)));
    }
    assert!(diffs[0] > diffs[1] && diffs[1] > diffs[2], "{diffs:?}");
    assert!(diffs[2] < 5e-3, "{diffs:?}");
}

#[test]
fn oracle_two_tolerances_agree_within_the_coarser() {
    let s = trapezoid_variant(load("oracle_motion_box"));
    let coarse = integrate_image(&s, 1e-3);
    let fine = integrate_image(&s, 1e-5);
    let l_max = s.max_radiance();
    for (a, b) in coarse.mean.iter().zip(&fine.mean) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() <= 1e-3 * b[c].abs().max(1e-2 * l_max));
        }
    }
}

#[test]
fn oracle_edge_profiles_match_the_layered_integral_and_the_shutter_cdf() {
    let s = load("oracle_polygon_near");
    // A half-plane X < 0.003 m at 2.3 m, radiance 1 on black.
    let mut hp = s.clone();
    hp.background = [0.0; 3];
    hp.layers[0].depth_m = 2.3;
    hp.layers[0].rect_m = Rect::new(DVec2::new(-1e3, -1e3), DVec2::new(0.003, 1e3));
    hp.layers[0].emission = LayerEmission::Uniform([1.0; 3]);
    for px in [12.0, 15.3, 16.0, 17.7, 19.0, 22.0] {
        let m = hp.lens_mean(px, 11.0, 0.0)[0];
        let q = hp.camera.film_point_m(px, 11.0);
        let f = defocused_edge_fraction(&hp.camera, 2.3, 0.003, q);
        assert!((m - f).abs() < 1e-12, "{px}: {m} vs {f}");
    }
    let shutter = Shutter::new(
        0.0,
        0.02,
        ShutterCurve::Trapezoid(Trapezoid::new(0.3, 0.1).unwrap()),
    )
    .unwrap();
    let td = time_density(&shutter).unwrap();
    for x in [-0.01, 0.0, 0.004, 0.011, 0.019, 0.03] {
        let f = motion_edge_fraction(&td, x, 0.0, 1.0);
        let expected = 1.0 - shutter.cdf(x);
        assert!((f - expected).abs() < 1e-12, "{x}: {f} vs {expected}");
    }
    // Defocus + motion reduces to each alone in its limit.
    let cam = &hp.camera;
    let s1 = cam.focus_distance_m;
    for px in [13.0, 16.0, 18.5] {
        let q = cam.film_point_m(px, 11.0);
        let both = defocused_motion_edge_fraction(cam, &td, 2.3, 0.003, 0.0, q, 1e-9);
        let defocus = defocused_edge_fraction(cam, 2.3, 0.003, q);
        assert!((both - defocus).abs() < 1e-9, "{both} vs {defocus}");
        let x_scene = q.x * s1 / cam.sensor_distance_m;
        let both = defocused_motion_edge_fraction(cam, &td, s1, 0.0, 1.0, q, 1e-9);
        let motion = motion_edge_fraction(&td, x_scene, 0.0, 1.0);
        assert!((both - motion).abs() < 1e-7, "{both} vs {motion}");
    }
}

#[test]
fn oracle_psf_is_the_reflected_aperture_and_the_limit_of_a_tiny_square() {
    let mut s = load("oracle_polygon_near");
    s.camera.resolution_px = [24, 24];
    let r = polygon_vertices_m(&s)[0].length();
    let pentagon: Vec<DVec2> = (0..5)
        .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / 5.0 + 0.3) * r)
        .collect();
    set_polygon_aperture(&mut s, &pentagon);
    let s1 = s.camera.focus_distance_m;
    let z_front = 0.8;
    let z_back = 1.0 / (2.0 / s1 - 1.0 / z_front);
    let front = psf_image(&s.camera, DVec3::new(0.0, 0.0, z_front));
    let back = psf_image(&s.camera, DVec3::new(0.0, 0.0, z_back));
    let total: f64 = front.iter().sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
    let n = front.len();
    let mut asym = 0.0f64;
    for i in 0..n {
        assert!((front[i] - back[n - 1 - i]).abs() < 1e-12);
        asym = asym.max((front[i] - back[i]).abs());
    }
    assert!(
        asym > 1e-2,
        "a pentagon PSF must differ from its point reflection"
    );
    // A tiny square of side ε at the point: pixel value → L·ε²·d²/(z²·pitch²) · PSF.
    let eps = 2e-6;
    let mut sq = s.clone();
    sq.background = [0.0; 3];
    sq.layers[0].depth_m = z_front;
    sq.layers[0].rect_m = Rect::centered_square(eps / 2.0);
    sq.layers[0].emission = LayerEmission::Uniform([1.0; 3]);
    // The pixels are ~1e-8 of the radiance: below the dark floor, so integrate tightly.
    let img = integrate_image(&sq, 1e-9);
    let pitch = s.camera.sensor_width_m / 24.0;
    let d = s.camera.sensor_distance_m;
    let k = (eps * d / (z_front * pitch)).powi(2);
    let l1: f64 = img
        .mean
        .iter()
        .zip(&front)
        .map(|(m, p)| (m[0] / k - p).abs())
        .sum();
    assert!(l1 < 1e-3, "L1 distance {l1}");
}

fn judge_mc(s: &LayeredScene, mc_scene: &LayeredScene, spp: u32, seed: u64) -> (f64, bool, f64) {
    let e = integrate_image(s, 1e-4);
    let img = render_layered(mc_scene, spp, seed, &|_| 1.0);
    let v = check_image(&e, &img.mean, spp, ALPHA, SampleType::F64);
    (v.min_pixel_p, v.passed, v.p_value)
}

#[test]
fn oracle_agrees_with_the_monte_carlo_tracer() {
    // (The renderer runs on all seven scenes in tests/oracle_renderer.rs.)
    let mut scenes: Vec<(String, LayeredScene)> = ["oracle_occlusion", "oracle_squeeze"]
        .iter()
        .map(|n| (n.to_string(), load(n)))
        .collect();
    scenes.push((
        "oracle_motion_box+trapezoid".into(),
        trapezoid_variant(load("oracle_motion_box")),
    ));
    for (i, (name, s)) in scenes.iter().enumerate() {
        let (frac, passed, p) = judge_mc(s, s, 256, 100 + i as u64);
        assert!(passed, "{name}: worst pixel p {frac}, global p = {p}");
    }
}

/// A rounded 7-blade iris (squeezed) in place of the scene's aperture.
fn rounded_variant(mut s: LayeredScene, roundness: f64) -> LayeredScene {
    s.camera.aperture = Aperture::new(&ApertureSpec {
        shape: ShapeSpec::Rounded {
            blades: 7,
            rotation_deg: 10.0,
            roundness,
        },
        squeeze: 1.3,
    })
    .unwrap();
    s
}

#[test]
fn oracle_handles_rounded_blades_exactly() {
    let near = load("oracle_polygon_near");
    // Roundness 1 is the (squeezed) circle: the same image as the circle's closed form.
    let mut circle = near.clone();
    circle.camera.aperture = Aperture::new(&ApertureSpec {
        shape: ShapeSpec::Circle,
        squeeze: 1.3,
    })
    .unwrap();
    circle.camera.resolution_px = [16, 12];
    let mut full = rounded_variant(near.clone(), 1.0);
    full.camera.resolution_px = [16, 12];
    // The rounded closed form integrates an inscribed chord polygon and charges the gap as its
    // proven bound: every pixel agrees with the circle within the two images' bounds.
    let (ec, ef) = (integrate_image(&circle, 1e-7), integrate_image(&full, 1e-7));
    for i in 0..ec.mean.len() {
        for c in 0..3 {
            let d = (ec.mean[i][c] - ef.mean[i][c]).abs();
            let allowed = ec.mean_error_estimate(i, c) + ef.mean_error_estimate(i, c);
            assert!(
                d <= allowed && allowed < 1e-4,
                "pixel {i} {c}: {d} > {allowed}"
            );
        }
    }
    assert!(max_abs_diff(&ec, &ef) < 2e-5);
    // The independent tracer (rejection sampling of the rounded outline) agrees with the oracle…
    let rounded = rounded_variant(near.clone(), 0.5);
    let (frac, passed, p) = judge_mc(&rounded, &rounded, 256, 21);
    assert!(passed, "worst pixel p {frac}, global p = {p}");
    // …and the sharp polygon (roundness 0) behind the same rounded oracle is caught (twin).
    let sharp = rounded_variant(near, 0.0);
    let (frac, passed, p) = judge_mc(&rounded, &sharp, 4096, 22);
    assert!(
        !passed,
        "sharp blades passed as rounded: worst pixel p {frac}, global p = {p}"
    );
}

#[test]
fn power_check_image_rejects_an_aperture_5_percent_too_large() {
    let s = load("oracle_occlusion");
    let mut big = s.clone();
    big.camera.aperture_radius_m *= 1.05;
    let (frac, passed, p) = judge_mc(&s, &big, 1024, 7);
    assert!(!passed, "worst pixel p {frac}, global p = {p}");
    // (The CoC-scale fit is checked on the renderer's image in tests/oracle_renderer.rs.)
}

#[test]
fn power_check_image_rejects_the_seed_coc_variant() {
    let s = load("oracle_macro");
    let scene = Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/oracle_macro.json"
    )))
    .unwrap();
    let lens = scene.camera.lens;
    let rho = move |z: f64| lens.seed_variant_coc_m(z) / lens.signed_coc_m(z).abs();
    let e = integrate_image(&s, 1e-5);
    let img = render_layered(&s, 1024, 9, &rho);
    let v = check_image(&e, &img.mean, 1024, ALPHA, SampleType::F64);
    assert!(
        !v.passed,
        "worst pixel p {}, global p = {}",
        v.min_pixel_p, v.p_value
    );
}

#[test]
fn power_check_image_rejects_the_focal_sphere_in_a_wide_angle_scene() {
    let s = load("oracle_wide");
    let mut sphere = s.clone();
    sphere.camera.focus_surface = crate::optics::FocusSurface::Sphere;
    let (frac, passed, p) = judge_mc(&s, &sphere, 256, 11);
    assert!(!passed, "worst pixel p {frac}, global p = {p}");
}

#[test]
fn power_check_image_rejects_a_shutter_centred_on_close() {
    let s = trapezoid_variant(load("oracle_motion_box"));
    let mut late = s.clone();
    let t = late.camera.time.take().unwrap();
    let (open, close) = t.support_s();
    late.camera.time = Some(t.shifted(close - 0.5 * (open + close)));
    let (frac, passed, p) = judge_mc(&s, &late, 256, 13);
    assert!(!passed, "worst pixel p {frac}, global p = {p}");
}

#[test]
fn scenes_outside_the_class_are_refused_with_the_object_and_condition() {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/oracle_polygon_near.json"
    ))
    .unwrap();
    let with_object = |obj: &str| {
        let text = base.replacen("\"objects\": [", &format!("\"objects\": [ {obj},"), 1);
        layered_from_scene(&Scene::from_json_str(&text).unwrap())
            .unwrap_err()
            .to_string()
    };
    let e = with_object(
        r#"{ "type": "sphere", "center_m": [0, 0, 3], "radius_m": 0.1, "emission": [1, 1, 1] }"#,
    );
    assert!(e.contains("objects[0] (sphere)"), "{e}");
    let e = with_object(
        r#"{ "type": "rectangle", "center_m": [0, 0, 3], "u_m": [0.1, 0, 0.05], "v_m": [0, 0.1, 0] }"#,
    );
    assert!(
        e.contains("objects[0] (rectangle)") && e.contains("axis"),
        "{e}"
    );
    let e = with_object(
        r#"{ "type": "rectangle", "center_m": [0, 0, 3], "u_m": [0.1, 0, 0], "v_m": [0, 0.1, 0], "velocity_m_per_s": [0, 0, 1] }"#,
    );
    assert!(e.contains("optical axis"), "{e}");
    let e = with_object(
        r#"{ "type": "rectangle", "center_m": [0, 0, 0.7], "u_m": [0.1, 0, 0], "v_m": [0, 0.1, 0] }"#,
    );
    assert!(e.contains("same depth"), "{e}");
}

/// A defocused checkerboard whose green channel is ~1000× dimmer than red, over a dim background.
fn dim_and_bright_scene() -> LayeredScene {
    let mut s = load("oracle_circle_far");
    s.camera.resolution_px = [16, 12];
    s.background = [0.02, 2e-5, 0.01];
    if let LayerEmission::Checkerboard { color0, color1, .. } = &mut s.layers[0].emission {
        *color0 = [1.0, 1e-3, 0.5];
        *color1 = [0.2, 3e-4, 0.9];
    }
    s
}

#[test]
fn oracle_error_estimates_hold_per_component_against_a_100x_tighter_evaluation() {
    let s = dim_and_bright_scene();
    let tol = 1e-4;
    let coarse = integrate_image(&s, tol);
    let fine = integrate_image(&s, tol / 100.0);
    assert_eq!(coarse.unconverged_pixels + fine.unconverged_pixels, 0);
    let (mut worst_p, mut worst_dim) = (0.0_f64, 0.0_f64);
    for i in 0..coarse.mean.len() {
        let (a, b) = (coarse.pixel_law(i), fine.pixel_law(i));
        assert_eq!(a.ids, b.ids);
        for k in 0..a.ids.len() {
            let d = (a.probabilities[k] - b.probabilities[k]).abs();
            // Each probability to its own relative target with the documented absolute floor.
            let target = tol * a.probabilities[k].max(crate::oracle::image::PROBABILITY_FLOOR);
            assert!(
                d <= a.errors[k] + b.errors[k],
                "pixel {i} outcome {k}: {d:e} > estimate {:e}",
                a.errors[k]
            );
            assert!(
                d <= target,
                "pixel {i} outcome {k}: {d:e} > target {target:e}"
            );
            worst_p = worst_p.max(d / target);
        }
        for c in 0..3 {
            let d = (coarse.mean[i][c] - fine.mean[i][c]).abs();
            let est = coarse.mean_error_estimate(i, c) + fine.mean_error_estimate(i, c);
            assert!(d <= est, "pixel {i} channel {c}: {d:e} > estimate {est:e}");
            // The dim channel is controlled on its own scale: relative to itself, not to red.
            if c == 1 {
                worst_dim = worst_dim.max(d / coarse.mean[i][1]);
            }
        }
    }
    assert!(
        worst_dim <= 2.0 * tol,
        "dim channel relative error {worst_dim:e}"
    );
    eprintln!(
        "worst probability error / target {worst_p:.3}, dim channel relative error {worst_dim:.2e}"
    );
}

#[test]
fn oracle_probabilities_of_constant_pixels_are_exact_and_the_footprint_predicts_every_outcome() {
    for name in [
        "oracle_occlusion",
        "oracle_circle_far",
        "oracle_motion_box",
        "oracle_macro",
    ] {
        let s = load(name);
        let e = integrate_image(&s, 1e-5);
        // A footprint that missed an outcome would show as an unconverged pixel.
        assert_eq!(e.unconverged_pixels, 0, "{name}");
        let o = s.outcomes();
        let [w, h] = s.camera.resolution_px;
        let mut constant = 0;
        for y in 0..h {
            for x in 0..w {
                let fp = s.pixel_footprint(x, y, &o, 0.0);
                if fp.reach.len() == 1 {
                    constant += 1;
                    // Brute check at a few interior film points and times: one outcome everywhere.
                    let m = s.lens_mean(f64::from(x) + 0.37, f64::from(y) + 0.61, 0.004);
                    let c = o.colours[fp.reach[0]];
                    for ch in 0..3 {
                        assert!((m[ch] - c[ch]).abs() < 1e-12, "{name} ({x},{y})");
                    }
                }
            }
        }
        assert!(constant > 0, "{name}");
    }
}

fn tiles_scene(gap_m: f64, velocity: [f64; 2]) -> String {
    // Three 4 cm tiles at 1.5 m in a row (touching when gap = 0), a fourth over them at 1.2 m.
    let tile = |x: f64, c: [f64; 3]| {
        format!(
            r#"{{ "type": "rectangle", "center_m": [{x}, 0.0, 1.5], "u_m": [0.02, 0, 0], "v_m": [0, -0.02, 0],
               "emission": [{}, {}, {}], "velocity_m_per_s": [{}, {}, 0] }}"#,
            c[0], c[1], c[2], velocity[0], velocity[1]
        )
    };
    format!(
        r#"{{ "version": 2, "camera": {{ "resolution_px": [24, 16], "sensor_width_mm": 6.0, "focal_length_mm": 50.0,
             "f_number": 2.0, "focus_distance_m": 1.0, "framing": "physical", "focus_surface": "plane",
             "aperture": {{ "shape": "circle" }},
             "shutter": {{ "open_s": 0.0, "close_s": 0.01, "curve": {{ "type": "box" }} }},
             "position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0] }},
           "background": [0.05, 0.05, 0.05],
           "objects": [ {}, {}, {},
             {{ "type": "rectangle", "center_m": [0.01, 0.01, 1.2], "u_m": [0.01, 0, 0], "v_m": [0, -0.01, 0],
                "emission": [0.3, 0.9, 0.2] }} ],
           "render": {{ "spp": 64, "seed": 1, "sampler": "independent" }} }}"#,
        tile(-0.04 - gap_m, [1.0, 0.2, 0.1]),
        tile(0.0, [0.2, 0.3, 1.0]),
        tile(0.04 + gap_m, [0.9, 0.9, 0.1]),
    )
}

#[test]
fn coplanar_tiles_that_touch_are_in_the_exact_class_and_agree_with_the_tracer() {
    let scene = Scene::from_json_str(&tiles_scene(0.0, [0.0, 0.0])).unwrap();
    let s = layered_from_scene(&scene).expect("touching coplanar tiles are in the class");
    assert_eq!(s.layers.iter().filter(|l| l.depth_m == 1.5).count(), 3);
    let (frac, passed, p) = judge_mc(&s, &s, 256, 31);
    assert!(passed, "worst pixel p {frac}, global p = {p}");
    // Twin: a tracer that draws the middle tile at the wrong depth edge (shifted 1 mm) is caught.
    let mut shifted = s.clone();
    let mid = shifted
        .layers
        .iter_mut()
        .find(|l| l.object_index == 1)
        .unwrap();
    mid.rect_m = mid.rect_m.translated(DVec2::new(0.001, 0.0));
    let (frac, passed, p) = judge_mc(&s, &shifted, 4096, 32);
    assert!(
        !passed,
        "a 1 mm tile shift passed: worst pixel p {frac}, global p = {p}"
    );
}

#[test]
fn overlapping_coplanar_objects_are_refused_naming_both() {
    for (gap, v) in [(-0.005, [0.0, 0.0]), (0.002, [0.0, 0.0])] {
        let scene = Scene::from_json_str(&tiles_scene(gap, v)).unwrap();
        let r = layered_from_scene(&scene);
        if gap < 0.0 {
            let msg = r
                .expect_err("overlapping tiles must be refused")
                .to_string();
            assert!(
                msg.contains("objects[0]") && msg.contains("objects[1]"),
                "{msg}"
            );
            assert!(msg.contains("overlap"), "{msg}");
        } else {
            assert!(r.is_ok(), "separated tiles are in the class");
        }
    }
    // Tiles 2 mm apart that move in opposite directions meet during the exposure.
    let mut json = tiles_scene(0.002, [0.0, 0.0]);
    json = json.replacen(
        r#""velocity_m_per_s": [0, 0, 0]"#,
        r#""velocity_m_per_s": [0.5, 0, 0]"#,
        1,
    );
    let scene = Scene::from_json_str(&json).unwrap();
    let msg = layered_from_scene(&scene)
        .expect_err("they meet at t = 4 ms")
        .to_string();
    assert!(
        msg.contains("objects[0]") && msg.contains("objects[1]") && msg.contains("at t ="),
        "{msg}"
    );
}
