//! `camsim oracle`, `check-image` and `compare` end to end: exit codes, channel names, and reading
//! EXRs laid out as other renderers write them (Mitsuba 3 `hdrfilm`: float32 R, G, B, A).

mod cli_common;
use camsim::io::{ExrHeader, read_exr, write_exr_channels};
use camsim::oracle::{integrate_image, layered_from_scene};
use camsim::scene::Scene;
use std::path::{Path, PathBuf};

const SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/scenes/oracle_squeeze.json"
);

use cli_common::camsim_text as camsim;

fn tmp(name: &str) -> PathBuf {
    cli_common::tmp_in("oracle_cli", name)
}

/// A Mitsuba-style image: the oracle mean plus a fixed offset, channels R, G, B, A (f32).
fn write_mitsuba_like(path: &Path, offset: f64) -> (u32, u32) {
    let l = layered_from_scene(&Scene::load(Path::new(SCENE)).unwrap()).unwrap();
    let e = integrate_image(&l, 1e-5);
    let ch = |c: usize| {
        e.mean
            .iter()
            .map(|m| (m[c] + offset) as f32)
            .collect::<Vec<f32>>()
    };
    write_exr_channels(
        path,
        e.width as usize,
        e.height as usize,
        vec![
            ("R", ch(0)),
            ("G", ch(1)),
            ("B", ch(2)),
            ("A", vec![1.0; e.mean.len()]),
        ],
        &ExrHeader::default(),
    )
    .unwrap();
    (e.width, e.height)
}

#[test]
fn oracle_cli_writes_the_documented_channels() {
    let out = tmp("expected.exr");
    let (code, text) = camsim(&[
        "oracle",
        SCENE,
        "--out",
        out.to_str().unwrap(),
        "--tolerance",
        "1e-5",
    ]);
    assert_eq!(code, 0, "{text}");
    let img = read_exr(&out).unwrap();
    for name in ["R", "G", "B", "R.var1spp", "G.var1spp", "B.var1spp"] {
        assert!(
            img.channels.contains_key(name),
            "{name} missing: {:?}",
            img.channels.keys()
        );
    }
    assert_eq!((img.width, img.height), (32, 24));
    assert!(img.software.is_none() && img.text_attributes.is_empty());
}

#[test]
fn oracle_cli_bad_input_exits_2_and_names_the_problem() {
    let out = tmp("x.exr");
    let o = out.to_str().unwrap();
    let (code, text) = camsim(&["oracle", SCENE, "--out", o, "--tolerance", "0.5"]);
    assert_eq!(code, 2);
    assert!(text.contains("--tolerance"), "{text}");
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scenes/example.json");
    let (code, text) = camsim(&["oracle", example, "--out", o]);
    assert_eq!(code, 2);
    assert!(text.contains("objects[0] (sphere)"), "{text}");
    let (code, text) = camsim(&["check-image", SCENE, o, "--spp", "0"]);
    assert_eq!(code, 2);
    assert!(text.contains("--spp"), "{text}");
}

#[test]
fn check_image_reads_a_mitsuba_style_exr_and_its_verdict_has_power() {
    let good = tmp("good.exr");
    write_mitsuba_like(&good, 0.0);
    let g = good.to_str().unwrap();
    let (code, text) = camsim(&["check-image", SCENE, g, "--spp", "64", "--no-fit"]);
    assert_eq!(code, 0, "{text}");
    // Twin: a 2 % radiance offset at 4096 spp is far outside the error bars.
    let bad = tmp("bad.exr");
    write_mitsuba_like(&bad, 0.02);
    let dir = tmp("diag");
    let (code, text) = camsim(&[
        "check-image",
        SCENE,
        bad.to_str().unwrap(),
        "--spp",
        "4096",
        "--no-fit",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{text}");
    for f in ["zscore.exr", "error.exr", "expected.exr", "zscore.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // A wrong size is bad input.
    let small = tmp("small.exr");
    write_exr_channels(
        &small,
        4,
        4,
        vec![
            ("R", vec![0.0; 16]),
            ("G", vec![0.0; 16]),
            ("B", vec![0.0; 16]),
        ],
        &ExrHeader::default(),
    )
    .unwrap();
    let (code, text) = camsim(&["check-image", SCENE, small.to_str().unwrap(), "--spp", "4"]);
    assert_eq!(code, 2);
    assert!(text.contains("camera.resolution_px"), "{text}");
}

#[test]
fn compare_uses_one_sample_variance_channels() {
    let out = tmp("cmp_a.exr");
    let (code, _) = camsim(&[
        "oracle",
        SCENE,
        "--out",
        out.to_str().unwrap(),
        "--tolerance",
        "1e-4",
    ]);
    assert_eq!(code, 0);
    let a = out.to_str().unwrap();
    // Identical images agree.
    let (code, text) = camsim(&["compare", a, a, "--spp-a", "16", "--spp-b", "16"]);
    assert_eq!(code, 0, "{text}");
    // Twin: a shifted copy, carrying the same variance channels, is rejected.
    let img = read_exr(&out).unwrap();
    let shifted: Vec<(&str, Vec<f32>)> = img
        .channels
        .iter()
        .map(|(k, v)| {
            let add = if k.contains("var") { 0.0 } else { 0.05 };
            (k.as_str(), v.iter().map(|x| x + add).collect())
        })
        .collect();
    let b = tmp("cmp_b.exr");
    let header = ExrHeader::default();
    write_exr_channels(&b, img.width, img.height, shifted, &header).unwrap();
    let (code, text) = camsim(&[
        "compare",
        a,
        b.to_str().unwrap(),
        "--spp-a",
        "4096",
        "--spp-b",
        "4096",
    ]);
    assert_eq!(code, 1, "{text}");
}

#[test]
fn mitsuba_reference_render_passes_the_oracle() {
    // Mitsuba 3.9.1 `hdrfilm` render (4096 spp, see data/mitsuba/manifest.json) of a layered scene.
    let root = env!("CARGO_MANIFEST_DIR");
    let scene = Scene::load(&Path::new(root).join("data/scenes/mitsuba_dof_layers.json")).unwrap();
    let l = layered_from_scene(&scene).unwrap();
    let exr = Path::new(root).join("data/mitsuba/mitsuba_dof_layers.exr");
    let img = read_exr(&exr).unwrap();
    let rgb = img.rgb(["R", "G", "B"]).unwrap();
    let e = integrate_image(&l, 1e-4);
    let v = camsim::oracle::check_image(&e, &rgb, 4096, 1e-4);
    assert!(
        v.passed,
        "pass fraction {}, p {}",
        v.pass_fraction, v.p_value
    );
    // Twin: the same image judged as if it had 16× the samples is too noisy to pass.
    let v = camsim::oracle::check_image(&e, &rgb, 65536, 1e-4);
    assert!(
        !v.passed,
        "pass fraction {}, p {}",
        v.pass_fraction, v.p_value
    );
}
