//! The scene file as written: serde types that mirror the JSON field by field.
//!
//! Every field's unit, default and valid range is in `docs/scene-format.md`. These types accept
//! anything well-typed; [`SceneFile::validate`](super::SceneFile::validate) checks ranges and
//! builds the runtime [`Scene`](super::Scene).

use super::tagged::{take_tag, unknown_tag, variant};
use crate::optics::{FocusSurface, Framing};
use serde::{Deserialize, Deserializer, Serialize};

/// A colour or radiance triple, linear RGB (Rec. 709 primaries), one value per channel.
pub type RgbSpec = [f64; 3];
/// A point or vector in world space, metres (or m/s for velocities).
pub type Vec3Spec = [f64; 3];

/// The whole scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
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
    /// `[width_px, height_px]`, each in `1..=16384`. Pixels are square.
    pub resolution: [u32; 2],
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
    /// Aperture shape; default `{"shape": "circle"}`.
    #[serde(default)]
    pub aperture: ApertureSpec,
    /// Shutter; default none: an instantaneous exposure at t = 0 s (no motion blur).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shutter: Option<ShutterSpec>,
    /// Lens centre, world metres; default `[0, 0, 0]`.
    #[serde(default)]
    pub position: Vec3Spec,
    /// A point on the optical axis in front of the lens, world metres; default `[0, 0, 1]`.
    #[serde(default = "default_look_at")]
    pub look_at: Vec3Spec,
    /// Up hint, world; default `[0, 1, 0]`; must not be parallel to the view direction.
    #[serde(default = "default_up")]
    pub up: Vec3Spec,
    /// Natural vignetting: weight each ray by cos⁴ of its angle to the axis; default `false`.
    #[serde(default)]
    pub vignetting: bool,
}

fn default_look_at() -> Vec3Spec {
    [0.0, 0.0, 1.0]
}
fn default_up() -> Vec3Spec {
    [0.0, 1.0, 0.0]
}

/// Aperture shape, JSON-tagged by `"shape"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum ApertureSpec {
    /// A round aperture.
    Circle {
        /// Anamorphic squeeze, > 0, default 1 (see `docs/scene-format.md`).
        #[serde(default = "one")]
        squeeze: f64,
    },
    /// A regular polygon (iris blades).
    Polygon {
        /// Number of blades (vertices), `3..=64`.
        blades: u32,
        /// Rotation of vertex 0 from lens-plane +x toward +y, degrees, finite; default 0.
        #[serde(default)]
        rotation_deg: f64,
        /// Anamorphic squeeze, > 0, default 1.
        #[serde(default = "one")]
        squeeze: f64,
    },
}

fn one() -> f64 {
    1.0
}

impl Default for ApertureSpec {
    fn default() -> Self {
        ApertureSpec::Circle { squeeze: 1.0 }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleBody {
    #[serde(default = "one")]
    squeeze: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PolygonBody {
    blades: u32,
    #[serde(default)]
    rotation_deg: f64,
    #[serde(default = "one")]
    squeeze: f64,
}

impl<'de> Deserialize<'de> for ApertureSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (shape, body) = take_tag(serde_json::Value::deserialize(d)?, "shape")?;
        match shape.as_str() {
            "circle" => {
                let b: CircleBody = variant(body)?;
                Ok(ApertureSpec::Circle { squeeze: b.squeeze })
            }
            "polygon" => {
                let b: PolygonBody = variant(body)?;
                Ok(ApertureSpec::Polygon {
                    blades: b.blades,
                    rotation_deg: b.rotation_deg,
                    squeeze: b.squeeze,
                })
            }
            other => Err(unknown_tag("shape", other, &["circle", "polygon"])),
        }
    }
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

/// A scene object, JSON-tagged by `"type"`. Every variant also takes `emission`, `albedo` and `velocity_m_per_s`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ObjectSpec {
    /// An analytic sphere, emitting outward.
    Sphere(SphereSpec),
    /// A parallelogram `center ± u ± v` (a rectangle when u ⟂ v), normal `normalize(u × v)`.
    Rectangle(RectangleSpec),
    /// A flat disk with a given normal.
    Disk(DiskSpec),
    /// An infinite plane through `point` with a given normal.
    Plane(PlaneSpec),
    /// An axis-aligned box, outward normals.
    Box(BoxSpec),
    /// A signed-distance shape rendered by sphere tracing.
    Sdf(SdfObjectSpec),
}

/// `{"type": "sphere", "center", "radius", ...material}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// Centre at t = 0, world metres.
    pub center: Vec3Spec,
    /// Radius, metres, > 0.
    pub radius: f64,
    /// Emitted radiance, one-sided, linear RGB, ≥ 0; default black.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<TextureSpec>,
    /// Diffuse reflectance in `[0, 1]`, lit by `lights`; default none (black).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub albedo: Option<TextureSpec>,
    /// Velocity, m/s: position at time t is `center + velocity·t`; default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_m_per_s: Option<Vec3Spec>,
}

/// `{"type": "rectangle", "center", "u", "v", ...material}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleSpec {
    /// Centre at t = 0, world metres.
    pub center: Vec3Spec,
    /// Half-extent vector along the first edge, metres, non-zero.
    pub u: Vec3Spec,
    /// Half-extent vector along the second edge, metres, non-zero, not parallel to `u`.
    pub v: Vec3Spec,
    /// Emitted radiance, one-sided, linear RGB, ≥ 0; default black.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<TextureSpec>,
    /// Diffuse reflectance in `[0, 1]`, lit by `lights`; default none (black).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub albedo: Option<TextureSpec>,
    /// Velocity, m/s: position at time t is `center + velocity·t`; default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_m_per_s: Option<Vec3Spec>,
}

/// `{"type": "disk", "center", "normal", "radius", ...material}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiskSpec {
    /// Centre at t = 0, world metres.
    pub center: Vec3Spec,
    /// Normal (emitting side), non-zero; normalised on load.
    pub normal: Vec3Spec,
    /// Radius, metres, > 0.
    pub radius: f64,
    /// Emitted radiance, one-sided, linear RGB, ≥ 0; default black.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<TextureSpec>,
    /// Diffuse reflectance in `[0, 1]`, lit by `lights`; default none (black).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub albedo: Option<TextureSpec>,
    /// Velocity, m/s: position at time t is `center + velocity·t`; default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_m_per_s: Option<Vec3Spec>,
}

/// `{"type": "plane", "point", "normal", ...material}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    /// A point on the plane at t = 0, world metres.
    pub point: Vec3Spec,
    /// Normal (front side), non-zero; normalised on load.
    pub normal: Vec3Spec,
    /// Emitted radiance, one-sided, linear RGB, ≥ 0; default black.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<TextureSpec>,
    /// Diffuse reflectance in `[0, 1]`, lit by `lights`; default none (black).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub albedo: Option<TextureSpec>,
    /// Velocity, m/s: position at time t is `center + velocity·t`; default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_m_per_s: Option<Vec3Spec>,
}

/// `{"type": "box", "center", "half_extents", ...material}`: axis-aligned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Centre at t = 0, world metres.
    pub center: Vec3Spec,
    /// Half-extents along x, y, z, metres, each > 0.
    pub half_extents: Vec3Spec,
    /// Emitted radiance, one-sided, linear RGB, ≥ 0; default black.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<TextureSpec>,
    /// Diffuse reflectance in `[0, 1]`, lit by `lights`; default none (black).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub albedo: Option<TextureSpec>,
    /// Velocity, m/s: position at time t is `center + velocity·t`; default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_m_per_s: Option<Vec3Spec>,
}

/// `{"type": "sdf", "sdf": {...}, ...material}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SdfObjectSpec {
    /// The distance-field tree.
    pub sdf: SdfSpec,
    /// Emitted radiance, one-sided, linear RGB, ≥ 0; default black.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<TextureSpec>,
    /// Diffuse reflectance in `[0, 1]`, lit by `lights`; default none (black).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub albedo: Option<TextureSpec>,
    /// Velocity, m/s: position at time t is `center + velocity·t`; default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_m_per_s: Option<Vec3Spec>,
}

/// A signed-distance-field node, JSON-tagged by `"type"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum SdfSpec {
    /// `|p − center| − radius`.
    Sphere {
        /// Centre, metres.
        center: Vec3Spec,
        /// Radius, metres, > 0.
        radius: f64,
    },
    /// Exact distance to an axis-aligned box.
    Box {
        /// Centre, metres.
        center: Vec3Spec,
        /// Half-extents, metres, each > 0.
        half_extents: Vec3Spec,
    },
    /// Polynomial smooth minimum (Quílez) of the children's distances.
    SmoothUnion {
        /// Blend radius `k`, metres, ≥ 0 (0 = hard union).
        blend_m: f64,
        /// At least one child.
        children: Vec<SdfSpec>,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SdfSphereBody {
    center: Vec3Spec,
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SdfBoxBody {
    center: Vec3Spec,
    half_extents: Vec3Spec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SdfUnionBody {
    blend_m: f64,
    children: Vec<SdfSpec>,
}

impl<'de> Deserialize<'de> for SdfSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, body) = take_tag(serde_json::Value::deserialize(d)?, "type")?;
        match kind.as_str() {
            "sphere" => {
                let b: SdfSphereBody = variant(body)?;
                Ok(SdfSpec::Sphere {
                    center: b.center,
                    radius: b.radius,
                })
            }
            "box" => {
                let b: SdfBoxBody = variant(body)?;
                Ok(SdfSpec::Box {
                    center: b.center,
                    half_extents: b.half_extents,
                })
            }
            "smooth_union" => {
                let b: SdfUnionBody = variant(body)?;
                Ok(SdfSpec::SmoothUnion {
                    blend_m: b.blend_m,
                    children: b.children,
                })
            }
            other => Err(unknown_tag(
                "type",
                other,
                &["sphere", "box", "smooth_union"],
            )),
        }
    }
}

impl<'de> Deserialize<'de> for ObjectSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, body) = take_tag(serde_json::Value::deserialize(d)?, "type")?;
        Ok(match kind.as_str() {
            "sphere" => ObjectSpec::Sphere(variant(body)?),
            "rectangle" => ObjectSpec::Rectangle(variant(body)?),
            "disk" => ObjectSpec::Disk(variant(body)?),
            "plane" => ObjectSpec::Plane(variant(body)?),
            "box" => ObjectSpec::Box(variant(body)?),
            "sdf" => ObjectSpec::Sdf(variant(body)?),
            other => {
                return Err(unknown_tag(
                    "type",
                    other,
                    &["sphere", "rectangle", "disk", "plane", "box", "sdf"],
                ));
            }
        })
    }
}

/// A light for albedo surfaces, JSON-tagged by `"type"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum LightSpec {
    /// An isotropic point light.
    Point {
        /// Position, world metres.
        position: Vec3Spec,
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
    /// A one-sided rectangular area light `center ± u ± v`, emitting along `normalize(u × v)`;
    /// also visible to camera rays.
    Rectangle {
        /// Centre, world metres.
        center: Vec3Spec,
        /// Half-extent vector, metres.
        u: Vec3Spec,
        /// Half-extent vector, metres, not parallel to `u`.
        v: Vec3Spec,
        /// Emitted radiance, W·sr⁻¹·m⁻² per channel, ≥ 0.
        radiance: RgbSpec,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointLightBody {
    position: Vec3Spec,
    intensity: RgbSpec,
}
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DirectionalLightBody {
    direction: Vec3Spec,
    irradiance: RgbSpec,
}
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RectLightBody {
    center: Vec3Spec,
    u: Vec3Spec,
    v: Vec3Spec,
    radiance: RgbSpec,
}

impl<'de> Deserialize<'de> for LightSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, body) = take_tag(serde_json::Value::deserialize(d)?, "type")?;
        match kind.as_str() {
            "point" => {
                let b: PointLightBody = variant(body)?;
                Ok(LightSpec::Point {
                    position: b.position,
                    intensity: b.intensity,
                })
            }
            "directional" => {
                let b: DirectionalLightBody = variant(body)?;
                Ok(LightSpec::Directional {
                    direction: b.direction,
                    irradiance: b.irradiance,
                })
            }
            "rectangle" => {
                let b: RectLightBody = variant(body)?;
                Ok(LightSpec::Rectangle {
                    center: b.center,
                    u: b.u,
                    v: b.v,
                    radiance: b.radiance,
                })
            }
            other => Err(unknown_tag(
                "type",
                other,
                &["point", "directional", "rectangle"],
            )),
        }
    }
}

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

/// Which sample generator feeds the film, lens and time dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SamplerKind {
    /// Independent uniform numbers from a counter-based hash of (seed, pixel, sample, dimension).
    #[default]
    Independent,
    /// Jittered strata: each 2-D pair (film, lens) is stratified on a √spp × √spp grid (rounded
    /// down, remainder independent), strata shuffled independently per pair.
    Stratified,
    /// Owen-scrambled Sobol (Burley 2020): film × lens as one 4-D point (stratified jointly),
    /// time a separately scrambled van der Corput sequence, each light pair its own seed.
    Sobol,
}

impl SamplerKind {
    /// The name used in files and the CLI.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Independent => "independent",
            SamplerKind::Stratified => "stratified",
            SamplerKind::Sobol => "sobol",
        }
    }
}
