//! Wall time of the judge's self-tightening oracle (`integrate_resolved`) with the closed form for
//! static pixels (proven error bounds) against the quadrature alone (estimates), side by side in
//! one run, on the cases of `tests/judge_resolution.rs`: `oracle_occlusion` at 256 and 1024 spp and
//! the stored Mitsuba reference `mitsuba_dof_layers` at 4096 spp, each from starting tolerances
//! 1e-2, 1e-5 and 1e-8. Numbers go to `papers/layered-oracle.md` §4.
//!
//! `cargo run --example oracle_bound_timing` (dev profile, optimised).

use camsim::oracle::judge::integrate_resolved_with;
use camsim::oracle::{convert::layered_from_scene, image::Shortcuts};
use camsim::scene::Scene;
use std::path::Path;
use std::time::Instant;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = [
        ("oracle_occlusion", 256),
        ("oracle_occlusion", 1024),
        ("mitsuba_dof_layers", 4096),
    ];
    println!(
        "| scene | spp | start | closed form: s, tolerance, est. px | quadrature: s, tolerance |"
    );
    println!("|---|---|---|---|---|");
    for (name, spp) in cases {
        let path = root.join(format!("data/scenes/{name}.json"));
        let layered = layered_from_scene(&Scene::load(&path).expect("scene")).expect("layered");
        for start in [1e-2, 1e-5, 1e-8] {
            let run = |shortcuts| {
                let t = Instant::now();
                let e = integrate_resolved_with(&layered, start, spp, shortcuts);
                (t.elapsed().as_secs_f64(), e)
            };
            let (tc, c) = run(Shortcuts::On);
            let (tq, q) = run(Shortcuts::QuadratureOnly);
            let show = |e: &Result<camsim::oracle::image::ExpectedImage, _>| match e {
                Ok(e) => format!("{:.0e}", e.tolerance),
                Err(err) => format!("{err}"),
            };
            let est = c.as_ref().map_or(0, |e| e.estimated_error_pixels);
            println!(
                "| {name} | {spp} | {start:.0e} | {tc:.2}, {}, {est} | {tq:.2}, {} |",
                show(&c),
                show(&q)
            );
        }
    }
    every_layered_scene(root);
}

/// `integrate_image` at 1e-5 on every scene in `data/scenes/` in the exact class, both ways.
fn every_layered_scene(root: &Path) {
    use camsim::oracle::image::integrate_image_with;
    println!("\n| scene | px | closed form s (est. px) | quadrature only s |");
    println!("|---|---|---|---|");
    let mut paths: Vec<_> = std::fs::read_dir(root.join("data/scenes"))
        .expect("data/scenes")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    let (mut total_c, mut total_q) = (0.0, 0.0);
    for path in paths {
        let Ok(scene) = Scene::load(&path) else {
            continue;
        };
        let Ok(layered) = layered_from_scene(&scene) else {
            continue;
        };
        let time = |shortcuts| {
            let t = Instant::now();
            let e = integrate_image_with(&layered, 1e-5, shortcuts);
            (t.elapsed().as_secs_f64(), e.estimated_error_pixels)
        };
        let (tc, est) = time(Shortcuts::On);
        let (tq, _) = time(Shortcuts::QuadratureOnly);
        total_c += tc;
        total_q += tq;
        let [w, h] = layered.camera.resolution_px;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        println!("| {name} | {w}×{h} | {tc:.2} ({est}) | {tq:.2} |");
    }
    println!("| total | | {total_c:.2} | {total_q:.2} |");
}
