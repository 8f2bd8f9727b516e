//! Re-checks `validation/coc_table.csv` (Mitsuba 3 blur diameters measured by
//! `validation/mitsuba/coc_table.py`) against the CoC formulas recomputed from camsim's optics.
//! camsim's CoC must pass everywhere; the seed's variant and the shader form must be rejected
//! wherever they differ from camsim's by more than twice the tolerance (see
//! `camsim_lab::validate::reference::coc_table` for the tolerance's justification).

use camsim::optics::Framing;
use camsim_lab::validate::reference::{
    CocRow, coc_formulas_px, critical_t, judge_formula, read_coc_table,
};

const BATCHES: u32 = 16;
const FAMILY_ALPHA: f64 = 1e-4;

fn rows() -> Vec<CocRow> {
    read_coc_table(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../.."
    )))
    .unwrap()
}

fn t_crit(rows: &[CocRow]) -> f64 {
    critical_t(rows.len() * 2 * 3, FAMILY_ALPHA, BATCHES)
}

#[test]
fn table_covers_the_required_grid() {
    let rows = rows();
    let mut configs: Vec<[u64; 4]> = rows
        .iter()
        .map(|r| [r.focal_length_mm, r.f_number, r.focus_m, r.depth_m].map(f64::to_bits))
        .collect();
    configs.sort_unstable();
    configs.dedup();
    assert!(configs.len() >= 24, "{} configurations", configs.len());
    let range = |g: fn(&CocRow) -> f64| {
        rows.iter()
            .map(g)
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)))
    };
    assert_eq!(range(|r| r.focal_length_mm), (24.0, 200.0));
    assert_eq!(range(|r| r.f_number), (1.4, 16.0));
    assert_eq!(range(|r| r.focus_m), (0.3, 20.0));
    assert!(rows.iter().filter(|r| r.near_macro).count() >= 6);
    assert!(
        rows.iter().any(|r| r.depth_m < r.focus_m) && rows.iter().any(|r| r.depth_m > r.focus_m)
    );
    assert!(rows.iter().any(|r| r.framing == Framing::Physical));
    assert!(rows.iter().any(|r| r.framing == Framing::FocalLength));
    for r in &rows {
        let f = r.focal_length_mm * 1e-3;
        assert_eq!(2.0 * f <= r.focus_m && r.focus_m <= 4.0 * f, r.near_macro);
    }
}

#[test]
fn stored_formula_columns_are_camsims_formulas() {
    for r in rows() {
        let f = coc_formulas_px(&r, 1.0).unwrap();
        for (k, (ours, stored)) in f.iter().zip(r.stored).enumerate() {
            assert!(
                (ours / stored - 1.0).abs() < 1e-5,
                "column {k}: {ours} vs {stored}"
            );
        }
    }
}

#[test]
fn camsims_coc_matches_mitsuba_and_the_seed_and_shader_forms_do_not() {
    let rows = rows();
    let t = t_crit(&rows);
    assert!(t > 5.0 && t < 20.0, "critical t {t}");
    let camsim = judge_formula(&rows, 0, t, 1.0);
    assert!(
        camsim.worst_t <= t,
        "camsim's CoC outside tolerance: {camsim:?} (t_crit {t})"
    );
    for (k, name) in [(1, "seed variant"), (2, "shader form")] {
        let v = judge_formula(&rows, k, t, 1.0);
        assert_eq!(
            v.rejected_where_distinguishable, v.distinguishable,
            "{name}: {v:?}"
        );
        assert!(v.distinguishable >= 20, "{name}: {v:?}");
    }
}

#[test]
fn power_twin_a_two_percent_aperture_error_is_rejected() {
    let rows = rows();
    let t = t_crit(&rows);
    let wrong = judge_formula(&rows, 0, t, 1.02);
    assert!(wrong.worst_t > t, "a 2% aperture error passed: {wrong:?}");
    let rejected = rows
        .iter()
        .filter(|r| {
            let f = coc_formulas_px(r, 1.02).unwrap()[0];
            r.measured.iter().any(|(v, se)| (f - v).abs() / se > t)
        })
        .count();
    assert!(
        rejected * 2 > rows.len(),
        "a 2% aperture error was rejected in only {rejected} rows"
    );
}
