//! The packet width changes speed, not pictures: a render with 16 AVX-512 lanes (`Simd::Auto` on
//! a CPU with AVX-512F and DQ), one with 8 AVX2 lanes (`Simd::Avx2`) and the 4-lane baseline
//! (`Simd::Baseline`) are bitwise equal in every output channel, for every sampler, at sample
//! counts that use 8-lane packets alone (8) and 16-, 8- and 4-lane packets and scalar samples
//! (31 = 16 + 8 + 4 + 3), on the bench suite and on a scene with every packet
//! feature (rolling shutter, moving spheres, polygonal aperture, spherical focus surface,
//! vignetting, checkerboards, a plane, a BVH). Power twin: another seed changes the image, so
//! the comparison can fail.

use camsim::image::{Image, SamplerKind};
use camsim::render::{RenderOptions, Simd, render};
use camsim::scene::Scene;
use serde_json::json;

fn bits(img: &Image) -> Vec<u32> {
    let rgb = img.rgb.iter().chain(&img.variance_of_mean).flatten();
    let aux = [
        &img.depth_z_m,
        &img.distance_m,
        &img.motion_u_px,
        &img.motion_v_px,
        &img.coc_px,
    ];
    rgb.chain(aux.into_iter().flatten())
        .map(|v| v.to_bits())
        .collect()
}

fn render_with(scene: &Scene, sampler: SamplerKind, spp: u32, seed: u64, simd: Simd) -> Image {
    render(
        scene,
        &RenderOptions {
            spp: Some(spp),
            seed: Some(seed),
            sampler: Some(sampler),
            threads: Some(2),
            simd,
            ..RenderOptions::default()
        },
    )
}

fn bench_scene(name: &str) -> Scene {
    let path = format!(
        "{}/data/scenes/bench/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut s = Scene::load(std::path::Path::new(&path)).unwrap();
    // A quarter of the frame (same view, cropped): enough pixels, a short test.
    s.camera.width_px /= 2;
    s.camera.height_px /= 2;
    s.camera.sensor_width_m *= 0.5;
    s
}

/// Every packet feature at once, with more than the BVH threshold of primitives.
fn feature_scene(rolling: bool) -> Scene {
    let mut objects = vec![
        json!({"type": "rectangle", "center_m": [0, 0, 6], "u_m": [-2, 0, 0], "v_m": [0, 2, 0],
               "emission": {"checkerboard": {"color0": [0.1, 0.1, 0.1], "color1": [1, 1, 1], "size_m": 0.25}}}),
        json!({"type": "plane", "point_m": [0, -0.6, 0], "normal": [0, 1, 0], "emission": [0.3, 0.3, 0.3]}),
    ];
    for i in 0..16 {
        let f = f64::from(i);
        objects.push(json!({"type": "sphere", "center_m": [-0.8 + 0.1 * f, 0.1 * (f % 3.0), 2.0 + 0.2 * f],
            "radius_m": 0.08, "emission": [1, 0.5, 0.1 * f], "velocity_m_per_s": [3.0 - 0.4 * f, 0, 0]}));
        objects.push(
            json!({"type": "disk", "center_m": [0.8 - 0.1 * f, -0.3, 2.5 + 0.1 * f],
            "normal": [0.1, 0.3, -1], "radius_m": 0.07, "emission": [0.2, 0.9, 0.4]}),
        );
    }
    let mut shutter = json!({"open_s": 0, "close_s": 0.02, "curve": {"type": "triangle"}});
    if rolling {
        shutter["rolling"] = json!({"readout_s": 0.03, "direction": "top_to_bottom"});
    }
    let v = json!({
        "camera": {"resolution_px": [64, 48], "sensor_width_mm": 36, "focal_length_mm": 50,
                   "f_number": 2, "focus_distance_m": 3, "vignetting": true,
                   "aperture": {"shape": "polygon", "blades": 6},
                   "focus_surface": if rolling { "plane" } else { "sphere" },
                   "shutter": shutter},
        "background": [0.1, 0.2, 0.3],
        "objects": objects
    });
    Scene::from_json_str(&v.to_string()).unwrap()
}

#[test]
fn sixteen_eight_and_four_lane_renders_are_bitwise_equal() {
    let widths = [Simd::Auto, Simd::Avx2, Simd::Baseline].map(Simd::lanes);
    eprintln!(
        "lanes on this CPU: Auto {}, Avx2 {}, Baseline {}",
        widths[0], widths[1], widths[2]
    );
    let mut scenes: Vec<(String, Scene)> = [
        "layers",
        "spheres_disks",
        "many_spheres",
        "motion_curved",
        "polygon_squeeze",
    ]
    .iter()
    .map(|n| ((*n).to_owned(), bench_scene(n)))
    .collect();
    scenes.push(("features, global shutter".into(), feature_scene(false)));
    scenes.push(("features, rolling shutter".into(), feature_scene(true)));
    for (name, scene) in &scenes {
        for sampler in [
            SamplerKind::Independent,
            SamplerKind::Stratified,
            SamplerKind::Sobol,
        ] {
            for spp in [8, 31] {
                let b = render_with(scene, sampler, spp, 5, Simd::Baseline);
                for simd in [Simd::Auto, Simd::Avx2] {
                    let a = render_with(scene, sampler, spp, 5, simd);
                    assert!(
                        bits(&a) == bits(&b),
                        "{name}, {sampler:?}, {spp} spp: {simd:?} ({} lanes) and 4-lane renders differ",
                        simd.lanes()
                    );
                }
            }
        }
    }
    // Power twin: the comparison sees a change of seed.
    let (_, scene) = &scenes[0];
    let a = render_with(scene, SamplerKind::Sobol, 15, 5, Simd::Auto);
    let c = render_with(scene, SamplerKind::Sobol, 15, 6, Simd::Baseline);
    assert!(bits(&a) != bits(&c));
}
