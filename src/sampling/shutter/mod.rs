//! Shutter time distributions: the density of sample times within the open interval.
//!
//! A [`Shutter`] is an open interval `[open_s, close_s]` (seconds, the same clock as object
//! motion) and a [`ShutterCurve`]: the *shape* of the time density, defined on the unit interval
//! `x = (t − open_s)/(close_s − open_s) ∈ [0, 1]`. The time density is the unit-curve density
//! rescaled, `p_t(t) = p_x(x)/duration_s`; every curve has closed-form pdf, cdf, inverse cdf, mean
//! and variance (see each curve's module for its formulas and `papers/cook-porter-carpenter-1984.md`).
//!
//! Curves, one module each:
//! - [`ShutterCurve::Box`] (`boxcar`): constant density, the seed's `t = t_c + (ξ − ½)·duration`.
//! - [`Triangle`]: linear rise to a peak, linear fall.
//! - [`Trapezoid`]: linear rise over a fraction `rise`, plateau, linear fall over `fall`.
//! - [`Tabulated`]: a piecewise-linear curve on evenly spaced knots; pdf ∝ curve (Cycles' shutter
//!   curve).
//!
//! Also: [`RollingShutter`] (a per-row time offset from a readout time), shutter angle ↔
//! exposure helpers (`angle`), and, for the motion-blur tests, the 1D motion-blur kernel a
//! shutter induces for a constant image-space velocity (`blur.rs`, `MotionBlurKernel`).
//!
//! Scene JSON uses [`ShutterCurve`]'s serde form: `"curve": {"type": "box"}`,
//! `{"type": "triangle", "peak": 0.5}`, `{"type": "trapezoid", "rise": 0.2, "fall": 0.2}`,
//! `{"type": "tabulated", "values": [0, 1, 1, 0]}`. All fields are unitless fractions of the open
//! interval (see each type); invalid values are rejected at deserialisation with the typed error's
//! message.

pub(crate) mod angle;
// The kernel's whole interface (cdf, inverse, moments); the tests use part of it.
#[cfg(test)]
#[allow(dead_code)]
mod blur;
pub(crate) mod boxcar;
mod check;
mod rolling;
mod tabulated;
mod trapezoid;
mod triangle;

pub use angle::{ShutterAngleError, exposure_s_from_shutter_angle};
#[cfg(test)]
pub(crate) use blur::MotionBlurKernel;
use boxcar::BoxCurve;
pub use check::{ShutterCheckReport, check_shutter_times};
pub use rolling::{ReadoutDirection, RollingShutter, RollingShutterError};
pub use tabulated::{Tabulated, TabulatedError};
pub use trapezoid::{Trapezoid, TrapezoidError};
pub use triangle::{Triangle, TriangleError};

use crate::sampling::rng::u64_to_unit_f64;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A density on the unit interval `[0, 1]`: the shape of a shutter curve before it is scaled to
/// the open interval. Every method is total: arguments outside the domain are clamped (`cdf`,
/// `inverse_cdf`) or give density 0 (`pdf`); NaN propagates.
pub trait UnitCurve {
    /// Density at `x` (0 outside `[0, 1]`).
    fn pdf(&self, x: f64) -> f64;
    /// `P(X ≤ x)`: 0 below 0, 1 above 1.
    fn cdf(&self, x: f64) -> f64;
    /// The `x` with `cdf(x) = u`, closed form; `u` is clamped to `[0, 1]`.
    fn inverse_cdf(&self, u: f64) -> f64;
    /// `E[X]`, closed form.
    fn mean(&self) -> f64;
    /// `Var[X]`, closed form.
    fn variance(&self) -> f64;
}

/// Implement statrs' `Continuous`, `ContinuousCDF`, `Min`, `Max`, `Distribution` and rand's
/// `Distribution<f64>` (by inversion of one 53-bit uniform) for a [`UnitCurve`] on `[0, 1]`.
macro_rules! unit_curve_traits {
    ($t:ty) => {
        impl statrs::distribution::Continuous<f64, f64> for $t {
            fn pdf(&self, x: f64) -> f64 {
                $crate::sampling::shutter::UnitCurve::pdf(self, x)
            }
            fn ln_pdf(&self, x: f64) -> f64 {
                $crate::sampling::shutter::UnitCurve::pdf(self, x).ln()
            }
        }
        impl statrs::distribution::ContinuousCDF<f64, f64> for $t {
            fn cdf(&self, x: f64) -> f64 {
                $crate::sampling::shutter::UnitCurve::cdf(self, x)
            }
            fn inverse_cdf(&self, p: f64) -> f64 {
                $crate::sampling::shutter::UnitCurve::inverse_cdf(self, p)
            }
        }
        impl statrs::statistics::Min<f64> for $t {
            fn min(&self) -> f64 {
                0.0
            }
        }
        impl statrs::statistics::Max<f64> for $t {
            fn max(&self) -> f64 {
                1.0
            }
        }
        impl statrs::statistics::Distribution<f64> for $t {
            fn mean(&self) -> Option<f64> {
                Some($crate::sampling::shutter::UnitCurve::mean(self))
            }
            fn variance(&self) -> Option<f64> {
                Some($crate::sampling::shutter::UnitCurve::variance(self))
            }
        }
        impl rand::distr::Distribution<f64> for $t {
            fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
                let u = $crate::sampling::rng::u64_to_unit_f64(rng.next_u64());
                $crate::sampling::shutter::UnitCurve::inverse_cdf(self, u)
            }
        }
    };
}
pub(crate) use unit_curve_traits;

/// Serde through the validating constructor: `TryFrom<$params> for $t` calls `$t::new` with the
/// serde form's fields in order, and `From<$t> for $params` copies them back.
macro_rules! serde_through_new {
    ($t:ident, $params:ident, $error:ty, $($field:ident),+) => {
        impl TryFrom<$params> for $t {
            type Error = $error;
            fn try_from(p: $params) -> Result<Self, Self::Error> {
                $t::new($(p.$field),+)
            }
        }

        impl From<$t> for $params {
            fn from(t: $t) -> Self {
                $params { $($field: t.$field),+ }
            }
        }
    };
}
pub(crate) use serde_through_new;

/// Why a shutter could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ShutterError {
    /// An opening or closing time is NaN or infinite.
    #[error("shutter times must be finite (open_s = {open_s}, close_s = {close_s})")]
    NonFinite {
        /// The opening time given, seconds.
        open_s: f64,
        /// The closing time given, seconds.
        close_s: f64,
    },
    /// The shutter closes at or before it opens.
    #[error("close_s ({close_s}) must be greater than open_s ({open_s})")]
    EmptyInterval {
        /// The opening time given, seconds.
        open_s: f64,
        /// The closing time given, seconds.
        close_s: f64,
    },
}

/// The shape of the time density over `[open_s, close_s]`, as a density on the unit interval.
///
/// Serde form (scene JSON), tagged by `"type"`:
/// - `{"type": "box"}`
/// - `{"type": "triangle", "peak": P}`: `peak` ∈ [0, 1], fraction of the interval, default 0.5;
/// - `{"type": "trapezoid", "rise": R, "fall": F}`: fractions of the interval, each in [0, 1],
///   `rise + fall ≤ 1`; both default 0 (a box);
/// - `{"type": "tabulated", "values": [v0, …, vm−1]}`: m ≥ 2 finite values ≥ 0 at knots
///   `x_i = i/(m − 1)`, not all zero; any positive scale (normalised internally).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ShutterCurve {
    /// Constant density: the shutter is fully open for the whole interval.
    #[default]
    Box,
    /// Linear rise from `open_s` to the peak, linear fall to `close_s`.
    Triangle(Triangle),
    /// Linear rise, plateau, linear fall: a real leaf or focal-plane shutter opening and closing.
    Trapezoid(Trapezoid),
    /// A piecewise-linear curve on evenly spaced knots (Cycles' shutter curve).
    Tabulated(Tabulated),
}

impl ShutterCurve {
    /// The curve as a [`UnitCurve`] on `[0, 1]`.
    #[must_use]
    pub(crate) fn unit(&self) -> &dyn UnitCurve {
        match self {
            ShutterCurve::Box => &BoxCurve,
            ShutterCurve::Triangle(c) => c,
            ShutterCurve::Trapezoid(c) => c,
            ShutterCurve::Tabulated(c) => c,
        }
    }
    /// Interior points of `(0, 1)` where the unit density has a kink or jump (knots).
    #[must_use]
    pub fn breakpoints(&self) -> Vec<f64> {
        let pts = match self {
            ShutterCurve::Box => vec![],
            ShutterCurve::Triangle(c) => vec![c.peak()],
            ShutterCurve::Trapezoid(c) => vec![c.rise(), 1.0 - c.fall()],
            ShutterCurve::Tabulated(c) => {
                let m = c.values().len();
                (1..m - 1).map(|i| i as f64 / (m - 1) as f64).collect()
            }
        };
        pts.into_iter().filter(|&x| x > 0.0 && x < 1.0).collect()
    }
    /// Short name, as the CLI's `--curve` and the JSON `"type"` spell it.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            ShutterCurve::Box => "box",
            ShutterCurve::Triangle(_) => "triangle",
            ShutterCurve::Trapezoid(_) => "trapezoid",
            ShutterCurve::Tabulated(_) => "tabulated",
        }
    }
}

/// A shutter: an open interval in seconds and the time density within it.
///
/// `t = open_s + x·duration_s`, where `x ∈ [0, 1]` follows the curve; so
/// `p_t(t) = p_x((t − open_s)/duration_s)/duration_s`, `E[t] = open_s + duration_s·E[x]`,
/// `Var[t] = duration_s²·Var[x]`.
///
/// ```
/// use camsim::sampling::shutter::{Shutter, ShutterCurve, Trapezoid};
/// use statrs::distribution::ContinuousCDF;
/// let s = Shutter::new(0.0, 0.02, ShutterCurve::Trapezoid(Trapezoid::new(0.25, 0.25)?))?;
/// let t = s.inverse_cdf(0.5);
/// assert!((t - 0.01).abs() < 1e-15 && (s.cdf(t) - 0.5).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ShutterParams", into = "ShutterParams")]
pub struct Shutter {
    open_s: f64,
    close_s: f64,
    curve: ShutterCurve,
}

/// Serde form of [`Shutter`]: `{"open_s": A, "close_s": B, "curve": {...}}`; `curve` defaults to box.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShutterParams {
    open_s: f64,
    close_s: f64,
    #[serde(default)]
    curve: ShutterCurve,
}

serde_through_new!(Shutter, ShutterParams, ShutterError, open_s, close_s, curve);

impl Shutter {
    /// Build a shutter open on `[open_s, close_s]` (seconds, same clock as object motion).
    pub fn new(open_s: f64, close_s: f64, curve: ShutterCurve) -> Result<Self, ShutterError> {
        if !open_s.is_finite() || !close_s.is_finite() {
            return Err(ShutterError::NonFinite { open_s, close_s });
        }
        if close_s <= open_s {
            return Err(ShutterError::EmptyInterval { open_s, close_s });
        }
        Ok(Self {
            open_s,
            close_s,
            curve,
        })
    }
    /// Opening time, seconds.
    pub fn open_s(&self) -> f64 {
        self.open_s
    }
    /// Closing time, seconds.
    pub fn close_s(&self) -> f64 {
        self.close_s
    }
    /// `close_s − open_s`, seconds.
    pub fn duration_s(&self) -> f64 {
        self.close_s - self.open_s
    }
    /// Mid-shutter time `(open_s + close_s)/2`, seconds: the seed's `t_c` (= `iTime`).
    #[cfg(test)]
    pub(crate) fn center_s(&self) -> f64 {
        0.5 * (self.open_s + self.close_s)
    }
    /// The curve.
    pub fn curve(&self) -> &ShutterCurve {
        &self.curve
    }
    /// Times in `(open_s, close_s)` where the time density has a kink or jump, seconds.
    #[must_use]
    #[cfg(test)]
    pub(crate) fn breakpoints_s(&self) -> Vec<f64> {
        let d = self.duration_s();
        self.curve
            .breakpoints()
            .into_iter()
            .map(|x| self.open_s + x * d)
            .collect()
    }
    /// The same curve shifted in time by `offset_s` seconds.
    pub fn shifted(&self, offset_s: f64) -> Result<Self, ShutterError> {
        Self::new(
            self.open_s + offset_s,
            self.close_s + offset_s,
            self.curve.clone(),
        )
    }
    /// Unit-interval coordinate of time `t`.
    fn unit_x(&self, t_s: f64) -> f64 {
        (t_s - self.open_s) / self.duration_s()
    }
    /// Map `u ∈ [0,1]` to a time in seconds (inverse CDF, closed form). `u` is clamped to [0, 1].
    /// For the box curve this is `open_s + u·duration_s` ≡ the seed's `t_c + (u − ½)·duration`.
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        match self.curve {
            ShutterCurve::Box => self.open_s + u.clamp(0.0, 1.0) * self.duration_s(),
            _ => self.open_s + self.curve.unit().inverse_cdf(u) * self.duration_s(),
        }
    }
    /// Time density at `t_s`, per second (0 outside `[open_s, close_s]`).
    pub fn pdf(&self, t_s: f64) -> f64 {
        self.curve.unit().pdf(self.unit_x(t_s)) / self.duration_s()
    }
    /// `P(T ≤ t_s)`.
    pub fn cdf(&self, t_s: f64) -> f64 {
        if t_s <= self.open_s {
            return 0.0;
        }
        if t_s >= self.close_s {
            return 1.0;
        }
        self.curve.unit().cdf(self.unit_x(t_s))
    }
    /// `E[T]`, seconds.
    pub(crate) fn mean_s(&self) -> f64 {
        self.open_s + self.duration_s() * self.curve.unit().mean()
    }
    /// `Var[T]`, seconds².
    pub(crate) fn variance_s2(&self) -> f64 {
        self.duration_s().powi(2) * self.curve.unit().variance()
    }
    /// One sample time from one uniform `u64` (53 bits): value-stable for a fixed RNG stream.
    pub(crate) fn sample_time_s<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        self.inverse_cdf(u64_to_unit_f64(rng.next_u64()))
    }
    /// Sample `i` of the reproducible stream for `seed`: `Shutter::sample_time_s` with
    /// `keyed_rng(seed, [STREAM_KEY, i])`, one generator per sample (so sample `i` does not depend
    /// on how many came before). `camsim sample shutter --seed` prints this stream.
    #[must_use]
    pub fn stream_sample_s(&self, seed: u64, i: u64) -> f64 {
        self.sample_time_s(&mut crate::sampling::rng::keyed_rng(seed, &[STREAM_KEY, i]))
    }
}

/// Stream key of [`Shutter::stream_sample_s`] (`camsim sample shutter`).
pub(crate) const STREAM_KEY: u64 = 0x5348_5554;

impl statrs::distribution::Continuous<f64, f64> for Shutter {
    fn pdf(&self, x: f64) -> f64 {
        Shutter::pdf(self, x)
    }
    fn ln_pdf(&self, x: f64) -> f64 {
        Shutter::pdf(self, x).ln()
    }
}

impl statrs::distribution::ContinuousCDF<f64, f64> for Shutter {
    fn cdf(&self, x: f64) -> f64 {
        Shutter::cdf(self, x)
    }
    fn inverse_cdf(&self, p: f64) -> f64 {
        Shutter::inverse_cdf(self, p)
    }
}

impl statrs::statistics::Min<f64> for Shutter {
    fn min(&self) -> f64 {
        self.open_s
    }
}

impl statrs::statistics::Max<f64> for Shutter {
    fn max(&self) -> f64 {
        self.close_s
    }
}

impl statrs::statistics::Distribution<f64> for Shutter {
    fn mean(&self) -> Option<f64> {
        Some(self.mean_s())
    }
    fn variance(&self) -> Option<f64> {
        Some(self.variance_s2())
    }
}

impl rand::distr::Distribution<f64> for Shutter {
    fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        self.sample_time_s(rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_matches_the_seed_centred_form() {
        // Seed: t = t_c + (ξ − ½)·duration with t_c the mid-shutter time.
        let s = Shutter::new(1.0, 1.5, ShutterCurve::Box).unwrap();
        for &u in &[0.0, 0.1, 0.5, 0.9, 1.0] {
            let seed = s.center_s() + (u - 0.5) * s.duration_s();
            assert!((s.inverse_cdf(u) - seed).abs() < 1e-15);
        }
        assert_eq!(s.mean_s(), 1.25);
    }

    #[test]
    fn curve_json_round_trips_and_validates() {
        let cases = [
            r#"{"type":"box"}"#,
            r#"{"type":"triangle","peak":0.25}"#,
            r#"{"type":"trapezoid","rise":0.2,"fall":0.3}"#,
            r#"{"type":"tabulated","values":[0.0,1.0,1.0,0.0]}"#,
        ];
        for json in cases {
            let c: ShutterCurve = serde_json::from_str(json).unwrap();
            let back = serde_json::to_string(&c).unwrap();
            assert_eq!(back, json, "{json}");
        }
        let tri: ShutterCurve = serde_json::from_str(r#"{"type":"triangle"}"#).unwrap();
        assert_eq!(tri, ShutterCurve::Triangle(Triangle::new(0.5).unwrap()));
        for bad in [
            r#"{"type":"trapezoid","rise":0.7,"fall":0.7}"#,
            r#"{"type":"trapezoid","rise":-0.1,"fall":0.2}"#,
            r#"{"type":"triangle","peak":1.5}"#,
            r#"{"type":"tabulated","values":[1.0]}"#,
            r#"{"type":"tabulated","values":[1.0,-1.0]}"#,
            r#"{"type":"trapezoid","rise":0.1,"fall":0.1,"oops":1}"#,
            r#"{"type":"gaussian"}"#,
        ] {
            assert!(serde_json::from_str::<ShutterCurve>(bad).is_err(), "{bad}");
        }
        let s: Shutter =
            serde_json::from_str(r#"{"open_s":0.0,"close_s":0.02,"curve":{"type":"box"}}"#)
                .unwrap();
        assert_eq!(s.duration_s(), 0.02);
        assert!(serde_json::from_str::<Shutter>(r#"{"open_s":1.0,"close_s":0.5}"#).is_err());
    }
}

#[cfg(test)]
mod shutter_tests;

#[cfg(test)]
mod rolling_tests;

#[cfg(test)]
mod render_motion_tests;
