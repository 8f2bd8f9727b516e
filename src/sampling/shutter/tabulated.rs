//! The tabulated curve: a piecewise-linear shutter curve on evenly spaced knots, with the time
//! pdf proportional to the curve.
//!
//! Values `v_0 … v_{m−1}` (m ≥ 2, finite, ≥ 0, not all 0) sit at knots `x_i = i·Δ`,
//! `Δ = 1/(m − 1)`, so the first value is at `open_s` and the last at `close_s`. The curve is
//! linear between knots. With `Z = Σ_i Δ·(v_i + v_{i+1})/2` and `f_i = v_i/Z`:
//! - pdf: `p(x) = f_i + (f_{i+1} − f_i)·s` with `s = (x − x_i)/Δ ∈ [0, 1]`;
//! - cdf: `F(x) = C_i + Δ·(f_i·s + (f_{i+1} − f_i)·s²/2)`, `C_i = Σ_{j<i} Δ·(f_j + f_{j+1})/2`;
//! - inverse: on the segment with `C_i < u ≤ C_{i+1}`, with `r = (u − C_i)/Δ`,
//!   `d = f_{i+1} − f_i`, the quadratic `(d/2)s² + f_i·s − r = 0` has the root
//!   `s = 2r/(f_i + √(f_i² + 2·d·r))` (the cancellation-free form; exact for `d = 0` too);
//! - moments, summed over segments (`x = x_i + sΔ`):
//!   `∫x·p = Δ·[x_i·(f_i + d/2) + Δ·(f_i/2 + d/3)]`,
//!   `∫x²·p = Δ·[x_i²·(f_i + d/2) + 2x_i·Δ·(f_i/2 + d/3) + Δ²·(f_i/3 + d/4)]`.
//!
//! **Cycles' convention.** Cycles' "shutter curve" (`Camera::shutter_curve`, RAMP_TABLE_SIZE =
//! 256 values) is evaluated by linear interpolation (`shutter_curve_eval` in
//! `intern/cycles/scene/camera.cpp`) and its CDF is tabulated and inverted
//! (`util_cdf_inverted`), so the time pdf is ∝ the curve, as here. Two differences: Cycles places
//! value `i` at `x ≈ i/N` (N = table size; older releases) or `(i + 1)/N` (newer, with
//! `saturate(x)·N − 1`), not at `i/(N − 1)`, and inverts a 256-entry float CDF table by lookup,
//! where camsim inverts the exact piecewise-quadratic CDF. For N = 256 the knot shift is below
//! 0.4 % of the shutter interval.

use super::{UnitCurve, serde_through_new, unit_curve_traits};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a tabulated curve could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TabulatedError {
    /// Fewer than two values: no segment to interpolate.
    #[error("tabulated curve needs at least 2 values, got {0}")]
    TooFewValues(usize),
    /// A value is NaN, infinite or negative.
    #[error("tabulated curve value {index} must be finite and ≥ 0, got {value}")]
    BadValue {
        /// Index of the offending value in the table.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// All values are zero: the curve has no area to normalise.
    #[error("tabulated curve has zero area (all values 0)")]
    ZeroArea,
}

/// Piecewise-linear time density on the unit interval, ∝ the given values at evenly spaced
/// knots (unitless; any positive scale). Sampled by closed-form inversion of the per-segment
/// quadratic CDF.
///
/// ```
/// use camsim::sampling::shutter::{Tabulated, UnitCurve};
/// let c = Tabulated::new(vec![0.0, 1.0, 1.0, 0.0])?; // a trapezoid with rise = fall = 1/3
/// assert!((c.pdf(0.5) - 1.5).abs() < 1e-15);
/// # Ok::<(), camsim::sampling::shutter::TabulatedError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TabulatedParams", into = "TabulatedParams")]
pub struct Tabulated {
    values: Vec<f64>,
    /// Normalised density at the knots, `f_i = v_i/Z`.
    density: Vec<f64>,
    /// CDF at the knots, `C_0 = 0 … C_{m−1} = 1`.
    cumulative: Vec<f64>,
}

/// Serde form: `values`, at least 2 finite numbers ≥ 0, not all zero.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TabulatedParams {
    values: Vec<f64>,
}

serde_through_new!(Tabulated, TabulatedParams, TabulatedError, values);

impl Tabulated {
    /// A curve through `values` at knots `i/(m − 1)`.
    pub fn new(values: Vec<f64>) -> Result<Self, TabulatedError> {
        if values.len() < 2 {
            return Err(TabulatedError::TooFewValues(values.len()));
        }
        if let Some((index, &value)) = values
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(TabulatedError::BadValue { index, value });
        }
        let dx = 1.0 / (values.len() - 1) as f64;
        let area: f64 = values.windows(2).map(|w| 0.5 * dx * (w[0] + w[1])).sum();
        if area <= 0.0 || !area.is_finite() {
            return Err(TabulatedError::ZeroArea);
        }
        let density: Vec<f64> = values.iter().map(|v| v / area).collect();
        let mut cumulative = Vec::with_capacity(values.len());
        let mut acc = 0.0;
        cumulative.push(0.0);
        for w in density.windows(2) {
            acc += 0.5 * dx * (w[0] + w[1]);
            cumulative.push(acc);
        }
        *cumulative.last_mut().expect("m ≥ 2") = 1.0;
        Ok(Tabulated {
            values,
            density,
            cumulative,
        })
    }
    /// The values as given (unnormalised).
    #[must_use]
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Knot spacing `Δ = 1/(m − 1)`.
    #[must_use]
    pub(crate) fn knot_spacing(&self) -> f64 {
        1.0 / (self.values.len() - 1) as f64
    }
    /// Segment index and local coordinate `s ∈ [0, 1]` of `x ∈ [0, 1]`.
    fn locate(&self, x: f64) -> (usize, f64) {
        let dx = self.knot_spacing();
        let last = self.values.len() - 2;
        let i = ((x / dx).floor().max(0.0) as usize).min(last);
        (i, ((x - i as f64 * dx) / dx).clamp(0.0, 1.0))
    }
}

impl UnitCurve for Tabulated {
    fn pdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        if !(0.0..=1.0).contains(&x) {
            return 0.0;
        }
        let (i, s) = self.locate(x);
        let (f0, f1) = (self.density[i], self.density[i + 1]);
        f0 + (f1 - f0) * s
    }
    fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        let (i, s) = self.locate(x.clamp(0.0, 1.0));
        let (f0, f1) = (self.density[i], self.density[i + 1]);
        let dx = self.knot_spacing();
        (self.cumulative[i] + dx * (f0 * s + 0.5 * (f1 - f0) * s * s)).min(1.0)
    }
    fn inverse_cdf(&self, u: f64) -> f64 {
        if u.is_nan() {
            return f64::NAN;
        }
        if u <= 0.0 {
            return 0.0;
        }
        let u = u.min(1.0);
        // First knot with C_j ≥ u; the segment before it has C_i < u ≤ C_{i+1}, so positive area.
        let j = self.cumulative.partition_point(|&c| c < u).max(1);
        let i = j - 1;
        let dx = self.knot_spacing();
        let (f0, f1) = (self.density[i], self.density[i + 1]);
        let d = f1 - f0;
        let r = (u - self.cumulative[i]) / dx;
        let root = (f0 * f0 + 2.0 * d * r).max(0.0).sqrt();
        let denom = f0 + root;
        let s = if denom > 0.0 { 2.0 * r / denom } else { 0.0 };
        (i as f64 * dx + s.clamp(0.0, 1.0) * dx).min(1.0)
    }
    fn mean(&self) -> f64 {
        let dx = self.knot_spacing();
        self.density
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let (xi, f, d) = (i as f64 * dx, w[0], w[1] - w[0]);
                dx * (xi * (f + 0.5 * d) + dx * (0.5 * f + d / 3.0))
            })
            .sum()
    }
    fn variance(&self) -> f64 {
        let dx = self.knot_spacing();
        let m2: f64 = self
            .density
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let (xi, f, d) = (i as f64 * dx, w[0], w[1] - w[0]);
                dx * (xi * xi * (f + 0.5 * d)
                    + 2.0 * xi * dx * (0.5 * f + d / 3.0)
                    + dx * dx * (f / 3.0 + 0.25 * d))
            })
            .sum();
        m2 - self.mean().powi(2)
    }
}

unit_curve_traits!(Tabulated);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::shutter::Trapezoid;

    #[test]
    fn validates_values() {
        assert_eq!(
            Tabulated::new(vec![1.0]),
            Err(TabulatedError::TooFewValues(1))
        );
        assert!(matches!(
            Tabulated::new(vec![1.0, f64::NAN]),
            Err(TabulatedError::BadValue { index: 1, .. })
        ));
        assert_eq!(
            Tabulated::new(vec![0.0, 0.0, 0.0]),
            Err(TabulatedError::ZeroArea)
        );
    }

    #[test]
    fn four_knots_equal_a_third_third_trapezoid() {
        let tab = Tabulated::new(vec![0.0, 2.0, 2.0, 0.0]).unwrap();
        let trap = Trapezoid::new(1.0 / 3.0, 1.0 / 3.0).unwrap();
        for k in 0..=20 {
            let x = k as f64 / 20.0;
            assert!((tab.pdf(x) - trap.pdf(x)).abs() < 1e-12, "pdf at {x}");
            assert!((tab.cdf(x) - trap.cdf(x)).abs() < 1e-12, "cdf at {x}");
            assert!(
                (tab.inverse_cdf(x) - trap.inverse_cdf(x)).abs() < 1e-12,
                "inv at {x}"
            );
        }
        assert!((tab.mean() - trap.mean()).abs() < 1e-14);
        assert!((tab.variance() - trap.variance()).abs() < 1e-14);
    }

    #[test]
    fn zero_segments_are_skipped_by_the_inverse() {
        let tab = Tabulated::new(vec![0.0, 0.0, 1.0, 0.0, 0.0]).unwrap();
        for k in 1..10 {
            let u = k as f64 / 10.0;
            let x = tab.inverse_cdf(u);
            assert!((0.25..=0.75).contains(&x), "u={u} x={x}");
            assert!((tab.cdf(x) - u).abs() < 1e-14);
        }
    }
}
