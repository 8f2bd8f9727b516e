//! The shutter cases of the validation suite: goodness-of-fit cases (sampler = target) and power
//! twins (a known-wrong sampler tested against the target; the test must reject). The suite's
//! shutter group and plots and this module's tests (`shutter_cases_tests.rs`) run the same
//! harness on the same cases.
//!
//! The rolling-shutter cases sample with [`RollingShutter::row_shutter`] and test against
//! [`RollingRowTrapezoid`], a closed form written from the documented conventions only.

use camsim::sampling::rng::{keyed_rng, u64_to_unit_f64};
use camsim::sampling::shutter::{
    RollingShutter, Shutter, ShutterCurve, Tabulated, Trapezoid, Triangle,
};
use camsim::stats::ks::{KsError, KsOutcome, ks_test_cdf};
use rand::Rng;

/// One validation case: draw times from `sampler`, KS-test them against `target`.
#[derive(Debug, Clone, PartialEq)]
pub struct ShutterCase {
    /// Stable name for reports, e.g. `trapezoid(0.1,0.5)` or `twin/box-centred-on-close`.
    pub name: String,
    /// The distribution the samples are tested against.
    pub target: ShutterTarget,
    /// The distribution the samples are drawn from.
    pub(crate) sampler: Shutter,
    /// True for power twins: the test must reject.
    pub expect_reject: bool,
}

/// What a case's samples are tested against.
#[derive(Debug, Clone, PartialEq)]
pub enum ShutterTarget {
    /// A shutter's own closed-form cdf.
    Curve(Shutter),
    /// A rolling-shutter row, written out independently of [`RollingShutter`].
    RollingRow(RollingRowTrapezoid),
}

impl ShutterTarget {
    /// `P(T ≤ t_s)`.
    #[must_use]
    pub fn cdf(&self, t_s: f64) -> f64 {
        match self {
            ShutterTarget::Curve(s) => s.cdf(t_s),
            ShutterTarget::RollingRow(r) => r.cdf(t_s),
        }
    }
    /// Short name for reports.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            ShutterTarget::Curve(s) => s.curve().name(),
            ShutterTarget::RollingRow(_) => "rolling-row closed form",
        }
    }
}

/// The time cdf of one row of a rolling shutter whose top row exposes with a trapezoid curve,
/// written out from the documented conventions alone: row 0 is the top row, row `r` is delayed by
/// `δ(r) = readout_s·r/(rows − 1)`, and the trapezoid (`a` = rise, `b` = fall, plateau
/// `h = 2/(2 − a − b)`) has `F(x) = h·x²/(2a)`, `h·(x − a/2)`, `1 − h·(1 − x)²/(2b)` on its
/// three pieces. It calls neither [`RollingShutter`] nor [`Trapezoid`], so a test of the
/// rolling-shutter sampler against it is not circular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollingRowTrapezoid {
    /// Top row's opening time, seconds.
    pub(crate) open_s: f64,
    /// Exposure of one row, seconds (> 0).
    pub(crate) duration_s: f64,
    /// Opening ramp, fraction of the exposure.
    pub(crate) rise: f64,
    /// Closing ramp, fraction of the exposure.
    pub(crate) fall: f64,
    /// Readout time, seconds: first row's start to last row's start.
    pub(crate) readout_s: f64,
    /// Number of rows (≥ 2).
    pub(crate) rows: u32,
    /// The row.
    pub(crate) row: u32,
}

impl RollingRowTrapezoid {
    /// `P(T ≤ t_s)` for the row's exposure times.
    #[must_use]
    pub(crate) fn cdf(&self, t_s: f64) -> f64 {
        let delay_s = self.readout_s * f64::from(self.row) / f64::from(self.rows - 1);
        let x = (t_s - self.open_s - delay_s) / self.duration_s;
        let (a, b) = (self.rise, self.fall);
        let h = 2.0 / (2.0 - a - b);
        if x <= 0.0 {
            0.0
        } else if x >= 1.0 {
            1.0
        } else if x < a {
            h * x * x / (2.0 * a)
        } else if x <= 1.0 - b {
            h * (x - 0.5 * a)
        } else {
            1.0 - h * (1.0 - x) * (1.0 - x) / (2.0 * b)
        }
    }
}

impl ShutterCase {
    /// KS test of `samples` against the target at level `alpha`.
    pub fn ks(&self, samples: &[f64], alpha: f64) -> Result<KsOutcome, KsError> {
        match &self.target {
            // The shutter's own cdf on its support [open, close], as statrs' form of it.
            ShutterTarget::Curve(s) => {
                ks_test_cdf(samples, |t| s.cdf(t), s.open_s(), s.close_s(), alpha)
            }
            ShutterTarget::RollingRow(r) => ks_test_cdf(
                samples,
                |t| r.cdf(t),
                f64::NEG_INFINITY,
                f64::INFINITY,
                alpha,
            ),
        }
    }

    /// `n` sample times; sample `i` uses `keyed_rng(seed, [CASE_KEY, i])` (per-sample seeding).
    #[must_use]
    pub fn samples(&self, seed: u64, n: usize) -> Vec<f64> {
        (0..n as u64)
            .map(|i| {
                let mut rng = keyed_rng(seed, &[CASE_KEY, i]);
                self.sampler.inverse_cdf(u64_to_unit_f64(rng.next_u64()))
            })
            .collect()
    }
}

const CASE_KEY: u64 = 0x5348_4341;

fn shutter(curve: ShutterCurve) -> Shutter {
    Shutter::new(0.0, 1.0 / 48.0, curve).expect("valid reference shutter")
}

fn tri(peak: f64) -> ShutterCurve {
    ShutterCurve::Triangle(Triangle::new(peak).expect("valid peak"))
}

fn trap(rise: f64, fall: f64) -> ShutterCurve {
    ShutterCurve::Trapezoid(Trapezoid::new(rise, fall).expect("valid ramps"))
}

fn tab(values: &[f64]) -> ShutterCurve {
    ShutterCurve::Tabulated(Tabulated::new(values.to_vec()).expect("valid table"))
}

fn fit(name: &str, s: Shutter) -> ShutterCase {
    ShutterCase {
        name: name.into(),
        target: ShutterTarget::Curve(s.clone()),
        sampler: s,
        expect_reject: false,
    }
}

fn twin(name: &str, target: Shutter, sampler: Shutter) -> ShutterCase {
    ShutterCase {
        name: format!("twin/{name}"),
        target: ShutterTarget::Curve(target),
        sampler,
        expect_reject: true,
    }
}

/// The rolling shutter of the suite: 1080 rows, 30 ms readout, top row a trapezoid(0.2, 0.1)
/// over 1/48 s; row 200 is tested.
const ROLLING: RollingRowTrapezoid = RollingRowTrapezoid {
    open_s: 0.0,
    duration_s: 1.0 / 48.0,
    rise: 0.2,
    fall: 0.1,
    readout_s: 0.03,
    rows: 1080,
    row: 200,
};

/// The library's rolling shutter for [`ROLLING`] (the sampler under test).
fn rolling_row_shutter(readout_s: f64, row: u32) -> Shutter {
    let base = shutter(trap(ROLLING.rise, ROLLING.fall));
    RollingShutter::new(base, readout_s, ROLLING.rows)
        .and_then(|r| r.row_shutter(row))
        .expect("valid rolling shutter")
}

/// Every curve (asymmetric parameters, so mirror errors show), a rolling-shutter row, and one
/// power twin per kind, including the seed's box centred on close instead of mid-shutter.
#[must_use]
pub fn validation_cases() -> Vec<ShutterCase> {
    let table = [0.0, 0.3, 1.0, 1.0, 0.8, 0.2, 0.0];
    let reversed: Vec<f64> = table.iter().rev().copied().collect();
    let boxed = shutter(ShutterCurve::Box);
    let rolling = |name: &str, sampler, expect_reject| ShutterCase {
        name: name.into(),
        target: ShutterTarget::RollingRow(ROLLING),
        sampler,
        expect_reject,
    };
    let row = rolling_row_shutter(ROLLING.readout_s, ROLLING.row);
    let flipped_row = rolling_row_shutter(ROLLING.readout_s, ROLLING.rows - 1 - ROLLING.row);
    vec![
        fit("box", boxed.clone()),
        fit("triangle(0.5)", shutter(tri(0.5))),
        fit("triangle(0.2)", shutter(tri(0.2))),
        fit("trapezoid(0.1,0.5)", shutter(trap(0.1, 0.5))),
        fit("tabulated(7)", shutter(tab(&table))),
        rolling("rolling/row200", row, false),
        twin(
            "box-centred-on-close",
            boxed.clone(),
            boxed.shifted(0.5 * boxed.duration_s()).expect("finite"),
        ),
        twin("triangle-sampled-as-box", shutter(tri(0.5)), boxed.clone()),
        twin(
            "trapezoid-rise-fall-swapped",
            shutter(trap(0.1, 0.5)),
            shutter(trap(0.5, 0.1)),
        ),
        twin(
            "tabulated-reversed",
            shutter(tab(&table)),
            shutter(tab(&reversed)),
        ),
        rolling("twin/rolling-readout-reversed", flipped_row, true),
    ]
    .into_iter()
    .chain(near_threshold_twins())
    .collect()
}

/// `x` for a check's name: at most 6 decimals, trailing zeros dropped, so that `100·0.009` reads
/// `0.9` and not its binary neighbour `0.8999999999999999`.
fn short(x: f64) -> String {
    let s = format!("{x:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Box twin: the box shifted late by this fraction of the exposure.
pub(crate) const NEAR_BOX_SHIFT: f64 = 0.009;
/// Triangle twin: the peak moved later by this fraction of the exposure (0.5 → 0.513).
pub(crate) const NEAR_TRIANGLE_PEAK_SHIFT: f64 = 0.013;
/// Trapezoid twin: the rise made longer by this fraction of the exposure (0.1 → 0.115).
pub(crate) const NEAR_TRAPEZOID_RISE_ERROR: f64 = 0.015;
/// Tabulated twin: the fifth table value too large by this relative error.
pub(crate) const NEAR_TABULATED_VALUE_ERROR: f64 = 0.09;
/// Rolling twin: the readout time too long by this relative error (row 200's delay with it).
pub(crate) const NEAR_ROLLING_READOUT_ERROR: f64 = 0.03;

/// One power twin per shutter curve (box, triangle, trapezoid, tabulated, rolling row) whose error
/// sits near the KS test's detection threshold at the suite's sample size (`validate`: 100 000
/// times): the maximal cdf error is about 0.009–0.013, against a critical D of about 0.0085 at
/// α₁ ≈ 1e-6. Measured power and the half-strength bracket: `shutter_cases_tests.rs` and
/// `papers/shutter-curves.md`.
#[must_use]
pub(crate) fn near_threshold_twins() -> Vec<ShutterCase> {
    near_threshold_twins_at(1.0)
}

/// [`near_threshold_twins`] with every error multiplied by `scale` (½ gives the half-strength
/// copies that must pass, which brackets each test's detection threshold).
#[must_use]
pub(crate) fn near_threshold_twins_at(scale: f64) -> Vec<ShutterCase> {
    let table = [0.0, 0.3, 1.0, 1.0, 0.8, 0.2, 0.0];
    let mut heavier = table;
    heavier[4] *= 1.0 + scale * NEAR_TABULATED_VALUE_ERROR;
    let (box_shift, peak, rise, readout) = (
        scale * NEAR_BOX_SHIFT,
        0.5 + scale * NEAR_TRIANGLE_PEAK_SHIFT,
        0.1 + scale * NEAR_TRAPEZOID_RISE_ERROR,
        scale * NEAR_ROLLING_READOUT_ERROR,
    );
    let boxed = shutter(ShutterCurve::Box);
    let near =
        |name: String, target, sampler| twin(&format!("near-threshold/{name}"), target, sampler);
    vec![
        near(
            format!("box-{}%-late", short(100.0 * box_shift)),
            boxed.clone(),
            boxed
                .shifted(box_shift * boxed.duration_s())
                .expect("finite"),
        ),
        near(
            format!("triangle-peak-0.5-as-{}", short(peak)),
            shutter(tri(0.5)),
            shutter(tri(peak)),
        ),
        near(
            format!("trapezoid-rise-0.1-as-{}", short(rise)),
            shutter(trap(0.1, 0.5)),
            shutter(trap(rise, 0.5)),
        ),
        near(
            format!(
                "tabulated-value-4-{}%-heavy",
                short(100.0 * scale * NEAR_TABULATED_VALUE_ERROR)
            ),
            shutter(tab(&table)),
            shutter(tab(&heavier)),
        ),
        ShutterCase {
            name: format!(
                "twin/near-threshold/rolling-readout-{}%-long",
                short(100.0 * readout)
            ),
            target: ShutterTarget::RollingRow(ROLLING),
            sampler: rolling_row_shutter(ROLLING.readout_s * (1.0 + readout), ROLLING.row),
            expect_reject: true,
        },
    ]
}

#[cfg(test)]
#[path = "shutter_cases_tests.rs"]
mod cases_tests;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twin_names_print_their_errors_as_written_not_as_binary_neighbours() {
        let names: Vec<String> = [1.0, 0.5]
            .into_iter()
            .flat_map(near_threshold_twins_at)
            .map(|c| c.name)
            .collect();
        assert!(
            names.iter().any(|n| n.ends_with("box-0.9%-late")),
            "{names:?}"
        );
        assert!(
            names.iter().any(|n| n.ends_with("box-0.45%-late")),
            "{names:?}"
        );
        for n in &names {
            assert!(!n.contains("9999") && !n.contains("0000"), "{n}");
        }
    }
}
