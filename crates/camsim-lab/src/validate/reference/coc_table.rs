//! The CoC equivalence table (`validation/coc_table.csv`, written by
//! `validation/mitsuba/coc_table.py`): blur diameters measured in Mitsuba renders, against
//! camsim's circle of confusion and the seed's two variants.
//!
//! Tolerance: each measured diameter has a standard error from the spread of `batches`
//! independent renders, so (measured − predicted)/SE is Student-t with `batches − 1` degrees of
//! freedom; the critical value is the t quantile at a Šidák-corrected family α over every
//! comparison in the table.

use camsim::optics::{Framing, ThinLens};
use serde::{Deserialize, Deserializer};
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::Path;

/// The table's path under the data root.
pub const COC_TABLE: &str = "validation/coc_table.csv";

/// One row of the CoC table: a configuration and the two measured blur diameters.
#[derive(Debug, Clone, PartialEq)]
pub struct CocRow {
    /// How the exported camera was framed.
    pub framing: Framing,
    /// Focal length, mm.
    pub focal_length_mm: f64,
    /// f-number (focal length / aperture diameter).
    pub f_number: f64,
    /// Focus distance, m.
    pub focus_m: f64,
    /// Depth of the measured emitter, m.
    pub depth_m: f64,
    /// Focus within 2–4 focal lengths (macro range, where the thin-lens variants differ most).
    pub near_macro: bool,
    /// Image width, px.
    pub width_px: u32,
    /// Sensor width, mm.
    pub sensor_width_mm: f64,
    /// `[(point, SE), (edge, SE)]`, px.
    pub measured: [(f64, f64); 2],
    /// The formula columns as stored: `[camsim, seed, shader]`, px.
    pub stored: [f64; 3],
}

/// The CSV's columns that camsim reads (others, such as `side` and `spp`, are ignored).
#[derive(Deserialize)]
struct CsvRow {
    framing: Framing,
    focal_length_mm: f64,
    f_number: f64,
    focus_m: f64,
    depth_m: f64,
    #[serde(deserialize_with = "python_bool")]
    near_macro: bool,
    width_px: u32,
    sensor_width_mm: f64,
    point_px: f64,
    point_se_px: f64,
    edge_px: f64,
    edge_se_px: f64,
    camsim_px: f64,
    seed_px: f64,
    shader_px: f64,
}

/// Python's `str(bool)`: `True` or `False`.
fn python_bool<'de, D: Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
    match String::deserialize(d)?.as_str() {
        "True" => Ok(true),
        "False" => Ok(false),
        other => Err(serde::de::Error::custom(format!(
            "expected True or False, got {other:?}"
        ))),
    }
}

impl From<CsvRow> for CocRow {
    fn from(r: CsvRow) -> Self {
        Self {
            framing: r.framing,
            focal_length_mm: r.focal_length_mm,
            f_number: r.f_number,
            focus_m: r.focus_m,
            depth_m: r.depth_m,
            near_macro: r.near_macro,
            width_px: r.width_px,
            sensor_width_mm: r.sensor_width_mm,
            measured: [(r.point_px, r.point_se_px), (r.edge_px, r.edge_se_px)],
            stored: [r.camsim_px, r.seed_px, r.shader_px],
        }
    }
}

/// Parse the CoC table's CSV text (header row first; columns found by name).
pub fn parse_coc_csv(text: &str) -> Result<Vec<CocRow>, String> {
    csv::Reader::from_reader(text.as_bytes())
        .deserialize::<CsvRow>()
        .map(|row| row.map(CocRow::from).map_err(|e| e.to_string()))
        .collect()
}

/// Read and parse [`COC_TABLE`] under `data_root`.
pub fn read_coc_table(data_root: &Path) -> Result<Vec<CocRow>, String> {
    let path = data_root.join(COC_TABLE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse_coc_csv(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// `[camsim, seed variant, shader form]`, unsigned, px, for the row's lens with its aperture
/// diameter scaled by `aperture_scale` (1 for the true lens; ≠ 1 for power twins); `None` if the
/// scaled lens is invalid.
#[must_use]
pub fn coc_formulas_px(r: &CocRow, aperture_scale: f64) -> Option<[f64; 3]> {
    let f = r.focal_length_mm * 1e-3;
    let lens = ThinLens::new(f, aperture_scale * f / r.f_number, r.focus_m).ok()?;
    let w = r.sensor_width_mm * 1e-3;
    let px = f64::from(r.width_px) / w;
    let camsim = r
        .framing
        .signed_coc_px(&lens, r.depth_m, w, r.width_px)
        .abs();
    let seed = lens.seed_variant_coc_m(r.depth_m) * px;
    let shader = ThinLens::shader_coc(lens.shader_aperture_size_m(), r.depth_m, r.focus_m) * px;
    Some([camsim, seed, shader])
}

/// Two-sided Student-t critical value for `comparisons` tests at family level `family_alpha`,
/// with `batches − 1` degrees of freedom; +∞ if `batches < 2`.
#[must_use]
pub fn critical_t(comparisons: usize, family_alpha: f64, batches: u32) -> f64 {
    let per_test = camsim::stats::sidak::sidak(family_alpha, comparisons);
    StudentsT::new(0.0, 1.0, f64::from(batches) - 1.0)
        .map(|t| t.inverse_cdf(1.0 - per_test / 2.0))
        .unwrap_or(f64::INFINITY)
}

/// The verdict on one formula over the table.
#[derive(Debug, Clone, PartialEq)]
pub struct FormulaVerdict {
    /// Worst |relative error| against the point measurement.
    pub worst_rel_error: f64,
    /// Worst |t| = |pred − measured| / SE over both measurements.
    pub worst_t: f64,
    /// Comparisons where the formula differs from camsim's by more than 2 tolerances.
    pub distinguishable: usize,
    /// Of those, how many the measurement rejects (|t| above the critical value).
    pub rejected_where_distinguishable: usize,
}

/// Evaluate formula `k` (0 camsim, 1 seed, 2 shader) on every row, against critical value
/// `t_crit`, with the aperture scaled by `aperture_scale`.
#[must_use]
pub fn judge_formula(
    rows: &[CocRow],
    k: usize,
    t_crit: f64,
    aperture_scale: f64,
) -> FormulaVerdict {
    let mut v = FormulaVerdict {
        worst_rel_error: 0.0,
        worst_t: 0.0,
        distinguishable: 0,
        rejected_where_distinguishable: 0,
    };
    for r in rows {
        let (Some(f), Some(truth)) = (coc_formulas_px(r, aperture_scale), coc_formulas_px(r, 1.0))
        else {
            v.worst_t = f64::INFINITY;
            continue;
        };
        v.worst_rel_error = v.worst_rel_error.max((f[k] / r.measured[0].0 - 1.0).abs());
        for (value, se) in r.measured {
            let t = (f[k] - value).abs() / se;
            v.worst_t = v.worst_t.max(t);
            if (f[k] - truth[0]).abs() > 2.0 * t_crit * se {
                v.distinguishable += 1;
                if t > t_crit {
                    v.rejected_where_distinguishable += 1;
                }
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "framing,focal_length_mm,f_number,focus_m,depth_m,side,near_macro,width_px,sensor_width_mm,emitter_image_px,point_px,point_se_px,edge_px,edge_se_px,camsim_px,seed_px,shader_px,spp";

    #[test]
    fn parses_rows_by_column_name() {
        let text = format!(
            "{HEADER}\nphysical,24,1.4,0.3,0.2,front,True,1546,36,9.6,31.98,0.023,31.97,0.031,32.0,33.4,32.0,4096\n"
        );
        let rows = parse_coc_csv(&text).unwrap();
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!(r.framing, Framing::Physical);
        assert!(r.near_macro);
        assert_eq!(r.width_px, 1546);
        assert_eq!(r.measured, [(31.98, 0.023), (31.97, 0.031)]);
        assert_eq!(r.stored, [32.0, 33.4, 32.0]);
    }

    #[test]
    fn bad_cells_are_errors_that_name_the_record() {
        let bad_framing = format!(
            "{HEADER}\nsideways,24,1.4,0.3,0.2,front,False,1546,36,9.6,31.98,0.023,31.97,0.031,32.0,33.4,32.0,4096\n"
        );
        let e = parse_coc_csv(&bad_framing).unwrap_err();
        assert!(e.contains("sideways"), "{e}");
        let bad_bool = bad_framing
            .replace("sideways", "physical")
            .replace("False", "yes");
        let e = parse_coc_csv(&bad_bool).unwrap_err();
        assert!(e.contains("True or False"), "{e}");
        let short = format!("{HEADER}\nphysical,24\n");
        assert!(parse_coc_csv(&short).is_err());
    }
}
