//! `camsim lens info` from the outside: the JSON keys and values, and bad input.

use crate::cli_common;

fn lens_file(name: &str) -> String {
    format!("{}/../../data/lenses/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn lens_info_json_prints_the_cardinal_points_in_mm() {
    let out = cli_common::run(
        &["lens", "info", &lens_file("dgauss.50mm.dat"), "--json"],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Optiland 0.6.3's numbers (validation/lenses/optiland.json).
    for (key, optiland) in [
        ("efl_mm", 50.358_166_958),
        ("bfd_mm", 36.105_905_239),
        ("entrance_pupil_z_mm", 19.946_482_649),
        ("entrance_pupil_diameter_mm", 24.805_104_354),
        ("exit_pupil_z_mm", 14.268_643_261),
        ("exit_pupil_diameter_mm", 26.538_517_710),
        ("f_number", 2.030_153_401),
        ("working_f_number", 2.030_153_401),
    ] {
        let got = v[key].as_f64().unwrap_or_else(|| panic!("{key} missing"));
        assert!((got - optiland).abs() < 1e-8, "{key}: {got}");
    }
}

#[test]
fn lens_info_refuses_bad_input_naming_the_flag_or_line() {
    let out = cli_common::run(
        &[
            "lens",
            "info",
            &lens_file("dgauss.50mm.dat"),
            "--focus-distance-m",
            "0.02",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--focus-distance-m must be a finite number > the effective focal length"),
        "{err}"
    );
    let dir = std::env::temp_dir().join(format!("camsim-lens-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.dat");
    std::fs::write(&bad, "10 2 1.5 8\n0 1 0 x6\n").unwrap();
    let out = cli_common::run(&["lens", "info", bad.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("line 2, column 7: `x6` is not a finite number"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A scene's `camera.lens_system` path is relative to the scene file, not to the working
/// directory: `render`, `bench` and `export` find the lens from anywhere.
#[test]
fn a_lens_file_is_found_from_the_scene_folder_whatever_the_working_directory() {
    let scene = format!(
        "{}/../../data/scenes/lens_dgauss.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let cwd = std::env::temp_dir();
    let out = cli_common::tmp_in("cli_lens", "dgauss.exr");
    for args in [
        vec![
            "render",
            &scene,
            "--spp",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        vec!["bench", &scene, "--spp", "1", "--repeat", "1"],
        vec!["export", "pbrt", &scene],
    ] {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_camsim"))
            .args(&args)
            .current_dir(&cwd)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "camsim {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&run.stderr)
        );
    }
}
