//! `camsim project` end to end: JSON output (pixels or "outside"), bad points named by flag, a bad
//! distortion named by JSON path.

use crate::cli_common;
use cli_common::{assert_rejects, camsim_text as camsim, tmp_in};

fn scene_file(name: &str, distortion: &str) -> String {
    let path = tmp_in("project_cli", name);
    let text = format!(
        r#"{{"camera": {{"resolution_px": [320, 200], "sensor_width_mm": 36, "focal_length_mm": 24,
            "f_number": 4, "focus_distance_m": 3, "distortion": {distortion}}}}}"#
    );
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn project_prints_pixels_or_outside() {
    let scene = scene_file("barrel.json", r#"{"type": "brown_conrady", "k1": -0.2}"#);
    let (code, out) = camsim(&[
        "project",
        &scene,
        "--points-m",
        "0,0,2;-0.5,0,2;0,0,-1",
        "--json",
    ]);
    assert_eq!(code, 0, "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let p = &v["points"];
    assert_eq!(p[0]["film_px"], serde_json::json!([160.0, 100.0]));
    // x = −0.25 (world −x is image right): u = 160 + f_px·0.25·(1 − 0.2·0.0625) with
    // f_px = v/pitch, v = f·S/(S − f) (physical framing).
    let u = p[1]["film_px"][0].as_f64().unwrap();
    let v_mm = 24.0 * 3.0 / (3.0 - 0.024);
    let want = 160.0 + v_mm / 36.0 * 320.0 * 0.25 * (1.0 - 0.2 * 0.0625);
    assert!((u - want).abs() < 1e-9, "{u} vs {want}");
    assert_eq!(p[2]["film_px"], "outside");
}

#[test]
fn bad_points_and_coefficients_are_named() {
    let scene = scene_file("plain.json", r#"{"type": "fisheye"}"#);
    assert_rejects(
        &["project", &scene, "--points-m", "1,2"],
        None,
        "--points-m",
    );
    assert_rejects(&["project", &scene, "--points-m", ""], None, "--points-m");
    let bad = scene_file("bad.json", r#"{"type": "brown_conrady", "p1": "x"}"#);
    assert_rejects(
        &["project", &bad, "--points-m", "0,0,1"],
        None,
        "camera.distortion.p1",
    );
}
