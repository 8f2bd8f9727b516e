//! The triangle curve: a linear rise from 0 to a peak at `c`, then a linear fall to 1.
//!
//! Density on `[0, 1]` with peak at `c ∈ [0, 1]`:
//! `p(x) = 2x/c` for `x < c`, `p(x) = 2(1 − x)/(1 − c)` for `x ≥ c`.
//! CDF: `F(x) = x²/c` for `x < c`, `F(x) = 1 − (1 − x)²/(1 − c)` for `x ≥ c`.
//! Inverse: `x = √(u·c)` for `u < c`, `x = 1 − √((1 − u)(1 − c))` for `u ≥ c` (since `F(c) = c`).
//! Moments (triangular distribution on `[0, 1]`): `E[x] = (1 + c)/3`,
//! `Var[x] = (1 − c + c²)/18`.

use super::{UnitCurve, serde_through_new, unit_curve_traits};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a triangle curve could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum TriangleError {
    /// The peak is NaN, infinite or outside `[0, 1]`.
    #[error("triangle peak must be a finite fraction in [0, 1], got {0}")]
    PeakOutOfRange(f64),
}

/// Triangular time density on the unit interval with its peak at fraction `peak` of the shutter.
/// Sampled by closed-form inversion.
///
/// ```
/// use camsim::sampling::shutter::{Triangle, UnitCurve};
/// let t = Triangle::new(0.5)?;
/// assert_eq!(t.pdf(0.5), 2.0);
/// assert_eq!(t.inverse_cdf(0.5), 0.5);
/// # Ok::<(), camsim::sampling::shutter::TriangleError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TriangleParams", into = "TriangleParams")]
pub struct Triangle {
    peak: f64,
}

/// Serde form: `peak` ∈ [0, 1], fraction of the open interval, default 0.5 (symmetric).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TriangleParams {
    #[serde(default = "half")]
    peak: f64,
}

fn half() -> f64 {
    0.5
}

serde_through_new!(Triangle, TriangleParams, TriangleError, peak);

impl Default for Triangle {
    fn default() -> Self {
        Triangle { peak: 0.5 }
    }
}

impl Triangle {
    /// A triangle with its peak at fraction `peak ∈ [0, 1]` of the open interval.
    pub fn new(peak: f64) -> Result<Self, TriangleError> {
        if !(peak.is_finite() && (0.0..=1.0).contains(&peak)) {
            return Err(TriangleError::PeakOutOfRange(peak));
        }
        Ok(Triangle { peak })
    }
    /// Peak position, fraction of the open interval.
    #[must_use]
    pub fn peak(&self) -> f64 {
        self.peak
    }
}

impl UnitCurve for Triangle {
    fn pdf(&self, x: f64) -> f64 {
        let c = self.peak;
        if x.is_nan() {
            f64::NAN
        } else if !(0.0..=1.0).contains(&x) {
            0.0
        } else if x <= c && c > 0.0 {
            2.0 * x / c
        } else {
            2.0 * (1.0 - x) / (1.0 - c)
        }
    }
    fn cdf(&self, x: f64) -> f64 {
        let c = self.peak;
        let x = x.clamp(0.0, 1.0);
        if x <= c && c > 0.0 {
            x * x / c
        } else {
            1.0 - (1.0 - x).powi(2) / (1.0 - c)
        }
    }
    fn inverse_cdf(&self, u: f64) -> f64 {
        let c = self.peak;
        let u = u.clamp(0.0, 1.0);
        if u < c {
            (u * c).sqrt()
        } else {
            1.0 - ((1.0 - u) * (1.0 - c)).sqrt()
        }
    }
    fn mean(&self) -> f64 {
        (1.0 + self.peak) / 3.0
    }
    fn variance(&self) -> f64 {
        let c = self.peak;
        (1.0 - c + c * c) / 18.0
    }
}

unit_curve_traits!(Triangle);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_peaks() {
        for p in [-0.1, 1.1, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Triangle::new(p),
                Err(TriangleError::PeakOutOfRange(_))
            ));
        }
        assert!(Triangle::new(0.0).is_ok() && Triangle::new(1.0).is_ok());
    }

    #[test]
    fn edge_peaks_invert() {
        for c in [0.0, 1.0, 0.3] {
            let t = Triangle::new(c).unwrap();
            for u in [0.0, 0.2, 0.5, 0.99, 1.0] {
                assert!((t.cdf(t.inverse_cdf(u)) - u).abs() < 1e-14, "c={c} u={u}");
            }
        }
    }
}
