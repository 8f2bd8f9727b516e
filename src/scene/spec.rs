//! The scene file as written: serde types that mirror the JSON field by field.
//!
//! Every field's unit, default and valid range is in `docs/scene-format.md`. These types accept
//! anything well-typed; [`SceneFile::validate`](super::SceneFile::validate) checks ranges and
//! builds the runtime [`Scene`](super::Scene).

use crate::optics::{FocusSurface, Framing};
use crate::tagged::{self, internally_tagged};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub(crate) use crate::image::SamplerKind;
/// Aperture outline and squeeze: the sampling module's
/// [`ApertureSpec`](crate::sampling::aperture::ApertureSpec) (`circle`, `polygon`, `rounded`,
/// `convex`; see `docs/scene-format.md`).
pub(crate) use crate::sampling::aperture::ApertureSpec;

/// A colour or radiance triple, linear RGB (Rec. 709 primaries), one value per channel.
pub type RgbSpec = [f64; 3];
/// A point or vector in world space, metres (or m/s for velocities).
pub type Vec3Spec = [f64; 3];

/// The scene format version this camsim reads and writes.
///
/// Format 2 (this one) gave every length and position its unit suffix; format 1 files are refused
/// with the new name of each renamed field ([`RENAMED_IN_FORMAT_2`]).
pub const SCENE_FORMAT_VERSION: u32 = 2;

/// Fields renamed by scene format 2, `(format 1 name, format 2 name)`, wherever they occur (camera,
/// objects, SDF nodes, lights).
pub const RENAMED_IN_FORMAT_2: [(&str, &str); 9] = [
    ("resolution", "resolution_px"),
    ("position", "position_m"),
    ("look_at", "look_at_m"),
    ("center", "center_m"),
    ("radius", "radius_m"),
    ("u", "u_m"),
    ("v", "v_m"),
    ("half_extents", "half_extents_m"),
    ("point", "point_m"),
];

fn current_version() -> u32 {
    SCENE_FORMAT_VERSION
}

/// The whole scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Scene format version; default (and the only one read) [`SCENE_FORMAT_VERSION`].
    #[serde(default = "current_version")]
    pub version: u32,
    /// The camera (required).
    pub camera: CameraSpec,
    /// Radiance of rays that hit nothing, linear RGB, W·sr⁻¹·m⁻²; default `[0, 0, 0]`; each ≥ 0.
    #[serde(default)]
    pub background: RgbSpec,
    /// Scene objects; default empty.
    #[serde(default)]
    pub objects: Vec<ObjectSpec>,
    /// Lights for diffuse (albedo) surfaces, direct lighting only; default empty.
    #[serde(default)]
    pub lights: Vec<LightSpec>,
    /// Sampling settings; default `{spp: 16, seed: 0, sampler: "independent"}`.
    #[serde(default)]
    pub render: RenderSpec,
}

/// The camera: sensor, thin lens, aperture, shutter and pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// `[width, height]`, pixels, each in `1..=16384`. Pixels are square.
    pub resolution_px: [u32; 2],
    /// Sensor width, millimetres, > 0. The height is `sensor_width_mm · height_px / width_px`.
    pub sensor_width_mm: f64,
    /// Focal length `f`, millimetres, > 0.
    pub focal_length_mm: f64,
    /// f-number `N` (> 0); aperture diameter `A = f / N`. Give this or `aperture_diameter_mm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_number: Option<f64>,
    /// Entrance-pupil diameter, millimetres, > 0. Give this or `f_number`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aperture_diameter_mm: Option<f64>,
    /// Distance of the plane in focus from the lens, along the axis, metres, > focal length.
    pub focus_distance_m: f64,
    /// Where the sensor sits; default `physical` (at the image distance v).
    #[serde(default)]
    pub framing: Framing,
    /// Which surface is in focus; default `plane`.
    #[serde(default)]
    pub focus_surface: FocusSurface,
    /// Aperture outline and squeeze; default `{"shape": "circle", "squeeze": 1}`.
    #[serde(default)]
    pub aperture: ApertureSpec,
    /// Shutter; default none: an instantaneous exposure at t = 0 s (no motion blur).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shutter: Option<ShutterSpec>,
    /// Lens centre, world metres; default `[0, 0, 0]`.
    #[serde(default)]
    pub position_m: Vec3Spec,
    /// A point on the optical axis in front of the lens, world metres; default `[0, 0, 1]`.
    #[serde(default = "default_look_at")]
    pub look_at_m: Vec3Spec,
    /// Up hint, a world direction (any length); default `[0, 1, 0]`; must not be parallel to the
    /// view direction.
    #[serde(default = "default_up")]
    pub up: Vec3Spec,
    /// Vignetting: `true` weights each ray by cos⁴ of its chief ray's angle to the axis; an object
    /// gives the natural weighting (`none`, `cos4`, `exact`) and lens-barrel rims; default `false`.
    /// `docs/scene-format.md`, "Vignetting".
    #[serde(default)]
    pub vignetting: crate::optics::VignettingSpec,
    /// Lens distortion of the film mapping (OpenCV's Brown–Conrady or fisheye); absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distortion: Option<crate::optics::DistortionSpec>,
    /// Chromatic aberration (per-channel focal length and magnification); absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chromatic: Option<crate::optics::ChromaticSpec>,
    /// A real lens system instead of the thin lens: a pbrt-v4 lens file's path (relative to the
    /// scene file's folder) or its rows inline; absent (the default) = the thin lens.
    /// `docs/scene-format.md`, "Real lens systems".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lens_system: Option<LensSystemSpec>,
    /// With `lens_system`: trace each channel at its own wavelength through glass dispersion;
    /// absent (the default) = every channel at the rows' `eta`. `docs/scene-format.md`, "Real
    /// lens systems".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lens_dispersion: Option<crate::optics::lens_system::LensDispersionSpec>,
}

/// `camera.lens_system`: where the prescription comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LensSystemSpec {
    /// A pbrt-v4 lens file, relative to the scene file's folder (or absolute).
    File(String),
    /// Rows `[radius_mm, thickness_mm, eta, aperture_diameter_mm]`, object side first.
    Rows(Vec<[f64; 4]>),
}

fn default_look_at() -> Vec3Spec {
    [0.0, 0.0, 1.0]
}
fn default_up() -> Vec3Spec {
    [0.0, 1.0, 0.0]
}

/// Shutter: open interval and time density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShutterSpec {
    /// Opening time, seconds, finite.
    pub open_s: f64,
    /// Closing time, seconds, > `open_s`.
    pub close_s: f64,
    /// Time density over the open interval; default `{"type": "box"}`.
    #[serde(default)]
    pub curve: ShutterCurveSpec,
    /// A rolling shutter; absent = a global shutter (every row exposed over `[open_s, close_s]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling: Option<RollingSpec>,
}

/// A rolling shutter: image row `r` (0 = top) is exposed over `[open_s + δ, close_s + δ]` with
/// `δ = readout_s·k/(rows − 1)`, `k = r` top to bottom or `rows − 1 − r` bottom to top
/// ([`RollingShutter`](crate::sampling::shutter::RollingShutter)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollingSpec {
    /// Readout time, seconds, finite and ≥ 0: the first row's start to the last row's start.
    pub readout_s: f64,
    /// Which row is exposed first; default `"top_to_bottom"`.
    #[serde(default)]
    pub direction: crate::sampling::shutter::ReadoutDirection,
}

/// Shutter time density, JSON-tagged by `"type"`: the sampling module's
/// [`ShutterCurve`](crate::sampling::shutter::ShutterCurve) (`box`, `triangle`, `trapezoid`,
/// `tabulated`; see `docs/scene-format.md`).
pub type ShutterCurveSpec = crate::sampling::shutter::ShutterCurve;

/// A texture: a constant linear-RGB triple `[r, g, b]` or `{"checkerboard": {...}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "an RGB array [r, g, b] or {\"checkerboard\": {\"color0\", \"color1\", \"size_m\"}}"
)]
pub enum TextureSpec {
    /// The same value everywhere.
    Constant(RgbSpec),
    /// A checkerboard (see [`CheckerboardSpec`]).
    Checkerboard {
        /// The pattern.
        checkerboard: CheckerboardSpec,
    },
}

/// A checkerboard: cell `(i, j) = (floor(s/size_m), floor(t/size_m))`, `color0` where `i + j` is even.
///
/// On a rectangle `s, t` are coordinates along `u/|u|`, `v/|v|` from the centre. Other shapes use
/// the parameterisation given in `docs/scene-format.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckerboardSpec {
    /// Colour of even cells.
    pub color0: RgbSpec,
    /// Colour of odd cells.
    pub color1: RgbSpec,
    /// Cell edge length, metres, > 0.
    pub size_m: f64,
}

/// A scene object: its geometry, tagged by `"type"`, and the material fields every type takes, in
/// one JSON object: `{"type": "sphere", "center_m": [0, 0, 3], "radius_m": 0.5, "emission": [1, 1, 1]}`.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// The geometry (the `"type"` and its fields).
    pub shape: ObjectShapeSpec,
    /// Emitted radiance, one-sided, linear RGB, W·sr⁻¹·m⁻², each ≥ 0; default black.
    pub emission: Option<TextureSpec>,
    /// Diffuse reflectance, each in `[0, 1]`, lit by `lights`; default none (black).
    pub albedo: Option<TextureSpec>,
    /// Velocity, m/s: the object at time t is moved by `velocity·t`; default zero.
    pub velocity_m_per_s: Option<Vec3Spec>,
}

/// JSON keys of [`ObjectSpec`]'s material fields, beside the geometry's.
const MATERIAL_KEYS: [&str; 3] = ["emission", "albedo", "velocity_m_per_s"];

impl Serialize for ObjectSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error;
        let mut value = serde_json::to_value(&self.shape).map_err(S::Error::custom)?;
        let material = [
            self.emission.as_ref().map(serde_json::to_value),
            self.albedo.as_ref().map(serde_json::to_value),
            self.velocity_m_per_s.as_ref().map(serde_json::to_value),
        ];
        if let Some(obj) = value.as_object_mut() {
            for (key, v) in MATERIAL_KEYS.into_iter().zip(material) {
                if let Some(v) = v {
                    obj.insert(key.to_owned(), v.map_err(S::Error::custom)?);
                }
            }
        }
        value.serialize(s)
    }
}

impl<'de> Deserialize<'de> for ObjectSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let value = serde_json::Value::deserialize(d)?;
        let mut obj = tagged::into_object(value, "an object with a \"type\" field")?;
        let [emission, albedo, velocity] = MATERIAL_KEYS;
        Ok(Self {
            emission: tagged::take_field(&mut obj, emission)?,
            albedo: tagged::take_field(&mut obj, albedo)?,
            velocity_m_per_s: tagged::take_field(&mut obj, velocity)?,
            shape: tagged::from_value(serde_json::Value::Object(obj))?,
        })
    }
}

/// An object's geometry at t = 0, JSON-tagged by `"type"` (world metres).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectShapeSpec {
    /// An analytic sphere, emitting outward.
    Sphere {
        /// Centre, world metres.
        center_m: Vec3Spec,
        /// Radius, metres, > 0.
        radius_m: f64,
    },
    /// A parallelogram `center_m ± u_m ± v_m` (a rectangle when u ⟂ v), normal `normalize(u × v)`.
    Rectangle {
        /// Centre, world metres.
        center_m: Vec3Spec,
        /// Half-extent vector along the first edge, metres, non-zero.
        u_m: Vec3Spec,
        /// Half-extent vector along the second edge, metres, non-zero, not parallel to `u_m`.
        v_m: Vec3Spec,
    },
    /// A flat disk with a given normal.
    Disk {
        /// Centre, world metres.
        center_m: Vec3Spec,
        /// Normal (emitting side), non-zero; normalised on load.
        normal: Vec3Spec,
        /// Radius, metres, > 0.
        radius_m: f64,
    },
    /// An infinite plane through `point_m` with a given normal.
    Plane {
        /// A point on the plane, world metres.
        point_m: Vec3Spec,
        /// Normal (front side), non-zero; normalised on load.
        normal: Vec3Spec,
    },
    /// An axis-aligned box, outward normals.
    Box {
        /// Centre, world metres.
        center_m: Vec3Spec,
        /// Half-extents along x, y, z, metres, each > 0.
        half_extents_m: Vec3Spec,
    },
    /// A signed-distance shape rendered by sphere tracing.
    Sdf {
        /// The distance-field tree.
        sdf: SdfSpec,
    },
}

internally_tagged!(ObjectShapeSpec, "type");

/// A signed-distance-field node, JSON-tagged by `"type"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum SdfSpec {
    /// `|p − center_m| − radius_m`.
    Sphere {
        /// Centre, metres.
        center_m: Vec3Spec,
        /// Radius, metres, > 0.
        radius_m: f64,
    },
    /// Exact distance to an axis-aligned box.
    Box {
        /// Centre, metres.
        center_m: Vec3Spec,
        /// Half-extents, metres, each > 0.
        half_extents_m: Vec3Spec,
    },
    /// Polynomial smooth minimum (Quílez) of the children's distances.
    SmoothUnion {
        /// Blend radius `k`, metres, ≥ 0 (0 = hard union).
        blend_m: f64,
        /// At least one child.
        children: Vec<SdfSpec>,
    },
}

internally_tagged!(SdfSpec, "type");

/// A light for albedo surfaces, JSON-tagged by `"type"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum LightSpec {
    /// An isotropic point light.
    Point {
        /// Position, world metres.
        position_m: Vec3Spec,
        /// Radiant intensity, W·sr⁻¹ per channel, ≥ 0.
        intensity: RgbSpec,
    },
    /// A distant light.
    Directional {
        /// Direction the light travels (from the light toward the scene), non-zero.
        direction: Vec3Spec,
        /// Irradiance on a surface facing the light, W·m⁻² per channel, ≥ 0.
        irradiance: RgbSpec,
    },
    /// A one-sided rectangular area light `center_m ± u_m ± v_m`, emitting along `normalize(u × v)`;
    /// also visible to camera rays.
    Rectangle {
        /// Centre, world metres.
        center_m: Vec3Spec,
        /// Half-extent vector, metres.
        u_m: Vec3Spec,
        /// Half-extent vector, metres, not parallel to `u_m`.
        v_m: Vec3Spec,
        /// Emitted radiance, W·sr⁻¹·m⁻² per channel, ≥ 0.
        radiance: RgbSpec,
    },
}

internally_tagged!(LightSpec, "type");

/// Sampling settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSpec {
    /// Samples per pixel, `1..=1_048_576`; default 16.
    #[serde(default = "default_spp")]
    pub spp: u32,
    /// Seed of every random stream, any u64; default 0.
    #[serde(default)]
    pub seed: u64,
    /// Sample generator; default `independent`.
    #[serde(default)]
    pub sampler: SamplerKind,
}

fn default_spp() -> u32 {
    16
}

impl Default for RenderSpec {
    fn default() -> Self {
        Self {
            spp: default_spp(),
            seed: 0,
            sampler: SamplerKind::default(),
        }
    }
}
