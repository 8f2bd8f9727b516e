//! Shutter angle and frame rate: a rotary (cine) shutter with opening angle `θ` at `fps` frames
//! per second is open for `exposure_s = (θ/360°)/fps` seconds per frame (180° at 24 fps = 1/48 s).

use thiserror::Error;

/// Why a shutter-angle conversion failed.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ShutterAngleError {
    /// The angle is NaN, infinite, ≤ 0 or > 360°.
    #[error("shutter angle must be in (0, 360] degrees, got {0}")]
    AngleOutOfRange(f64),
    /// The frame rate is NaN, infinite or ≤ 0.
    #[error("frame rate must be a finite number > 0 fps, got {0}")]
    BadFrameRate(f64),
    /// The exposure is NaN, infinite, ≤ 0 or longer than one frame.
    #[error("exposure must be in (0, 1/fps] = (0, {max_s}] s, got {exposure_s}")]
    ExposureOutOfRange {
        /// The exposure given, seconds.
        exposure_s: f64,
        /// The longest exposure allowed, one frame (`1/fps`), seconds.
        max_s: f64,
    },
}

fn check_fps(fps: f64) -> Result<f64, ShutterAngleError> {
    crate::param::finite_positive(fps).map_err(|_| ShutterAngleError::BadFrameRate(fps))
}

/// Exposure time in seconds, `(angle_deg/360)/fps`; angle in (0, 360] degrees, fps > 0.
pub fn exposure_s_from_shutter_angle(angle_deg: f64, fps: f64) -> Result<f64, ShutterAngleError> {
    if !(angle_deg.is_finite() && angle_deg > 0.0 && angle_deg <= 360.0) {
        return Err(ShutterAngleError::AngleOutOfRange(angle_deg));
    }
    Ok(angle_deg / 360.0 / check_fps(fps)?)
}

/// Shutter angle in degrees, `360·exposure_s·fps`; exposure in (0, 1/fps] seconds.
#[cfg(test)]
pub(crate) fn shutter_angle_deg_from_exposure(
    exposure_s: f64,
    fps: f64,
) -> Result<f64, ShutterAngleError> {
    let fps = check_fps(fps)?;
    let max_s = 1.0 / fps;
    if !(exposure_s.is_finite() && exposure_s > 0.0 && exposure_s <= max_s * (1.0 + 1e-12)) {
        return Err(ShutterAngleError::ExposureOutOfRange { exposure_s, max_s });
    }
    Ok((360.0 * exposure_s * fps).min(360.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cine_conventions() {
        assert!((exposure_s_from_shutter_angle(180.0, 24.0).unwrap() - 1.0 / 48.0).abs() < 1e-17);
        assert!((exposure_s_from_shutter_angle(360.0, 30.0).unwrap() - 1.0 / 30.0).abs() < 1e-17);
        assert!((shutter_angle_deg_from_exposure(1.0 / 48.0, 24.0).unwrap() - 180.0).abs() < 1e-12);
        assert!(exposure_s_from_shutter_angle(0.0, 24.0).is_err());
        assert!(exposure_s_from_shutter_angle(361.0, 24.0).is_err());
        assert!(exposure_s_from_shutter_angle(180.0, 0.0).is_err());
        assert!(shutter_angle_deg_from_exposure(0.1, 24.0).is_err());
    }
}
