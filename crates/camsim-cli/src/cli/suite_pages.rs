//! The calibration and compare suites' pages: `figures/` (PNG + SVG) and `index.html` drawn from
//! a report, fresh or stored (`validate --suite calibration|compare --figures-from JSON`, which
//! redraws a campaign of hours in seconds).

use super::{CliError, EXIT_FAIL, EXIT_OK, html};
use camsim_lab::html::Row;
use camsim_lab::validate::calibration::{self, CalibrationReport};
use camsim_lab::validate::compare_study::CompareStudyReport;
use camsim_lab::validate::{self as lab};
use std::path::Path;

/// Write the calibration suite's figures and `index.html` into `out`.
pub(super) fn calibration_pages(
    out: &Path,
    report: &CalibrationReport,
    md: &str,
) -> Result<(), CliError> {
    let figures = out.join("figures");
    lab::write_calibration_figures(&figures, report)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    let checks = report
        .rates
        .iter()
        .map(|r| Row {
            group: r.scene.clone(),
            name: format!("{} {} spp α = {}", r.sampler, r.spp, r.alpha),
            statistic: Some(f64::from(r.rejections) / f64::from(r.trials)),
            p_value: Some(r.p_binomial),
            threshold: Some(calibration::CONSISTENCY_LEVEL),
            passed: r.consistent,
            detail: format!(
                "{}/{} rejected, 95 % CI [{:.4}, {:.4}]",
                r.rejections, r.trials, r.interval.0, r.interval.1
            ),
        })
        .chain(report.errors.iter().map(|e| Row {
            group: "errors".into(),
            name: e.clone(),
            ..Row::default()
        }))
        .collect();
    let title = "camsim validate --suite calibration";
    html::suite_report(out, title, checks, &figures, md).map(|_| ())
}

/// Write the compare suite's figures and `index.html` into `out`.
pub(super) fn compare_pages(
    out: &Path,
    report: &CompareStudyReport,
    md: &str,
) -> Result<(), CliError> {
    let figures = out.join("figures");
    lab::write_compare_figures(&figures, report).map_err(|e| CliError::Runtime(e.to_string()))?;
    let checks = report
        .rates
        .iter()
        .map(|r| Row {
            group: r.scene.clone(),
            name: format!(
                "{} {}+{} spp α = {}",
                r.statistic, r.spp_a, r.spp_b, r.alpha
            ),
            statistic: Some(f64::from(r.rejections) / f64::from(r.trials)),
            p_value: Some(r.p_upper),
            threshold: Some(calibration::CONSISTENCY_LEVEL),
            passed: r.consistent || r.statistic != "bounded",
            detail: format!(
                "{}/{} rejected, 95 % CI [{:.4}, {:.4}]",
                r.rejections, r.trials, r.interval.0, r.interval.1
            ),
        })
        .collect();
    let title = "camsim validate --suite compare";
    html::suite_report(out, title, checks, &figures, md).map(|_| ())
}

/// The stored report at `json`, parsed.
fn stored<T: serde::de::DeserializeOwned>(json: &Path) -> Result<T, CliError> {
    let bad = |e: &dyn std::fmt::Display| {
        CliError::BadInput(format!("--figures-from {}: {e}", json.display()))
    };
    let text = std::fs::read_to_string(json).map_err(|e| bad(&e))?;
    serde_json::from_str(&text).map_err(|e| bad(&e))
}

/// `--suite calibration --figures-from JSON`: the pages of a stored calibration report.
pub(super) fn calibration_from(json: &Path, out: &Path) -> Result<i32, CliError> {
    let report: CalibrationReport = stored(json)?;
    calibration_pages(out, &report, &report.markdown())?;
    Ok(if report.calibrated() {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

/// `--suite compare --figures-from JSON`: the pages of a stored compare report.
pub(super) fn compare_from(json: &Path, out: &Path) -> Result<i32, CliError> {
    let report: CompareStudyReport = stored(json)?;
    compare_pages(out, &report, &report.markdown())?;
    Ok(if report.bounded_calibrated() {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}
