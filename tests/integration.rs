//! Every integration test of this package in one binary, one module per file beside this one.
//!
//! Why one binary: each test binary is compiled and linked on its own at opt-level 3, and the
//! generic code it instantiates is compiled again in each; in one binary the tests of all files
//! also share the test threads. Run one file's tests with `cargo test --test integration FILE::`.
//! The root package's binary has a test that fails when a file is not listed (`autotests = false`
//! in Cargo.toml would otherwise leave it silently unbuilt).

// Helpers several files share.
#[path = "mitsuba_common/mod.rs"]
mod mitsuba_common;

#[path = "aperture_values.rs"]
mod aperture_values;
#[path = "cycles_replicates.rs"]
mod cycles_replicates;
#[path = "diagnose.rs"]
mod diagnose;
#[path = "distortion_opencv.rs"]
mod distortion_opencv;
#[path = "fuzz_parsers.rs"]
mod fuzz_parsers;
#[path = "judge_resolution.rs"]
mod judge_resolution;
#[path = "lens_scene.rs"]
mod lens_scene;
#[path = "mitsuba_oracle.rs"]
mod mitsuba_oracle;
#[path = "oracle_replicates.rs"]
mod oracle_replicates;
#[path = "oracle_sequential.rs"]
mod oracle_sequential;
#[path = "oracle_two_level.rs"]
mod oracle_two_level;
#[path = "readme_layout.rs"]
mod readme_layout;
#[path = "render_bvh.rs"]
mod render_bvh;
#[path = "render_coc_infinity.rs"]
mod render_coc_infinity;
#[path = "render_distortion.rs"]
mod render_distortion;
#[path = "render_dof.rs"]
mod render_dof;
#[path = "render_output.rs"]
mod render_output;
#[path = "render_shading.rs"]
mod render_shading;
#[path = "render_simd.rs"]
mod render_simd;
#[path = "scene_errors.rs"]
mod scene_errors;
#[path = "scene_examples_visible.rs"]
mod scene_examples_visible;
#[path = "vignetting.rs"]
mod vignetting;

/// Every `*.rs` file in each package's `tests/` is a module of that package's `integration.rs`
/// (none is left unbuilt). One check for the three packages, here.
#[test]
fn every_test_file_is_in_its_integration_binary() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut missing = Vec::new();
    for package in [".", "crates/camsim-cli", "crates/camsim-lab"] {
        let dir = root.join(package).join("tests");
        let listed = std::fs::read_to_string(dir.join("integration.rs")).unwrap();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let name = entry.unwrap().file_name().into_string().unwrap();
            let stem = name.strip_suffix(".rs").unwrap_or("integration");
            if stem != "integration" && !listed.contains(&format!("#[path = \"{name}\"]")) {
                missing.push(format!("{package}/tests/{name}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not in their integration.rs: {missing:?}"
    );
}
