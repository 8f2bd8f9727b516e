//! Lens distortion in the renderer (`camera.distortion`, `papers/lens-distortion.md` §5): a
//! straight line bows as the model says, rays and `project` invert each other, zero coefficients
//! render bit for bit as no distortion, film beyond the fold is dark, and the oracle and the
//! exporters refuse distorted scenes by the JSON path.

use camsim::camera::Camera;
use camsim::export::ExportScene;
use camsim::ops::{Projected, project_point};
use camsim::oracle::convert::layered_from_scene;
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use glam::{DVec2, DVec3};
use serde_json::{Value, json};

fn scene(distortion: Option<Value>, objects: Value, background: [f64; 3]) -> Scene {
    let mut v = json!({
        "camera": {
            "resolution_px": [120, 80], "sensor_width_mm": 36.0, "focal_length_mm": 24.0,
            "f_number": 22.0, "focus_distance_m": 3.0, "framing": "focal_length"
        },
        "objects": objects,
        "background": background,
        "render": {"spp": 64, "seed": 7, "sampler": "sobol"}
    });
    if let Some(d) = distortion {
        v["camera"]["distortion"] = d;
    }
    Scene::from_json_str(&v.to_string()).unwrap()
}

/// A vertical emitting strip 6 cm wide at depth 3 m, 0.8 m to world +x (the image's left half).
fn strip() -> Value {
    json!([{"type": "rectangle", "center_m": [0.8, 0.0, 3.0], "u_m": [0.03, 0.0, 0.0],
            "v_m": [0.0, -3.0, 0.0], "emission": [1.0, 1.0, 1.0]}])
}

/// Per row, the intensity centroid (px) of the rendered strip.
fn row_centroids(s: &Scene) -> Vec<f64> {
    let img = render(s, &RenderOptions::default());
    (0..img.height)
        .map(|y| {
            let (mut m0, mut m1) = (0.0, 0.0);
            for x in 0..img.width {
                let v = f64::from(img.rgb[img.index(x, y)][1]);
                m0 += v;
                m1 += v * (f64::from(x) + 0.5);
            }
            m1 / m0
        })
        .collect()
}

/// Per row, the column (px) where the model puts world line `x = x_m` at depth 3 m: `project` of
/// points along it, interpolated at the row centre.
fn predicted_columns(s: &Scene, x_m: f64) -> Vec<f64> {
    let cam = Camera::new(&s.camera);
    let curve: Vec<DVec2> = (0..=400)
        .filter_map(|k| {
            let y = -3.0 + 6.0 * f64::from(k) / 400.0;
            match project_point(&cam, DVec3::new(x_m, y, 3.0)) {
                Projected::Inside(q) => Some(DVec2::from_array(q)),
                Projected::Outside(_) => None,
            }
        })
        .collect();
    (0..cam.height_px())
        .map(|j| {
            let v = f64::from(j) + 0.5;
            let w = curve
                .windows(2)
                .find(|w| (w[0].y - v) * (w[1].y - v) <= 0.0)
                .unwrap();
            let t = (v - w[0].y) / (w[1].y - w[0].y);
            w[0].x + t * (w[1].x - w[0].x)
        })
        .collect()
}

/// Per row, the intensity centroid the model predicts: the strip between its two edges' columns,
/// each pixel weighted by its exact coverage (as the rendered centroid weighs pixel centres).
fn predicted_centroids(s: &Scene) -> Vec<f64> {
    let (a, b) = (predicted_columns(s, 0.83), predicted_columns(s, 0.77));
    a.iter()
        .zip(&b)
        .map(|(&l, &r)| {
            let (l, r) = (l.min(r), l.max(r));
            let (mut m0, mut m1) = (0.0, 0.0);
            for i in (l.floor() as i64)..=(r.floor() as i64) {
                let x = i as f64;
                let cover = (r.min(x + 1.0) - l.max(x)).max(0.0);
                m0 += cover;
                m1 += cover * (x + 0.5);
            }
            m1 / m0
        })
        .collect()
}

#[test]
fn a_straight_line_bows_as_the_model_says() {
    let barrel = json!({"type": "brown_conrady", "k1": -0.3, "k2": 0.05, "p1": 0.002});
    let s = scene(Some(barrel), strip(), [0.0; 3]);
    let (got, want) = (row_centroids(&s), predicted_centroids(&s));
    let err = got
        .iter()
        .zip(&want)
        .map(|(g, w)| (g - w).abs())
        .fold(0.0, f64::max);
    let sagitta = want.iter().copied().fold(f64::MIN, f64::max)
        - want.iter().copied().fold(f64::MAX, f64::min);
    assert!(sagitta > 1.5, "the model bows the line by {sagitta} px");
    println!("max centroid error {err} px, sagitta {sagitta} px");
    assert!(
        err < 0.05,
        "rendered centroids off the model by {err} px (sagitta {sagitta} px)"
    );
    // Without distortion the same strip is straight: the check above would catch an ignored model.
    let straight = row_centroids(&scene(None, strip(), [0.0; 3]));
    let spread = straight.iter().copied().fold(f64::MIN, f64::max)
        - straight.iter().copied().fold(f64::MAX, f64::min);
    assert!(spread < 0.05, "undistorted strip spread {spread} px");
}

#[test]
fn chief_rays_and_project_invert_each_other() {
    let models = [
        json!({"type": "brown_conrady", "k1": -0.25, "k2": 0.04, "k3": 0.002, "k4": 0.05, "p1": 0.003, "p2": -0.002}),
        json!({"type": "fisheye", "k1": 0.05, "k2": -0.01, "k3": 0.001, "k4": -0.0001}),
    ];
    for d in models {
        let s = scene(Some(d.clone()), json!([]), [0.0; 3]);
        let cam = Camera::new(&s.camera);
        for (u, v) in [
            (0.5, 0.5),
            (30.25, 61.0),
            (60.0, 40.0),
            (119.5, 3.0),
            (88.0, 79.5),
        ] {
            let film = DVec2::new(u, v);
            let ray = cam.chief_ray_f64(film);
            assert_eq!(ray.weight, 1.0, "{d}: ({u}, {v})");
            let hit = ray.origin + ray.direction * (2.5 / ray.direction.z);
            let Projected::Inside(q) = project_point(&cam, hit) else {
                panic!("{d}: ({u}, {v}) projects outside")
            };
            assert!(
                (DVec2::from_array(q) - film).length() < 1e-9,
                "{d}: {film} -> {q:?}"
            );
        }
    }
}

#[test]
fn zero_coefficients_render_bit_for_bit_as_no_distortion() {
    let objects = json!([
        {"type": "rectangle", "center_m": [0.2, 0.1, 5.0], "u_m": [0.4, 0.0, 0.0], "v_m": [0.0, -0.3, 0.0],
         "emission": [0.8, 0.5, 0.2]},
        {"type": "sphere", "center_m": [-0.3, 0.0, 1.5], "radius_m": 0.2, "emission": [0.1, 0.9, 0.3]}
    ]);
    let none = render(
        &scene(None, objects.clone(), [0.05; 3]),
        &RenderOptions::default(),
    );
    for zero in [
        json!({"type": "brown_conrady"}),
        json!({"type": "brown_conrady", "k1": 0.0, "p2": 0.0}),
    ] {
        let s = scene(Some(zero), objects.clone(), [0.05; 3]);
        assert!(s.camera.distortion.is_none());
        let img = render(&s, &RenderOptions::default());
        assert_eq!(img.rgb, none.rgb);
        assert_eq!(img.variance_of_mean, none.variance_of_mean);
        assert_eq!(img.depth_z_m, none.depth_z_m);
    }
}

#[test]
fn film_beyond_the_fold_is_dark() {
    // 1 − 0.9 r² folds at r = 1/√2.7 = 0.609, whose image radius is 0.406 (43 px at f_px = 106.7):
    // the corners (r_d = 0.54) see nothing, the centre sees the white background.
    let s = scene(
        Some(json!({"type": "brown_conrady", "k1": -0.9})),
        json!([]),
        [1.0; 3],
    );
    let options = RenderOptions {
        spp: Some(4),
        ..RenderOptions::default()
    };
    let img = render(&s, &options);
    assert_eq!(img.rgb[img.index(60, 40)], [1.0; 3]);
    assert_eq!(img.rgb[img.index(0, 0)], [0.0; 3]);
    assert_eq!(img.depth_z_m[img.index(119, 79)], f32::INFINITY);
    let cam = Camera::new(&s.camera);
    assert!(cam.ideal_film_px(DVec2::new(0.5, 0.5)).is_err());
}

#[test]
fn oracle_and_exporters_refuse_distortion_by_its_json_path() {
    let s = scene(
        Some(json!({"type": "fisheye", "k1": 0.01})),
        json!([{"type": "rectangle", "center_m": [0.0, 0.0, 3.0], "u_m": [0.5, 0.0, 0.0],
                "v_m": [0.0, -0.5, 0.0], "emission": [1.0, 1.0, 1.0]}]),
        [0.0; 3],
    );
    let e = layered_from_scene(&s).unwrap_err().to_string();
    assert!(e.starts_with("camera.distortion:"), "{e}");
    let e = ExportScene::from_scene(&s).unwrap_err().to_string();
    assert!(e.starts_with("camera.distortion:"), "{e}");
}

#[test]
fn bad_coefficients_name_their_json_path() {
    let mut v = json!({"camera": {"resolution_px": [8, 8], "sensor_width_mm": 36.0,
        "focal_length_mm": 50.0, "f_number": 2.0, "focus_distance_m": 2.0,
        "distortion": {"type": "brown_conrady", "k2": "x"}}});
    let e = Scene::from_json_str(&v.to_string()).unwrap_err();
    assert_eq!(e.path(), "camera.distortion.k2");
    v["camera"]["distortion"] = json!({"type": "fisheye", "k5": 1.0});
    let e = Scene::from_json_str(&v.to_string()).unwrap_err();
    assert!(e.path().starts_with("camera.distortion"), "{e}");
    v["camera"]["distortion"] = json!({"type": "barrel"});
    let e = Scene::from_json_str(&v.to_string()).unwrap_err();
    assert!(e.path().starts_with("camera.distortion"), "{e}");
}
