//! The validated camera description every camera model is built from: the ray generator
//! ([`super::Camera`]), the oracle's `LayeredCamera` and the exporters' `CameraMapping`. Its
//! sensor geometry ([`Sensor`]) is the one place the sensor height and the film point are
//! computed.

use super::CameraFrame;
use crate::optics::{Chromatic, Distortion, FocusSurface, Framing, ThinLens};
use crate::sampling::aperture::Aperture;
use crate::sampling::shutter::{RollingShutter, Shutter};
use glam::DVec2;

/// The sensor's size and pixel grid: square pixels, `resolution_px = [W, H]` over a sensor
/// `w = sensor_width_m` wide and `h = w·H/W` high.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// `[W, H]`, pixels (each ≥ 1).
    pub resolution_px: [u32; 2],
    /// Sensor width `w`, metres (> 0).
    pub sensor_width_m: f64,
}

impl Sensor {
    /// Sensor height `h = w·H/W`, metres.
    #[must_use]
    pub(crate) fn height_m(&self) -> f64 {
        self.sensor_width_m * f64::from(self.resolution_px[1]) / f64::from(self.resolution_px[0])
    }
    /// Metres per pixel, `w/W`.
    #[must_use]
    pub(crate) fn pixel_pitch_m(&self) -> f64 {
        self.sensor_width_m / f64::from(self.resolution_px[0])
    }
    /// Virtual-image-plane point of film position `(px, py)` (pixels from the top-left corner,
    /// rows down), metres, `+y` up: `((px/W − ½)·w, (½ − py/H)·h)` (`camera/mod.rs` conventions).
    #[must_use]
    pub fn film_point_m(&self, px: f64, py: f64) -> DVec2 {
        let [w, h] = self.resolution_px;
        DVec2::new(
            (px / f64::from(w) - 0.5) * self.sensor_width_m,
            (0.5 - py / f64::from(h)) * self.height_m(),
        )
    }
}

/// The validated camera (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraDesc {
    /// Image width, px.
    pub width_px: u32,
    /// Image height, px.
    pub height_px: u32,
    /// Sensor width, metres.
    pub sensor_width_m: f64,
    /// Focal length, aperture diameter and focus distance.
    pub lens: ThinLens,
    /// Where the sensor sits.
    pub framing: Framing,
    /// Which surface is in focus.
    pub focus_surface: FocusSurface,
    /// Aperture shape, validated: unit circumradius, squeeze applied (scaled by
    /// `lens.aperture_radius_m()` in the lens plane).
    pub aperture: Aperture,
    /// Shutter (the first-exposed row's); `None` = instantaneous exposure at t = 0.
    pub shutter: Option<Shutter>,
    /// Rolling shutter over `height_px` rows with base `shutter`; `None` = a global shutter.
    pub rolling: Option<RollingShutter>,
    /// Pose and orthonormal frame (lens centre, aim point, up hint; forward, right, image up).
    pub frame: CameraFrame,
    /// cos⁴ natural vignetting (`camera.vignetting: true` or `{"natural": "cos4"}`).
    pub vignetting: bool,
    /// Exact natural vignetting and lens-barrel rims (`camera.vignetting` as an object with
    /// `natural: "exact"` or rims); `None` = neither.
    pub vignetting_model: Option<crate::optics::Vignetting>,
    /// Lens distortion of the film mapping; `None` = none (a model with every coefficient 0 is
    /// stored as `None`).
    pub distortion: Option<Distortion>,
    /// Per-channel thin lenses (chromatic aberration); `None` = none.
    pub chromatic: Option<Chromatic>,
    /// A real lens system (`camera.lens_system`); `None` = the thin lens above.
    pub lens_system: Option<std::sync::Arc<super::RealLens>>,
}

impl CameraDesc {
    /// The sensor's size and pixel grid.
    #[must_use]
    pub(crate) fn sensor(&self) -> Sensor {
        Sensor {
            resolution_px: [self.width_px, self.height_px],
            sensor_width_m: self.sensor_width_m,
        }
    }
    /// Sensor height, metres: `sensor_width_m · height_px / width_px`.
    #[must_use]
    pub fn sensor_height_m(&self) -> f64 {
        self.sensor().height_m()
    }
    /// Delay of image row `row`'s exposure (0 = top row), seconds: the rolling shutter's
    /// `δ(row)` (rows past the last are clamped to it), 0 for a global shutter.
    #[must_use]
    pub(crate) fn row_time_offset_s(&self, row: u32) -> f64 {
        self.rolling
            .as_ref()
            .map_or(0.0, |r| r.clamped_row_offset_s(row))
    }
    /// Shutter mid-time, seconds (0 without a shutter).
    #[must_use]
    pub(crate) fn shutter_mid_s(&self) -> f64 {
        self.shutter
            .as_ref()
            .map_or(0.0, |s| 0.5 * (s.open_s() + s.close_s()))
    }
    /// Shutter `(open_s, close_s)`, seconds; `(0, 0)` without a shutter (an instant at t = 0).
    #[must_use]
    pub(crate) fn shutter_interval_s(&self) -> (f64, f64) {
        self.shutter
            .as_ref()
            .map_or((0.0, 0.0), |s| (s.open_s(), s.close_s()))
    }
    /// Exposure duration, seconds (0 without a shutter).
    #[must_use]
    pub fn exposure_s(&self) -> f64 {
        self.shutter.as_ref().map_or(0.0, Shutter::duration_s)
    }
}

#[cfg(test)]
mod tests {
    use super::Sensor;
    use glam::DVec2;

    #[test]
    fn sensor_height_pitch_and_film_points_follow_the_square_pixel_grid() {
        let s = Sensor {
            resolution_px: [320, 240],
            sensor_width_m: 0.036,
        };
        assert!((s.height_m() - 0.027).abs() < 1e-15);
        assert!((s.pixel_pitch_m() - 0.036 / 320.0).abs() < 1e-18);
        assert_eq!(s.film_point_m(160.0, 120.0), DVec2::ZERO);
        let corner = s.film_point_m(0.0, 0.0);
        assert!((corner - DVec2::new(-0.018, 0.0135)).abs().max_element() < 1e-15);
        let far = s.film_point_m(320.0, 240.0);
        assert!((far + corner).abs().max_element() < 1e-15);
    }
}
