//! The validation report: a table for people, JSON for programs.

use super::CheckResult;
use crate::io::{IoError, write_bytes_atomic};
use serde::Serialize;
use std::path::Path;

/// All results of one run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub crate_version: &'static str,
    pub family_alpha: f64,
    pub passed: bool,
    pub checks: Vec<CheckResult>,
}

impl Report {
    pub fn new(checks: Vec<CheckResult>, family_alpha: f64) -> Self {
        let passed = checks.iter().all(|c| c.passed);
        Self {
            crate_version: env!("CARGO_PKG_VERSION"),
            family_alpha,
            passed,
            checks,
        }
    }

    /// The human-readable table: test, statistic, p-value, verdict.
    pub fn table(&self) -> String {
        let width = self
            .checks
            .iter()
            .map(|c| c.group.len() + c.name.len() + 1)
            .max()
            .unwrap_or(4)
            .max(4);
        let mut s = format!(
            "{:<width$}  {:>12}  {:>10}  {:>10}  verdict\n",
            "test", "statistic", "p-value", "threshold"
        );
        for c in &self.checks {
            let p = c
                .p_value
                .map_or_else(|| "-".to_string(), |p| format!("{p:.3e}"));
            let name = format!("{}/{}", c.group, c.name);
            s += &format!(
                "{name:<width$}  {:>12.4e}  {p:>10}  {:>10.2e}  {}\n",
                c.statistic,
                c.threshold,
                c.verdict()
            );
        }
        let failed = self.checks.iter().filter(|c| !c.passed).count();
        s += &format!(
            "\n{} checks, {} failed: {}\n",
            self.checks.len(),
            failed,
            if self.passed { "PASS" } else { "FAIL" }
        );
        s
    }
}

/// Write `report.json` into `dir` (created if missing) atomically.
pub fn write_report(report: &Report, dir: &Path) -> Result<(), IoError> {
    crate::io::create_dir_all(dir)?;
    let path = dir.join("report.json");
    let json = serde_json::to_vec_pretty(report).map_err(|e| IoError::Format {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    write_bytes_atomic(&path, &json)
}
