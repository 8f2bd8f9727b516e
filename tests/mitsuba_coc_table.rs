//! Re-checks `validation/coc_table.csv` (Mitsuba 3 blur diameters measured by
//! `validation/mitsuba/coc_table.py`) against the CoC formulas, recomputed here from camsim's optics.
//!
//! Tolerance: each measured diameter carries a standard error from the spread of BATCHES
//! independent renders, so (measured − predicted)/SE is Student-t with BATCHES − 1 degrees of
//! freedom. The critical value is the t quantile at a Šidák-corrected family α = 1e-4 over every
//! comparison in the table. camsim's CoC must pass everywhere; the seed's variant and the shader
//! form must fail wherever they differ from camsim's by more than twice the tolerance.

use camsim::optics::{Framing, ThinLens};
use statrs::distribution::{ContinuousCDF, StudentsT};

const BATCHES: f64 = 16.0;
const FAMILY_ALPHA: f64 = 1e-4;

struct Row {
    framing: Framing,
    f_mm: f64,
    n: f64,
    s1: f64,
    s2: f64,
    near_macro: bool,
    width_px: u32,
    sensor_w_mm: f64,
    measured: [(f64, f64); 2],
    stored: [f64; 3],
}

fn rows() -> Vec<Row> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/validation/coc_table.csv");
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    let num = |v: &Vec<&str>, name: &str| -> f64 { v[col(name)].parse().unwrap() };
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            Row {
                framing: match v[col("framing")] {
                    "physical" => Framing::Physical,
                    "focal_length" => Framing::FocalLength,
                    other => panic!("framing {other}"),
                },
                f_mm: num(&v, "focal_length_mm"),
                n: num(&v, "f_number"),
                s1: num(&v, "focus_m"),
                s2: num(&v, "depth_m"),
                near_macro: v[col("near_macro")] == "True",
                width_px: num(&v, "width_px") as u32,
                sensor_w_mm: num(&v, "sensor_width_mm"),
                measured: [
                    (num(&v, "point_px"), num(&v, "point_se_px")),
                    (num(&v, "edge_px"), num(&v, "edge_se_px")),
                ],
                stored: [
                    num(&v, "camsim_px"),
                    num(&v, "seed_px"),
                    num(&v, "shader_px"),
                ],
            }
        })
        .collect()
}

/// `[camsim, seed variant, shader form]`, unsigned, px; `aperture_scale` = 1 for the true lens.
fn formulas(r: &Row, aperture_scale: f64) -> [f64; 3] {
    let f = r.f_mm * 1e-3;
    let lens = ThinLens::new(f, aperture_scale * f / r.n, r.s1).unwrap();
    let w = r.sensor_w_mm * 1e-3;
    let px = f64::from(r.width_px) / w;
    let camsim = r.framing.signed_coc_px(&lens, r.s2, w, r.width_px).abs();
    let seed = lens.seed_variant_coc_m(r.s2) * px;
    let shader = ThinLens::shader_coc(lens.shader_aperture_size_m(), r.s2, r.s1) * px;
    [camsim, seed, shader]
}

fn critical_t(comparisons: usize) -> f64 {
    let per_test = 1.0 - (1.0 - FAMILY_ALPHA).powf(1.0 / comparisons as f64);
    StudentsT::new(0.0, 1.0, BATCHES - 1.0)
        .unwrap()
        .inverse_cdf(1.0 - per_test / 2.0)
}

#[test]
fn table_covers_the_required_grid() {
    let rows = rows();
    let mut configs: Vec<[u64; 4]> = rows
        .iter()
        .map(|r| [r.f_mm, r.n, r.s1, r.s2].map(f64::to_bits))
        .collect();
    configs.sort_unstable();
    configs.dedup();
    assert!(configs.len() >= 24, "{} configurations", configs.len());
    let range = |g: fn(&Row) -> f64| {
        rows.iter()
            .map(g)
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)))
    };
    assert_eq!(range(|r| r.f_mm), (24.0, 200.0));
    assert_eq!(range(|r| r.n), (1.4, 16.0));
    assert_eq!(range(|r| r.s1), (0.3, 20.0));
    assert!(rows.iter().filter(|r| r.near_macro).count() >= 6);
    assert!(rows.iter().any(|r| r.s2 < r.s1) && rows.iter().any(|r| r.s2 > r.s1));
    assert!(rows.iter().any(|r| r.framing == Framing::Physical));
    assert!(rows.iter().any(|r| r.framing == Framing::FocalLength));
    for r in &rows {
        let near_macro = 2.0 * r.f_mm * 1e-3 <= r.s1 && r.s1 <= 4.0 * r.f_mm * 1e-3;
        assert_eq!(near_macro, r.near_macro);
    }
}

#[test]
fn stored_formula_columns_are_camsims_formulas() {
    for r in rows() {
        let f = formulas(&r, 1.0);
        for k in 0..3 {
            assert!(
                (f[k] / r.stored[k] - 1.0).abs() < 1e-5,
                "column {k}: {} vs {}",
                f[k],
                r.stored[k]
            );
        }
    }
}

/// Rows (index, measurement) where `pred` is outside the tolerance.
fn failures(rows: &[Row], t: f64, pick: impl Fn(&Row) -> f64) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        for (m, (value, se)) in r.measured.iter().enumerate() {
            let z = (pick(r) - value) / se;
            if z.abs() > t {
                out.push((i, m, z));
            }
        }
    }
    out
}

#[test]
fn camsims_coc_matches_mitsuba_and_the_seed_and_shader_forms_do_not() {
    let rows = rows();
    let t = critical_t(rows.len() * 2 * 3);
    assert!(t > 5.0 && t < 20.0, "critical t {t}");
    let bad = failures(&rows, t, |r| formulas(r, 1.0)[0]);
    assert!(
        bad.is_empty(),
        "camsim's CoC outside tolerance (row, measurement, t): {bad:?}"
    );
    for (k, name) in [(1, "seed variant"), (2, "shader form")] {
        // Where the formula differs from camsim's by more than 2 tolerances, it must be rejected.
        let mut distinguishable = 0;
        for (i, r) in rows.iter().enumerate() {
            let f = formulas(r, 1.0);
            for (value, se) in r.measured {
                if (f[k] - f[0]).abs() > 2.0 * t * se {
                    distinguishable += 1;
                    assert!(
                        (f[k] - value).abs() > t * se,
                        "{name} not rejected in row {i}"
                    );
                }
            }
        }
        assert!(
            distinguishable >= 20,
            "{name}: only {distinguishable} distinguishable comparisons"
        );
    }
}

#[test]
fn power_twin_a_two_percent_aperture_error_is_rejected() {
    let rows = rows();
    let t = critical_t(rows.len() * 2 * 3);
    let bad = failures(&rows, t, |r| formulas(r, 1.02)[0]);
    assert!(
        bad.len() > rows.len(),
        "a 2% aperture error failed only {} comparisons",
        bad.len()
    );
}
