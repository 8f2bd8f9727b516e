//! Rolling shutter (`camera.shutter.rolling`): the scene format, the renderer (every sampler, the
//! scalar, packet and f64 ray paths), the exact oracle and the exporters.
//!
//! Statistical checks use `check_image` (per-pixel Šidák z and global χ², family α = 1e-4) of a
//! camsim render against the exact oracle of `data/scenes/cycles_rolling.json` (a tall bar moving
//! right under a top-to-bottom rolling shutter: its image is sheared by ~21 px from top to bottom).
//! Each sampler's pass has power twins judged by the same statistic: the reversed direction and
//! readout 5 % short (both far beyond the threshold at this spp: χ² p = 0; the family's
//! near-threshold twin is the shutter group's rolling-readout twin, crates/camsim-lab/src/validate/shutter_cases_tests.rs).

use crate::camera::Camera;
use crate::export::ExportError;
use crate::export::input::ExportScene;
use crate::export::{cycles, mitsuba, pbrt};
use crate::io::SampleType;
use crate::oracle::{ExpectedImage, Verdict, check_image, integrate_image, layered_from_scene};
use crate::render::{RenderOptions, render};
use crate::sampling::shutter::ReadoutDirection;
use crate::scene::{SamplerKind, Scene, SceneError};
use glam::{Vec2, Vec4};
use serde_json::Value;

const ALPHA: f64 = 1e-4;
const TOLERANCE: f64 = 1e-4;
/// 16 packets of four and a scalar remainder of two per pixel.
const SPP: u32 = 66;

fn rolling_json() -> Value {
    let path = format!(
        "{}/data/scenes/cycles_rolling.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn scene(j: &Value) -> Scene {
    Scene::from_json_str(&j.to_string()).unwrap()
}

fn oracle(j: &Value) -> ExpectedImage {
    integrate_image(&layered_from_scene(&scene(j)).unwrap(), TOLERANCE)
}

fn camsim_mean(j: &Value, sampler: SamplerKind) -> Vec<[f64; 3]> {
    let img = render(
        &scene(j),
        &RenderOptions {
            spp: Some(SPP),
            seed: Some(41),
            sampler: Some(sampler),
            threads: Some(2),
            progress: None,
            ..RenderOptions::default()
        },
    );
    img.rgb.iter().map(|p| p.map(f64::from)).collect()
}

fn report(what: &str, v: &Verdict) -> String {
    format!(
        "{what}: pass fraction {:.4}, χ² p {:.3e}, worst z {:?}",
        v.pass_fraction,
        v.p_value,
        v.worst.first().map(|w| (w.x, w.y, w.score))
    )
}

fn with_direction(mut j: Value, d: &str) -> Value {
    j["camera"]["shutter"]["rolling"]["direction"] = d.into();
    j
}

fn with_readout_scaled(mut j: Value, k: f64) -> Value {
    let r = &mut j["camera"]["shutter"]["rolling"]["readout_s"];
    *r = (r.as_f64().unwrap() * k).into();
    j
}

#[test]
fn every_sampler_renders_the_rolling_shutter_the_oracle_predicts() {
    let j = rolling_json();
    let right = oracle(&j);
    let reversed = oracle(&with_direction(j.clone(), "bottom_to_top"));
    let short = oracle(&with_readout_scaled(j.clone(), 0.95));
    for sampler in [
        SamplerKind::Independent,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ] {
        let mean = camsim_mean(&j, sampler);
        let v = check_image(&right, &mean, SPP, ALPHA, SampleType::F32);
        eprintln!("{}", report(&format!("{sampler:?}"), &v));
        assert!(v.passed, "{}", report(&format!("{sampler:?}"), &v));
        for (what, twin) in [("reversed", &reversed), ("readout −5 %", &short)] {
            let t = check_image(twin, &mean, SPP, ALPHA, SampleType::F32);
            eprintln!("twin {}", report(&format!("{sampler:?} {what}"), &t));
            assert!(!t.passed, "twin passed: {}", report(what, &t));
        }
    }
}

#[test]
fn a_rolling_shutter_without_motion_changes_nothing() {
    let mut j = rolling_json();
    j["objects"][0]["velocity_m_per_s"] = serde_json::json!([0.0, 0.0, 0.0]);
    let mut global = j.clone();
    global["camera"]["shutter"]
        .as_object_mut()
        .unwrap()
        .remove("rolling");
    assert_eq!(
        camsim_mean(&j, SamplerKind::Sobol),
        camsim_mean(&global, SamplerKind::Sobol)
    );
}

#[test]
fn every_ray_path_delays_by_the_film_row() {
    for dir in ["top_to_bottom", "bottom_to_top"] {
        let s = scene(&with_direction(rolling_json(), dir));
        let cam = Camera::new(&s.camera);
        let rs = s.camera.rolling.as_ref().unwrap();
        let h = s.camera.height_px;
        assert_eq!(rs.rows(), h);
        let ys = [0.25_f32, 7.5, 15.999, 31.75];
        let us = [0.1_f32, 0.4, 0.7, 0.95];
        let packet = cam.generate_rays4(
            Vec4::splat(10.5),
            Vec4::from_array(ys),
            Vec4::splat(0.3),
            Vec4::splat(0.6),
            Vec4::from_array(us),
        );
        for k in 0..4 {
            let row = ys[k].floor() as u32;
            let t = s
                .camera
                .shutter
                .as_ref()
                .unwrap()
                .inverse_cdf(f64::from(us[k]))
                + rs.row_offset_s(row).unwrap();
            let scalar = cam.generate_ray(Vec2::new(10.5, ys[k]), Vec2::new(0.3, 0.6), us[k]);
            assert_eq!(scalar.time_s, t as f32);
            assert_eq!(packet.time_s[k], scalar.time_s, "lane {k}");
            let exact = cam.generate_ray_f64(
                glam::DVec2::new(10.5, f64::from(ys[k])),
                glam::DVec2::new(0.3, 0.6),
                f64::from(us[k]),
            );
            assert_eq!(exact.time_s, t);
        }
        // Row 0 is the top row: exposed first top to bottom, last bottom to top.
        let first = if dir == "top_to_bottom" { 0 } else { h - 1 };
        assert_eq!(rs.row_offset_s(first).unwrap(), 0.0);
        assert_eq!(rs.row_offset_s(h - 1 - first).unwrap(), 0.016);
        // The chief ray (auxiliary channels) sits at the row's mid-exposure.
        let chief = cam.chief_ray_f64(glam::DVec2::new(3.5, 31.5));
        assert_eq!(chief.time_s, 0.002 + rs.row_offset_s(31).unwrap());
    }
}

#[test]
fn bad_rolling_fields_are_refused_at_their_path() {
    let bad = |patch: &dyn Fn(&mut Value), path: &str| {
        let mut j = rolling_json();
        patch(&mut j);
        match Scene::from_json_str(&j.to_string()) {
            Err(SceneError::Invalid { path: p, message }) => {
                assert!(p.starts_with(path), "{p} ({message}) is not at {path}")
            }
            other => panic!("expected an error at {path}, got {other:?}"),
        }
    };
    bad(
        &|j| j["camera"]["shutter"]["rolling"]["readout_s"] = (-0.01).into(),
        "camera.shutter.rolling.readout_s",
    );
    bad(
        &|j| j["camera"]["shutter"]["rolling"]["direction"] = "left_to_right".into(),
        "camera.shutter",
    );
    bad(
        &|j| j["camera"]["shutter"]["rolling"]["rows"] = 32.into(),
        "camera.shutter",
    );
    let s = scene(&rolling_json());
    assert_eq!(
        s.camera.rolling.as_ref().unwrap().direction(),
        ReadoutDirection::TopToBottom
    );
}

#[test]
fn mitsuba_and_pbrt_refuse_a_rolling_shutter() {
    let text = rolling_json().to_string();
    let es = ExportScene::from_json_str(&text).unwrap();
    for r in [
        mitsuba::export(&es, mitsuba::Format::Dict, "x"),
        pbrt::export(&es, "x"),
    ] {
        match r {
            Err(ExportError::Unsupported { path, .. }) => {
                assert_eq!(path, "camera.shutter.rolling")
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }
}

#[test]
fn cycles_gets_its_rolling_duration_and_frame_timing() {
    // E = 4 ms, R = 16 ms, H = 32. The shutter table's compensation maps camsim's open interval
    // onto table times τ ∈ [4/256, 251/256] (unit time x = x₀ + τ·s, x₀ = −4/247, s = 256/247),
    // so T = E·s + R·H/(H − 1), D = E·s/T, t_start = open + E·x₀ − R/(H − 1).
    let s = scene(&rolling_json());
    // The exported JSON (serde_json's float_roundtrip keeps every f64 exact).
    let json: serde_json::Value =
        serde_json::from_str(&cycles::export_json(&s, "x").unwrap()).unwrap();
    let m = &json["motion"];
    let number = |v: &serde_json::Value| v.as_f64().unwrap();
    let (seconds_per_frame, time_start_s) =
        (number(&m["seconds_per_frame"]), number(&m["time_start_s"]));
    let (e, r, h) = (0.004, 0.016, 32.0);
    let (x0, per_tau) = (-4.0 / 247.0, 256.0 / 247.0);
    assert_eq!(number(&m["shutter_table"]["unit_time_at_tau0"]), x0);
    assert_eq!(number(&m["shutter_table"]["unit_time_per_tau"]), per_tau);
    let t = e * per_tau + r * h / (h - 1.0);
    assert!((seconds_per_frame - t).abs() < 1e-15);
    assert!((time_start_s - (e * x0 - r / (h - 1.0))).abs() < 1e-15);
    let rolling = &m["rolling"];
    assert_eq!(rolling["type"], "TOP");
    let duration = number(&rolling["duration"]);
    assert!((duration - e * per_tau / t).abs() < 1e-15);
    // Cycles' row r (from the top) sees table time τ at frame time τ·D + (1 − D)(r + 1)/H; at
    // the table's unit time 0 and 1 that is camsim's open + R·r/(H − 1) and close + R·r/(H − 1).
    for row in [0.0, 13.0, 31.0] {
        for (x, camsim) in [(0.0, 0.0), (1.0, e)] {
            let tau = (x - x0) / per_tau;
            let frame = tau * duration + (1.0 - duration) * (row + 1.0) / h;
            let time = time_start_s + frame * seconds_per_frame;
            assert!(
                (time - camsim - r * row / (h - 1.0)).abs() < 1e-15,
                "row {row}, x {x}"
            );
        }
    }
    let up = scene(&with_direction(rolling_json(), "bottom_to_top"));
    match cycles::export_json(&up, "x") {
        Err(ExportError::Unsupported { path, .. }) => {
            assert_eq!(path, "camera.shutter.rolling.direction")
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}
