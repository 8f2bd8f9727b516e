//! `camera.lens_system` from a scene file: rendering, the checks against the rest of the camera,
//! and the exports (pbrt-v4 `realistic` with its arithmetic; Mitsuba 3 and Cycles refuse).

use camsim::export::{ExportScene, pbrt};
use camsim::render::{RenderOptions, render};
use camsim::scene::{Scene, SceneFile};
use std::path::Path;

fn scene_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/lens_dgauss.json")
}

fn with(edit: impl FnOnce(&mut serde_json::Value)) -> Result<Scene, camsim::scene::SceneError> {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scene_path()).unwrap()).unwrap();
    edit(&mut v);
    SceneFile::from_json_str(&v.to_string())?.validate_in(scene_path().parent())
}

#[test]
fn a_uniform_background_renders_one_at_the_centre_and_falls_off_towards_the_corners() {
    let mut scene = Scene::load(&scene_path()).unwrap();
    scene.objects.clear();
    let img = render(
        &scene,
        &RenderOptions {
            spp: Some(256),
            ..Default::default()
        },
    );
    let at = |x: u32, y: u32| img.rgb[img.index(x, y)][0];
    let centre = (at(23, 15) + at(24, 16) + at(23, 16) + at(24, 15)) / 4.0;
    let corner = (at(0, 0) + at(47, 31) + at(0, 31) + at(47, 0)) / 4.0;
    eprintln!("centre {centre:.4}, corner {corner:.4}");
    // Centre: weight normalised to 1 on the axis (± a few standard errors of 4 × 256 samples).
    assert!((centre - 1.0).abs() < 0.03, "{centre}");
    // Corners (21.6 mm, ~23°) at f/2.8: optical vignetting and cos⁴ together, well below 1.
    assert!(corner < 0.8 && corner > 0.05, "{corner}");
}

#[test]
fn the_lens_system_must_agree_with_the_rest_of_the_camera() {
    let e = with(|v| v["camera"]["focal_length_mm"] = 35.0.into()).unwrap_err();
    assert_eq!(e.path(), "camera.focal_length_mm", "{e}");
    let e = with(|v| v["camera"]["f_number"] = 1.4.into()).unwrap_err();
    assert_eq!(e.path(), "camera.f_number", "{e}");
    assert!(
        e.to_string().contains("opens to an entrance pupil of"),
        "{e}"
    );
    let e = with(|v| v["camera"]["lens_system"] = "../lenses/none.dat".into()).unwrap_err();
    assert_eq!(e.path(), "camera.lens_system", "{e}");
    let e = with(|v| {
        v["camera"]["lens_system"] =
            serde_json::json!([[50.0, 5.0, 1.5, 20.0], [-50.0, 1.0, 1.0, 20.0]])
    })
    .unwrap_err();
    assert!(e.to_string().contains("aperture stop"), "{e}");
    let inline = with(|v| {
        v["camera"]["focal_length_mm"] = 50.85.into();
        v["camera"]["f_number"] = 4.0.into();
        v["camera"]["lens_system"] = serde_json::json!([
            [0.0, 2.0, 0.0, 18.0],
            [50.0, 5.0, 1.5, 30.0],
            [-50.0, 0.0, 1.0, 30.0]
        ])
    });
    assert!(inline.is_ok(), "{inline:?}");
}

/// A real lens system has its own distortion: the thin-lens distortion and colour models are
/// refused beside it, naming the lens field. Twin: the same scene without them validates.
#[test]
fn a_lens_system_is_not_combined_with_thin_lens_distortion_or_colour() {
    for (field, model) in [
        (
            "distortion",
            serde_json::json!({"type": "fisheye", "k1": 0.01}),
        ),
        (
            "chromatic",
            serde_json::json!({"lateral_magnification": [1.001, 1.0, 0.999]}),
        ),
    ] {
        let e = with(|v| v["camera"][field] = model.clone()).unwrap_err();
        assert_eq!(e.path(), "camera.lens_system", "{field}: {e}");
        assert!(e.to_string().contains("cannot be combined"), "{e}");
    }
    assert!(with(|_| {}).is_ok());
}

/// `camera.lens_dispersion`: its errors name their JSON path, and pbrt-v4 (one index per
/// interface) refuses it naming the field. Twin: the same scene without it exports.
#[test]
fn lens_dispersion_is_validated_and_refused_where_a_peer_cannot_express_it() {
    // The double-Gauss's glass rows given an Abbe number (air rows and the stop 0).
    let abbe: Vec<f64> = [
        1.67, 1.0, 1.67, 1.699, 1.0, 0.0, 1.603, 1.658, 1.0, 1.717, 1.0,
    ]
    .iter()
    .map(|&eta| if eta > 1.0 { 50.0 } else { 0.0 })
    .collect();
    let dispersed = |d: serde_json::Value| with(|v| v["camera"]["lens_dispersion"] = d);
    let scene = dispersed(serde_json::json!({ "abbe_v_d": abbe })).unwrap();
    let real = scene.camera.lens_system.as_ref().unwrap();
    assert_eq!(real.wavelength_nm(0), Some(656.27));
    assert!(real.channel_system(2).interfaces()[0].eta > 1.67);
    let e = pbrt::export(&ExportScene::from_scene(&scene).unwrap(), "x").unwrap_err();
    assert!(e.to_string().starts_with("camera.lens_dispersion:"), "{e}");
    let plain = Scene::load(&scene_path()).unwrap();
    assert!(pbrt::export(&ExportScene::from_scene(&plain).unwrap(), "x").is_ok());
    let path = |d| dispersed(d).unwrap_err().path().to_string();
    // The shipped file has no fifth column: nothing would disperse.
    assert_eq!(
        path(serde_json::json!({})),
        "camera.lens_dispersion.abbe_v_d"
    );
    assert_eq!(
        path(serde_json::json!({ "abbe_v_d": [50.0] })),
        "camera.lens_dispersion.abbe_v_d"
    );
    let mut bad = abbe.clone();
    bad[3] = -1.0;
    assert_eq!(
        path(serde_json::json!({ "abbe_v_d": bad })),
        "camera.lens_dispersion.abbe_v_d[3]"
    );
    assert_eq!(
        path(serde_json::json!({ "abbe_v_d": abbe, "wavelengths_nm": [656.0, 587.0, 100.0] })),
        "camera.lens_dispersion.wavelengths_nm[2]"
    );
    let thin = with(|v| {
        v["camera"]["lens_system"] = serde_json::Value::Null;
        v["camera"]["focal_length_mm"] = 50.0.into();
        v["camera"]["lens_dispersion"] = serde_json::json!({});
    });
    assert_eq!(thin.unwrap_err().path(), "camera.lens_dispersion");
}
