//! `camsim oracle`, `check-image` and `compare` end to end: exit codes, channel names, and reading
//! EXRs laid out as other renderers write them (Mitsuba 3 `hdrfilm`: float32 R, G, B, A).

use crate::cli_common;
use camsim::io::{ExrHeader, read_exr, write_exr_channels};
use camsim::oracle::{convert::layered_from_scene, image::integrate_image};
use camsim::scene::Scene;
use std::path::{Path, PathBuf};

const SCENE: &str = concat!(
    concat!(env!("CARGO_MANIFEST_DIR"), "/../.."),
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
    for name in [
        "R",
        "G",
        "B",
        "R.var1spp",
        "G.var1spp",
        "B.var1spp",
        "p0.hi",
        "p0.lo",
        "p0.err",
        "reach0",
        "edge_sensitivity",
        "error_kind",
    ] {
        assert!(
            img.channels.contains_key(name),
            "{name} missing: {:?}",
            img.channels.keys()
        );
    }
    assert_eq!((img.width, img.height), (32, 24));
    // Provenance the judge checks: the scene's sha256 (as render sidecars give it), the tolerance.
    let scene_file =
        camsim::scene::SceneFile::from_json_str(&std::fs::read_to_string(SCENE).unwrap()).unwrap();
    assert_eq!(
        img.text_attributes.get("camsim.oracle.scene_sha256"),
        Some(&camsim::io::scene_sha256(&scene_file))
    );
    assert_eq!(
        img.text_attributes
            .get("camsim.oracle.tolerance")
            .map(String::as_str),
        Some("1e-5")
    );
    // It reads back into the same laws (48-bit probabilities).
    let (back, meta) = camsim::oracle::file::read_expected_exr(&out).unwrap();
    let l = layered_from_scene(&Scene::load(Path::new(SCENE)).unwrap()).unwrap();
    let e = integrate_image(&l, 1e-5);
    assert_eq!(meta.tolerance, 1e-5);
    assert_eq!(back.outcome_ids, e.outcome_ids);
    for (a, b) in back.probabilities.iter().zip(&e.probabilities) {
        assert!((a - b).abs() <= 1e-14, "{a} vs {b}");
    }
}

#[test]
fn oracle_cli_bad_input_exits_2_and_names_the_problem() {
    let out = tmp("x.exr");
    let o = out.to_str().unwrap();
    let (code, text) = camsim(&["oracle", SCENE, "--out", o, "--tolerance", "0.5"]);
    assert_eq!(code, 2);
    assert!(text.contains("--tolerance"), "{text}");
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/example.json"
    );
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
    for f in [
        "zscore.exr",
        "error.exr",
        "expected.exr",
        "verdict.png",
        "verdict.svg",
        "pvalues.png",
        "index.html",
    ] {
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
    // Identical images agree, under both statistics (the bounded one takes M from the scene).
    for extra in [&["--scene", SCENE][..], &["--statistic", "normal"]] {
        let mut args = vec!["compare", a, a, "--spp-a", "16", "--spp-b", "16"];
        args.extend_from_slice(extra);
        let (code, text) = camsim(&args);
        assert_eq!(code, 0, "{text}");
    }
    // Twin: a 5 % darker copy, carrying the same variance channels, is rejected by both.
    let img = read_exr(&out).unwrap();
    let darker: Vec<(&str, Vec<f32>)> = img
        .channels
        .iter()
        .map(|(k, v)| {
            let f = if k.contains("var") { 1.0 } else { 0.95 };
            (k.as_str(), v.iter().map(|x| x * f).collect())
        })
        .collect();
    let b = tmp("cmp_b.exr");
    let header = ExrHeader::default();
    write_exr_channels(&b, img.width, img.height, darker, &header).unwrap();
    let b = b.to_str().unwrap();
    for extra in [&["--scene", SCENE][..], &["--statistic", "normal"]] {
        let mut args = vec!["compare", a, b, "--spp-a", "4096", "--spp-b", "4096"];
        args.extend_from_slice(extra);
        let (code, text) = camsim(&args);
        assert_eq!(code, 1, "{text}");
        // Two renders, neither "expected": the worst-entries table names them A and B.
        assert!(
            text.contains("worst entries (x, y, channel, A, B, p, score, p from)"),
            "{text}"
        );
    }
    // Without a per-sample bound the bounded statistic refuses, naming the flags.
    let (code, text) = camsim(&["compare", a, b, "--spp-a", "16", "--spp-b", "16"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--sample-max"), "{text}");
    // A bound the images contradict, and a malformed one.
    for (bound, says) in [
        ("1e-3", "outside [0, 0.001]"),
        ("1,2", "--sample-max must be one number or R,G,B"),
    ] {
        let args = [
            "compare",
            a,
            b,
            "--spp-a",
            "16",
            "--spp-b",
            "16",
            "--sample-max",
            bound,
        ];
        let (code, text) = camsim(&args);
        assert_eq!(code, 2, "{text}");
        assert!(text.contains(says), "{text}");
    }
}

#[test]
fn mitsuba_reference_render_passes_the_oracle() {
    // Mitsuba 3.9.1 `hdrfilm` render (4096 spp, see data/mitsuba/manifest.json) of a layered scene.
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let scene = Scene::load(&Path::new(root).join("data/scenes/mitsuba_dof_layers.json")).unwrap();
    let l = layered_from_scene(&scene).unwrap();
    let exr = Path::new(root).join("data/mitsuba/mitsuba_dof_layers.exr");
    let img = read_exr(&exr).unwrap();
    let rgb = img.rgb(["R", "G", "B"]).unwrap();
    let e = integrate_image(&l, 1e-4);
    let v = camsim::oracle::judge::check_image(&e, &rgb, 4096, 1e-4, camsim::io::SampleType::F32);
    assert!(
        v.passed,
        "worst pixel p {}, global p {}",
        v.min_pixel_p, v.p_value
    );
    // Twin: the same image judged as if it had 16× the samples is too noisy to pass.
    let v = camsim::oracle::judge::check_image(&e, &rgb, 65536, 1e-4, camsim::io::SampleType::F32);
    assert!(
        !v.passed,
        "worst pixel p {}, global p {}",
        v.min_pixel_p, v.p_value
    );
}

/// A camsim render of `scene_json` (a path or JSON text written to a temp file) at `spp`.
fn render_to(scene: &Path, out: &Path, spp: u32, seed: u32) {
    let (code, text) = camsim(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--spp",
        &spp.to_string(),
        "--seed",
        &seed.to_string(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{text}");
}

/// `scene` with its f-number divided by `1 + e` (aperture, hence every CoC, `1 + e` times larger).
fn wider_aperture(scene: &Path, e: f64, name: &str) -> PathBuf {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scene).unwrap()).unwrap();
    let n = v["camera"]["f_number"].as_f64().unwrap();
    v["camera"]["f_number"] = serde_json::json!(n / (1.0 + e));
    let p = tmp(name);
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    p
}

/// The RGB of `src` rewritten as half floats.
fn as_f16(src: &Path, name: &str) -> PathBuf {
    let img = read_exr(src).unwrap();
    let planes: Vec<(&str, Vec<f32>)> = ["R", "G", "B"]
        .into_iter()
        .map(|c| (c, img.channel(c).unwrap().to_vec()))
        .collect();
    let out = tmp(name);
    camsim::io::write_exr_channels_as(
        &out,
        img.width,
        img.height,
        planes,
        &ExrHeader::default(),
        camsim::io::SampleType::F16,
    )
    .unwrap();
    assert_eq!(
        read_exr(&out).unwrap().sample_type("R"),
        Some(camsim::io::SampleType::F16)
    );
    out
}

/// The verdict lines of check-image's output.
fn summary(text: &str) -> String {
    text.lines()
        .filter(|l| {
            l.starts_with("every pixel") || l.starts_with("global p") || l.starts_with("verdict")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn half_float_copies_of_correct_renders_pass_and_of_wrong_renders_fail() {
    let occlusion = Path::new(concat!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../.."),
        "/data/scenes/oracle_occlusion.json"
    ));
    let s = occlusion.to_str().unwrap();
    // The issue's case: a correct 256-spp render stored as f16 (noiseless pixels 0.7998 for 0.8).
    let good = tmp("f16_good32.exr");
    render_to(occlusion, &good, 256, 5);
    let good16 = as_f16(&good, "f16_good.exr");
    for img in [&good, &good16] {
        let (code, text) = camsim(&[
            "check-image",
            s,
            img.to_str().unwrap(),
            "--spp",
            "256",
            "--no-fit",
        ]);
        println!("{}: exit {code}\n{}", img.display(), summary(&text));
        assert_eq!(code, 0, "{}: {text}", img.display());
    }
    // Twins: an aperture 5 % too large (1024 spp) and a constant 1 % gain (a wrong exposure,
    // 256 spp), both as f16: the f16 slack must not hide them.
    let wide = tmp("f16_wide32.exr");
    render_to(
        &wider_aperture(occlusion, 0.05, "wide.json"),
        &wide,
        1024,
        6,
    );
    let wide16 = as_f16(&wide, "f16_wide.exr");
    let (code, text) = camsim(&[
        "check-image",
        s,
        wide16.to_str().unwrap(),
        "--spp",
        "1024",
        "--no-fit",
    ]);
    println!("f16, aperture +5 %: exit {code}\n{}", summary(&text));
    assert_eq!(code, 1, "{text}");
    let img = read_exr(&good).unwrap();
    let gain: Vec<(&str, Vec<f32>)> = ["R", "G", "B"]
        .into_iter()
        .map(|c| {
            (
                c,
                img.channel(c).unwrap().iter().map(|x| x * 1.01).collect(),
            )
        })
        .collect();
    let bright = tmp("f16_bright.exr");
    camsim::io::write_exr_channels_as(
        &bright,
        img.width,
        img.height,
        gain,
        &ExrHeader::default(),
        camsim::io::SampleType::F16,
    )
    .unwrap();
    let (code, text) = camsim(&[
        "check-image",
        s,
        bright.to_str().unwrap(),
        "--spp",
        "256",
        "--no-fit",
    ]);
    println!("f16, gain 1.01: exit {code}\n{}", summary(&text));
    assert_eq!(code, 1, "{text}");
}

#[test]
fn check_image_reuses_a_precomputed_oracle_exr_and_refuses_another_scenes() {
    let occlusion = Path::new(concat!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../.."),
        "/data/scenes/oracle_occlusion.json"
    ));
    let s = occlusion.to_str().unwrap();
    let render = tmp("reuse_render.exr");
    render_to(occlusion, &render, 64, 9);
    let r = render.to_str().unwrap();
    let verdict = |t: &str| {
        t.lines()
            .filter(|l| {
                l.starts_with("every pixel") || l.starts_with("global") || l.starts_with("verdict")
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let (code_a, a) = camsim(&["check-image", s, r, "--spp", "64", "--no-fit"]);
    // The judge tightens its own oracle until it is resolved at 64 spp; store one at the tolerance
    // it reached, which must then give the same verdict.
    let resolved = a
        .split("oracle tolerance ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .unwrap_or_else(|| panic!("no oracle tolerance printed:\n{a}"));
    let expected = tmp("reuse_expected.exr");
    let (code, text) = camsim(&[
        "oracle",
        s,
        "--out",
        expected.to_str().unwrap(),
        "--tolerance",
        resolved,
    ]);
    assert_eq!(code, 0, "{text}");
    let e = expected.to_str().unwrap();
    let (code_b, b) = camsim(&[
        "check-image",
        s,
        r,
        "--spp",
        "64",
        "--no-fit",
        "--expected",
        e,
    ]);
    assert_eq!((code_a, code_b), (0, 0), "{a}\n{b}");
    // The stored probabilities carry 48 bits: the same verdict, the same statistics.
    assert_eq!(verdict(&a), verdict(&b));
    // Another scene (one radiance changed) is refused with both hashes named.
    let other = tmp("reuse_other.json");
    std::fs::write(
        &other,
        std::fs::read_to_string(occlusion)
            .unwrap()
            .replacen("0.1", "0.11", 1),
    )
    .unwrap();
    let (code, text) = camsim(&[
        "check-image",
        other.to_str().unwrap(),
        r,
        "--spp",
        "64",
        "--expected",
        e,
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("sha256"), "{text}");
    let (code, text) = camsim(&[
        "check-image",
        s,
        r,
        "--spp",
        "64",
        "--expected",
        e,
        "--tolerance",
        "1e-6",
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--tolerance"), "{text}");
}

#[test]
fn the_verdict_does_not_depend_on_the_oracle_tolerance() {
    // The stored Mitsuba 3 reference (4096 spp) and a camsim render, each judged against the oracle
    // at 1e-5 and at 1e-8: the same verdict (issue 8: at 1e-8 Mitsuba used to fail 34 % of pixels).
    use camsim::oracle::{
        judge::{JudgeOptions, check_image_with},
        rounding::Accumulator,
    };
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let cases = [
        (
            "mitsuba_dof_layers",
            Path::new(root).join("data/mitsuba/mitsuba_dof_layers.exr"),
            4096,
            Accumulator::F32,
        ),
        (
            "oracle_occlusion",
            {
                let p = tmp("tol_render.exr");
                render_to(
                    &Path::new(root).join("data/scenes/oracle_occlusion.json"),
                    &p,
                    256,
                    11,
                );
                p
            },
            256,
            Accumulator::F64,
        ),
    ];
    for (name, image, spp, accumulator) in cases {
        let scene = Scene::load(&Path::new(root).join(format!("data/scenes/{name}.json"))).unwrap();
        let l = layered_from_scene(&scene).unwrap();
        let rgb = read_exr(&image).unwrap().rgb(["R", "G", "B"]).unwrap();
        let o = JudgeOptions {
            accumulator,
            ..JudgeOptions::new(spp, 1e-4)
        };
        let v5 = check_image_with(&integrate_image(&l, 1e-5), &rgb, &o);
        let v8 = check_image_with(&integrate_image(&l, 1e-8), &rgb, &o);
        for (tol, v) in [(1e-5, &v5), (1e-8, &v8)] {
            println!(
                "{name} at --tolerance {tol:e}: passed {}, worst pixel p {:.4e}, {} failing \
                 pixels, global p {:.4e}",
                v.passed, v.min_pixel_p, v.failing_pixels, v.p_value
            );
        }
        assert!(
            v5.passed && v8.passed,
            "{name}: {} {} / {} {}",
            v5.min_pixel_p,
            v5.p_value,
            v8.min_pixel_p,
            v8.p_value
        );
        // Not only the verdict: the statistics barely move.
        assert!(
            (v5.min_pixel_p - v8.min_pixel_p).abs() <= 0.01 * v5.min_pixel_p.max(1e-6),
            "{name}: {} vs {}",
            v5.min_pixel_p,
            v8.min_pixel_p
        );
        for c in 0..3 {
            let (a, b) = (v5.channels[c].statistic, v8.channels[c].statistic);
            assert!(
                (a - b).abs() <= 1e-3 * a.max(1.0),
                "{name} channel {c}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn json_is_one_document_whose_passed_is_the_exit_code() {
    let good = tmp("json_good.exr");
    write_mitsuba_like(&good, 0.0);
    let bad = tmp("json_bad.exr");
    write_mitsuba_like(&bad, 0.02);
    let (g, b) = (good.to_str().unwrap(), bad.to_str().unwrap());
    let json = |args: &[&str]| {
        let (code, out, err) = cli_common::camsim_out_err(args);
        let v: serde_json::Value =
            serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}\n{out}\n{err}"));
        assert_eq!(v["passed"], code == 0, "{args:?}: {out}");
        (code, v)
    };
    let (code, v) = json(&["check-image", SCENE, g, "--spp", "64", "--no-fit", "--json"]);
    assert_eq!(code, 0);
    // The verdict's fields flat, the model beside them, no fit without it.
    assert_eq!(v["accumulator"], "unknown");
    assert_eq!(v["channels"].as_array().map(Vec::len), Some(3));
    assert!(v["coc_fit"].is_null() && v.get("verdict").is_none(), "{v}");
    let (code, _) = json(&[
        "check-image",
        SCENE,
        b,
        "--spp",
        "4096",
        "--no-fit",
        "--json",
    ]);
    assert_eq!(code, 1);
    let (code, v) = json(&[
        "compare",
        g,
        g,
        "--spp-a",
        "64",
        "--spp-b",
        "64",
        "--sample-max",
        "2",
        "--json",
    ]);
    assert_eq!((code, &v["statistic"]), (0, &serde_json::json!("bounded")));
}

/// A white square seen through BK7's dispersion (`camera.chromatic`, as src/oracle/channels_tests.rs)
/// with the given R, G, B wavelengths, written to a temp file.
fn chromatic_scene(wavelengths_nm: [f64; 3], name: &str) -> PathBuf {
    let v = serde_json::json!({
        "camera": {
            "resolution_px": [40, 40], "sensor_width_mm": 1.6, "focal_length_mm": 50.0,
            "f_number": 2.0, "focus_distance_m": 2.0,
            "chromatic": {
                "longitudinal": {"type": "abbe", "n_d": 1.5168, "v_d": 64.17, "wavelengths_nm": wavelengths_nm},
                "lateral_magnification": [1.02, 1.0, 0.98]
            }
        },
        "objects": [{"type": "rectangle", "center_m": [-0.03, 0.0, 4.0], "u_m": [0.01, 0.0, 0.0],
                     "v_m": [0.0, -0.01, 0.0], "emission": [1.0, 1.0, 1.0]}]
    });
    let p = tmp(name);
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

#[test]
fn chromatic_scenes_are_judged_per_channel_and_swapped_channels_fail() {
    let scene = chromatic_scene([656.27, 587.56, 486.13], "chromatic.json");
    let swapped = chromatic_scene([486.13, 587.56, 656.27], "chromatic_swapped.json");
    let (good, bad) = (tmp("chromatic.exr"), tmp("chromatic_swapped.exr"));
    render_to(&scene, &good, 256, 5);
    render_to(&swapped, &bad, 256, 5);
    let check = |image: &Path| {
        camsim(&[
            "check-image",
            scene.to_str().unwrap(),
            image.to_str().unwrap(),
            "--spp",
            "256",
            "--json",
        ])
    };
    let (code, text) = check(&good);
    assert_eq!(code, 0, "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["coc_fit"].is_null(), "no one-lens CoC fit: {text}");
    let (code, text) = check(&bad);
    assert_eq!(code, 1, "R and B swapped must fail: {text}");
    let out = tmp("chromatic_expected.exr");
    let (code, text) = camsim(&[
        "oracle",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{text}");
    let (code, text) = camsim(&[
        "check-image",
        scene.to_str().unwrap(),
        good.to_str().unwrap(),
        "--spp",
        "256",
        "--expected",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "the stored per-channel oracle: {text}");
    let (code, text) = camsim(&[
        "check-image",
        scene.to_str().unwrap(),
        good.to_str().unwrap(),
        good.to_str().unwrap(),
        "--spp",
        "256",
        "--replicates",
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("camera.chromatic") && !text.contains("camera.distortion"),
        "names the field that is set: {text}"
    );
}

/// `oracle_wide` at 32 × 24 px with the checker at 0.8 m (slightly defocused) under barrel
/// distortion with `k1` as given (`papers/lens-distortion.md` §8), written to a temp file.
fn distorted_scene(k1: f64, name: &str) -> PathBuf {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/oracle_wide.json"
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["camera"]["resolution_px"] = serde_json::json!([32, 24]);
    v["camera"]["distortion"] = serde_json::json!(
        {"type": "brown_conrady", "k1": k1, "k2": 0.01, "p1": 0.001, "p2": -0.0005});
    v["objects"][0]["center_m"] = serde_json::json!([0.03, -0.02, 0.8]);
    let p = tmp(name);
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

/// Renders `scene` and its `twin` at 256 spp (seed 1) to `STEM.exr` and `STEM_k1.exr`, stores
/// `scene`'s oracle at τ = 1e-5 and judges both renders against it (`check-image --expected
/// --json`): their exit codes and outputs, the correct render's first.
fn judged_with_stored_oracle(scene: &Path, twin: &Path, stem: &str) -> [(i32, String); 2] {
    let (good, bad) = (tmp(&format!("{stem}.exr")), tmp(&format!("{stem}_k1.exr")));
    render_to(scene, &good, 256, 1);
    render_to(twin, &bad, 256, 1);
    let expected = tmp(&format!("{stem}_expected.exr"));
    let (s, e) = (scene.to_str().unwrap(), expected.to_str().unwrap());
    let (code, text) = camsim(&["oracle", s, "--out", e, "--tolerance", "1e-5", "--json"]);
    assert_eq!(code, 0, "{text}");
    [&good, &bad].map(|image| {
        let i = image.to_str().unwrap();
        camsim(&[
            "check-image",
            s,
            i,
            "--spp",
            "256",
            "--expected",
            e,
            "--json",
        ])
    })
}

/// Measured (2026-12-24, 256 spp, the oracle stored at τ = 1e-5): the correct render passes
/// (global p 1.0 at seeds 1–5; 590 of 768 px carry a loose bound as slack); `k1` too strong by
/// 1 % passes (3.7·10⁻², 0.17 at seeds 1, 2), by 1.5 % is at the threshold (2.2·10⁻⁵ fails,
/// 2.9·10⁻³ and 3.3·10⁻³ pass at seeds 1–3), by 2 % fails (4.3·10⁻¹², 4.1·10⁻¹¹), by 3 % fails
/// (1.1·10⁻³³, 8.9·10⁻³³). The test renders the 2 % twin with seed 1.
#[test]
fn distorted_scenes_are_judged_with_a_proven_bound_and_a_wrong_k1_fails() {
    let scene = distorted_scene(-0.1, "distorted.json");
    let twin = distorted_scene(-0.102, "distorted_k1.json");
    let [(code, text), bad] = judged_with_stored_oracle(&scene, &twin, "distorted");
    assert_eq!(code, 0, "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["coc_fit"].is_null(), "no thin-lens CoC fit: {text}");
    let (code, text) = bad;
    assert_eq!(code, 1, "k1 2 % too strong must fail: {text}");
    let good = tmp("distorted.exr");
    let (code, text) = camsim(&[
        "check-image",
        scene.to_str().unwrap(),
        good.to_str().unwrap(),
        good.to_str().unwrap(),
        "--spp",
        "256",
        "--replicates",
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("camera.distortion") && !text.contains("camera.chromatic"),
        "names the field that is set: {text}"
    );
}

/// `data/scenes/oracle_fisheye.json` with the fisheye's `k1` multiplied by `scale` (a twin),
/// written to a temp file.
fn fisheye_twin(scale: f64, name: &str) -> PathBuf {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/oracle_fisheye.json"
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let k1 = v["camera"]["distortion"]["k1"].as_f64().unwrap();
    v["camera"]["distortion"]["k1"] = serde_json::json!(k1 * scale);
    let p = tmp(name);
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

/// The equidistant fisheye (`papers/lens-distortion.md` §9), 32 × 24 px, corners at θ ≈ 55°.
/// Measured (2026-12-24, 256 spp, the oracle stored at τ = 1e-5, 368 of 768 px with a loose
/// bound): the correct render passes (global p 1.0 at seeds 1–5); `k1` too strong by 2 % passes
/// (0.055, 0.50, 0.59 at seeds 1–3), by 3 % is at the threshold (1.8·10⁻⁶ and 1.4·10⁻⁵ fail,
/// 6.4·10⁻⁵ passes), by 4 % fails (4.2·10⁻¹⁹, 1.2·10⁻¹⁵, 1.9·10⁻¹²), 5 % (9.1·10⁻³⁵, seed 1);
/// all coefficients 0 (`r = f·θ`) fails with p 0. The test renders the 3 % twin with seed 1.
#[test]
fn fisheye_scenes_are_judged_with_a_proven_bound_and_a_near_threshold_twin_fails() {
    let scene = fisheye_twin(1.0, "fisheye.json");
    let twin = fisheye_twin(1.03, "fisheye_k1.json");
    let [(code, text), (bad_code, bad_text)] = judged_with_stored_oracle(&scene, &twin, "fisheye");
    assert_eq!(code, 0, "{text}");
    assert_eq!(bad_code, 1, "k1 3 % too strong must fail: {bad_text}");
}

/// `--unproven-pixels` on `cycles_motion_triangle` under a sphere focus (moving pixels under a
/// sphere have no closed form: their errors are estimates) at 16×8 px, against its stored oracle: `judge` counts the pixels with estimated errors, `skip` leaves exactly those out (the
/// stored `error_kind` channel) and says the verdict's oracle errors are proven, `refuse` exits 2
/// naming the flag and the count.
#[test]
fn unproven_pixels_are_judged_skipped_or_refused_as_asked() {
    let triangle = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/cycles_motion_triangle.json"
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(triangle).unwrap()).unwrap();
    v["camera"]["resolution_px"] = serde_json::json!([16, 8]);
    v["camera"]["focus_surface"] = serde_json::json!("sphere");
    let scene = tmp("unproven_scene.json");
    std::fs::write(&scene, serde_json::to_string(&v).unwrap()).unwrap();
    let (image, oracle) = (tmp("unproven.exr"), tmp("unproven_oracle.exr"));
    render_to(&scene, &image, 64, 1);
    let (s, i, o) = (
        scene.to_str().unwrap(),
        image.to_str().unwrap(),
        oracle.to_str().unwrap(),
    );
    let (code, text) = camsim(&["oracle", s, "--out", o, "--tolerance", "1e-5"]);
    assert_eq!(code, 0, "{text}");
    let check = |mode: &str| {
        cli_common::camsim_out_err(&[
            "check-image",
            s,
            i,
            "--spp",
            "64",
            "--no-fit",
            "--json",
            "--expected",
            o,
            "--unproven-pixels",
            mode,
        ])
    };
    let json = |out: &str| serde_json::from_str::<serde_json::Value>(out).unwrap();
    let (code, out, _) = check("judge");
    let judged = json(&out);
    let n = judged["oracle_estimated_pixels"].as_u64().unwrap();
    assert!(code == 0 && n > 0 && n < 128, "{out}");
    assert_eq!(judged["oracle_proven"], false);
    assert_eq!(judged["skipped_pixels"], 0);
    let (code, out, _) = check("skip");
    let skipped = json(&out);
    assert_eq!(code, 0, "{out}");
    assert_eq!(skipped["skipped_pixels"], n);
    assert_eq!(skipped["oracle_proven"], true);
    assert_eq!(skipped["unproven_pixels"], "skip");
    let (code, _, err) = check("refuse");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--unproven-pixels must be") && err.contains(&format!("on {n} of 128 px")),
        "{err}"
    );
    let (code, _, err) = check("maybe");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(r#"one of "judge", "skip", "refuse", got "maybe""#),
        "{err}"
    ); // The sequential judge takes the flag too (refused before its camera directions are built).
    let (code, _, err) = cli_common::camsim_out_err(&[
        "check-image",
        s,
        i,
        "--sequential",
        "--spp-list",
        "64",
        "--expected",
        o,
        "--unproven-pixels",
        "refuse",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(&format!("on {n} of 128 px")), "{err}");
}
