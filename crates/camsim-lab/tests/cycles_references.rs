//! Blender 5.0.1 Cycles references (`data/cycles/`, rendered by `validation/cycles/regenerate.sh`
//! from scenes exported by `camsim export cycles`) judged without Python:
//! - layered scenes: `check_image` of the stored Cycles mean against camsim's exact oracle
//!   (per-pixel Šidák z and global χ² at family α = 1e-4, Cycles' spp);
//! - `cycles_mixed` (spheres, disks, a tilted checkerboard, a moving sphere): camsim's render vs
//!   the Cycles mean with its batch variance (`compare_with_reference`).
//!
//! Each confirmation has a power twin, a deliberately wrong camsim-side variant that must be
//! rejected by the same statistic (results in `papers/cycles-conventions.md`). Cycles samples
//! with a low-discrepancy pattern, so its pixel errors are smaller than the independent-sample law
//! check-image assumes: the pass verdicts are conservative, and the twins show power remains.

use camsim::export::conventions::CYCLES_CONVENTIONS;
use camsim::io::SampleType;
use camsim::io::sha256_hex;
use camsim::oracle::{
    convert::layered_from_scene,
    image::{ExpectedImage, integrate_image},
    judge::{Verdict, check_image},
};
use camsim::scene::Scene;
use camsim_lab::validate::mitsuba::REQUIRED_PASS_FRACTION;
use camsim_lab::validate::reference::{COMPARE_SEED, COMPARE_SPP, compare_with_reference};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Oracle tolerance: 1e-4 relative is ~50× below the noise of a 4096-spp pixel.
const TOLERANCE: f64 = 1e-4;
const ALPHA: f64 = 1e-4;

/// The layered references (the oracle's exact class).
const LAYERED: [&str; 7] = [
    "cycles_pentagon_bokeh",
    "cycles_hexagon_physical",
    "cycles_hexagon_focal",
    "cycles_anamorphic",
    "cycles_motion_box",
    "cycles_motion_triangle",
    "cycles_rolling",
];

fn repo_path(rel: &str) -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join(rel)
}

fn manifest() -> Value {
    let text = std::fs::read_to_string(repo_path("data/cycles/manifest.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn cycles_spp() -> u32 {
    manifest()["spp"].as_u64().unwrap() as u32
}

fn scene_json(name: &str) -> Value {
    let text = std::fs::read_to_string(repo_path(&format!("data/scenes/{name}.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn scene(json: &Value) -> Scene {
    Scene::from_json_str(&json.to_string()).unwrap()
}

fn oracle(json: &Value) -> ExpectedImage {
    integrate_image(&layered_from_scene(&scene(json)).unwrap(), TOLERANCE)
}

fn cycles_mean(name: &str) -> Vec<[f64; 3]> {
    let img = camsim::io::read_exr(&repo_path(&format!("data/cycles/{name}.exr"))).unwrap();
    let [r, g, b] = ["R", "G", "B"].map(|c| img.channel(c).unwrap().to_vec());
    (0..img.width * img.height)
        .map(|i| [r[i], g[i], b[i]].map(f64::from))
        .collect()
}

fn judge(expected: &ExpectedImage, name: &str) -> Verdict {
    check_image(
        expected,
        &cycles_mean(name),
        cycles_spp(),
        ALPHA,
        SampleType::F32,
    )
}

fn report(what: &str, v: &Verdict) -> String {
    format!(
        "{what}: pass fraction {:.4}, χ² p {:.3e}, worst {:?}",
        v.pass_fraction,
        v.p_value,
        v.worst.first().map(|w| (w.x, w.y, w.channel, w.score))
    )
}

fn assert_rejected(what: &str, v: &Verdict) {
    eprintln!("twin {}", report(what, v));
    assert!(!v.passed, "power twin not rejected: {}", report(what, v));
}

/// Multiply every radiance in the scene (emission and background) by `k`.
fn brighten(json: &mut Value, k: f64) {
    fn scale(v: &mut Value, k: f64) {
        match v {
            Value::Array(a) => a
                .iter_mut()
                .for_each(|x| *x = (x.as_f64().unwrap() * k).into()),
            Value::Object(o) => {
                let ch = o.get_mut("checkerboard").unwrap();
                scale(&mut ch["color0"], k);
                scale(&mut ch["color1"], k);
            }
            _ => panic!("unexpected texture {v}"),
        }
    }
    scale(&mut json["background"], k);
    for o in json["objects"].as_array_mut().unwrap() {
        scale(&mut o["emission"], k);
    }
}

#[test]
fn manifest_matches_the_stored_files_and_scenes() {
    let m = manifest();
    assert_eq!(m["blender_version"], "5.0.1");
    assert!(m["spp"].as_u64().unwrap() >= 1024 && m["batches"].as_u64().unwrap() >= 16);
    let refs = m["references"].as_object().unwrap();
    for name in LAYERED.iter().chain(&["cycles_mixed"]) {
        let r = &refs[*name];
        for (file, hash) in [("scene", "scene_sha256"), ("exr", "exr_sha256")] {
            let bytes = std::fs::read(repo_path(r[file].as_str().unwrap())).unwrap();
            assert_eq!(
                sha256_hex(&bytes),
                r[hash].as_str().unwrap(),
                "{name}: {file} changed since the reference was rendered (regenerate.sh)"
            );
        }
        assert!(r["render_seconds"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn every_layered_reference_passes_check_image() {
    for name in LAYERED {
        let v = judge(&oracle(&scene_json(name)), name);
        eprintln!("{}", report(name, &v));
        assert!(v.passed, "Cycles fails check-image: {}", report(name, &v));
    }
}

#[test]
fn twin_blade_rotation_half_a_step_off() {
    let mut j = scene_json("cycles_pentagon_bokeh");
    let r = j["camera"]["aperture"]["rotation_deg"].as_f64().unwrap();
    j["camera"]["aperture"]["rotation_deg"] = (r + 36.0).into();
    assert_rejected(
        "pentagon rotated by π/5",
        &judge(&oracle(&j), "cycles_pentagon_bokeh"),
    );
}

#[test]
fn twin_front_bokeh_unreflected() {
    // The far light's bokeh fills columns < 32, the near light's columns ≥ 32 (no overlap): the
    // twin keeps the far light's image and gives the near light the unreflected shape, which for
    // an odd blade count is the pentagon turned by π (≡ π/5).
    let j = scene_json("cycles_pentagon_bokeh");
    let mut turned = j.clone();
    let r = j["camera"]["aperture"]["rotation_deg"].as_f64().unwrap();
    turned["camera"]["aperture"]["rotation_deg"] = (r + 180.0).into();
    let (right, wrong) = (oracle(&j), oracle(&turned));
    assert_eq!(
        right.outcomes, wrong.outcomes,
        "same layers, same outcome ids"
    );
    let half = right.width / 2;
    let twin = right
        .spliced(&wrong, |x, _| x >= half)
        .expect("same size, same outcomes");
    assert_rejected(
        "near bokeh unreflected",
        &judge(&twin, "cycles_pentagon_bokeh"),
    );
}

#[test]
fn twin_squeeze_on_the_wrong_axis() {
    // Squeeze s on y instead of x: an ellipse R wide and R/s tall is squeeze 1/s with the
    // diameter scaled by 1/s.
    let mut j = scene_json("cycles_anamorphic");
    let s = j["camera"]["aperture"]["squeeze"].as_f64().unwrap();
    let n = j["camera"]["f_number"].as_f64().unwrap();
    j["camera"]["aperture"]["squeeze"] = (1.0 / s).into();
    j["camera"]["f_number"] = (n * s).into();
    assert_rejected("squeeze on y", &judge(&oracle(&j), "cycles_anamorphic"));
}

#[test]
fn twin_box_in_place_of_the_triangle() {
    let mut j = scene_json("cycles_motion_triangle");
    j["camera"]["shutter"]["curve"] = serde_json::json!({"type": "box"});
    assert_rejected("box shutter", &judge(&oracle(&j), "cycles_motion_triangle"));
}

#[test]
fn twin_motion_ten_percent_longer() {
    for name in ["cycles_motion_box", "cycles_motion_triangle"] {
        let mut j = scene_json(name);
        let v = &mut j["objects"][0]["velocity_m_per_s"];
        *v = Value::Array(
            v.as_array()
                .unwrap()
                .iter()
                .map(|x| (x.as_f64().unwrap() * 1.1).into())
                .collect(),
        );
        assert_rejected(
            &format!("{name}: 10 % longer motion"),
            &judge(&oracle(&j), name),
        );
    }
}

#[test]
fn twin_emission_and_background_two_percent_brighter() {
    let mut j = scene_json("cycles_hexagon_focal");
    brighten(&mut j, 1.02);
    assert_rejected("2 % brighter", &judge(&oracle(&j), "cycles_hexagon_focal"));
}

#[test]
fn twin_the_other_framing() {
    for (name, other) in [
        ("cycles_hexagon_physical", "focal_length"),
        ("cycles_hexagon_focal", "physical"),
    ] {
        let mut j = scene_json(name);
        j["camera"]["framing"] = other.into();
        assert_rejected(&format!("{name} as {other}"), &judge(&oracle(&j), name));
    }
}

#[test]
fn twin_rolling_shutter_reversed() {
    let mut j = scene_json("cycles_rolling");
    j["camera"]["shutter"]["rolling"]["direction"] = "bottom_to_top".into();
    assert_rejected(
        "rolling shutter bottom to top",
        &judge(&oracle(&j), "cycles_rolling"),
    );
}

#[test]
fn twin_rolling_shutter_naive_duration_mapping() {
    // Reading Cycles' duration as D = E/(E + R) with τ = 0 at open_s puts Cycles' row r at
    // open + R·(r + 1)/H instead of open + R·r/(H − 1): in camsim's terms the rows start R/H later
    // and read out over R·(H − 1)/H. The exporter's mapping passes; this one must not.
    let mut j = scene_json("cycles_rolling");
    let h = j["camera"]["resolution_px"][1].as_f64().unwrap();
    let sh = &mut j["camera"]["shutter"];
    let r = sh["rolling"]["readout_s"].as_f64().unwrap();
    for key in ["open_s", "close_s"] {
        sh[key] = (sh[key].as_f64().unwrap() + r / h).into();
    }
    sh["rolling"]["readout_s"] = (r * (h - 1.0) / h).into();
    assert_rejected(
        "rolling shutter, naive duration mapping",
        &judge(&oracle(&j), "cycles_rolling"),
    );
}

fn compare_mixed(patch: impl Fn(&mut Value)) -> (f64, f64) {
    let mut j = scene_json("cycles_mixed");
    patch(&mut j);
    let exr = repo_path("data/cycles/cycles_mixed.exr");
    let v = compare_with_reference(&j.to_string(), &exr, COMPARE_SPP, COMPARE_SEED, ALPHA).unwrap();
    (v.verdict.pass_fraction, v.mean_z2_noisy)
}

#[test]
fn camsim_render_matches_cycles_on_the_mixed_scene_and_rejects_its_twins() {
    let (pass, z2) = compare_mixed(|_| {});
    eprintln!("cycles_mixed: pass fraction {pass:.5}, mean z² {z2:.3}");
    assert!(
        pass >= REQUIRED_PASS_FRACTION,
        "pass fraction {pass}, mean z² {z2}"
    );
    // Checker parity swapped on every textured object.
    let (pass, z2) = compare_mixed(|j| {
        for o in j["objects"].as_array_mut().unwrap() {
            if let Some(ch) = o["emission"].get_mut("checkerboard") {
                let c0 = ch["color0"].clone();
                ch["color0"] = ch["color1"].clone();
                ch["color1"] = c0;
            }
        }
    });
    eprintln!("twin parity swapped: pass fraction {pass:.5}, mean z² {z2:.3}");
    assert!(pass < REQUIRED_PASS_FRACTION);
}

#[test]
fn every_cycles_convention_names_its_verification() {
    for c in CYCLES_CONVENTIONS {
        assert!(!c.verified_by.is_empty(), "{}", c.key);
        for word in c
            .verified_by
            .split(|ch: char| !ch.is_alphanumeric() && ch != '_')
        {
            if word.starts_with("cycles_") {
                assert!(
                    repo_path(&format!("data/cycles/{word}.exr")).exists(),
                    "{}: names {word}, which is not stored",
                    c.key
                );
            }
        }
    }
}
