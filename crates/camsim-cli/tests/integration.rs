//! Every integration test of this package in one binary, one module per file beside this one.
//!
//! Why one binary: each test binary is compiled and linked on its own at opt-level 3, and the
//! generic code it instantiates is compiled again in each; in one binary the tests of all files
//! also share the test threads. Run one file's tests with `cargo test --test integration FILE::`.
//! The root package's binary has a test that fails when a file is not listed (`autotests = false`
//! in Cargo.toml would otherwise leave it silently unbuilt).

// Helpers several files share.
#[path = "cli_common/mod.rs"]
mod cli_common;

#[path = "bad_inputs.rs"]
mod bad_inputs;
#[path = "calibration.rs"]
mod calibration;
#[path = "cli_aperture.rs"]
mod cli_aperture;
#[path = "cli_coc.rs"]
mod cli_coc;
#[path = "cli_diagnose.rs"]
mod cli_diagnose;
#[path = "cli_lens.rs"]
mod cli_lens;
#[path = "cli_pins.rs"]
mod cli_pins;
#[path = "cli_replicates.rs"]
mod cli_replicates;
#[path = "cli_requests.rs"]
mod cli_requests;
#[path = "cli_sequential.rs"]
mod cli_sequential;
#[path = "cli_shutter_poisson.rs"]
mod cli_shutter_poisson;
#[path = "dataset_build.rs"]
mod dataset_build;
#[path = "default_outputs.rs"]
mod default_outputs;
#[path = "docs_examples.rs"]
mod docs_examples;
#[path = "export_cli.rs"]
mod export_cli;
#[path = "html_reports.rs"]
mod html_reports;
#[path = "kill_safety.rs"]
mod kill_safety;
#[path = "no_overwrite.rs"]
mod no_overwrite;
#[path = "oracle_cli.rs"]
mod oracle_cli;
#[path = "project_cli.rs"]
mod project_cli;
#[path = "readme_synopses.rs"]
mod readme_synopses;
#[path = "render_cli.rs"]
mod render_cli;
#[path = "roundtrip.rs"]
mod roundtrip;
#[path = "shader_cli.rs"]
mod shader_cli;
