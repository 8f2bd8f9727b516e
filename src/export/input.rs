//! The exporters' view of a validated [`crate::scene::Scene`] (parsed and range-checked by the
//! scene module, so files are accepted or rejected exactly as `camsim render` does).
//!
//! Anything another renderer cannot express is an [`ExportError`] naming the JSON path; nothing is
//! approximated silently.

use super::ExportError;
use crate::scene::{self, ApertureDesc, FocusSurface, Scene, Shape, Texture};
use glam::DVec3;

/// Emission of a surface: constant RGB radiance, or a checkerboard of two radiances.
#[derive(Debug, Clone, PartialEq)]
pub enum Emission {
    /// Constant radiance, W·sr⁻¹·m⁻² per channel.
    Rgb([f64; 3]),
    /// Cell (i, j) = (floor(s/size_m), floor(t/size_m)) from the centre; `color0` when i + j is even.
    Checkerboard {
        color0: [f64; 3],
        color1: [f64; 3],
        /// Cell edge, metres (> 0).
        size_m: f64,
    },
}

/// One emitting object.
#[derive(Debug, Clone, PartialEq)]
pub enum Object {
    /// Sphere emitting outward.
    Sphere {
        center: DVec3,
        radius_m: f64,
        emission: Emission,
    },
    /// Parallelogram with corners `center ± u ± v` (half-extent vectors), normal `normalize(u × v)`.
    Rectangle {
        center: DVec3,
        u: DVec3,
        v: DVec3,
        emission: Emission,
    },
    /// Disk of `radius_m` facing `normal` (normalised here).
    Disk {
        center: DVec3,
        normal: DVec3,
        radius_m: f64,
        emission: Emission,
    },
}

/// Aperture shape.
#[derive(Debug, Clone, PartialEq)]
pub enum Aperture {
    Circle,
    /// Regular polygon with `blades` sides rotated by `rotation_deg`, stretched by `squeeze`.
    Polygon {
        blades: u32,
        rotation_deg: f64,
        squeeze: f64,
    },
}

/// Where the sensor sits: see [`crate::optics::Framing`].
pub use crate::optics::Framing;

/// The camera, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// `[width, height]`, pixels (≥ 1).
    pub resolution: [u32; 2],
    /// Sensor width, metres (> 0).
    pub sensor_width_m: f64,
    /// Focal length f, metres (> 0).
    pub focal_length_m: f64,
    /// Aperture (entrance pupil) diameter A, metres (> 0): `f/N` or `aperture_diameter_mm`.
    pub aperture_diameter_m: f64,
    /// Focus distance S1 along the optical axis, metres (> f).
    pub focus_distance_m: f64,
    pub framing: Framing,
    /// `true` for the focal plane (the thin lens), `false` for the shader's focal sphere.
    pub focus_plane: bool,
    pub aperture: Aperture,
    /// Shutter open and close times, seconds.
    pub shutter_open_s: f64,
    pub shutter_close_s: f64,
    /// Camera pose, metres: `position`, `look_at`, `up`.
    pub position: DVec3,
    pub look_at: DVec3,
    pub up: DVec3,
}

/// What the exporters need from a scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportScene {
    pub camera: Camera,
    /// Radiance of rays that hit nothing, RGB.
    pub background: [f64; 3],
    pub objects: Vec<Object>,
    /// `render.spp` and `render.seed`.
    pub spp: u32,
    pub seed: u64,
    /// Indices (into `objects`) and JSON paths of objects with a non-zero `velocity_m_per_s`.
    pub moving: Vec<String>,
}

fn unsupported(path: String, what: &str) -> ExportError {
    ExportError::Unsupported {
        path,
        what: what.to_string(),
    }
}

fn rgb(c: DVec3) -> [f64; 3] {
    c.to_array()
}

fn emission(t: &Texture) -> Emission {
    match *t {
        Texture::Constant(c) => Emission::Rgb(rgb(c)),
        Texture::Checkerboard {
            color0,
            color1,
            size_m,
        } => Emission::Checkerboard {
            color0: rgb(color0),
            color1: rgb(color1),
            size_m,
        },
    }
}

fn object(o: &scene::Object, path: &str) -> Result<Object, ExportError> {
    if o.albedo.is_some() {
        return Err(unsupported(
            format!("{path}.albedo"),
            "a lit albedo surface (the exporters write emission-only scenes)",
        ));
    }
    let emission = emission(&o.emission);
    match o.shape {
        Shape::Sphere { center, radius } => Ok(Object::Sphere {
            center,
            radius_m: radius,
            emission,
        }),
        Shape::Rectangle { center, u, v } => Ok(Object::Rectangle {
            center,
            u,
            v,
            emission,
        }),
        Shape::Disk {
            center,
            normal,
            radius,
        } => Ok(Object::Disk {
            center,
            normal: normal.normalize(),
            radius_m: radius,
            emission,
        }),
        Shape::Plane { .. } | Shape::Box { .. } | Shape::Sdf(_) => Err(unsupported(
            format!("{path}.type"),
            "this object type (exportable: sphere, rectangle, disk)",
        )),
    }
}

fn camera(c: &scene::CameraDesc) -> Result<Camera, ExportError> {
    if c.vignetting {
        return Err(unsupported(
            "camera.vignetting".into(),
            "cos⁴ vignetting (the exported thin-lens cameras weight every ray by 1)",
        ));
    }
    let aperture = match c.aperture {
        ApertureDesc::Circle { squeeze: 1.0 } => Aperture::Circle,
        ApertureDesc::Circle { .. } => {
            return Err(unsupported(
                "camera.aperture.squeeze".into(),
                "a squeezed (elliptical) circular aperture",
            ));
        }
        ApertureDesc::Polygon {
            blades,
            rotation_rad,
            squeeze,
        } => Aperture::Polygon {
            blades,
            rotation_deg: rotation_rad.to_degrees(),
            squeeze,
        },
    };
    let (open_s, close_s) = c
        .shutter
        .as_ref()
        .map_or((0.0, 0.0), |s| (s.open_s(), s.close_s()));
    Ok(Camera {
        resolution: [c.width_px, c.height_px],
        sensor_width_m: c.sensor_width_m,
        focal_length_m: c.lens.focal_length_m(),
        aperture_diameter_m: c.lens.aperture_diameter_m(),
        focus_distance_m: c.lens.focus_distance_m(),
        framing: c.framing,
        focus_plane: c.focus_surface == FocusSurface::Plane,
        aperture,
        shutter_open_s: open_s,
        shutter_close_s: close_s,
        position: c.position,
        look_at: c.look_at,
        up: c.up,
    })
}

impl ExportScene {
    /// The exporters' view of a validated scene.
    pub fn from_scene(s: &Scene) -> Result<Self, ExportError> {
        if !s.lights.is_empty() {
            return Err(unsupported(
                "lights".into(),
                "lights (the exporters write emission-only scenes)",
            ));
        }
        let mut objects = Vec::with_capacity(s.objects.len());
        let mut moving = Vec::new();
        for (i, o) in s.objects.iter().enumerate() {
            let path = format!("objects[{i}]");
            objects.push(object(o, &path)?);
            if o.velocity_m_per_s != DVec3::ZERO {
                moving.push(format!("{path}.velocity_m_per_s"));
            }
        }
        Ok(Self {
            camera: camera(&s.camera)?,
            background: rgb(s.background),
            objects,
            spp: s.render.spp,
            seed: s.render.seed,
            moving,
        })
    }

    /// Parse and validate a scene file's JSON text (the scene module's rules), then convert.
    pub fn from_json_str(text: &str) -> Result<Self, ExportError> {
        let scene = Scene::from_json_str(text).map_err(|e| ExportError::Field {
            path: e.path().to_string(),
            message: match e {
                scene::SceneError::Invalid { message, .. } => message,
                other => other.to_string(),
            },
        })?;
        Self::from_scene(&scene)
    }
}
