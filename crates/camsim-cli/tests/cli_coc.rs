//! `camsim coc` from the outside: JSON keys, values, and bad-input handling.

use crate::cli_common;

fn camsim(args: &[&str]) -> std::process::Output {
    cli_common::run(args, None)
}

#[test]
fn coc_json_has_the_documented_keys_and_values() {
    let out = camsim(&[
        "coc",
        "--focal-length-mm",
        "50",
        "--f-number",
        "2",
        "--focus-distance-m",
        "2",
        "--depth-m",
        "4",
        "--sensor-width-mm",
        "36",
        "--width-px",
        "1920",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "coc_diameter_mm",
        "coc_diameter_px",
        "signed_coc_mm",
        "image_distance_mm",
        "hyperfocal_m",
        "dof_near_m",
        "dof_far_m",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    // A = 25 mm, c = A·f·|S2−S1|/(S2·(S1−f)) = 25·50·2000/(4000·1950) mm.
    let c_mm = 25.0 * 50.0 * 2000.0 / (4000.0 * 1950.0);
    assert!((v["coc_diameter_mm"].as_f64().unwrap() - c_mm).abs() < 1e-12);
    assert!((v["coc_diameter_px"].as_f64().unwrap() - c_mm * 1920.0 / 36.0).abs() < 1e-9);
    assert!(
        v["signed_coc_mm"].as_f64().unwrap() > 0.0,
        "behind focus is positive"
    );
    assert!((v["image_distance_mm"].as_f64().unwrap() - 50.0 * 2000.0 / 1950.0).abs() < 1e-9);
}

#[test]
fn focal_length_framing_scales_pixels_by_f_over_v() {
    let base = [
        "coc",
        "--focal-length-mm",
        "100",
        "--f-number",
        "2.8",
        "--focus-distance-m",
        "0.3",
        "--depth-m",
        "0.25",
        "--json",
    ];
    let px = |framing: &str| {
        let mut args = base.to_vec();
        args.extend(["--framing", framing]);
        let v: serde_json::Value = serde_json::from_slice(&camsim(&args).stdout).unwrap();
        (
            v["signed_coc_px"].as_f64().unwrap(),
            v["image_distance_mm"].as_f64().unwrap(),
        )
    };
    let (physical, v_mm) = px("physical");
    let (focal, _) = px("focal-length");
    assert!(physical < 0.0, "in front of focus is negative");
    assert!((focal / physical - 100.0 / v_mm).abs() < 1e-12);
}

#[test]
fn bad_input_names_the_flag_and_exits_2() {
    let cases: [(&[&str], &str); 5] = [
        // The pre-format-2 flag name is refused, naming its replacement.
        (
            &[
                "coc",
                "--focal-length-mm",
                "50",
                "--f-number",
                "2",
                "--focus-m",
                "2",
                "--depth-m",
                "4",
            ],
            "--focus-m was renamed --focus-distance-m",
        ),
        (
            &[
                "coc",
                "--focal-length-mm",
                "-5",
                "--f-number",
                "2",
                "--focus-distance-m",
                "2",
                "--depth-m",
                "4",
            ],
            "--focal-length-mm",
        ),
        (
            &[
                "coc",
                "--focal-length-mm",
                "50",
                "--f-number",
                "nan",
                "--focus-distance-m",
                "2",
                "--depth-m",
                "4",
            ],
            "--f-number",
        ),
        (
            &[
                "coc",
                "--focal-length-mm",
                "50",
                "--f-number",
                "2",
                "--focus-distance-m",
                "0.04",
                "--depth-m",
                "4",
            ],
            "--focus-distance-m",
        ),
        (
            &[
                "coc",
                "--focal-length-mm",
                "50",
                "--f-number",
                "2",
                "--focus-distance-m",
                "2",
            ],
            "--depth-m",
        ),
    ];
    for (args, flag) in cases {
        let out = camsim(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(flag),
            "{args:?}: stderr does not name {flag}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}
