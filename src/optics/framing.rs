//! Framing: where the sensor sits, and so the angle of view and the size of a pixel.

use super::ThinLens;
use serde::{Deserialize, Serialize};

/// Where the (virtual) sensor sits behind the lens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Framing {
    /// The sensor sits at the image distance `v = f·S1/(S1−f)`, as in a real camera: the angle of
    /// view narrows as focus comes closer ("focus breathing"). camsim's default.
    #[default]
    Physical,
    /// The sensor sits at `f` whatever the focus, as Mitsuba 3, pbrt-v4 and Cycles frame their
    /// thin-lens cameras (their fov is set independently of the focus distance).
    FocalLength,
}

impl Framing {
    /// Distance from lens to sensor under this framing, metres.
    #[must_use]
    pub fn sensor_distance_m(self, lens: &ThinLens) -> f64 {
        match self {
            Framing::Physical => lens.image_distance_m(),
            Framing::FocalLength => lens.focal_length_m(),
        }
    }

    /// Full angle of view across a sensor extent `sensor_extent_m`, radians: `2·atan(w / 2d)`.
    #[must_use]
    pub(crate) fn angle_of_view_rad(self, lens: &ThinLens, sensor_extent_m: f64) -> f64 {
        2.0 * (0.5 * sensor_extent_m / self.sensor_distance_m(lens)).atan()
    }

    /// Signed CoC in pixels for a sensor `sensor_width_m` wide imaged onto `width_px` pixels.
    ///
    /// Physical: `c·P/W`. Focal-length: the picture is the same angular field scaled to a sensor at
    /// `f`, so every image-plane length shrinks by `f/v`: `c·(f/v)·P/W = A·f·(S2−S1)/(S1·S2)·P/W`.
    #[must_use]
    pub fn signed_coc_px(
        self,
        lens: &ThinLens,
        depth_m: f64,
        sensor_width_m: f64,
        width_px: u32,
    ) -> f64 {
        let scale = match self {
            Framing::Physical => 1.0,
            Framing::FocalLength => lens.focal_length_m() / lens.image_distance_m(),
        };
        lens.signed_coc_m(depth_m) * scale * f64::from(width_px) / sensor_width_m
    }
}
