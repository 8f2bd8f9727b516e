//! Mitsuba group: the stored references' manifest, camsim renders compared with them, and the
//! CoC equivalence table (`validation/coc_table.csv`), all read under the data root.
//!
//! The mean z² of a comparison and the CoC table are goodness-of-fit checks inside the suite's one
//! Šidák split: each receives the per-check level `α₁` as its own family level. The pixel rule
//! (≥ `REQUIRED_PASS_FRACTION` of pixels within |z| ≤ the bound at `α₁`) has no proven
//! false-alarm rate, so it is an uncalibrated check outside the split. The seed-variant and
//! shader-form rows are power twins of the CoC table.

use super::reference::{
    COC_TABLE, COMPARE_SPP, CocRow, MANIFEST, REFERENCE_SCENES, check_manifest,
    compare_scene_with_reference, critical_t, judge_formula, read_coc_table,
};
use super::{CheckKind, Outcome, Planned, case_seed};
use camsim::optics::ThinLens;
use camsim::oracle::pair::{PairRounding, PairVerdict};
use camsim::oracle::rounding::Accumulator;
use camsim::oracle::{convert::layered_from_scene, image::integrate_image};
use camsim::scene::Scene;
use statrs::distribution::{ContinuousCDF, Normal};
use std::path::{Path, PathBuf};

/// Mitsuba 3's render-test rule, kept for render-against-render comparisons only (the stored
/// Mitsuba references): at least this fraction of entries within the per-entry threshold. With
/// variances estimated from the renders' own batches the z-scores are heavier-tailed than normal, so
/// neither this nor `Verdict::passed` is calibrated here; the oracle's exact judge (`check_image`)
/// does not use it.
pub const REQUIRED_PASS_FRACTION: f64 = 0.9975;

const GROUP: &str = "mitsuba";

/// Batches behind each measured CoC diameter (its standard error), `validation/coc_table.csv`.
const COC_BATCHES: u32 = 16;

/// Plan the Mitsuba group.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64, root: &Path) {
    plans.push(Planned::new(
        GROUP,
        "reference manifest sha256",
        CheckKind::Exact,
        {
            let root = root.to_path_buf();
            move |_| match check_manifest(&root) {
                Ok(n) => Outcome::Measured {
                    error: 0.0,
                    tolerance: 0.0,
                    detail: format!("{n} files match {MANIFEST}"),
                },
                Err(e) => Outcome::Error(e),
            }
        },
    ));
    for name in REFERENCE_SCENES {
        // One render, judged by the pixel rule (uncalibrated, outside the α split) and, where
        // calibrated, by its mean z² (in the split); they share the render and its seed.
        let seed = case_seed(base_seed, GROUP, name);
        let mut statistics = vec![Statistic::PixelFraction];
        if MEAN_Z2_SCENES.contains(&name) {
            statistics.push(Statistic::MeanZ2);
        }
        let checks = statistics
            .iter()
            .map(|s| {
                let check = format!("{name}: camsim render vs stored Mitsuba reference ({s})");
                (check, s.kind())
            })
            .collect();
        let root = root.to_path_buf();
        plans.push(Planned::several(GROUP, checks, move |alpha1| {
            let c = compare(&root, name, None, seed, alpha1);
            statistics
                .iter()
                .map(|&s| judge_comparison(name, &c, s))
                .collect()
        }));
    }
    // Power twin of the mean-z² test: a CoC 3 % too large, which the pixel rule lets through.
    let check = format!(
        "{TWIN_SCENE}: camsim with a {:.0}% larger aperture vs Mitsuba (mean z², power twin)",
        100.0 * (TWIN_APERTURE_SCALE - 1.0)
    );
    let seed = case_seed(base_seed, GROUP, &check);
    let twin_root = root.to_path_buf();
    plans.push(Planned::new(
        GROUP,
        check,
        CheckKind::PowerTwin,
        move |alpha1| {
            let c = compare(
                &twin_root,
                TWIN_SCENE,
                Some(TWIN_APERTURE_SCALE),
                seed,
                alpha1,
            );
            judge_comparison(TWIN_SCENE, &c, Statistic::MeanZ2)
        },
    ));
    plans.push(Planned::new(
        GROUP,
        "CoC table: camsim signed_coc_px vs Mitsuba (max |t|)",
        CheckKind::GoodnessOfFit,
        {
            let root = root.to_path_buf();
            move |alpha1| coc_table(&root, 0, alpha1)
        },
    ));
    for (k, name) in [(1, "seed variant"), (2, "shader form")] {
        let root = root.to_path_buf();
        plans.push(Planned::new(
            GROUP,
            format!("CoC table: {name} rejected where distinguishable"),
            CheckKind::PowerTwin,
            move |alpha1| coc_table(&root, k, alpha1),
        ));
    }
}

/// The scene of the mean-z² twin and its aperture scale. The mean z² grows as the square of the
/// CoC error: measured ≈ 1.15 at 2 % (about the detection threshold at the default α₁), ≈ 1.3 at
/// 3 %, while the pixel rule passes both.
const TWIN_SCENE: &str = "mitsuba_dof_layers";
const TWIN_APERTURE_SCALE: f64 = 1.03;

/// Reference scenes whose mean z² is judged: in the oracle's exact class, so every entry's exact
/// one-sample variance and fourth moment are known, and the entries whose means are provably
/// near normal can be selected without looking at either image. The others have no such law
/// (`mitsuba_conventions`: sub-pixel emitters of radiance 50–2000, where z is dominated by rare
/// bright hits and `E[z²]` is not 1; `mitsuba_dof_mixed`: spheres; `mitsuba_checker`: a rotated
/// rectangle), so they are judged by the pixel rule only and their mean z² is printed.
pub const MEAN_Z2_SCENES: [&str; 1] = ["mitsuba_dof_layers"];

/// Largest excess kurtosis `(κ₁ − 3)/B` of a Mitsuba batch mean (`B` = samples per batch) for an
/// entry to count as near normal in the mean-z² test.
pub const MAX_BATCH_EXCESS_KURTOSIS: f64 = 0.1;

/// Bounds on `E[z²]` for a selected entry of two correct renders: `z` is a difference of two
/// near-normal means over the root of two unbiased variance estimates, camsim's from 1024
/// samples and Mitsuba's from the spread of 32 batch means (31 dof). Jensen gives `E[z²] ≥ 1`
/// up to the rounding floor and O(1/N) terms (the lower bound leaves 1 % for them); the worst
/// case, Mitsuba's variance dominant, is Student-t with 31 dof, `E[t²] = 31/29`.
pub const MEAN_Z2_RANGE: (f64, f64) = (0.99, 31.0 / 29.0);

/// Fewest selected pixels for which the mean-z² test runs.
const MIN_SELECTED_PIXELS: usize = 100;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Statistic {
    PixelFraction,
    MeanZ2,
}

impl Statistic {
    /// The pixel rule's false-alarm rate is not proven, so it takes no share of α.
    fn kind(self) -> CheckKind {
        match self {
            Statistic::PixelFraction => CheckKind::Uncalibrated,
            Statistic::MeanZ2 => CheckKind::GoodnessOfFit,
        }
    }
}

impl std::fmt::Display for Statistic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Statistic::PixelFraction => "failing pixel fraction, uncalibrated",
            Statistic::MeanZ2 => "mean z² of near-normal entries",
        })
    }
}

/// A render compared with the stored reference, with the scene it was judged against.
struct Compared {
    root: PathBuf,
    scene: Scene,
    comparison: PairVerdict,
}

/// camsim's render of reference scene `name` (seed `seed`, aperture diameter scaled by
/// `aperture_scale` for twins) against the stored Mitsuba render, at family level `alpha1`.
fn compare(
    root: &Path,
    name: &str,
    aperture_scale: Option<f64>,
    seed: u64,
    alpha1: f64,
) -> Result<Compared, String> {
    let scene =
        Scene::load(&root.join(format!("data/scenes/{name}.json"))).map_err(|e| e.to_string())?;
    let mut rendered = scene.clone();
    if let Some(k) = aperture_scale {
        let lens = scene.camera.lens;
        rendered.camera.lens = ThinLens::new(
            lens.focal_length_m(),
            k * lens.aperture_diameter_m(),
            lens.focus_distance_m(),
        )
        .map_err(|e| e.to_string())?;
    }
    let exr = root.join(format!("data/mitsuba/{name}.exr"));
    let comparison = compare_scene_with_reference(&rendered, &exr, COMPARE_SPP, seed, alpha1)?;
    Ok(Compared {
        root: root.to_path_buf(),
        scene,
        comparison,
    })
}

/// One statistic of a comparison as an outcome.
fn judge_comparison(name: &str, c: &Result<Compared, String>, statistic: Statistic) -> Outcome {
    let c = match c {
        Ok(c) => c,
        Err(e) => return Outcome::Error(e.clone()),
    };
    let r = &c.comparison;
    match statistic {
        Statistic::PixelFraction => Outcome::Judged {
            statistic: 1.0 - r.verdict.pass_fraction,
            p_value: None,
            rejected: r.verdict.pass_fraction < REQUIRED_PASS_FRACTION,
            detail: format!(
                "uncalibrated rule, outside the α split: camsim {COMPARE_SPP} spp vs Mitsuba: {:.4} \
                 of pixels within |z| ≤ {:.2} (need ≥ {REQUIRED_PASS_FRACTION}); mean z² over all \
                 noisy entries {:.3}{}",
                r.verdict.pass_fraction,
                r.verdict.z_threshold,
                r.mean_z2_noisy,
                if MEAN_Z2_SCENES.contains(&name) {
                    ""
                } else {
                    " (not judged: no exact law for this scene)"
                }
            ),
        },
        Statistic::MeanZ2 => mean_z2_outcome(&c.root, &c.scene, r),
    }
}

/// Per-pixel mean z² over the near-normal entries of `scene` (selected from the oracle's exact
/// moments, never from the images).
fn selected_pixel_z2(root: &Path, scene: &Scene, r: &PairVerdict) -> Result<Vec<f64>, String> {
    let layered = layered_from_scene(scene).map_err(|e| e.to_string())?;
    let expected = integrate_image(&layered, 1e-4);
    let batch = reference_batch_size(root)?;
    // The comparison's own rounding model: camsim's f64 sums, the reference's f32 batch sums.
    let rounding = PairRounding {
        accumulators: [Accumulator::F64, Accumulator::Unknown],
        ..PairRounding::new([COMPARE_SPP, batch as u32])
    };
    let mut per_pixel = Vec::new();
    for (i, z) in r.verdict.z_image.iter().enumerate() {
        let (mut sum, mut count) = (0.0, 0usize);
        for (c, zc) in z.iter().enumerate() {
            let (v, c4) = (expected.variance_1spp[i][c], expected.central4(i, c));
            // Variance well above the rounding floor (so z is noise, not rounding), and a batch
            // mean whose excess kurtosis (κ₁ − 3)/B is small.
            let m = expected.mean[i][c];
            let floor = rounding.slack(m, m, c);
            if v / f64::from(COMPARE_SPP) > 100.0 * floor * floor
                && (c4 / (v * v) - 3.0) / batch <= MAX_BATCH_EXCESS_KURTOSIS
            {
                sum += zc * zc;
                count += 1;
            }
        }
        if count > 0 {
            per_pixel.push(sum / count as f64);
        }
    }
    Ok(per_pixel)
}

/// Samples per Mitsuba batch: manifest `spp / batches`.
fn reference_batch_size(root: &Path) -> Result<f64, String> {
    let text = std::fs::read_to_string(root.join(MANIFEST)).map_err(|e| e.to_string())?;
    let m: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    match (m["spp"].as_f64(), m["batches"].as_f64()) {
        (Some(spp), Some(b)) if spp > 0.0 && b > 0.0 => Ok(spp / b),
        _ => Err(format!("{MANIFEST}: no spp or batches")),
    }
}

/// Two-sided test that the mean z² of the selected pixels lies in [`MEAN_Z2_RANGE`]: a z-test of
/// the mean against its own standard error (pixels are independent, so the CLT applies to their
/// per-pixel means; channels of one pixel are averaged first because they are not),
/// `p = min(1, 2·min(p_low, p_high))`.
fn mean_z2_outcome(root: &Path, scene: &Scene, r: &PairVerdict) -> Outcome {
    let per_pixel = match selected_pixel_z2(root, scene, r) {
        Ok(v) => v,
        Err(e) => return Outcome::Error(e),
    };
    let m = per_pixel.len();
    if m < MIN_SELECTED_PIXELS {
        return Outcome::Error(format!(
            "only {m} near-normal pixels (need {MIN_SELECTED_PIXELS}) for the mean z²"
        ));
    }
    let mean = per_pixel.iter().sum::<f64>() / m as f64;
    let var = per_pixel.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (m - 1) as f64;
    let se = (var / m as f64).sqrt();
    let (lo, hi) = MEAN_Z2_RANGE;
    let normal = Normal::standard();
    let p_high = normal.sf((mean - hi) / se);
    let p_low = normal.cdf((mean - lo) / se);
    Outcome::PValue {
        statistic: mean,
        p_value: (2.0 * p_high.min(p_low)).min(1.0),
        detail: format!(
            "mean z² {mean:.4} ± {se:.4} over {m} pixels whose batch means are near normal \
             (excess kurtosis ≤ {MAX_BATCH_EXCESS_KURTOSIS}), null range [{lo}, {hi:.4}]; pixel \
             rule: {:.4} pass",
            r.verdict.pass_fraction
        ),
    }
}

fn coc_rows(root: &Path) -> Result<Vec<CocRow>, String> {
    match read_coc_table(root) {
        Ok(r) if !r.is_empty() => Ok(r),
        Ok(_) => Err(format!("{COC_TABLE} has no rows")),
        Err(e) => Err(e),
    }
}

/// Formula `k` (0 camsim, 1 seed variant, 2 shader form) against the measured CoC table, with
/// the Student-t critical value at family level `alpha1` over every comparison of the table.
fn coc_table(root: &Path, k: usize, alpha1: f64) -> Outcome {
    let rows = match coc_rows(root) {
        Ok(r) => r,
        Err(e) => return Outcome::Error(e),
    };
    let t = critical_t(rows.len() * 6, alpha1, COC_BATCHES);
    let v = judge_formula(&rows, k, t, 1.0);
    if k == 0 {
        return Outcome::Judged {
            statistic: v.worst_t,
            p_value: None,
            // NaN (a row that could not be evaluated) rejects.
            rejected: v.worst_t.is_nan() || v.worst_t > t,
            detail: format!(
                "{} rows, worst |t| {:.3} vs critical {t:.3}, worst relative error {:.3}%",
                rows.len(),
                v.worst_t,
                100.0 * v.worst_rel_error
            ),
        };
    }
    let missed = v.distinguishable - v.rejected_where_distinguishable;
    Outcome::Judged {
        statistic: missed as f64,
        p_value: None,
        rejected: v.distinguishable > 0 && missed == 0,
        detail: format!(
            "{} of {} distinguishable comparisons rejected (critical |t| {t:.3}), worst relative \
             error {:.1}%",
            v.rejected_where_distinguishable,
            v.distinguishable,
            100.0 * v.worst_rel_error
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Planning only (nothing runs): the pixel rule is uncalibrated and outside the α split; the
    /// mean z² and the CoC table are the group's goodness-of-fit checks.
    #[test]
    fn only_calibrated_statistics_take_a_share_of_alpha() {
        let mut plans = Vec::new();
        plan(&mut plans, 0, Path::new("/nonexistent"));
        let checks: Vec<_> = plans.iter().flat_map(|p| p.checks.iter()).collect();
        let of = |k: CheckKind| checks.iter().filter(|(_, kind)| *kind == k).count();
        assert_eq!(of(CheckKind::Uncalibrated), REFERENCE_SCENES.len());
        assert!(
            checks
                .iter()
                .filter(|(n, _)| n.contains("failing pixel fraction"))
                .all(|(_, k)| *k == CheckKind::Uncalibrated)
        );
        assert_eq!(of(CheckKind::GoodnessOfFit), MEAN_Z2_SCENES.len() + 1);
        assert_eq!(super::super::fit_count(&plans), MEAN_Z2_SCENES.len() + 1);
    }
}
