//! The compare suite's figures, drawn like the calibration suite's: per scene, the false-alarm
//! rate of both statistics against spp (Clopper–Pearson 95 % intervals, a dashed line at each
//! α), and the power of both statistics against spp per distortion twin.

use super::calibration::{POWER_ALPHA, clopper_pearson};
use super::calibration_figures::{
    alpha_lines, distinct, figure_path, power_target_line, rate_axis,
};
use super::compare_study::{ALPHAS, CompareStudyReport, RateRow, STATISTICS};
use crate::figure::{Axis, Legend, LineChart, Marker, Series, write_figure};
use camsim::io::IoError;
use std::path::{Path, PathBuf};

fn rate_series(name: &str, rows: &[&RateRow], x: fn(&RateRow) -> f64, marker: Marker) -> Series {
    let mut s = Series::new(
        name,
        rows.iter()
            .map(|r| (x(r), f64::from(r.rejections) / f64::from(r.trials)))
            .collect(),
        marker,
    );
    s.intervals = rows.iter().map(|r| r.interval).collect();
    s
}

/// Equal-spp pairs as lines against their spp; pairs of unequal spp as points at the larger.
fn false_alarm_chart(scene: &str, rows: &[&RateRow]) -> LineChart {
    let mut series = Vec::new();
    for stat in STATISTICS {
        for alpha in ALPHAS {
            let cell = |equal: bool| -> Vec<&RateRow> {
                rows.iter()
                    .copied()
                    .filter(|r| r.statistic == stat && r.alpha == alpha)
                    .filter(|r| (r.spp_a == r.spp_b) == equal)
                    .collect()
            };
            let (same, mixed) = (cell(true), cell(false));
            if !same.is_empty() {
                let x = |r: &RateRow| f64::from(r.spp_a);
                series.push(rate_series(
                    &format!("{stat}, α = {alpha}"),
                    &same,
                    x,
                    Marker::LinePoints,
                ));
            }
            if !mixed.is_empty() {
                let x = |r: &RateRow| f64::from(r.spp_a.max(r.spp_b));
                series.push(rate_series(
                    &format!("{stat}, α = {alpha}, unequal spp (at the larger)"),
                    &mixed,
                    x,
                    Marker::Points,
                ));
            }
        }
    }
    LineChart {
        title: format!("{scene}: false-alarm rate of compare on correct pairs"),
        x: Axis::log("samples per pixel of each render (spp)"),
        y: rate_axis().over(0.0, 1.05),
        series,
        references: alpha_lines(&ALPHAS),
        size: (680, 440),
        legend: Legend::UpperRight,
    }
}

fn power_chart(scene: &str, r: &CompareStudyReport) -> LineChart {
    let rows: Vec<_> = r.power.iter().filter(|x| x.scene == scene).collect();
    let mut series = Vec::new();
    for d in distinct(rows.iter().map(|x| x.distortion.clone())) {
        for stat in STATISTICS {
            let cell: Vec<_> = rows
                .iter()
                .filter(|x| x.distortion == d && x.statistic == stat)
                .collect();
            if cell.is_empty() {
                continue;
            }
            let mut s = Series::new(
                &format!("{d}, {stat}"),
                cell.iter()
                    .map(|x| {
                        let rate = f64::from(x.rejections) / f64::from(x.trials);
                        (f64::from(x.spp), rate)
                    })
                    .collect(),
                Marker::LinePoints,
            );
            s.intervals = cell
                .iter()
                .map(|x| clopper_pearson(x.rejections, x.trials, 0.05))
                .collect();
            series.push(s);
        }
    }
    LineChart {
        title: format!("{scene}: power of compare against distortion twins (α = {POWER_ALPHA})"),
        x: Axis::log("samples per pixel of each render (spp)"),
        y: rate_axis().over(0.0, 1.05),
        series,
        references: power_target_line(),
        size: (680, 440),
        legend: Legend::LowerRight,
    }
}

/// Write `compare-SCENE-false-alarm` and `compare-SCENE-power` (PNG + SVG) into `dir`.
///
/// # Errors
/// The OS's, or a drawing failure.
pub fn write_compare_figures(dir: &Path, r: &CompareStudyReport) -> Result<Vec<PathBuf>, IoError> {
    camsim::io::create_dir_all(dir)?;
    let mut paths = Vec::new();
    for scene in distinct(r.rates.iter().map(|x| x.scene.clone())) {
        let rows: Vec<_> = r.rates.iter().filter(|x| x.scene == scene).collect();
        paths.extend(write_figure(
            &figure_path(dir, "compare", &scene, "false-alarm"),
            &false_alarm_chart(&scene, &rows),
        )?);
    }
    for scene in distinct(r.power.iter().map(|x| x.scene.clone())) {
        paths.extend(write_figure(
            &figure_path(dir, "compare", &scene, "power"),
            &power_chart(&scene, r),
        )?);
    }
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::compare_study::PowerRow;

    fn rate(statistic: &str, spp: (u32, u32), alpha: f64, rejections: u32) -> RateRow {
        RateRow {
            // A scene in a data/scenes subfolder, as compare's lambert_lights is.
            scene: "bench/s".into(),
            statistic: statistic.into(),
            spp_a: spp.0,
            spp_b: spp.1,
            alpha,
            trials: 50,
            rejections,
            interval: clopper_pearson(rejections, 50, 0.05),
            p_upper: 1.0,
            consistent: true,
        }
    }

    /// Every row is drawn, in one series per statistic, α and pair kind, and the files exist.
    #[test]
    fn every_row_is_drawn_and_written() {
        let mut r = CompareStudyReport::default();
        for stat in STATISTICS {
            for alpha in ALPHAS {
                for spp in [(1, 1), (16, 16), (16, 256)] {
                    r.rates.push(rate(stat, spp, alpha, 2));
                }
            }
            r.power.push(PowerRow {
                scene: "s".into(),
                distortion: "aperture +2%".into(),
                statistic: stat.into(),
                spp: 64,
                trials: 20,
                rejections: 19,
            });
        }
        let rows: Vec<_> = r.rates.iter().collect();
        let chart = false_alarm_chart("bench/s", &rows);
        assert_eq!(chart.series.len(), 8);
        let drawn: usize = chart.series.iter().map(|s| s.points.len()).sum();
        assert_eq!(drawn, r.rates.len());
        assert_eq!(power_chart("s", &r).series.len(), 2);
        let dir = std::env::temp_dir().join(format!("camsim-compare-fig-{}", std::process::id()));
        let paths = write_compare_figures(&dir, &r).unwrap();
        assert_eq!(paths.len(), 4, "{paths:?}");
        assert!(paths.iter().all(|p| p.metadata().unwrap().len() > 1000));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
