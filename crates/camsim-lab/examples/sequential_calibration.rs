//! The sequential judge's measured false-alarm rate and stopping spp (`papers/sequential-judge.md`
//! §6), written to `validation/sequential/{results.json, results.md}`.
//!
//! - **False alarms.** `oracle_polygon_near` at 8 × 6 px rendered by camsim's `independent`
//!   sampler in passes of 16 spp, each a fresh seed (`PassMean::Own`), up to 64 passes (1024 spp);
//!   a sequence is a false alarm when the e-value ever reaches `1/α` (α = 0.05, 0.01, the same
//!   sequences); the rate with its Clopper–Pearson 95 % interval.
//! - **Stopping spp.** The twins of `validation/calibration/after.md` (aperture +2 %, focus +3 %,
//!   blade rotation +5° on `oracle_polygon_near`; a triangle shutter for a box on
//!   `oracle_motion_box`, 24 × 16 px; full size) in passes of 16 spp up to 2048 spp, α = 0.01: the median and
//!   90th percentile of the spp at rejection, beside the fixed-N judge's 90 %-power spp measured on
//!   a 2× ladder in the same run (and the calibration table's 4× ladder).
//!
//! `cargo run --release -p camsim-lab --example sequential_calibration -- [SEQUENCES] [TWIN_SEQUENCES]
//! [FIXED_TRIALS]` (defaults 1000, 100, 30); `RAYON_NUM_THREADS` sets the threads.

use camsim::image::SamplerKind;
use camsim::io::{SampleType, write_bytes_atomic};
use camsim::ops::{JudgedImage, SequentialCheck, SequentialJudge};
use camsim::oracle::judge::{JudgeOptions, check_image_with, integrate_resolved};
use camsim::oracle::sequential::{PassMean, Status};
use camsim::oracle::{
    convert::layered_from_scene, image::ExpectedImage, layered::LayeredScene, rounding::Accumulator,
};
use camsim::render::{RenderOptions, render};
use camsim::sampling::rng::hash_keys;
use camsim::scene::Scene;
use camsim_lab::validate::calibration::clopper_pearson;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Value, json};
use std::path::Path;

const PASS_SPP: u32 = 16;
const NULL_PASSES: u32 = 64;
const TWIN_PASSES: u32 = 128;
/// The false-alarm scene's resolution: small, so that 1000 sequences of 64 passes fit a few
/// CPU-minutes.
const NULL_RESOLUTION: [u32; 2] = [8, 6];
const ALPHAS: [f64; 2] = [0.05, 0.01];
const POWER_ALPHA: f64 = 0.01;
const LADDER: [u32; 9] = [16, 32, 64, 128, 256, 512, 1024, 2048, 4096];

#[derive(Serialize)]
struct RateRow {
    alpha: f64,
    sequences: u32,
    max_passes: u32,
    rejections: u32,
    rate: f64,
    interval: (f64, f64),
}

#[derive(Serialize)]
struct TwinRow {
    twin: &'static str,
    scene: &'static str,
    sequences: u32,
    rejected: u32,
    median_spp: Option<u32>,
    p90_spp: Option<u32>,
    passed_early: u32,
    fixed_power: Vec<(u32, f64)>,
    fixed_90_spp: Option<u32>,
    calibration_table_90_spp: Option<u32>,
}

fn scene_json(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../data/scenes/{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn scene_of(j: &Value) -> Scene {
    Scene::from_json_str(&j.to_string()).unwrap()
}

fn layered(j: &Value) -> LayeredScene {
    layered_from_scene(&scene_of(j)).unwrap()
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

fn judged<'a>(scene: &LayeredScene, rgb: &'a [[f64; 3]]) -> JudgedImage<'a> {
    let [width, height] = scene.camera.resolution_px;
    JudgedImage {
        width,
        height,
        rgb,
        sample_types: [SampleType::F32; 3],
        accumulator: Some(Accumulator::F64.name()),
    }
}

/// Run one sequence of up to `passes` passes; the log10 e-value after each pass, and the status
/// trail (stopped at the first fail).
fn sequence(
    judge: &SequentialJudge,
    layered: &LayeredScene,
    scene: &Scene,
    passes: u32,
    key: &[u64],
) -> (Vec<f64>, Option<u32>, Option<u32>) {
    let mut j = judge.clone();
    let mut trail = Vec::new();
    let (mut failed, mut passed) = (None, None);
    for pass in 0..passes {
        let mut k = key.to_vec();
        k.push(u64::from(pass));
        let rgb = render_rgb(scene, PASS_SPP, hash_keys(0x5345_5155, &k));
        let v = j.update(&judged(layered, &rgb), PASS_SPP).unwrap();
        trail.push(v.log10_e);
        let spp = u32::try_from(v.spp).unwrap();
        if v.status == Status::Pass && passed.is_none() {
            passed = Some(spp);
        }
        if v.status == Status::Fail {
            failed = Some(spp);
            break;
        }
    }
    (trail, failed, passed)
}

fn percentile(sorted: &[u32], total: usize, q: f64) -> Option<u32> {
    // Sequences never rejected count as +∞ (above every finite stopping spp).
    let rank = ((q * total as f64).ceil() as usize).max(1);
    sorted.get(rank - 1).copied()
}

fn fixed_power(expected: &ExpectedImage, scene: &Scene, trials: u32, tag: u64) -> Vec<(u32, f64)> {
    let mut out = Vec::new();
    for spp in LADDER {
        let hits = (0..trials)
            .into_par_iter()
            .filter(|&t| {
                let rgb = render_rgb(
                    scene,
                    spp,
                    hash_keys(0x4649_5845, &[tag, spp.into(), t.into()]),
                );
                let o = JudgeOptions {
                    accumulator: Accumulator::F64,
                    ..JudgeOptions::new(spp, POWER_ALPHA)
                };
                !check_image_with(expected, &rgb, &o).passed
            })
            .count();
        let power = hits as f64 / f64::from(trials);
        out.push((spp, power));
        eprintln!("fixed {tag} {spp} spp: {power:.2}");
        if power >= 0.9 {
            break;
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sequences: u32 = args.get(1).map_or(1000, |a| a.parse().unwrap());
    let twin_sequences: u32 = args.get(2).map_or(100, |a| a.parse().unwrap());
    let fixed_trials: u32 = args.get(3).map_or(30, |a| a.parse().unwrap());
    let t_start = std::time::Instant::now();
    let request = SequentialCheck {
        alpha: POWER_ALPHA,
        pass_mean: PassMean::Own,
        ..SequentialCheck::default()
    };
    let polygon_json = scene_json("oracle_polygon_near");
    let motion_json = scene_json("oracle_motion_box");
    let polygon = layered(&polygon_json);
    let motion = layered(&motion_json);
    let polygon_judge = SequentialJudge::new(&polygon, &request, None).unwrap();
    let motion_judge = SequentialJudge::new(&motion, &request, None).unwrap();

    let mut null_json = polygon_json.clone();
    null_json["camera"]["resolution_px"] = json!(NULL_RESOLUTION);
    let null_layered = layered(&null_json);
    let null_judge = SequentialJudge::new(&null_layered, &request, None).unwrap();
    let null_scene = scene_of(&null_json);
    let t0 = std::time::Instant::now();
    let nulls: Vec<(f64, Option<u32>)> = (0..sequences)
        .into_par_iter()
        .map(|t| {
            let (trail, _, passed) = sequence(
                &null_judge,
                &null_layered,
                &null_scene,
                NULL_PASSES,
                &[1, t.into()],
            );
            (trail.into_iter().fold(f64::NEG_INFINITY, f64::max), passed)
        })
        .collect();
    let maxima: Vec<f64> = nulls.iter().map(|n| n.0).collect();
    let mut null_pass: Vec<u32> = nulls.iter().filter_map(|n| n.1).collect();
    null_pass.sort_unstable();
    let null_pass_median = percentile(&null_pass, nulls.len(), 0.5);
    eprintln!("false alarms: {:.1} s", t0.elapsed().as_secs_f64());
    let rates: Vec<RateRow> = ALPHAS
        .iter()
        .map(|&alpha| {
            let rejections = maxima.iter().filter(|m| **m >= -alpha.log10()).count() as u32;
            RateRow {
                alpha,
                sequences,
                max_passes: NULL_PASSES,
                rejections,
                rate: f64::from(rejections) / f64::from(sequences),
                interval: clopper_pearson(rejections, sequences, 0.05),
            }
        })
        .collect();
    let null_max = maxima.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v));

    let edit = |j: &Value, f: &dyn Fn(&mut Value)| {
        let mut j = j.clone();
        f(&mut j);
        j
    };
    let cam = &polygon_json["camera"];
    let f_number = cam["f_number"].as_f64().unwrap();
    let focus = cam["focus_distance_m"].as_f64().unwrap();
    let rotation = cam["aperture"]["rotation_deg"].as_f64().unwrap();
    type Twin<'a> = (&'static str, &'static str, Value, Option<u32>);
    let twins: Vec<Twin<'_>> = vec![
        (
            "aperture +2%",
            "oracle_polygon_near",
            edit(&polygon_json, &|j| {
                j["camera"]["f_number"] = json!(f_number / 1.02)
            }),
            Some(4096),
        ),
        (
            "focus +3%",
            "oracle_polygon_near",
            edit(&polygon_json, &|j| {
                j["camera"]["focus_distance_m"] = json!(focus * 1.03);
            }),
            Some(256),
        ),
        (
            "blade rotation +5°",
            "oracle_polygon_near",
            edit(&polygon_json, &|j| {
                j["camera"]["aperture"]["rotation_deg"] = json!(rotation + 5.0);
            }),
            None,
        ),
        (
            "triangle shutter for box",
            "oracle_motion_box",
            edit(&motion_json, &|j| {
                j["camera"]["shutter"]["curve"] = json!({"type": "triangle"});
            }),
            None,
        ),
    ];
    let polygon_expected = integrate_resolved(&polygon, 1e-5, 4096).unwrap();
    let motion_expected = integrate_resolved(&motion, 1e-5, 4096).unwrap();
    let mut rows = Vec::new();
    for (i, (twin, scene_name, json, table)) in twins.into_iter().enumerate() {
        let (judge, layered, expected) = if scene_name == "oracle_motion_box" {
            (&motion_judge, &motion, &motion_expected)
        } else {
            (&polygon_judge, &polygon, &polygon_expected)
        };
        let scene = scene_of(&json);
        let t0 = std::time::Instant::now();
        let outcomes: Vec<(Option<u32>, Option<u32>)> = (0..twin_sequences)
            .into_par_iter()
            .map(|t| {
                let (_, failed, passed) = sequence(
                    judge,
                    layered,
                    &scene,
                    TWIN_PASSES,
                    &[2, i as u64, t.into()],
                );
                (failed, passed)
            })
            .collect();
        let mut stops: Vec<u32> = outcomes.iter().filter_map(|o| o.0).collect();
        stops.sort_unstable();
        let total = outcomes.len();
        let fixed = fixed_power(expected, &scene, fixed_trials, i as u64);
        let fixed_90 = fixed.iter().find(|(_, p)| *p >= 0.9).map(|(s, _)| *s);
        eprintln!("{twin}: {:.1} s", t0.elapsed().as_secs_f64());
        rows.push(TwinRow {
            twin,
            scene: scene_name,
            sequences: twin_sequences,
            rejected: stops.len() as u32,
            median_spp: percentile(&stops, total, 0.5),
            p90_spp: percentile(&stops, total, 0.9),
            passed_early: outcomes
                .iter()
                .filter(|o| o.1.is_some_and(|p| o.0.is_none_or(|f| p < f)))
                .count() as u32,
            fixed_power: fixed,
            fixed_90_spp: fixed_90,
            calibration_table_90_spp: table,
        });
    }
    let command = format!(
        "RAYON_NUM_THREADS=1 nice -n 19 cargo run --release -p camsim-lab --example sequential_calibration -- {sequences} {twin_sequences} {fixed_trials}"
    );
    let seconds = t_start.elapsed().as_secs_f64();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/sequential");
    camsim::io::create_dir_all(&dir).unwrap();
    let json = json!({
        "command": command, "seconds": seconds, "threads": rayon::current_num_threads(),
        "pass_spp": PASS_SPP, "null_max_log10_e": null_max, "null_pass_median_spp": null_pass_median, "false_alarms": rates, "twins": rows,
    });
    write_bytes_atomic(
        &dir.join("results.json"),
        serde_json::to_string_pretty(&json).unwrap().as_bytes(),
    )
    .unwrap();
    write_bytes_atomic(
        &dir.join("results.md"),
        markdown(
            &command,
            seconds,
            (null_max, null_pass_median),
            &rates,
            &rows,
        )
        .as_bytes(),
    )
    .unwrap();
}

fn spp_cell(s: Option<u32>, censor: u32) -> String {
    s.map_or(format!("> {censor}"), |s| s.to_string())
}

fn markdown(
    command: &str,
    seconds: f64,
    (null_max, null_pass): (f64, Option<u32>),
    rates: &[RateRow],
    rows: &[TwinRow],
) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Sequential judge: false alarms and stopping spp (`papers/sequential-judge.md` §6)\n\n\
         Produced by `{command}` in {seconds:.0} s on {} thread(s). camsim `independent` sampler, \
         passes of {PASS_SPP} spp, each a fresh seed (`pass_mean own`), f32 pixels, f64 \
         accumulation; oracle resolved for 65536 spp.\n\n\
         ## False alarms (`oracle_polygon_near` at 8 × 6 px, correct renders)\n\n\
         A sequence is a false alarm when its e-value reaches 1/α at any of its {NULL_PASSES} \
         passes. Largest log₁₀ e-value over every pass of every sequence: {null_max:.2}. Median \
         spp at which a correct sequence first says *pass* (every direction's one-step change \
         (`PASS_DIRECTIONS`: aperture, focus; blade rotation does not gate) found with 90 % probability, α = {POWER_ALPHA}, \
         on this 8 × 6 px image): {}.\n\n\
         | α | sequences | passes (spp) | rejections | rate | 95 % CI |\n|---|---|---|---|---|---|",
        rayon::current_num_threads(),
        spp_cell(null_pass, NULL_PASSES * PASS_SPP)
    );
    for r in rates {
        let _ = writeln!(
            s,
            "| {} | {} | {} ({}) | {} | {:.4} | [{:.4}, {:.4}] |",
            r.alpha,
            r.sequences,
            r.max_passes,
            r.max_passes * PASS_SPP,
            r.rejections,
            r.rate,
            r.interval.0,
            r.interval.1
        );
    }
    let _ = writeln!(
        s,
        "\n## Stopping spp of the twins at α = {POWER_ALPHA}\n\n\
         Sequences of up to {TWIN_PASSES} passes ({} spp); a sequence not rejected by then counts \
         as above it. *Fixed N, 90 %*: the smallest rung of the 2× ladder where the fixed-N judge \
         (`check-image`, same α) rejects ≥ 90 % of renders, measured here; *table*: the 4× ladder \
         of `validation/calibration/after.md`. *ratio*: fixed-N 90 % spp over the sequential 90th \
         percentile. *passed first*: sequences whose verdict said *pass* before it failed (a \
         twin of one step or more should rarely pass: the pass rule's stated power is 90 % at \
         one step).\n\n\
         | twin | scene | rejected | median spp | 90th pct spp | passed first | fixed N, 90 % (this run) | fixed-N power ladder | table | ratio |\n\
         |---|---|---|---|---|---|---|---|---|---|",
        TWIN_PASSES * PASS_SPP
    );
    for r in rows {
        let ladder: Vec<String> = r
            .fixed_power
            .iter()
            .map(|(n, p)| format!("{n}: {p:.2}"))
            .collect();
        let ratio = match (r.fixed_90_spp, r.p90_spp) {
            (Some(f), Some(p)) => format!("{:.1}×", f64::from(f) / f64::from(p)),
            (None, Some(_)) => format!(
                "> {:.1}×",
                f64::from(*LADDER.last().unwrap()) / f64::from(r.p90_spp.unwrap())
            ),
            _ => "—".into(),
        };
        let _ = writeln!(
            s,
            "| {} | `{}` | {}/{} | {} | {} | {} | {} | {} | {} | {} |",
            r.twin,
            r.scene,
            r.rejected,
            r.sequences,
            spp_cell(r.median_spp, TWIN_PASSES * PASS_SPP),
            spp_cell(r.p90_spp, TWIN_PASSES * PASS_SPP),
            r.passed_early,
            spp_cell(r.fixed_90_spp, *LADDER.last().unwrap()),
            ladder.join(", "),
            r.calibration_table_90_spp
                .map_or("—".into(), |t| t.to_string()),
            ratio
        );
    }
    s
}
