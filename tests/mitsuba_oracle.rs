//! Mitsuba 3.9.1's stored references against camsim's exact layered-scene oracle: for every stored
//! scene the oracle can express, `check_image` at Mitsuba's spp must pass (per-pixel Šidák z and
//! global χ², as `camsim check-image` does). Power twin: the oracle of the same scene with a 5 %
//! wider aperture must reject Mitsuba's image. Framing of `mitsuba_dof_layers`: physical (the
//! exported fov is from the image distance v).

use crate::mitsuba_common;

use camsim::io::SampleType;
use camsim::oracle::{convert::layered_from_scene, image::integrate_image, judge::check_image};
use camsim::scene::Scene;
use mitsuba_common::{read_exr, repo_path};

const TOLERANCE: f64 = 1e-6;
const ALPHA: f64 = 1e-4;

fn mitsuba_spp() -> u32 {
    let text = std::fs::read_to_string(repo_path("data/mitsuba/manifest.json")).unwrap();
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    m["spp"].as_u64().unwrap() as u32
}

fn scene(name: &str, aperture_scale: f64) -> Scene {
    let text = std::fs::read_to_string(repo_path(&format!("data/scenes/{name}.json"))).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    mitsuba_common::widen_aperture(&mut json, aperture_scale);
    Scene::from_json_str(&json.to_string()).unwrap()
}

fn mitsuba_mean(name: &str) -> Vec<[f64; 3]> {
    let img = read_exr(&repo_path(&format!("data/mitsuba/{name}.exr")));
    (0..img.width * img.height)
        .map(|i| ["R", "G", "B"].map(|c| f64::from(img.channel(c)[i])))
        .collect()
}

#[test]
fn mitsuba_references_pass_check_image_against_the_oracle() {
    let mut checked = Vec::new();
    for name in [
        "mitsuba_dof_layers",
        "mitsuba_checker",
        "mitsuba_conventions",
        "mitsuba_dof_mixed",
    ] {
        let Ok(layered) = layered_from_scene(&scene(name, 1.0)) else {
            continue; // outside the exact class (spheres, tilted or rotated layers, ...)
        };
        let expected = integrate_image(&layered, TOLERANCE);
        let v = check_image(
            &expected,
            &mitsuba_mean(name),
            mitsuba_spp(),
            ALPHA,
            SampleType::F32,
        );
        eprintln!(
            "{name}: worst pixel p {:.3e}, global {:?}, p {:.3e}",
            v.min_pixel_p, v.channels, v.p_value
        );
        assert!(
            v.passed,
            "{name}: Mitsuba fails check-image: {:?}",
            (v.min_pixel_p, v.p_value, &v.worst)
        );
        checked.push(name);
    }
    assert!(
        checked.contains(&"mitsuba_dof_layers"),
        "the layered DoF scene must be checked"
    );
}

#[test]
fn power_twin_oracle_with_a_wider_aperture_rejects_mitsuba() {
    let layered = layered_from_scene(&scene("mitsuba_dof_layers", 1.05)).unwrap();
    let expected = integrate_image(&layered, TOLERANCE);
    let v = check_image(
        &expected,
        &mitsuba_mean("mitsuba_dof_layers"),
        mitsuba_spp(),
        ALPHA,
        SampleType::F32,
    );
    assert!(
        !v.passed,
        "a 5% aperture error was not detected: {} {}",
        v.min_pixel_p, v.p_value
    );
}
