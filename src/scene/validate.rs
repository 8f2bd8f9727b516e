//! Range checks that turn a [`SceneFile`] into a runtime [`Scene`], naming the JSON path of every
//! problem.

use super::spec::*;
use super::*;
use crate::camera::{CameraFrame, CameraFrameError};
use crate::optics::{Chromatic, Distortion, DistortionError, DistortionSpec, ThinLens};
use crate::sampling::aperture::Aperture;
use crate::sampling::shutter::{RollingShutter, Shutter};
use glam::DVec3;

type R<T> = Result<T, SceneError>;

fn err<T>(path: impl Into<String>, message: impl Into<String>) -> R<T> {
    Err(SceneError::Invalid {
        path: path.into(),
        message: message.into(),
    })
}

fn finite(path: &str, x: f64) -> R<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        err(path, format!("must be a finite number, got {x}"))
    }
}

fn positive(path: &str, x: f64) -> R<f64> {
    crate::param::finite_positive(x).or_else(|e| err(path, e.to_string()))
}

fn vec3(path: &str, v: Vec3Spec) -> R<DVec3> {
    for (i, &c) in v.iter().enumerate() {
        finite(&format!("{path}[{i}]"), c)?;
    }
    Ok(DVec3::from_array(v))
}

fn nonzero(path: &str, v: Vec3Spec) -> R<DVec3> {
    let d = vec3(path, v)?;
    if d.length_squared() > 0.0 {
        Ok(d)
    } else {
        err(path, "must be a non-zero vector")
    }
}

fn rgb(path: &str, c: RgbSpec, max: f64) -> R<DVec3> {
    for (i, &x) in c.iter().enumerate() {
        let p = format!("{path}[{i}]");
        finite(&p, x)?;
        if !(0.0..=max).contains(&x) {
            return err(p, format!("must be in [0, {max}], got {x}"));
        }
    }
    Ok(DVec3::from_array(c))
}

fn texture(path: &str, t: &TextureSpec, max: f64) -> R<Texture> {
    Ok(match t {
        TextureSpec::Constant(c) => Texture::Constant(rgb(path, *c, max)?),
        TextureSpec::Checkerboard { checkerboard: c } => {
            let p = format!("{path}.checkerboard");
            Texture::Checkerboard {
                color0: rgb(&format!("{p}.color0"), c.color0, max)?,
                color1: rgb(&format!("{p}.color1"), c.color1, max)?,
                size_m: positive(&format!("{p}.size_m"), c.size_m)?,
            }
        }
    })
}

/// Upper bound on a resolution side, px.
pub(crate) const MAX_RESOLUTION_PX: u32 = 16384;
/// Upper bound on samples per pixel.
pub(crate) const MAX_SPP: u32 = 1 << 20;

fn camera(c: &CameraSpec, dir: Option<&std::path::Path>) -> R<CameraDesc> {
    for (i, &n) in c.resolution_px.iter().enumerate() {
        if n == 0 || n > MAX_RESOLUTION_PX {
            return err(
                format!("camera.resolution_px[{i}]"),
                format!("must be in [1, {MAX_RESOLUTION_PX}] px, got {n}"),
            );
        }
    }
    let (sensor_width_m, lens) = thin_lens(c)?;
    let aperture = Aperture::new(&c.aperture)
        .or_else(|e| err(format!("camera.aperture.{}", e.field()), e.to_string()))?;
    let shutter = match &c.shutter {
        None => None,
        Some(s) => Some(shutter(s)?),
    };
    let rolling = match (&c.shutter, &shutter) {
        (
            Some(ShutterSpec {
                rolling: Some(r), ..
            }),
            Some(base),
        ) => Some(rolling(r, base, c.resolution_px[1])?),
        _ => None,
    };
    let frame = frame(c)?;
    lens_system_alone(c)?;
    let lens_system = match &c.lens_system {
        None => None,
        Some(spec) => Some(std::sync::Arc::new(super::real_lens::real_lens(
            spec,
            dir,
            c,
            &lens,
            sensor_width_m,
        )?)),
    };
    let (vignetting, vignetting_model) = super::vignetting::vignetting(
        &c.vignetting,
        &lens,
        c.focus_surface,
        &aperture,
        lens_system.is_some(),
    )?;
    Ok(CameraDesc {
        lens_system,
        vignetting_model,
        width_px: c.resolution_px[0],
        height_px: c.resolution_px[1],
        sensor_width_m,
        lens,
        framing: c.framing,
        focus_surface: c.focus_surface,
        aperture,
        shutter,
        rolling,
        frame,
        vignetting,
        distortion: distortion(c.distortion)?,
        chromatic: c
            .chromatic
            .map(|s| {
                Chromatic::new(s, lens.focal_length_m(), lens.image_distance_m())
                    .or_else(|e| err(format!("camera.chromatic.{}", e.field), e.message))
            })
            .transpose()?,
    })
}

/// The sensor width, m, and the thin lens.
fn thin_lens(c: &CameraSpec) -> R<(f64, ThinLens)> {
    let sensor_width_m = positive("camera.sensor_width_mm", c.sensor_width_mm)? * 1e-3;
    let f_m = positive("camera.focal_length_mm", c.focal_length_mm)? * 1e-3;
    let diameter_m = match (c.f_number, c.aperture_diameter_mm) {
        (Some(n), None) => f_m / positive("camera.f_number", n)?,
        (None, Some(a)) => positive("camera.aperture_diameter_mm", a)? * 1e-3,
        (None, None) => {
            return err(
                "camera.f_number",
                "missing: give `f_number` or `aperture_diameter_mm`",
            );
        }
        (Some(_), Some(_)) => {
            return err(
                "camera.aperture_diameter_mm",
                "give only one of `f_number` and `aperture_diameter_mm`",
            );
        }
    };
    let focus_m = finite("camera.focus_distance_m", c.focus_distance_m)?;
    if focus_m <= f_m {
        return err(
            "camera.focus_distance_m",
            format!("must exceed focal length {f_m} m, got {focus_m}"),
        );
    }
    let lens = ThinLens::new(f_m, diameter_m, focus_m).or_else(|e| err("camera", e.to_string()))?;
    Ok((sensor_width_m, lens))
}

fn frame(c: &CameraSpec) -> R<CameraFrame> {
    CameraFrame::new(
        vec3("camera.position_m", c.position_m)?,
        vec3("camera.look_at_m", c.look_at_m)?,
        vec3("camera.up", c.up)?,
    )
    .or_else(|e| {
        let field = match e {
            CameraFrameError::LookAtIsPosition => "camera.look_at_m",
            _ => "camera.up",
        };
        err(field, e.to_string())
    })
}

/// A real lens system excludes the thin-lens distortion and colour models, and a lens
/// dispersion needs one.
fn lens_system_alone(c: &CameraSpec) -> R<()> {
    if c.lens_system.is_some() && (c.distortion.is_some() || c.chromatic.is_some()) {
        // The real trace has its own distortion and (with per-wavelength glass data) colour;
        // adding the thin-lens models on top would count them twice.
        return err(
            "camera.lens_system",
            "cannot be combined with camera.distortion or camera.chromatic (a real lens system \
             has its own distortion; remove one of them)",
        );
    }
    if c.lens_system.is_none() && c.lens_dispersion.is_some() {
        return err(
            "camera.lens_dispersion",
            "needs camera.lens_system (a thin lens's colour is camera.chromatic)",
        );
    }
    Ok(())
}

fn distortion(spec: Option<DistortionSpec>) -> R<Option<Distortion>> {
    let Some(spec) = spec else { return Ok(None) };
    match Distortion::new(spec) {
        Ok(d) => Ok((!d.is_identity()).then_some(d)),
        Err(DistortionError::NonFinite { name, value }) => err(
            format!("camera.distortion.{name}"),
            format!("must be finite, got {value}"),
        ),
        Err(e) => err("camera.distortion", e.to_string()),
    }
}

fn rolling(r: &RollingSpec, base: &Shutter, rows: u32) -> R<RollingShutter> {
    let readout = finite("camera.shutter.rolling.readout_s", r.readout_s)?;
    RollingShutter::new(base.clone(), readout, rows)
        .map(|rs| rs.with_direction(r.direction))
        .or_else(|e| err("camera.shutter.rolling.readout_s", e.to_string()))
}

fn shutter(s: &ShutterSpec) -> R<Shutter> {
    let open = finite("camera.shutter.open_s", s.open_s)?;
    let close = finite("camera.shutter.close_s", s.close_s)?;
    if close <= open {
        return err(
            "camera.shutter.close_s",
            format!("must be > open_s ({open} s), got {close}"),
        );
    }
    Shutter::new(open, close, s.curve.clone()).or_else(|e| err("camera.shutter", e.to_string()))
}

fn sdf(path: &str, s: &SdfSpec) -> R<Sdf> {
    Ok(match s {
        SdfSpec::Sphere { center_m, radius_m } => Sdf::Sphere {
            center: vec3(&format!("{path}.center_m"), *center_m)?,
            radius: positive(&format!("{path}.radius_m"), *radius_m)?,
        },
        SdfSpec::Box {
            center_m,
            half_extents_m,
        } => Sdf::Box {
            center: vec3(&format!("{path}.center_m"), *center_m)?,
            half_extents: positive3(&format!("{path}.half_extents_m"), *half_extents_m)?,
        },
        SdfSpec::SmoothUnion { blend_m, children } => {
            let k = finite(&format!("{path}.blend_m"), *blend_m)?;
            if k < 0.0 {
                return err(format!("{path}.blend_m"), format!("must be >= 0, got {k}"));
            }
            if children.is_empty() {
                return err(format!("{path}.children"), "must have at least one child");
            }
            let children = children
                .iter()
                .enumerate()
                .map(|(i, c)| sdf(&format!("{path}.children[{i}]"), c))
                .collect::<R<Vec<_>>>()?;
            Sdf::SmoothUnion {
                blend_m: k,
                children,
            }
        }
    })
}

fn positive3(path: &str, v: Vec3Spec) -> R<DVec3> {
    for (i, &c) in v.iter().enumerate() {
        positive(&format!("{path}[{i}]"), c)?;
    }
    Ok(DVec3::from_array(v))
}

fn not_parallel(path: &str, u: DVec3, v: DVec3) -> R<()> {
    if u.cross(v).length() <= 1e-12 * u.length() * v.length() {
        err(path, "must not be parallel to u_m")
    } else {
        Ok(())
    }
}

fn shape(p: &dyn Fn(&str) -> String, s: &ObjectShapeSpec) -> R<Shape> {
    Ok(match s {
        ObjectShapeSpec::Sphere { center_m, radius_m } => Shape::Sphere {
            center: vec3(&p("center_m"), *center_m)?,
            radius: positive(&p("radius_m"), *radius_m)?,
        },
        ObjectShapeSpec::Rectangle { center_m, u_m, v_m } => {
            let u = nonzero(&p("u_m"), *u_m)?;
            let v = nonzero(&p("v_m"), *v_m)?;
            not_parallel(&p("v_m"), u, v)?;
            Shape::Rectangle {
                center: vec3(&p("center_m"), *center_m)?,
                u,
                v,
            }
        }
        ObjectShapeSpec::Disk {
            center_m,
            normal,
            radius_m,
        } => Shape::Disk {
            center: vec3(&p("center_m"), *center_m)?,
            normal: nonzero(&p("normal"), *normal)?.normalize(),
            radius: positive(&p("radius_m"), *radius_m)?,
        },
        ObjectShapeSpec::Plane { point_m, normal } => Shape::Plane {
            point: vec3(&p("point_m"), *point_m)?,
            normal: nonzero(&p("normal"), *normal)?.normalize(),
        },
        ObjectShapeSpec::Box {
            center_m,
            half_extents_m,
        } => Shape::Box {
            center: vec3(&p("center_m"), *center_m)?,
            half_extents: positive3(&p("half_extents_m"), *half_extents_m)?,
        },
        ObjectShapeSpec::Sdf { sdf: tree } => Shape::Sdf(sdf(&p("sdf"), tree)?),
    })
}

fn object(i: usize, o: &ObjectSpec) -> R<Object> {
    let p = |f: &str| format!("objects[{i}].{f}");
    let shape = shape(&p, &o.shape)?;
    let emission = match &o.emission {
        Some(t) => texture(&p("emission"), t, f64::MAX)?,
        None => Texture::Constant(DVec3::ZERO),
    };
    let albedo = match &o.albedo {
        Some(t) => Some(texture(&p("albedo"), t, 1.0)?),
        None => None,
    };
    let velocity_m_per_s = match o.velocity_m_per_s {
        Some(v) => vec3(&p("velocity_m_per_s"), v)?,
        None => DVec3::ZERO,
    };
    Ok(Object {
        shape,
        emission,
        albedo,
        velocity_m_per_s,
    })
}

fn light(i: usize, l: &LightSpec) -> R<Light> {
    let p = |f: &str| format!("lights[{i}].{f}");
    Ok(match l {
        LightSpec::Point {
            position_m,
            intensity,
        } => Light::Point {
            position: vec3(&p("position_m"), *position_m)?,
            intensity: rgb(&p("intensity"), *intensity, f64::MAX)?,
        },
        LightSpec::Directional {
            direction,
            irradiance,
        } => Light::Directional {
            direction: nonzero(&p("direction"), *direction)?.normalize(),
            irradiance: rgb(&p("irradiance"), *irradiance, f64::MAX)?,
        },
        LightSpec::Rectangle {
            center_m,
            u_m,
            v_m,
            radiance,
        } => {
            let u = nonzero(&p("u_m"), *u_m)?;
            let v = nonzero(&p("v_m"), *v_m)?;
            not_parallel(&p("v_m"), u, v)?;
            Light::Rectangle {
                center: vec3(&p("center_m"), *center_m)?,
                u,
                v,
                radiance: rgb(&p("radiance"), *radiance, f64::MAX)?,
            }
        }
    })
}

fn render(r: &RenderSpec) -> R<RenderSettings> {
    if r.spp == 0 || r.spp > MAX_SPP {
        return err(
            "render.spp",
            format!("must be in [1, {MAX_SPP}], got {}", r.spp),
        );
    }
    Ok(RenderSettings {
        spp: r.spp,
        seed: r.seed,
        sampler: r.sampler,
    })
}

/// Refuse every format but [`SCENE_FORMAT_VERSION`]; a format 1 file is told each rename and how
/// to upgrade it.
pub(super) fn version(v: u64) -> R<()> {
    match v {
        v if v == u64::from(SCENE_FORMAT_VERSION) => Ok(()),
        1 => err(
            "version",
            format!(
                "scene format 1 is no longer read: format {SCENE_FORMAT_VERSION} renamed {}; \
                 `camsim scene --upgrade FILE` rewrites the file (docs/scene-format.md, \
                 \"Format versions\")",
                RENAMED_IN_FORMAT_2
                    .iter()
                    .map(|(old, new)| format!("{old} → {new}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
        _ => err(
            "version",
            format!("this camsim reads scene format {SCENE_FORMAT_VERSION}, got {v}"),
        ),
    }
}

pub(super) fn validate(f: &SceneFile, dir: Option<&std::path::Path>) -> R<Scene> {
    version(u64::from(f.version))?;
    Ok(Scene {
        camera: camera(&f.camera, dir)?,
        background: rgb("background", f.background, f64::MAX)?,
        objects: f
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| object(i, o))
            .collect::<R<_>>()?,
        lights: f
            .lights
            .iter()
            .enumerate()
            .map(|(i, l)| light(i, l))
            .collect::<R<_>>()?,
        render: render(&f.render)?,
    })
}
