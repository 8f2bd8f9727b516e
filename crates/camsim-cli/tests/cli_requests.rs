//! The request layer (`camsim::ops`) through the binary: defaults shared with Python, errors
//! that name the flag, and the `--json` outputs.

use crate::cli_common;
use cli_common::camsim_out_err;

#[test]
fn sample_aperture_defaults_to_the_shapes_exact_sampler() {
    let base = [
        "sample", "aperture", "--shape", "polygon", "--n", "5", "--seed", "3",
    ];
    let (code, default, err) = camsim_out_err(&base);
    assert_eq!(code, 0, "{err}");
    let with_fan: Vec<&str> = base.iter().copied().chain(["--method", "fan"]).collect();
    let (_, fan, _) = camsim_out_err(&with_fan);
    assert_eq!(default, fan);
    // Twin: another method draws other points, so the equality can fail.
    let with_rejection: Vec<&str> = base
        .iter()
        .copied()
        .chain(["--method", "rejection"])
        .collect();
    assert_ne!(camsim_out_err(&with_rejection).1, default);
}

#[test]
fn request_errors_name_the_flag_its_domain_and_the_value() {
    let (code, _, err) = camsim_out_err(&[
        "sample",
        "shutter",
        "--open-s",
        "0",
        "--close-s",
        "1",
        "--curve",
        "triangle",
        "--peak",
        "2",
        "--n",
        "3",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--peak must be a fraction in [0, 1], got"),
        "{err}"
    );
    let (code, _, err) = camsim_out_err(&[
        "sample", "aperture", "--shape", "circle", "--blades", "5", "--n", "3", "--seed", "1",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--blades must be unset with shape circle"),
        "{err}"
    );
    let (code, _, err) = camsim_out_err(&["render", "--spp", "0", "--out", "/nonexistent/x.exr"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--spp must be an integer in [1, 1048576], got 0"),
        "{err}"
    );
}

#[test]
fn oracle_json_reports_the_image_it_wrote() {
    let dir = std::env::temp_dir().join(format!("camsim-cli-requests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("expected.exr");
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/oracle_circle_far.json"
    );
    let (code, json, err) = camsim_out_err(&[
        "oracle",
        scene,
        "--out",
        out.to_str().unwrap(),
        "--tolerance",
        "1e-3",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["tolerance"], 1e-3);
    assert!(
        v["width"].as_u64().unwrap() > 0 && v["outcomes"].as_u64().unwrap() > 0,
        "{v}"
    );
    assert!(out.exists());
    let (code, _, err) = camsim_out_err(&[
        "oracle",
        scene,
        "--out",
        out.to_str().unwrap(),
        "--tolerance",
        "0.1",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--tolerance must be a finite number in"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
