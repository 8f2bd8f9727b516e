//! check-image's power on `cycles_motion_triangle`'s twins (a box shutter for the triangle; the
//! motion 10 % longer) with the oblique closed form (`Shortcuts::On`: proven bounds) and without it
//! (`Shortcuts::SweptClosedFormOnly`: the quadrature's estimates, the integration before), side by
//! side in one run: camsim renders of the correct scene at 256 and 1024 spp (seeds 1–4) judged
//! against each twin's oracle, resolved for 1024 spp from 1e-5 (`integrate_resolved_with`; valid
//! for 256 too), at α = 1e-4. Also the correct scene's oracle (false alarms) and each oracle's wall time. Numbers go
//! to `papers/layered-oracle.md` §4, "Oblique motion".
//!
//! `nice -n 19 env RAYON_NUM_THREADS=1 cargo run --example oblique_power` (dev profile, optimised).

use camsim::io::SampleType;
use camsim::oracle::judge::integrate_resolved_with;
use camsim::oracle::{convert::layered_from_scene, image::Shortcuts, judge::check_image};
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use serde_json::{Value, json};
use std::time::Instant;

const ALPHA: f64 = 1e-4;
const SEEDS: u64 = 4;

/// An edit of the scene's JSON.
type Edit<'a> = &'a dyn Fn(&mut Value);

fn scene(edit: Edit<'_>) -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/cycles_motion_triangle.json"
    );
    let mut j: Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("scene")).expect("scene JSON");
    edit(&mut j);
    Scene::from_json_str(&j.to_string()).expect("valid scene")
}

fn main() {
    let twins: [(&str, Edit<'_>); 3] = [
        ("correct", &|_| {}),
        ("box shutter", &|j| {
            j["camera"]["shutter"]["curve"] = json!({"type": "box"});
        }),
        ("motion 10 % longer", &|j| {
            j["objects"][0]["velocity_m_per_s"] = json!([-1.54, 0.55, 0.0]);
        }),
    ];
    let correct = scene(&|_| {});
    let renders = |spp: u32| -> Vec<Vec<[f64; 3]>> {
        (1..=SEEDS)
            .map(|seed| {
                let options = RenderOptions {
                    spp: Some(spp),
                    seed: Some(seed),
                    ..RenderOptions::default()
                };
                let img = render(&correct, &options);
                img.rgb.iter().map(|p| p.map(f64::from)).collect()
            })
            .collect()
    };
    let sets = [(256, renders(256)), (1024, renders(1024))];
    println!(
        "| twin | spp | before: rejected of {SEEDS} (global p) | after: rejected (global p) |"
    );
    println!("|---|---|---|---|");
    let mut times = Vec::new();
    for (name, edit) in &twins {
        let layered = layered_from_scene(&scene(edit)).expect("layered");
        // Resolved for the larger spp, so valid for both.
        let oracles: Vec<_> = [Shortcuts::SweptClosedFormOnly, Shortcuts::On]
            .iter()
            .map(|&shortcuts| {
                let t = Instant::now();
                let e = integrate_resolved_with(&layered, 1e-5, 1024, shortcuts).expect("resolved");
                times.push(format!(
                    "{name} {shortcuts:?}: {:.2} s (τ {:.0e}, {} estimated px)",
                    t.elapsed().as_secs_f64(),
                    e.tolerance,
                    e.estimated_error_pixels
                ));
                e
            })
            .collect();
        for (spp, rgbs) in &sets {
            let cols: Vec<String> = oracles
                .iter()
                .map(|expected| {
                    let verdicts: Vec<_> = rgbs
                        .iter()
                        .map(|rgb| check_image(expected, rgb, *spp, ALPHA, SampleType::F32))
                        .collect();
                    let rejected = verdicts.iter().filter(|v| !v.passed).count();
                    let ps: Vec<String> = verdicts
                        .iter()
                        .map(|v| format!("{:.1e}", v.p_value))
                        .collect();
                    format!("{rejected} ({})", ps.join(", "))
                })
                .collect();
            println!("| {name} | {spp} | {} | {} |", cols[0], cols[1]);
        }
    }
    for t in times {
        println!("{t}");
    }
}
