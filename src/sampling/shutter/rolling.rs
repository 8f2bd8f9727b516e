//! Rolling shutter: every sensor row has the same shutter curve, delayed by a per-row offset.
//!
//! Rows are numbered from the top of the image: row 0 is the top row, row `rows − 1` the bottom
//! row. The [`ReadoutDirection`] says which is exposed first (default: the top row). With readout
//! time `R` (seconds from the start of the first row's exposure to the start of the last row's)
//! the offset of row `r` is
//!
//! `δ(r) = R·k/(rows − 1)`, `k = r` (top to bottom) or `rows − 1 − r` (bottom to top)
//!
//! (and `δ = 0` for a one-row sensor), so row `r` samples times from the base shutter shifted to
//! `[open_s + δ(r), close_s + δ(r)]`, and the whole frame spans `[open_s, close_s + R]`. The
//! continuous form is `δ(y) = R·y` (or `R·(1 − y)`) for an image-height fraction `y ∈ [0, 1]`
//! measured from the top.
//!
//! **Cycles.** Cycles' rolling shutter ("top", `kernel/camera/camera.h`) scans top to bottom
//! too, in normalised frame time `T`: it sets `time = (ξ − ½)·d + (s − ½)·(1 − d) + ½` with
//! `d` = "rolling shutter duration" ∈ [0, 1] and `s = 1 − y/height` (Cycles' raster `y` grows
//! upwards, so the top row has `s ≈ 0`). That is this model with exposure `d·T` and
//! readout `R = (1 − d)·T`, except that Cycles uses `s = (r + 1)/rows` where camsim uses
//! `r/(rows − 1)`.

use super::{Shutter, ShutterError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a rolling shutter could not be built or queried.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RollingShutterError {
    /// The readout time is NaN, infinite or negative.
    #[error("rolling shutter readout_s must be finite and ≥ 0, got {0}")]
    BadReadout(f64),
    /// A sensor needs at least one row.
    #[error("rolling shutter needs rows ≥ 1, got 0")]
    NoRows,
    /// A row index beyond the sensor.
    #[error("row {row} is outside the sensor's rows 0..{rows}")]
    RowOutOfRange {
        /// The row index given (0 at the top).
        row: u32,
        /// The sensor's number of rows.
        rows: u32,
    },
    /// An image-height fraction outside `[0, 1]`.
    #[error("image-height fraction must be finite and in [0, 1], got {0}")]
    FractionOutOfRange(f64),
    /// The shifted shutter is invalid (overflowing times).
    #[error(transparent)]
    Shutter(#[from] ShutterError),
}

/// Which image row a rolling shutter exposes first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReadoutDirection {
    /// Row 0 (the top row) first, the bottom row `readout_s` later (Cycles' only kind, "TOP").
    #[default]
    TopToBottom,
    /// The bottom row first, the top row `readout_s` later.
    BottomToTop,
}

impl ReadoutDirection {
    /// The JSON name (`"top_to_bottom"`, `"bottom_to_top"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ReadoutDirection::TopToBottom => "top_to_bottom",
            ReadoutDirection::BottomToTop => "bottom_to_top",
        }
    }
    /// The other direction.
    #[must_use]
    pub fn reversed(self) -> Self {
        match self {
            ReadoutDirection::TopToBottom => ReadoutDirection::BottomToTop,
            ReadoutDirection::BottomToTop => ReadoutDirection::TopToBottom,
        }
    }
}

/// A rolling shutter: a base [`Shutter`] (the first row's exposure), a readout time in seconds, a
/// row count and a [`ReadoutDirection`]. Serde form:
/// `{"shutter": {...}, "readout_s": R, "rows": H, "direction": "top_to_bottom"}` (direction
/// optional).
///
/// ```
/// use camsim::sampling::shutter::{RollingShutter, Shutter, ShutterCurve};
/// let base = Shutter::new(0.0, 1.0 / 100.0, ShutterCurve::Box)?;
/// let rs = RollingShutter::new(base, 0.03, 1081)?;
/// assert_eq!(rs.row_offset_s(1080)?, 0.03);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RollingParams", into = "RollingParams")]
pub struct RollingShutter {
    shutter: Shutter,
    readout_s: f64,
    rows: u32,
    direction: ReadoutDirection,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RollingParams {
    shutter: Shutter,
    readout_s: f64,
    rows: u32,
    #[serde(default)]
    direction: ReadoutDirection,
}

impl TryFrom<RollingParams> for RollingShutter {
    type Error = RollingShutterError;
    fn try_from(p: RollingParams) -> Result<Self, Self::Error> {
        Ok(RollingShutter::new(p.shutter, p.readout_s, p.rows)?.with_direction(p.direction))
    }
}

impl From<RollingShutter> for RollingParams {
    fn from(r: RollingShutter) -> Self {
        RollingParams {
            shutter: r.shutter,
            readout_s: r.readout_s,
            rows: r.rows,
            direction: r.direction,
        }
    }
}

impl RollingShutter {
    /// Row 0 (top) exposes with `shutter`; row `rows − 1` starts `readout_s` seconds later.
    pub fn new(shutter: Shutter, readout_s: f64, rows: u32) -> Result<Self, RollingShutterError> {
        if !(readout_s.is_finite() && readout_s >= 0.0) {
            return Err(RollingShutterError::BadReadout(readout_s));
        }
        if rows == 0 {
            return Err(RollingShutterError::NoRows);
        }
        Ok(RollingShutter {
            shutter,
            readout_s,
            rows,
            direction: ReadoutDirection::TopToBottom,
        })
    }
    /// The same shutter read out in `direction`.
    #[must_use]
    pub(crate) fn with_direction(mut self, direction: ReadoutDirection) -> Self {
        self.direction = direction;
        self
    }
    /// Which row is exposed first.
    #[must_use]
    pub fn direction(&self) -> ReadoutDirection {
        self.direction
    }
    /// The first row's shutter (the top row's, top to bottom).
    #[must_use]
    pub fn base(&self) -> &Shutter {
        &self.shutter
    }
    /// Readout time, seconds: first row's start to last row's start.
    #[must_use]
    pub fn readout_s(&self) -> f64 {
        self.readout_s
    }
    /// Number of rows.
    #[must_use]
    pub fn rows(&self) -> u32 {
        self.rows
    }
    /// `δ(r) = readout_s·k/(rows − 1)`, seconds, with `k = r` top to bottom and `rows − 1 − r`
    /// bottom to top; row 0 is the top row.
    pub fn row_offset_s(&self, row: u32) -> Result<f64, RollingShutterError> {
        if row >= self.rows {
            return Err(RollingShutterError::RowOutOfRange {
                row,
                rows: self.rows,
            });
        }
        if self.rows == 1 {
            return Ok(0.0);
        }
        let k = match self.direction {
            ReadoutDirection::TopToBottom => row,
            ReadoutDirection::BottomToTop => self.rows - 1 - row,
        };
        Ok(self.readout_s * f64::from(k) / f64::from(self.rows - 1))
    }
    /// [`row_offset_s`](Self::row_offset_s) for a row index that may lie outside the sensor:
    /// clamped to the nearest row (a film point on the bottom edge belongs to the last row).
    #[must_use]
    pub(crate) fn clamped_row_offset_s(&self, row: u32) -> f64 {
        self.row_offset_s(row.min(self.rows - 1))
            .expect("a clamped row is on the sensor")
    }
    /// `δ(y) = readout_s·y` (top to bottom) or `readout_s·(1 − y)` (bottom to top) for an
    /// image-height fraction `y ∈ [0, 1]` from the top.
    #[cfg(test)]
    pub(crate) fn offset_at_fraction_s(&self, y: f64) -> Result<f64, RollingShutterError> {
        if !(y.is_finite() && (0.0..=1.0).contains(&y)) {
            return Err(RollingShutterError::FractionOutOfRange(y));
        }
        Ok(match self.direction {
            ReadoutDirection::TopToBottom => self.readout_s * y,
            ReadoutDirection::BottomToTop => self.readout_s * (1.0 - y),
        })
    }
    /// The time distribution of row `row`: the base shutter shifted by `δ(row)`.
    pub fn row_shutter(&self, row: u32) -> Result<Shutter, RollingShutterError> {
        Ok(self.shutter.shifted(self.row_offset_s(row)?)?)
    }
    /// Earliest and latest exposure time over the frame, seconds: `[open_s, close_s + readout_s]`.
    #[must_use]
    #[cfg(test)]
    pub(crate) fn frame_span_s(&self) -> (f64, f64) {
        (
            self.shutter.open_s(),
            self.shutter.close_s() + self.readout_s,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::shutter::ShutterCurve;

    #[test]
    fn offsets_run_top_to_bottom() {
        let base = Shutter::new(0.0, 0.01, ShutterCurve::Box).unwrap();
        let rs = RollingShutter::new(base, 0.02, 5).unwrap();
        assert_eq!(rs.row_offset_s(0).unwrap(), 0.0);
        assert_eq!(rs.row_offset_s(2).unwrap(), 0.01);
        assert_eq!(rs.row_offset_s(4).unwrap(), 0.02);
        assert!(rs.row_offset_s(5).is_err());
        assert_eq!(rs.row_shutter(4).unwrap().open_s(), 0.02);
        assert_eq!(rs.frame_span_s(), (0.0, 0.03));
        assert!(RollingShutter::new(rs.base().clone(), -1.0, 5).is_err());
        assert!(RollingShutter::new(rs.base().clone(), 1.0, 0).is_err());
    }

    #[test]
    fn bottom_to_top_mirrors_the_rows() {
        let base = Shutter::new(0.0, 0.01, ShutterCurve::Box).unwrap();
        let down = RollingShutter::new(base, 0.02, 5).unwrap();
        let up = down.clone().with_direction(ReadoutDirection::BottomToTop);
        for r in 0..5 {
            assert_eq!(
                up.row_offset_s(r).unwrap(),
                down.row_offset_s(4 - r).unwrap()
            );
        }
        assert_eq!(up.offset_at_fraction_s(0.25).unwrap(), 0.015);
        assert_eq!(up.clamped_row_offset_s(9), 0.0);
        assert_eq!(up.frame_span_s(), down.frame_span_s());
        let json = serde_json::to_string(&up).unwrap();
        assert!(json.contains("\"bottom_to_top\""), "{json}");
        let back: RollingShutter = serde_json::from_str(&json).unwrap();
        assert_eq!(back, up);
    }
}
