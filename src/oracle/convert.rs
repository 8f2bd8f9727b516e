//! `Scene → LayeredScene`: accept exactly the scenes the oracle can answer, refuse the rest with a
//! message naming the object and the condition it breaks. Nothing is approximated.

use super::layered::{Layer, LayerEmission, LayeredCamera, LayeredScene, TimeDensity};
use crate::camera::CameraFrame;
use crate::geometry::Rect;
use crate::sampling::shutter::{Shutter, ShutterCurve};
use crate::scene::{Scene, Shape, Texture};
use glam::{DVec2, DVec3};

/// Why a scene is outside the oracle's exact class.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NotLayered {
    /// An object breaks a condition of the class.
    #[error("objects[{index}] ({kind}): {reason}")]
    Object {
        /// Index into the scene's `objects`.
        index: usize,
        /// The object's `type` (`sphere`, `rectangle`, ...).
        kind: &'static str,
        /// The condition it breaks.
        reason: String,
    },
    /// A camera setting is outside the class.
    #[error("camera.{field}: {reason}")]
    Camera {
        /// The camera field (`vignetting`, `shutter`, ...).
        field: &'static str,
        /// The condition it breaks.
        reason: String,
    },
}

/// Relative tolerance for "parallel"/"perpendicular" tests on scene vectors.
const ALIGN_TOL: f64 = 1e-9;

/// Convert a validated scene, or say which object or setting breaks the layered class.
pub fn layered_from_scene(scene: &Scene) -> Result<LayeredScene, NotLayered> {
    let axes = &scene.camera.frame;
    let camera = camera_of(scene)?;
    if !scene.lights.is_empty()
        && let Some(i) = scene.objects.iter().position(|o| o.albedo.is_some())
    {
        return Err(NotLayered::Object {
            index: i,
            kind: scene.objects[i].shape.name(),
            reason: "diffuse albedo lit by lights is outside the class (emission only)".into(),
        });
    }
    let mut layers = Vec::with_capacity(scene.objects.len());
    for (index, obj) in scene.objects.iter().enumerate() {
        let kind = obj.shape.name();
        let bad = |reason: String| NotLayered::Object {
            index,
            kind,
            reason,
        };
        let vel = axes.camera_from_world_dir(obj.velocity_m_per_s);
        if vel.z.abs() > ALIGN_TOL * (1.0 + vel.length()) {
            return Err(bad(format!(
                "velocity has a component {:.3e} m/s along the optical axis; layers may only move parallel to the sensor",
                vel.z
            )));
        }
        let layer = match &obj.shape {
            Shape::Rectangle { center, u, v } => {
                rectangle_layer(axes, *center, *u, *v, &obj.emission).map_err(bad)?
            }
            Shape::Plane { point, normal } => {
                plane_layer(axes, *point, *normal, &obj.emission).map_err(bad)?
            }
            _ => {
                return Err(bad(
                    "only rectangles and planes facing the camera are in the exact class \
                     (for point sources use oracle::profiles::psf_image)"
                        .into(),
                ));
            }
        };
        layers.push(Layer {
            velocity_m_per_s: DVec2::new(vel.x, vel.y),
            object_index: index,
            ..layer
        });
    }
    layers.sort_by(|a, b| a.depth_m.total_cmp(&b.depth_m));
    for w in layers.windows(2) {
        if (w[1].depth_m - w[0].depth_m).abs() <= ALIGN_TOL * w[1].depth_m {
            return Err(NotLayered::Object {
                index: w[1].object_index,
                kind: "rectangle",
                reason: format!(
                    "lies at the same depth ({} m) as objects[{}]; layers need distinct depths",
                    w[1].depth_m, w[0].object_index
                ),
            });
        }
    }
    Ok(LayeredScene {
        camera,
        layers,
        background: scene.background.to_array(),
    })
}

fn camera_of(scene: &Scene) -> Result<LayeredCamera, NotLayered> {
    let c = &scene.camera;
    if c.vignetting {
        return Err(NotLayered::Camera {
            field: "vignetting",
            reason: "the oracle assumes ray weight 1 (no cos⁴ vignetting)".into(),
        });
    }
    Ok(LayeredCamera {
        resolution_px: [c.width_px, c.height_px],
        sensor_width_m: c.sensor_width_m,
        sensor_distance_m: c.framing.sensor_distance_m(&c.lens),
        focus_distance_m: c.lens.focus_distance_m(),
        focus_surface: c.focus_surface,
        aperture: c.aperture.clone(),
        aperture_radius_m: c.lens.aperture_radius_m(),
        time: c.shutter.as_ref().map(time_density).transpose()?,
        rolling: c.rolling.clone(),
    })
}

/// The shutter's density as piecewise-linear knots (every curve camsim has is piecewise linear).
pub fn time_density(s: &Shutter) -> Result<TimeDensity, NotLayered> {
    let (a, d) = (s.open_s(), s.duration_s());
    let unit: Vec<(f64, f64)> = match s.curve() {
        ShutterCurve::Box => vec![(0.0, 1.0), (1.0, 1.0)],
        ShutterCurve::Triangle(t) => vec![(0.0, 0.0), (t.peak(), 1.0), (1.0, 0.0)],
        ShutterCurve::Trapezoid(t) => vec![
            (0.0, if t.rise() > 0.0 { 0.0 } else { 1.0 }),
            (t.rise(), 1.0),
            (1.0 - t.fall(), 1.0),
            (1.0, if t.fall() > 0.0 { 0.0 } else { 1.0 }),
        ],
        ShutterCurve::Tabulated(t) => {
            let h = t.knot_spacing();
            t.values()
                .iter()
                .enumerate()
                .map(|(i, &v)| (i as f64 * h, v))
                .collect()
        }
    };
    TimeDensity::from_knots(unit.into_iter().map(|(u, p)| (a + u * d, p)).collect()).ok_or(
        NotLayered::Camera {
            field: "shutter",
            reason: "the shutter curve has no mass".into(),
        },
    )
}

fn emission_of(t: &Texture, parity: i64) -> LayerEmission {
    match *t {
        Texture::Constant(c) => LayerEmission::Uniform(c.to_array()),
        Texture::Checkerboard {
            color0,
            color1,
            size_m,
        } => LayerEmission::Checkerboard {
            color0: color0.to_array(),
            color1: color1.to_array(),
            size_m,
            parity,
        },
    }
}

fn rectangle_layer(
    axes: &CameraFrame,
    center: DVec3,
    u: DVec3,
    v: DVec3,
    emission: &Texture,
) -> Result<Layer, String> {
    let (cu, cv) = (axes.camera_from_world_dir(u), axes.camera_from_world_dir(v));
    let c = axes.camera_from_world(center);
    if c.z <= 0.0 {
        return Err(format!(
            "centre is at depth {} m, not in front of the lens",
            c.z
        ));
    }
    let along = |w: DVec3| -> Option<(usize, f64)> {
        let n = w.length();
        [0usize, 1]
            .into_iter()
            .find(|&k| (w[1 - k].abs() + w.z.abs()) <= ALIGN_TOL * n)
            .map(|k| (k, w[k].signum()))
    };
    let (Some((ku, su)), Some((kv, sv))) = (along(cu), along(cv)) else {
        return Err(
            "u and v must each lie along the image's right or up axis (fronto-parallel, \
             axis-aligned rectangles only)"
                .into(),
        );
    };
    if ku == kv {
        return Err("u and v are parallel".into());
    }
    let half_x = if ku == 0 { cu.length() } else { cv.length() };
    let half_y = if ku == 1 { cu.length() } else { cv.length() };
    // The side facing the camera emits; from behind a surface is black but still occludes.
    // Facing test in world space: the camera basis (right, up, forward) is left-handed.
    let facing = u.cross(v).dot(axes.forward()) < 0.0;
    let (sx, sy) = if ku == 0 { (su, sv) } else { (sv, su) };
    let parity = i64::from(sx < 0.0) + i64::from(sy < 0.0);
    let emission = if facing {
        emission_of(emission, parity)
    } else {
        LayerEmission::Uniform([0.0; 3])
    };
    Ok(Layer {
        depth_m: c.z,
        rect_m: Rect::new(
            DVec2::new(c.x - half_x, c.y - half_y),
            DVec2::new(c.x + half_x, c.y + half_y),
        ),
        emission,
        velocity_m_per_s: DVec2::ZERO,
        object_index: 0,
    })
}

/// Half-size used for an infinite fronto-parallel plane, metres (far beyond any field of view it
/// could matter for; its lens-space image is clipped to the aperture anyway).
const PLANE_HALF_M: f64 = 1e9;

fn plane_layer(
    axes: &CameraFrame,
    point: DVec3,
    normal: DVec3,
    emission: &Texture,
) -> Result<Layer, String> {
    let n = axes.camera_from_world_dir(normal);
    if n.x.abs() + n.y.abs() > ALIGN_TOL * n.length() {
        return Err("the plane is not perpendicular to the optical axis".into());
    }
    let Texture::Constant(c) = *emission else {
        return Err("a textured infinite plane is outside the class (use a rectangle)".into());
    };
    let depth = axes.camera_from_world(point).z;
    if depth <= 0.0 {
        return Err(format!("lies at depth {depth} m, not in front of the lens"));
    }
    Ok(Layer {
        depth_m: depth,
        rect_m: Rect::centered_square(PLANE_HALF_M),
        emission: LayerEmission::Uniform(if n.z < 0.0 { c.to_array() } else { [0.0; 3] }),
        velocity_m_per_s: DVec2::ZERO,
        object_index: 0,
    })
}
