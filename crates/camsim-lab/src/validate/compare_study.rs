//! The calibration of `camsim compare` (`camsim validate --suite compare`): false alarms of both
//! statistics on independent pairs of correct camsim renders, and their power when one render's
//! lens is wrong (`validation/compare_false_alarm.md`).
//!
//! - **False alarms.** Each scene is rendered twice per pair (independent sampler, seeds from
//!   `hash_keys(base, [scene, spp_a, spp_b, 0, k, side])`), and the pair judged at α = 0.05 and
//!   0.01 by [`RenderPair::judge_bounded`] and [`RenderPair::judge_normal`]. The bounded claim
//!   is a rate ≤ α: a row is *consistent* when the one-sided binomial p-value of its count
//!   (`P(X ≥ k)` under Binomial(K, α)) is ≥ [`CONSISTENCY_LEVEL`].
//! - **Power.** A is the correct scene, B the scene with a [`Distortion`], both at the same spp;
//!   the rejection rate at [`POWER_ALPHA`] per statistic up an spp ladder, stopping once both
//!   statistics reach [`POWER_TARGET`].

use super::calibration::{
    CONSISTENCY_LEVEL, Distortion, POWER_ALPHA, POWER_TARGET, clopper_pearson,
};
use super::false_alarm::binomial_upper_tail;
use camsim::image::SamplerKind;
use camsim::oracle::convert::layered_from_scene;
use camsim::oracle::pair::{BoundedOptions, RenderPair};
use camsim::render::{RenderOptions, render};
use camsim::sampling::rng::hash_keys;
use camsim::scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The levels at which false alarms are counted.
pub const ALPHAS: [f64; 2] = [0.05, 0.01];
/// The two statistics, in table order.
pub const STATISTICS: [&str; 2] = ["bounded", "normal"];

/// A scene of the study.
#[derive(Debug, Clone)]
pub struct StudyScene {
    /// Name under `data/scenes/` (without `.json`).
    pub name: String,
    /// Resolution override `[width, height]` (keeps the study cheap), if any.
    pub resolution_px: Option<[u32; 2]>,
    /// Per-sample bound; `None`: the layered scene's largest emission per channel.
    pub sample_max: Option<[f64; 3]>,
}

impl StudyScene {
    fn exact(name: &str) -> Self {
        Self {
            name: name.into(),
            resolution_px: None,
            sample_max: None,
        }
    }
}

/// `data/scenes/bench/lambert_lights.json` at 32×32 px: lit Lambertian surfaces, outside the
/// exact class. One sample is `albedo/π · E` with `E` ≤ 6/2.4² (point light, ≥ 2.4 m from every
/// surface) + 4·0.64/1.10² (rectangle light of 0.64 m², ≥ 1.10 m from every surface) = 3.15 and
/// albedo ≤ 0.9, so `L ≤ 0.91`: M = 1 per channel.
#[must_use]
pub fn lambert_lights() -> StudyScene {
    StudyScene {
        name: "bench/lambert_lights".into(),
        resolution_px: Some([32, 32]),
        sample_max: Some([1.0; 3]),
    }
}

/// What to run.
#[derive(Debug, Clone)]
pub struct CompareStudyOptions {
    /// Scenes of the false-alarm study.
    pub scenes: Vec<StudyScene>,
    /// `(spp_a, spp_b)` of the false-alarm study.
    pub spp_pairs: Vec<(u32, u32)>,
    /// Pairs per false-alarm row, as a function of the smaller spp.
    pub pairs_at: fn(u32) -> u32,
    /// Scenes of the power study.
    pub power_scenes: Vec<StudyScene>,
    /// spp ladder of the power study (both renders).
    pub power_spp: Vec<u32>,
    /// Pairs per power cell.
    pub power_pairs: u32,
    /// Distortions of B in the power study.
    pub distortions: Vec<Distortion>,
    /// Base seed.
    pub seed: u64,
    /// Folder holding the scene files.
    pub scene_dir: PathBuf,
}

fn default_pairs(spp: u32) -> u32 {
    if spp <= 16 { 100 } else { 50 }
}

impl CompareStudyOptions {
    /// The full study over `root/data/scenes`.
    #[must_use]
    pub fn for_data_root(root: &Path) -> Self {
        let exact = ["oracle_circle_far", "oracle_occlusion"].map(StudyScene::exact);
        let mut scenes = exact.to_vec();
        scenes.push(lambert_lights());
        Self {
            scenes,
            // 1024/4096: the spp ratio of validate's Mitsuba rows (camsim 1024 vs stored 4096).
            spp_pairs: vec![
                (1, 1),
                (4, 4),
                (16, 16),
                (64, 64),
                (256, 256),
                (16, 256),
                (1024, 4096),
            ],
            pairs_at: default_pairs,
            power_scenes: exact.to_vec(),
            power_spp: vec![16, 64, 256, 1024, 4096, 16384, 65536],
            power_pairs: 20,
            distortions: vec![
                Distortion::ApertureScale(0.02),
                Distortion::ApertureScale(0.05),
                Distortion::FocusDistance(0.03),
            ],
            seed: 0,
            scene_dir: root.join("data/scenes"),
        }
    }

    /// The reduced study: `oracle_circle_far`, 1 and 4 spp, 40 pairs, no power study.
    #[must_use]
    pub fn quick(root: &Path) -> Self {
        Self {
            scenes: vec![StudyScene::exact("oracle_circle_far")],
            spp_pairs: vec![(1, 1), (4, 4)],
            pairs_at: |_| 40,
            power_scenes: Vec::new(),
            ..Self::for_data_root(root)
        }
    }
}

/// One row of the false-alarm table.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RateRow {
    /// Scene name.
    pub scene: String,
    /// `bounded` or `normal`.
    pub statistic: String,
    /// spp of A.
    pub spp_a: u32,
    /// spp of B.
    pub spp_b: u32,
    /// Level.
    pub alpha: f64,
    /// Pairs judged.
    pub trials: u32,
    /// Pairs rejected (all are correct).
    pub rejections: u32,
    /// Clopper–Pearson 95 % interval of the rate.
    pub interval: (f64, f64),
    /// `P(X ≥ rejections)` under Binomial(trials, α).
    pub p_upper: f64,
    /// `p_upper ≥ CONSISTENCY_LEVEL`.
    pub consistent: bool,
}

/// One cell of the power table.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PowerRow {
    /// Scene name.
    pub scene: String,
    /// Distortion label.
    pub distortion: String,
    /// `bounded` or `normal`.
    pub statistic: String,
    /// spp of both renders.
    pub spp: u32,
    /// Pairs judged.
    pub trials: u32,
    /// Pairs rejected at [`POWER_ALPHA`].
    pub rejections: u32,
}

/// The first line of `compare.md`, the same for every run.
pub const REPORT_HEADING: &str = "# `camsim compare`: false alarms on correct pairs and power";

/// The results.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CompareStudyReport {
    /// The git revision the binary was built from (`None` outside git).
    pub revision: Option<String>,
    /// The command line that produced the report.
    pub command: String,
    /// Base seed.
    pub seed: u64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// False-alarm rows.
    pub rates: Vec<RateRow>,
    /// Power cells.
    pub power: Vec<PowerRow>,
    /// Scenes that could not be loaded or judged, with why.
    pub errors: Vec<String>,
}

struct Loaded {
    scene: Scene,
    sample_max: [f64; 3],
    key: u64,
}

fn load(dir: &Path, s: &StudyScene) -> Result<Loaded, String> {
    let path = dir.join(format!("{}.json", s.name));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if let Some(r) = s.resolution_px {
        json["camera"]["resolution_px"] = serde_json::json!(r);
    }
    let scene = Scene::from_json_str(&json.to_string()).map_err(|e| format!("{}: {e}", s.name))?;
    let sample_max = match s.sample_max {
        Some(m) => m,
        None => layered_from_scene(&scene)
            .map_err(|e| format!("{}: {e}", s.name))?
            .max_radiance_rgb(),
    };
    let key = hash_keys(0, &s.name.bytes().map(u64::from).collect::<Vec<_>>());
    Ok(Loaded {
        scene,
        sample_max,
        key,
    })
}

/// A render's mean and variance of the mean, widened.
#[derive(Debug, Clone)]
pub struct Plane {
    /// Width, pixels.
    pub width: u32,
    /// Pixel means, row-major.
    pub rgb: Vec<[f64; 3]>,
    /// Variances of the pixel means.
    pub var: Vec<[f64; 3]>,
}

/// `scene` rendered by camsim's independent sampler at `spp` with `seed`.
#[must_use]
pub fn render_plane(scene: &Scene, spp: u32, seed: u64) -> Plane {
    let img = render(
        scene,
        &RenderOptions {
            spp: Some(spp),
            seed: Some(seed),
            sampler: Some(SamplerKind::Independent),
            ..RenderOptions::default()
        },
    );
    let widen = |p: &[[f32; 3]]| p.iter().map(|x| x.map(f64::from)).collect();
    Plane {
        width: img.width,
        rgb: widen(&img.rgb),
        var: widen(&img.variance_of_mean),
    }
}

/// Whether each statistic ([`STATISTICS`] order) rejects the pair at `alpha`.
fn rejects(
    a: &Plane,
    b: &Plane,
    spp: [u32; 2],
    sample_max: [f64; 3],
    alpha: f64,
) -> Result<[bool; 2], String> {
    let pair =
        RenderPair::new(a.width, &a.rgb, &a.var, &b.rgb, &b.var).map_err(|e| e.to_string())?;
    let bounded = pair
        .judge_bounded(alpha, &BoundedOptions::new(spp, sample_max))
        .map_err(|e| e.to_string())?;
    Ok([
        !bounded.verdict.passed,
        !pair.judge_normal(alpha).verdict.passed,
    ])
}

/// Run the study; `command` is recorded as its provenance and `progress` is told each finished
/// row.
pub fn run(
    options: &CompareStudyOptions,
    command: &str,
    progress: &mut dyn FnMut(&str),
) -> CompareStudyReport {
    let start = std::time::Instant::now();
    let mut report = CompareStudyReport {
        revision: camsim::io::git_revision(),
        command: command.into(),
        seed: options.seed,
        ..CompareStudyReport::default()
    };
    for s in &options.scenes {
        match load(&options.scene_dir, s) {
            Ok(l) => false_alarms(options, &s.name, &l, &mut report, progress),
            Err(e) => report.errors.push(e),
        }
    }
    for s in &options.power_scenes {
        match load(&options.scene_dir, s) {
            Ok(l) => power(options, &s.name, &l, &mut report, progress),
            Err(e) => report.errors.push(e),
        }
    }
    report.wall_s = start.elapsed().as_secs_f64();
    report
}

fn false_alarms(
    options: &CompareStudyOptions,
    name: &str,
    l: &Loaded,
    report: &mut CompareStudyReport,
    progress: &mut dyn FnMut(&str),
) {
    for &(na, nb) in &options.spp_pairs {
        let k = (options.pairs_at)(na.min(nb));
        let mut counts = [[0u32; 2]; ALPHAS.len()];
        for i in 0..k {
            let seed = |side: u64| {
                hash_keys(
                    options.seed,
                    &[l.key, u64::from(na), u64::from(nb), 0, u64::from(i), side],
                )
            };
            let a = render_plane(&l.scene, na, seed(0));
            let b = render_plane(&l.scene, nb, seed(1));
            for (ai, &alpha) in ALPHAS.iter().enumerate() {
                match rejects(&a, &b, [na, nb], l.sample_max, alpha) {
                    Ok(r) => (0..2).for_each(|s| counts[ai][s] += u32::from(r[s])),
                    Err(e) => {
                        report.errors.push(format!("{name} {na}/{nb} spp: {e}"));
                        return;
                    }
                }
            }
        }
        for (ai, &alpha) in ALPHAS.iter().enumerate() {
            for (si, stat) in STATISTICS.iter().enumerate() {
                let r = counts[ai][si];
                let p = binomial_upper_tail(u64::from(r), u64::from(k), alpha);
                report.rates.push(RateRow {
                    scene: name.into(),
                    statistic: (*stat).into(),
                    spp_a: na,
                    spp_b: nb,
                    alpha,
                    trials: k,
                    rejections: r,
                    interval: clopper_pearson(r, k, 0.05),
                    p_upper: p,
                    consistent: p >= CONSISTENCY_LEVEL,
                });
            }
        }
        progress(&format!(
            "{name} {na}/{nb} spp: bounded {}/{k}, normal {}/{k} at α = 0.05",
            counts[0][0], counts[0][1]
        ));
    }
}

fn power(
    options: &CompareStudyOptions,
    name: &str,
    l: &Loaded,
    report: &mut CompareStudyReport,
    progress: &mut dyn FnMut(&str),
) {
    for (di, d) in options.distortions.iter().enumerate() {
        let broken = match d.apply(&l.scene) {
            Ok(s) => s,
            Err(e) => {
                report.errors.push(format!("{name} {}: {e}", d.label()));
                continue;
            }
        };
        let mut done = [false; 2];
        for &spp in &options.power_spp {
            let k = options.power_pairs;
            let mut hits = [0u32; 2];
            for i in 0..k {
                let seed = |side: u64| {
                    hash_keys(
                        options.seed,
                        &[l.key, u64::from(spp), 1 + di as u64, 1, u64::from(i), side],
                    )
                };
                let a = render_plane(&l.scene, spp, seed(0));
                let b = render_plane(&broken, spp, seed(1));
                match rejects(&a, &b, [spp, spp], l.sample_max, POWER_ALPHA) {
                    Ok(r) => (0..2).for_each(|s| hits[s] += u32::from(r[s])),
                    Err(e) => {
                        report
                            .errors
                            .push(format!("{name} {} {spp}: {e}", d.label()));
                        return;
                    }
                }
            }
            for (si, stat) in STATISTICS.iter().enumerate() {
                report.power.push(PowerRow {
                    scene: name.into(),
                    distortion: d.label(),
                    statistic: (*stat).into(),
                    spp,
                    trials: k,
                    rejections: hits[si],
                });
                done[si] |= f64::from(hits[si]) >= POWER_TARGET * f64::from(k);
            }
            progress(&format!(
                "{name} {} {spp} spp: power bounded {}/{k}, normal {}/{k}",
                d.label(),
                hits[0],
                hits[1]
            ));
            if done.iter().all(|&x| x) {
                break;
            }
        }
    }
}

impl CompareStudyReport {
    /// Whether every bounded row is consistent with a rate ≤ α and nothing failed to run.
    #[must_use]
    pub fn bounded_calibrated(&self) -> bool {
        self.errors.is_empty()
            && self
                .rates
                .iter()
                .filter(|r| r.statistic == "bounded")
                .all(|r| r.consistent)
    }

    /// The smallest spp at which `statistic` reached the power target on `scene`/`distortion`.
    #[must_use]
    pub fn detection_spp(&self, scene: &str, distortion: &str, statistic: &str) -> Option<u32> {
        self.power
            .iter()
            .filter(|r| r.scene == scene && r.distortion == distortion && r.statistic == statistic)
            .find(|r| f64::from(r.rejections) >= POWER_TARGET * f64::from(r.trials))
            .map(|r| r.spp)
    }

    /// Markdown tables: false alarms and power. The first line is a fixed heading: the guard
    /// against replacing files camsim did not write recognises its text outputs by their first
    /// line, so a line with the run's time or revision made every rerun refuse its own report.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "{REPORT_HEADING}\n\nGenerated by `{}` at revision `{}`, base seed {}, {:.0} s wall.\n\n",
            self.command,
            self.revision.as_deref().unwrap_or("unknown"),
            self.seed,
            self.wall_s
        );
        s.push_str(
            "### False alarms on correct pairs: rejections / pairs (95 % Clopper–Pearson interval; ✗ = rate > α at 1e-3)\n\n\
             | scene | spp A/B | α | bounded | normal |\n|---|---|---|---|---|\n",
        );
        let cell = |r: &RateRow| {
            format!(
                "{}/{} ({:.3}–{:.3}){}",
                r.rejections,
                r.trials,
                r.interval.0,
                r.interval.1,
                if r.consistent { "" } else { " ✗" }
            )
        };
        for r in self.rates.iter().filter(|r| r.statistic == "bounded") {
            let normal = self.rates.iter().find(|n| {
                n.statistic == "normal"
                    && n.scene == r.scene
                    && (n.spp_a, n.spp_b) == (r.spp_a, r.spp_b)
                    && n.alpha == r.alpha
            });
            s += &format!(
                "| `{}` | {}/{} | {} | {} | {} |\n",
                r.scene,
                r.spp_a,
                r.spp_b,
                r.alpha,
                cell(r),
                normal.map(cell).unwrap_or_default()
            );
        }
        if !self.power.is_empty() {
            s += &format!(
                "\n### Power at α = {POWER_ALPHA}: rejections / pairs (B distorted, both at the spp)\n\n\
                 | scene | distortion | spp | bounded | normal |\n|---|---|---|---|---|\n"
            );
            for r in self.power.iter().filter(|r| r.statistic == "bounded") {
                let n = self.power.iter().find(|n| {
                    n.statistic == "normal"
                        && n.scene == r.scene
                        && n.distortion == r.distortion
                        && n.spp == r.spp
                });
                s += &format!(
                    "| `{}` | {} | {} | {}/{} | {} |\n",
                    r.scene,
                    r.distortion,
                    r.spp,
                    r.rejections,
                    r.trials,
                    n.map(|n| format!("{}/{}", n.rejections, n.trials))
                        .unwrap_or_default()
                );
            }
            s += &format!(
                "\n### Smallest spp at ≥ {:.0} % power\n\n| scene | distortion | bounded | normal |\n|---|---|---|---|\n",
                100.0 * POWER_TARGET
            );
            let mut keys: Vec<(&str, &str)> = self
                .power
                .iter()
                .map(|r| (r.scene.as_str(), r.distortion.as_str()))
                .collect();
            keys.dedup();
            let show = |x: Option<u32>| x.map_or_else(|| "> ladder".into(), |n| n.to_string());
            for (scene, d) in keys {
                s += &format!(
                    "| `{scene}` | {d} | {} | {} |\n",
                    show(self.detection_spp(scene, d, "bounded")),
                    show(self.detection_spp(scene, d, "normal"))
                );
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

    /// Found by the kill campaign: a rerun of `validate --suite compare` into its own folder
    /// refused to replace `compare.md` whenever the wall time (or revision) in its first line
    /// differed.
    #[test]
    fn the_reports_first_line_is_the_same_for_every_run() {
        let run = |wall_s, command: &str, revision: Option<&str>| CompareStudyReport {
            wall_s,
            command: command.into(),
            revision: revision.map(Into::into),
            ..Default::default()
        };
        let first = |r: CompareStudyReport| r.markdown().lines().next().unwrap().to_owned();
        let a = first(run(1.0, "camsim validate --suite compare", Some("a511262")));
        let b = first(run(2.0, "camsim validate --suite compare --quick", None));
        assert_eq!(a, b);
        assert_eq!(a, REPORT_HEADING);
    }
}
