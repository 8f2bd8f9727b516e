//! The sequential judge (`papers/sequential-judge.md`) on camsim's independent-sampler renders in
//! passes: correct sequences are rejected at most at the binomial limit of α (fixed seeds), a
//! gross aperture twin fails at its first pass, and a near-threshold aperture +2 % twin is
//! rejected early, at an spp where the fixed-N judge at the same α still passes its mean.

use camsim::image::SamplerKind;
use camsim::io::SampleType;
use camsim::ops::{JudgedImage, SequentialCheck, SequentialJudge};
use camsim::oracle::judge::{JudgeOptions, check_image_with};
use camsim::oracle::sequential::{PassMean, Status};
use camsim::oracle::{convert::layered_from_scene, layered::LayeredScene, rounding::Accumulator};
use camsim::render::{RenderOptions, render};
use camsim::sampling::rng::hash_keys;
use camsim::scene::Scene;
use serde_json::Value;

const PASS_SPP: u32 = 16;

/// `oracle_polygon_near` at `resolution` with its f-number divided by `aperture_scale`.
fn scene(aperture_scale: f64, resolution: [u32; 2]) -> Scene {
    let path = format!(
        "{}/data/scenes/oracle_polygon_near.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    j["camera"]["resolution_px"] = serde_json::json!(resolution);
    let f = j["camera"]["f_number"].as_f64().unwrap();
    j["camera"]["f_number"] = serde_json::json!(f / aperture_scale);
    Scene::from_json_str(&j.to_string()).unwrap()
}

fn render_rgb(scene: &Scene, spp: u32, seed: u64) -> Vec<[f64; 3]> {
    let o = RenderOptions {
        spp: Some(spp),
        seed: Some(seed),
        sampler: Some(SamplerKind::Independent),
        threads: Some(1),
        ..RenderOptions::default()
    };
    render(scene, &o).rgb_f64()
}

fn judged<'a>(layered: &LayeredScene, rgb: &'a [[f64; 3]]) -> JudgedImage<'a> {
    let [width, height] = layered.camera.resolution_px;
    JudgedImage {
        width,
        height,
        rgb,
        sample_types: [SampleType::F32; 3],
        accumulator: Some("f64"),
    }
}

fn judge(resolution: [u32; 2], alpha: f64, pass_mean: PassMean) -> (LayeredScene, SequentialJudge) {
    let layered = layered_from_scene(&scene(1.0, resolution)).unwrap();
    let request = SequentialCheck {
        alpha,
        pass_mean,
        ..SequentialCheck::default()
    };
    let j = SequentialJudge::new(&layered, &request, None).unwrap();
    (layered, j)
}

/// The largest log10 e-value over up to `passes` 16-spp passes, and the spp of the first fail.
fn run(
    judge: &SequentialJudge,
    layered: &LayeredScene,
    scene: &Scene,
    passes: u32,
    key: u64,
) -> (f64, Option<u64>, Vec<Vec<[f64; 3]>>) {
    let mut j = judge.clone();
    let mut max = f64::NEG_INFINITY;
    let mut images = Vec::new();
    for pass in 0..passes {
        let rgb = render_rgb(scene, PASS_SPP, hash_keys(0x5345_5154, &[key, pass.into()]));
        let v = j.update(&judged(layered, &rgb), PASS_SPP).unwrap();
        images.push(rgb);
        max = max.max(v.log10_e);
        if v.status == Status::Fail {
            return (max, v.failed_at_spp, images);
        }
    }
    (max, None, images)
}

/// The least k with P(Binomial(n, p) ≥ k) ≤ 1e-4.
fn binomial_limit(n: u64, p: f64) -> u64 {
    use statrs::distribution::{Binomial, DiscreteCDF};
    let b = Binomial::new(p, n).unwrap();
    (0..=n).find(|&k| k == 0 || b.sf(k - 1) <= 1e-4).unwrap()
}

#[test]
fn correct_sequences_are_rejected_at_most_at_the_rate_alpha() {
    // 8 × 6 px, 100 sequences of 16 passes of 16 spp (fixed seeds), judged at α = 0.05: the
    // rejections are within the binomial limit at 1e-4 of α; none reaches the test's 1e-4.
    let (layered, j) = judge([8, 6], 0.05, PassMean::Own);
    let correct = scene(1.0, [8, 6]);
    let maxima: Vec<f64> = (0..100)
        .map(|t| run(&j, &layered, &correct, 16, t).0)
        .collect();
    let rejections = maxima.iter().filter(|m| **m >= -(0.05f64).log10()).count() as u64;
    assert!(
        rejections <= binomial_limit(100, 0.05),
        "{rejections} of 100"
    );
    assert!(maxima.iter().all(|m| *m < 4.0), "{maxima:?}");
}

#[test]
fn running_means_and_own_passes_carry_the_same_evidence() {
    let (layered, own) = judge([8, 6], 1e-4, PassMean::Own);
    let (_, mut running) = judge([8, 6], 1e-4, PassMean::Running);
    let mut own = own;
    let correct = scene(1.0, [8, 6]);
    let mut total = vec![[0.0; 3]; 48];
    for pass in 1..=4u32 {
        let rgb = render_rgb(&correct, PASS_SPP, u64::from(pass));
        let a = own.update(&judged(&layered, &rgb), PASS_SPP).unwrap();
        for (t, x) in total.iter_mut().zip(&rgb) {
            for c in 0..3 {
                t[c] += x[c];
            }
        }
        let mean: Vec<[f64; 3]> = total
            .iter()
            .map(|t| t.map(|v| v / f64::from(pass)))
            .collect();
        let b = running
            .update(&judged(&layered, &mean), pass * PASS_SPP)
            .unwrap();
        assert_eq!(a.spp, b.spp);
        // The slack differs (one rounding of the total against one per pass); the evidence not.
        assert!((a.log10_e - b.log10_e).abs() < 0.05, "{a:?} {b:?}");
    }
    let e = running.update(&judged(&layered, &total), 64).unwrap_err();
    assert_eq!(e.field, "spp");
}

#[test]
fn a_gross_aperture_twin_fails_within_its_first_passes() {
    let (layered, j) = judge([8, 6], 1e-4, PassMean::Own);
    let (_, failed, _) = run(&j, &layered, &scene(1.5, [8, 6]), 8, 1);
    assert!(failed.is_some_and(|s| s <= 64), "{failed:?}");
}

#[test]
fn a_near_threshold_aperture_twin_is_rejected_before_the_fixed_n_judge_sees_it() {
    // Aperture +2 % at 32 × 24 px and α = 1e-4: the fixed-N judge needs ≈ 4096 spp for 90 %
    // power at α = 0.01 (validation/calibration/after.md); the sequential judge stops far
    // earlier, and the fixed-N judge on the mean of the same samples still passes there.
    let (layered, j) = judge([32, 24], 1e-4, PassMean::Own);
    let twin = scene(1.02, [32, 24]);
    let (_, failed, images) = run(&j, &layered, &twin, 128, 3);
    let spp = failed.expect("rejected within 2048 spp");
    assert!((128..=1536).contains(&spp), "{spp}");
    let mean: Vec<[f64; 3]> = (0..images[0].len())
        .map(|i| {
            std::array::from_fn(|c| {
                images.iter().map(|m| m[i][c]).sum::<f64>() / images.len() as f64
            })
        })
        .collect();
    let o = JudgeOptions {
        accumulator: Accumulator::F64,
        ..JudgeOptions::new(spp as u32, 1e-4)
    };
    assert!(check_image_with(j.expected(), &mean, &o).passed);
}
