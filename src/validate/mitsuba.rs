//! Mitsuba group: the stored references' manifest, camsim renders compared with them, and the
//! CoC equivalence table (`validation/coc_table.csv`). Paths are relative to the working
//! directory, which is the repository root when run as documented.
//!
//! Each comparison and the CoC table are goodness-of-fit checks inside the suite's one Šidák
//! split: each receives the per-check level `α₁` as its own family level (over pixels, or over
//! table comparisons). The seed-variant and shader-form rows are power twins of the CoC table.

use super::{CheckKind, Outcome, Planned, case_seed};
use crate::export::reference_checks::{
    COMPARE_SPP, CocRow, PIXEL_PASS_FRACTION, REFERENCE_SCENES, check_manifest,
    compare_with_reference, critical_t, judge_formula, parse_coc_csv,
};
use std::path::Path;

const GROUP: &str = "mitsuba";

/// Batches behind each measured CoC diameter (its standard error), `validation/coc_table.csv`.
const COC_BATCHES: u32 = 16;

/// Plan the Mitsuba group.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64) {
    plans.push(Planned::new(
        GROUP,
        "reference manifest sha256",
        CheckKind::Exact,
        |_| match check_manifest(Path::new(".")) {
            Ok(n) => Outcome::Measured {
                error: 0.0,
                tolerance: 0.0,
                detail: format!("{n} files match data/mitsuba/manifest.json"),
            },
            Err(e) => Outcome::Error(e),
        },
    ));
    for name in REFERENCE_SCENES {
        let check =
            format!("{name}: camsim render vs stored Mitsuba reference (failing pixel fraction)");
        let seed = case_seed(base_seed, GROUP, &check);
        plans.push(Planned::new(
            GROUP,
            check,
            CheckKind::GoodnessOfFit,
            move |alpha1| compare(name, seed, alpha1),
        ));
    }
    plans.push(Planned::new(
        GROUP,
        "CoC table: camsim signed_coc_px vs Mitsuba (max |t|)",
        CheckKind::GoodnessOfFit,
        |alpha1| coc_table(0, alpha1),
    ));
    for (k, name) in [(1, "seed variant"), (2, "shader form")] {
        plans.push(Planned::new(
            GROUP,
            format!("CoC table: {name} rejected where distinguishable"),
            CheckKind::PowerTwin,
            move |alpha1| coc_table(k, alpha1),
        ));
    }
}

/// camsim's render of reference scene `name` (seed `seed`) against the stored Mitsuba render.
fn compare(name: &str, seed: u64, alpha1: f64) -> Outcome {
    let root = Path::new(".");
    let result = std::fs::read_to_string(root.join(format!("data/scenes/{name}.json")))
        .map_err(|e| e.to_string())
        .and_then(|json| {
            let exr = root.join(format!("data/mitsuba/{name}.exr"));
            compare_with_reference(&json, &exr, COMPARE_SPP, seed, alpha1)
        });
    match result {
        Ok(c) => Outcome::Judged {
            statistic: 1.0 - c.pass_fraction,
            p_value: None,
            rejected: c.pass_fraction < PIXEL_PASS_FRACTION,
            detail: format!(
                "camsim {COMPARE_SPP} spp vs Mitsuba: {:.4} of pixels within |z| ≤ {:.2} (need ≥ \
                 {PIXEL_PASS_FRACTION}), mean z² {:.3}",
                c.pass_fraction, c.z_threshold, c.mean_z2_noisy
            ),
        },
        Err(e) => Outcome::Error(e),
    }
}

fn coc_rows() -> Result<Vec<CocRow>, String> {
    let rows = std::fs::read_to_string("validation/coc_table.csv")
        .map_err(|e| e.to_string())
        .and_then(|t| parse_coc_csv(&t));
    match rows {
        Ok(r) if !r.is_empty() => Ok(r),
        _ => Err("validation/coc_table.csv missing or unreadable (run from the repo root)".into()),
    }
}

/// Formula `k` (0 camsim, 1 seed variant, 2 shader form) against the measured CoC table, with
/// the Student-t critical value at family level `alpha1` over every comparison of the table.
fn coc_table(k: usize, alpha1: f64) -> Outcome {
    let rows = match coc_rows() {
        Ok(r) => r,
        Err(e) => return Outcome::Error(e),
    };
    let t = critical_t(rows.len() * 6, alpha1, COC_BATCHES);
    let v = judge_formula(&rows, k, t, 1.0);
    if k == 0 {
        return Outcome::Judged {
            statistic: v.worst_t,
            p_value: None,
            rejected: !(v.worst_t <= t),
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
