//! A verdict proven end to end on request (issue 19): `CheckImage::unproven_pixels` judges,
//! skips or refuses the pixels whose oracle error is the quadrature's estimate, not a proven
//! bound. The scene (16×8 px, sphere focus) has a defocused static square (sphere closed form,
//! proven) and a square moving obliquely (30 px with estimated errors: moving pixels under a
//! sphere focus have no closed form). Measured at 4096 spp, pit seed from the image (as the CLI;
//! `docs/oracle.md`, "Pixels whose oracle error is an estimate"):
//! - correct render (seed 3): passes in `judge` (global p 1) and `skip` (98 px judged, global p
//!   1); `refuse` names the 30 px;
//! - aperture +8 % (f/7.4, seed 3): fails in both, with failing pixels (2 in each);
//! - aperture +3.1 % (f/7.76, seed 4), near the threshold: `skip` fails on its global part alone
//!   (p = 3.1e-5 against α/2 = 5e-5; seed 3 passes with p = 4.2e-4); `judge` passes both (2.5e-4,
//!   1.7e-2): the skipped entries, noise only here, no longer dilute the global χ².
//!
//! And the oracle's EXR keeps each pixel's error kind (its `error_kind` channel), so judging
//! against a stored oracle skips the same pixels; older files without it read conservatively.

use crate::io::{ExrHeader, SampleType, read_exr, write_exr_channels};
use crate::ops::{
    CheckImage, CheckReplicates, ImageCheck, JudgedImage, ParamError, Precomputed, SequentialCheck,
    SequentialJudge, UnprovenPixels,
};
use crate::oracle::file::{read_expected_exr, write_expected_exr};
use crate::oracle::image::PixelResult;
use crate::oracle::judge::{integrate_resolved, is_unproven};
use crate::oracle::sequential::Status;
use crate::oracle::{
    convert::layered_from_scene,
    image::{ErrorKind, ExpectedImage},
    layered::LayeredScene,
    rounding::Accumulator,
};
use crate::render::{RenderOptions, render};
use crate::scene::Scene;
use std::sync::OnceLock;

const SPP: u32 = 4096;
const ALPHA: f64 = 1e-4;

/// The scene at f-number `f_number` (8 is the nominal one).
fn scene(f_number: f64) -> Scene {
    let text = r#"{
  "version": 2,
  "camera": {
    "resolution_px": [16, 8], "sensor_width_mm": 2.0, "focal_length_mm": 50.0, "f_number": F,
    "focus_distance_m": 1.2, "framing": "physical", "focus_surface": "sphere",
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
    let image = judged_image(rgb);
    let precomputed = Precomputed {
        expected,
        computed_for_sha256: "this scene",
        scene_sha256: "this scene",
    };
    request
        .check(layered, &image, Some(precomputed))
        .map(|j| j.result)
}

/// A 16×8 render from another renderer, summed in f32 samples.
fn judged_image(rgb: &[[f64; 3]]) -> JudgedImage<'_> {
    JudgedImage {
        width: 16,
        height: 8,
        rgb,
        sample_types: [SampleType::F32; 3],
        accumulator: None,
    }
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
        .filter(|&i| f.expected.error_kinds[i].is_bound())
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
        crate::stats::sidak::sidak(0.5 * ALPHA, 128 - unproven)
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

/// The sequential judge of the fixture in `mode` (its camera directions cost four oracle
/// integrations, so each mode is built once).
fn sequential_judge(mode: UnprovenPixels) -> Result<SequentialJudge, ParamError> {
    static JUDGES: OnceLock<[Result<SequentialJudge, ParamError>; 3]> = OnceLock::new();
    let judges = JUDGES.get_or_init(|| {
        UnprovenPixels::ALL.map(|mode| {
            let f = Fixture::get();
            let request = SequentialCheck {
                accumulator: Some(Accumulator::F64),
                unproven_pixels: mode,
                ..SequentialCheck::default()
            };
            let precomputed = Precomputed {
                expected: &f.expected,
                computed_for_sha256: "this scene",
                scene_sha256: "this scene",
            };
            SequentialJudge::new(&f.layered, &request, Some(precomputed))
        })
    });
    let i = UnprovenPixels::ALL.iter().position(|m| *m == mode).unwrap();
    judges[i].clone()
}

/// One pass of `rgb` at `SPP` through the sequential judge in `mode`.
fn sequential(
    rgb: &[[f64; 3]],
    mode: UnprovenPixels,
) -> Result<crate::oracle::sequential::SequentialVerdict, ParamError> {
    let image = judged_image(rgb);
    sequential_judge(mode)?.update(&image, SPP)
}

#[test]
fn the_sequential_judge_skips_or_refuses_unproven_pixels_too() {
    let f = Fixture::get();
    let unproven = unproven_count(&f.expected);
    let rgb = rendered(8.0, 3);
    let e = sequential(&rgb, UnprovenPixels::Refuse).unwrap_err();
    assert_eq!(e.field, "unproven_pixels");
    assert!(e.to_string().contains("on 30 of 128 px"), "{e}");
    let v = sequential(&rgb, UnprovenPixels::Skip).unwrap();
    assert_eq!(v.skipped_pixels, unproven);
    assert_ne!(v.status, Status::Fail);
    // Garbage on exactly the skipped pixels cannot fail a skipping judge; judging them (the
    // twin) fails at once.
    let mut garbage = rgb.clone();
    for i in (0..128).filter(|&i| is_unproven(&f.expected, i)) {
        garbage[i] = [10.0; 3];
    }
    assert_ne!(
        sequential(&garbage, UnprovenPixels::Skip).unwrap().status,
        Status::Fail
    );
    assert_eq!(
        sequential(&garbage, UnprovenPixels::Judge).unwrap().status,
        Status::Fail
    );
    // The proven pixels keep their power: aperture +8 % fails under skip.
    let wide = sequential(&rendered(7.4, 3), UnprovenPixels::Skip).unwrap();
    assert_eq!(wide.status, Status::Fail, "{wide:?}");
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

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-unproven-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Five pixels, one of each kind, with distinct errors.
fn one_pixel_of_each_kind() -> ExpectedImage {
    let kinds = [
        ErrorKind::Estimate,
        ErrorKind::Bound,
        ErrorKind::MotionBound,
        ErrorKind::SphereBound,
        ErrorKind::LooseBound,
    ];
    let laws = kinds
        .iter()
        .enumerate()
        .map(|(i, &error_kind)| PixelResult {
            ids: vec![0, 1],
            probabilities: vec![0.25, 0.75],
            errors: vec![1e-3 / (i + 1) as f64; 2],
            edge_sensitivity_per_rad: 0.5,
            converged: true,
            error_kind,
        })
        .collect();
    ExpectedImage::from_pixel_laws(5, 1, vec![[0.0; 3], [1.0, 0.5, 0.25]], laws, 1e-6)
}

#[test]
fn oracle_files_keep_every_error_kind_and_bound() {
    let e = one_pixel_of_each_kind();
    let path = scratch("kinds.exr");
    write_expected_exr(&path, &e, "sha").unwrap();
    let (back, _) = read_expected_exr(&path).unwrap();
    assert_eq!(back.error_kinds, e.error_kinds);
    assert_eq!(back.estimated_error_pixels, 1);
    assert_eq!(back.loose_bound_pixels(), 1);
    for (b, a) in back.probability_errors.iter().zip(&e.probability_errors) {
        assert!(
            b >= a && *b <= a * (1.0 + 1e-6),
            "a stored bound stays a bound: {b} vs {a}"
        );
    }
    // The judge against the stored oracle skips the same pixels and reaches the same verdict.
    let f = Fixture::get();
    let path = scratch("fixture.exr");
    write_expected_exr(&path, &f.expected, "sha").unwrap();
    let (stored, _) = read_expected_exr(&path).unwrap();
    assert_eq!(stored.error_kinds, f.expected.error_kinds);
    let rgb = rendered(7.76, 4);
    let held = f.judge(&rgb, UnprovenPixels::Skip).unwrap();
    let read = judge_against(&f.layered, &stored, &rgb, UnprovenPixels::Skip).unwrap();
    assert_eq!(read.verdict.skipped_pixels, held.verdict.skipped_pixels);
    assert_eq!(read.verdict.passed, held.verdict.passed);
    let rel = (read.verdict.p_value / held.verdict.p_value - 1.0).abs();
    assert!(
        rel < 1e-6,
        "{} vs {}",
        read.verdict.p_value,
        held.verdict.p_value
    );
}

#[test]
fn older_oracle_files_without_kinds_read_conservatively() {
    let e = one_pixel_of_each_kind();
    let path = scratch("new.exr");
    write_expected_exr(&path, &e, "sha").unwrap();
    let img = read_exr(&path).unwrap();
    // An older file: the same channels and header but no `error_kind`.
    let old = |estimated: &str, name: &str| {
        let mut text = img.text_attributes.clone();
        text.insert(
            "camsim.oracle.estimated_error_pixels".into(),
            estimated.into(),
        );
        let header = ExrHeader {
            text,
            ..ExrHeader::default()
        };
        let channels: Vec<(&str, Vec<f32>)> = img
            .channels
            .iter()
            .filter(|(n, _)| n.as_str() != "error_kind")
            .map(|(n, v)| (n.as_str(), v.clone()))
            .collect();
        let p = scratch(name);
        write_exr_channels(&p, 5, 1, channels, &header).unwrap();
        read_expected_exr(&p).unwrap().0
    };
    let some = old("1", "old_some.exr");
    assert!(some.error_kinds.iter().all(|&k| k == ErrorKind::Estimate));
    assert_eq!(some.estimated_error_pixels, 5);
    let none = old("0", "old_none.exr");
    assert!(none.error_kinds.iter().all(|&k| k == ErrorKind::Bound));
}

#[test]
fn replicates_skip_the_same_pixels_in_both_of_their_tests() {
    let f = Fixture::get();
    let (a, b) = (rendered(8.0, 3), rendered(8.0, 5));
    let image = |rgb| JudgedImage {
        width: 16,
        height: 8,
        rgb,
        sample_types: [SampleType::F32; 3],
        accumulator: Some("f64"),
    };
    let precomputed = Precomputed {
        expected: &f.expected,
        computed_for_sha256: "this scene",
        scene_sha256: "this scene",
    };
    let request = CheckReplicates {
        alpha: ALPHA,
        unproven_pixels: UnprovenPixels::Skip,
        ..CheckReplicates::new(SPP)
    };
    let r = request
        .check(&f.layered, &[image(&a), image(&b)], Some(precomputed))
        .unwrap()
        .result;
    assert!(r.verdict.passed && r.model.oracle_proven);
    assert_eq!(r.verdict.skipped_pixels, 30);
    // Bonferroni over the entries of the 98 judged pixels, beside the directions' α/2.
    let want = 0.5 * ALPHA / (3.0 * 98.0);
    assert!((r.verdict.entry_level / want - 1.0).abs() < 1e-12);
    let refused = CheckReplicates {
        unproven_pixels: UnprovenPixels::Refuse,
        ..request
    };
    let e = refused
        .check(&f.layered, &[image(&a), image(&b)], Some(precomputed))
        .unwrap_err();
    assert_eq!(e.field, "unproven_pixels");
}
