//! The calibration suite of check-image (`camsim validate --suite calibration`): the judge's
//! measured false-alarm rate on correct camsim renders of every oracle scene, at several spp and
//! two levels, and its power against deliberately wrong lenses (`docs/oracle.md`, "Calibration").
//!
//! - **False alarms.** Each oracle scene (`data/scenes/oracle_*.json`) is rendered by camsim's
//!   renderer with K seeds at each spp and judged at α = 0.05 and 0.01 against the oracle of the
//!   same scene. The rejection count is referred to Binomial(K, α): a row is *consistent* when the
//!   two-sided exact binomial p-value is ≥ [`CONSISTENCY_LEVEL`], and it reports the Clopper–Pearson
//!   95 % interval of the rate.
//! - **Power.** The same scenes rendered with the aperture 1 %, 2 %, 5 % too large or the focus
//!   distance 1 %, 3 % too far, judged against the oracle of the *correct* scene; the rejection
//!   rate at α = 0.01 against spp, and the smallest spp at which it reaches [`POWER_TARGET`].
//!
//! Seeds: render seed = `hash_keys(base, [scene, sampler, spp, distortion, k])`, so rows never
//! share samples.

use camsim::oracle::{ExpectedImage, integrate_image, layered_from_scene};
use camsim::render::{RenderOptions, render};
use camsim::sampling::rng::hash_keys;
use camsim::scene::{SamplerKind, Scene};
use serde::Serialize;
use statrs::distribution::{Beta, Binomial, ContinuousCDF, DiscreteCDF};
use std::path::{Path, PathBuf};

/// Level of the binomial test that a measured false-alarm rate is consistent with α.
pub const CONSISTENCY_LEVEL: f64 = 1e-3;
/// Power the judge must reach for a distortion to count as detected at an spp.
pub const POWER_TARGET: f64 = 0.9;
/// The levels at which false alarms are counted.
pub const ALPHAS: [f64; 2] = [0.05, 0.01];
/// The level of the power study.
pub const POWER_ALPHA: f64 = 0.01;

/// A deliberate error in the rendered camera.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Distortion {
    /// Aperture diameter (hence every CoC) multiplied by `1 + e`.
    ApertureScale(f64),
    /// Focus distance multiplied by `1 + e` (the sensor moves with it under physical framing).
    FocusDistance(f64),
}

impl Distortion {
    /// Short label, e.g. `aperture +2%`.
    #[must_use]
    pub fn label(&self) -> String {
        match *self {
            Distortion::ApertureScale(e) => format!("aperture +{}%", 100.0 * e),
            Distortion::FocusDistance(e) => format!("focus distance +{}%", 100.0 * e),
        }
    }

    fn key(&self) -> u64 {
        match *self {
            Distortion::ApertureScale(e) => 1 << 32 | (e * 1e4).round() as u64,
            Distortion::FocusDistance(e) => 2 << 32 | (e * 1e4).round() as u64,
        }
    }

    /// The scene with this error applied to its camera.
    pub fn apply(&self, scene: &Scene) -> Result<Scene, String> {
        let lens = scene.camera.lens;
        let broken = match *self {
            Distortion::ApertureScale(e) => camsim::optics::ThinLens::new(
                lens.focal_length_m(),
                (1.0 + e) * lens.aperture_diameter_m(),
                lens.focus_distance_m(),
            ),
            Distortion::FocusDistance(e) => {
                lens.with_focus_distance((1.0 + e) * lens.focus_distance_m())
            }
        }
        .map_err(|e| e.to_string())?;
        let mut s = scene.clone();
        s.camera.lens = broken;
        Ok(s)
    }
}

/// The distortions of the power study.
pub const DISTORTIONS: [Distortion; 5] = [
    Distortion::ApertureScale(0.01),
    Distortion::ApertureScale(0.02),
    Distortion::ApertureScale(0.05),
    Distortion::FocusDistance(0.01),
    Distortion::FocusDistance(0.03),
];

/// What to run.
#[derive(Debug, Clone)]
pub struct CalibrationOptions {
    /// Scene names under `data/scenes/` (without `.json`).
    pub scenes: Vec<String>,
    /// Samplers of the false-alarm study (the claim ≤ α is for `Independent`).
    pub samplers: Vec<SamplerKind>,
    /// spp of the false-alarm study.
    pub spp: Vec<u32>,
    /// Seeds per row of the false-alarm study, as a function of spp.
    pub seeds_at: fn(u32) -> u32,
    /// spp ladder of the power study (empty = no power study).
    pub power_spp: Vec<u32>,
    /// Seeds per power cell.
    pub power_seeds: u32,
    /// Scenes of the power study.
    pub power_scenes: Vec<String>,
    /// Distortions of the power study.
    pub distortions: Vec<Distortion>,
    /// Oracle tolerance.
    pub tolerance: f64,
    /// Base seed.
    pub seed: u64,
    /// Folder holding the scene files.
    pub scene_dir: PathBuf,
}

fn default_seeds(spp: u32) -> u32 {
    if spp <= 16 { 100 } else { 50 }
}

impl Default for CalibrationOptions {
    /// [`CalibrationOptions::for_data_root`] of the checkout found at run time
    /// ([`super::default_data_root`]).
    fn default() -> Self {
        Self::for_data_root(&super::default_data_root())
    }
}

impl CalibrationOptions {
    /// The full suite over `root/data/scenes`: every `oracle_*.json` there, spp 1…256,
    /// K = 100 (spp ≤ 16) or 50; the power study on every one of them.
    #[must_use]
    pub fn for_data_root(root: &Path) -> Self {
        let scene_dir = root.join("data/scenes");
        Self {
            scenes: oracle_scene_names(&scene_dir),
            samplers: vec![SamplerKind::Independent],
            spp: vec![1, 4, 16, 64, 256],
            seeds_at: default_seeds,
            power_spp: vec![16, 64, 256, 1024, 4096, 16384],
            power_seeds: 30,
            power_scenes: oracle_scene_names(&scene_dir),
            distortions: DISTORTIONS.to_vec(),
            tolerance: 1e-5,
            seed: 0,
            scene_dir,
        }
    }
}

/// The oracle scenes in `dir`: every `oracle_*.json`, sorted.
#[must_use]
pub fn oracle_scene_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter_map(|e| e.file_name().into_string().ok())
                .filter(|n| n.starts_with("oracle_") && n.ends_with(".json"))
                .map(|n| n.trim_end_matches(".json").to_string())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Label of the judge this build calibrates.
pub const JUDGE_LABEL: &str =
    "check-image exact per-pixel laws: every-pixel Šidák test + randomised-PIT global χ² (issue 8)";

/// This build's check-image judge on a camsim render: rejects when the verdict fails. camsim
/// sums in f64, so it is judged under that model, as its EXR header tells `check-image`.
#[must_use]
pub fn rejects(expected: &ExpectedImage, image: &[[f64; 3]], spp: u32, alpha: f64) -> bool {
    use camsim::oracle::judge::{Accumulator, JudgeOptions, check_image_with};
    let options = JudgeOptions {
        accumulator: Accumulator::F64,
        ..JudgeOptions::new(spp, alpha)
    };
    !check_image_with(expected, image, &options).passed
}

/// The reduced suite CI runs: two scenes, spp 1 and 16, 40 seeds, one power cell.
#[must_use]
pub fn quick_options() -> CalibrationOptions {
    CalibrationOptions {
        scenes: vec!["oracle_circle_far".into(), "oracle_occlusion".into()],
        spp: vec![1, 16],
        seeds_at: |_| 40,
        power_spp: vec![1024],
        power_seeds: 10,
        power_scenes: vec!["oracle_occlusion".into()],
        distortions: vec![Distortion::ApertureScale(0.05)],
        ..CalibrationOptions::default()
    }
}

/// One row of the false-alarm table.
#[derive(Debug, Clone, Serialize)]
pub struct RateRow {
    /// Scene name (`data/scenes/<scene>.json`).
    pub scene: String,
    /// Sampler of the renders.
    pub sampler: String,
    /// Samples per pixel.
    pub spp: u32,
    /// The level each render was judged at.
    pub alpha: f64,
    /// Renders (seeds) judged.
    pub trials: u32,
    /// Renders rejected (false alarms: every render is correct).
    pub rejections: u32,
    /// Clopper–Pearson 95 % interval of the rate.
    pub interval: (f64, f64),
    /// Two-sided exact binomial p-value of the count under Binomial(trials, α).
    pub p_binomial: f64,
    /// `p_binomial ≥ CONSISTENCY_LEVEL` (for the independent sampler, where the claim is made).
    pub consistent: bool,
}

/// One cell of the power table.
#[derive(Debug, Clone, Serialize)]
pub struct PowerRow {
    /// Scene name.
    pub scene: String,
    /// The distortion's label ([`Distortion::label`]).
    pub distortion: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Renders judged.
    pub trials: u32,
    /// Renders rejected at [`POWER_ALPHA`].
    pub rejections: u32,
}

/// The results.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationReport {
    /// Which judge produced them (the crate version and a label).
    pub judge: String,
    /// The false-alarm table.
    pub rates: Vec<RateRow>,
    /// The power table.
    pub power: Vec<PowerRow>,
    /// Scenes that could not be loaded or are outside the class, with why.
    pub errors: Vec<String>,
}

/// The judge under calibration: `true` when it rejects.
pub type Rejects<'a> = dyn Fn(&ExpectedImage, &[[f64; 3]], u32, f64) -> bool + Sync + 'a;

fn render_rgb(scene: &Scene, spp: u32, seed: u64, sampler: SamplerKind) -> Vec<[f64; 3]> {
    let options = RenderOptions {
        spp: Some(spp),
        seed: Some(seed),
        sampler: Some(sampler),
        ..RenderOptions::default()
    };
    render(scene, &options)
        .rgb
        .iter()
        .map(|p| p.map(f64::from))
        .collect()
}

fn load(dir: &Path, name: &str, tolerance: f64) -> Result<(Scene, ExpectedImage, u64), String> {
    let path = dir.join(format!("{name}.json"));
    let scene = Scene::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let layered = layered_from_scene(&scene).map_err(|e| format!("{name}: {e}"))?;
    let key = hash_keys(0, &name.bytes().map(u64::from).collect::<Vec<_>>());
    Ok((scene, integrate_image(&layered, tolerance), key))
}

/// Samples per pixel at which a test that *knows* the alternative reaches `power` at level `alpha`:
/// the one-sided z-test on `T = Σ_pixels w·(x̄ − μ₀)`, on each pixel's most telling channel, with
/// `w = Δ/σ̄²` (`Δ = μ₁ − μ₀` the alternative's mean minus the null's, `σ̄² = max(σ₀², σ₁²)` of the
/// one-sample variances, so that a pixel the null sees as noiseless is weighted by the alternative's
/// spread). In the normal approximation `T` rejects with probability `power` once
/// `√N·Σ wΔ ≥ z_{1−α}·√(Σ w²σ₀²) + z_{power}·√(Σ w²σ₁²)`, which gives `N*` (at least 1). `None`
/// if no pixel's mean differs by more than 1e-9 relative (no test on the means can tell the scenes
/// apart); 1 if an entry noiseless under both differs. A reference for the judge's power, not a
/// bound on every test.
#[must_use]
pub fn known_shift_detection_spp(
    null: &ExpectedImage,
    alternative: &ExpectedImage,
    alpha: f64,
    power: f64,
) -> Option<f64> {
    use statrs::distribution::Normal;
    let (mut a0, mut a1, mut b) = (0.0, 0.0, 0.0);
    for i in 0..null.mean.len().min(alternative.mean.len()) {
        let mut best: Option<(f64, f64, f64, f64)> = None;
        for c in 0..3 {
            let delta = alternative.mean[i][c] - null.mean[i][c];
            let (v0, v1) = (null.variance_1spp[i][c], alternative.variance_1spp[i][c]);
            let v = v0.max(v1);
            // The oracle's sums leave ~1e-17 relative residues in the means (and ~1e-34 variances).
            let floor = 1e-9 * null.mean[i][c].abs().max(alternative.mean[i][c].abs());
            if delta.abs() <= floor {
                continue;
            }
            if v <= floor * floor {
                return Some(1.0);
            }
            let score = delta * delta / v;
            if score > 0.0 && best.is_none_or(|(s, ..)| score > s) {
                best = Some((score, delta / v, v0, v1));
            }
        }
        if let Some((score, w, v0, v1)) = best {
            b += score;
            a0 += w * w * v0;
            a1 += w * w * v1;
        }
    }
    if b <= 0.0 {
        return None;
    }
    let z = Normal::standard();
    let need = (z.inverse_cdf(1.0 - alpha) * a0.sqrt() + z.inverse_cdf(power) * a1.sqrt()) / b;
    Some((need * need).max(1.0))
}

/// Two-sided exact binomial p-value of `k` rejections in `n` trials at rate `alpha`: twice the
/// smaller tail, capped at 1.
#[must_use]
pub fn binomial_two_sided_p(k: u32, n: u32, alpha: f64) -> f64 {
    let Ok(b) = Binomial::new(alpha, u64::from(n)) else {
        return f64::NAN;
    };
    let k = u64::from(k);
    let lower = b.cdf(k);
    let upper = if k == 0 { 1.0 } else { b.sf(k - 1) };
    (2.0 * lower.min(upper)).min(1.0)
}

/// Clopper–Pearson interval of a binomial proportion at confidence `1 − level`.
#[must_use]
pub fn clopper_pearson(k: u32, n: u32, level: f64) -> (f64, f64) {
    let (k, n) = (f64::from(k), f64::from(n));
    let lo = if k == 0.0 {
        0.0
    } else {
        Beta::new(k, n - k + 1.0).map_or(0.0, |b| b.inverse_cdf(level / 2.0))
    };
    let hi = if k == n {
        1.0
    } else {
        Beta::new(k + 1.0, n - k).map_or(1.0, |b| b.inverse_cdf(1.0 - level / 2.0))
    };
    (lo, hi)
}

/// Run the suite with `rejects` as the judge; `progress` is told each finished row.
pub fn run(
    options: &CalibrationOptions,
    judge_label: &str,
    rejects: &Rejects<'_>,
    progress: &mut dyn FnMut(&str),
) -> CalibrationReport {
    let mut report = CalibrationReport {
        judge: format!("camsim {} — {judge_label}", env!("CARGO_PKG_VERSION")),
        rates: Vec::new(),
        power: Vec::new(),
        errors: Vec::new(),
    };
    let mut names = options.scenes.clone();
    names.extend(options.power_scenes.iter().cloned());
    names.dedup();
    let mut loaded = Vec::new();
    for name in &names {
        if loaded.iter().any(|(n, _)| n == name) {
            continue;
        }
        match load(&options.scene_dir, name, options.tolerance) {
            Ok(x) => loaded.push((name.clone(), x)),
            Err(e) => report.errors.push(e),
        }
    }
    for (name, (scene, expected, key)) in &loaded {
        if !options.scenes.contains(name) {
            continue;
        }
        for &sampler in &options.samplers {
            for &spp in &options.spp {
                let k = (options.seeds_at)(spp);
                let mut counts = [0u32; ALPHAS.len()];
                for i in 0..k {
                    let seed = hash_keys(
                        options.seed,
                        &[*key, sampler as u64, u64::from(spp), 0, u64::from(i)],
                    );
                    let img = render_rgb(scene, spp, seed, sampler);
                    for (a, &alpha) in ALPHAS.iter().enumerate() {
                        counts[a] += u32::from(rejects(expected, &img, spp, alpha));
                    }
                }
                for (a, &alpha) in ALPHAS.iter().enumerate() {
                    let p = binomial_two_sided_p(counts[a], k, alpha);
                    report.rates.push(RateRow {
                        scene: name.clone(),
                        sampler: sampler.name().into(),
                        spp,
                        alpha,
                        trials: k,
                        rejections: counts[a],
                        interval: clopper_pearson(counts[a], k, 0.05),
                        p_binomial: p,
                        consistent: p >= CONSISTENCY_LEVEL,
                    });
                }
                progress(&format!(
                    "{name} {} {spp} spp: {}/{k} at α=0.05, {}/{k} at α=0.01",
                    sampler.name(),
                    counts[0],
                    counts[1]
                ));
            }
        }
    }
    for (name, (scene, expected, key)) in &loaded {
        if options.power_scenes.contains(name) {
            power_study(
                options,
                name,
                scene,
                expected,
                *key,
                rejects,
                &mut report,
                progress,
            );
        }
    }
    report
}

#[allow(clippy::too_many_arguments)]
fn power_study(
    options: &CalibrationOptions,
    name: &str,
    scene: &Scene,
    expected: &ExpectedImage,
    key: u64,
    rejects: &Rejects<'_>,
    report: &mut CalibrationReport,
    progress: &mut dyn FnMut(&str),
) {
    for d in &options.distortions {
        let broken = match d.apply(scene) {
            Ok(s) => s,
            Err(e) => {
                report.errors.push(format!("{name} {}: {e}", d.label()));
                continue;
            }
        };
        for &spp in &options.power_spp {
            let k = options.power_seeds;
            let mut hits = 0;
            for i in 0..k {
                let seed = hash_keys(
                    options.seed,
                    &[
                        key,
                        SamplerKind::Independent as u64,
                        u64::from(spp),
                        d.key(),
                        u64::from(i),
                    ],
                );
                let img = render_rgb(&broken, spp, seed, SamplerKind::Independent);
                hits += u32::from(rejects(expected, &img, spp, POWER_ALPHA));
            }
            report.power.push(PowerRow {
                scene: name.into(),
                distortion: d.label(),
                spp,
                trials: k,
                rejections: hits,
            });
            progress(&format!("{name} {} {spp} spp: power {hits}/{k}", d.label()));
            // Higher spp only add power: stop the ladder once the target is reached.
            if f64::from(hits) >= POWER_TARGET * f64::from(k) {
                break;
            }
        }
    }
}

impl CalibrationReport {
    /// Whether every independent-sampler rate is consistent with its α.
    #[must_use]
    pub fn calibrated(&self) -> bool {
        self.errors.is_empty()
            && self
                .rates
                .iter()
                .filter(|r| r.sampler == SamplerKind::Independent.name())
                .all(|r| r.consistent)
    }

    /// The smallest spp at which `scene`/`distortion` reached the power target, if any.
    #[must_use]
    pub fn detection_spp(&self, scene: &str, distortion: &str) -> Option<u32> {
        self.power
            .iter()
            .filter(|r| r.scene == scene && r.distortion == distortion)
            .find(|r| f64::from(r.rejections) >= POWER_TARGET * f64::from(r.trials))
            .map(|r| r.spp)
    }

    /// Markdown tables: false alarms (scene × spp, both α) and power.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = format!("Judge: {}\n\n", self.judge);
        let mut samplers: Vec<&str> = self.rates.iter().map(|r| r.sampler.as_str()).collect();
        samplers.dedup();
        let mut spps: Vec<u32> = self.rates.iter().map(|r| r.spp).collect();
        spps.sort_unstable();
        spps.dedup();
        for sampler in samplers {
            s += &format!(
                "### False alarms, {sampler} sampler: rejections / seeds (rate; ✗ = inconsistent with α at {CONSISTENCY_LEVEL:e})\n\n"
            );
            s += "| scene | α |";
            for spp in &spps {
                s += &format!(" {spp} spp |");
            }
            s += "\n|---|---|";
            s += &"---|".repeat(spps.len());
            s += "\n";
            let mut scenes: Vec<&str> = self
                .rates
                .iter()
                .filter(|r| r.sampler == sampler)
                .map(|r| r.scene.as_str())
                .collect();
            scenes.dedup();
            for scene in scenes {
                for alpha in ALPHAS {
                    s += &format!("| `{scene}` | {alpha} |");
                    for spp in &spps {
                        match self.rates.iter().find(|r| {
                            r.sampler == sampler
                                && r.scene == scene
                                && r.spp == *spp
                                && r.alpha == alpha
                        }) {
                            Some(r) => {
                                s += &format!(
                                    " {}/{}{} |",
                                    r.rejections,
                                    r.trials,
                                    if r.consistent { "" } else { " ✗" }
                                );
                            }
                            None => s += " |",
                        }
                    }
                    s += "\n";
                }
            }
            for alpha in ALPHAS {
                let (k, n) = self
                    .rates
                    .iter()
                    .filter(|r| r.sampler == sampler && r.alpha == alpha)
                    .fold((0, 0), |(k, n), r| (k + r.rejections, n + r.trials));
                if n > 0 {
                    let (lo, hi) = clopper_pearson(k, n, 0.05);
                    s += &format!(
                        "\nPooled at α = {alpha}: {k}/{n} = {:.4} (95 % CI {lo:.4}–{hi:.4}); binomial p = {:.3}.\n",
                        f64::from(k) / f64::from(n),
                        binomial_two_sided_p(k, n, alpha)
                    );
                }
            }
            s += "\n";
        }
        if !self.power.is_empty() {
            s += &format!(
                "### Power at α = {POWER_ALPHA}: rejections / seeds (the ladder stops once ≥ {:.0} %)\n\n",
                100.0 * POWER_TARGET
            );
            let mut spps: Vec<u32> = self.power.iter().map(|r| r.spp).collect();
            spps.sort_unstable();
            spps.dedup();
            s += "| scene | distortion |";
            for spp in &spps {
                s += &format!(" {spp} |");
            }
            s += " detected at |\n|---|---|";
            s += &"---|".repeat(spps.len() + 1);
            s += "\n";
            let mut keys: Vec<(&str, &str)> = self
                .power
                .iter()
                .map(|r| (r.scene.as_str(), r.distortion.as_str()))
                .collect();
            keys.dedup();
            for (scene, d) in keys {
                s += &format!("| `{scene}` | {d} |");
                for spp in &spps {
                    match self
                        .power
                        .iter()
                        .find(|r| r.scene == scene && r.distortion == d && r.spp == *spp)
                    {
                        Some(r) => s += &format!(" {}/{} |", r.rejections, r.trials),
                        None => s += " |",
                    }
                }
                s += &match self.detection_spp(scene, d) {
                    Some(spp) => format!(" {spp} spp |\n"),
                    None => " not within the ladder |\n".into(),
                };
            }
        }
        for e in &self.errors {
            s += &format!("\nerror: {e}\n");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_shift_detection_spp_follows_the_noncentrality() {
        let image = |mean: f64, var: f64| ExpectedImage {
            width: 2,
            height: 1,
            outcomes: vec![],
            pixel_start: vec![0, 0, 0],
            outcome_ids: vec![],
            probabilities: vec![],
            probability_errors: vec![],
            edge_sensitivity_per_rad: vec![0.0; 2],
            mean: vec![[mean; 3]; 2],
            variance_1spp: vec![[var; 3]; 2],
            tolerance: 1e-6,
            unconverged_pixels: 0,
            estimated_error_pixels: 0,
            error_kinds: vec![camsim::oracle::ErrorKind::Bound; 2],
        };
        // Two pixels, Δ²/σ² = 0.01 each, equal variances: N* = (2.3263 + 1.2816)² / 0.02 = 650.9.
        let n = known_shift_detection_spp(&image(0.5, 0.25), &image(0.55, 0.25), 0.01, 0.9);
        assert!((n.unwrap() - 650.9).abs() < 0.5, "{n:?}");
        // Twin: a twice larger shift needs a quarter of the samples.
        let n2 = known_shift_detection_spp(&image(0.5, 0.25), &image(0.6, 0.25), 0.01, 0.9);
        assert!((n2.unwrap() - 650.9 / 4.0).abs() < 0.2, "{n2:?}");
        // Pixels noiseless under the null are weighted by the alternative's variance: Δ = 0.01,
        // σ₁² = 0.01, two pixels → Σ wΔ = Σ w²σ₁² = 0.02, N* = 1.2816² / 0.02 = 82.1.
        let n3 = known_shift_detection_spp(&image(0.0, 0.0), &image(0.01, 0.01), 0.01, 0.9);
        assert!((n3.unwrap() - 82.1).abs() < 0.1, "{n3:?}");
        let same = known_shift_detection_spp(&image(0.5, 0.25), &image(0.5, 0.25), 0.01, 0.9);
        assert_eq!(same, None);
        let noiseless = known_shift_detection_spp(&image(0.5, 0.0), &image(0.51, 0.0), 0.01, 0.9);
        assert_eq!(noiseless, Some(1.0));
    }

    #[test]
    fn binomial_helpers() {
        // 0 of 50 at 5 %: lower tail 0.95^50 = 0.0769, doubled.
        let p = binomial_two_sided_p(0, 50, 0.05);
        assert!((p - 2.0 * 0.95f64.powi(50)).abs() < 1e-12, "{p}");
        assert!(binomial_two_sided_p(15, 30, 0.01) < 1e-20);
        let (lo, hi) = clopper_pearson(5, 100, 0.05);
        // Known values for 5/100: 0.0164–0.1128.
        assert!(
            (lo - 0.01643).abs() < 1e-4 && (hi - 0.11284).abs() < 1e-4,
            "{lo} {hi}"
        );
    }
}
