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

/// The Cycles export round trip through the CLI (`validation/cycles/roundtrip.py`): Blender
/// 5.0.1 Cycles rendered `camsim export cycles data/scenes/cycles_pentagon_bokeh.json` as 8
/// replicates of 256 spp, and twins whose exported `aperture_fstop` was divided by 1.10 and by
/// 1.03 (an exporter's aperture 10 % and 3 % too wide). `camsim oracle` then `camsim
/// check-image --replicates --expected` must pass the correct export and fail both twins, with
/// the verdicts stored beside the script (validation/cycles/roundtrip.json).
#[test]
fn cycles_renders_of_the_export_pass_check_image_and_wrong_aperture_twins_fail() {
    let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let read_json = |rel: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(root.join(rel)).unwrap()).unwrap()
    };
    let manifest = read_json("data/cycles/roundtrip/manifest.json");
    let stored = read_json("validation/cycles/roundtrip.json");
    let scene = root.join(manifest["scene"].as_str().unwrap());
    let scene = scene.to_str().unwrap();
    let sha = |p: &std::path::Path| camsim::io::sha256_hex(&std::fs::read(p).unwrap());
    assert_eq!(
        sha(std::path::Path::new(scene)),
        manifest["scene_sha256"].as_str().unwrap(),
        "the scene changed since its round trip was rendered: rerun validation/cycles/roundtrip.sh"
    );
    let (_, export, _) = camsim(&["export", "cycles", scene]);
    let export: serde_json::Value = serde_json::from_str(&export).unwrap();
    let oracle = cli_common::tmp_in("cycles_roundtrip", "oracle.exr");
    let _ = std::fs::remove_file(&oracle);
    let (code, _, err) = camsim(&["oracle", scene, "--out", oracle.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let variants = manifest["variants"].as_object().unwrap();
    assert_eq!(variants.len(), 3);
    for (name, v) in variants {
        assert_eq!(
            v["exporter_version"], export["exporter_version"],
            "{name}: rerender"
        );
        let mut files = Vec::new();
        for f in v["files"].as_array().unwrap() {
            let path = root.join(f["exr"].as_str().unwrap());
            assert_eq!(
                sha(&path),
                f["exr_sha256"].as_str().unwrap(),
                "{}",
                path.display()
            );
            files.push(path.to_str().unwrap().to_owned());
        }
        let spp = manifest["spp"].to_string();
        let mut args = vec!["check-image", "--replicates", "--spp", &spp, "--json"];
        args.extend(["--expected", oracle.to_str().unwrap(), scene]);
        args.extend(files.iter().map(String::as_str));
        let (code, out, err) = camsim(&args);
        let want = &stored["variants"][name];
        let must_pass = want["must_pass"].as_bool().unwrap();
        assert_eq!(code, if must_pass { 0 } else { 1 }, "{name}: {out}{err}");
        let got: serde_json::Value = serde_json::from_str(&out).unwrap();
        let p = |r: &serde_json::Value| r["direction_p"].as_f64().unwrap();
        let (now, then) = (p(&got), p(&want["check_image"]));
        assert!(
            (now - then).abs() <= 1e-9 * then.max(1e-300),
            "{name}: direction p {now:e}, stored {then:e}"
        );
    }
    let _ = std::fs::remove_file(&oracle);
}
