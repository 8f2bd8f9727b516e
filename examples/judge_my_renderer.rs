//! Judge another renderer's image of a scene against camsim's exact oracle, through the library
//! alone (no camsim binary, no camsim-lab): load the scene, read the image, judge it, print the
//! verdict as JSON. Exit code 0 when the image passes, 1 when it fails, 2 on bad input.
//!
//! ```text
//! cargo run --release --example judge_my_renderer -- SCENE.json IMAGE.exr SPP [ALPHA]
//! ```
//!
//! - `SCENE.json`: a layered scene (docs/scene-format.md; `data/scenes/oracle_*.json`,
//!   `data/scenes/mitsuba_*.json`).
//! - `IMAGE.exr`: your renderer's image of it, R, G, B channels, row 0 at the top (Mitsuba 3
//!   `hdrfilm`, pbrt-v4, Blender and camsim write it so).
//! - `SPP`: its samples per pixel, independent sampling (docs/oracle.md for other samplers).
//! - `ALPHA`: the family-wise false-alarm rate, default 1e-4.
//!
//! Images to try it on: a stored Mitsuba 3.9.1 render (4096 spp; CI runs this one),
//! `data/scenes/mitsuba_dof_layers.json data/mitsuba/mitsuba_dof_layers.exr 4096`, or a camsim
//! render, `camsim render data/scenes/oracle_occlusion.json --out r.exr --spp 256` then
//! `data/scenes/oracle_occlusion.json r.exr 256`.

use camsim::io::{SampleType, read_exr};
use camsim::ops::{ALPHA_RANGE, DEFAULT_ALPHA, DEFAULT_TOLERANCE, check_range, check_spp};
use camsim::{JudgeOptions, Scene, check_image_with, integrate_image, layered_from_scene};
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match judge(&args) {
        Ok(passed) => ExitCode::from(if passed { 0 } else { 1 }),
        Err(message) => {
            eprintln!("judge_my_renderer: {message}");
            eprintln!("usage: judge_my_renderer SCENE.json IMAGE.exr SPP [ALPHA]");
            ExitCode::from(2)
        }
    }
}

/// Judge and print; whether the image passed.
fn judge(args: &[String]) -> Result<bool, String> {
    let [scene, image, spp, rest @ ..] = args else {
        return Err("needs SCENE.json IMAGE.exr SPP".into());
    };
    let spp = spp.parse().map_err(|e| format!("SPP {spp:?}: {e}"))?;
    let spp = check_spp(spp).map_err(|e| e.to_string())?;
    let alpha = match rest {
        [] => DEFAULT_ALPHA,
        [a] => a.parse().map_err(|e| format!("ALPHA {a:?}: {e}"))?,
        _ => return Err("too many arguments".into()),
    };
    let alpha = check_range("alpha", alpha, ALPHA_RANGE).map_err(|e| e.to_string())?;
    let scene = Scene::load(Path::new(scene)).map_err(|e| e.to_string())?;
    let layered = layered_from_scene(&scene).map_err(|e| e.to_string())?;
    let img = read_exr(Path::new(image)).map_err(|e| e.to_string())?;
    let [w, h] = layered.camera.resolution_px;
    if (img.width, img.height) != (w as usize, h as usize) {
        return Err(format!(
            "{image}: {}x{} px, the scene is {w}x{h}",
            img.width, img.height
        ));
    }
    let rgb = img.rgb(["R", "G", "B"]).map_err(|e| e.to_string())?;
    let options = JudgeOptions {
        sample_types: ["R", "G", "B"].map(|c| img.sample_type(c).unwrap_or(SampleType::F32)),
        ..JudgeOptions::new(spp, alpha)
    };
    let expected = integrate_image(&layered, DEFAULT_TOLERANCE);
    let verdict = check_image_with(&expected, &rgb, &options);
    let json = serde_json::to_string_pretty(&verdict).map_err(|e| e.to_string())?;
    println!("{json}");
    Ok(verdict.passed)
}
