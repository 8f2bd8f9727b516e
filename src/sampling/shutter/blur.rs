//! The 1D motion-blur kernel a shutter induces for a constant image-space velocity.
//!
//! A point that is at image position `p₀` at the reference time `t_ref` and moves with constant
//! velocity `v` is at `p₀ + x` at time `t`, with displacement `x = v·(t − t_ref)`. If `t` follows
//! the shutter's time pdf `p_t`, the displacement (the blur kernel along the motion direction) has
//!
//! `p_x(x) = p_t(t_ref + x/v)/|v|`, `F_x(x) = F_t(t_ref + x/v)` for `v > 0` and
//! `1 − F_t(t_ref + x/v)` for `v < 0`, `E[x] = v·(E[t] − t_ref)`, `Var[x] = v²·Var[t]`.
//!
//! Units: displacement is in the length unit of the velocity: pixels for `velocity_per_s` in
//! px/s, metres for m/s. For `v = 0` the kernel is a delta at `x = 0` ([`MotionBlurKernel::Static`]),
//! which has a cdf (a unit step) but no density function.

use super::Shutter;
use statrs::distribution::{Continuous, ContinuousCDF};
use thiserror::Error;

/// Why a motion-blur kernel could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub(crate) enum MotionBlurError {
    /// The velocity is NaN or infinite.
    #[error("velocity_per_s must be finite, got {0}")]
    BadVelocity(f64),
    /// The reference time is NaN or infinite.
    #[error("t_ref_s must be finite, got {0}")]
    BadReferenceTime(f64),
}

/// The displacement distribution of a point moving at constant velocity during the shutter.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum MotionBlurKernel {
    /// `v = 0`: a delta at displacement 0 (no blur). `cdf` is the unit step at 0.
    Static,
    /// `v ≠ 0`: a proper density, see [`MovingBlurKernel`].
    Moving(MovingBlurKernel),
}

impl MotionBlurKernel {
    /// The kernel of `shutter` for velocity `velocity_per_s` (length unit per second, either
    /// sign) relative to the position at `t_ref_s` (seconds; often `shutter.center_s()` or
    /// `shutter.open_s()`).
    pub(crate) fn new(
        shutter: Shutter,
        velocity_per_s: f64,
        t_ref_s: f64,
    ) -> Result<Self, MotionBlurError> {
        if !velocity_per_s.is_finite() {
            return Err(MotionBlurError::BadVelocity(velocity_per_s));
        }
        if !t_ref_s.is_finite() {
            return Err(MotionBlurError::BadReferenceTime(t_ref_s));
        }
        if velocity_per_s == 0.0 {
            return Ok(MotionBlurKernel::Static);
        }
        Ok(MotionBlurKernel::Moving(MovingBlurKernel {
            shutter,
            velocity_per_s,
            t_ref_s,
        }))
    }
    /// True for the `v = 0` delta kernel.
    #[must_use]
    #[cfg(test)]
    pub(crate) fn is_delta(&self) -> bool {
        matches!(self, MotionBlurKernel::Static)
    }
    /// The density form, if there is one (`None` for the delta).
    #[must_use]
    pub(crate) fn as_moving(&self) -> Option<&MovingBlurKernel> {
        match self {
            MotionBlurKernel::Static => None,
            MotionBlurKernel::Moving(k) => Some(k),
        }
    }
    /// `P(X ≤ x)`; the unit step `x ≥ 0` for the delta.
    #[must_use]
    pub(crate) fn cdf(&self, x: f64) -> f64 {
        match self {
            MotionBlurKernel::Static => f64::from(u8::from(x >= 0.0)),
            MotionBlurKernel::Moving(k) => k.cdf(x),
        }
    }
    /// Displacement for `u ∈ [0, 1]`; 0 for the delta.
    #[must_use]
    pub(crate) fn inverse_cdf(&self, u: f64) -> f64 {
        match self {
            MotionBlurKernel::Static => 0.0,
            MotionBlurKernel::Moving(k) => k.inverse_cdf(u),
        }
    }
    /// `E[x]`, length unit.
    #[must_use]
    pub(crate) fn mean(&self) -> f64 {
        self.as_moving().map_or(0.0, MovingBlurKernel::mean)
    }
    /// `Var[x]`, length unit².
    #[must_use]
    pub(crate) fn variance(&self) -> f64 {
        self.as_moving().map_or(0.0, MovingBlurKernel::variance)
    }
    /// Smallest and largest displacement; `(0, 0)` for the delta.
    #[must_use]
    pub(crate) fn support(&self) -> (f64, f64) {
        self.as_moving()
            .map_or((0.0, 0.0), MovingBlurKernel::support)
    }
}

/// The blur kernel for `v ≠ 0`: density `p_x(x) = p_t(t_ref + x/v)/|v|` over displacement.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MovingBlurKernel {
    shutter: Shutter,
    velocity_per_s: f64,
    t_ref_s: f64,
}

impl MovingBlurKernel {
    /// Velocity, length unit per second (never 0).
    #[must_use]
    pub(crate) fn velocity_per_s(&self) -> f64 {
        self.velocity_per_s
    }
    /// Reference time, seconds.
    #[must_use]
    pub(crate) fn t_ref_s(&self) -> f64 {
        self.t_ref_s
    }
    /// The shutter.
    #[must_use]
    pub(crate) fn shutter(&self) -> &Shutter {
        &self.shutter
    }
    fn time_of(&self, x: f64) -> f64 {
        self.t_ref_s + x / self.velocity_per_s
    }
    /// Density over displacement, per length unit.
    #[must_use]
    pub(crate) fn pdf(&self, x: f64) -> f64 {
        self.shutter.pdf(self.time_of(x)) / self.velocity_per_s.abs()
    }
    /// `P(X ≤ x)`.
    #[must_use]
    pub(crate) fn cdf(&self, x: f64) -> f64 {
        let f = self.shutter.cdf(self.time_of(x));
        if self.velocity_per_s > 0.0 {
            f
        } else {
            1.0 - f
        }
    }
    /// Displacement with `cdf = u` (`u` clamped to [0, 1]).
    #[must_use]
    pub(crate) fn inverse_cdf(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let q = if self.velocity_per_s > 0.0 {
            u
        } else {
            1.0 - u
        };
        self.velocity_per_s * (self.shutter.inverse_cdf(q) - self.t_ref_s)
    }
    /// `E[x] = v·(E[t] − t_ref)`.
    #[must_use]
    pub(crate) fn mean(&self) -> f64 {
        self.velocity_per_s * (self.shutter.mean_s() - self.t_ref_s)
    }
    /// `Var[x] = v²·Var[t]`.
    #[must_use]
    pub(crate) fn variance(&self) -> f64 {
        self.velocity_per_s.powi(2) * self.shutter.variance_s2()
    }
    /// `(min, max)` displacement: `v·(open_s − t_ref)` and `v·(close_s − t_ref)`, ordered.
    #[must_use]
    pub(crate) fn support(&self) -> (f64, f64) {
        let a = self.velocity_per_s * (self.shutter.open_s() - self.t_ref_s);
        let b = self.velocity_per_s * (self.shutter.close_s() - self.t_ref_s);
        (a.min(b), a.max(b))
    }
}

impl Continuous<f64, f64> for MovingBlurKernel {
    fn pdf(&self, x: f64) -> f64 {
        MovingBlurKernel::pdf(self, x)
    }
    fn ln_pdf(&self, x: f64) -> f64 {
        MovingBlurKernel::pdf(self, x).ln()
    }
}

impl ContinuousCDF<f64, f64> for MovingBlurKernel {
    fn cdf(&self, x: f64) -> f64 {
        MovingBlurKernel::cdf(self, x)
    }
    fn inverse_cdf(&self, p: f64) -> f64 {
        MovingBlurKernel::inverse_cdf(self, p)
    }
}

impl statrs::statistics::Min<f64> for MovingBlurKernel {
    fn min(&self) -> f64 {
        self.support().0
    }
}

impl statrs::statistics::Max<f64> for MovingBlurKernel {
    fn max(&self) -> f64 {
        self.support().1
    }
}

impl statrs::statistics::Distribution<f64> for MovingBlurKernel {
    fn mean(&self) -> Option<f64> {
        Some(MovingBlurKernel::mean(self))
    }
    fn variance(&self) -> Option<f64> {
        Some(MovingBlurKernel::variance(self))
    }
}

impl rand::distr::Distribution<f64> for MovingBlurKernel {
    fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let u = crate::sampling::rng::u64_to_unit_f64(rng.next_u64());
        MovingBlurKernel::inverse_cdf(self, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::shutter::{ShutterCurve, Triangle};

    #[test]
    fn box_kernel_is_a_centred_box_of_width_v_duration() {
        let s = Shutter::new(0.0, 0.02, ShutterCurve::Box).unwrap();
        let k = MotionBlurKernel::new(s.clone(), 500.0, s.center_s()).unwrap();
        let m = k.as_moving().unwrap();
        // 500 px/s over 0.02 s: 10 px wide, density 1/10 px⁻¹, centred on 0.
        assert_eq!(m.support(), (-5.0, 5.0));
        assert!((m.pdf(1.0) - 0.1).abs() < 1e-15);
        assert!((m.cdf(0.0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn negative_velocity_mirrors_the_kernel() {
        let s = Shutter::new(
            0.0,
            1.0,
            ShutterCurve::Triangle(Triangle::new(0.2).unwrap()),
        )
        .unwrap();
        let pos = MotionBlurKernel::new(s.clone(), 3.0, 0.0).unwrap();
        let neg = MotionBlurKernel::new(s, -3.0, 0.0).unwrap();
        for x in [0.3, 1.1, 2.5] {
            let (p, n) = (pos.as_moving().unwrap(), neg.as_moving().unwrap());
            assert!((p.pdf(x) - n.pdf(-x)).abs() < 1e-15);
            assert!((p.cdf(x) - (1.0 - n.cdf(-x))).abs() < 1e-15);
        }
        assert!((pos.mean() + neg.mean()).abs() < 1e-15);
    }

    #[test]
    fn zero_velocity_is_a_delta() {
        let s = Shutter::new(0.0, 1.0, ShutterCurve::Box).unwrap();
        let k = MotionBlurKernel::new(s, 0.0, 0.5).unwrap();
        assert!(k.is_delta() && k.as_moving().is_none());
        assert_eq!((k.cdf(-1e-9), k.cdf(0.0)), (0.0, 1.0));
        assert_eq!(
            (k.mean(), k.variance(), k.support()),
            (0.0, 0.0, (0.0, 0.0))
        );
        let s = Shutter::new(0.0, 1.0, ShutterCurve::Box).unwrap();
        assert!(MotionBlurKernel::new(s, f64::NAN, 0.0).is_err());
    }
}
