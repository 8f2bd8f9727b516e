//! The validation report: a table for people, JSON for programs.

use super::{CheckKind, CheckResult};
use camsim::io::{IoError, write_bytes_atomic};
use serde::Serialize;
use std::path::Path;

/// All results of one run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// camsim's version.
    pub crate_version: &'static str,
    /// Family-wise significance level over every goodness-of-fit check.
    pub family_alpha: f64,
    /// The Šidák level each goodness-of-fit check (and each twin) is run at:
    /// `1 − (1 − family_alpha)^(1/fit_checks)`.
    pub per_check_alpha: f64,
    /// Number of goodness-of-fit checks the family level was split over.
    pub fit_checks: usize,
    /// Every check passed.
    pub passed: bool,
    /// One row per check, in plan order.
    pub checks: Vec<CheckResult>,
}

impl Report {
    /// A report over `checks`, run at `per_check_alpha` = Šidák(`family_alpha`, `fit_checks`).
    #[must_use]
    pub fn new(
        checks: Vec<CheckResult>,
        family_alpha: f64,
        per_check_alpha: f64,
        fit_checks: usize,
    ) -> Self {
        let passed = checks.iter().all(|c| c.passed);
        Self {
            crate_version: env!("CARGO_PKG_VERSION"),
            family_alpha,
            per_check_alpha,
            fit_checks,
            passed,
            checks,
        }
    }

    /// The rows that failed.
    pub fn failures(&self) -> impl Iterator<Item = &CheckResult> {
        self.checks.iter().filter(|c| !c.passed)
    }

    fn count(&self, kind: CheckKind) -> usize {
        self.checks.iter().filter(|c| c.kind == kind).count()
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
            "{:<width$}  {:>12}  {:>10}  {:>10}  {:<8}  detail\n",
            "test", "statistic", "p-value", "threshold", "verdict"
        );
        for c in &self.checks {
            let p = match (c.p_value, c.decision) {
                (_, super::Decision::RejectedByDomain) => "domain".to_string(),
                (Some(p), _) => format!("{p:.3e}"),
                (None, _) => "-".to_string(),
            };
            let name = format!("{}/{}", c.group, c.name);
            s += &format!(
                "{name:<width$}  {:>12.4e}  {p:>10}  {:>10.2e}  {:<8}  {}\n",
                c.statistic,
                c.threshold,
                c.verdict(),
                c.detail
            );
        }
        let failed = self.failures().count();
        s += &format!(
            "\n{} goodness-of-fit checks at α₁ = {:.3e} each (Šidák: family α = {:.1e}), {} power \
             twins (must be rejected by the statistic), {} domain twins, {} exact checks, {} \
             uncalibrated measured checks (must pass; outside the α split)\n",
            self.fit_checks,
            self.per_check_alpha,
            self.family_alpha,
            self.count(CheckKind::PowerTwin),
            self.count(CheckKind::DomainTwin),
            self.count(CheckKind::Exact),
            self.count(CheckKind::Uncalibrated),
        );
        s += &format!(
            "{} checks, {} failed: {}\n",
            self.checks.len(),
            failed,
            if self.passed { "PASS" } else { "FAIL" }
        );
        s
    }
}

/// Write `report.json` into `dir` (created if missing) atomically.
pub fn write_report(report: &Report, dir: &Path) -> Result<(), IoError> {
    camsim::io::create_dir_all(dir)?;
    let path = dir.join("report.json");
    let json = serde_json::to_vec_pretty(report).map_err(|e| IoError::Format {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    write_bytes_atomic(&path, &json)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::Outcome;

    #[test]
    fn the_table_prints_each_rows_detail() {
        let row = CheckResult::judge(
            "mitsuba",
            "coc-table".into(),
            CheckKind::Exact,
            Outcome::Judged {
                statistic: 1.2,
                p_value: None,
                rejected: false,
                detail: "worst |t| 1.200 vs critical 4.500".into(),
            },
            1e-6,
        );
        let table = Report::new(vec![row], 1e-4, 1e-6, 1).table();
        let line = table.lines().find(|l| l.starts_with("mitsuba/")).unwrap();
        assert!(
            line.ends_with("worst |t| 1.200 vs critical 4.500"),
            "{line}"
        );
        assert!(table.lines().next().unwrap().ends_with("detail"));
    }
}
