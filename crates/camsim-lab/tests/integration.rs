//! Every integration test of this package in one binary, one module per file beside this one.
//!
//! Why one binary: each test binary is compiled and linked on its own at opt-level 3, and the
//! generic code it instantiates is compiled again in each; in one binary the tests of all files
//! also share the test threads. Run one file's tests with `cargo test --test integration FILE::`.
//! The root package's binary has a test that fails when a file is not listed (`autotests = false`
//! in Cargo.toml would otherwise leave it silently unbuilt).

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
