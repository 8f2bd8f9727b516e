//! Oracle group: camsim's renderer judged by check-image against the exact layered-scene oracle,
//! with the power twin (aperture 5% too large) that the same judge must reject, and the stored
//! Mitsuba 3 reference judged by the oracle. Scene files are read from `data/scenes/` under the
//! data root.

use super::reference::MANIFEST;
use super::{CheckKind, Outcome, Planned, case_seed};
use camsim::optics::ThinLens;
use camsim::oracle::{convert::layered_from_scene, image::integrate_image};
use camsim::oracle::{
    judge::{JudgeOptions, Verdict, check_image_with},
    rounding::Accumulator,
};
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use std::path::Path;

const SCENES: [&str; 5] = [
    "oracle_circle_far",
    "oracle_polygon_near",
    "oracle_occlusion",
    "oracle_squeeze",
    "oracle_motion_box",
];
const SPP: u32 = 128;
/// A 5% aperture error needs more samples than a correct render to be resolved.
const TWIN_SPP: u32 = 1024;
const TOLERANCE: f64 = 1e-4;

fn load(root: &Path, name: &str) -> Result<Scene, String> {
    Scene::load(&root.join(format!("data/scenes/{name}.json"))).map_err(|e| e.to_string())
}

fn render_rgb(scene: &Scene, spp: u32, seed: u64) -> Vec<[f64; 3]> {
    let options = RenderOptions {
        spp: Some(spp),
        seed: Some(seed),
        ..RenderOptions::default()
    };
    render(scene, &options)
        .rgb
        .iter()
        .map(|p| p.map(f64::from))
        .collect()
}

/// Judge camsim's render of `scene` (optionally broken) against the oracle of `scene`.
fn judge_render(
    scene: &Scene,
    rendered: &Scene,
    spp: u32,
    seed: u64,
    alpha: f64,
) -> Result<Verdict, String> {
    let layered = layered_from_scene(scene).map_err(|e| e.to_string())?;
    let expected = integrate_image(&layered, TOLERANCE);
    // camsim sums in f64: its true accumulator model.
    let options = JudgeOptions {
        accumulator: Accumulator::F64,
        ..JudgeOptions::new(spp, alpha)
    };
    Ok(check_image_with(
        &expected,
        &render_rgb(rendered, spp, seed),
        &options,
    ))
}

/// A judge's verdict as a validate outcome: rejected or not at the image's family level `α₁`.
fn judged(verdict: Result<Verdict, String>) -> Outcome {
    match verdict {
        Ok(v) => {
            // The statistic shown is the global part's mean z² (≈ 1 for a right render), which
            // says more than the failing-pixel fraction (0 whenever the row passes).
            let (z2, dof) = v
                .channels
                .iter()
                .fold((0.0, 0usize), |(s, n), t| (s + t.statistic, n + t.dof));
            let mean_z2 = z2 / dof.max(1) as f64;
            Outcome::Judged {
                statistic: mean_z2,
                p_value: Some(v.p_value),
                rejected: !v.passed,
                detail: format!(
                    "mean z² {mean_z2:.3} over {dof} entries; {} of {} pixels beyond |z| {:.2}; \
                     global χ² p = {:.3e}",
                    v.failing_pixels,
                    v.z_image.len(),
                    v.z_threshold,
                    v.p_value
                ),
            }
        }
        Err(e) => Outcome::Error(e),
    }
}

const GROUP: &str = "oracle";

/// Plan the oracle group. Each render is one check: the judge receives the suite's per-check
/// level `α₁` as the family level of the whole image and splits it over its pixels itself.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64, root: &Path) {
    for name in SCENES {
        let check = format!("{name}: camsim {SPP} spp vs oracle");
        let seed = case_seed(base_seed, GROUP, &check);
        let root = root.to_path_buf();
        plans.push(Planned::new(
            GROUP,
            check,
            CheckKind::GoodnessOfFit,
            move |alpha1| {
                judged(load(&root, name).and_then(|s| judge_render(&s, &s, SPP, seed, alpha1)))
            },
        ));
    }
    let check = format!("oracle_occlusion: aperture 5% too large, {TWIN_SPP} spp (power twin)");
    let seed = case_seed(base_seed, GROUP, &check);
    let twin_root = root.to_path_buf();
    plans.push(Planned::new(
        GROUP,
        check,
        CheckKind::PowerTwin,
        move |alpha1| judged(aperture_twin(&twin_root, seed, alpha1)),
    ));
    let root = root.to_path_buf();
    plans.push(Planned::new(
        GROUP,
        "mitsuba_dof_layers: Mitsuba 3 reference vs oracle",
        CheckKind::GoodnessOfFit,
        move |alpha1| judged(mitsuba_vs_oracle(&root, alpha1)),
    ));
}

/// `oracle_occlusion` rendered with a 5 % wider aperture, judged against the true scene's oracle.
fn aperture_twin(root: &Path, seed: u64, alpha: f64) -> Result<Verdict, String> {
    let s = load(root, "oracle_occlusion")?;
    let lens = s.camera.lens;
    let wide = ThinLens::new(
        lens.focal_length_m(),
        1.05 * lens.aperture_diameter_m(),
        lens.focus_distance_m(),
    )
    .map_err(|e| e.to_string())?;
    let mut broken = s.clone();
    broken.camera.lens = wide;
    judge_render(&s, &broken, TWIN_SPP, seed, alpha)
}

/// The stored Mitsuba render of the layered DoF scene, judged at its own spp.
fn mitsuba_vs_oracle(root: &Path, alpha: f64) -> Result<Verdict, String> {
    let scene = load(root, "mitsuba_dof_layers")?;
    let layered = layered_from_scene(&scene).map_err(|e| e.to_string())?;
    let manifest = std::fs::read_to_string(root.join(MANIFEST)).map_err(|e| e.to_string())?;
    let manifest: serde_json::Value = serde_json::from_str(&manifest).map_err(|e| e.to_string())?;
    let spp = manifest["spp"]
        .as_u64()
        .ok_or("data/mitsuba/manifest.json: no spp")? as u32;
    let image = camsim::io::read_exr(&root.join("data/mitsuba/mitsuba_dof_layers.exr"))
        .map_err(|e| e.to_string())?;
    let rgb = image.rgb(["R", "G", "B"]).map_err(|e| e.to_string())?;
    // Mitsuba 3's hdrfilm sums recursively in f32.
    let options = JudgeOptions {
        accumulator: Accumulator::F32,
        ..JudgeOptions::new(spp, alpha)
    };
    Ok(check_image_with(
        &integrate_image(&layered, 1e-6),
        &rgb,
        &options,
    ))
}
