//! The shutter cases of the validation suite: goodness-of-fit cases (sampler = target) and power
//! twins (a known-wrong sampler tested against the target; the test must reject). Shared by
//! `tests/shutter.rs` and `camsim validate`, so both run the same harness on the same cases.

use super::{RollingShutter, Shutter, ShutterCurve, Tabulated, Trapezoid, Triangle};
use crate::sampling::rng::{keyed_rng, u64_to_unit_f64};
use rand::Rng;

/// One validation case: draw times from `sampler`, KS-test them against `target`.
#[derive(Debug, Clone, PartialEq)]
pub struct ShutterCase {
    /// Stable name for reports, e.g. `trapezoid(0.1,0.5)` or `twin/box-centred-on-close`.
    pub name: String,
    /// The distribution the samples are tested against.
    pub target: Shutter,
    /// The distribution the samples are drawn from.
    pub sampler: Shutter,
    /// True for power twins: the test must reject.
    pub expect_reject: bool,
}

impl ShutterCase {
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
        target: s.clone(),
        sampler: s,
        expect_reject: false,
    }
}

fn twin(name: &str, target: Shutter, sampler: Shutter) -> ShutterCase {
    ShutterCase {
        name: format!("twin/{name}"),
        target,
        sampler,
        expect_reject: true,
    }
}

/// Every curve (asymmetric parameters, so mirror errors show), a rolling-shutter row, and one
/// power twin per kind, including the seed's box centred on close instead of mid-shutter.
#[must_use]
pub fn validation_cases() -> Vec<ShutterCase> {
    let table = [0.0, 0.3, 1.0, 1.0, 0.8, 0.2, 0.0];
    let reversed: Vec<f64> = table.iter().rev().copied().collect();
    let boxed = shutter(ShutterCurve::Box);
    let rolling = RollingShutter::new(shutter(trap(0.2, 0.1)), 0.03, 1080).expect("valid rolling");
    let row = rolling.row_shutter(200).expect("row in range");
    let flipped_row = rolling.row_shutter(1079 - 200).expect("row in range");
    vec![
        fit("box", boxed.clone()),
        fit("triangle(0.5)", shutter(tri(0.5))),
        fit("triangle(0.2)", shutter(tri(0.2))),
        fit("trapezoid(0.1,0.5)", shutter(trap(0.1, 0.5))),
        fit("tabulated(7)", shutter(tab(&table))),
        fit("rolling/row200", row.clone()),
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
        twin("rolling-readout-reversed", row, flipped_row),
    ]
}
