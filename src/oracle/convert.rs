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
    /// Two objects at one depth overlap (during the exposure), so which one a ray sees is not
    /// defined by depth.
    #[error(
        "objects[{first}] ({first_kind}) and objects[{second}] ({second_kind}) lie at the same depth ({depth_m} m) and overlap{when}; coplanar objects must not overlap"
    )]
    CoplanarOverlap {
        /// Index of the first object in `objects`.
        first: usize,
        /// Its shape kind.
        first_kind: &'static str,
        /// Index of the second object.
        second: usize,
        /// Its shape kind.
        second_kind: &'static str,
        /// The common depth (m).
        depth_m: f64,
        /// Empty for static overlaps, else ` at t = … s`.
        when: String,
    },
}

/// Relative tolerance for "parallel"/"perpendicular" tests on scene vectors.
const ALIGN_TOL: f64 = 1e-9;

/// Convert a validated scene, or say which object or setting breaks the layered class.
///
/// A scene with chromatic aberration is refused (`camera.chromatic`): its channels see different
/// lenses, so a pixel has no joint RGB outcome law; `layered_channels_from_scene` gives one
/// exact scene per channel, and [`super::ExactScene`] either.
pub fn layered_from_scene(scene: &Scene) -> Result<LayeredScene, NotLayered> {
    if scene.camera.chromatic.is_some() {
        return Err(NotLayered::Camera {
            field: "chromatic",
            reason: "each channel has its own thin lens: `camsim oracle`, `camsim check-image` \
                     (one image) and Python's oracle/check_image judge it per channel \
                     (oracle::channels::ExactScene); this use needs one lens for all channels"
                .into(),
        });
    }
    layered_with_camera(scene, camera_of(scene)?)
}

/// One layered scene per channel (R, G, B) of a scene with chromatic aberration: channel `c`'s
/// thin lens is in focus at `S1_c` and its image is scaled by `m_c` (a sensor distance `d·m_c`),
/// exactly the renderer's per-channel rays (`papers/lens-distortion.md` §6). Only channel `c` of
/// image `c` is meaningful. Without chromatic aberration, three copies of [`layered_from_scene`].
pub(crate) fn layered_channels_from_scene(scene: &Scene) -> Result<[LayeredScene; 3], NotLayered> {
    let base = camera_of(scene)?;
    let channel = |c: usize| {
        let mut camera = base.clone();
        if let Some(ch) = &scene.camera.chromatic {
            camera.focus_distance_m = ch.focus_distance_m()[c];
            camera.sensor_distance_m *= ch.magnification()[c];
        }
        layered_with_camera(scene, camera)
    };
    Ok([channel(0)?, channel(1)?, channel(2)?])
}

fn layered_with_camera(scene: &Scene, camera: LayeredCamera) -> Result<LayeredScene, NotLayered> {
    let axes = &scene.camera.frame;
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
    coplanar_groups(&mut layers, camera.time.as_ref(), &|i| {
        scene.objects[i].shape.name()
    })?;
    Ok(LayeredScene {
        camera,
        layers,
        background: scene.background.to_array(),
    })
}

/// Layers at one depth (within `ALIGN_TOL`) form a group: their depths are made exactly equal,
/// and every pair must have disjoint interiors at every instant of the exposure (touching edges,
/// as floor tiles do, are fine). Otherwise the pair is refused, both named.
fn coplanar_groups(
    layers: &mut [Layer],
    time: Option<&TimeDensity>,
    kind: &dyn Fn(usize) -> &'static str,
) -> Result<(), NotLayered> {
    let (t0, t1) = time.map_or((0.0, 0.0), TimeDensity::support_s);
    let mut start = 0;
    while start < layers.len() {
        let z = layers[start].depth_m;
        let mut end = start + 1;
        while end < layers.len() && (layers[end].depth_m - z).abs() <= ALIGN_TOL * z {
            end += 1;
        }
        for l in &mut layers[start..end] {
            l.depth_m = z;
        }
        for i in start..end {
            for j in i + 1..end {
                let (a, b) = (&layers[i], &layers[j]);
                if let Some(t) = overlap_time(a, b, t0, t1) {
                    let (first, second) = if a.object_index < b.object_index {
                        (a.object_index, b.object_index)
                    } else {
                        (b.object_index, a.object_index)
                    };
                    return Err(NotLayered::CoplanarOverlap {
                        first,
                        first_kind: kind(first),
                        second,
                        second_kind: kind(second),
                        depth_m: z,
                        when: if a.velocity_m_per_s == b.velocity_m_per_s {
                            String::new()
                        } else {
                            format!(" at t = {t} s")
                        },
                    });
                }
            }
        }
        start = end;
    }
    Ok(())
}

/// A time in `[t0, t1]` at which the interiors of `a` and `b` (moving rectangles) overlap by more
/// than rounding, if any.
fn overlap_time(a: &Layer, b: &Layer, t0: f64, t1: f64) -> Option<f64> {
    // Per axis the centres must be closer than the half-sizes' sum: |Δc + w·t| < H, an open
    // interval of t (all or nothing when w = 0); both axes at once, within the exposure.
    let dc = a.rect_m.center() - b.rect_m.center();
    let h = 0.5 * (a.rect_m.size() + b.rect_m.size());
    let w = a.velocity_m_per_s - b.velocity_m_per_s;
    let (mut lo, mut hi) = (t0, t1);
    for axis in 0..2 {
        let slack = ALIGN_TOL * h[axis].max(dc[axis].abs());
        let reach = h[axis] - slack;
        if reach <= 0.0 {
            return None;
        }
        if w[axis] == 0.0 {
            if dc[axis].abs() >= reach {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((-reach - dc[axis]) / w[axis], (reach - dc[axis]) / w[axis]);
        lo = lo.max(ta.min(tb));
        hi = hi.min(ta.max(tb));
    }
    (lo < hi || (lo == hi && t0 == t1)).then_some(0.5 * (lo + hi))
}

fn camera_of(scene: &Scene) -> Result<LayeredCamera, NotLayered> {
    let c = &scene.camera;
    if c.vignetting {
        return Err(NotLayered::Camera {
            field: "vignetting",
            reason: "the oracle assumes ray weight 1 (no cos⁴ vignetting)".into(),
        });
    }
    if c.vignetting_model.is_some() {
        return Err(NotLayered::Camera {
            field: "vignetting",
            reason: "lens-barrel rims make the aperture depend on the film point (a cat's eye) \
                     and the exact natural weight varies per ray; the oracle's lens cells hold \
                     one fixed aperture of weight 1"
                .into(),
        });
    }
    if c.distortion.is_some() {
        return Err(NotLayered::Camera {
            field: "distortion",
            reason: "this use needs an undistorted lens; `camsim oracle`, `camsim check-image` \
                     (one image) and Python's oracle/check_image take static Brown–Conrady \
                     scenes with a proven bound (oracle::distorted::DistortedScene)"
                .into(),
        });
    }
    if c.lens_system.is_some() {
        return Err(NotLayered::Camera {
            field: "lens_system",
            reason: "the oracle's exact classes hold a thin lens only".into(),
        });
    }
    let time = c.shutter.as_ref().map(time_density).transpose()?;
    Ok(LayeredCamera::from_desc(c, time))
}

/// The shutter's density as piecewise-linear knots (every curve camsim has is piecewise linear).
pub(crate) fn time_density(s: &Shutter) -> Result<TimeDensity, NotLayered> {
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
