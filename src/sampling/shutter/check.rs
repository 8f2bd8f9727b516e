//! Judging another program's shutter times against a curve: the one rule shared by
//! `camsim check-samples shutter` and the Python package's `check_shutter_samples`.

use super::Shutter;
use crate::stats::ks::{KsError, ks_test};

/// The verdict on a set of shutter times (field names are `check-samples shutter --json`'s keys).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShutterCheckReport {
    /// Curve name (`box`, `triangle`, `trapezoid`, `tabulated`).
    pub curve: &'static str,
    /// Number of times tested.
    pub n: usize,
    /// Times outside `[open_s, close_s]`: each one fails the check whatever the p-value.
    pub outside_support: usize,
    /// KS statistic `D` (sup distance between the empirical and the exact CDF).
    pub statistic: f64,
    /// Asymptotic two-sided KS p-value.
    pub p_value: f64,
    /// Significance level.
    pub alpha: f64,
    /// Pass: `p_value ≥ alpha` and no time outside the open interval.
    pub passed: bool,
}

/// One-sample two-sided KS test of `times` (seconds, ≥ 2 of them) against `shutter` at `alpha`
/// (in (0, 0.5]); times outside the open interval fail hard.
pub fn check_shutter_times(
    times: &[f64],
    shutter: &Shutter,
    alpha: f64,
) -> Result<ShutterCheckReport, KsError> {
    let outside = times
        .iter()
        .filter(|&&t| t < shutter.open_s() || t > shutter.close_s())
        .count();
    let ks = ks_test(times, shutter, alpha)?;
    Ok(ShutterCheckReport {
        curve: shutter.curve().name(),
        n: times.len(),
        outside_support: outside,
        statistic: ks.statistic,
        p_value: ks.p_value,
        alpha,
        passed: ks.passed && outside == 0,
    })
}
