//! The rounding models against the summations they describe (`papers/rounding-model.md`).
//!
//! A renderer's pixel is the sum of `N` f32 samples, divided by `N` and stored as f32. Each sample
//! here is drawn directly from the oracle's single-sample law of its pixel (outcome `k` with
//! probability `p_k`, its colour rounded to f32): for an independent sampler that *is* the law of
//! a camsim sample up to the oracle's own error and the renderer's ray rounding, which the judge
//! allows for anyway, so no render is needed. The same samples are summed four ways (recursive f32,
//! f64, pairwise f32, Kahan f32) and each image judged under its own model.
//!
//! Fast tier (the test): 200 trials per spp at 1..65536 spp on noisy pixels of `oracle_occlusion`,
//! 16 of them up to 64 spp, the same 4 from 256 to 16384 spp (so the global-entry counts compare)
//! and 1 at 65536 spp ([`pixels_at`]), which keeps the samples drawn per level ≤ 2¹⁶ per trial.
//! The table in `validation/calibration/rounding.md` comes from the ignored test
//! (`cargo test --release --lib oracle::accumulator_harness_tests:: -- --ignored --nocapture`).

use crate::oracle::image::{ErrorKind, PixelResult};
use crate::oracle::{
    convert::layered_from_scene,
    image::{ExpectedImage, integrate_image},
};
use crate::oracle::{
    judge::{JudgeOptions, check_image_with},
    rounding::{Accumulator, sum_as},
};
use crate::sampling::rng::{hash_keys, mix64, u64_to_unit_f64};
use crate::scene::Scene;
use rayon::prelude::*;
use statrs::distribution::{Binomial, DiscreteCDF};
use std::path::Path;

/// The summations under test, each with the model that describes it.
const ARMS: [(&str, Accumulator); 4] = [
    ("recursive f32", Accumulator::F32),
    ("f64", Accumulator::F64),
    ("pairwise f32", Accumulator::Pairwise),
    ("Kahan f32", Accumulator::Kahan),
];

/// Up to `count` noisy pixels of `oracle_occlusion` as a `count × 1` oracle image.
fn noisy_pixels(count: usize) -> ExpectedImage {
    let root = env!("CARGO_MANIFEST_DIR");
    let scene = Scene::load(&Path::new(root).join("data/scenes/oracle_occlusion.json")).unwrap();
    let full = integrate_image(&layered_from_scene(&scene).unwrap(), 1e-9);
    let laws: Vec<PixelResult> = (0..full.mean.len())
        .filter(|&i| full.variance_1spp[i].iter().any(|v| *v > 0.0))
        .take(count)
        .map(|i| PixelResult {
            converged: true,
            error_kind: ErrorKind::Bound,
            ..full.pixel_copy(i)
        })
        .collect();
    let n = laws.len() as u32;
    ExpectedImage::from_pixel_laws(n, 1, full.outcomes.clone(), laws, full.tolerance)
}

fn trial(e: &ExpectedImage, spp: u32, seed: u64) -> [Vec<[f64; 3]>; 4] {
    let mut out: [Vec<[f64; 3]>; 4] = Default::default();
    let mut samples: [Vec<f32>; 3] = Default::default();
    for i in 0..e.mean.len() {
        let law = e.pixel_law(i);
        let mut state = hash_keys(seed, &[i as u64, u64::from(spp)]);
        samples.iter_mut().for_each(Vec::clear);
        for _ in 0..spp {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let r = u64_to_unit_f64(mix64(state));
            let (mut k, mut cum) = (0, law.probabilities[0]);
            while r >= cum && k + 1 < law.ids.len() {
                k += 1;
                cum += law.probabilities[k];
            }
            let colour = e.outcomes[law.ids[k] as usize];
            for c in 0..3 {
                samples[c].push(colour[c] as f32);
            }
        }
        let n32 = spp as f32;
        let mean = |f: &dyn Fn(&[f32]) -> f32| -> [f64; 3] {
            std::array::from_fn(|c| f64::from(f(&samples[c]) / n32))
        };
        // The f32 sums, exact in the f64 `sum_as` returns, back in f32.
        let f32_sum = |acc| move |xs: &[f32]| sum_as(acc, xs) as f32;
        out[0].push(mean(&f32_sum(Accumulator::F32)));
        out[1].push(std::array::from_fn(|c| {
            let s: f64 = samples[c].iter().map(|&x| f64::from(x)).sum();
            f64::from((s / f64::from(spp)) as f32)
        }));
        out[2].push(mean(&f32_sum(Accumulator::Pairwise)));
        out[3].push(mean(&f32_sum(Accumulator::Kahan)));
    }
    out
}

/// Per arm: false alarms, and the mean number of global entries (all channels) per trial.
struct Row {
    alarms: [usize; 4],
    entries: [f64; 4],
    /// False alarms of the recursive-f32 sums judged as if f64 (a model that does not match).
    alarms_f64_claimed: usize,
}

fn run(e: &ExpectedImage, spp: u32, trials: u64, alpha: f64) -> Row {
    let per_trial: Vec<([bool; 4], [usize; 4], bool)> = (0..trials)
        .into_par_iter()
        .map(|t| {
            let images = trial(e, spp, hash_keys(0xacc_u64, &[t]));
            let judge = |img: &[[f64; 3]], acc: Accumulator| {
                let o = JudgeOptions {
                    accumulator: acc,
                    pit_seed: Some(t),
                    ..JudgeOptions::new(spp, alpha)
                };
                check_image_with(e, img, &o)
            };
            let mut alarms = [false; 4];
            let mut entries = [0usize; 4];
            for (a, (_, acc)) in ARMS.iter().enumerate() {
                let v = judge(&images[a], *acc);
                alarms[a] = !v.passed;
                entries[a] = v.channels.iter().map(|c| c.dof).sum();
            }
            let wrong = !judge(&images[0], Accumulator::F64).passed;
            (alarms, entries, wrong)
        })
        .collect();
    let mut row = Row {
        alarms: [0; 4],
        entries: [0.0; 4],
        alarms_f64_claimed: 0,
    };
    for (alarms, entries, wrong) in &per_trial {
        for a in 0..4 {
            row.alarms[a] += usize::from(alarms[a]);
            row.entries[a] += entries[a] as f64 / trials as f64;
        }
        row.alarms_f64_claimed += usize::from(*wrong);
    }
    row
}

/// Largest false-alarm count out of `trials` consistent with a rate ≤ `alpha` at level `level`.
fn max_alarms(trials: u64, alpha: f64, level: f64) -> u64 {
    let b = Binomial::new(alpha, trials).unwrap();
    (0..=trials).find(|&k| b.sf(k) < level).unwrap_or(trials)
}

const SPPS: [u32; 9] = [1, 4, 16, 64, 256, 1024, 4096, 16384, 65536];

/// Pixels judged at `spp` in the fast tier.
fn pixels_at(spp: u32) -> usize {
    match spp {
        0..=64 => 16,
        65..=16384 => 4,
        _ => 1,
    }
}

#[test]
fn each_summation_passes_at_the_alpha_rate_under_its_own_model() {
    let (trials, alpha) = (200, 0.05);
    let images: Vec<ExpectedImage> = [16, 4, 1].into_iter().map(noisy_pixels).collect();
    // Šidák over the spp levels and arms.
    let level = 1.0 - (1.0 - 1e-4_f64).powf(1.0 / (SPPS.len() * ARMS.len()) as f64);
    let limit = max_alarms(trials, alpha, level);
    let mut entries_at = std::collections::BTreeMap::new();
    for spp in SPPS {
        let e = images
            .iter()
            .find(|e| e.mean.len() == pixels_at(spp))
            .expect("the oracle has ≥ 16 noisy pixels");
        let r = run(e, spp, trials, alpha);
        println!(
            "{spp:>6} spp ({} px): false alarms {:?} of {trials}, global entries {:?}, recursive f32 judged as f64: {}",
            e.mean.len(),
            r.alarms,
            r.entries,
            r.alarms_f64_claimed
        );
        for (a, (name, _)) in ARMS.iter().enumerate() {
            assert!(
                r.alarms[a] as u64 <= limit,
                "{name} at {spp} spp: {} false alarms of {trials} (at most {limit} at α = {alpha})",
                r.alarms[a]
            );
        }
        entries_at.insert(spp, r);
    }
    // The models with an error below the noise keep their global entries from 256 to 16384 spp.
    for (a, (name, _)) in ARMS.iter().enumerate().skip(1) {
        let (lo, hi) = (entries_at[&256].entries[a], entries_at[&16384].entries[a]);
        assert!(
            (hi - lo).abs() <= 0.05 * lo,
            "{name}: {lo} global entries at 256 spp, {hi} at 16384"
        );
    }
}

#[test]
fn recursive_f32_sums_judged_as_f64_raise_false_alarms_at_high_spp() {
    // Power twin of the above: the f32 drift (systematic, ~N·u) against a model that claims f64.
    let (trials, alpha) = (20, 0.05);
    let e = noisy_pixels(2);
    let r = run(&e, 1 << 18, trials, alpha);
    println!(
        "262144 spp: recursive f32 judged as f64: {} of {trials} rejected; as f32: {}",
        r.alarms_f64_claimed, r.alarms[0]
    );
    assert!(
        r.alarms_f64_claimed as u64 > max_alarms(trials, alpha, 1e-4),
        "{} of {trials}",
        r.alarms_f64_claimed
    );
}

#[test]
#[ignore = "the table of validation/calibration/rounding.md: ~10 min on 2 cores"]
fn rounding_table() {
    let (trials, alpha) = (1000, 0.05);
    let e = noisy_pixels(256);
    println!(
        "{} pixels; {trials} trials per spp; α = {alpha}",
        e.mean.len()
    );
    println!(
        "| spp | recursive f32 | f64 | pairwise f32 | Kahan f32 | entries f32 / f64 / pairwise / Kahan | f32 sums judged as f64 |"
    );
    println!("|---|---|---|---|---|---|---|");
    for spp in SPPS.into_iter().chain([1 << 18]) {
        let r = run(&e, spp, trials, alpha);
        println!(
            "| {spp} | {} | {} | {} | {} | {:.1} / {:.1} / {:.1} / {:.1} | {} |",
            r.alarms[0],
            r.alarms[1],
            r.alarms[2],
            r.alarms[3],
            r.entries[0],
            r.entries[1],
            r.entries[2],
            r.entries[3],
            r.alarms_f64_claimed
        );
    }
}
