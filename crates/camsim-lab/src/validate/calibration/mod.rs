//! The calibration suite of check-image (`camsim validate --suite calibration`): the judge's
//! measured false-alarm rate on correct camsim renders of every oracle scene, at several spp and
//! two levels, and its power against deliberately wrong lenses, next to the spp a test that knows
//! the error would need (`docs/oracle.md`, "Calibration"). One run writes `calibration.json` and
//! `calibration.md`; the Markdown is a function of the JSON alone ([`CalibrationReport::markdown`]),
//! so a committed table can be regenerated from its JSON and checked against it.
//!
//! - **False alarms.** Each oracle scene (`data/scenes/oracle_*.json`) is rendered by camsim's
//!   renderer with [`TrialRule::at`] seeds at each spp and judged at α = 0.05 and 0.01 against
//!   the oracle of the same scene, integrated as check-image does ([`integrate_resolved`] at that
//!   spp). The rejection count is referred to Binomial(K, α): a row is *consistent* when the
//!   two-sided exact binomial p-value is ≥ [`CONSISTENCY_LEVEL`], and it reports the
//!   Clopper–Pearson 95 % interval of the rate.
//! - **Power.** The same scenes rendered with the aperture 1 %, 2 %, 5 % too large or the focus
//!   distance 1 %, 3 % too far, judged against the oracle of the *correct* scene; the rejection
//!   rate at α = 0.01 against spp, the smallest spp at which it reaches [`POWER_TARGET`], and the
//!   known-shift reference ([`known_shift_detection_spp`]).
//! - **Renderer model.** camsim sums its samples in f64 and says so in its EXR header, so every
//!   render is judged under [`RENDERER_ACCUMULATOR`], as `check-image` judges camsim's files.
//!
//! Seeds: render seed = `hash_keys(base, [scene, sampler, spp, distortion, k])`, so rows never
//! share samples and a run restricted to some scenes reproduces the full run's rows.

mod report;

pub use report::{
    CalibrationReport, PowerRow, RateRow, ReferenceRow, RowSource, SCHEMA, binomial_two_sided_p,
    binomial_upper_tail, clopper_pearson,
};

use camsim::image::SamplerKind;
use camsim::oracle::{
    convert::layered_from_scene,
    image::{ExpectedImage, integrate_image},
    layered::LayeredScene,
};
use camsim::oracle::{
    judge::{JudgeOptions, check_image_with, integrate_resolved},
    rounding::Accumulator,
};
use camsim::render::{RenderOptions, process_cpu_s, render};
use camsim::sampling::rng::hash_keys;
use camsim::scene::Scene;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Level of the binomial test that a measured false-alarm rate is consistent with α.
pub const CONSISTENCY_LEVEL: f64 = 1e-3;
/// Power the judge must reach for a distortion to count as detected at an spp.
pub const POWER_TARGET: f64 = 0.9;
/// The levels at which false alarms are counted.
pub const ALPHAS: [f64; 2] = [0.05, 0.01];
/// The level of the power study.
pub const POWER_ALPHA: f64 = 0.01;
/// How camsim's renderer sums a pixel's samples (f64 sums of f32 samples), the model every
/// render of the suite is judged under.
pub const RENDERER_ACCUMULATOR: Accumulator = Accumulator::F64;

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

    /// The key that separates this distortion's render seeds from every other row's.
    #[must_use]
    pub fn key(&self) -> u64 {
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

/// Renders (trials) per false-alarm row: `full` up to `full_up_to_spp`, then `full·full_up_to_spp/spp`
/// (equal samples per row), never below `min`. The cost of a row grows with spp; this keeps the
/// high-spp rows affordable and says how thin they are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrialRule {
    /// Trials per row at spp ≤ `full_up_to_spp`, ≥ 1.
    pub full: u32,
    /// Smallest trials per row, in [1, `full`].
    pub min: u32,
    /// The spp up to which rows get `full` trials.
    pub full_up_to_spp: u32,
}

impl TrialRule {
    /// Trials of a row at `spp`.
    #[must_use]
    pub fn at(&self, spp: u32) -> u32 {
        if spp <= self.full_up_to_spp {
            return self.full;
        }
        let scaled = u64::from(self.full) * u64::from(self.full_up_to_spp) / u64::from(spp);
        u32::try_from(scaled).unwrap_or(u32::MAX).max(self.min)
    }
}

/// Default false-alarm trials per row at low spp.
pub const DEFAULT_TRIALS: u32 = 100;
/// Default smallest false-alarm trials per row.
pub const DEFAULT_MIN_TRIALS: u32 = 16;
/// Default spp up to which every false-alarm row gets [`DEFAULT_TRIALS`].
pub const DEFAULT_FULL_UP_TO_SPP: u32 = 256;
/// Default false-alarm spp.
pub const DEFAULT_SPP: [u32; 9] = [1, 4, 16, 64, 256, 1024, 4096, 16384, 65536];
/// Default power-study spp ladder.
pub const DEFAULT_POWER_SPP: [u32; 6] = [16, 64, 256, 1024, 4096, 16384];
/// Default renders per power cell.
pub const DEFAULT_POWER_TRIALS: u32 = 20;

/// What to run.
#[derive(Debug, Clone)]
pub struct CalibrationOptions {
    /// Scene names under `data/scenes/` (without `.json`).
    pub scenes: Vec<String>,
    /// Samplers of the false-alarm study (the claim ≤ α is for `Independent`).
    pub samplers: Vec<SamplerKind>,
    /// spp of the false-alarm study.
    pub spp: Vec<u32>,
    /// Trials per false-alarm row.
    pub trials: TrialRule,
    /// spp ladder of the power study (empty = no power study).
    pub power_spp: Vec<u32>,
    /// Renders per power cell.
    pub power_trials: u32,
    /// Scenes of the power study.
    pub power_scenes: Vec<String>,
    /// Distortions of the power study.
    pub distortions: Vec<Distortion>,
    /// Loosest oracle tolerance; the judge tightens it per spp ([`integrate_resolved`]).
    pub tolerance: f64,
    /// Base seed.
    pub seed: u64,
    /// Folder holding the scene files.
    pub scene_dir: PathBuf,
    /// An earlier (partial) report of the same build and sizes whose rows are reused instead of
    /// rerun ([`CalibrationReport::resumable_by`]).
    pub resume: Option<CalibrationReport>,
}

impl Default for CalibrationOptions {
    /// [`CalibrationOptions::for_data_root`] of the checkout found at run time
    /// ([`super::default_data_root`]).
    fn default() -> Self {
        Self::for_data_root(&super::default_data_root())
    }
}

impl CalibrationOptions {
    /// The full suite over `root/data/scenes`: every `oracle_*.json` there, [`DEFAULT_SPP`],
    /// trials [`DEFAULT_TRIALS`] / [`DEFAULT_MIN_TRIALS`] / [`DEFAULT_FULL_UP_TO_SPP`], the power
    /// study on every scene over [`DEFAULT_POWER_SPP`] with [`DEFAULT_POWER_TRIALS`] renders.
    #[must_use]
    pub fn for_data_root(root: &Path) -> Self {
        let scene_dir = root.join("data/scenes");
        Self {
            scenes: oracle_scene_names(&scene_dir),
            samplers: vec![SamplerKind::Independent],
            spp: DEFAULT_SPP.to_vec(),
            trials: TrialRule {
                full: DEFAULT_TRIALS,
                min: DEFAULT_MIN_TRIALS,
                full_up_to_spp: DEFAULT_FULL_UP_TO_SPP,
            },
            power_spp: DEFAULT_POWER_SPP.to_vec(),
            power_trials: DEFAULT_POWER_TRIALS,
            power_scenes: oracle_scene_names(&scene_dir),
            distortions: DISTORTIONS.to_vec(),
            tolerance: 1e-5,
            seed: 0,
            scene_dir,
            resume: None,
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
pub const JUDGE_LABEL: &str = "check-image: exact or proven-bound per-pixel tails, every-pixel Šidák test + randomised-PIT global χ² (seed hashed from the image), oracle resolved per spp";

/// This build's check-image judge on a camsim render: rejects when the verdict fails. camsim
/// sums in f64, so it is judged under that model, as its EXR header tells `check-image`.
#[must_use]
pub fn rejects(expected: &ExpectedImage, image: &[[f64; 3]], spp: u32, alpha: f64) -> bool {
    let options = JudgeOptions {
        accumulator: RENDERER_ACCUMULATOR,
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
        trials: TrialRule {
            full: 40,
            min: 40,
            full_up_to_spp: 16,
        },
        power_spp: vec![1024],
        power_trials: 10,
        power_scenes: vec!["oracle_occlusion".into()],
        distortions: vec![Distortion::ApertureScale(0.05)],
        ..CalibrationOptions::default()
    }
}

/// The judge under calibration: `true` when it rejects.
pub type Rejects<'a> = dyn Fn(&ExpectedImage, &[[f64; 3]], u32, f64) -> bool + Sync + 'a;

/// camsim's render of `scene` at `spp` with `seed`, as the f64 values of its f32 pixels.
#[must_use]
pub fn render_rgb(scene: &Scene, spp: u32, seed: u64, sampler: SamplerKind) -> Vec<[f64; 3]> {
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

/// A scene's layered form and its oracles by spp.
struct Oracles {
    layered: LayeredScene,
    by_spp: HashMap<u32, ExpectedImage>,
}

impl Oracles {
    /// The oracle check-image judges an `spp`-spp render against (integrated once per spp).
    fn at(&mut self, spp: u32, tolerance: f64) -> Result<&ExpectedImage, String> {
        if !self.by_spp.contains_key(&spp) {
            let e = integrate_resolved(&self.layered, tolerance, spp).map_err(|e| e.to_string())?;
            self.by_spp.insert(spp, e);
        }
        Ok(&self.by_spp[&spp])
    }
}

/// A loaded scene: its file, its seed key and its oracles.
struct Loaded {
    scene: Scene,
    key: u64,
    oracles: Oracles,
}

impl Loaded {
    fn open(dir: &Path, name: &str) -> Result<Self, String> {
        let path = dir.join(format!("{name}.json"));
        let scene = Scene::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let layered = layered_from_scene(&scene).map_err(|e| format!("{name}: {e}"))?;
        Ok(Self {
            scene,
            key: scene_key(name),
            oracles: Oracles {
                layered,
                by_spp: HashMap::new(),
            },
        })
    }
}

/// The seed key of a scene name.
#[must_use]
pub fn scene_key(name: &str) -> u64 {
    hash_keys(0, &name.bytes().map(u64::from).collect::<Vec<_>>())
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
    use statrs::distribution::{ContinuousCDF, Normal};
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

/// Where the run came from, recorded in both files.
#[derive(Debug, Clone, Default)]
pub struct Provenance {
    /// The command line that produced the report.
    pub command: String,
}

/// Told each finished row: a line for a person and the report so far (to checkpoint).
pub type Progress<'a> = dyn FnMut(&str, &CalibrationReport) + 'a;

/// Run the suite with `rejects` as the judge; `progress` is told each finished row.
pub fn run(
    options: &CalibrationOptions,
    provenance: &Provenance,
    judge_label: &str,
    rejects: &Rejects<'_>,
    progress: &mut Progress<'_>,
) -> CalibrationReport {
    let (wall, cpu) = (std::time::Instant::now(), process_cpu_s());
    let mut report = CalibrationReport::new(options, provenance, judge_label);
    let (wall0, cpu0) = options
        .resume
        .as_ref()
        .map_or((0.0, 0.0), |r| (r.wall_s, r.cpu_s));
    let mut names = options.scenes.clone();
    names.extend(options.power_scenes.iter().cloned());
    let mut loaded: Vec<(String, Loaded)> = Vec::new();
    for name in &names {
        if loaded.iter().any(|(n, _)| n == name) {
            continue;
        }
        match Loaded::open(&options.scene_dir, name) {
            Ok(x) => loaded.push((name.clone(), x)),
            Err(e) => report.errors.push(e),
        }
    }
    for (name, scene) in &mut loaded {
        if options.scenes.contains(name) {
            false_alarms(options, name, scene, rejects, &mut report, progress);
        }
    }
    for (name, scene) in &mut loaded {
        if options.power_scenes.contains(name) {
            power_study(options, name, scene, rejects, &mut report, progress);
        }
    }
    report.wall_s = wall0 + wall.elapsed().as_secs_f64();
    report.cpu_s = cpu0 + process_cpu_s() - cpu;
    report.complete = true;
    report
}

fn false_alarms(
    options: &CalibrationOptions,
    name: &str,
    loaded: &mut Loaded,
    rejects: &Rejects<'_>,
    report: &mut CalibrationReport,
    progress: &mut Progress<'_>,
) {
    for &sampler in &options.samplers {
        for &spp in &options.spp {
            let k = options.trials.at(spp);
            let reused = options
                .resume
                .as_ref()
                .map(|r| r.rate_rows(name, sampler.name(), spp, k))
                .filter(|rows| rows.len() == ALPHAS.len());
            if let Some(rows) = reused {
                report.rates.extend(rows);
                progress(&format!("{name} {spp} spp: reused"), report);
                continue;
            }
            let cpu = process_cpu_s();
            let expected = match loaded.oracles.at(spp, options.tolerance) {
                Ok(e) => e,
                Err(e) => {
                    report.errors.push(format!("{name} {spp} spp: {e}"));
                    continue;
                }
            };
            let mut counts = [0u32; ALPHAS.len()];
            for i in 0..k {
                let seed = hash_keys(
                    options.seed,
                    &[loaded.key, sampler as u64, u64::from(spp), 0, u64::from(i)],
                );
                let img = render_rgb(&loaded.scene, spp, seed, sampler);
                for (a, &alpha) in ALPHAS.iter().enumerate() {
                    counts[a] += u32::from(rejects(expected, &img, spp, alpha));
                }
            }
            let source = RowSource {
                scene: name,
                sampler: sampler.name(),
                spp,
                cpu_s: process_cpu_s() - cpu,
            };
            for (a, &alpha) in ALPHAS.iter().enumerate() {
                report.rates.push(RateRow::new(source, alpha, k, counts[a]));
            }
            progress(
                &format!(
                    "{name} {} {spp} spp: {}/{k} at α=0.05, {}/{k} at α=0.01",
                    sampler.name(),
                    counts[0],
                    counts[1]
                ),
                report,
            );
        }
    }
}

fn power_study(
    options: &CalibrationOptions,
    name: &str,
    loaded: &mut Loaded,
    rejects: &Rejects<'_>,
    report: &mut CalibrationReport,
    progress: &mut Progress<'_>,
) {
    for d in &options.distortions {
        let broken = match d.apply(&loaded.scene) {
            Ok(s) => s,
            Err(e) => {
                report.errors.push(format!("{name} {}: {e}", d.label()));
                continue;
            }
        };
        report.references.push(reference_row(
            name,
            &loaded.oracles.layered,
            &broken,
            d,
            options.tolerance,
        ));
        for &spp in &options.power_spp {
            let k = options.power_trials;
            let reused = options
                .resume
                .as_ref()
                .and_then(|r| r.power_row(name, &d.label(), spp, k));
            let row = match reused {
                Some(row) => row,
                None => match power_cell(options, loaded, &broken, d, spp, rejects) {
                    Ok(row) => row,
                    Err(e) => {
                        report.errors.push(format!("{name} {spp} spp: {e}"));
                        continue;
                    }
                },
            };
            let hits = row.rejections;
            report.power.push(PowerRow {
                scene: name.into(),
                ..row
            });
            progress(
                &format!("{name} {} {spp} spp: power {hits}/{k}", d.label()),
                report,
            );
            // Higher spp only add power: stop the ladder once the target is reached.
            if f64::from(hits) >= POWER_TARGET * f64::from(k) {
                break;
            }
        }
    }
}

/// One power cell: `power_trials` renders of the broken scene judged against the correct oracle.
fn power_cell(
    options: &CalibrationOptions,
    loaded: &mut Loaded,
    broken: &Scene,
    d: &Distortion,
    spp: u32,
    rejects: &Rejects<'_>,
) -> Result<PowerRow, String> {
    let cpu = process_cpu_s();
    let expected = loaded.oracles.at(spp, options.tolerance)?;
    let k = options.power_trials;
    let mut hits = 0;
    for i in 0..k {
        let keys = [
            loaded.key,
            SamplerKind::Independent as u64,
            u64::from(spp),
            d.key(),
            u64::from(i),
        ];
        let seed = hash_keys(options.seed, &keys);
        let img = render_rgb(broken, spp, seed, SamplerKind::Independent);
        hits += u32::from(rejects(expected, &img, spp, POWER_ALPHA));
    }
    Ok(PowerRow {
        scene: String::new(),
        distortion: d.label(),
        spp,
        trials: k,
        rejections: hits,
        cpu_s: process_cpu_s() - cpu,
    })
}

/// The known-shift reference of one distortion: both oracles at the options' tolerance.
fn reference_row(
    name: &str,
    null: &LayeredScene,
    broken: &Scene,
    d: &Distortion,
    tolerance: f64,
) -> ReferenceRow {
    let known_shift_spp = layered_from_scene(broken).ok().and_then(|alt| {
        known_shift_detection_spp(
            &integrate_image(null, tolerance),
            &integrate_image(&alt, tolerance),
            POWER_ALPHA,
            POWER_TARGET,
        )
    });
    ReferenceRow {
        scene: name.into(),
        distortion: d.label(),
        known_shift_spp,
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
            error_kinds: vec![camsim::oracle::image::ErrorKind::Bound; 2],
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
    fn the_trial_rule_keeps_samples_per_row_equal_above_its_knee() {
        let rule = TrialRule {
            full: 100,
            min: 20,
            full_up_to_spp: 256,
        };
        assert_eq!(rule.at(1), 100);
        assert_eq!(rule.at(256), 100);
        assert_eq!(rule.at(1024), 25);
        assert_eq!(rule.at(4096), 20);
        assert_eq!(rule.at(65536), 20);
    }
}
