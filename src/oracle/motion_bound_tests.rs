//! The closed form of moving pixels (one reachable layer moving along film `x`, film `x` and time
//! folded; `papers/layered-oracle.md` §4, "Moving pixels in closed form") against a much finer
//! adaptive integration of the same pixels: its proven bound covers the difference on every
//! entry; a scene whose layer moves 10⁻⁶ faster (a perturbed integrand) is caught.

use crate::oracle::convert::layered_from_scene;
use crate::oracle::image::{ErrorKind, ExpectedImage, Shortcuts, integrate_image_with};
use crate::oracle::layered::LayeredScene;
use crate::scene::Scene;
use serde_json::Value;

fn load(name: &str, resolution_px: [u32; 2], speed_scale: f64) -> LayeredScene {
    let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    j["camera"]["resolution_px"] = serde_json::json!(resolution_px);
    for o in j["objects"].as_array_mut().unwrap() {
        if let Some(v) = o.get_mut("velocity_m_per_s") {
            let x = v[0].as_f64().unwrap();
            v[0] = serde_json::json!(x * speed_scale);
        }
    }
    layered_from_scene(&Scene::from_json_str(&j.to_string()).unwrap()).unwrap()
}

/// The motion-bound pixels of `closed`, how many of their entries differ from `reference` by
/// more than the bound plus the reference's estimate, the worst such ratio, and the largest bound.
fn compare(closed: &ExpectedImage, reference: &ExpectedImage) -> (usize, usize, f64, f64) {
    let (mut pixels, mut outside, mut worst, mut largest) = (0, 0, 0.0_f64, 0.0_f64);
    for i in 0..closed.mean.len() {
        if closed.error_kinds[i] != ErrorKind::MotionBound {
            continue;
        }
        pixels += 1;
        let (c, r) = (closed.pixel_law(i), reference.pixel_law(i));
        for (k, id) in c.ids.iter().enumerate() {
            let j = r.ids.iter().position(|x| x == id).expect("same outcomes");
            let d = (c.probabilities[k] - r.probabilities[j]).abs();
            let allowed = c.errors[k] + r.errors[j];
            outside += usize::from(d > allowed);
            worst = worst.max(d / allowed);
            largest = largest.max(c.errors[k]);
        }
    }
    (pixels, outside, worst, largest)
}

#[test]
fn motion_bounds_cover_a_much_finer_integration_and_a_perturbed_speed_is_caught() {
    let mut total = 0;
    let mut twin_outside = 0;
    for (name, res) in [
        ("oracle_motion_box", [24, 16]),
        ("oracle_motion_trapezoid", [24, 16]),
        ("cycles_rolling", [32, 16]),
    ] {
        let scene = load(name, res, 1.0);
        let closed = integrate_image_with(&scene, 1e-5, Shortcuts::On);
        let reference = integrate_image_with(&scene, 1e-10, Shortcuts::StaticClosedFormOnly);
        assert_eq!(reference.unconverged_pixels, 0, "{name}");
        let (pixels, outside, worst, largest) = compare(&closed, &reference);
        let twin = integrate_image_with(&load(name, res, 1.0 + 1e-6), 1e-5, Shortcuts::On);
        let (_, t_out, t_worst, _) = compare(&twin, &reference);
        eprintln!(
            "{name}: {pixels} motion-bound pixels, largest bound {largest:.1e}, worst |Δp|/(bound + reference estimate) {worst:.2e}; twin (speed +1e-6): {t_out} entries outside, worst {t_worst:.1}"
        );
        assert_eq!(outside, 0, "{name}: worst {worst}");
        total += pixels;
        twin_outside += t_out;
    }
    assert!(total >= 200, "{total}");
    assert!(twin_outside > 20, "{twin_outside}");
}
