//! `coc.px` on pixels that see the background is the thin lens's limit at infinity.
//!
//! A miss has depth +∞, where `c = A·f·(S2 − S1)/(S2·(S1 − f))` tends to `A·f/(S1 − f)`. Writing
//! the depth as f64::MAX once overflowed `S2·(S1 − f)` whenever `S1 − f > 1 m` and gave 0 (issue 26).

use camsim::optics::Framing;
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use std::path::{Path, PathBuf};

/// Every scene file under `data/scenes/`, sub-folders included.
fn scene_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            scene_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "json") {
            out.push(path);
        }
    }
}

/// The closed-form limit in pixels, written out here rather than through the crate's functions:
/// physical framing `A·f/(S1 − f) · P/W`; focal-length framing scales sensor lengths by
/// `f/v1 = (S1 − f)/S1`, so `A·f/S1 · P/W`.
fn limit_px(scene: &Scene) -> f64 {
    let c = &scene.camera;
    let (a, f, s1) = (
        c.lens.aperture_diameter_m(),
        c.lens.focal_length_m(),
        c.lens.focus_distance_m(),
    );
    let sensor_m = match c.framing {
        Framing::Physical => a * f / (s1 - f),
        Framing::FocalLength => a * f / s1,
    };
    sensor_m * f64::from(c.width_px) / c.sensor_width_m
}

/// Renders `scene` small and checks every miss; returns the number of misses.
fn check_misses(name: &str, scene: &Scene) -> usize {
    let image = render(
        scene,
        &RenderOptions {
            spp: Some(1),
            ..RenderOptions::default()
        },
    );
    let want = limit_px(scene);
    assert!(want > 0.0 && want.is_finite(), "{name}: limit {want}");
    let mut misses = 0;
    for (i, &z) in image.depth_z_m.iter().enumerate() {
        if z.is_infinite() {
            misses += 1;
            let got = f64::from(image.coc_px[i]);
            assert!(
                (got - want).abs() <= 1e-6 * want,
                "{name}: pixel {i} misses, coc.px {got}, limit at infinity {want}"
            );
        }
    }
    misses
}

#[test]
fn every_scene_has_the_limit_at_infinity_on_its_misses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes");
    let mut files = Vec::new();
    scene_files(&root, &mut files);
    assert!(files.len() >= 20, "found only {} scenes", files.len());
    let (mut misses, mut far_focus_misses) = (0, 0);
    for path in &files {
        let name = path.display().to_string();
        let mut scene = Scene::load(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        // Small, same aspect: a pixel's CoC scales with the width, which the limit accounts for.
        let k = (scene.camera.width_px / 48).max(1);
        scene.camera.width_px = (scene.camera.width_px / k).max(1);
        scene.camera.height_px = (scene.camera.height_px / k).max(1);
        misses += check_misses(&name, &scene);
        // Refocused beyond f + 1 m, where the old f64::MAX depth overflowed to a CoC of 0.
        let f = scene.camera.lens.focal_length_m();
        let far = scene.camera.lens.focus_distance_m().max(f + 1.5);
        scene.camera.lens = scene.camera.lens.with_focus_distance(far).unwrap();
        far_focus_misses += check_misses(&format!("{name} at {far} m"), &scene);
    }
    // The check has something to check: backgrounds are common in the examples.
    assert!(misses > 100, "only {misses} miss pixels");
    assert!(
        far_focus_misses > 100,
        "only {far_focus_misses} miss pixels"
    );
}
