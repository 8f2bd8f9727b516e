//! `camsim check-image SCENE --sequential PASS1.exr …` end to end (`papers/sequential-judge.md`):
//! independent 16-spp passes of the correct scene are not rejected, a gross aperture twin (+50 %)
//! fails within its first passes, `--json` carries the running verdicts, and misuse exits 2 naming the
//! flag.

use crate::cli_common;
use cli_common::{assert_rejects, camsim_text as camsim};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    cli_common::tmp_in("cli_sequential", name)
}

/// `oracle_polygon_near` at 16 × 12 px with its f-number divided by `aperture_scale`.
fn scene(aperture_scale: f64, name: &str) -> String {
    cli_common::polygon_near_scene("cli_sequential", aperture_scale, name)
        .to_str()
        .unwrap()
        .to_owned()
}

/// `passes` independent 16-spp renders of `scene` (seeds `base`, `base + 1`, …).
fn passes(scene: &str, base: u32, count: u32, tag: &str) -> Vec<String> {
    (0..count)
        .map(|k| {
            let out = tmp(&format!("{tag}_{k}.exr"));
            let seed = (base + k).to_string();
            let out_s = out.to_str().unwrap();
            let args = [
                "render", scene, "--out", out_s, "--spp", "16", "--seed", &seed, "--quiet",
            ];
            let (code, text) = camsim(&args);
            assert_eq!(code, 0, "{text}");
            out_s.to_owned()
        })
        .collect()
}

fn check(scene: &str, files: &[String], extra: &[&str]) -> (i32, String) {
    let mut args = vec!["check-image", scene, "--sequential"];
    args.extend(files.iter().map(String::as_str));
    args.extend(extra);
    camsim(&args)
}

#[test]
fn correct_passes_are_not_rejected_and_a_gross_twin_fails_early() {
    let correct = scene(1.0, "correct.json");
    let ok = passes(&correct, 100, 4, "ok");
    let (code, text) = check(&correct, &ok, &["--alpha", "1e-4"]);
    // Not rejected: pass, or undecided (3) when 64 spp are too few for the stated power.
    assert!(code == 0 || code == 3, "{text}");
    assert!(
        text.contains("pass 4 ") && text.contains("aperture radius"),
        "{text}"
    );
    let (code, json) = check(&correct, &ok, &["--json", "--spp-list", "16,16,16,16"]);
    assert!(code == 0 || code == 3, "{json}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["passes"].as_array().unwrap().len(), 4);
    assert_eq!(v["final"]["spp"], 64);

    // Aperture +50 %: rejected within the four passes, and the CLI stops reading there.
    let twin = scene(1.5, "twin.json");
    let bad = passes(&twin, 200, 4, "twin");
    let (code, text) = check(&correct, &bad, &[]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("verdict: FAIL at "), "{text}");
}

#[test]
fn sequential_misuse_exits_2_and_names_the_flag() {
    let correct = scene(1.0, "misuse.json");
    let files = passes(&correct, 300, 2, "misuse");
    let (a, b) = (files[0].as_str(), files[1].as_str());
    assert_rejects(
        &["check-image", &correct, "--sequential", a, a],
        None,
        "camsim/seed",
    );
    assert_rejects(
        &[
            "check-image",
            &correct,
            "--sequential",
            a,
            b,
            "--spp-list",
            "16",
        ],
        None,
        "--spp-list",
    );
    assert_rejects(
        &[
            "check-image",
            &correct,
            "--sequential",
            a,
            b,
            "--pass-mean",
            "running",
        ],
        None,
        "--spp",
    );
    assert_rejects(
        &[
            "check-image",
            &correct,
            "--sequential",
            a,
            "--pass-mean",
            "mean",
        ],
        None,
        "--pass-mean",
    );
    assert_rejects(
        &["check-image", &correct, "--sequential", a, "--spp", "16"],
        None,
        "--spp",
    );
}
