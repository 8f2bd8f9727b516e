//! `camsim export`: exit codes, messages naming the field, atomic output.

use crate::cli_common;
use cli_common::camsim_out_err as camsim;

fn scene_path(name: &str) -> String {
    format!(
        "{}/data/scenes/{name}",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
    )
}

#[test]
fn exports_each_target_and_writes_the_out_file() {
    let scene = scene_path("mitsuba_dof_layers.json");
    let (code, dict, _) = camsim(&["export", "mitsuba", &scene]);
    assert_eq!(code, 0);
    assert!(dict.contains("def scene_dict():"));
    let (code, xml, _) = camsim(&["export", "mitsuba", &scene, "--format", "xml"]);
    assert_eq!(code, 0);
    assert!(xml.starts_with("<?xml"));
    let (code, pbrt, _) = camsim(&["export", "pbrt", &scene]);
    assert_eq!(code, 0);
    assert!(pbrt.contains("Camera \"perspective\""));
    let (code, json, _) = camsim(&["export", "cycles", &scene]);
    assert_eq!(code, 0);
    assert!(serde_json::from_str::<serde_json::Value>(&json).is_ok());
    let dir = std::env::temp_dir().join(format!("camsim-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("scene.xml");
    let (code, _, _) = camsim(&[
        "export",
        "mitsuba",
        &scene,
        "--format",
        "xml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), xml);
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "no temp file left behind"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_and_names_the_problem() {
    // The renderer's demo-style bench scene is fine; a polygonal aperture is refused for Mitsuba.
    let dir = std::env::temp_dir().join(format!("camsim-export-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(scene_path("mitsuba_dof_layers.json")).unwrap();
    let poly = text.replace(
        r#""aperture": { "shape": "circle" }"#,
        r#""aperture": { "shape": "polygon", "blades": 6 }"#,
    );
    assert_ne!(poly, text);
    let path = dir.join("poly.json");
    std::fs::write(&path, poly).unwrap();
    let (code, _, err) = camsim(&["export", "mitsuba", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("camera.aperture.shape") && err.contains("circular only"),
        "{err}"
    );
    let (code, _, err) = camsim(&[
        "export",
        "pbrt",
        &scene_path("mitsuba_checker.json"),
        "--format",
        "xml",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--format"), "{err}");
    let (code, _, err) = camsim(&["export", "mitsuba", "/nonexistent/scene.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read scene"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
