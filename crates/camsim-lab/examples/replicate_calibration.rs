//! The replicate judge's measured false-alarm rate and power (`papers/replicate-judge.md` §5),
//! written to `validation/replicates/{calibration.json, calibration.md}`.
//!
//! - **False alarms.** `oracle_polygon_near` at 8 × 6 px rendered by camsim's `sobol` and
//!   `stratified` samplers: per trial 16 replicates at N spp (fresh seeds), judged at K = 4, 8, 16
//!   (the first K of them) and α = 0.05, 0.01; the rate with its Clopper–Pearson 95 % interval.
//! - **Power.** Twins rendered with `sobol`: aperture +2 %, focus +3 %, blade rotation +5°
//!   (`oracle_polygon_near`) and a triangle shutter where the scene asks for a box
//!   (`oracle_motion_box`, 8 × 6 px), judged at α = 0.01 by the replicate judge and by the
//!   single-image judge on the mean of the same K replicates (K·N spp).
//!
//! `cargo run --release -p camsim-lab --example replicate_calibration -- [TRIALS] [POWER_TRIALS] [SPP,SPP,...]
//! [WxH] [STEM]` (defaults 1000, 100, 4,16,64,256,1024,4096, 8x6, calibration: writes
//! `validation/replicates/STEM.{json,md}`); `RAYON_NUM_THREADS` sets the threads.

use camsim::image::SamplerKind;
use camsim::io::{SampleType, write_bytes_atomic};
use camsim::oracle::judge::{JudgeOptions, check_image};
use camsim::oracle::{
    convert::layered_from_scene,
    image::{ExpectedImage, integrate_image},
    replicates::{Direction, camera_directions, check_replicates},
};
use camsim::render::{RenderOptions, render};
use camsim::sampling::rng::hash_keys;
use camsim::scene::Scene;
use camsim_lab::validate::calibration::clopper_pearson;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Value, json};
use std::path::Path;

const KS: [usize; 3] = [4, 8, 16];
const ALPHAS: [f64; 2] = [0.05, 0.01];
const POWER_ALPHA: f64 = 0.01;

#[derive(Serialize)]
struct RateRow {
    sampler: &'static str,
    spp: u32,
    replicates: usize,
    alpha: f64,
    trials: u32,
    rejections: u32,
    entry_rejections: u32,
    direction_rejections: u32,
    interval: (f64, f64),
}

#[derive(Serialize)]
struct PowerRow {
    twin: &'static str,
    spp: u32,
    replicates: usize,
    trials: u32,
    replicate_rejections: u32,
    single_image_rejections: u32,
}

struct Oracle {
    scene: Value,
    expected: ExpectedImage,
    directions: Vec<Direction>,
}

fn scene_json(name: &str, resolution: [u32; 2]) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../data/scenes/{name}.json"));
    let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    j["camera"]["resolution_px"] = json!(resolution);
    j
}

fn oracle(name: &str, resolution: [u32; 2]) -> Oracle {
    let scene = scene_json(name, resolution);
    let layered = layered_from_scene(&Scene::from_json_str(&scene.to_string()).unwrap()).unwrap();
    let expected = integrate_image(&layered, 1e-5);
    let directions = camera_directions(&layered, &expected, 1e-4);
    Oracle {
        scene,
        expected,
        directions,
    }
}

fn render_rgb(scene: &Scene, spp: u32, seed: u64, sampler: SamplerKind) -> Vec<[f64; 3]> {
    let o = RenderOptions {
        spp: Some(spp),
        seed: Some(seed),
        sampler: Some(sampler),
        threads: Some(1),
        ..RenderOptions::default()
    };
    render(scene, &o)
        .rgb
        .iter()
        .map(|p| p.map(f64::from))
        .collect()
}

fn mean_image(reps: &[Vec<[f64; 3]>]) -> Vec<[f64; 3]> {
    let k = reps.len() as f64;
    (0..reps[0].len())
        .map(|i| std::array::from_fn(|c| reps.iter().map(|r| r[i][c]).sum::<f64>() / k))
        .collect()
}

/// (any, entry, direction) rejection of the first K replicates at each α, K.
fn judge_all(o: &Oracle, reps: &[Vec<[f64; 3]>], spp: u32) -> Vec<[bool; 3]> {
    let mut out = Vec::new();
    for k in KS {
        for alpha in ALPHAS {
            let v = check_replicates(
                &o.expected,
                &o.directions,
                &reps[..k],
                &JudgeOptions::new(spp, alpha),
            )
            .unwrap();
            out.push([
                !v.passed,
                v.failing_entries > 0,
                v.direction_p < v.direction_level,
            ]);
        }
    }
    out
}

fn edited(o: &Oracle, edit: impl Fn(&mut Value)) -> Scene {
    let mut j = o.scene.clone();
    edit(&mut j);
    Scene::from_json_str(&j.to_string()).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let trials: u32 = args.get(1).map_or(1000, |a| a.parse().unwrap());
    let power_trials: u32 = args.get(2).map_or(100, |a| a.parse().unwrap());
    let spps: Vec<u32> = args.get(3).map_or(vec![4, 16, 64, 256, 1024, 4096], |a| {
        a.split(',').map(|s| s.parse().unwrap()).collect()
    });
    let resolution: [u32; 2] = args.get(4).map_or([8, 6], |a| {
        let v: Vec<u32> = a.split('x').map(|s| s.parse().unwrap()).collect();
        [v[0], v[1]]
    });
    let stem = args.get(5).map_or("calibration", String::as_str);
    let t_start = std::time::Instant::now();
    let polygon = oracle("oracle_polygon_near", resolution);
    let motion = oracle("oracle_motion_box", resolution);
    let mut rates = Vec::new();
    for (sampler, name) in [
        (SamplerKind::Sobol, "sobol"),
        (SamplerKind::Stratified, "stratified"),
    ] {
        let scene = edited(&polygon, |_| {});
        for &spp in &spps {
            let t0 = std::time::Instant::now();
            let flags: Vec<Vec<[bool; 3]>> = (0..trials)
                .into_par_iter()
                .map(|t| {
                    let reps: Vec<Vec<[f64; 3]>> = (0..16u64)
                        .map(|k| {
                            let seed =
                                hash_keys(0x5245_504c, &[sampler as u64, spp.into(), t.into(), k]);
                            render_rgb(&scene, spp, seed, sampler)
                        })
                        .collect();
                    judge_all(&polygon, &reps, spp)
                })
                .collect();
            let mut i = 0;
            for k in KS {
                for alpha in ALPHAS {
                    let count = |j: usize| flags.iter().filter(|f| f[i][j]).count() as u32;
                    let rejections = count(0);
                    rates.push(RateRow {
                        sampler: name,
                        spp,
                        replicates: k,
                        alpha,
                        trials,
                        rejections,
                        entry_rejections: count(1),
                        direction_rejections: count(2),
                        interval: clopper_pearson(rejections, trials, 0.05),
                    });
                    i += 1;
                }
            }
            eprintln!("{name} {spp} spp: {:.1} s", t0.elapsed().as_secs_f64());
        }
    }
    let f_number = polygon.scene["camera"]["f_number"].as_f64().unwrap();
    let focus = polygon.scene["camera"]["focus_distance_m"]
        .as_f64()
        .unwrap();
    let rotation = polygon.scene["camera"]["aperture"]["rotation_deg"]
        .as_f64()
        .unwrap();
    let twins: Vec<(&str, &Oracle, Scene)> = vec![
        (
            "aperture +2%",
            &polygon,
            edited(&polygon, |j| {
                j["camera"]["f_number"] = json!(f_number / 1.02)
            }),
        ),
        (
            "focus +3%",
            &polygon,
            edited(&polygon, |j| {
                j["camera"]["focus_distance_m"] = json!(focus * 1.03);
            }),
        ),
        (
            "blade rotation +5°",
            &polygon,
            edited(&polygon, |j| {
                j["camera"]["aperture"]["rotation_deg"] = json!(rotation + 5.0);
            }),
        ),
        (
            "triangle shutter for box",
            &motion,
            edited(&motion, |j| {
                j["camera"]["shutter"]["curve"] = json!({"type": "triangle"});
            }),
        ),
    ];
    let mut power = Vec::new();
    for (twin, o, scene) in &twins {
        for &spp in spps.iter().filter(|&&n| n <= 1024) {
            let flags: Vec<Vec<[bool; 2]>> = (0..power_trials)
                .into_par_iter()
                .map(|t| {
                    let reps: Vec<Vec<[f64; 3]>> = (0..16u64)
                        .map(|k| {
                            let seed = hash_keys(0x5457_494e, &[spp.into(), t.into(), k]);
                            render_rgb(scene, spp, seed, SamplerKind::Sobol)
                        })
                        .collect();
                    KS.iter()
                        .map(|&k| {
                            let v = check_replicates(
                                &o.expected,
                                &o.directions,
                                &reps[..k],
                                &JudgeOptions::new(spp, POWER_ALPHA),
                            )
                            .unwrap();
                            let single = check_image(
                                &o.expected,
                                &mean_image(&reps[..k]),
                                spp * k as u32,
                                POWER_ALPHA,
                                SampleType::F32,
                            );
                            [!v.passed, !single.passed]
                        })
                        .collect()
                })
                .collect();
            for (i, k) in KS.into_iter().enumerate() {
                power.push(PowerRow {
                    twin,
                    spp,
                    replicates: k,
                    trials: power_trials,
                    replicate_rejections: flags.iter().filter(|f| f[i][0]).count() as u32,
                    single_image_rejections: flags.iter().filter(|f| f[i][1]).count() as u32,
                });
            }
            eprintln!("{twin} {spp} spp done");
        }
    }
    let command = format!(
        "cargo run --release -p camsim-lab --example replicate_calibration -- {trials} {power_trials} {} {}x{} {stem}",
        spps.iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(","),
        resolution[0],
        resolution[1]
    );
    let seconds = t_start.elapsed().as_secs_f64();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/replicates");
    camsim::io::create_dir_all(&dir).unwrap();
    let json = json!({"command": command, "seconds": seconds, "threads": rayon::current_num_threads(), "directions": polygon.directions.iter().map(|d| d.name.clone()).collect::<Vec<_>>(), "rates": rates, "power": power});
    write_bytes_atomic(
        &dir.join(format!("{stem}.json")),
        serde_json::to_string_pretty(&json).unwrap().as_bytes(),
    )
    .unwrap();
    write_bytes_atomic(
        &dir.join(format!("{stem}.md")),
        markdown(&command, resolution, seconds, &rates, &power).as_bytes(),
    )
    .unwrap();
}

fn markdown(
    command: &str,
    resolution: [u32; 2],
    seconds: f64,
    rates: &[RateRow],
    power: &[PowerRow],
) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Replicate judge: false alarms and power (`papers/replicate-judge.md` §5)\n\n\
         Produced by `{command}` in {seconds:.0} s on {} thread(s).\n\n\
         Scene `oracle_polygon_near` (motion twin: `oracle_motion_box`) at {}×{} px, oracle \
         tolerance 1e-5, directions at 1e-4. A rejection is the verdict failing; *entry* and \
         *direction* count the two parts separately (a trial may count in both).\n\n\
         ## False alarms (correct renders)\n\n\
         | sampler | N spp | K | α | trials | rejections | rate | 95 % CI | entry | direction |\n\
         |---|---|---|---|---|---|---|---|---|---|",
        rayon::current_num_threads(),
        resolution[0],
        resolution[1]
    );
    for r in rates {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.4} | [{:.4}, {:.4}] | {} | {} |",
            r.sampler,
            r.spp,
            r.replicates,
            r.alpha,
            r.trials,
            r.rejections,
            f64::from(r.rejections) / f64::from(r.trials),
            r.interval.0,
            r.interval.1,
            r.entry_rejections,
            r.direction_rejections
        );
    }
    let _ = writeln!(
        s,
        "\n## Power at α = {POWER_ALPHA} (`sobol` twins)\n\n\
         The single-image judge sees the mean of the same K replicates as one K·N-spp image.\n\n\
         | twin | N spp | K | trials | replicate judge | single-image judge (K·N spp) |\n\
         |---|---|---|---|---|---|"
    );
    for p in power {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.2} | {:.2} |",
            p.twin,
            p.spp,
            p.replicates,
            p.trials,
            f64::from(p.replicate_rejections) / f64::from(p.trials),
            f64::from(p.single_image_rejections) / f64::from(p.trials)
        );
    }
    s
}
