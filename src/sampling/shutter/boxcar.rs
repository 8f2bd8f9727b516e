//! The box curve: a constant density on the unit interval (the shutter fully open throughout).
//!
//! `p(x) = 1` on `[0, 1]`, `F(x) = x`, `F⁻¹(u) = u`, `E[x] = ½`, `Var[x] = 1/12`.
//!
//! The seed samples `t = t_c + (ξ − ½)·duration`: with `t_c = (open_s + close_s)/2` (mid-shutter,
//! the seed's `iTime`) and `duration = close_s − open_s`, that is exactly
//! `t = open_s + ξ·duration`, the box inverse cdf scaled to the open interval. Cycles' default
//! "motion position: center" is the same convention (frame time at mid-shutter); Mitsuba 3 and
//! pbrt-v4 open the shutter at the frame time (`open_s = frame time`).

use super::{UnitCurve, unit_curve_traits};

/// The constant density on `[0, 1]`: `p(x) = 1`. Sampled by inversion, `x = u`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct BoxCurve;

impl UnitCurve for BoxCurve {
    fn pdf(&self, x: f64) -> f64 {
        if (0.0..=1.0).contains(&x) {
            1.0
        } else if x.is_nan() {
            f64::NAN
        } else {
            0.0
        }
    }
    fn cdf(&self, x: f64) -> f64 {
        x.clamp(0.0, 1.0)
    }
    fn inverse_cdf(&self, u: f64) -> f64 {
        u.clamp(0.0, 1.0)
    }
    fn mean(&self) -> f64 {
        0.5
    }
    fn variance(&self) -> f64 {
        1.0 / 12.0
    }
}

unit_curve_traits!(BoxCurve);
