//! The `render` and `scene` subcommands: outputs, exit codes, error messages.

mod cli_common;
use cli_common::camsim_out_err as camsim;

fn tempdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn render_writes_exr_png_and_sidecar_and_reports_stats() {
    let dir = tempdir("render");
    let scene = dir.join("s.json");
    std::fs::write(
        &scene,
        r#"{"camera": {"resolution_px": [12, 8], "sensor_width_mm": 36, "focal_length_mm": 50,
            "f_number": 2, "focus_distance_m": 2},
            "objects": [{"type": "sphere", "center_m": [0, 0, 3], "radius_m": 0.3, "emission": [1, 1, 1]}]}"#,
    )
    .unwrap();
    let out = dir.join("img.exr");
    let (code, stdout, stderr) = camsim(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--spp",
        "5",
        "--seed",
        "3",
        "--sampler",
        "sobol",
        "--threads",
        "2",
        "--quiet",
        "--stats",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("samples/s") && stdout.contains("12 x 8 px, 5 spp"),
        "{stdout}"
    );
    assert!(stderr.is_empty(), "--quiet: {stderr}");
    let exr = camsim::io::read_exr(&out).unwrap();
    assert_eq!(exr.text_attributes["camsim/sampler"], "sobol");
    assert!(dir.join("img.png").is_file());
    let sidecar: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("img.json")).unwrap()).unwrap();
    assert_eq!(sidecar["seed"], 3);
    assert_eq!(sidecar["spp"], 5);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_flags_and_files_name_the_problem() {
    let (code, _, err) = camsim(&["render", "--spp", "0", "--out", "x.exr"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--spp") && err.contains("[1, 1048576]"),
        "{err}"
    );
    let (code, _, err) = camsim(&["render", "--threads", "0", "--out", "x.exr"]);
    assert_eq!(code, 2);
    assert!(err.contains("--threads"), "{err}");
    let (code, _, err) = camsim(&["render", "--out", "x.png"]);
    assert_eq!(code, 2);
    assert!(err.contains("--out"), "{err}");
    let (code, _, err) = camsim(&["render", "/nonexistent/scene.json", "--out", "x.exr"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/scene.json"), "{err}");
}

#[test]
fn scene_example_validates_and_check_names_the_json_path() {
    let (code, example, _) = camsim(&["scene", "--example"]);
    assert_eq!(code, 0);
    let dir = tempdir("scene");
    let good = dir.join("good.json");
    std::fs::write(&good, &example).unwrap();
    let (code, out, _) = camsim(&["scene", "--check", good.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("ok"));
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        example.replace("\"radius_m\": 0.2", "\"radius_m\": -0.2"),
    )
    .unwrap();
    let (code, out, _) = camsim(&["scene", "--check", bad.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        out.contains("objects[2].radius_m: must be > 0, got -0.2"),
        "{out}"
    );
    let (code, _, _) = camsim(&["scene", "--check", "/nonexistent.json"]);
    assert_eq!(code, 2);
    std::fs::remove_dir_all(dir).unwrap();
}
