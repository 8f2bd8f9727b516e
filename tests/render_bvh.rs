//! The BVH changes speed, not pictures: renders with the tree are bitwise equal to the flat loop
//! over every primitive (ties broken by primitive index in both), on the packet path (emission
//! only: spheres, rectangles, disks, a plane, moving objects under a shutter) and on the scalar
//! path (albedo, boxes, SDF, shadow rays to point and area lights). Power twin: another seed
//! changes the image, so the equality check can fail.

use camsim::render::{RenderOptions, render, render_flat};
use camsim::scene::Scene;
use serde_json::{Value, json};

/// A deterministic pseudo-random value in [0, 1) for index `i`, channel `k`.
fn h(i: u64, k: u64) -> f64 {
    (camsim::sampling::rng::mix64(i * 7 + k) >> 11) as f64 / (1u64 << 53) as f64
}

fn objects(n: u64, lit: bool) -> Vec<Value> {
    (0..n)
        .map(|i| {
            let c = [
                h(i, 0) * 2.0 - 1.0,
                h(i, 1) * 1.5 - 0.75,
                2.0 + 3.0 * h(i, 2),
            ];
            let mut o = match i % 4 {
                0 => json!({"type": "sphere", "center_m": c, "radius_m": 0.02 + 0.06 * h(i, 3)}),
                1 => {
                    json!({"type": "rectangle", "center_m": c, "u_m": [0.08 * h(i, 4) + 0.01, 0.02, 0],
                            "v_m": [0.01, -0.08 * h(i, 5) - 0.01, 0.01]})
                }
                2 => json!({"type": "disk", "center_m": c, "normal": [h(i, 6) - 0.5, 0.3, -1],
                            "radius_m": 0.03 + 0.05 * h(i, 7)}),
                _ if lit => json!({"type": "box", "center_m": c, "half_extents_m": [0.04, 0.03, 0.05]}),
                _ => json!({"type": "sphere", "center_m": c, "radius_m": 0.04,
                            "velocity_m_per_s": [3.0 * h(i, 8) - 1.5, 1.0, 0.0]}),
            };
            let colour = [h(i, 9), h(i, 10), 0.5];
            o[if lit { "albedo" } else { "emission" }] = json!(colour);
            o
        })
        .collect()
}

fn scene(n: u64, lit: bool, rolling: bool) -> Scene {
    let mut objs = objects(n, lit);
    objs.push(
        json!({"type": "plane", "point_m": [0, -0.9, 0], "normal": [0, 1, 0],
                     if lit { "albedo" } else { "emission" }: [0.3, 0.3, 0.3]}),
    );
    let mut v = json!({
        "camera": {"resolution_px": [48, 36], "sensor_width_mm": 36, "focal_length_mm": 50,
                   "f_number": 2.8, "focus_distance_m": 3,
                   "shutter": {"open_s": 0, "close_s": 0.02, "curve": {"type": "triangle"}}},
        "background": [0.05, 0.1, 0.15],
        "objects": objs,
        "render": {"spp": 7, "seed": 3, "sampler": "sobol"}
    });
    if rolling {
        // Row delays up to 0.08 s: moving spheres travel several radii past the global interval.
        v["camera"]["shutter"]["rolling"] =
            json!({"readout_s": 0.08, "direction": "bottom_to_top"});
    }
    if lit {
        v["objects"]
            .as_array_mut()
            .unwrap()
            .push(json!({"type": "sdf", "albedo": [0.8, 0.8, 0.8],
            "sdf": {"type": "sphere", "center_m": [0.3, 0.2, 2.5], "radius_m": 0.15}}));
        v["lights"] = json!([
            {"type": "point", "position_m": [1, 2, 0], "intensity": [4, 4, 4]},
            {"type": "rectangle", "center_m": [-1, 1.5, 3], "u_m": [0.3, 0, 0], "v_m": [0, 0, 0.3],
             "radiance": [3, 3, 3]}]);
    }
    Scene::from_json_str(&v.to_string()).unwrap()
}

fn bits(img: &camsim::image::Image) -> Vec<u32> {
    img.rgb
        .iter()
        .chain(&img.variance_of_mean)
        .flatten()
        .chain(&img.depth_z_m)
        .chain(&img.motion_u_px)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn tree_and_flat_loop_give_bitwise_equal_images() {
    for (n, lit, rolling) in [(300, false, false), (300, false, true), (120, true, false)] {
        let s = scene(n, lit, rolling);
        for spp in [7, 16] {
            let tree = render(
                &s,
                &RenderOptions {
                    spp: Some(spp),
                    threads: Some(2),
                    ..Default::default()
                },
            );
            let flat = render_flat(
                &s,
                &RenderOptions {
                    spp: Some(spp),
                    threads: Some(2),
                    ..Default::default()
                },
            );
            assert_eq!(
                bits(&tree),
                bits(&flat),
                "{n} objects, lit {lit}, rolling {rolling}, {spp} spp"
            );
            // Power twin: the comparison sees a change of seed.
            let other = render(
                &s,
                &RenderOptions {
                    spp: Some(spp),
                    seed: Some(4),
                    threads: Some(2),
                    ..Default::default()
                },
            );
            assert_ne!(bits(&tree), bits(&other));
        }
    }
}
