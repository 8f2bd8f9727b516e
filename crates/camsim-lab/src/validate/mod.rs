//! `camsim validate`: the built-in statistical validation suite.
//!
//! # What a run is
//!
//! Every group (`optics`, `aperture`, `shutter`, `poisson`, `oracle`, `mitsuba`, `lens`) first *plans* its
//! checks: a name, a [`CheckKind`] and a closure that runs the check at a given per-check level.
//! [`run`] then counts the planned checks and splits the family-wise level once, over all of them,
//! before anything runs:
//!
//! - **Goodness-of-fit checks** ([`CheckKind::GoodnessOfFit`]) test a true null hypothesis (a
//!   correct sampler, a correct render); each one can raise a false alarm. With `m` of them, each
//!   is run at the Šidák level `α₁ = 1 − (1 − α)^(1/m)`, so the probability that *any* of them
//!   rejects is `1 − (1 − α₁)^m = α` for independent checks (and at most α under positive
//!   dependence). Every group's statistical checks are in this count: aperture χ², shutter KS,
//!   rejection acceptance rates, renders against the oracle, the mean z² of the renders against
//!   the stored Mitsuba references and the CoC table. A check that is itself a
//!   family (an image of many pixels, a table of many rows) receives `α₁` as *its* family level
//!   and splits it again internally.
//! - **Power twins** ([`CheckKind::PowerTwin`]) run the same statistic on a deliberately broken
//!   input, at the same `α₁`, and pass only when the *statistic* rejects. They test false nulls,
//!   so they take no share of α.
//! - **Domain twins** ([`CheckKind::DomainTwin`]) are broken inputs that the harness's domain
//!   check (samples outside the shape) must catch before any statistic is computed; they are
//!   reported separately from power twins because they say nothing about the statistic.
//! - **Exact checks** ([`CheckKind::Exact`]) are deterministic measurements against a tolerance
//!   (ray-traced CoC, hashes, Poisson spacing); they cannot raise a random false alarm.
//! - **Uncalibrated checks** ([`CheckKind::Uncalibrated`]) are rules whose false-alarm rate is
//!   not proven: the Mitsuba comparisons' pixel rule (≥ `REQUIRED_PASS_FRACTION` of pixels
//!   within the per-pixel bound). They must pass but take no share of α, so the split's promise
//!   covers only the checks that can keep it.
//!
//! Every random input is drawn from a generator seeded by hashing (base seed, group, case name)
//! ([`case_seed`]), so different base seeds give independent replications of every check.
//!
//! The suite passes only if every check passes.

mod aperture;
pub mod calibration;
mod calibration_figures;
mod compare_figures;
pub mod compare_study;
pub mod false_alarm;
pub mod lens;
mod lens_psf;
pub mod mitsuba;
mod optics;
mod oracle;
pub mod pit_study;
mod plots;
mod poisson;
pub mod reference;
mod report;
mod shutter;
mod shutter_cases;
pub mod twins;

pub use calibration_figures::write_calibration_figures;
pub use compare_figures::write_compare_figures;
pub use plots::{write_plots, write_plots_for};
pub use report::{Report, write_report};

use camsim::sampling::rng::{hash_keys, hash_str};
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

/// What a check asserts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckKind {
    /// A test of a true null hypothesis: passes when it does not reject at `α₁`. Takes one share
    /// of the family-wise α.
    GoodnessOfFit,
    /// The same statistic on a known-wrong input: passes when the statistic rejects at `α₁`.
    PowerTwin,
    /// A known-wrong input that the harness's domain check must catch (samples outside the
    /// shape): passes only on a domain rejection.
    DomainTwin,
    /// A deterministic measurement against a tolerance.
    Exact,
    /// A rule with no proven false-alarm rate (the Mitsuba comparisons' pixel rule): passes when
    /// it does not reject; takes no share of the family-wise α and is reported apart.
    Uncalibrated,
}

impl CheckKind {
    /// Whether a check of this kind takes a share of the family-wise α.
    #[must_use]
    pub fn takes_alpha(self) -> bool {
        self == CheckKind::GoodnessOfFit
    }
}

/// What a check measured, before it is judged against its kind.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A statistical test's statistic and p-value (rejects when `p < α₁`).
    PValue {
        /// The test statistic (χ², KS D, z, ...).
        statistic: f64,
        /// Its p-value.
        p_value: f64,
        /// For a person.
        detail: String,
    },
    /// A composite judge (an image judged pixel by pixel at family level `α₁`) that rejected or
    /// not; `p_value` is its global test's p-value where it has one.
    Judged {
        /// The judge's headline statistic.
        statistic: f64,
        /// The global test's p-value, if any.
        p_value: Option<f64>,
        /// Whether the judge rejected at `α₁`.
        rejected: bool,
        /// For a person.
        detail: String,
    },
    /// The harness's domain check fired (samples outside the shape or in zero-pdf cells): no
    /// statistic was computed. Not a p-value of 0.
    OutsideDomain {
        /// How many samples violated the domain.
        count: f64,
        /// For a person.
        detail: String,
    },
    /// A deterministic measurement: rejects when `error > tolerance`.
    Measured {
        /// The measured error.
        error: f64,
        /// Its tolerance.
        tolerance: f64,
        /// For a person.
        detail: String,
    },
    /// The check could not run (missing data, bad file): always a failure.
    Error(String),
}

/// How a check ended, for the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Decision {
    /// The statistic (or measurement) did not reject.
    NotRejected,
    /// The statistic (or measurement) rejected.
    RejectedByStatistic,
    /// The domain check rejected before any statistic was computed.
    RejectedByDomain,
    /// The check could not run.
    Error,
}

/// One row of the report.
#[derive(Debug, Clone, Serialize)]
pub struct CheckResult {
    /// Group, e.g. `aperture`, `shutter`, `poisson`, `optics`.
    pub group: String,
    /// Test name, e.g. `hexagon/fan/seed=1`.
    pub name: String,
    /// What the check asserts.
    pub kind: CheckKind,
    /// The test statistic (χ², KS D, relative error, ...); the violation count for a domain
    /// rejection.
    pub statistic: f64,
    /// p-value for statistical tests.
    pub p_value: Option<f64>,
    /// The per-check level `α₁` for statistical checks, the tolerance for measurements.
    pub threshold: f64,
    /// How the check ended.
    pub decision: Decision,
    /// Whether the decision is the one the kind requires.
    pub passed: bool,
    /// Free-form detail for a person.
    pub detail: String,
}

impl CheckResult {
    /// Judge `outcome` for a check of `kind` at per-check level `alpha1`.
    #[must_use]
    pub fn judge(
        group: &str,
        name: String,
        kind: CheckKind,
        outcome: Outcome,
        alpha1: f64,
    ) -> Self {
        let (statistic, p_value, threshold, decision, detail) = match outcome {
            Outcome::PValue {
                statistic,
                p_value,
                detail,
            } => {
                // NaN p-values reject: a test that cannot say "fits" must not pass a sampler.
                let rejected = p_value.is_nan() || p_value < alpha1;
                (
                    statistic,
                    Some(p_value),
                    alpha1,
                    rejected_by(rejected),
                    detail,
                )
            }
            Outcome::Judged {
                statistic,
                p_value,
                rejected,
                detail,
            } => (statistic, p_value, alpha1, rejected_by(rejected), detail),
            Outcome::OutsideDomain { count, detail } => {
                (count, None, alpha1, Decision::RejectedByDomain, detail)
            }
            Outcome::Measured {
                error,
                tolerance,
                detail,
            } => {
                let rejected = !(error.is_finite() && error <= tolerance);
                (error, None, tolerance, rejected_by(rejected), detail)
            }
            Outcome::Error(e) => (f64::INFINITY, None, 0.0, Decision::Error, e),
        };
        let passed = match kind {
            CheckKind::GoodnessOfFit | CheckKind::Exact | CheckKind::Uncalibrated => {
                decision == Decision::NotRejected
            }
            CheckKind::PowerTwin => decision == Decision::RejectedByStatistic,
            CheckKind::DomainTwin => decision == Decision::RejectedByDomain,
        };
        Self {
            group: group.into(),
            name,
            kind,
            statistic,
            p_value,
            threshold,
            decision,
            passed,
            detail,
        }
    }

    /// The verdict word printed in the table.
    #[must_use]
    pub fn verdict(&self) -> &'static str {
        match (self.kind, self.passed, self.decision) {
            (CheckKind::PowerTwin, true, _) => "rejected by statistic (ok)",
            (CheckKind::DomainTwin, true, _) => "rejected by domain (ok)",
            (_, _, Decision::Error) => "FAIL (could not run)",
            (CheckKind::PowerTwin, false, Decision::RejectedByDomain) => {
                "FAIL (only the domain check rejected)"
            }
            (CheckKind::PowerTwin | CheckKind::DomainTwin, false, _) => "FAIL (not rejected)",
            (_, true, _) => "pass",
            (_, false, Decision::RejectedByDomain) => "FAIL (outside the domain)",
            (_, false, _) => "FAIL",
        }
    }
}

fn rejected_by(rejected: bool) -> Decision {
    if rejected {
        Decision::RejectedByStatistic
    } else {
        Decision::NotRejected
    }
}

/// One or more checks that have been planned but not run: [`run`] counts these before it runs
/// any. Several checks share one plan when they judge one costly input (one render, one point
/// set) with different statistics.
pub struct Planned {
    /// Group name.
    pub group: &'static str,
    /// The checks' names (unique within the group) and kinds, in the order `run` returns them.
    pub checks: Vec<(String, CheckKind)>,
    /// Runs the checks at per-check level `α₁` (ignored by exact checks); one outcome per check.
    pub run: Box<dyn FnOnce(f64) -> Vec<Outcome> + Send>,
}

impl Planned {
    /// Plan one check.
    pub fn new(
        group: &'static str,
        name: impl Into<String>,
        kind: CheckKind,
        run: impl FnOnce(f64) -> Outcome + Send + 'static,
    ) -> Self {
        Self {
            group,
            checks: vec![(name.into(), kind)],
            run: Box::new(move |alpha1| vec![run(alpha1)]),
        }
    }

    /// Plan several checks computed together; `run` returns one outcome per entry of `checks`.
    pub fn several(
        group: &'static str,
        checks: Vec<(String, CheckKind)>,
        run: impl FnOnce(f64) -> Vec<Outcome> + Send + 'static,
    ) -> Self {
        Self {
            group,
            checks,
            run: Box::new(run),
        }
    }
}

/// Options for a validation run.
#[derive(Debug, Clone)]
pub struct ValidateOptions {
    /// Family-wise significance level over every goodness-of-fit check, in (0, 1). Default 1e-4.
    pub alpha: f64,
    /// Base seed; each check derives its own by hashing (base seed, group, name). Default 0.
    pub seed: u64,
    /// Number of seeds per sampler × shape and per shutter curve. Default 3.
    pub seeds_per_check: u32,
    /// Groups to run; empty runs all (`optics`, `aperture`, `shutter`, `poisson`, `oracle`,
    /// `mitsuba`, `lens`). Default empty.
    pub groups: Vec<String>,
    /// Where the stored artefacts are read from: a checkout of the camsim repository, holding
    /// `data/scenes/`, `data/mitsuba/` and `validation/coc_table.csv`. Default: the checkout found at
    /// run time ([`default_data_root`]: the working directory's, else the executable's).
    pub data_root: PathBuf,
}

impl Default for ValidateOptions {
    fn default() -> Self {
        Self {
            alpha: 1e-4,
            seed: 0,
            seeds_per_check: 3,
            groups: Vec::new(),
            data_root: default_data_root(),
        }
    }
}

/// The default [`ValidateOptions::data_root`], found at run time.
pub use crate::checkout::default_data_root;

/// Every group, in report order.
pub const GROUPS: [&str; 7] = [
    "optics", "aperture", "shutter", "poisson", "oracle", "mitsuba", "lens",
];

pub use camsim::stats::sidak::sidak;

/// The seed of one case: a hash of the base seed, the group and the case's name.
///
/// Distinct (group, name) pairs and distinct base seeds give unrelated streams (no XOR of small
/// indices, which made `--seed 102` and `--seed 103` draw the same sets).
#[must_use]
pub fn case_seed(base_seed: u64, group: &str, name: &str) -> u64 {
    hash_keys(base_seed, &[hash_str(group), hash_str(name)])
}

/// Why `options.data_root` cannot serve the selected groups: the first file or folder they read
/// that is missing (`oracle` reads `data/scenes/` and the Mitsuba manifest; `mitsuba` also
/// `validation/coc_table.csv`; `lens` reads `data/lenses/`, the stored relative-illumination
/// curves and the cat's-eye scene). Checked before anything runs, so that a wrong `--data-root` is one
/// reason instead of a "could not run" on every row.
pub fn check_data_root(options: &ValidateOptions) -> Result<(), String> {
    let wanted = |g: &str| options.groups.is_empty() || options.groups.iter().any(|w| w == g);
    let mut needed = Vec::new();
    if wanted("oracle") || wanted("mitsuba") {
        needed.extend(["data/scenes", reference::MANIFEST]);
    }
    if wanted("mitsuba") {
        needed.push(reference::COC_TABLE);
    }
    if wanted("lens") {
        needed.extend(["data/lenses", lens::CURVES, lens::RIM_SCENE]);
    }
    let root = &options.data_root;
    if !needed.is_empty() && !root.is_dir() {
        return Err(format!(
            "data root {} is not a directory (it must be a camsim checkout holding data/ and \
             validation/)",
            root.display()
        ));
    }
    match needed.iter().find(|p| !root.join(p).exists()) {
        Some(missing) => Err(format!(
            "data root {} has no {missing} (it must be a camsim checkout holding data/ and \
             validation/)",
            root.display()
        )),
        None => Ok(()),
    }
}

/// Plan every check of the selected groups.
#[must_use]
pub fn plan(options: &ValidateOptions) -> Vec<Planned> {
    let wanted = |g: &str| options.groups.is_empty() || options.groups.iter().any(|w| w == g);
    let (seed, seeds) = (options.seed, options.seeds_per_check);
    let mut plans = Vec::new();
    for group in GROUPS {
        if !wanted(group) {
            continue;
        }
        match group {
            "optics" => optics::plan(&mut plans),
            "aperture" => aperture::plan(&mut plans, seed, seeds),
            "shutter" => shutter::plan(&mut plans, seed, seeds),
            "poisson" => poisson::plan(&mut plans, seed, seeds),
            "oracle" => oracle::plan(&mut plans, seed, &options.data_root),
            "mitsuba" => mitsuba::plan(&mut plans, seed, &options.data_root),
            "lens" => lens::plan(&mut plans, seed, &options.data_root),
            _ => unreachable!("GROUPS lists every group"),
        }
    }
    plans
}

/// The per-check level for a plan: Šidák over its goodness-of-fit checks.
#[must_use]
pub fn per_check_alpha(plans: &[Planned], alpha: f64) -> f64 {
    sidak(alpha, fit_count(plans))
}

fn fit_count(plans: &[Planned]) -> usize {
    plans
        .iter()
        .flat_map(|p| &p.checks)
        .filter(|(_, kind)| kind.takes_alpha())
        .count()
}

/// Run the suite: plan, split α once over every goodness-of-fit check, run every check (in
/// parallel; results are in plan order and do not depend on the thread count).
#[must_use]
pub fn run(options: &ValidateOptions) -> Report {
    run_with_progress(options, &NoProgress)
}

/// Progress callbacks of [`run_with_progress`] (the CLI draws a bar from them; the library
/// prints nothing).
pub trait ValidateProgress: Sync {
    /// The suite has `plans` groups of checks to run.
    fn start(&self, _plans: usize) {}
    /// A group of checks finished (any thread, in any order).
    fn plan_done(&self, _group: &str) {}
}

/// No progress output.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;
impl ValidateProgress for NoProgress {}

/// [`run`], reporting each finished group to `progress`; the report does not depend on it.
#[must_use]
pub fn run_with_progress(options: &ValidateOptions, progress: &dyn ValidateProgress) -> Report {
    let plans = plan(options);
    let fits = fit_count(&plans);
    let alpha1 = sidak(options.alpha, fits);
    progress.start(plans.len());
    run_plans(plans, options.alpha, alpha1, fits, progress)
}

/// Run `plans` at per-check level `alpha1` (reported as the split of `family_alpha` over `fits`).
fn run_plans(
    plans: Vec<Planned>,
    family_alpha: f64,
    alpha1: f64,
    fits: usize,
    progress: &dyn ValidateProgress,
) -> Report {
    let results: Vec<Vec<CheckResult>> = plans
        .into_par_iter()
        .map(|p| {
            let outcomes = (p.run)(alpha1);
            progress.plan_done(p.group);
            assert_eq!(
                outcomes.len(),
                p.checks.len(),
                "{}: one outcome per check",
                p.group
            );
            p.checks
                .into_iter()
                .zip(outcomes)
                .map(|((name, kind), o)| CheckResult::judge(p.group, name, kind, o, alpha1))
                .collect()
        })
        .collect();
    let results = results.into_iter().flatten().collect();
    Report::new(results, family_alpha, alpha1, fits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrong_data_root_is_refused_up_front_with_its_reason() {
        let at = |root: &str, groups: &[&str]| ValidateOptions {
            data_root: PathBuf::from(root),
            groups: groups.iter().map(|g| (*g).to_string()).collect(),
            ..ValidateOptions::default()
        };
        assert_eq!(check_data_root(&ValidateOptions::default()), Ok(()));
        let e = check_data_root(&at("/nonexistent/camsim", &[])).unwrap_err();
        assert!(e.contains("/nonexistent/camsim is not a directory"), "{e}");
        // A directory that is not a checkout names the first thing missing.
        let checkout = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
        assert_eq!(check_data_root(&at(checkout, &[])), Ok(()));
        let src = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
        let e = check_data_root(&at(src, &["oracle"])).unwrap_err();
        assert!(e.contains("has no data/scenes"), "{e}");
        // Groups that read no stored data do not care.
        assert_eq!(
            check_data_root(&at("/nonexistent", &["aperture", "optics"])),
            Ok(())
        );
    }

    fn outcome(p: f64) -> Outcome {
        Outcome::PValue {
            statistic: 1.0,
            p_value: p,
            detail: String::new(),
        }
    }

    #[test]
    fn kinds_judge_their_outcomes() {
        let j = |kind, o| CheckResult::judge("g", "n".into(), kind, o, 0.01);
        assert!(j(CheckKind::GoodnessOfFit, outcome(0.5)).passed);
        assert!(!j(CheckKind::GoodnessOfFit, outcome(0.001)).passed);
        assert!(!j(CheckKind::GoodnessOfFit, outcome(f64::NAN)).passed);
        assert!(j(CheckKind::PowerTwin, outcome(0.001)).passed);
        assert!(!j(CheckKind::PowerTwin, outcome(0.5)).passed);
        let domain = || Outcome::OutsideDomain {
            count: 3.0,
            detail: String::new(),
        };
        // A domain rejection is not the statistic's: it fails a power twin, passes a domain twin.
        let r = j(CheckKind::PowerTwin, domain());
        assert!(!r.passed && r.decision == Decision::RejectedByDomain && r.p_value.is_none());
        assert!(j(CheckKind::DomainTwin, domain()).passed);
        assert!(!j(CheckKind::DomainTwin, outcome(0.0)).passed);
        assert!(!j(CheckKind::GoodnessOfFit, domain()).passed);
        assert!(!j(CheckKind::Exact, Outcome::Error("x".into())).passed);
        let m = |e| Outcome::Measured {
            error: e,
            tolerance: 1.0,
            detail: String::new(),
        };
        assert!(j(CheckKind::Exact, m(0.5)).passed && !j(CheckKind::Exact, m(2.0)).passed);
        assert!(j(CheckKind::PowerTwin, m(2.0)).passed && !j(CheckKind::PowerTwin, m(0.5)).passed);
    }

    #[test]
    fn case_seeds_differ_across_base_seeds_and_names() {
        let a = case_seed(102, "aperture", "circle/polar/seed=0");
        assert_ne!(a, case_seed(103, "aperture", "circle/polar/seed=0"));
        assert_ne!(a, case_seed(102, "aperture", "circle/polar/seed=1"));
        assert_ne!(a, case_seed(102, "shutter", "circle/polar/seed=0"));
        // The old scheme's collision: seed=0 under 102 and seed=1 under 103.
        assert_ne!(a, case_seed(103, "aperture", "circle/polar/seed=1"));
    }
}
