//! Two-level test of check-image's pseudo-randomised PIT (`camsim validate --suite pit`).
//!
//! check-image draws the PIT uniforms of its global χ² from a seed hashed from the image's
//! values (`JudgeOptions::pit_seed` unset), not from fresh randomness. The global test
//! is valid when, over correct renders, each channel's global p-value is super-uniform:
//! `P(p ≤ t) ≤ t` for every `t`. This suite measures that: K correct camsim renders per row (one
//! scene at one spp), judged as check-image judges camsim's files, and the one-sided
//! Kolmogorov–Smirnov statistic `D⁻ = max_i (i/K − p₍ᵢ₎)` of each channel's K global p-values.
//! Its p-value is Massart's (1990) bound `P(D⁻ ≥ d) ≤ exp(−2Kd²)`, valid for every K, so the test
//! is conservative; a row passes when each channel's bound is at or above the Šidák level for
//! [`PitOptions::alpha`] over every channel of every correct row. The two-sided asymptotic KS
//! p-value (`camsim::stats::ks`) is reported too: it also sees p-values that are *too large*
//! (a conservative global test), which the guarantee allows.
//!
//! Power twins: `oracle_occlusion` rendered with a wrong aperture at 16 spp, where single verdicts
//! rarely fail but the global p-values lean to 0; the one-sided statistic must catch them at the
//! same level. One informational row judges with a fixed PIT seed (0) for every render, the
//! behaviour before the seed was hashed from the image.

use super::calibration::{Distortion, RENDERER_ACCUMULATOR, render_rgb, scene_key};
use camsim::image::SamplerKind;
use camsim::oracle::convert::layered_from_scene;
use camsim::oracle::judge::{JudgeOptions, check_image_with, integrate_resolved};
use camsim::render::process_cpu_s;
use camsim::sampling::rng::hash_keys;
use camsim::scene::Scene;
use camsim::stats::sidak::sidak;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The report format; bumped when a field changes meaning.
pub const SCHEMA: &str = "camsim-pit/1";
/// Default renders per row.
pub const DEFAULT_TRIALS: u32 = 2000;
/// Bins of the stored histogram of each channel's p-values.
pub const HISTOGRAM_BINS: usize = 20;

/// What a row renders and how it is judged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum RowKind {
    /// Correct renders, PIT seed hashed from each image (check-image's default): the claim.
    Correct,
    /// Renders with a wrong lens (the power twin), judged against the correct scene.
    Twin,
    /// Correct renders judged with PIT seed 0 for every image (informational).
    FixedSeed,
}

/// A twin row: which scene, which error, at which spp.
#[derive(Debug, Clone)]
pub struct TwinSpec {
    /// Scene name.
    pub scene: String,
    /// The error in the rendered lens.
    pub distortion: Distortion,
    /// Samples per pixel.
    pub spp: u32,
}

/// What to run.
#[derive(Debug, Clone)]
pub struct PitOptions {
    /// Scenes of the correct rows.
    pub scenes: Vec<String>,
    /// spp of the correct rows.
    pub spp: Vec<u32>,
    /// Renders per row, ≥ 2.
    pub trials: u32,
    /// Family-wise level over the correct rows' channels.
    pub alpha: f64,
    /// Power twins.
    pub twins: Vec<TwinSpec>,
    /// Loosest oracle tolerance (tightened per spp as check-image does).
    pub tolerance: f64,
    /// Base seed.
    pub seed: u64,
    /// Folder holding the scene files.
    pub scene_dir: PathBuf,
}

impl PitOptions {
    /// The default study over `root/data/scenes`: three scenes at their own sizes (32×24 and
    /// 24×16 px) at 1 and 16 spp, 2000 renders per row, α = 1e-4, two aperture twins on
    /// `oracle_occlusion` at 16 spp: +2 % (caught by far) and +1 % (at the threshold: the
    /// committed run's bounds are 1.6e-4…1.2e-3, just above the level, so not caught).
    #[must_use]
    pub fn for_data_root(root: &Path) -> Self {
        let twin = |e: f64| TwinSpec {
            scene: "oracle_occlusion".into(),
            distortion: Distortion::ApertureScale(e),
            spp: 16,
        };
        Self {
            scenes: vec![
                "oracle_circle_far".into(),
                "oracle_motion_box".into(),
                "oracle_occlusion".into(),
            ],
            spp: vec![1, 16],
            trials: DEFAULT_TRIALS,
            alpha: 1e-4,
            twins: vec![twin(0.02), twin(0.01)],
            tolerance: 1e-5,
            seed: 0,
            scene_dir: root.join("data/scenes"),
        }
    }
}

/// One channel's K global p-values, summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelResult {
    /// Channel 0..3 (R, G, B).
    pub channel: usize,
    /// Renders whose global test had at least one entry in this channel.
    pub n: u32,
    /// `max_i (i/n − p₍ᵢ₎)` over the sorted p-values (0 if none lie left of the diagonal).
    pub d_minus: f64,
    /// Massart's bound `min(1, exp(−2n·D⁻²))` on the one-sided p-value.
    pub p_one_sided: f64,
    /// Two-sided asymptotic KS p-value against U(0, 1).
    pub p_two_sided: f64,
    /// Mean of the p-values (0.5 for uniform ones).
    pub mean_p: f64,
    /// Counts of the p-values in [j/BINS, (j+1)/BINS).
    pub histogram: Vec<u32>,
}

/// One row: a scene at an spp, its kind, and its three channels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PitRow {
    /// Scene name.
    pub scene: String,
    /// Samples per pixel.
    pub spp: u32,
    /// What was rendered and how it was judged.
    pub kind: RowKind,
    /// The twin's distortion label, if a twin.
    pub distortion: Option<String>,
    /// Renders.
    pub trials: u32,
    /// Renders whose verdict failed at the family level (informational).
    pub verdicts_failed: u32,
    /// Per channel.
    pub channels: Vec<ChannelResult>,
    /// Correct and fixed-seed rows: every channel's one-sided bound ≥ the level. Twins: some
    /// channel's bound < the level (caught).
    pub passed: bool,
}

/// The results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PitReport {
    /// [`SCHEMA`].
    pub schema: String,
    /// The git revision the binary was built from.
    pub revision: Option<String>,
    /// The command line.
    pub command: String,
    /// The accumulation model every render was judged under.
    pub accumulator: String,
    /// Family-wise level.
    pub alpha: f64,
    /// Šidák level per channel test (α over the correct rows' channels).
    pub level: f64,
    /// The level each render's verdict was taken at (`verdicts_failed`).
    pub verdict_alpha: f64,
    /// Rows.
    pub rows: Vec<PitRow>,
    /// What could not be run.
    pub errors: Vec<String>,
    /// Wall seconds.
    pub wall_s: f64,
    /// Process CPU seconds.
    pub cpu_s: f64,
}

/// The verdict level of each render (informational count of failures).
const VERDICT_ALPHA: f64 = 0.01;

/// `D⁻` and Massart's bound of p-values `p` against U(0, 1).
#[must_use]
pub fn one_sided_ks(p: &[f64]) -> (f64, f64) {
    let mut sorted = p.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len() as f64;
    let d = sorted
        .iter()
        .enumerate()
        .map(|(i, &x)| (i as f64 + 1.0) / n - x)
        .fold(0.0, f64::max);
    (d, (-2.0 * n * d * d).exp().min(1.0))
}

fn channel_result(channel: usize, p: &[f64]) -> ChannelResult {
    let (d_minus, p_one_sided) = one_sided_ks(p);
    let p_two_sided = camsim::stats::ks::ks_test_cdf(p, |x| x.clamp(0.0, 1.0), 0.0, 1.0, 0.5)
        .map_or(f64::NAN, |o| o.p_value);
    let mut histogram = vec![0u32; HISTOGRAM_BINS];
    for &x in p {
        histogram[((x * HISTOGRAM_BINS as f64) as usize).min(HISTOGRAM_BINS - 1)] += 1;
    }
    ChannelResult {
        channel,
        n: p.len() as u32,
        d_minus,
        p_one_sided,
        p_two_sided,
        mean_p: p.iter().sum::<f64>() / p.len().max(1) as f64,
        histogram,
    }
}

struct RowSpec<'a> {
    scene: &'a str,
    spp: u32,
    kind: RowKind,
    distortion: Option<Distortion>,
}

fn run_row(o: &PitOptions, spec: &RowSpec<'_>, level: f64) -> Result<PitRow, String> {
    let path = o.scene_dir.join(format!("{}.json", spec.scene));
    let scene = Scene::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let layered = layered_from_scene(&scene).map_err(|e| format!("{}: {e}", spec.scene))?;
    let expected =
        integrate_resolved(&layered, o.tolerance, spec.spp).map_err(|e| e.to_string())?;
    let rendered = match spec.distortion {
        Some(d) => d.apply(&scene)?,
        None => scene,
    };
    let judge = JudgeOptions {
        accumulator: RENDERER_ACCUMULATOR,
        pit_seed: (spec.kind == RowKind::FixedSeed).then_some(0),
        ..JudgeOptions::new(spec.spp, VERDICT_ALPHA)
    };
    let kind_key = spec.distortion.map_or(spec.kind as u64, |d| d.key());
    let mut p: [Vec<f64>; 3] = Default::default();
    let mut failed = 0;
    for i in 0..o.trials {
        let keys = [
            scene_key(spec.scene),
            0x0050_4954,
            u64::from(spec.spp),
            kind_key,
            u64::from(i),
        ];
        let img = render_rgb(
            &rendered,
            spec.spp,
            hash_keys(o.seed, &keys),
            SamplerKind::Independent,
        );
        let v = check_image_with(&expected, &img, &judge);
        failed += u32::from(!v.passed);
        for (c, t) in v.channels.iter().enumerate() {
            if t.dof > 0 {
                p[c].push(t.p_value);
            }
        }
    }
    let channels: Vec<ChannelResult> = (0..3)
        .filter(|&c| p[c].len() >= 2)
        .map(|c| channel_result(c, &p[c]))
        .collect();
    let caught = channels.iter().any(|c| c.p_one_sided < level);
    Ok(PitRow {
        scene: spec.scene.into(),
        spp: spec.spp,
        kind: spec.kind,
        distortion: spec.distortion.map(|d| d.label()),
        trials: o.trials,
        verdicts_failed: failed,
        channels,
        passed: if spec.kind == RowKind::Twin {
            caught
        } else {
            !caught
        },
    })
}

/// Run the study; `progress` is told each finished row.
pub fn run(o: &PitOptions, command: &str, progress: &mut dyn FnMut(&str)) -> PitReport {
    let (wall, cpu) = (std::time::Instant::now(), process_cpu_s());
    let mut specs: Vec<RowSpec<'_>> = Vec::new();
    for scene in &o.scenes {
        for &spp in &o.spp {
            specs.push(RowSpec {
                scene,
                spp,
                kind: RowKind::Correct,
                distortion: None,
            });
        }
    }
    let tests = 3 * specs.len();
    if let (Some(scene), Some(&spp)) = (o.scenes.first(), o.spp.first()) {
        specs.push(RowSpec {
            scene,
            spp,
            kind: RowKind::FixedSeed,
            distortion: None,
        });
    }
    for t in &o.twins {
        specs.push(RowSpec {
            scene: &t.scene,
            spp: t.spp,
            kind: RowKind::Twin,
            distortion: Some(t.distortion),
        });
    }
    let level = sidak(o.alpha, tests.max(1));
    let mut report = PitReport {
        schema: SCHEMA.into(),
        revision: camsim::io::git_revision(),
        command: command.into(),
        accumulator: RENDERER_ACCUMULATOR.name().into(),
        alpha: o.alpha,
        level,
        verdict_alpha: VERDICT_ALPHA,
        rows: Vec::new(),
        errors: Vec::new(),
        wall_s: 0.0,
        cpu_s: 0.0,
    };
    for spec in &specs {
        match run_row(o, spec, level) {
            Ok(row) => {
                progress(&format!(
                    "{} {} spp {:?}: one-sided p {}",
                    row.scene,
                    row.spp,
                    row.kind,
                    row.channels
                        .iter()
                        .map(|c| format!("{:.3e}", c.p_one_sided))
                        .collect::<Vec<_>>()
                        .join(" / ")
                ));
                report.rows.push(row);
            }
            Err(e) => {
                progress(&format!("{} {} spp: {e}", spec.scene, spec.spp));
                report.errors.push(e);
            }
        }
    }
    report.wall_s = wall.elapsed().as_secs_f64();
    report.cpu_s = process_cpu_s() - cpu;
    report
}

impl PitReport {
    /// Nothing failed to run, every correct row passes and at least one twin is caught. The
    /// twins span the test's reach (the smaller error may sit below it), and the fixed-seed row
    /// is informational.
    #[must_use]
    pub fn passed(&self) -> bool {
        let of = |kind: RowKind| self.rows.iter().filter(move |r| r.kind == kind);
        self.errors.is_empty()
            && of(RowKind::Correct).count() > 0
            && of(RowKind::Correct).all(|r| r.passed)
            && of(RowKind::Twin).any(|r| r.passed)
    }

    /// The Markdown, made from the report's fields alone.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = "# check-image's pseudo-randomised PIT: two-level test\n\n".to_string();
        let _ = writeln!(
            s,
            "Generated by `{}` at revision `{}` (report `{}`; the Markdown is made from `pit.json` alone). Each row: correct camsim renders (independent sampler, the scene's own size) judged as check-image judges camsim's files (`--accumulator {}`, PIT seed hashed from each image unless stated), and each channel's global p-values tested against U(0, 1). One-sided: Massart's bound on P(D⁻ ≥ d), which tests the guarantee P(p ≤ t) ≤ t; a correct row passes when every channel's bound is ≥ {:.3e} (Šidák for α = {:e} over the correct rows' channels), a twin passes when it is caught below that level. Two-sided: the asymptotic KS p-value (informational; it also flags p-values that lean to 1, a conservative global test). Run: {:.0} s wall, {:.0} s CPU.\n",
            self.command,
            self.revision.as_deref().unwrap_or("unknown"),
            self.schema,
            self.accumulator,
            self.level,
            self.alpha,
            self.wall_s,
            self.cpu_s
        );
        s += "| scene | spp | rows' renders | kind | channel | n | D⁻ | one-sided p (bound) | two-sided KS p | mean p | verdicts failed at α = 0.01 | row |\n";
        s += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for r in &self.rows {
            let kind = match (&r.kind, &r.distortion) {
                (RowKind::Twin, Some(d)) => format!("twin: {d}"),
                (RowKind::FixedSeed, _) => "fixed PIT seed 0 (informational)".into(),
                _ => "correct".into(),
            };
            for c in &r.channels {
                let _ = writeln!(
                    s,
                    "| `{}` | {} | {} | {kind} | {} | {} | {:.4} | {:.3e} | {:.3e} | {:.3} | {} | {} |",
                    r.scene,
                    r.spp,
                    r.trials,
                    ["R", "G", "B"][c.channel.min(2)],
                    c.n,
                    c.d_minus,
                    c.p_one_sided,
                    c.p_two_sided,
                    c.mean_p,
                    r.verdicts_failed,
                    if r.passed { "ok" } else { "✗" }
                );
            }
        }
        let correct: Vec<&PitRow> = self
            .rows
            .iter()
            .filter(|r| r.kind == RowKind::Correct)
            .collect();
        let renders: u32 = correct.iter().map(|r| r.trials).sum();
        let _ = writeln!(
            s,
            "\n{} correct rows ({renders} renders): {} pass; {} twins: {} caught.",
            correct.len(),
            correct.iter().filter(|r| r.passed).count(),
            self.rows.iter().filter(|r| r.kind == RowKind::Twin).count(),
            self.rows
                .iter()
                .filter(|r| r.kind == RowKind::Twin && r.passed)
                .count()
        );
        for e in &self.errors {
            let _ = writeln!(s, "\nerror: {e}");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sided_ks_sees_mass_left_of_the_diagonal_only() {
        // Uniform grid: D⁻ = 1/n at most.
        let grid: Vec<f64> = (0..100).map(|i| (f64::from(i) + 1.0) / 100.0).collect();
        assert!(one_sided_ks(&grid).0 <= 1e-12);
        // All at 1 (the most conservative) is no violation; all at 0.9 is (P(p ≤ 0.9) = 1).
        assert_eq!(one_sided_ks(&[1.0; 50]).0, 0.0);
        assert!((one_sided_ks(&[0.9; 50]).0 - 0.1).abs() < 1e-12);
        // Twin: all at 0.1: D⁻ = 0.9, bound exp(−2·50·0.81).
        let (d, p) = one_sided_ks(&[0.1; 50]);
        assert!(
            (d - 0.9).abs() < 1e-12 && (p - (-81.0f64).exp()).abs() < 1e-40,
            "{d} {p}"
        );
    }
}
