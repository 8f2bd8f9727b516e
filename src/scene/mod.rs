//! Scene description: the JSON file format and the validated runtime scene.
//!
//! # Public types (stable: the oracle and the exporters build on them)
//! - [`SceneFile`] and its parts ([`CameraSpec`], [`ApertureSpec`], [`ShutterSpec`],
//!   [`ObjectSpec`], [`TextureSpec`], [`SdfSpec`], [`LightSpec`], [`RenderSpec`]): serde types
//!   that mirror the JSON exactly (`docs/scene-format.md` lists every field with unit, default and
//!   range). Serialize a `SceneFile` to write a scene file.
//! - [`Scene`]: the validated scene, SI units, f64 (`camera: CameraDesc`, `background`, `objects:
//!   Vec<Object>`, `lights: Vec<Light>`, `render: RenderSettings`). Build it with
//!   [`Scene::from_json_str`], [`Scene::load`] or [`SceneFile::validate`]; its fields are public
//!   for reading. Constructing one by hand skips validation.
//! - [`SceneError`]: every error names the JSON path of the problem, e.g.
//!   `camera.focus_distance_m: must exceed focal length 0.05 m, got 0.01` or
//!   `objects[2].radius: must be > 0, got -1`.
//!
//! # Conventions
//! - World: right-handed, metres. Camera pose `position`, `look_at`, `up`; image right =
//!   normalize(forward × up), rows top to bottom (so with the default pose world +x is on the
//!   image's left, as in Mitsuba 3). See `crate::camera`.
//! - Colours are linear RGB; emission is radiance, one-sided (front = the normal's side).
//! - Time: seconds on the shutter's clock; an object at time t is at `center + velocity·t`.

mod spec;
mod tagged;
mod validate;

pub use crate::optics::{FocusSurface, Framing};
pub use spec::{
    ApertureSpec, BoxSpec, CameraSpec, CheckerboardSpec, DiskSpec, LightSpec, ObjectSpec,
    PlaneSpec, RectangleSpec, RenderSpec, RgbSpec, SamplerKind, SceneFile, SdfObjectSpec, SdfSpec,
    ShutterCurveSpec, ShutterSpec, SphereSpec, TextureSpec, Vec3Spec,
};
pub use validate::{MAX_BLADES, MAX_RESOLUTION_PX, MAX_SPP};

use crate::optics::ThinLens;
use crate::sampling::aperture::{
    Aperture, ApertureError, ApertureSpec as SamplingApertureSpec, ShapeSpec,
};
use crate::sampling::shutter::Shutter;
use glam::DVec3;
use std::path::Path;
use thiserror::Error;

/// Why a scene could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SceneError {
    /// A field is missing, mistyped, unknown, or out of range. `path` is the JSON path
    /// (`objects[2].radius`), empty for the whole document.
    #[error("{}: {message}", if path.is_empty() { "(scene)" } else { path.as_str() })]
    Invalid {
        /// JSON path of the problem.
        path: String,
        /// What is wrong, with the allowed range.
        message: String,
    },
    /// The file could not be read.
    #[error("cannot read {file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// The OS error.
        message: String,
    },
}

impl SceneError {
    /// JSON path of the problem (empty for I/O errors or the whole document).
    #[must_use]
    pub fn path(&self) -> &str {
        match self {
            SceneError::Invalid { path, .. } => path,
            SceneError::Io { .. } => "",
        }
    }
}

/// Anamorphic squeeze `s` and shape of the aperture, unit circumradius before scaling by A/2.
///
/// Squeeze: a lens-plane point `(x, y)` of the unsqueezed shape maps to `(x / s, y)`; the
/// f-number (or `aperture_diameter_mm`) sets the vertical diameter. `s = 1` is round/regular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ApertureDesc {
    /// A disk.
    Circle {
        /// Squeeze, > 0.
        squeeze: f64,
    },
    /// A regular polygon with vertex 0 at angle `rotation_rad` from lens-plane +x.
    Polygon {
        /// Number of blades, 3..=64.
        blades: u32,
        /// Rotation, radians.
        rotation_rad: f64,
        /// Squeeze, > 0.
        squeeze: f64,
    },
}

impl ApertureDesc {
    /// The sampling-side aperture (`crate::sampling::aperture::Aperture`), unit circumradius.
    pub fn build(&self) -> Result<Aperture, ApertureError> {
        match *self {
            ApertureDesc::Circle { squeeze } => Aperture::new(&SamplingApertureSpec {
                shape: ShapeSpec::Circle,
                squeeze,
            }),
            ApertureDesc::Polygon {
                blades,
                rotation_rad,
                squeeze,
            } => Aperture::regular_polygon(blades, rotation_rad.to_degrees(), squeeze),
        }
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
    /// Aperture shape.
    pub aperture: ApertureDesc,
    /// Shutter; `None` = instantaneous exposure at t = 0.
    pub shutter: Option<Shutter>,
    /// Lens centre, world metres.
    pub position: DVec3,
    /// Point on the optical axis, world metres.
    pub look_at: DVec3,
    /// Up hint (not necessarily unit or orthogonal).
    pub up: DVec3,
    /// cos⁴ natural vignetting.
    pub vignetting: bool,
}

impl CameraDesc {
    /// Sensor height, metres: `sensor_width_m · height_px / width_px`.
    #[must_use]
    pub fn sensor_height_m(&self) -> f64 {
        self.sensor_width_m * f64::from(self.height_px) / f64::from(self.width_px)
    }
    /// Shutter mid-time, seconds (0 without a shutter).
    #[must_use]
    pub fn shutter_mid_s(&self) -> f64 {
        self.shutter
            .as_ref()
            .map_or(0.0, |s| 0.5 * (s.open_s() + s.close_s()))
    }
    /// Exposure duration, seconds (0 without a shutter).
    #[must_use]
    pub fn exposure_s(&self) -> f64 {
        self.shutter.as_ref().map_or(0.0, Shutter::duration_s)
    }
}

/// A texture on a surface, linear RGB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Texture {
    /// Constant value.
    Constant(DVec3),
    /// Cell `(floor(s/size_m), floor(t/size_m))`; `color0` where the cell sum is even.
    Checkerboard {
        /// Even cells.
        color0: DVec3,
        /// Odd cells.
        color1: DVec3,
        /// Cell size, metres.
        size_m: f64,
    },
}

/// A signed distance field (metres).
#[derive(Debug, Clone, PartialEq)]
pub enum Sdf {
    /// `|p − c| − r`.
    Sphere {
        /// Centre, metres.
        center: DVec3,
        /// Radius, metres.
        radius: f64,
    },
    /// Axis-aligned box.
    Box {
        /// Centre, metres.
        center: DVec3,
        /// Half-extents, metres.
        half_extents: DVec3,
    },
    /// Polynomial smooth min with blend radius `blend_m`.
    SmoothUnion {
        /// Blend radius, metres (0 = hard min).
        blend_m: f64,
        /// Children (≥ 1).
        children: Vec<Sdf>,
    },
}

/// Object geometry at t = 0 (world metres).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Sphere.
    Sphere {
        /// Centre.
        center: DVec3,
        /// Radius.
        radius: f64,
    },
    /// Parallelogram `center ± u ± v`, normal `normalize(u × v)`.
    Rectangle {
        /// Centre.
        center: DVec3,
        /// Half-extent vector.
        u: DVec3,
        /// Half-extent vector.
        v: DVec3,
    },
    /// Disk.
    Disk {
        /// Centre.
        center: DVec3,
        /// Unit normal.
        normal: DVec3,
        /// Radius.
        radius: f64,
    },
    /// Infinite plane.
    Plane {
        /// A point on it.
        point: DVec3,
        /// Unit normal.
        normal: DVec3,
    },
    /// Axis-aligned box.
    Box {
        /// Centre.
        center: DVec3,
        /// Half-extents.
        half_extents: DVec3,
    },
    /// Sphere-traced distance field.
    Sdf(Sdf),
}

/// One object: shape, emission, optional albedo, velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Geometry at t = 0.
    pub shape: Shape,
    /// One-sided emitted radiance.
    pub emission: Texture,
    /// Diffuse reflectance (direct lighting from `Scene::lights`), if any.
    pub albedo: Option<Texture>,
    /// Velocity, m/s.
    pub velocity_m_per_s: DVec3,
}

/// A light for diffuse surfaces (direct lighting only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// Isotropic point light, intensity W/sr.
    Point {
        /// Position, metres.
        position: DVec3,
        /// Radiant intensity, W/sr per channel.
        intensity: DVec3,
    },
    /// Distant light.
    Directional {
        /// Unit direction of travel.
        direction: DVec3,
        /// Irradiance normal to the direction, W/m².
        irradiance: DVec3,
    },
    /// One-sided rectangle light.
    Rectangle {
        /// Centre.
        center: DVec3,
        /// Half-extent vector.
        u: DVec3,
        /// Half-extent vector.
        v: DVec3,
        /// Radiance.
        radiance: DVec3,
    },
}

/// Validated sampling settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderSettings {
    /// Samples per pixel, ≥ 1.
    pub spp: u32,
    /// Seed.
    pub seed: u64,
    /// Sampler.
    pub sampler: SamplerKind,
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Camera.
    pub camera: CameraDesc,
    /// Radiance of rays that hit nothing.
    pub background: DVec3,
    /// Objects.
    pub objects: Vec<Object>,
    /// Lights.
    pub lights: Vec<Light>,
    /// Sampling settings.
    pub render: RenderSettings,
}

impl SceneFile {
    /// Parse a scene file from JSON text (no range checks yet).
    pub fn from_json_str(text: &str) -> Result<Self, SceneError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let file: SceneFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let (path, message) = tagged::flatten_error(e);
            SceneError::Invalid { path, message }
        })?;
        Ok(file)
    }

    /// Check every range and build the runtime scene.
    pub fn validate(&self) -> Result<Scene, SceneError> {
        validate::validate(self)
    }

    /// Pretty JSON text of this file.
    #[must_use]
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("scene files always serialize")
    }
}

impl Scene {
    /// Parse and validate JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, SceneError> {
        SceneFile::from_json_str(text)?.validate()
    }

    /// Read, parse and validate a JSON file.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_json_str(&text)
    }
}

/// The example scene from the renderer issue, verbatim: `camsim scene --example` prints it.
pub const EXAMPLE_SCENE_JSON: &str = include_str!("../../data/scenes/example.json");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn example_parses_and_validates() {
        let s = Scene::from_json_str(EXAMPLE_SCENE_JSON).unwrap();
        assert_eq!(s.camera.width_px, 320);
        assert_eq!(s.objects.len(), 3);
        assert!((s.camera.lens.aperture_diameter_m() - 0.025).abs() < 1e-15);
    }

    #[test]
    fn scene_file_round_trips_through_json() {
        let f = SceneFile::from_json_str(EXAMPLE_SCENE_JSON).unwrap();
        let again = SceneFile::from_json_str(&f.to_json_string()).unwrap();
        assert_eq!(f, again);
    }
}
