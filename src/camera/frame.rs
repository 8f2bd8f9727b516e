//! The camera pose and its orthonormal frame, computed once from `position`, `look_at` and `up`.

use glam::DVec3;
use thiserror::Error;

/// Smallest `|forward × normalize(up)|` accepted: below it `up` is parallel to the view direction
/// and the image's right axis is undefined.
pub(crate) const MIN_UP_SINE: f64 = 1e-9;

/// Why a camera pose has no frame.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum CameraFrameError {
    /// A coordinate is NaN or infinite.
    #[error("must be finite")]
    NonFinite,
    /// `look_at` equals `position`: there is no view direction.
    #[error("must differ from camera.position_m")]
    LookAtIsPosition,
    /// `up` is the zero vector.
    #[error("must be a non-zero vector")]
    ZeroUp,
    /// `up` is parallel to the view direction.
    #[error("must not be parallel to the view direction")]
    UpParallelToView,
}

/// A validated camera pose: lens centre, aim point and up hint, with the frame
/// `forward = normalize(look_at − position)`, `right = normalize(forward × up)`,
/// `image_up = right × forward` (so with the default pose world +x is on the image's left, as in
/// Mitsuba 3; see `crate::camera`).
///
/// Every consumer (renderer, oracle, exporters) reads the frame from here; degenerate input is
/// refused once, by [`CameraFrame::new`].
///
/// ```
/// use camsim::camera::CameraFrame;
/// use glam::DVec3;
/// let f = CameraFrame::new(DVec3::ZERO, DVec3::Z, DVec3::Y).unwrap();
/// assert_eq!(f.right(), DVec3::NEG_X);
/// assert!(CameraFrame::new(DVec3::ZERO, DVec3::Z, DVec3::Z).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraFrame {
    position_m: DVec3,
    look_at_m: DVec3,
    up_hint: DVec3,
    forward: DVec3,
    right: DVec3,
    image_up: DVec3,
}

impl CameraFrame {
    /// The frame of a camera at `position_m` (metres) aimed at `look_at_m` (metres) with the up
    /// hint `up` (any length, not parallel to the view direction).
    pub fn new(position_m: DVec3, look_at_m: DVec3, up: DVec3) -> Result<Self, CameraFrameError> {
        if !(position_m.is_finite() && look_at_m.is_finite() && up.is_finite()) {
            return Err(CameraFrameError::NonFinite);
        }
        if (look_at_m - position_m).length_squared() == 0.0 {
            return Err(CameraFrameError::LookAtIsPosition);
        }
        if up.length_squared() == 0.0 {
            return Err(CameraFrameError::ZeroUp);
        }
        let forward = (look_at_m - position_m).normalize();
        if forward.cross(up.normalize()).length() < MIN_UP_SINE {
            return Err(CameraFrameError::UpParallelToView);
        }
        let right = forward.cross(up).normalize();
        Ok(Self {
            position_m,
            look_at_m,
            up_hint: up,
            forward,
            right,
            image_up: right.cross(forward),
        })
    }

    /// Lens centre, world metres.
    #[must_use]
    pub fn position_m(&self) -> DVec3 {
        self.position_m
    }
    /// The aim point on the optical axis, world metres.
    #[must_use]
    pub fn look_at_m(&self) -> DVec3 {
        self.look_at_m
    }
    /// The up hint as given (not necessarily unit or orthogonal).
    #[must_use]
    #[cfg(test)]
    pub(crate) fn up_hint(&self) -> DVec3 {
        self.up_hint
    }
    /// Unit view direction (camera-space `+z`).
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        self.forward
    }
    /// Unit image-right direction (camera-space `+x`).
    #[must_use]
    pub fn right(&self) -> DVec3 {
        self.right
    }
    /// Unit image-up direction (camera-space `+y`).
    #[must_use]
    pub fn image_up(&self) -> DVec3 {
        self.image_up
    }

    /// Camera-space point of `world` (metres): `(right·p, image_up·p, forward·p)`,
    /// `p = world − position`.
    #[must_use]
    pub fn camera_from_world(&self, world: DVec3) -> DVec3 {
        self.camera_from_world_dir(world - self.position_m)
    }
    /// Camera-space components of a world-space vector.
    #[must_use]
    pub(crate) fn camera_from_world_dir(&self, v: DVec3) -> DVec3 {
        DVec3::new(v.dot(self.right), v.dot(self.image_up), v.dot(self.forward))
    }
    /// World-space vector of camera-space components `v`.
    #[must_use]
    pub(crate) fn world_from_camera_dir(&self, v: DVec3) -> DVec3 {
        self.right * v.x + self.image_up * v.y + self.forward * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_degenerate_poses_are_refused() {
        let f = CameraFrame::new(
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(4.0, 2.0, 7.0),
            DVec3::Y,
        )
        .unwrap();
        for (a, b) in [(f.right(), f.image_up()), (f.image_up(), f.forward())] {
            assert!(a.dot(b).abs() < 1e-15 && (a.length() - 1.0).abs() < 1e-15);
        }
        assert!((f.right().cross(f.image_up()) + f.forward()).length() < 1e-15);
        let p = DVec3::new(0.3, -0.2, 5.0);
        let c = f.camera_from_world(p);
        assert!((f.position_m() + f.world_from_camera_dir(c) - p).length() < 1e-14);
        let bad = |look: DVec3, up: DVec3| CameraFrame::new(DVec3::ZERO, look, up).unwrap_err();
        assert_eq!(
            bad(DVec3::ZERO, DVec3::Y),
            CameraFrameError::LookAtIsPosition
        );
        assert_eq!(bad(DVec3::Z, DVec3::ZERO), CameraFrameError::ZeroUp);
        assert_eq!(
            bad(DVec3::Z, -3.0 * DVec3::Z),
            CameraFrameError::UpParallelToView
        );
        assert_eq!(bad(DVec3::Z, DVec3::NAN), CameraFrameError::NonFinite);
        // Just off parallel is accepted.
        assert!(CameraFrame::new(DVec3::ZERO, DVec3::Z, DVec3::new(1e-6, 0.0, 1.0)).is_ok());
    }
}
