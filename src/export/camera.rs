//! The camera mapping shared by all exporters: camera frame, angle of view and lens radius, read
//! from the scene's validated [`CameraDesc`] (its [`crate::camera::CameraFrame`], [`ThinLens`]
//! and [`crate::optics::Framing`]); nothing is re-derived here.
//!
//! camsim's image axes (issue 3): `right = normalize(forward × up)`, rows top to bottom. With the
//! camera at the origin looking down +z with up +y, world +x is on the image's left.

use crate::optics::ThinLens;
use crate::scene::CameraDesc;
use glam::DVec3;

/// A camera reduced to what a pinhole-plus-thin-lens renderer needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CameraMapping {
    /// Unit viewing direction.
    pub(crate) forward: DVec3,
    /// Unit image-right direction, `normalize(forward × up)`.
    pub(crate) right: DVec3,
    /// Unit image-up direction, `right × forward`.
    pub(crate) image_up: DVec3,
    /// Camera position (lens centre), metres.
    pub(crate) position: DVec3,
    /// Distance from lens to the framing sensor: `v` (physical) or `f` (focal_length), metres.
    pub(crate) sensor_distance_m: f64,
    /// Full horizontal angle of view, degrees: `2·atan(w / 2d)`.
    pub(crate) fov_x_deg: f64,
    /// Full vertical angle of view, degrees: `2·atan(h / 2d)`, `h = w·H/W` (square pixels).
    pub(crate) fov_y_deg: f64,
    /// Lens (aperture) radius `A/2`, metres.
    pub(crate) lens_radius_m: f64,
    /// Focus distance S1 along the optical axis, metres.
    pub(crate) focus_distance_m: f64,
    /// `[width, height]`, pixels.
    pub(crate) resolution_px: [u32; 2],
}

impl CameraMapping {
    /// Map a validated camera.
    #[must_use]
    pub(crate) fn new(camera: &CameraDesc) -> Self {
        let lens: &ThinLens = &camera.lens;
        let frame = &camera.frame;
        let fov_deg = |extent_m: f64| {
            camera
                .framing
                .angle_of_view_rad(lens, extent_m)
                .to_degrees()
        };
        Self {
            forward: frame.forward(),
            right: frame.right(),
            image_up: frame.image_up(),
            position: frame.position_m(),
            sensor_distance_m: camera.framing.sensor_distance_m(lens),
            fov_x_deg: fov_deg(camera.sensor_width_m),
            fov_y_deg: fov_deg(camera.sensor_height_m()),
            lens_radius_m: lens.aperture_radius_m(),
            focus_distance_m: lens.focus_distance_m(),
            resolution_px: [camera.width_px, camera.height_px],
        }
    }

    #[cfg(test)]
    /// Pixels per unit of `tan(angle)` on the image plane: `W / (2·tan(fov_x/2))`.
    #[must_use]
    pub(crate) fn px_per_tan(&self) -> f64 {
        f64::from(self.resolution_px[0]) / (2.0 * (0.5 * self.fov_x_deg.to_radians()).tan())
    }

    #[cfg(test)]
    /// Continuous pixel position `[col, row]` (origin top-left corner, rows down) of the chief-ray
    /// image of world point `p`; `None` behind the lens.
    #[must_use]
    pub(crate) fn project_px(&self, p: DVec3) -> Option<[f64; 2]> {
        let d = p - self.position;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let k = self.px_per_tan();
        let [w, h] = self.resolution_px.map(f64::from);
        Some([
            0.5 * w + k * d.dot(self.right) / z,
            0.5 * h - k * d.dot(self.image_up) / z,
        ])
    }

    #[cfg(test)]
    /// Signed blur diameter, pixels, of a point at axial depth `depth_m` in a camera that frames
    /// like this mapping: `2R·(1/S1 − 1/S2)·W/(2·tan(fov_x/2))`, positive behind focus. Equals
    /// [`crate::optics::Framing::signed_coc_px`] for the scene's framing (see the paper note).
    #[must_use]
    pub(crate) fn signed_blur_px(&self, depth_m: f64) -> f64 {
        2.0 * self.lens_radius_m * (1.0 / self.focus_distance_m - 1.0 / depth_m) * self.px_per_tan()
    }
}
