//! The calibration suite's figures: per scene, the false-alarm rate against spp (one series per
//! sampler and α, Clopper–Pearson 95 % intervals, a dashed line at each α) and the power
//! against spp per distortion twin (intervals, the power target).

use super::calibration::{CalibrationReport, POWER_ALPHA, POWER_TARGET, clopper_pearson};
use crate::figure::{Axis, Legend, LineChart, Marker, Reference, Series, write_figure};
use camsim::io::IoError;
use std::path::{Path, PathBuf};

/// A figure's file name for `prefix`, `scene` and `kind`: scenes under `data/scenes/` subfolders
/// (`bench/lambert_lights`) are named with `-` for `/`, so every figure lands in `dir` itself.
pub(super) fn figure_path(dir: &Path, prefix: &str, scene: &str, kind: &str) -> PathBuf {
    dir.join(format!(
        "{prefix}-{}-{kind}",
        scene.replace(['/', '\\'], "-")
    ))
}

/// The distinct strings of `items`, in first-seen order.
pub(super) fn distinct(items: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for s in items {
        if !v.contains(&s) {
            v.push(s);
        }
    }
    v
}

/// The y axis of every rejection-rate figure.
pub(super) fn rate_axis() -> Axis {
    Axis::linear("rejection rate (1), 95 % Clopper–Pearson")
}

/// A dashed line at each level α.
pub(super) fn alpha_lines(alphas: &[f64]) -> Vec<Reference> {
    alphas
        .iter()
        .map(|&a| Reference {
            name: format!("α = {a}"),
            y: a,
        })
        .collect()
}

/// The dashed line at the power target.
pub(super) fn power_target_line() -> Vec<Reference> {
    vec![Reference {
        name: format!("power target {POWER_TARGET}"),
        y: POWER_TARGET,
    }]
}

/// A cross at (known-shift spp, power target) per twin of `scene` in its curve's colour: where a
/// z-test that knows the distorted mean image reaches the target (one legend entry for all).
fn known_shift_marks(r: &CalibrationReport, scene: &str, twins: &[Series]) -> Vec<Series> {
    let mut marks: Vec<Series> = twins
        .iter()
        .enumerate()
        .filter_map(|(k, twin)| {
            let spp = r
                .references
                .iter()
                .find(|x| x.scene == scene && x.distortion == twin.name)?
                .known_shift_spp?;
            let mut mark = Series::new("", vec![(spp, POWER_TARGET)], Marker::Crosses);
            mark.colour = Some(k);
            Some(mark)
        })
        .collect();
    if let Some(first) = marks.first_mut() {
        first.name = "known-shift z-test reaches the target (× in each twin's colour)".into();
    }
    marks
}

/// Write `calibration-SCENE-false-alarm` and `calibration-SCENE-power` (PNG + SVG) into `dir`.
///
/// # Errors
/// The OS's, or a drawing failure.
pub fn write_calibration_figures(
    dir: &Path,
    r: &CalibrationReport,
) -> Result<Vec<PathBuf>, IoError> {
    camsim::io::create_dir_all(dir)?;
    let mut paths = Vec::new();
    for scene in distinct(r.rates.iter().map(|x| x.scene.clone())) {
        let rows: Vec<_> = r.rates.iter().filter(|x| x.scene == scene).collect();
        let mut series = Vec::new();
        let mut alphas: Vec<f64> = Vec::new();
        for sampler in distinct(rows.iter().map(|x| x.sampler.clone())) {
            for alpha in super::calibration::ALPHAS {
                let cell: Vec<_> = rows
                    .iter()
                    .filter(|x| x.sampler == sampler && x.alpha == alpha)
                    .collect();
                if cell.is_empty() {
                    continue;
                }
                alphas.push(alpha);
                let mut s = Series::new(
                    &format!("{sampler}, α = {alpha}"),
                    cell.iter()
                        .map(|x| {
                            (
                                f64::from(x.spp),
                                f64::from(x.rejections) / f64::from(x.trials),
                            )
                        })
                        .collect(),
                    Marker::LinePoints,
                );
                s.intervals = cell.iter().map(|x| x.interval).collect();
                series.push(s);
            }
        }
        alphas.dedup();
        let chart = LineChart {
            title: format!("{scene}: false-alarm rate of correct renders"),
            x: Axis::log("samples per pixel (spp)"),
            y: rate_axis(),
            series,
            references: alpha_lines(&alphas),
            size: (680, 440),
            legend: Legend::UpperRight,
        };
        paths.extend(write_figure(
            &figure_path(dir, "calibration", &scene, "false-alarm"),
            &chart,
        )?);
    }
    for scene in distinct(r.power.iter().map(|x| x.scene.clone())) {
        let rows: Vec<_> = r.power.iter().filter(|x| x.scene == scene).collect();
        let series = distinct(rows.iter().map(|x| x.distortion.clone()))
            .into_iter()
            .map(|d| {
                let cell: Vec<_> = rows.iter().filter(|x| x.distortion == d).collect();
                let mut s = Series::new(
                    &d,
                    cell.iter()
                        .map(|x| {
                            (
                                f64::from(x.spp),
                                f64::from(x.rejections) / f64::from(x.trials),
                            )
                        })
                        .collect(),
                    Marker::LinePoints,
                );
                s.intervals = cell
                    .iter()
                    .map(|x| clopper_pearson(x.rejections, x.trials, 0.05))
                    .collect();
                s
            })
            .collect();
        let mut series: Vec<Series> = series;
        series.extend(known_shift_marks(r, &scene, &series));
        let chart = LineChart {
            title: format!("{scene}: power against distortion twins (α = {POWER_ALPHA})"),
            x: Axis::log("samples per pixel (spp)"),
            y: rate_axis().over(0.0, 1.05),
            series,
            references: power_target_line(),
            size: (680, 440),
            legend: Legend::LowerRight,
        };
        paths.extend(write_figure(
            &figure_path(dir, "calibration", &scene, "power"),
            &chart,
        )?);
    }
    Ok(paths)
}
