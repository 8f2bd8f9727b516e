//! Scene description: the JSON file format and the validated runtime scene.
//!
//! # Public types (stable: the oracle and the exporters build on them)
//! - [`SceneFile`] and its parts ([`CameraSpec`], [`ApertureSpec`](crate::sampling::aperture::ApertureSpec), [`ShutterSpec`],
//!   [`ObjectSpec`] with its [`ObjectShapeSpec`], [`TextureSpec`], [`SdfSpec`], [`LightSpec`],
//!   [`RenderSpec`]): serde types that mirror the JSON exactly, names and all
//!   (`docs/scene-format.md` lists every field with unit, default and range). Serialize a
//!   `SceneFile` to write a scene file; it carries its format [`SCENE_FORMAT_VERSION`].
//! - [`Scene`]: the validated scene, SI units, f64 (`camera: CameraDesc`, `background`, `objects:
//!   Vec<Object>`, `lights: Vec<Light>`, `render: RenderSettings`). Build it with
//!   [`Scene::from_json_str`], [`Scene::load`] or [`SceneFile::validate`]; its fields are public
//!   for reading. Constructing one by hand skips the range checks, but its camera's parts
//!   (`ThinLens`, `Aperture`, `CameraFrame`, `Shutter`) are validated types.
//! - [`SceneError`]: every error names the JSON path of the problem, e.g.
//!   `camera.focus_distance_m: must exceed focal length 0.05 m, got 0.01` or
//!   `objects[2].radius_m: must be > 0, got -1`.
//!
//! # Units in names
//! In the file every length, position and time carries its unit suffix (`radius_m`,
//! `center_m`, `resolution_px`, `open_s`, `rotation_deg`, `velocity_m_per_s`). Unsuffixed names are
//! dimensionless (`f_number`, `squeeze`, `roundness`, `blades`, `spp`), directions of any length
//! (`up`, `normal`, `direction`), or radiometric RGB triples whose one unit each is documented
//! (`emission`/`radiance` W·sr⁻¹·m⁻², `intensity` W·sr⁻¹, `irradiance` W·m⁻²). The runtime types
//! ([`Shape`], [`Light`], [`Sdf`]) are SI throughout: every length is metres.
//!
//! # Conventions
//! - World: right-handed, metres. Camera pose `position_m`, `look_at_m`, `up`; image right =
//!   normalize(forward × up), rows top to bottom (so with the default pose world +x is on the
//!   image's left, as in Mitsuba 3). See [`crate::camera::CameraFrame`].
//! - Colours are linear RGB; emission is radiance, one-sided (front = the normal's side).
//! - Time: seconds on the shutter's clock; an object at time t is at `center + velocity·t`.

mod real_lens;
mod spec;
mod upgrade;
mod validate;
mod vignetting;

pub(crate) use crate::camera::CameraDesc;
pub(crate) use spec::SamplerKind;
pub use spec::{
    CameraSpec, CheckerboardSpec, LensSystemSpec, LightSpec, ObjectShapeSpec, ObjectSpec,
    RENAMED_IN_FORMAT_2, RenderSpec, RgbSpec, RollingSpec, SCENE_FORMAT_VERSION, SceneFile,
    SdfSpec, ShutterCurveSpec, ShutterSpec, TextureSpec, Vec3Spec,
};
pub use upgrade::upgrade_from_format_1;
pub(crate) use validate::MAX_SPP;

use glam::DVec3;
use std::path::Path;
use thiserror::Error;

/// Why a scene could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SceneError {
    /// A field is missing, mistyped, unknown, or out of range. `path` is the JSON path
    /// (`objects[2].radius_m`), empty for the whole document.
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

impl Shape {
    /// The scene file's `"type"` name (`sphere`, `rectangle`, ...).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Rectangle { .. } => "rectangle",
            Shape::Disk { .. } => "disk",
            Shape::Plane { .. } => "plane",
            Shape::Box { .. } => "box",
            Shape::Sdf(_) => "sdf",
        }
    }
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
            // A file that declares another format is told so, not just its first unknown name.
            if let Some(Err(version_error)) = declared_version(text).map(validate::version) {
                return version_error;
            }
            let (path, message) = crate::tagged::flatten_error(e);
            SceneError::Invalid {
                message: renamed_field_hint(&message).unwrap_or(message),
                path,
            }
        })?;
        Ok(file)
    }

    /// Check every range and build the runtime scene.
    pub fn validate(&self) -> Result<Scene, SceneError> {
        validate::validate(self, None)
    }

    /// [`SceneFile::validate`], with relative file references (`camera.lens_system`) resolved
    /// against `dir` (the scene file's folder) rather than the working directory.
    pub fn validate_in(&self, dir: Option<&Path>) -> Result<Scene, SceneError> {
        validate::validate(self, dir)
    }

    /// Pretty JSON text of this file.
    #[must_use]
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("scene files always serialize")
    }
}

/// The top-level `"version"` of a JSON object, if the text is one and has an integer there.
fn declared_version(text: &str) -> Option<u64> {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()?
        .get("version")?
        .as_u64()
}

/// For serde's "unknown field `radius`, ..." on a name that scene format 2 renamed: the message
/// naming the new name.
fn renamed_field_hint(message: &str) -> Option<String> {
    let field = message.strip_prefix("unknown field `")?.split_once('`')?.0;
    let (_, new) = RENAMED_IN_FORMAT_2.iter().find(|(old, _)| *old == field)?;
    Some(format!(
        "unknown field `{field}`: scene format {SCENE_FORMAT_VERSION} renamed it `{new}`; \
         `camsim scene --upgrade FILE` rewrites a format 1 file (docs/scene-format.md, \
         \"Format versions\")"
    ))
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
        SceneFile::from_json_str(&text)?.validate_in(path.parent())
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
    fn every_aperture_shape_is_a_scene_aperture() {
        let with = |aperture: &str| {
            let mut v: serde_json::Value = serde_json::from_str(EXAMPLE_SCENE_JSON).unwrap();
            v["camera"]["aperture"] = serde_json::from_str(aperture).unwrap();
            Scene::from_json_str(&v.to_string())
        };
        for ok in [
            r#"{"shape": "rounded", "blades": 9, "roundness": 0.4, "squeeze": 1.3}"#,
            r#"{"shape": "convex", "vertices": [[1, 0], [0, 1], [-1, -0.5]]}"#,
            r#"{"shape": "polygon", "blades": 1024}"#,
        ] {
            let s = with(ok).unwrap();
            assert_eq!(
                s.camera.aperture.spec(),
                &serde_json::from_str::<crate::sampling::aperture::ApertureSpec>(ok).unwrap()
            );
            // The validated aperture is the camera's: nothing is rebuilt.
            let cam = crate::camera::Camera::new(&s.camera);
            assert_eq!(cam.aperture(), &s.camera.aperture);
        }
        for (bad, path) in [
            (
                r#"{"shape": "polygon", "blades": 1025}"#,
                "camera.aperture.blades",
            ),
            (
                r#"{"shape": "rounded", "blades": 5, "roundness": 2}"#,
                "camera.aperture.roundness",
            ),
            (
                r#"{"shape": "convex", "vertices": [[1, 0], [0, 1], [0.1, 0.1], [0, -1]]}"#,
                "camera.aperture.vertices[2]",
            ),
            (
                r#"{"shape": "circle", "squeeze": 0}"#,
                "camera.aperture.squeeze",
            ),
        ] {
            let e = with(bad).unwrap_err();
            assert_eq!(e.path(), path, "{e}");
        }
    }

    #[test]
    fn degenerate_poses_are_refused_at_their_field() {
        let with = |field: &str, value: serde_json::Value| {
            let mut v: serde_json::Value = serde_json::from_str(EXAMPLE_SCENE_JSON).unwrap();
            v["camera"][field] = value;
            Scene::from_json_str(&v.to_string()).unwrap_err()
        };
        let pos = serde_json::from_str::<serde_json::Value>(EXAMPLE_SCENE_JSON).unwrap()["camera"]
            ["position_m"]
            .clone();
        assert!(pos.is_array());
        let e = with("look_at_m", pos);
        assert_eq!(e.path(), "camera.look_at_m", "{e}");
        assert!(e.to_string().contains("must differ"), "{e}");
        let e = with("up", serde_json::json!([0, 0, 0]));
        assert_eq!(e.path(), "camera.up", "{e}");
        let e = with("up", serde_json::json!([0, 0, 2]));
        assert_eq!(e.path(), "camera.up", "{e}");
        assert!(e.to_string().contains("parallel"), "{e}");
    }

    #[test]
    fn scene_file_round_trips_through_json() {
        let f = SceneFile::from_json_str(EXAMPLE_SCENE_JSON).unwrap();
        let again = SceneFile::from_json_str(&f.to_json_string()).unwrap();
        assert_eq!(f, again);
    }
}
