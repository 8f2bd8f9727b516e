//! Round trips (issue 22): every camsim output is a valid input to the camsim commands that read
//! it. Every scene in `data/scenes/` is rendered small and fast, and the render is fed to
//! `post dof|motion`, `grain` and `compare`; layered scenes also go through `oracle` into
//! `check-image --expected` and `post accumulate|taa`; a dataset build goes into `verify` and
//! `merge`. Every image output must be finite where its documented range says so. The guard
//! "no output path resolves to an input" is checked for every command that writes files.

use crate::cli_common;
use cli_common::{assert_rejects, camsim_out_err as camsim};
use std::path::{Path, PathBuf};

/// Tiny renders keep the whole file fast: 24 × 16 px, 4 samples per pixel.
const RES: [u32; 2] = [24, 16];
const SPP: &str = "4";

fn fresh_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-roundtrip-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every scene file in `data/scenes/` (and `data/scenes/bench/`), by name.
fn scene_files() -> Vec<(String, PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes");
    let mut v = Vec::new();
    for dir in [root.clone(), root.join("bench")] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "json") {
                let stem = p.file_stem().unwrap().to_str().unwrap();
                let name = if dir == root {
                    stem.to_owned()
                } else {
                    format!("bench_{stem}")
                };
                v.push((name, p));
            }
        }
    }
    v.sort();
    assert!(v.len() >= 30, "only {} scenes found", v.len());
    v
}

/// A copy of `src` at [`RES`] in `dir` (resolution is the only change, so defocus, motion,
/// backgrounds and infinite depths stay as the scene has them).
fn tiny_copy(src: &Path, dir: &Path, name: &str) -> PathBuf {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    let cam = v["camera"]
        .as_object_mut()
        .expect("every scene has a camera");
    for key in ["resolution_px", "resolution"] {
        if cam.contains_key(key) {
            cam.insert(key.to_owned(), serde_json::json!(RES));
        }
    }
    // A lens file named relative to the scene's folder must still be found from the copy's.
    if let Some(rel) = cam.get("lens_system").and_then(|l| l.as_str()) {
        let abs = src.parent().unwrap().join(rel);
        cam.insert(
            "lens_system".into(),
            serde_json::json!(abs.display().to_string()),
        );
    }
    let p = dir.join(format!("{name}.json"));
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p
}

/// Channels of `path` that the EXR conventions (`src/io/mod.rs`) document as finite, and `Z`,
/// `distance.T` (≥ 0, +inf on a miss): the first violation, named by channel and pixel.
fn check_documented_ranges(path: &Path) {
    let img = camsim::io::read_exr(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    for (name, data) in &img.channels {
        let ok: fn(f32) -> bool = match name.as_str() {
            "Z" | "distance.T" => |v| v >= 0.0,
            // Variance of a 1-spp mean is +inf by convention; of more samples it is finite.
            n if n.ends_with(".var") => |v| v >= 0.0,
            _ => f32::is_finite,
        };
        if let Some(k) = data.iter().position(|&v| !ok(v)) {
            panic!(
                "{}: channel {name} at pixel ({}, {}) is {}",
                path.display(),
                k % img.width,
                k / img.width,
                data[k]
            );
        }
    }
}

fn ok(args: &[&str]) -> String {
    let (code, out, err) = camsim(args);
    assert_eq!(code, 0, "camsim {}: {out}{err}", args.join(" "));
    out
}

/// Exit 0 (pass) or 1 (fail) are verdicts; 2 (bad input) or a crash is a round-trip defect.
fn verdict(args: &[&str]) -> i32 {
    let (code, out, err) = camsim(args);
    assert!(
        code == 0 || code == 1,
        "camsim {}: exit {code}: {out}{err}",
        args.join(" ")
    );
    assert!(
        !err.contains("panicked"),
        "camsim {}: {err}",
        args.join(" ")
    );
    code
}

fn render(scene: &Path, out: &Path, seed: &str) {
    ok(&[
        "render",
        s(scene),
        "--out",
        s(out),
        "--spp",
        SPP,
        "--seed",
        seed,
        "--threads",
        "1",
        "--quiet",
    ]);
}

#[test]
fn every_scene_renders_and_its_render_feeds_post_grain_and_compare() {
    let dir = fresh_dir("render");
    for (name, src) in scene_files() {
        let scene = tiny_copy(&src, &dir, &name);
        let before = std::fs::read(&scene).unwrap();
        // The render named after its scene: the sidecar must not overwrite the scene (issue 22).
        let exr = dir.join(format!("{name}.exr"));
        render(&scene, &exr, "1");
        assert_eq!(
            std::fs::read(&scene).unwrap(),
            before,
            "{name}: render overwrote its scene"
        );
        let sidecar: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{name}.exr.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(sidecar["spp"], 4, "{name}");
        check_documented_ranges(&exr);

        for method in ["naive", "depth-aware", "scatter-gather"] {
            let out = dir.join(format!("{name}.dof.{method}.exr"));
            ok(&[
                "post",
                "dof",
                s(&exr),
                "--out",
                s(&out),
                "--scene",
                s(&scene),
                "--method",
                method,
            ]);
            check_documented_ranges(&out);
        }
        // Without --scene the gather reads the render's own coc.px.
        let out = dir.join(format!("{name}.dof.coc.exr"));
        ok(&["post", "dof", s(&exr), "--out", s(&out)]);
        check_documented_ranges(&out);
        for method in ["seed", "box", "mcguire"] {
            let out = dir.join(format!("{name}.motion.{method}.exr"));
            ok(&[
                "post",
                "motion",
                s(&exr),
                "--out",
                s(&out),
                "--method",
                method,
            ]);
            check_documented_ranges(&out);
        }
        for (model, extra) in [("seed", "--intensity=0.1"), ("boolean", "--samples=16")] {
            let out = dir.join(format!("{name}.grain.{model}.exr"));
            ok(&["grain", s(&exr), "--out", s(&out), "--model", model, extra]);
            check_documented_ranges(&out);
        }

        // Two seeds of one scene: compare's verdict, with its diagnostics finite.
        let other = dir.join(format!("{name}.seed2.exr"));
        render(&scene, &other, "2");
        let diag = dir.join(format!("{name}.compare"));
        verdict(&[
            "compare",
            s(&exr),
            s(&other),
            "--spp-a",
            SPP,
            "--spp-b",
            SPP,
            "--statistic",
            "normal",
            "--out",
            s(&diag),
        ]);
        for f in ["zscore.exr", "error.exr"] {
            check_documented_ranges(&diag.join(f));
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// The scenes the oracle accepts (layered): `oracle` feeds `check-image --expected`, the render
/// is judged, and the same scene drives `post accumulate` and (with a shutter) `post taa`.
#[test]
fn layered_scenes_oracle_feeds_check_image_and_accumulations() {
    let dir = fresh_dir("oracle");
    let mut layered = 0;
    for (name, src) in scene_files() {
        let scene = tiny_copy(&src, &dir, &name);
        let expected = dir.join(format!("{name}.expected.exr"));
        let (code, out, err) = camsim(&[
            "oracle",
            s(&scene),
            "--out",
            s(&expected),
            "--tolerance",
            "1e-3",
        ]);
        if code == 2 && err.contains("layered") {
            continue; // not the oracle's class: refused by name, which is the documented answer
        }
        assert_eq!(code, 0, "{name}: oracle: {out}{err}");
        layered += 1;
        check_documented_ranges(&expected);
        let exr = dir.join(format!("{name}.exr"));
        render(&scene, &exr, "1");
        let diag = dir.join(format!("{name}.check"));
        verdict(&[
            "check-image",
            s(&scene),
            s(&exr),
            "--spp",
            SPP,
            "--expected",
            s(&expected),
            "--no-fit",
            "--out",
            s(&diag),
        ]);
        for f in ["zscore.exr", "error.exr", "expected.exr"] {
            check_documented_ranges(&diag.join(f));
        }
        // The oracle's image is itself a valid render input to the post-processes' readers
        // where it has the channels (R, G, B); a missing Z is refused by name, not a crash.
        let out = dir.join(format!("{name}.oracle.motion.exr"));
        let (code, _, err) = camsim(&[
            "post",
            "motion",
            s(&expected),
            "--out",
            s(&out),
            "--method",
            "mcguire",
        ]);
        assert!(
            code == 0 || (code == 2 && err.contains("channel")),
            "{name}: {err}"
        );

        let acc = dir.join(format!("{name}.accumulate.exr"));
        let (code, _, err) = camsim(&[
            "post",
            "accumulate",
            "--scene",
            s(&scene),
            "--out",
            s(&acc),
            "--passes",
            "4",
        ]);
        if code == 0 {
            check_documented_ranges(&acc);
        } else {
            assert!(
                code == 2 && err.contains("--scene"),
                "{name}: accumulate: {err}"
            );
        }
        let taa = dir.join(format!("{name}.taa.exr"));
        let (code, _, err) = camsim(&[
            "post",
            "taa",
            "--scene",
            s(&scene),
            "--out",
            s(&taa),
            "--frames",
            "4",
        ]);
        if code == 0 {
            check_documented_ranges(&taa);
        } else {
            assert!(code == 2 && err.contains("--scene"), "{name}: taa: {err}");
        }
    }
    assert!(layered >= 8, "only {layered} layered scenes");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn dataset_build_feeds_verify_and_merge() {
    let dir = fresh_dir("dataset");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/datasets/tiny.json");
    let mut spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    spec["items"] = serde_json::json!(4);
    spec["base_scene"]["render"]["spp"] = serde_json::json!(4);
    let spec_path = dir.join("spec.json");
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let shards = [dir.join("shard0"), dir.join("shard1")];
    for (k, out) in shards.iter().enumerate() {
        let shard = format!("{k}/2");
        // A shard is incomplete by design: exit 0 means its own items all finished.
        ok(&[
            "dataset",
            "build",
            s(&spec_path),
            "--out",
            s(out),
            "--shard",
            &shard,
            "--quiet",
        ]);
        ok(&["dataset", "verify", s(out), "--allow-partial"]);
    }
    let merged = dir.join("merged");
    ok(&[
        "dataset",
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&merged),
    ]);
    ok(&["dataset", "verify", s(&merged), "--rerender", "1"]);
    let mut exrs = 0;
    for item in walk(&merged) {
        if item.extension().is_some_and(|e| e == "exr") {
            check_documented_ranges(&item);
            exrs += 1;
        }
    }
    assert!(exrs >= 4, "{exrs} EXRs in the merged dataset");
    std::fs::remove_dir_all(dir).unwrap();
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v
}

/// NaN, ∞ and negative depth in an input are refused by the post-processes and grain, naming
/// the channel and the pixel, instead of spreading through the filter.
#[test]
fn a_non_finite_input_is_refused_naming_channel_and_pixel() {
    let dir = fresh_dir("nan");
    let scene = tiny_copy(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes/demo.json"),
        &dir,
        "demo",
    );
    let exr = dir.join("demo.exr");
    render(&scene, &exr, "1");
    let img = camsim::io::read_exr(&exr).unwrap();
    let poison = |channel: &str, value: f32| -> PathBuf {
        let mut channels: Vec<(&str, Vec<f32>)> = img
            .channels
            .iter()
            .map(|(n, d)| (n.as_str(), d.clone()))
            .collect();
        let c = channels.iter_mut().find(|(n, _)| *n == channel).unwrap();
        c.1[2 * img.width + 5] = value; // pixel (5, 2)
        let p = dir.join(format!("poisoned_{channel}_{value}.exr"));
        camsim::io::write_exr_channels(
            &p,
            img.width,
            img.height,
            channels,
            &camsim::io::ExrHeader::default(),
        )
        .unwrap();
        p
    };
    let out = dir.join("out.exr");
    for (channel, value) in [
        ("R", f32::NAN),
        ("G", f32::INFINITY),
        ("Z", f32::NAN),
        ("Z", -1.0),
        ("forward.u", f32::NAN),
        ("coc.px", f32::INFINITY),
    ] {
        let bad = poison(channel, value);
        let needle = format!("channel `{channel}` at pixel (5, 2)");
        if channel != "forward.u" {
            assert_rejects(&["post", "dof", s(&bad), "--out", s(&out)], None, &needle);
        }
        if channel != "coc.px" {
            assert_rejects(
                &[
                    "post",
                    "motion",
                    s(&bad),
                    "--out",
                    s(&out),
                    "--method",
                    "mcguire",
                ],
                None,
                &needle,
            );
        }
        if ["R", "G"].contains(&channel) {
            assert_rejects(
                &["grain", s(&bad), "--out", s(&out), "--model", "seed"],
                None,
                &needle,
            );
        }
    }
    // Power twin: the unpoisoned render passes the same readers.
    ok(&["post", "dof", s(&exr), "--out", s(&out)]);
    std::fs::remove_dir_all(dir).unwrap();
}

/// No command writes over one of its inputs: for each, an output path that is the input, the
/// input through `..`, or a symlink to it, is refused (exit 2) naming the flag, and the input is
/// unchanged.
#[test]
fn no_output_path_may_resolve_to_an_input() {
    let dir = fresh_dir("clobber");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = tiny_copy(
        &root.join("../../data/scenes/oracle_occlusion.json"),
        &dir,
        "scene",
    );
    let exr = dir.join("render.exr");
    render(&scene, &exr, "1");
    let expected = dir.join("expected.exr");
    ok(&[
        "oracle",
        s(&scene),
        "--out",
        s(&expected),
        "--tolerance",
        "1e-3",
    ]);
    let exr_link = dir.join("link.exr");
    std::os::unix::fs::symlink(&exr, &exr_link).unwrap();
    let scene_link = dir.join("link.json");
    std::os::unix::fs::symlink(&scene, &scene_link).unwrap();
    let dotdot = |p: &Path| dir.join("sub/..").join(p.file_name().unwrap());
    let snapshot = |ps: &[&Path]| {
        ps.iter()
            .map(|p| std::fs::read(p).unwrap())
            .collect::<Vec<_>>()
    };
    let inputs = [scene.as_path(), exr.as_path(), expected.as_path()];
    let before = snapshot(&inputs);

    // A scene named like the render's outputs: the EXR itself, its PNG, its sidecar.
    let named_png = dir.join("x.png");
    std::fs::copy(&scene, &named_png).unwrap();
    let named_sidecar = dir.join("y.exr.json");
    std::fs::copy(&scene, &named_sidecar).unwrap();
    let scene_exr = dir.join("scene_named.exr");
    std::fs::copy(&scene, &scene_exr).unwrap();
    let cases: Vec<(Vec<String>, &str)> = {
        let v = |a: &[&str]| a.iter().map(|x| (*x).to_owned()).collect::<Vec<_>>();
        let d = s(&dir).to_owned();
        vec![
            (
                v(&["render", s(&named_png), "--out", &format!("{d}/x.exr")]),
                "--out (its PNG preview)",
            ),
            (
                v(&["render", s(&named_sidecar), "--out", &format!("{d}/y.exr")]),
                "--out (its sidecar)",
            ),
            (
                v(&["oracle", s(&scene), "--out", s(&dotdot(&scene))]),
                "--out",
            ),
            (v(&["oracle", s(&scene), "--out", s(&scene_link)]), "--out"),
            (
                v(&["export", "mitsuba", s(&scene), "--out", s(&scene)]),
                "--out",
            ),
            (
                v(&["export", "pbrt", s(&scene), "--out", s(&scene_link)]),
                "--out",
            ),
            (
                v(&["grain", s(&exr), "--out", s(&exr_link), "--model", "seed"]),
                "--out",
            ),
            (
                v(&["post", "dof", s(&exr), "--out", s(&dotdot(&exr))]),
                "--out",
            ),
            (
                v(&[
                    "post",
                    "motion",
                    s(&exr),
                    "--out",
                    s(&exr),
                    "--method",
                    "seed",
                ]),
                "--out",
            ),
            // A scene file named `.exr` (the only way past --out's extension check).
            (
                v(&[
                    "post",
                    "accumulate",
                    "--scene",
                    s(&scene_exr),
                    "--out",
                    s(&scene_exr),
                    "--passes",
                    "2",
                ]),
                "--out",
            ),
            (
                v(&[
                    "post",
                    "taa",
                    "--scene",
                    s(&scene_exr),
                    "--out",
                    s(&dotdot(&scene_exr)),
                    "--frames",
                    "2",
                ]),
                "--out",
            ),
            (
                v(&[
                    "check-image",
                    s(&scene),
                    s(&expected),
                    "--spp",
                    "4",
                    "--out",
                    &d,
                ]),
                "--out",
            ),
            (
                v(&[
                    "compare",
                    s(&exr),
                    &format!("{d}/zscore.exr"),
                    "--spp-a",
                    "4",
                    "--spp-b",
                    "4",
                    "--out",
                    &d,
                ]),
                "--out",
            ),
        ]
    };
    // The check-image / compare inputs named like their diagnostics.
    std::fs::copy(&exr, dir.join("zscore.exr")).unwrap();
    for (args, flag) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_rejects(&args, None, &format!("{flag}: "));
        assert_rejects(&args, None, "would overwrite the input");
    }
    assert_eq!(snapshot(&inputs), before, "an input changed");

    // dataset build: a spec named like the folder's manifest.
    let ds = dir.join("ds");
    std::fs::create_dir_all(&ds).unwrap();
    let spec = ds.join("manifest.json");
    std::fs::copy(root.join("../../data/datasets/tiny.json"), &spec).unwrap();
    assert_rejects(
        &["dataset", "build", s(&spec), "--out", s(&ds), "--quiet"],
        None,
        "would overwrite the input",
    );

    // Power twin: the same commands with fresh output paths succeed.
    ok(&[
        "render",
        s(&named_png),
        "--out",
        s(&dir.join("fresh.exr")),
        "--spp",
        "1",
        "--quiet",
    ]);
    ok(&[
        "oracle",
        s(&scene),
        "--out",
        s(&dir.join("fresh_expected.exr")),
        "--tolerance",
        "1e-3",
    ]);
    ok(&[
        "post",
        "motion",
        s(&exr),
        "--out",
        s(&dir.join("fresh_m.exr")),
        "--method",
        "seed",
    ]);
    std::fs::remove_dir_all(dir).unwrap();
}
