//! The hash quality table: every hash (and the power twins) through the battery, Šidák-corrected,
//! with the verdicts "fit for grain" and "fit for aperture/time sampling".

use super::HashKind;
use super::quality::{BATTERY_TESTS, BatterySize, TestOutcome, UnitField, battery};
use super::twins::{Leaky, LinearSeed, Quantized};
use camsim::stats::sidak::sidak;
use serde::Serialize;

/// What a hash is fit for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Fitness {
    /// Film grain: uniform, and uncorrelated with its screen and frame neighbours, for keys below
    /// 2¹⁶ (offsets 0 and 4096).
    pub grain: bool,
    /// Aperture and time sampling: every test passes, including 2¹⁶ and 2²⁰ offsets (sample
    /// indices) and avalanche.
    pub sampling: bool,
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HashRow {
    /// Hash or twin name.
    pub name: String,
    /// Whether this row is a power twin (expected to fail).
    pub twin: bool,
    /// Every test's outcome.
    pub tests: Vec<TestOutcome>,
    /// Names of the tests rejected at the per-test level.
    pub rejected: Vec<String>,
    /// The verdicts (from this battery alone; `dieharder` is added by [`with_dieharder`]).
    pub fitness: Fitness,
    /// `dieharder` summary, if it was run: (passed, weak, failed).
    pub dieharder: Option<(u32, u32, u32)>,
}

/// The whole table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HashTable {
    /// Family-wise level.
    pub alpha: f64,
    /// Per-test level after Šidák over every test of every row.
    pub alpha_per_test: f64,
    /// Battery size.
    pub size: BatterySize,
    /// Rows: hashes in [`HashKind::ALL`] order, then the twins.
    pub rows: Vec<HashRow>,
}

/// The twins of the table. `Leaky` sits near threshold for `size` (lag-1 correlation of about
/// 7 standard errors).
#[must_use]
pub fn twins(size: BatterySize) -> Vec<Box<dyn UnitField>> {
    let n = f64::from(size.side).powi(2);
    vec![
        Box::new(Leaky {
            base: super::WINNER,
            epsilon: 7.0 / n.sqrt(),
        }),
        Box::new(Quantized {
            base: super::WINNER,
            bits: 12,
        }),
        Box::new(LinearSeed),
    ]
}

fn is_screen_test(name: &str) -> bool {
    (name.ends_with("@0") || name.ends_with("@4096")) && !name.starts_with("avalanche")
}

fn row(f: &dyn UnitField, twin: bool, size: BatterySize, seed: u64, alpha1: f64) -> HashRow {
    let tests = battery(f, size, seed);
    let rejected: Vec<String> = tests
        .iter()
        .filter(|t| t.p_value.is_nan() || t.p_value < alpha1)
        .map(|t| t.test.clone())
        .collect();
    let fitness = Fitness {
        grain: !rejected.iter().any(|t| is_screen_test(t)),
        sampling: rejected.is_empty(),
    };
    HashRow {
        name: f.label(),
        twin,
        tests,
        rejected,
        fitness,
        dieharder: None,
    }
}

/// Run the battery on every hash and twin at family-wise level `alpha`.
#[must_use]
pub fn hash_table(size: BatterySize, alpha: f64, seed: u64) -> HashTable {
    let twins = twins(size);
    let rows_total = HashKind::ALL.len() + twins.len();
    let alpha1 = sidak(alpha, rows_total * BATTERY_TESTS);
    let mut rows: Vec<HashRow> = HashKind::ALL
        .iter()
        .map(|h| row(h, false, size, seed, alpha1))
        .collect();
    rows.extend(
        twins
            .iter()
            .map(|t| row(t.as_ref(), true, size, seed, alpha1)),
    );
    HashTable {
        alpha,
        alpha_per_test: alpha1,
        size,
        rows,
    }
}

/// Fold `dieharder` results into the verdicts: a hash with any FAILED test is fit for nothing.
/// `results` maps a hash name to (passed, weak, failed).
pub fn with_dieharder(table: &mut HashTable, results: &[(String, (u32, u32, u32))]) {
    for row in &mut table.rows {
        if let Some((_, r)) = results.iter().find(|(n, _)| *n == row.name) {
            row.dieharder = Some(*r);
            if r.2 > 0 {
                row.fitness = Fitness {
                    grain: false,
                    sampling: false,
                };
            }
        }
    }
}

/// Count PASSED / WEAK / FAILED assessments in `dieharder` output text.
#[must_use]
pub fn parse_dieharder(text: &str) -> (u32, u32, u32) {
    let mut c = (0, 0, 0);
    for line in text.lines() {
        let last = line.rsplit('|').next().unwrap_or("").trim();
        match last {
            "PASSED" => c.0 += 1,
            "WEAK" => c.1 += 1,
            "FAILED" => c.2 += 1,
            _ => {}
        }
    }
    c
}

impl HashTable {
    /// The table as Markdown.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "Battery: {side}² keys per test, {ak} avalanche keys; {n} tests per row; family α = {a:e}, \
             Šidák per-test α = {a1:.3e}.\n\n\
             | hash | rejected / tests | worst p | uniformity (screen) | correlation (screen) | large coordinates | avalanche | dieharder (pass/weak/fail) | grain | sampling |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
            side = self.size.side,
            ak = self.size.avalanche_keys,
            n = BATTERY_TESTS,
            a = self.alpha,
            a1 = self.alpha_per_test,
        );
        for r in &self.rows {
            let ok = |pred: &dyn Fn(&str) -> bool| {
                let bad: Vec<&String> = r.rejected.iter().filter(|t| pred(t)).collect();
                if bad.is_empty() {
                    "pass".to_owned()
                } else {
                    format!("**fail** ({})", bad.len())
                }
            };
            let worst = r
                .tests
                .iter()
                .map(|t| t.p_value)
                .fold(f64::INFINITY, f64::min);
            let dh = r
                .dieharder
                .map_or("not run".to_owned(), |(p, w, f)| format!("{p}/{w}/{f}"));
            let yes = |b: bool| if b { "yes" } else { "no" };
            s.push_str(&format!(
                "| {}{} | {} / {} | {:.2e} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.name,
                if r.twin { " (twin)" } else { "" },
                r.rejected.len(),
                r.tests.len(),
                worst,
                ok(&|t| t.starts_with("uniformity") && is_screen_test(t)),
                ok(&|t| (t.starts_with("corr") || t.starts_with("pairs")) && is_screen_test(t)),
                ok(&|t| !is_screen_test(t) && !t.starts_with("avalanche")),
                ok(&|t| t.starts_with("avalanche")),
                dh,
                yes(r.fitness.grain),
                yes(r.fitness.sampling),
            ));
        }
        s
    }

    /// Every test of every row as CSV: `name,twin,test,statistic,p_value,n,rejected`.
    #[must_use]
    pub fn csv(&self) -> String {
        let mut s = String::from("name,twin,test,statistic,p_value,n,rejected\n");
        for r in &self.rows {
            for t in &r.tests {
                s.push_str(&format!(
                    "{},{},{},{:.6e},{:.6e},{},{}\n",
                    r.name,
                    r.twin,
                    t.test,
                    t.statistic,
                    t.p_value,
                    t.n,
                    r.rejected.contains(&t.test)
                ));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dieharder_lines_are_counted() {
        let text = "   diehard_birthdays|   0|       100|     100|0.51841831|  PASSED  \n\
                    rgb_bitdist|   1|  100000|     100|0.00311111|   WEAK   \n\
                    sts_serial|  16|  100000|     100|0.00000000|  FAILED  \n#=====|";
        assert_eq!(parse_dieharder(text), (1, 1, 1));
    }
}
