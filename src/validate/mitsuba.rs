//! Mitsuba group: the stored references' manifest, camsim renders compared with them, and the
//! CoC equivalence table (`validation/coc_table.csv`).

use super::CheckResult;
use super::reference::{
    COC_TABLE, COMPARE_SEED, COMPARE_SPP, MANIFEST, REFERENCE_SCENES, check_manifest,
    compare_with_reference, critical_t, judge_formula, read_coc_table,
};
use crate::oracle::judge::REQUIRED_PASS_FRACTION;
use std::path::Path;

/// `camsim validate` rows for the stored Mitsuba artefacts under `root` (a checkout of the
/// repository): the manifest hashes, camsim's renders against the references, and the CoC table
/// for camsim's formula (must pass) and the seed's and shader forms (must be rejected wherever
/// distinguishable).
pub fn mitsuba(out: &mut Vec<CheckResult>, root: &Path) {
    let group = "mitsuba";
    let (err, detail) = match check_manifest(root) {
        Ok(n) => (0.0, format!("{n} files match {MANIFEST}")),
        Err(e) => (1.0, e),
    };
    out.push(CheckResult::exact(
        group,
        "reference manifest sha256".into(),
        err,
        0.0,
        detail,
    ));
    let rows = match read_coc_table(root) {
        Ok(r) if !r.is_empty() => r,
        result => {
            let why = result
                .err()
                .unwrap_or_else(|| format!("{COC_TABLE} has no rows"));
            out.push(CheckResult::exact(
                group,
                "CoC table".into(),
                f64::INFINITY,
                0.0,
                why,
            ));
            return;
        }
    };
    for name in REFERENCE_SCENES {
        let result = std::fs::read_to_string(root.join(format!("data/scenes/{name}.json")))
            .map_err(|e| e.to_string())
            .and_then(|json| {
                let exr = root.join(format!("data/mitsuba/{name}.exr"));
                compare_with_reference(&json, &exr, COMPARE_SPP, COMPARE_SEED, 1e-4)
            });
        let (miss, detail) = match result {
            Ok(c) => (
                1.0 - c.verdict.pass_fraction,
                format!(
                    "camsim {COMPARE_SPP} spp vs Mitsuba: {:.4} of pixels within |z| ≤ {:.2}, mean z² {:.3}",
                    c.verdict.pass_fraction, c.verdict.z_threshold, c.mean_z2_noisy
                ),
            ),
            Err(e) => (f64::INFINITY, e),
        };
        out.push(CheckResult::exact(
            group,
            format!("{name}: camsim render vs stored Mitsuba reference (failing pixel fraction)"),
            miss,
            1.0 - REQUIRED_PASS_FRACTION,
            detail,
        ));
    }
    let t = critical_t(rows.len() * 6, 1e-4, 16);
    let camsim = judge_formula(&rows, 0, t, 1.0);
    out.push(CheckResult::exact(
        group,
        "CoC table: camsim signed_coc_px vs Mitsuba (max |t|)".into(),
        camsim.worst_t,
        t,
        format!(
            "{} rows, worst relative error {:.3}%",
            rows.len(),
            100.0 * camsim.worst_rel_error
        ),
    ));
    for (k, name) in [(1, "seed variant"), (2, "shader form")] {
        let v = judge_formula(&rows, k, t, 1.0);
        let missed = (v.distinguishable - v.rejected_where_distinguishable) as f64;
        out.push(CheckResult::exact(
            group,
            format!("CoC table: {name} rejected where distinguishable"),
            if v.distinguishable == 0 {
                f64::INFINITY
            } else {
                missed
            },
            0.0,
            format!(
                "{} of {} distinguishable comparisons rejected, worst relative error {:.1}%",
                v.rejected_where_distinguishable,
                v.distinguishable,
                100.0 * v.worst_rel_error
            ),
        ));
    }
}
