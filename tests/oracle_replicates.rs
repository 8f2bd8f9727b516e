//! The replicate judge (`papers/replicate-judge.md`) on camsim's own Owen-scrambled Sobol renders:
//! correct replicates pass at α = 1e-4, a near-threshold aperture +2 % twin that the single-image
//! judge passes on the same samples is rejected, and a gross twin is rejected by the proven entry
//! test alone.

use camsim::image::SamplerKind;
use camsim::io::SampleType;
use camsim::oracle::judge::{JudgeOptions, check_image};
use camsim::oracle::{
    convert::layered_from_scene,
    image::{ExpectedImage, integrate_image},
    replicates::{camera_directions, check_replicates},
};
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use serde_json::Value;

const ALPHA: f64 = 1e-4;
const K: u64 = 8;
const SPP: u32 = 1024;

/// `oracle_polygon_near` at 16 × 12 px with its f-number divided by `aperture_scale`.
fn scene(aperture_scale: f64) -> Scene {
    let path = format!(
        "{}/data/scenes/oracle_polygon_near.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    j["camera"]["resolution_px"] = serde_json::json!([16, 12]);
    let f = j["camera"]["f_number"].as_f64().unwrap();
    j["camera"]["f_number"] = serde_json::json!(f / aperture_scale);
    Scene::from_json_str(&j.to_string()).unwrap()
}

fn replicates(scene: &Scene, base_seed: u64) -> Vec<Vec<[f64; 3]>> {
    (0..K)
        .map(|k| {
            let o = RenderOptions {
                spp: Some(SPP),
                seed: Some(base_seed + k),
                sampler: Some(SamplerKind::Sobol),
                ..RenderOptions::default()
            };
            render(scene, &o)
                .rgb
                .iter()
                .map(|p| p.map(f64::from))
                .collect()
        })
        .collect()
}

fn average(reps: &[Vec<[f64; 3]>]) -> Vec<[f64; 3]> {
    (0..reps[0].len())
        .map(|i| {
            std::array::from_fn(|c| reps.iter().map(|r| r[i][c]).sum::<f64>() / reps.len() as f64)
        })
        .collect()
}

struct Setup {
    expected: ExpectedImage,
    directions: Vec<camsim::oracle::replicates::Direction>,
}

fn setup() -> Setup {
    let layered = layered_from_scene(&scene(1.0)).unwrap();
    let expected = integrate_image(&layered, 1e-5);
    let directions = camera_directions(&layered, &expected, 1e-4);
    Setup {
        expected,
        directions,
    }
}

#[test]
fn sobol_replicates_pass_and_near_and_gross_twins_fail() {
    let s = setup();
    let names: Vec<&str> = s.directions.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(
        names,
        ["aperture radius", "focus distance", "blade rotation"],
        "a polygonal iris without motion"
    );
    let options = JudgeOptions::new(SPP, ALPHA);
    // Correct replicates, three independent sets: every one passes at α = 1e-4 (a false alarm
    // has probability ≤ 3e-4 if the calibration holds).
    for base in [100, 200, 300] {
        let reps = replicates(&scene(1.0), base);
        let v = check_replicates(&s.expected, &s.directions, &reps, &options).unwrap();
        assert!(v.passed, "correct set {base}: {v:#?}");
    }
    // Aperture +2 %: the replicate judge rejects it through the aperture direction (t ≈ 21 on
    // 7 dof, p ≈ 1e-7, against the direction level α/6; at 256 spp the same twin gives t ≈ 6, a
    // pass), while the single-image judge passes the same 8192 samples per pixel averaged into
    // one image (its i.i.d. law is far wider than the Sobol spread).
    let reps = replicates(&scene(1.02), 400);
    let v = check_replicates(&s.expected, &s.directions, &reps, &options).unwrap();
    assert!(!v.passed, "aperture +2 % twin: {v:#?}");
    assert!(v.directions[0].p_value < ALPHA / 6.0, "{:#?}", v.directions);
    let single = check_image(
        &s.expected,
        &average(&reps),
        SPP * K as u32,
        ALPHA,
        SampleType::F32,
    );
    assert!(
        single.passed,
        "the single-image judge was expected to miss the +2 % twin on QMC data (p = {:.3e})",
        single.p_value
    );
    // A gross twin (aperture +40 %) fails the proven entry test alone.
    let reps = replicates(&scene(1.4), 500);
    let v = check_replicates(&s.expected, &[], &reps, &options).unwrap();
    assert!(!v.passed && v.failing_entries > 0, "gross twin: {v:#?}");
}

#[test]
fn bad_inputs_are_typed_errors() {
    use camsim::oracle::replicates::ReplicateError;
    let s = setup();
    let options = JudgeOptions::new(SPP, ALPHA);
    let one = vec![s.expected.mean.clone()];
    assert_eq!(
        check_replicates(&s.expected, &[], &one, &options),
        Err(ReplicateError::TooFewReplicates(1))
    );
    let short = vec![s.expected.mean.clone(), vec![[0.0; 3]; 3]];
    assert!(matches!(
        check_replicates(&s.expected, &[], &short, &options),
        Err(ReplicateError::SizeMismatch { index: 1, .. })
    ));
    let two = vec![s.expected.mean.clone(); 2];
    assert_eq!(
        check_replicates(&s.expected, &[], &two, &JudgeOptions::new(0, ALPHA)),
        Err(ReplicateError::BadSpp(0))
    );
    // The exact expected image itself, twice, passes.
    assert!(
        check_replicates(&s.expected, &s.directions, &two, &options)
            .unwrap()
            .passed
    );
}

/// Below `MIN_DIRECTION_SPP` the direction tests, whose calibration fails at 4 spp, are skipped and
/// the proven entry test alone decides; from it up they run. Four replicates shifted alike along
/// the aperture direction (a spread of ~0 and a huge t) but well inside every entry's bound: a
/// rejection at 16 spp through the direction, a pass at 4 spp.
#[test]
fn direction_tests_are_skipped_below_their_measured_minimum_spp() {
    use camsim::oracle::replicates::MIN_DIRECTION_SPP;
    let s = setup();
    let w = &s.directions[0].weights;
    let reps: Vec<Vec<[f64; 3]>> = (0..4)
        .map(|k| {
            let eps = 1e-3 * (1.0 + 1e-3 * f64::from(k));
            (s.expected.mean.iter().zip(w))
                .map(|(m, wi)| std::array::from_fn(|c| m[c] + eps * wi[c]))
                .collect()
        })
        .collect();
    let at = |spp| {
        check_replicates(
            &s.expected,
            &s.directions,
            &reps,
            &JudgeOptions::new(spp, ALPHA),
        )
        .unwrap()
    };
    let low = at(MIN_DIRECTION_SPP / 4);
    assert!(
        low.directions_skipped && low.directions.is_empty(),
        "{low:#?}"
    );
    assert!(low.passed && low.failing_entries == 0, "{low:#?}");
    let high = at(MIN_DIRECTION_SPP);
    assert!(!high.directions_skipped && !high.passed, "{high:#?}");
    assert_eq!(
        high.failing_entries, 0,
        "rejected by the direction alone: {high:#?}"
    );
}
