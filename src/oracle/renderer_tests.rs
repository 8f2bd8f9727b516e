//! camsim's own renderer judged by check-image against the exact oracle, on the layered test
//! scenes, and the power twins: the same harness must reject broken renders.

use crate::io::SampleType;
use crate::optics::{FocusSurface, ThinLens};
use crate::oracle::judge::{check_image, fit_coc_scale};
use crate::oracle::{convert::layered_from_scene, image::integrate_image, layered::LayeredScene};
use crate::render::{RenderOptions, render};
use crate::scene::Scene;

const ALPHA: f64 = 1e-4;

fn scene(name: &str) -> Scene {
    let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::load(std::path::Path::new(&path)).expect("test scene loads")
}

fn rendered(s: &Scene, spp: u32, seed: u64) -> Vec<[f64; 3]> {
    let img = render(
        s,
        &RenderOptions {
            spp: Some(spp),
            seed: Some(seed),
            ..RenderOptions::default()
        },
    );
    img.rgb.iter().map(|p| p.map(f64::from)).collect()
}

fn judged(
    oracle_scene: &LayeredScene,
    img: &[[f64; 3]],
    spp: u32,
) -> crate::oracle::judge::Verdict {
    check_image(
        &integrate_image(oracle_scene, 1e-4),
        img,
        spp,
        ALPHA,
        SampleType::F32,
    )
}

const SCENES: [&str; 7] = [
    "oracle_circle_far",
    "oracle_polygon_near",
    "oracle_occlusion",
    "oracle_squeeze",
    "oracle_motion_box",
    "oracle_motion_trapezoid",
    "oracle_macro",
];

#[test]
fn renderer_passes_check_image_on_every_layered_scene() {
    let spp = 256;
    let mut failures = Vec::new();
    for (i, name) in SCENES.iter().enumerate() {
        let s = scene(name);
        let l = layered_from_scene(&s).unwrap();
        let img = rendered(&s, spp, 1000 + i as u64);
        let v = judged(&l, &img, spp);
        // (The CoC-scale fit costs ~20 oracle runs; the power test below exercises it.)
        println!(
            "{name}: worst pixel p {:.3e}, global p {:.3e}",
            v.min_pixel_p, v.p_value
        );
        if !v.passed {
            failures.push(format!(
                "{name}: {:.4} / p {:.3e} / worst {:?}",
                v.min_pixel_p,
                v.p_value,
                v.worst.first()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn renderer_passes_check_image_with_rounded_and_convex_apertures() {
    use crate::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
    let shapes = [
        ShapeSpec::Rounded {
            blades: 7,
            rotation_deg: 10.0,
            roundness: 0.6,
        },
        ShapeSpec::Convex {
            vertices: vec![
                [1.0, 0.0],
                [0.2, 0.9],
                [-0.8, 0.4],
                [-0.6, -0.7],
                [0.3, -0.8],
            ],
        },
    ];
    for (i, shape) in shapes.into_iter().enumerate() {
        let mut s = scene("oracle_polygon_near");
        s.camera.aperture = Aperture::new(&ApertureSpec {
            shape,
            squeeze: 1.2,
        })
        .unwrap();
        let l = layered_from_scene(&s).unwrap();
        let v = judged(&l, &rendered(&s, 256, 2000 + i as u64), 256);
        assert!(
            v.passed,
            "{:?}: pass fraction {:.4}, p {:.3e}",
            s.camera.aperture.spec().shape,
            v.pass_fraction,
            v.p_value
        );
    }
}

#[test]
fn power_renderer_with_aperture_5_percent_too_large_fails() {
    let s = scene("oracle_occlusion");
    let l = layered_from_scene(&s).unwrap();
    let mut broken = s.clone();
    let lens = s.camera.lens;
    broken.camera.lens = ThinLens::new(
        lens.focal_length_m(),
        lens.aperture_diameter_m() * 1.05,
        lens.focus_distance_m(),
    )
    .unwrap();
    let img = rendered(&broken, 1024, 21);
    let v = judged(&l, &img, 1024);
    assert!(
        !v.passed,
        "worst pixel p {}, global p {}",
        v.min_pixel_p, v.p_value
    );
    let fit = fit_coc_scale(&l, &img, 1024, 1e-3);
    println!("aperture ×1.05: fitted CoC scale {:.4}", fit.scale);
    assert!((fit.scale - 1.05).abs() < 0.02, "{fit:?}");
}

#[test]
fn power_renderer_with_focal_sphere_in_a_wide_angle_scene_fails() {
    let s = scene("oracle_wide");
    let l = layered_from_scene(&s).unwrap();
    let mut broken = s.clone();
    broken.camera.focus_surface = FocusSurface::Sphere;
    let v = judged(&l, &rendered(&broken, 1024, 22), 1024);
    assert!(
        !v.passed,
        "worst pixel p {}, global p {}",
        v.min_pixel_p, v.p_value
    );
    // Twin: the correct focus plane passes the same harness.
    let ok = judged(&l, &rendered(&s, 256, 23), 256);
    assert!(
        ok.passed,
        "worst pixel p {}, global p {}",
        ok.min_pixel_p, ok.p_value
    );
}

#[test]
fn power_renderer_with_shutter_centred_on_close_fails() {
    let s = scene("oracle_motion_trapezoid");
    let l = layered_from_scene(&s).unwrap();
    let mut broken = s.clone();
    let sh = s.camera.shutter.clone().unwrap();
    broken.camera.shutter = Some(sh.shifted(0.5 * sh.duration_s()).unwrap());
    let v = judged(&l, &rendered(&broken, 256, 24), 256);
    assert!(
        !v.passed,
        "worst pixel p {}, global p {}",
        v.min_pixel_p, v.p_value
    );
}
