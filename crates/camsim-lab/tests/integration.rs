//! Every integration test of this package in one binary, one module per file beside this one.
//!
//! Why one binary: each test binary is compiled and linked on its own at opt-level 3, and the
//! generic code it instantiates is compiled again in each; in one binary the tests of all files
//! also share the test threads. Run one file's tests with `cargo test --test integration FILE::`.
//! The last test here fails when a file in this folder is not listed (`autotests = false` in
//! Cargo.toml would otherwise leave it silently unbuilt).

// Helpers several files share.
#[path = "../../../tests/mitsuba_common/mod.rs"]
mod mitsuba_common;

#[path = "aperture_gof.rs"]
mod aperture_gof;
#[path = "compare_bounded.rs"]
mod compare_bounded;
#[path = "cycles_references.rs"]
mod cycles_references;
#[path = "dataset_oracle_variance.rs"]
mod dataset_oracle_variance;
#[path = "dataset_pinhole_coc.rs"]
mod dataset_pinhole_coc;
#[path = "fuzz_dataset_spec.rs"]
mod fuzz_dataset_spec;
#[path = "mitsuba_coc_table.rs"]
mod mitsuba_coc_table;
#[path = "mitsuba_compare.rs"]
mod mitsuba_compare;
#[path = "mitsuba_manifest.rs"]
mod mitsuba_manifest;
#[path = "poisson.rs"]
mod poisson;
#[path = "shader_grain.rs"]
mod shader_grain;
#[path = "shader_hash.rs"]
mod shader_hash;
#[path = "shader_post.rs"]
mod shader_post;
#[path = "validate_false_alarm.rs"]
mod validate_false_alarm;

/// Every `*.rs` file beside this one is a module above (none is left unbuilt).
#[test]
fn every_test_file_is_in_the_integration_binary() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let listed = include_str!("integration.rs");
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let stem = name.strip_suffix(".rs").unwrap_or("integration");
        if stem != "integration" && !listed.contains(&format!("#[path = \"{name}\"]")) {
            missing.push(name);
        }
    }
    assert!(
        missing.is_empty(),
        "not in tests/integration.rs: {missing:?}"
    );
}
