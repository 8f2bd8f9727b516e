//! `camsim check-image … --diagnose` end to end (`papers/diagnosis.md`): a render with the
//! aperture diameter used as its radius names `aperture_scale` and says so, a correct render
//! names nothing, and misuse exits 2 naming the flag.

use crate::cli_common;
use cli_common::{assert_rejects, camsim_out_err};
use std::path::PathBuf;

const SPP: &str = "1024";

fn tmp(name: &str) -> PathBuf {
    cli_common::tmp_in("cli_diagnose", name)
}

/// `oracle_polygon_near` at 16 × 12 px with its f-number divided by `aperture_scale`.
fn scene(aperture_scale: f64, name: &str) -> PathBuf {
    cli_common::polygon_near_scene("cli_diagnose", aperture_scale, name)
}

fn rendered(scene: &std::path::Path, seed: &str, name: &str) -> String {
    let out = tmp(name);
    let (code, _, err) = camsim_out_err(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--spp",
        SPP,
        "--seed",
        seed,
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    out.to_str().unwrap().to_owned()
}

fn diagnosis(scene: &std::path::Path, image: &str) -> serde_json::Value {
    let (_, out, err) = camsim_out_err(&[
        "check-image",
        scene.to_str().unwrap(),
        image,
        "--spp",
        SPP,
        "--no-fit",
        "--diagnose",
        "--diagnose-only",
        "aperture_scale,framing",
        "--json",
    ]);
    let j: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {err}"));
    j["diagnosis"].clone()
}

#[test]
fn diameter_as_radius_is_named_and_a_correct_render_names_nothing() {
    let s = scene(1.0, "scene.json");
    let d = diagnosis(&s, &rendered(&s, "3", "right.exr"));
    assert!(d["named"].is_null(), "{d}");
    assert_eq!(d["tests"], 2);
    let twice = scene(2.0, "twice.json");
    let d = diagnosis(&s, &rendered(&twice, "4", "twice.exr"));
    assert_eq!(d["named"], "aperture_scale", "{d}");
    let sentence = d["sentence"].as_str().unwrap();
    assert!(
        sentence.contains("diameter used as the radius"),
        "{sentence}"
    );
}

#[test]
fn diagnose_misuse_names_the_flag() {
    let s = scene(1.0, "misuse.json");
    let s = s.to_str().unwrap();
    let img = "missing.exr";
    assert_rejects(
        &[
            "check-image",
            s,
            img,
            "--spp",
            SPP,
            "--diagnose",
            "--diagnose-only",
            "aperture",
        ],
        None,
        "--diagnose-only",
    );
    assert_rejects(
        &[
            "check-image",
            s,
            img,
            "--spp",
            SPP,
            "--diagnose",
            "--expected",
            img,
        ],
        None,
        "--diagnose",
    );
}
