//! Wall time of the oracle on the moving scenes of `data/scenes/`, side by side in one run: with
//! the closed form of folded moving pixels (proven bounds, `Shortcuts::On`) and without it
//! (their quadrature, estimates: `Shortcuts::StaticClosedFormOnly`, the integration before).
//! Per scene: `integrate_image` at 1e-5, and the judge's self-tightening `integrate_resolved`
//! for 256 spp from 1e-5, with the pixels by error kind. Numbers go to
//! `papers/layered-oracle.md` §4, "Moving pixels in closed form".
//!
//! `nice -n 19 env RAYON_NUM_THREADS=1 cargo run --example motion_bound_timing` (dev profile,
//! optimised); `CAMSIM_SCENES=a,b` limits it to those scenes; `CAMSIM_BEFORE=folded` takes
//! `Shortcuts::FoldedClosedFormOnly` as "before" (the integration before the swept closed form
//! of pixels with layers moving along `x` at their own speeds); `CAMSIM_BEFORE=swept` takes
//! `Shortcuts::SweptClosedFormOnly` (the integration before the oblique closed form).

use camsim::oracle::judge::integrate_resolved_with;
use camsim::oracle::{
    convert::layered_from_scene,
    image::{ErrorKind, ExpectedImage, Shortcuts, integrate_image_with},
};
use camsim::scene::Scene;
use glam::DVec2;
use std::path::Path;
use std::time::Instant;

fn kinds(e: &ExpectedImage) -> String {
    let count = |k| e.error_kinds.iter().filter(|&&x| x == k).count();
    format!(
        "{}/{}/{}",
        count(ErrorKind::Bound),
        count(ErrorKind::MotionBound),
        count(ErrorKind::Estimate)
    )
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths: Vec<_> = std::fs::read_dir(root.join("data/scenes"))
        .expect("data/scenes")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    println!(
        "| scene | px | image 1e-5: after s (bound/motion/est. px) | before s | resolved 256 spp: after s, τ | before s, τ |"
    );
    println!("|---|---|---|---|---|---|");
    let mut totals = [0.0; 4];
    // `CAMSIM_SCENES=a,b`: only those scenes (names without `.json`).
    let only = std::env::var("CAMSIM_SCENES").ok();
    for path in paths {
        let Ok(scene) = Scene::load(&path) else {
            continue;
        };
        let Ok(layered) = layered_from_scene(&scene) else {
            continue;
        };
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if only
            .as_ref()
            .is_some_and(|o| !o.split(',').any(|n| n == name))
        {
            continue;
        }
        let moving = layered.camera.time.is_some()
            && layered
                .layers
                .iter()
                .any(|l| l.velocity_m_per_s != DVec2::ZERO);
        if !moving {
            continue;
        }
        let image = |s| {
            let t = Instant::now();
            let e = integrate_image_with(&layered, 1e-5, s);
            (t.elapsed().as_secs_f64(), e)
        };
        let resolved = |s| {
            let t = Instant::now();
            let e = integrate_resolved_with(&layered, 1e-5, 256, s);
            let tol = e
                .as_ref()
                .map_or_else(|err| err.to_string(), |e| format!("{:.0e}", e.tolerance));
            (t.elapsed().as_secs_f64(), tol)
        };
        let before = match std::env::var("CAMSIM_BEFORE").as_deref() {
            Ok("folded") => Shortcuts::FoldedClosedFormOnly,
            Ok("swept") => Shortcuts::SweptClosedFormOnly,
            _ => Shortcuts::StaticClosedFormOnly,
        };
        let (ta, ea) = image(Shortcuts::On);
        let (tb, eb) = image(before);
        let (ra, tola) = resolved(Shortcuts::On);
        let (rb, tolb) = resolved(before);
        for (t, v) in totals.iter_mut().zip([ta, tb, ra, rb]) {
            *t += v;
        }
        let [w, h] = layered.camera.resolution_px;
        println!(
            "| {name} | {w}×{h} | {ta:.2} ({}) | {tb:.2} ({}) | {ra:.2}, {tola} | {rb:.2}, {tolb} |",
            kinds(&ea),
            kinds(&eb)
        );
    }
    println!(
        "| total | | {:.2} | {:.2} | {:.2} | {:.2} |",
        totals[0], totals[1], totals[2], totals[3]
    );
}
