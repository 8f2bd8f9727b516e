//! Bad scene files give errors that name the JSON path of the problem.

use camsim::scene::{EXAMPLE_SCENE_JSON, Scene};
use serde_json::{Value, json};

fn example() -> Value {
    serde_json::from_str(EXAMPLE_SCENE_JSON).unwrap()
}

/// Validate an edited example and return the error text, which must start with `path`.
fn error_of(text: &str, path: &str) -> String {
    let err = Scene::from_json_str(text).expect_err("scene must be rejected");
    let msg = err.to_string();
    assert_eq!(err.path(), path, "wrong path in: {msg}");
    assert!(msg.starts_with(&format!("{path}: ")), "{msg}");
    msg
}

fn edited(edit: impl FnOnce(&mut Value)) -> String {
    let mut v = example();
    edit(&mut v);
    v.to_string()
}

#[test]
fn missing_field_is_named() {
    let t = edited(|v| {
        v["objects"][0].as_object_mut().unwrap().remove("radius_m");
    });
    let m = error_of(&t, "objects[0].radius_m");
    assert!(m.contains("missing field `radius_m`"), "{m}");
    let t = edited(|v| {
        v["camera"]
            .as_object_mut()
            .unwrap()
            .remove("focus_distance_m");
    });
    error_of(&t, "camera.focus_distance_m");
}

#[test]
fn wrong_type_is_named() {
    let t = edited(|v| v["objects"][2]["radius_m"] = json!("big"));
    let m = error_of(&t, "objects[2].radius_m");
    assert!(m.contains("invalid type"), "{m}");
    let t = edited(|v| v["camera"]["resolution_px"] = json!([320]));
    error_of(&t, "camera.resolution_px");
    let t = edited(|v| v["objects"][1]["emission"]["checkerboard"]["size_m"] = json!([1]));
    error_of(&t, "objects[1].emission");
}

#[test]
fn unknown_shape_is_named() {
    let t = edited(|v| v["objects"][1]["type"] = json!("cone"));
    let m = error_of(&t, "objects[1].type");
    assert!(m.contains("\"cone\"") && m.contains("sphere"), "{m}");
    let t = edited(|v| v["camera"]["aperture"]["shape"] = json!("star"));
    error_of(&t, "camera.aperture.shape");
}

#[test]
fn unknown_field_is_named() {
    let t = edited(|v| v["objects"][0]["radius_mm"] = json!(1.0));
    let m = error_of(&t, "objects[0].radius_mm");
    assert!(m.contains("unknown field"), "{m}");
}

#[test]
fn format_1_names_are_refused_with_their_format_2_names() {
    for (edit, path, new) in [
        (
            &(|v: &mut Value| v["objects"][0]["radius"] = json!(1.0)) as &dyn Fn(&mut Value),
            "objects[0].radius",
            "radius_m",
        ),
        (
            &|v| v["camera"]["look_at"] = json!([0, 0, 1]),
            "camera.look_at",
            "look_at_m",
        ),
        (
            &|v| v["objects"][1]["center"] = json!([0, 0, 1]),
            "objects[1].center",
            "center_m",
        ),
        (
            &|v| {
                v["lights"] =
                    json!([{"type": "point", "position": [0, 1, 0], "intensity": [1, 1, 1]}])
            },
            "lights[0].position",
            "position_m",
        ),
    ] {
        let t = edited(edit);
        let m = error_of(&t, path);
        assert!(m.contains(&format!("renamed it `{new}`")), "{m}");
    }
    // A file that says it is format 1 is told what changed; an unknown version is refused.
    let m = error_of(&edited(|v| v["version"] = json!(1)), "version");
    assert!(m.contains("resolution → resolution_px"), "{m}");
    let m = error_of(&edited(|v| v["version"] = json!(3)), "version");
    assert!(m.contains("reads scene format 2"), "{m}");
    // Without a version a file is read as the current format.
    let t = edited(|v| {
        v.as_object_mut().unwrap().remove("version");
    });
    Scene::from_json_str(&t).unwrap();
}

#[test]
fn negative_radius_is_named() {
    let t = edited(|v| v["objects"][2]["radius_m"] = json!(-1.0));
    let m = error_of(&t, "objects[2].radius_m");
    assert!(m.contains("must be > 0"), "{m}");
}

#[test]
fn focus_below_focal_length_is_named() {
    let t = edited(|v| v["camera"]["focus_distance_m"] = json!(0.01));
    let m = error_of(&t, "camera.focus_distance_m");
    assert_eq!(
        m,
        "camera.focus_distance_m: must exceed focal length 0.05 m, got 0.01"
    );
}

#[test]
fn nan_is_named() {
    // JSON has no NaN literal: the parser rejects it where it stands.
    let t = EXAMPLE_SCENE_JSON.replace("\"radius_m\": 0.05", "\"radius_m\": NaN");
    error_of(&t, "objects[0].radius_m");
    // A NaN built in code is caught by validation.
    let mut f = camsim::scene::SceneFile::from_json_str(EXAMPLE_SCENE_JSON).unwrap();
    f.camera.sensor_width_mm = f64::NAN;
    let e = f.validate().unwrap_err();
    assert_eq!(e.path(), "camera.sensor_width_mm");
    assert!(e.to_string().contains("finite"), "{e}");
}

#[test]
fn sdf_errors_reach_nested_children() {
    let t = edited(|v| {
        v["objects"] = json!([{ "type": "sdf", "emission": [1, 1, 1], "sdf": {
            "type": "smooth_union", "blend_m": 0.1, "children": [
                { "type": "sphere", "center_m": [0, 0, 3], "radius_m": 0.5 },
                { "type": "box", "center_m": [0, 0, 3], "half_extents_m": [0.2, -0.2, 0.2] } ] } }]);
    });
    error_of(&t, "objects[0].sdf.children[1].half_extents_m[1]");
    let t = t.replace("\"radius_m\":0.5", "\"radius_m\":\"x\"");
    error_of(&t, "objects[0].sdf.children[0].radius_m");
}

#[test]
fn aperture_choice_is_checked() {
    let t = edited(|v| v["camera"]["aperture_diameter_mm"] = json!(10.0));
    error_of(&t, "camera.aperture_diameter_mm");
    let t = edited(|v| {
        v["camera"].as_object_mut().unwrap().remove("f_number");
    });
    error_of(&t, "camera.f_number");
    let t = edited(|v| v["camera"]["aperture"]["blades"] = json!(2));
    error_of(&t, "camera.aperture.blades");
}

#[test]
fn minimal_forms_are_accepted() {
    let t = edited(|v| {
        v["camera"]["aperture"] = json!({ "shape": "circle" });
        v["camera"].as_object_mut().unwrap().remove("f_number");
        v["camera"]["aperture_diameter_mm"] = json!(25.0);
    });
    let s = Scene::from_json_str(&t).unwrap();
    assert!((s.camera.lens.f_number() - 2.0).abs() < 1e-12);
}

#[test]
fn shutter_curves_from_the_sampling_module_are_accepted() {
    let t = edited(|v| v["camera"]["shutter"]["curve"] = json!({"type": "triangle", "peak": 0.3}));
    let s = Scene::from_json_str(&t).unwrap();
    assert_eq!(s.camera.shutter.unwrap().curve().name(), "triangle");
    let t = edited(|v| v["camera"]["shutter"]["close_s"] = json!(-1.0));
    error_of(&t, "camera.shutter.close_s");
    let t = edited(|v| v["camera"]["shutter"]["curve"] = json!({"type": "sideways"}));
    let e = Scene::from_json_str(&t).unwrap_err();
    assert!(e.path().starts_with("camera.shutter.curve"), "{e}");
}
