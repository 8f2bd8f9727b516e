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

use camsim::io::ACCUMULATOR_ATTRIBUTE;
use camsim::io::{SampleType, read_exr};
use camsim::ops::{CheckImage, JudgedImage};
use camsim::{Scene, layered_from_scene};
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
    let mut request = CheckImage::new(spp.parse().map_err(|e| format!("SPP {spp:?}: {e}"))?);
    // The CoC fit (about 20 more oracle evaluations) is left to `camsim check-image`.
    request.fit = false;
    match rest {
        [] => {}
        [a] => request.alpha = a.parse().map_err(|e| format!("ALPHA {a:?}: {e}"))?,
        _ => return Err("too many arguments".into()),
    }
    let scene = Scene::load(Path::new(scene)).map_err(|e| e.to_string())?;
    let layered = layered_from_scene(&scene).map_err(|e| e.to_string())?;
    let img = read_exr(Path::new(image)).map_err(|e| e.to_string())?;
    let rgb = img.rgb(["R", "G", "B"]).map_err(|e| e.to_string())?;
    let image = JudgedImage {
        width: img.width as u32,
        height: img.height as u32,
        rgb: &rgb,
        sample_types: ["R", "G", "B"].map(|c| img.sample_type(c).unwrap_or(SampleType::F32)),
        accumulator: img
            .text_attributes
            .get(ACCUMULATOR_ATTRIBUTE)
            .map(String::as_str),
    };
    // The library checks every field (spp, alpha, the image's size) and names the bad one.
    let checked = request
        .check(&layered, &image, None)
        .map_err(|e| e.to_string())?;
    let json = serde_json::to_string_pretty(&checked.result).map_err(|e| e.to_string())?;
    println!("{json}");
    Ok(checked.result.verdict.passed)
}
