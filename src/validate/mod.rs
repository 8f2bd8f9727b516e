//! `camsim validate`: the built-in statistical validation suite.
//!
//! Each check is a goodness-of-fit test (passes when it does not reject), a power twin (the same
//! test on a deliberately broken sampler; passes when it *does* reject), or an exact check (a
//! measured error against a tolerance). The suite passes only if every check passes.

mod aperture;
pub mod mitsuba;
mod optics;
mod oracle;
mod plots;
mod poisson;
pub mod reference;
mod report;
mod shutter;

pub use plots::write_plots;
pub use report::{Report, write_report};

use serde::Serialize;
use std::path::PathBuf;

/// What a check asserts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckKind {
    /// A goodness-of-fit test of a correct sampler: passes when `p ≥ α`.
    GoodnessOfFit,
    /// The same test on a known-wrong sampler: passes when `p < α` (the test has power).
    PowerTwin,
    /// A deterministic measurement against a tolerance.
    Exact,
}

/// One row of the report.
#[derive(Debug, Clone, Serialize)]
pub struct CheckResult {
    /// Group, e.g. `aperture`, `shutter`, `poisson`, `optics`.
    pub group: String,
    /// Test name, e.g. `hexagon/fan/seed=1`.
    pub name: String,
    pub kind: CheckKind,
    /// The test statistic (χ², KS D, relative error, ...).
    pub statistic: f64,
    /// p-value for statistical tests.
    pub p_value: Option<f64>,
    /// Per-test significance level (Šidák-corrected) or tolerance.
    pub threshold: f64,
    pub passed: bool,
    /// Free-form detail for a person.
    pub detail: String,
}

impl CheckResult {
    /// A statistical test's row: `rejected = p < α`; passes iff rejection matches the kind.
    pub fn statistical(
        group: &str,
        name: String,
        kind: CheckKind,
        statistic: f64,
        p_value: f64,
        alpha: f64,
        detail: String,
    ) -> Self {
        let rejected = p_value < alpha;
        let passed = match kind {
            CheckKind::PowerTwin => rejected,
            _ => !rejected,
        };
        Self {
            group: group.into(),
            name,
            kind,
            statistic,
            p_value: Some(p_value),
            threshold: alpha,
            passed,
            detail,
        }
    }

    /// An exact check's row: passes when `error ≤ tolerance`.
    pub fn exact(group: &str, name: String, error: f64, tolerance: f64, detail: String) -> Self {
        let passed = error.is_finite() && error <= tolerance;
        Self {
            group: group.into(),
            name,
            kind: CheckKind::Exact,
            statistic: error,
            p_value: None,
            threshold: tolerance,
            passed,
            detail,
        }
    }

    /// An exact check's power twin: the broken variant's `error` must *exceed* `threshold`.
    pub fn exact_twin(
        group: &str,
        name: String,
        error: f64,
        threshold: f64,
        detail: String,
    ) -> Self {
        let passed = error.is_finite() && error > threshold;
        Self {
            group: group.into(),
            name,
            kind: CheckKind::PowerTwin,
            statistic: error,
            p_value: None,
            threshold,
            passed,
            detail,
        }
    }

    /// The verdict word printed in the table.
    pub fn verdict(&self) -> &'static str {
        match (self.kind, self.passed) {
            (CheckKind::PowerTwin, true) => "rejected (ok)",
            (CheckKind::PowerTwin, false) => "FAIL (not rejected)",
            (_, true) => "pass",
            (_, false) => "FAIL",
        }
    }
}

/// Options for a validation run.
#[derive(Debug, Clone)]
pub struct ValidateOptions {
    /// Family-wise significance level; each test gets the Šidák share. Default 1e-4.
    pub alpha: f64,
    /// Base seed; each check derives its own from it. Default 0.
    pub seed: u64,
    /// Number of seeds per sampler × shape. Default 3.
    pub seeds_per_check: u32,
    /// Where the stored artefacts are read from: a checkout of the camsim repository, holding
    /// `data/scenes/`, `data/mitsuba/` and `validation/coc_table.csv`. Default: the crate's source
    /// directory as compiled (`CARGO_MANIFEST_DIR`); nothing is read relative to the working
    /// directory.
    pub data_root: PathBuf,
}

impl Default for ValidateOptions {
    fn default() -> Self {
        Self {
            alpha: 1e-4,
            seed: 0,
            seeds_per_check: 3,
            data_root: default_data_root(),
        }
    }
}

/// The crate's source directory as compiled: the default [`ValidateOptions::data_root`].
#[must_use]
pub fn default_data_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub use crate::stats::sidak::sidak;

/// Groups that run p-value tests (aperture χ², shutter KS, oracle check-image).
const STATISTICAL_GROUPS: usize = 3;

/// Run the whole suite.
pub fn run(options: &ValidateOptions) -> Report {
    let mut results = Vec::new();
    // One family-wise level for the whole suite: each statistical group gets its Šidák share and
    // splits it again over its own tests.
    let group_alpha = sidak(options.alpha, STATISTICAL_GROUPS);
    optics::optics(&mut results);
    aperture::aperture(
        &mut results,
        group_alpha,
        options.seed,
        options.seeds_per_check,
    );
    shutter::shutter(
        &mut results,
        group_alpha,
        options.seed,
        options.seeds_per_check,
    );
    poisson::poisson(&mut results, options.seed, options.seeds_per_check);
    // Stored Mitsuba artefacts: manifest, camsim-vs-Mitsuba renders, CoC table (exact checks).
    oracle::oracle(&mut results, group_alpha, options.seed, &options.data_root);
    mitsuba::mitsuba(&mut results, &options.data_root);
    Report::new(results, options.alpha)
}
