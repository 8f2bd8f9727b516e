//! The `render` and `scene` subcommands: outputs, exit codes, error messages.

use crate::cli_common;
use cli_common::camsim_out_err as camsim;

fn tempdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 12 × 8 px, one emitting sphere.
const TINY_SCENE: &str = r#"{"camera": {"resolution_px": [12, 8], "sensor_width_mm": 36, "focal_length_mm": 50,
    "f_number": 2, "focus_distance_m": 2},
    "objects": [{"type": "sphere", "center_m": [0, 0, 3], "radius_m": 0.3, "emission": [1, 1, 1]}]}"#;

#[test]
fn render_writes_exr_png_and_sidecar_and_reports_stats() {
    let dir = tempdir("render");
    let scene = dir.join("s.json");
    std::fs::write(&scene, TINY_SCENE).unwrap();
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
        serde_json::from_str(&std::fs::read_to_string(dir.join("img.exr.json")).unwrap()).unwrap();
    assert_eq!(sidecar["seed"], 3);
    assert_eq!(sidecar["spp"], 5);
    // Pixel counts carry their unit, as in the scene file.
    assert_eq!(
        (&sidecar["width_px"], &sidecar["height_px"]),
        (&serde_json::json!(12), &serde_json::json!(8))
    );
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
    // A misspelt SIMD cap is named, not silently the widest path.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(["coc", "--focal-length-mm", "50", "--f-number", "2"])
        .args(["--focus-distance-m", "2", "--depth-m", "4"])
        .env("CAMSIM_SIMD", "bogus")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("CAMSIM_SIMD must be avx2, baseline or auto") && err.contains("bogus"),
        "{err}"
    );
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
    assert!(out.contains("3 objects, 0 lights"), "{out}");
    // One of a thing is singular.
    let mut one: serde_json::Value = serde_json::from_str(&example).unwrap();
    one["objects"].as_array_mut().unwrap().truncate(1);
    let single = dir.join("single.json");
    std::fs::write(&single, one.to_string()).unwrap();
    let (code, out, _) = camsim(&["scene", "--check", single.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("1 object, 0 lights"), "{out}");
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

#[test]
fn bench_reports_each_phase_as_json_and_names_bad_flags() {
    let dir = tempdir("bench");
    let scene = dir.join("s.json");
    std::fs::write(&scene, TINY_SCENE).unwrap();
    let s = scene.to_str().unwrap();
    let (code, stdout, stderr) = camsim(&[
        "bench",
        s,
        "--spp",
        "8",
        "--threads",
        "2",
        "--repeat",
        "2",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        (v["samples"].as_u64(), v["spp"].as_u64()),
        (Some(12 * 8 * 8), Some(8))
    );
    assert_eq!(v["repeats"].as_array().map(Vec::len), Some(2));
    for key in [
        "samples_wall_s",
        "samples_cpu_s",
        "setup_wall_s",
        "aux_wall_s",
    ] {
        let t = v["median"][key].as_f64().unwrap();
        assert!((0.0..60.0).contains(&t), "{key} = {t}");
    }
    let total = v["median"]["total_wall_s"].as_f64().unwrap();
    assert!(v["median"]["samples_wall_s"].as_f64().unwrap() <= total);
    assert!(v["exr_write_s"].as_f64().unwrap() > 0.0);
    // The three files as `render` writes them (the images encoded at once).
    assert!(v["outputs_write_s"].as_f64().unwrap() > 0.0);
    // Text form; the temporary outputs are gone.
    let (code, stdout, _) = camsim(&["bench", s, "--spp", "4", "--repeat", "1"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("sample loop") && stdout.contains("M samples/s"),
        "{stdout}"
    );
    for (flag, value) in [("--repeat", "0"), ("--spp", "0"), ("--threads", "0")] {
        let (code, _, stderr) = camsim(&["bench", s, flag, value]);
        assert_eq!(code, 2, "{flag} {value}");
        assert!(stderr.contains(flag), "{flag}: {stderr}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}
