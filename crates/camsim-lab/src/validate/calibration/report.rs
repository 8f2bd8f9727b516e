//! The calibration report: what `calibration.json` holds, and the Markdown made from it alone.

use super::{
    ALPHAS, CONSISTENCY_LEVEL, CalibrationOptions, POWER_ALPHA, POWER_TARGET, Provenance,
    RENDERER_ACCUMULATOR, TrialRule,
};
use serde::{Deserialize, Serialize};
use statrs::distribution::{Beta, Binomial, ContinuousCDF, DiscreteCDF};
use std::fmt::Write as _;

/// The report format; bumped when a field changes meaning.
pub const SCHEMA: &str = "camsim-calibration/2";

/// One row of the false-alarm table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RateRow {
    /// Scene name (`data/scenes/<scene>.json`).
    pub scene: String,
    /// Sampler of the renders.
    pub sampler: String,
    /// Samples per pixel.
    pub spp: u32,
    /// The level each render was judged at.
    pub alpha: f64,
    /// Renders (seeds) judged.
    pub trials: u32,
    /// Renders rejected (false alarms: every render is correct).
    pub rejections: u32,
    /// Clopper–Pearson 95 % interval of the rate.
    pub interval: (f64, f64),
    /// Two-sided exact binomial p-value of the count under Binomial(trials, α).
    pub p_binomial: f64,
    /// `p_binomial ≥ CONSISTENCY_LEVEL`.
    pub consistent: bool,
    /// Process CPU seconds of the row's renders and judgements (both α; the oracle included).
    pub cpu_s: f64,
}

/// Where a false-alarm count came from: the row's scene, sampler and spp, and what it cost.
#[derive(Debug, Clone, Copy)]
pub struct RowSource<'a> {
    /// Scene name.
    pub scene: &'a str,
    /// Sampler name.
    pub sampler: &'a str,
    /// Samples per pixel.
    pub spp: u32,
    /// Process CPU seconds of the row.
    pub cpu_s: f64,
}

impl RateRow {
    /// The row for `rejections` of `trials` renders at `alpha`.
    #[must_use]
    pub fn new(source: RowSource<'_>, alpha: f64, trials: u32, rejections: u32) -> Self {
        let RowSource {
            scene,
            sampler,
            spp,
            cpu_s,
        } = source;
        let p = binomial_two_sided_p(rejections, trials, alpha);
        Self {
            cpu_s,
            scene: scene.into(),
            sampler: sampler.into(),
            spp,
            alpha,
            trials,
            rejections,
            interval: clopper_pearson(rejections, trials, 0.05),
            p_binomial: p,
            consistent: p >= CONSISTENCY_LEVEL,
        }
    }
}

/// One cell of the power table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowerRow {
    /// Scene name.
    pub scene: String,
    /// The distortion's label ([`super::Distortion::label`]).
    pub distortion: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Renders judged.
    pub trials: u32,
    /// Renders rejected at [`POWER_ALPHA`].
    pub rejections: u32,
    /// Process CPU seconds of the cell.
    pub cpu_s: f64,
}

/// The known-shift reference of one scene and distortion ([`super::known_shift_detection_spp`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceRow {
    /// Scene name.
    pub scene: String,
    /// The distortion's label.
    pub distortion: String,
    /// spp at which a z-test that knows the distorted mean image reaches [`POWER_TARGET`] at
    /// [`POWER_ALPHA`]; `None`: the distortion changes no pixel's mean.
    pub known_shift_spp: Option<f64>,
}

/// The results, and everything needed to print their tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// [`SCHEMA`].
    pub schema: String,
    /// Which judge produced them (the crate version and a label).
    pub judge: String,
    /// The git revision the binary was built from (`None` outside git).
    pub revision: Option<String>,
    /// The command line that produced the report.
    pub command: String,
    /// The accumulation model every render was judged under (camsim's: `f64`).
    pub accumulator: String,
    /// Loosest oracle tolerance (the judge tightens it per spp).
    pub tolerance: f64,
    /// Base seed.
    pub seed: u64,
    /// Trials per false-alarm row.
    pub trials: TrialRule,
    /// Renders per power cell.
    pub power_trials: u32,
    /// The false-alarm levels.
    pub alphas: Vec<f64>,
    /// The power study's level.
    pub power_alpha: f64,
    /// The power a distortion must reach to count as detected.
    pub power_target: f64,
    /// Level of the per-row binomial consistency test.
    pub consistency_level: f64,
    /// The false-alarm table.
    pub rates: Vec<RateRow>,
    /// The power table.
    pub power: Vec<PowerRow>,
    /// The known-shift references of the power table.
    pub references: Vec<ReferenceRow>,
    /// Scenes or rows that could not be run, with why.
    pub errors: Vec<String>,
    /// Wall seconds of the run.
    pub wall_s: f64,
    /// Process CPU seconds of the run (with those of the run it resumed).
    pub cpu_s: f64,
    /// Every row of the options was run (false while a run is in progress or was cut off).
    pub complete: bool,
}

/// Two-sided exact binomial p-value of `k` rejections in `n` trials at rate `alpha`: twice the
/// smaller tail, capped at 1.
#[must_use]
pub fn binomial_two_sided_p(k: u32, n: u32, alpha: f64) -> f64 {
    let Ok(b) = Binomial::new(alpha, u64::from(n)) else {
        return f64::NAN;
    };
    let lower = b.cdf(u64::from(k));
    (2.0 * lower.min(binomial_upper_tail(k, n, alpha))).min(1.0)
}

/// `P(X ≥ k)` for X ~ Binomial(n, alpha): the one-sided p-value of `k` rejections when the claim
/// is a rate of at most `alpha`.
#[must_use]
pub fn binomial_upper_tail(k: u32, n: u32, alpha: f64) -> f64 {
    let Ok(b) = Binomial::new(alpha, u64::from(n)) else {
        return f64::NAN;
    };
    if k == 0 { 1.0 } else { b.sf(u64::from(k) - 1) }
}

/// Clopper–Pearson interval of a binomial proportion at confidence `1 − level`.
#[must_use]
pub fn clopper_pearson(k: u32, n: u32, level: f64) -> (f64, f64) {
    let (k, n) = (f64::from(k), f64::from(n));
    let lo = if k == 0.0 {
        0.0
    } else {
        Beta::new(k, n - k + 1.0).map_or(0.0, |b| b.inverse_cdf(level / 2.0))
    };
    let hi = if k == n {
        1.0
    } else {
        Beta::new(k + 1.0, n - k).map_or(1.0, |b| b.inverse_cdf(1.0 - level / 2.0))
    };
    (lo, hi)
}

/// Distinct values in first-seen order.
fn distinct<T: PartialEq + Clone>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for x in items {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

fn pooled_line(label: &str, rows: &[&RateRow], alpha: f64) -> String {
    let (k, n) = rows
        .iter()
        .fold((0, 0), |(k, n), r| (k + r.rejections, n + r.trials));
    if n == 0 {
        return String::new();
    }
    let (lo, hi) = clopper_pearson(k, n, 0.05);
    format!(
        "| {label} | {alpha} | {k}/{n} | {:.4} | {lo:.4}–{hi:.4} | {:.3} |\n",
        f64::from(k) / f64::from(n),
        binomial_upper_tail(k, n, alpha)
    )
}

impl CalibrationReport {
    /// An empty report of a run with `options`.
    #[must_use]
    pub fn new(options: &CalibrationOptions, provenance: &Provenance, judge_label: &str) -> Self {
        Self {
            schema: SCHEMA.into(),
            judge: format!("camsim {} — {judge_label}", env!("CARGO_PKG_VERSION")),
            revision: camsim::io::git_revision(),
            command: provenance.command.clone(),
            accumulator: RENDERER_ACCUMULATOR.name().into(),
            tolerance: options.tolerance,
            seed: options.seed,
            trials: options.trials,
            power_trials: options.power_trials,
            alphas: ALPHAS.to_vec(),
            power_alpha: POWER_ALPHA,
            power_target: POWER_TARGET,
            consistency_level: CONSISTENCY_LEVEL,
            rates: Vec::new(),
            power: Vec::new(),
            references: Vec::new(),
            errors: Vec::new(),
            wall_s: 0.0,
            cpu_s: 0.0,
            complete: false,
        }
    }

    /// Why this report's rows cannot be reused by a run of `other` (a fresh report of the new
    /// run's options and build), if they cannot: the same schema, revision, judge, accumulator,
    /// tolerance and seed, or nothing is reused.
    #[must_use]
    pub fn resumable_by(&self, other: &CalibrationReport) -> Option<String> {
        let same = [
            ("schema", self.schema == other.schema),
            ("revision", self.revision == other.revision),
            ("judge", self.judge == other.judge),
            ("accumulator", self.accumulator == other.accumulator),
            ("tolerance", self.tolerance == other.tolerance),
            ("seed", self.seed == other.seed),
        ];
        same.iter()
            .find(|(_, ok)| !ok)
            .map(|(what, _)| format!("its {what} differs from this run's"))
    }

    /// The false-alarm rows of `scene`/`sampler`/`spp` with `trials` renders.
    #[must_use]
    pub fn rate_rows(&self, scene: &str, sampler: &str, spp: u32, trials: u32) -> Vec<RateRow> {
        self.rates
            .iter()
            .filter(|r| {
                r.scene == scene && r.sampler == sampler && r.spp == spp && r.trials == trials
            })
            .cloned()
            .collect()
    }

    /// The power cell of `scene`/`distortion`/`spp` with `trials` renders.
    #[must_use]
    pub fn power_row(
        &self,
        scene: &str,
        distortion: &str,
        spp: u32,
        trials: u32,
    ) -> Option<PowerRow> {
        self.power
            .iter()
            .find(|r| {
                r.scene == scene && r.distortion == distortion && r.spp == spp && r.trials == trials
            })
            .cloned()
    }

    /// Whether every independent-sampler rate is consistent with its α.
    #[must_use]
    pub fn calibrated(&self) -> bool {
        self.errors.is_empty()
            && self
                .rates
                .iter()
                .filter(|r| r.sampler == camsim::image::SamplerKind::Independent.name())
                .all(|r| r.consistent)
    }

    /// The smallest spp at which `scene`/`distortion` reached the power target, if any.
    #[must_use]
    pub fn detection_spp(&self, scene: &str, distortion: &str) -> Option<u32> {
        self.power
            .iter()
            .filter(|r| r.scene == scene && r.distortion == distortion)
            .find(|r| f64::from(r.rejections) >= self.power_target * f64::from(r.trials))
            .map(|r| r.spp)
    }

    /// The Markdown tables, made from the report's fields alone (so the committed `.md` can be
    /// regenerated from the committed `.json`).
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = self.header();
        for sampler in distinct(self.rates.iter().map(|r| r.sampler.as_str())) {
            s += &self.false_alarm_table(sampler);
        }
        if !self.power.is_empty() {
            s += &self.power_table();
        }
        for e in &self.errors {
            let _ = writeln!(s, "\nerror: {e}");
        }
        s
    }

    fn header(&self) -> String {
        let mut s = "# check-image calibration: false alarms and power\n\n".to_string();
        if !self.complete {
            s += "**Partial run** (in progress or cut off): the rows below are complete, the others were not run; `--resume` continues it.\n\n";
        }
        let _ = writeln!(
            s,
            "Generated by `{}` at revision `{}` (report `{}`; the Markdown is made from `calibration.json` alone). Judge: {}. Every render is camsim's (f32 pixels, f64 sums) and is judged under `--accumulator {}`, its true model, with the oracle resolved at each spp from tolerance {:e}. Base seed {}. Run: {:.0} s wall, {:.0} s CPU.\n",
            self.command,
            self.revision.as_deref().unwrap_or("unknown"),
            self.schema,
            self.judge,
            self.accumulator,
            self.tolerance,
            self.seed,
            self.wall_s,
            self.cpu_s
        );
        let t = self.trials;
        let _ = writeln!(
            s,
            "Trials per false-alarm row: {} renders up to {} spp, then {}·{}/spp (equal samples per row), at least {}. Power: {} renders per cell.\n",
            t.full, t.full_up_to_spp, t.full, t.full_up_to_spp, t.min, self.power_trials
        );
        s
    }

    fn false_alarm_table(&self, sampler: &str) -> String {
        let rows: Vec<&RateRow> = self.rates.iter().filter(|r| r.sampler == sampler).collect();
        let mut s = format!(
            "## False alarms, {sampler} sampler (every render correct)\n\nRejections / renders, Clopper–Pearson 95 % interval of the rate, and the two-sided exact binomial p-value against Binomial(renders, α); ✗ marks a row inconsistent with α at {:e}.\n\n",
            self.consistency_level
        );
        s +=
            "| scene | spp | renders | α = 0.05 | 95 % CI | p | α = 0.01 | 95 % CI | p | CPU s |\n";
        s += "|---|---|---|---|---|---|---|---|---|---|\n";
        for scene in distinct(rows.iter().map(|r| r.scene.as_str())) {
            for spp in distinct(rows.iter().filter(|r| r.scene == scene).map(|r| r.spp)) {
                let cells: Vec<&&RateRow> = rows
                    .iter()
                    .filter(|r| r.scene == scene && r.spp == spp)
                    .collect();
                let Some(first) = cells.first() else { continue };
                let _ = write!(s, "| `{scene}` | {spp} | {} |", first.trials);
                for alpha in &self.alphas {
                    match cells.iter().find(|r| r.alpha == *alpha) {
                        Some(r) => {
                            let _ = write!(
                                s,
                                " {}{} | {:.3}–{:.3} | {:.3} |",
                                r.rejections,
                                if r.consistent { "" } else { " ✗" },
                                r.interval.0,
                                r.interval.1,
                                r.p_binomial
                            );
                        }
                        None => s += " | | |",
                    }
                }
                let _ = writeln!(s, " {:.1} |", first.cpu_s);
            }
        }
        s += "\nPooled over scenes (rate, 95 % CI, one-sided binomial P(X ≥ k) under rate α: the claim is ≤ α):\n\n";
        s += "| spp | α | rejections | rate | 95 % CI | P(X ≥ k) |\n|---|---|---|---|---|---|\n";
        for spp in distinct(rows.iter().map(|r| r.spp)) {
            for alpha in &self.alphas {
                let at: Vec<&RateRow> = rows
                    .iter()
                    .copied()
                    .filter(|r| r.spp == spp && r.alpha == *alpha)
                    .collect();
                s += &pooled_line(&spp.to_string(), &at, *alpha);
            }
        }
        for alpha in &self.alphas {
            let at: Vec<&RateRow> = rows.iter().copied().filter(|r| r.alpha == *alpha).collect();
            s += &pooled_line("all", &at, *alpha);
        }
        let bad = rows.iter().filter(|r| !r.consistent).count();
        let _ = writeln!(s, "\n{bad} of {} rows inconsistent with α.\n", rows.len());
        s
    }

    fn power_table(&self) -> String {
        let mut s = format!(
            "## Power at α = {}: rejections / renders (the ladder stops once ≥ {:.0} %)\n\n",
            self.power_alpha,
            100.0 * self.power_target
        );
        s += "\"known-shift reference\": the spp at which a z-test that knows the distorted scene's mean image reaches the same power (`known_shift_detection_spp`); \"never\": the distortion changes no pixel's mean. \"ratio\": judge's detection spp over the reference.\n\n";
        let mut spps: Vec<u32> = distinct(self.power.iter().map(|r| r.spp));
        spps.sort_unstable();
        s += "| scene | distortion |";
        for spp in &spps {
            let _ = write!(s, " {spp} |");
        }
        s += " judge detects at | known-shift reference | ratio |\n|---|---|";
        s += &"---|".repeat(spps.len() + 3);
        s += "\n";
        let keys = distinct(
            self.power
                .iter()
                .map(|r| (r.scene.as_str(), r.distortion.as_str())),
        );
        for (scene, d) in keys {
            let _ = write!(s, "| `{scene}` | {d} |");
            for spp in &spps {
                match self
                    .power
                    .iter()
                    .find(|r| r.scene == scene && r.distortion == d && r.spp == *spp)
                {
                    Some(r) => {
                        let _ = write!(s, " {}/{} |", r.rejections, r.trials);
                    }
                    None => s += " |",
                }
            }
            let detected = self.detection_spp(scene, d);
            let reference = self
                .references
                .iter()
                .find(|r| r.scene == scene && r.distortion == d)
                .and_then(|r| r.known_shift_spp);
            let top = spps.last().copied().unwrap_or(0);
            let _ = writeln!(
                s,
                " {} | {} | {} |",
                detected.map_or_else(|| format!("> {top} spp"), |n| format!("{n} spp")),
                reference.map_or_else(|| "never".into(), |n| format!("{:.0} spp", n.ceil())),
                match (detected, reference) {
                    (Some(n), Some(r)) => format!("{:.0}×", f64::from(n) / r.ceil()),
                    _ => String::new(),
                }
            );
        }
        s
    }
}
