//! camsim's render of a reference scene against the stored Mitsuba render of the same scene
//! (`data/scenes/NAME.json`, `data/mitsuba/NAME.exr`), judged per pixel by [`RenderPair::judge_normal`].

use camsim::image::SamplerKind;
use camsim::oracle::pair::{PairRounding, PairVerdict, RenderPair};
use camsim::oracle::rounding::Accumulator;
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use std::path::Path;

/// The stored reference scenes (stems of `data/scenes/NAME.json` and `data/mitsuba/NAME.exr`).
pub const REFERENCE_SCENES: [&str; 4] = [
    "mitsuba_conventions",
    "mitsuba_checker",
    "mitsuba_dof_layers",
    "mitsuba_dof_mixed",
];

/// camsim's samples per pixel when compared with the stored references.
pub const COMPARE_SPP: u32 = 1024;
/// camsim's seed when compared with the stored references.
pub const COMPARE_SEED: u64 = 20261214;

/// Render `scene_json` with camsim (independent sampler, `spp`, `seed`) and judge it at family
/// level `family_alpha` against the reference EXR: channels R, G, B and R.var, G.var, B.var (the
/// variance of its pixel mean, as `validation/mitsuba/` stores Mitsuba's 32-batch estimate).
pub fn compare_with_reference(
    scene_json: &str,
    reference_exr: &Path,
    spp: u32,
    seed: u64,
    family_alpha: f64,
) -> Result<PairVerdict, String> {
    let scene = Scene::from_json_str(scene_json).map_err(|e| e.to_string())?;
    compare_scene_with_reference(&scene, reference_exr, spp, seed, family_alpha)
}

/// [`compare_with_reference`] for a scene already loaded (or deliberately modified, for twins).
pub fn compare_scene_with_reference(
    scene: &Scene,
    reference_exr: &Path,
    spp: u32,
    seed: u64,
    family_alpha: f64,
) -> Result<PairVerdict, String> {
    let options = RenderOptions {
        spp: Some(spp),
        seed: Some(seed),
        sampler: Some(SamplerKind::Independent),
        threads: None,
        progress: None,
        ..RenderOptions::default()
    };
    let ours = render(scene, &options);
    let theirs = camsim::io::read_exr(reference_exr).map_err(|e| e.to_string())?;
    if (ours.width as usize, ours.height as usize) != (theirs.width, theirs.height) {
        return Err(format!(
            "size {}x{} vs reference {}x{}",
            ours.width, ours.height, theirs.width, theirs.height
        ));
    }
    let widen =
        |plane: &[[f32; 3]]| -> Vec<[f64; 3]> { plane.iter().map(|p| p.map(f64::from)).collect() };
    let (a, var_a) = (widen(&ours.rgb), widen(&ours.variance_of_mean));
    let b = theirs.rgb(["R", "G", "B"]).map_err(|e| e.to_string())?;
    let var_b = theirs
        .rgb(["R.var", "G.var", "B.var"])
        .map_err(|e| e.to_string())?;
    // camsim sums in f64; the references are f32 sums of 128-spp batches, bounded here by f32
    // sums of `spp` ≥ 128 samples (a larger, so valid, bound).
    let rounding = PairRounding {
        accumulators: [Accumulator::F64, Accumulator::Unknown],
        ..PairRounding::new([spp; 2])
    };
    let pair = RenderPair::new(ours.width, &a, &var_a, &b, &var_b)
        .map_err(|e| e.to_string())?
        .with_rounding(rounding);
    // The references' variances come from 32 batch means: the bounded statistic would take the
    // batches as its samples and lose nearly all power; at these spp (≥ 1024 per side) the normal
    // z is calibrated (validation/compare_false_alarm.md).
    Ok(pair.judge_normal(family_alpha))
}
