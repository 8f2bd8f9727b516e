//! The trapezoid curve: a shutter that opens linearly over a fraction `rise` of the interval,
//! stays fully open, and closes linearly over a fraction `fall`.
//!
//! With `a = rise`, `b = fall` (`a, b ∈ [0, 1]`, `a + b ≤ 1`) and plateau height
//! `h = 2/(2 − a − b)` (so the area is 1):
//! - pdf: `p(x) = h·x/a` on `[0, a)`, `h` on `[a, 1 − b]`, `h·(1 − x)/b` on `(1 − b, 1]`;
//! - cdf: `F(x) = h·x²/(2a)`, then `h·(x − a/2)`, then `1 − h·(1 − x)²/(2b)`;
//! - inverse (closed form, three branches split at `F(a) = h·a/2` and `F(1 − b) = 1 − h·b/2`):
//!   `x = √(2a·u/h)`, `x = u/h + a/2`, `x = 1 − √(2b·(1 − u)/h)`;
//! - raw moments, summed over the three pieces (`∫x^k p`):
//!   `E[x] = h·[a²/3 + ((1 − b)² − a²)/2 + b/2 − b²/3]`,
//!   `E[x²] = h·[a³/4 + ((1 − b)³ − a³)/3 + b/2 − 2b²/3 + b³/4]`, `Var = E[x²] − E[x]²`.
//!
//! `rise = fall = 0` is the box; `rise + fall = 1` is a triangle with its peak at `rise`.

use super::{UnitCurve, serde_through_new, unit_curve_traits};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a trapezoid curve could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum TrapezoidError {
    /// `rise` is NaN, infinite or outside `[0, 1]`.
    #[error("trapezoid rise must be a finite fraction in [0, 1], got {0}")]
    RiseOutOfRange(f64),
    /// `fall` is NaN, infinite or outside `[0, 1]`.
    #[error("trapezoid fall must be a finite fraction in [0, 1], got {0}")]
    FallOutOfRange(f64),
    /// `rise + fall > 1`: the ramps would overlap.
    #[error("trapezoid rise + fall must be ≤ 1, got {rise} + {fall} = {}", rise + fall)]
    RampsOverlap {
        /// The rise fraction given.
        rise: f64,
        /// The fall fraction given.
        fall: f64,
    },
}

/// Trapezoidal time density on the unit interval; `rise` and `fall` are fractions of the open
/// interval (unitless, each in `[0, 1]`, `rise + fall ≤ 1`). Sampled by closed-form inversion.
///
/// ```
/// use camsim::sampling::shutter::{Trapezoid, UnitCurve};
/// let t = Trapezoid::new(0.2, 0.2)?;
/// assert!((t.pdf(0.5) - 2.0 / 1.6).abs() < 1e-15);
/// # Ok::<(), camsim::sampling::shutter::TrapezoidError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TrapezoidParams", into = "TrapezoidParams")]
pub struct Trapezoid {
    rise: f64,
    fall: f64,
}

/// Serde form: `rise`, `fall` ∈ [0, 1], `rise + fall ≤ 1`, both default 0.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrapezoidParams {
    #[serde(default)]
    rise: f64,
    #[serde(default)]
    fall: f64,
}

serde_through_new!(Trapezoid, TrapezoidParams, TrapezoidError, rise, fall);

impl Trapezoid {
    /// A trapezoid rising over `rise` and falling over `fall` (fractions of the open interval).
    pub fn new(rise: f64, fall: f64) -> Result<Self, TrapezoidError> {
        if !(rise.is_finite() && (0.0..=1.0).contains(&rise)) {
            return Err(TrapezoidError::RiseOutOfRange(rise));
        }
        if !(fall.is_finite() && (0.0..=1.0).contains(&fall)) {
            return Err(TrapezoidError::FallOutOfRange(fall));
        }
        if rise + fall > 1.0 {
            return Err(TrapezoidError::RampsOverlap { rise, fall });
        }
        Ok(Trapezoid { rise, fall })
    }
    /// Opening ramp, fraction of the open interval.
    #[must_use]
    pub fn rise(&self) -> f64 {
        self.rise
    }
    /// Closing ramp, fraction of the open interval.
    #[must_use]
    pub fn fall(&self) -> f64 {
        self.fall
    }
    /// Plateau density `h = 2/(2 − rise − fall)`.
    #[must_use]
    pub fn plateau(&self) -> f64 {
        2.0 / (2.0 - self.rise - self.fall)
    }
}

impl UnitCurve for Trapezoid {
    fn pdf(&self, x: f64) -> f64 {
        let (a, b, h) = (self.rise, self.fall, self.plateau());
        if x.is_nan() {
            f64::NAN
        } else if !(0.0..=1.0).contains(&x) {
            0.0
        } else if x < a {
            h * x / a
        } else if x > 1.0 - b {
            h * (1.0 - x) / b
        } else {
            h
        }
    }
    fn cdf(&self, x: f64) -> f64 {
        let (a, b, h) = (self.rise, self.fall, self.plateau());
        let x = x.clamp(0.0, 1.0);
        if x < a {
            h * x * x / (2.0 * a)
        } else if x > 1.0 - b {
            1.0 - h * (1.0 - x).powi(2) / (2.0 * b)
        } else {
            (h * (x - 0.5 * a)).min(1.0)
        }
    }
    fn inverse_cdf(&self, u: f64) -> f64 {
        let (a, b, h) = (self.rise, self.fall, self.plateau());
        let u = u.clamp(0.0, 1.0);
        if u < 0.5 * h * a {
            (2.0 * a * u / h).sqrt()
        } else if u > 1.0 - 0.5 * h * b {
            1.0 - (2.0 * b * (1.0 - u) / h).sqrt()
        } else {
            (u / h + 0.5 * a).min(1.0)
        }
    }
    fn mean(&self) -> f64 {
        let (a, b, h) = (self.rise, self.fall, self.plateau());
        let c = 1.0 - b;
        h * (a * a / 3.0 + (c * c - a * a) / 2.0 + b / 2.0 - b * b / 3.0)
    }
    fn variance(&self) -> f64 {
        let (a, b, h) = (self.rise, self.fall, self.plateau());
        let c = 1.0 - b;
        let m2 = h
            * (a.powi(3) / 4.0 + (c.powi(3) - a.powi(3)) / 3.0 + b / 2.0 - 2.0 * b * b / 3.0
                + b.powi(3) / 4.0);
        m2 - self.mean().powi(2)
    }
}

unit_curve_traits!(Trapezoid);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_ranges() {
        assert!(matches!(
            Trapezoid::new(-0.1, 0.0),
            Err(TrapezoidError::RiseOutOfRange(_))
        ));
        assert!(matches!(
            Trapezoid::new(0.0, 1.5),
            Err(TrapezoidError::FallOutOfRange(_))
        ));
        assert!(matches!(
            Trapezoid::new(0.6, 0.5),
            Err(TrapezoidError::RampsOverlap { .. })
        ));
        assert!(Trapezoid::new(0.5, 0.5).is_ok());
    }

    #[test]
    fn degenerate_forms_match_box_and_triangle() {
        let b = Trapezoid::new(0.0, 0.0).unwrap();
        assert!((b.mean() - 0.5).abs() < 1e-15 && (b.variance() - 1.0 / 12.0).abs() < 1e-15);
        let t = Trapezoid::new(0.3, 0.7).unwrap();
        let tri = super::super::Triangle::new(0.3).unwrap();
        assert!((t.mean() - tri.mean()).abs() < 1e-14);
        assert!((t.variance() - tri.variance()).abs() < 1e-14);
        for x in [0.1, 0.3, 0.6, 0.95] {
            assert!((t.pdf(x) - tri.pdf(x)).abs() < 1e-13);
        }
    }
}
