//! Shutter time distributions: the density of sample times within the open interval.
//!
//! (Skeleton: only the box curve; the foundation issue fills in triangle, trapezoid, tabulated and
//! rolling shutter, with statrs traits.)

use thiserror::Error;

/// Why a shutter could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ShutterError {
    #[error("shutter times must be finite (open_s = {open_s}, close_s = {close_s})")]
    NonFinite { open_s: f64, close_s: f64 },
    #[error("close_s ({close_s}) must be greater than open_s ({open_s})")]
    EmptyInterval { open_s: f64, close_s: f64 },
}

/// The shape of the time density over `[open_s, close_s]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum ShutterCurve {
    /// Constant density: the shutter is fully open for the whole interval.
    #[default]
    Box,
}

/// A shutter: an open interval in seconds and the time density within it.
#[derive(Debug, Clone, PartialEq)]
pub struct Shutter {
    open_s: f64,
    close_s: f64,
    curve: ShutterCurve,
}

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
    /// The curve.
    pub fn curve(&self) -> &ShutterCurve {
        &self.curve
    }
    /// Map `u ∈ [0,1)` to a time in seconds (inverse CDF).
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        match self.curve {
            ShutterCurve::Box => self.open_s + u * self.duration_s(),
        }
    }
}
