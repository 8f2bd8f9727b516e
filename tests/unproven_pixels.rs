//! A verdict proven end to end on request (issue 19): `CheckImage::unproven_pixels` judges,
//! skips or refuses the pixels whose oracle error is the quadrature's estimate, not a proven
//! bound. The scene (16×8 px) has a defocused static square (closed form, proven) and a square
//! moving obliquely (30 px with estimated errors). Measured at 4096 spp, pit seed from the image
//! (as the CLI; `docs/oracle.md`, "Pixels whose oracle error is an estimate"):
//! - correct render (seed 3): passes in `judge` (global p 1) and `skip` (98 px judged, global p
//!   1); `refuse` names the 30 px;
//! - aperture +8 % (f/7.4, seed 3): fails in both, with failing pixels (2 in each);
//! - aperture +3.1 % (f/7.76, seed 4), near the threshold: `skip` fails on its global part alone
//!   (p = 3.2e-5 against α/2 = 5e-5; seed 3 passes with p = 3.9e-4).

use camsim::io::SampleType;
use camsim::ops::{CheckImage, ImageCheck, JudgedImage, ParamError, Precomputed, UnprovenPixels};
use camsim::oracle::judge::{integrate_resolved, is_unproven};
use camsim::oracle::{Accumulator, ErrorKind, ExpectedImage, LayeredScene, layered_from_scene};
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use std::sync::OnceLock;

const SPP: u32 = 4096;
const ALPHA: f64 = 1e-4;

/// The scene at f-number `f_number` (8 is the nominal one).
fn scene(f_number: f64) -> Scene {
    let text = r#"{
  "version": 2,
  "camera": {
    "resolution_px": [16, 8], "sensor_width_mm": 2.0, "focal_length_mm": 50.0, "f_number": F,
    "focus_distance_m": 1.2, "framing": "physical", "focus_surface": "plane",
    "aperture": { "shape": "circle" },
    "shutter": { "open_s": 0.0, "close_s": 0.02, "curve": { "type": "triangle", "peak": 0.3 } },
    "position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]
  },
  "background": [0.05, 0.05, 0.05],
  "objects": [
    { "type": "rectangle", "center_m": [-0.006, 0.0, 0.6], "u_m": [0.003, 0, 0],
      "v_m": [0, -0.003, 0], "emission": [0.3, 0.6, 0.9] },
    { "type": "rectangle", "center_m": [0.012, 0.0, 1.2], "u_m": [0.004, 0, 0],
      "v_m": [0, -0.004, 0], "emission": [1.0, 0.7, 0.4], "velocity_m_per_s": [-0.3, 0.15, 0.0] }
  ],
  "render": { "spp": 64, "seed": 7, "sampler": "independent" }
}"#;
    Scene::from_json_str(&text.replace("F,", &format!("{f_number},"))).unwrap()
}

fn rendered(f_number: f64, seed: u64) -> Vec<[f64; 3]> {
    let options = RenderOptions {
        spp: Some(SPP),
        seed: Some(seed),
        ..RenderOptions::default()
    };
    let img = render(&scene(f_number), &options);
    img.rgb.iter().map(|p| p.map(f64::from)).collect()
}

struct Fixture {
    layered: LayeredScene,
    expected: ExpectedImage,
}

impl Fixture {
    /// The nominal scene's oracle, integrated once for every test here.
    fn get() -> &'static Self {
        static FIXTURE: OnceLock<Fixture> = OnceLock::new();
        FIXTURE.get_or_init(|| {
            let layered = layered_from_scene(&scene(8.0)).unwrap();
            let expected = integrate_resolved(&layered, 1e-5, SPP).unwrap();
            Self { layered, expected }
        })
    }

    fn judge(&self, rgb: &[[f64; 3]], mode: UnprovenPixels) -> Result<ImageCheck, ParamError> {
        judge_against(&self.layered, &self.expected, rgb, mode)
    }
}

fn judge_against(
    layered: &LayeredScene,
    expected: &ExpectedImage,
    rgb: &[[f64; 3]],
    mode: UnprovenPixels,
) -> Result<ImageCheck, ParamError> {
    let request = CheckImage {
        alpha: ALPHA,
        accumulator: Some(Accumulator::F64),
        fit: false,
        unproven_pixels: mode,
        ..CheckImage::new(SPP)
    };
    let image = JudgedImage {
        width: 16,
        height: 8,
        rgb,
        sample_types: [SampleType::F32; 3],
        accumulator: None,
    };
    let precomputed = Precomputed {
        expected,
        computed_for_sha256: "this scene",
        scene_sha256: "this scene",
    };
    request
        .check(layered, &image, Some(precomputed))
        .map(|j| j.result)
}

fn unproven_count(e: &ExpectedImage) -> usize {
    (0..e.mean.len()).filter(|&i| is_unproven(e, i)).count()
}

#[test]
fn judge_skip_and_refuse_do_what_they_say_on_a_correct_render() {
    let f = Fixture::get();
    let unproven = unproven_count(&f.expected);
    assert_eq!(unproven, 30, "the oblique mover's pixels");
    // Proven pixels with noise remain, so skipping leaves something to test.
    let proven_noisy = (0..128)
        .filter(|&i| f.expected.error_kinds[i] == ErrorKind::Bound)
        .filter(|&i| f.expected.variance_1spp[i][0] > 0.0)
        .count();
    assert!(proven_noisy >= 20, "{proven_noisy}");
    let rgb = rendered(8.0, 3);

    let judged = f.judge(&rgb, UnprovenPixels::Judge).unwrap();
    assert!(judged.verdict.passed);
    assert_eq!(judged.verdict.skipped_pixels, 0);
    assert_eq!(judged.model.oracle_estimated_pixels, unproven);
    assert!(!judged.model.oracle_proven);

    let skipped = f.judge(&rgb, UnprovenPixels::Skip).unwrap();
    let v = &skipped.verdict;
    assert!(v.passed, "p {}", v.p_value);
    assert_eq!(v.skipped_pixels, unproven);
    assert!(skipped.model.oracle_proven);
    assert_eq!(skipped.model.unproven_pixels, "skip");
    // The max test's Šidák count and the global sums are over the judged pixels only.
    assert_eq!(
        v.pixel_level,
        camsim::stats::sidak::sidak(0.5 * ALPHA, 128 - unproven)
    );
    let dof = |c: &ImageCheck| c.verdict.channels.map(|t| t.dof);
    assert!(dof(&skipped).iter().zip(dof(&judged)).all(|(s, j)| *s < j));
    for i in (0..128).filter(|&i| is_unproven(&f.expected, i)) {
        assert_eq!(v.z_image[i], [0.0; 3]);
        assert!(v.worst.iter().all(|w| w.y * 16 + w.x != i as u32));
    }

    let e = f.judge(&rgb, UnprovenPixels::Refuse).unwrap_err();
    assert_eq!(e.field, "unproven_pixels");
    assert!(e.to_string().contains("on 30 of 128 px"), "{e}");
    assert_eq!(e.flag(), "--unproven-pixels");
}

#[test]
fn broken_renders_still_fail_under_skip_through_proven_pixels() {
    let f = Fixture::get();
    let wide = rendered(7.4, 3);
    for mode in [UnprovenPixels::Judge, UnprovenPixels::Skip] {
        let v = f.judge(&wide, mode).unwrap().verdict;
        assert!(!v.passed && v.failing_pixels >= 1, "{mode:?}");
        if mode == UnprovenPixels::Skip {
            let worst = &v.worst[0];
            assert!(!is_unproven(
                &f.expected,
                f.expected.index(worst.x, worst.y)
            ));
        }
    }
    // Near the threshold: the global part alone decides, just below α/2.
    let near = f
        .judge(&rendered(7.76, 4), UnprovenPixels::Skip)
        .unwrap()
        .verdict;
    println!("f/7.76 seed 4 skip: global p {:.3e}", near.p_value);
    assert_eq!(near.failing_pixels, 0);
    assert!(!near.passed && near.p_value > 1e-6, "{}", near.p_value);
}

#[test]
fn skipping_every_pixel_is_refused_rather_than_passed() {
    let f = Fixture::get();
    let mut all_estimates = f.expected.clone();
    all_estimates.error_kinds.fill(ErrorKind::Estimate);
    let rgb = rendered(8.0, 3);
    let e = judge_against(&f.layered, &all_estimates, &rgb, UnprovenPixels::Skip).unwrap_err();
    assert_eq!(e.field, "unproven_pixels");
    assert!(e.to_string().contains("all 128 px"), "{e}");
}
