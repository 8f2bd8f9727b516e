//! The exporters' view of a validated [`crate::scene::Scene`] (parsed and range-checked by the
//! scene module, so files are accepted or rejected exactly as `camsim render` does).
//!
//! Anything another renderer cannot express is an [`ExportError`] naming the JSON path; nothing is
//! approximated silently.

use super::ExportError;
use crate::optics::FocusSurface;
use crate::sampling::aperture::ShapeSpec;
use crate::scene::{self, CameraDesc, Scene, Shape, Texture};
use glam::DVec3;

/// Emission of a surface: constant RGB radiance, or a checkerboard of two radiances.
#[derive(Debug, Clone, PartialEq)]
pub enum Emission {
    /// Constant radiance, W·sr⁻¹·m⁻² per channel.
    Rgb([f64; 3]),
    /// Cell (i, j) = (floor(s/size_m), floor(t/size_m)) from the centre; `color0` when i + j is even.
    Checkerboard {
        /// Radiance of even cells, W·sr⁻¹·m⁻² per channel.
        color0: [f64; 3],
        /// Radiance of odd cells, W·sr⁻¹·m⁻² per channel.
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
        /// Centre, world metres.
        center: DVec3,
        /// Radius, metres.
        radius_m: f64,
        /// Emitted radiance.
        emission: Emission,
    },
    /// Parallelogram with corners `center ± u ± v` (half-extent vectors), normal `normalize(u × v)`.
    Rectangle {
        /// Centre, world metres.
        center: DVec3,
        /// Half-extent vector, metres.
        u: DVec3,
        /// Half-extent vector, metres.
        v: DVec3,
        /// Emitted radiance, towards `normalize(u × v)`.
        emission: Emission,
    },
    /// Disk of `radius_m` facing `normal` (normalised here).
    Disk {
        /// Centre, world metres.
        center: DVec3,
        /// Unit normal (the emitting side).
        normal: DVec3,
        /// Radius, metres.
        radius_m: f64,
        /// Emitted radiance.
        emission: Emission,
    },
}

/// What the exporters need from a scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportScene {
    /// The scene's validated camera (lens, framing, aperture, shutter, frame), shared with the
    /// renderer; each exporter refuses what its target cannot express (`ExportScene::refuse`).
    pub camera: CameraDesc,
    /// Radiance of rays that hit nothing, RGB.
    pub(crate) background: [f64; 3],
    /// The emitting objects, in scene order.
    pub objects: Vec<Object>,
    /// `render.spp`, samples per pixel.
    pub(crate) spp: u32,
    /// `render.seed`.
    pub(crate) seed: u64,
    /// Indices (into `objects`) and JSON paths of objects with a non-zero `velocity_m_per_s`.
    pub(crate) moving: Vec<String>,
    /// Each object's diffuse reflectance (its `albedo`, a texture of reflectances in [0, 1]),
    /// index-aligned with `objects`; every entry is `None` unless the scene was read with
    /// [`ExportScene::from_lit_scene`].
    pub(crate) albedo: Vec<Option<Emission>>,
    /// The scene's lights (direct lighting of albedo surfaces); empty unless read with
    /// [`ExportScene::from_lit_scene`].
    pub(crate) lights: Vec<scene::Light>,
}

/// Why an emission-only exporter refuses a scene's lights, and its albedo surfaces.
const LIGHTS_REFUSED: &str = "lights (the exporters write emission-only scenes)";
const ALBEDO_REFUSED: &str = "a lit albedo surface (the exporters write emission-only scenes)";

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

fn object(o: &scene::Object, path: &str, lit: bool) -> Result<Object, ExportError> {
    if o.albedo.is_some() && !lit {
        return Err(unsupported(format!("{path}.albedo"), ALBEDO_REFUSED));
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

/// What a target renderer's camera can express, for [`ExportScene::refuse`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct TargetCamera {
    /// The renderer's name, for messages (`"Mitsuba 3"`).
    pub(crate) renderer: &'static str,
    /// Its thin lens takes regular polygons (blade count, rotation, ratio), not only a circle.
    pub(crate) polygon_blades: bool,
    /// Its aperture can be squeezed (an `aperture_ratio`), for polygons.
    pub(crate) squeeze: bool,
    /// It can focus on camsim's focal sphere.
    pub(crate) focal_sphere: bool,
    /// It traces a lens prescription from a lens file (pbrt-v4's `realistic` camera).
    pub(crate) lens_file: bool,
}

fn check_camera(c: &CameraDesc) -> Result<(), ExportError> {
    if c.vignetting {
        return Err(unsupported(
            "camera.vignetting".into(),
            "cos⁴ vignetting (the exported thin-lens cameras weight every ray by 1)",
        ));
    }
    if c.vignetting_model.is_some() {
        return Err(unsupported(
            "camera.vignetting".into(),
            "lens-barrel rims and exact natural vignetting (the exported thin-lens cameras have \
             no barrel and weight every ray by 1)",
        ));
    }
    if c.distortion.is_some() {
        return Err(unsupported(
            "camera.distortion".into(),
            "lens distortion (the exported thin-lens cameras are distortion-free pinhole mappings; \
             Cycles' polynomial fisheye is a panoramic camera without a thin lens)",
        ));
    }
    if c.chromatic.is_some() {
        return Err(unsupported(
            "camera.chromatic".into(),
            "chromatic aberration (the exported thin lenses have one focal length for every channel)",
        ));
    }
    if c.aperture.spec().shape == ShapeSpec::Circle && c.aperture.squeeze() != 1.0 {
        return Err(unsupported(
            "camera.aperture.squeeze".into(),
            "a squeezed (elliptical) circular aperture",
        ));
    }
    Ok(())
}

impl ExportScene {
    /// The exporters' view of a validated emission-only scene (lights and albedo surfaces are
    /// refused, naming the JSON path).
    pub fn from_scene(s: &Scene) -> Result<Self, ExportError> {
        Self::read(s, false)
    }

    /// The exporters' view of a validated scene that may have lights and albedo surfaces (for
    /// an exporter that writes them: Mitsuba 3's).
    pub fn from_lit_scene(s: &Scene) -> Result<Self, ExportError> {
        Self::read(s, true)
    }

    /// Whether the scene has lights or albedo surfaces (it was read by
    /// [`ExportScene::from_lit_scene`] and has something to light).
    #[must_use]
    pub(crate) fn is_lit(&self) -> bool {
        !self.lights.is_empty() || self.albedo.iter().any(Option::is_some)
    }

    /// Refuse lights and albedo surfaces, naming the first, for an exporter that writes
    /// emission-only scenes: the same errors [`ExportScene::from_scene`] gives.
    pub(crate) fn refuse_lit(&self) -> Result<(), ExportError> {
        if !self.lights.is_empty() {
            return Err(unsupported("lights".into(), LIGHTS_REFUSED));
        }
        match self.albedo.iter().position(Option::is_some) {
            Some(i) => Err(unsupported(format!("objects[{i}].albedo"), ALBEDO_REFUSED)),
            None => Ok(()),
        }
    }

    fn read(s: &Scene, lit: bool) -> Result<Self, ExportError> {
        if !s.lights.is_empty() && !lit {
            return Err(unsupported("lights".into(), LIGHTS_REFUSED));
        }
        let mut objects = Vec::with_capacity(s.objects.len());
        let mut moving = Vec::new();
        for (i, o) in s.objects.iter().enumerate() {
            let path = format!("objects[{i}]");
            objects.push(object(o, &path, lit)?);
            if o.velocity_m_per_s != DVec3::ZERO {
                moving.push(format!("{path}.velocity_m_per_s"));
            }
        }
        check_camera(&s.camera)?;
        Ok(Self {
            camera: s.camera.clone(),
            background: rgb(s.background),
            objects,
            spp: s.render.spp,
            seed: s.render.seed,
            moving,
            albedo: s
                .objects
                .iter()
                .map(|o| o.albedo.as_ref().map(emission))
                .collect(),
            lights: s.lights.clone(),
        })
    }

    /// Refuse, naming the JSON path, what `target`'s camera cannot express: an outline other than a
    /// circle or (where supported) a regular polygon, a squeeze, a rolling shutter, a focal sphere. Nothing is
    /// approximated. (Every exporter refuses squeezed circles and cos⁴ vignetting when the scene
    /// is read.)
    pub(crate) fn refuse(&self, target: &TargetCamera) -> Result<(), ExportError> {
        let c = &self.camera;
        let name = target.renderer;
        let shape = match &c.aperture.spec().shape {
            ShapeSpec::Circle => None,
            ShapeSpec::Polygon { blades, .. } if target.polygon_blades => {
                (!target.squeeze && c.aperture.squeeze() != 1.0).then(|| {
                    unsupported(
                        "camera.aperture.squeeze".into(),
                        &format!("a squeezed aperture ({name} has no aperture ratio)"),
                    )
                })
            }
            ShapeSpec::Polygon { blades, .. } => Some(unsupported(
                "camera.aperture.shape".into(),
                &format!(
                    "a {blades}-blade polygonal aperture ({name}'s thin lens is circular only; \
                     camsim will not substitute a circle)"
                ),
            )),
            other => Some(unsupported(
                "camera.aperture.shape".into(),
                &format!(
                    "a `{}` aperture ({name}'s thin lens takes {}; camsim will not approximate it)",
                    other.name(),
                    if target.polygon_blades {
                        "a circle or regular blades"
                    } else {
                        "a circle only"
                    }
                ),
            )),
        };
        if let Some(e) = shape {
            return Err(e);
        }
        if c.rolling.is_some() {
            return Err(unsupported(
                "camera.shutter.rolling".into(),
                &format!("a rolling shutter ({name}'s camera exposes every row at once)"),
            ));
        }
        if let Some(real) = &c.lens_system
            && (!target.lens_file || real.source().is_none())
        {
            let why = if target.lens_file {
                "inline lens rows (pbrt-v4 reads a lens file: give `lens_system` as a path)"
                    .to_string()
            } else {
                format!(
                    "a real lens system ({name}'s camera is a thin lens; camsim will not substitute one)"
                )
            };
            return Err(unsupported("camera.lens_system".into(), &why));
        }
        if c.lens_system.as_ref().is_some_and(|r| r.is_dispersed()) {
            return Err(unsupported(
                "camera.lens_dispersion".into(),
                &format!(
                    "per-wavelength glass dispersion ({name}'s realistic camera has one index per \
                     interface)"
                ),
            ));
        }
        if c.focus_surface != FocusSurface::Plane && !target.focal_sphere {
            return Err(unsupported(
                "camera.focus_surface".into(),
                &format!("a focal sphere ({name}'s thin lens focuses on a plane)"),
            ));
        }
        Ok(())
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
