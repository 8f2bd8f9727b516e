//! Every object of the example and demo scenes shows: blacking it out changes the picture.
//!
//! A one-sided emitter whose normal faces away from the camera renders black, as an occluder; the
//! example's checkerboard once did (issue 26). Making each object black in turn (no emission, no
//! albedo) must darken some pixel; an object already black changes nothing.

use camsim::render::{RenderOptions, render};
use camsim::scene::{EXAMPLE_SCENE_JSON, Scene, Texture};
use glam::DVec3;

fn small_render(scene: &Scene) -> Vec<[f32; 3]> {
    let mut scene = scene.clone();
    // Small, same aspect, deterministic: visibility does not need resolution or samples.
    let k = (scene.camera.width_px / 96).max(1);
    scene.camera.width_px /= k;
    scene.camera.height_px /= k;
    let options = RenderOptions {
        spp: Some(16),
        ..RenderOptions::default()
    };
    render(&scene, &options).rgb
}

fn check_every_object_shows(name: &str, scene: &Scene) {
    let full = small_render(scene);
    for i in 0..scene.objects.len() {
        let mut dark = scene.clone();
        dark.objects[i].emission = Texture::Constant(DVec3::ZERO);
        dark.objects[i].albedo = None;
        let without = small_render(&dark);
        // Same seed, same sample positions: only pixels that see object i can change.
        let brightened = full
            .iter()
            .zip(&without)
            .filter(|(a, b)| (0..3).any(|c| a[c] > b[c] + 1e-4))
            .count();
        assert!(
            brightened > 0,
            "{name}: object {i} ({:?}) contributes nothing to the picture (facing away?)",
            scene.objects[i].shape
        );
    }
}

#[test]
fn every_object_of_the_example_and_demo_scenes_is_visible() {
    check_every_object_shows(
        "scene --example",
        &Scene::from_json_str(EXAMPLE_SCENE_JSON).unwrap(),
    );
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scenes/");
    for file in ["example.json", "demo.json"] {
        let scene = Scene::load(std::path::Path::new(&format!("{root}{file}"))).unwrap();
        check_every_object_shows(file, &scene);
    }
}

/// Power twin: the example with its checkerboard turned away (the old file) fails the check.
#[test]
#[should_panic(expected = "contributes nothing")]
fn a_rectangle_facing_away_is_caught() {
    let text = EXAMPLE_SCENE_JSON.replace("\"u_m\": [-2, 0, 0]", "\"u_m\": [2, 0, 0]");
    assert_ne!(text, EXAMPLE_SCENE_JSON);
    check_every_object_shows("flipped example", &Scene::from_json_str(&text).unwrap());
}
