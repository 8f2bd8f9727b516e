//! Issue 19's measurement of the rounding model's cost: a correct render of `oracle_occlusion`
//! (seed 4) at 256 and 16384 spp, judged under each accumulator model; prints the global-test
//! entries per channel and the verdict (`papers/rounding-model.md` §3).
//!
//! `cargo run --release --example accumulator_entries`

use camsim::oracle::convert::layered_from_scene;
use camsim::oracle::{
    judge::{JudgeOptions, check_image_with, integrate_resolved},
    rounding::Accumulator,
};
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use std::path::Path;

fn main() -> Result<(), String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/oracle_occlusion.json");
    let scene = Scene::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let layered = layered_from_scene(&scene).map_err(|e| e.to_string())?;
    println!("| spp | accumulator | global entries R/G/B | global p | verdict |");
    println!("|---|---|---|---|---|");
    for spp in [256, 16384] {
        let options = RenderOptions {
            spp: Some(spp),
            seed: Some(4),
            ..RenderOptions::default()
        };
        let rgb: Vec<[f64; 3]> = render(&scene, &options)
            .rgb
            .iter()
            .map(|p| p.map(f64::from))
            .collect();
        let expected = integrate_resolved(&layered, 1e-5, spp).map_err(|e| e.to_string())?;
        for acc in Accumulator::ALL {
            let o = JudgeOptions {
                accumulator: acc,
                ..JudgeOptions::new(spp, 1e-4)
            };
            let v = check_image_with(&expected, &rgb, &o);
            let dof: Vec<String> = v.channels.iter().map(|c| c.dof.to_string()).collect();
            println!(
                "| {spp} | {} | {} | {:.3e} | {} |",
                acc.name(),
                dof.join("/"),
                v.p_value,
                if v.passed { "PASS" } else { "FAIL" }
            );
        }
    }
    Ok(())
}
