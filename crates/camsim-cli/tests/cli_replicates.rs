//! `camsim check-image SCENE R1.exr … RK.exr --spp N --replicates` end to end on camsim's own
//! Owen-scrambled Sobol renders (`papers/replicate-judge.md`): correct replicates pass, an
//! aperture +3 % twin fails through the aperture direction, and misuse exits 2 naming the flag.

use crate::cli_common;
use cli_common::{assert_rejects, camsim_text as camsim};
use std::path::PathBuf;

const K: u32 = 8;
const SPP: &str = "1024";

fn tmp(name: &str) -> PathBuf {
    cli_common::tmp_in("cli_replicates", name)
}

/// `oracle_polygon_near` at 16 × 12 px with its f-number divided by `aperture_scale`.
fn scene(aperture_scale: f64, name: &str) -> PathBuf {
    cli_common::polygon_near_scene("cli_replicates", aperture_scale, name)
}

/// K Sobol renders of `scene` with seeds `base`, `base + 1`, …
fn replicates(scene: &std::path::Path, base: u32, tag: &str) -> Vec<String> {
    (0..K)
        .map(|k| {
            let out = tmp(&format!("{tag}_{k}.exr"));
            let (code, text) = camsim(&[
                "render",
                scene.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--spp",
                SPP,
                "--seed",
                &(base + k).to_string(),
                "--sampler",
                "sobol",
                "--quiet",
            ]);
            assert_eq!(code, 0, "{text}");
            out.to_str().unwrap().to_owned()
        })
        .collect()
}

fn check(scene: &std::path::Path, reps: &[String], extra: &[&str]) -> (i32, String) {
    let mut args = vec!["check-image", scene.to_str().unwrap()];
    args.extend(reps.iter().map(String::as_str));
    args.extend(["--spp", SPP, "--replicates"]);
    args.extend(extra);
    camsim(&args)
}

#[test]
fn sobol_replicates_pass_and_an_aperture_twin_fails() {
    let correct = scene(1.0, "correct.json");
    let twin = scene(1.03, "twin.json");
    let (code, text) = check(&correct, &replicates(&correct, 10, "ok"), &[]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("verdict: PASS"), "{text}");
    assert!(text.contains("direction aperture radius"), "{text}");
    let (code, text) = check(&correct, &replicates(&twin, 30, "twin"), &[]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("verdict: FAIL"), "{text}");
}

#[test]
fn replicate_misuse_exits_2_and_names_the_flag() {
    let correct = scene(1.0, "misuse.json");
    let reps = replicates(&correct, 50, "misuse");
    let s = correct.to_str().unwrap();
    assert_rejects(
        &["check-image", s, &reps[0], "--spp", SPP, "--replicates"],
        None,
        "--replicates",
    );
    assert_rejects(
        &["check-image", s, &reps[0], &reps[1], "--spp", SPP],
        None,
        "--replicates",
    );
    let out = tmp("out_dir");
    assert_rejects(
        &[
            "check-image",
            s,
            &reps[0],
            &reps[1],
            "--spp",
            SPP,
            "--replicates",
            "--out",
            out.to_str().unwrap(),
        ],
        None,
        "--out",
    );
}
