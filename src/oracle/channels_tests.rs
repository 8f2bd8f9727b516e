//! Chromatic aberration (`camera.chromatic`, `papers/lens-distortion.md` §6): a white square's
//! per-channel blur in the exact per-channel oracle matches the Abbe-number dispersion formula
//! and the lateral magnification; the renderer passes the exact-law judge per channel, and twins
//! with the channels swapped or the dispersion understated are rejected.

use crate::io::SampleType;
use crate::oracle::channels::merge_channels;
use crate::oracle::judge::check_image;
use crate::oracle::{
    convert::{layered_channels_from_scene, layered_from_scene},
    image::{ExpectedImage, integrate_image},
};
use crate::render::{RenderOptions, render};
use crate::scene::Scene;
use serde_json::json;

const ALPHA: f64 = 1e-4;
const SPP: u32 = 256;
const W: u32 = 56;
const H: u32 = 56;
/// Pixel pitch 0.04 mm: sensor 2.24 mm over 56 px.
const PITCH_M: f64 = 0.04e-3;
/// The square: half-size, its centre's offset along world x, and its depth (metres).
const HALF_M: f64 = 0.01;
const OFFSET_M: f64 = -0.04;
const DEPTH_M: f64 = 4.0;

fn scene(wavelengths_nm: [f64; 3], v_d: f64) -> Scene {
    let v = json!({
        "camera": {
            "resolution_px": [W, H], "sensor_width_mm": 2.24, "focal_length_mm": 50.0,
            "f_number": 2.0, "focus_distance_m": 2.0,
            "chromatic": {
                "longitudinal": {"type": "abbe", "n_d": 1.5168, "v_d": v_d, "wavelengths_nm": wavelengths_nm},
                "lateral_magnification": [1.02, 1.0, 0.98]
            }
        },
        "objects": [{"type": "rectangle", "center_m": [OFFSET_M, 0.0, DEPTH_M], "u_m": [HALF_M, 0.0, 0.0],
                     "v_m": [0.0, -HALF_M, 0.0], "emission": [1.0, 1.0, 1.0]}],
        "render": {"spp": SPP, "seed": 11}
    });
    Scene::from_json_str(&v.to_string()).unwrap()
}

const CDF_NM: [f64; 3] = [656.27, 587.56, 486.13];

/// The dispersion formula, written out here independently of the library: Cauchy through n_d and
/// V_d, the lensmaker's scaling of f, the channel's focus, and the blur diameter on the sensor.
fn coc_formula_px(wavelength_nm: f64, v_d: f64) -> f64 {
    let (n_d, f, s1, a) = (1.5168, 0.05, 2.0, 0.025);
    let b = (n_d - 1.0) / (v_d * (1.0 / (486.13f64 * 486.13) - 1.0 / (656.27f64 * 656.27)));
    let n = n_d - b / (587.56f64 * 587.56) + b / (wavelength_nm * wavelength_nm);
    let f_c = f * (n_d - 1.0) / (n - 1.0);
    let v = f * s1 / (s1 - f);
    let inv_s1_c = 1.0 / f_c - 1.0 / v;
    a * v * (1.0 / DEPTH_M - inv_s1_c).abs() / PITCH_M
}

/// Centroid and mean per-axis variance of channel `c` of an image, px.
fn moments(rgb: &[[f64; 3]], c: usize) -> ([f64; 2], f64) {
    let (mut m0, mut mx, mut my) = (0.0, 0.0, 0.0);
    for (i, p) in rgb.iter().enumerate() {
        let (x, y) = ((i as u32 % W) as f64 + 0.5, (i as u32 / W) as f64 + 0.5);
        m0 += p[c];
        mx += p[c] * x;
        my += p[c] * y;
    }
    let (cx, cy) = (mx / m0, my / m0);
    let mut v = 0.0;
    for (i, p) in rgb.iter().enumerate() {
        let (x, y) = ((i as u32 % W) as f64 + 0.5, (i as u32 / W) as f64 + 0.5);
        v += p[c] * ((x - cx).powi(2) + (y - cy).powi(2));
    }
    ([cx, cy], 0.5 * v / m0)
}

fn oracle_channels(s: &Scene) -> Vec<ExpectedImage> {
    layered_channels_from_scene(s)
        .unwrap()
        .iter()
        .map(|l| integrate_image(l, 1e-5))
        .collect()
}

#[test]
fn per_channel_blur_and_magnification_follow_the_dispersion_formula() {
    let s = scene(CDF_NM, 64.17);
    assert!(
        layered_from_scene(&s)
            .unwrap_err()
            .to_string()
            .starts_with("camera.chromatic:")
    );
    let e = crate::export::ExportScene::from_scene(&s)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("camera.chromatic:"), "{e}");
    let images = oracle_channels(&s);
    let d_m = 0.05 * 2.0 / 1.95;
    let side_px = 2.0 * HALF_M * d_m / DEPTH_M / PITCH_M;
    let offset_px = -OFFSET_M * d_m / DEPTH_M / PITCH_M; // world −x is image right
    let mut coc = [0.0; 3];
    for c in 0..3 {
        let m = [1.02, 1.0, 0.98][c];
        let (centre, var) = moments(&images[c].mean, c);
        // A uniform square of side m·s blurred by a uniform disk of diameter m·c: per-axis variance
        // m²(s²/12 + c²/16), plus Sheppard's 1/12 px² for sampling at pixel centres.
        let c_px = 4.0 * ((var - 1.0 / 12.0) / (m * m) - side_px * side_px / 12.0).sqrt();
        let want = coc_formula_px(CDF_NM[c], 64.17);
        assert!(
            (c_px / want - 1.0).abs() < 0.03,
            "channel {c}: CoC {c_px} px, formula {want} px"
        );
        let want_x = 0.5 * f64::from(W) + m * offset_px;
        assert!(
            (centre[0] - want_x).abs() < 2e-3,
            "channel {c}: centre {centre:?}, want x {want_x}"
        );
        coc[c] = c_px;
    }
    // BK7 focuses blue shortest: behind focus the blue blur is widest, the red narrowest.
    assert!(coc[2] > coc[1] && coc[1] > coc[0], "{coc:?}");
}

#[test]
fn bad_chromatic_fields_name_their_json_path() {
    let base = json!({"resolution_px": [8, 8], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
        "f_number": 2.0, "focus_distance_m": 2.0});
    let path = |chromatic: serde_json::Value| {
        let mut c = base.clone();
        c["chromatic"] = chromatic;
        Scene::from_json_str(&json!({"camera": c}).to_string())
            .unwrap_err()
            .path()
            .to_owned()
    };
    let abbe = |n_d: f64| json!({"longitudinal": {"type": "abbe", "n_d": n_d, "v_d": 60.0}});
    assert_eq!(path(abbe(0.9)), "camera.chromatic.longitudinal.n_d");
    assert_eq!(
        path(json!({"lateral_magnification": [1.0, 9.0, 1.0]})),
        "camera.chromatic.lateral_magnification[1]"
    );
    let offsets =
        json!({"longitudinal": {"type": "focal_length_offsets", "offsets_mm": [0.0, 0.0, 2.0]}});
    assert_eq!(path(offsets), "camera.chromatic.longitudinal");
}

/// Per channel `c`: channel `c` of `img` as a grey image, judged against the oracle of channel c.
fn judge_channels(oracle: &[ExpectedImage], img: &crate::image::Image) -> Vec<bool> {
    (0..3)
        .map(|c| {
            let grey: Vec<[f64; 3]> = img.rgb.iter().map(|p| [f64::from(p[c]); 3]).collect();
            check_image(&oracle[c], &grey, SPP, ALPHA, SampleType::F32).passed
        })
        .collect()
}

/// The whole RGB image judged against the merged per-channel oracle (what `check-image` does).
fn judge_merged(merged: &ExpectedImage, img: &crate::image::Image) -> bool {
    let rgb: Vec<[f64; 3]> = img.rgb.iter().map(|p| p.map(f64::from)).collect();
    check_image(merged, &rgb, SPP, ALPHA, SampleType::F32).passed
}

#[test]
fn renderer_passes_per_channel_and_swapped_or_understated_twins_fail() {
    let s = scene(CDF_NM, 64.17);
    let oracle = oracle_channels(&s);
    let merged = merge_channels(&[oracle[0].clone(), oracle[1].clone(), oracle[2].clone()]);
    for (c, o) in oracle.iter().enumerate() {
        for (i, (m, e)) in merged.mean.iter().zip(&o.mean).enumerate() {
            let v = (merged.variance_1spp[i][c], o.variance_1spp[i][c]);
            assert!(
                (m[c] - e[c]).abs() < 1e-12 && (v.0 - v.1).abs() < 1e-12,
                "{c} {i}"
            );
        }
    }
    let good = render(&s, &RenderOptions::default());
    // coc.R/G/B.px on the square (depth 4 m): each channel's formula, scaled by its m_c.
    let coc = &good.coc_rgb_px.as_ref().expect("per-channel CoC planes")[28 * W as usize + 40];
    for c in 0..3 {
        let want = coc_formula_px(CDF_NM[c], 64.17) * [1.02, 1.0, 0.98][c];
        assert!(
            (f64::from(coc[c]) / want - 1.0).abs() < 1e-5,
            "{c}: {coc:?} vs {want}"
        );
    }
    let ok = judge_channels(&oracle, &good);
    assert_eq!(ok, [true; 3], "the renderer, per channel");
    assert!(judge_merged(&merged, &good), "the renderer, merged oracle");
    // Twin: the red and blue wavelengths swapped.
    let swapped = render(
        &scene([486.13, 587.56, 656.27], 64.17),
        &RenderOptions::default(),
    );
    let v = judge_channels(&oracle, &swapped);
    assert!(
        !v[0] && v[1] && !v[2],
        "swapped channels must fail in R and B: {v:?}"
    );
    assert!(!judge_merged(&merged, &swapped), "swapped, merged oracle");
    // Near-threshold twin: dispersion understated by 1/6 (V_d 1.2× too high; measured at 256 spp:
    // 1.1× passes, 1.15× fails in R only, 1.2× fails in R and B).
    let mild = render(&scene(CDF_NM, 64.17 * 1.2), &RenderOptions::default());
    let v = judge_channels(&oracle, &mild);
    assert!(
        !v[0] && v[1],
        "understated dispersion must fail in R: {v:?}"
    );
    assert!(!judge_merged(&merged, &mild), "understated, merged oracle");
}
