//! The camera mapping shared by all exporters: camera frame, angle of view and lens radius.
//!
//! camsim's image axes (issue 3): `right = normalize(forward × up)`, rows top to bottom. With the
//! camera at the origin looking down +z with up +y, world +x is on the image's left.

use super::input::{Camera, Framing};
use glam::DVec3;

/// A camera reduced to what a pinhole-plus-thin-lens renderer needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraMapping {
    /// Unit viewing direction.
    pub forward: DVec3,
    /// Unit image-right direction, `normalize(forward × up)`.
    pub right: DVec3,
    /// Unit image-up direction, `right × forward`.
    pub image_up: DVec3,
    /// Camera position (lens centre), metres.
    pub position: DVec3,
    /// Distance from lens to the framing sensor: `v` (physical) or `f` (focal_length), metres.
    pub sensor_distance_m: f64,
    /// Full horizontal angle of view, degrees: `2·atan(w / 2d)`.
    pub fov_x_deg: f64,
    /// Full vertical angle of view, degrees: `2·atan(h / 2d)`, `h = w·H/W` (square pixels).
    pub fov_y_deg: f64,
    /// Lens (aperture) radius `A/2`, metres.
    pub lens_radius_m: f64,
    /// Focus distance S1 along the optical axis, metres.
    pub focus_distance_m: f64,
    /// `[width, height]`, pixels.
    pub resolution: [u32; 2],
}

impl CameraMapping {
    /// Map a validated camera. `up` parallel to the view direction falls back to a perpendicular
    /// axis, so the frame is always orthonormal and right-handed.
    #[must_use]
    pub fn new(camera: &Camera) -> Self {
        let forward = (camera.look_at - camera.position).normalize_or(DVec3::Z);
        let mut right = forward.cross(camera.up);
        if right.length() < 1e-12 {
            right = forward.any_orthonormal_vector();
        }
        let right = right.normalize();
        let image_up = right.cross(forward);
        let d = match camera.framing {
            Framing::Physical => {
                let (f, s1) = (camera.focal_length_m, camera.focus_distance_m);
                f * s1 / (s1 - f)
            }
            Framing::FocalLength => camera.focal_length_m,
        };
        let [w, h] = camera.resolution;
        let sensor_height_m = camera.sensor_width_m * f64::from(h) / f64::from(w);
        Self {
            forward,
            right,
            image_up,
            position: camera.position,
            sensor_distance_m: d,
            fov_x_deg: (2.0 * (0.5 * camera.sensor_width_m / d).atan()).to_degrees(),
            fov_y_deg: (2.0 * (0.5 * sensor_height_m / d).atan()).to_degrees(),
            lens_radius_m: 0.5 * camera.aperture_diameter_m,
            focus_distance_m: camera.focus_distance_m,
            resolution: camera.resolution,
        }
    }

    /// Pixels per unit of `tan(angle)` on the image plane: `W / (2·tan(fov_x/2))`.
    #[must_use]
    pub fn px_per_tan(&self) -> f64 {
        f64::from(self.resolution[0]) / (2.0 * (0.5 * self.fov_x_deg.to_radians()).tan())
    }

    /// Continuous pixel position `[col, row]` (origin top-left corner, rows down) of the chief-ray
    /// image of world point `p`; `None` behind the lens.
    #[must_use]
    pub fn project_px(&self, p: DVec3) -> Option<[f64; 2]> {
        let d = p - self.position;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let k = self.px_per_tan();
        let [w, h] = self.resolution.map(f64::from);
        Some([
            0.5 * w + k * d.dot(self.right) / z,
            0.5 * h - k * d.dot(self.image_up) / z,
        ])
    }

    /// Signed blur diameter, pixels, of a point at axial depth `depth_m` in a camera that frames
    /// like this mapping: `2R·(1/S1 − 1/S2)·W/(2·tan(fov_x/2))`, positive behind focus. Equals
    /// [`crate::optics::Framing::signed_coc_px`] for the scene's framing (see the paper note).
    #[must_use]
    pub fn signed_blur_px(&self, depth_m: f64) -> f64 {
        2.0 * self.lens_radius_m * (1.0 / self.focus_distance_m - 1.0 / depth_m) * self.px_per_tan()
    }
}
