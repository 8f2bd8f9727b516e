//! Blender/Cycles export: the complete scene as a description in Blender's terms
//! (`BlenderScene`, `--format json`) and as a Python script that builds it in
//! `bpy.context.scene` (`--format bpy`). Verified against Blender 5.0.1 renders stored in
//! `data/cycles/`; every mapping below is a row of [`super::conventions::CYCLES_CONVENTIONS`] and
//! of `papers/cycles-conventions.md`.
//!
//! - **Axes.** Blender is right-handed and Z-up; camsim's world is used as `(x, y, z) ↦
//!   (x, −z, y)` (a proper rotation, so nothing is mirrored). A Blender camera looks down its
//!   local −Z with +Y up and +X image right: `matrix_world` columns `(right, image_up, −forward,
//!   position)`.
//! - **Optics.** `sensor_fit = HORIZONTAL`, `sensor_width` = camsim's, `lens` = the framing distance
//!   d ([`crate::optics::Framing::sensor_distance_m`]: v physical, f focal-length), so the angle of
//!   view is camsim's. Cycles' lens radius is `lens/(2·fstop)`, so `aperture_fstop = d/A` gives
//!   radius A/2. `focus_distance` = S1 (Cycles focuses on a plane along the camera axis).
//! - **Aperture.** `aperture_blades = n` (0 for a circle); Cycles' polygon has vertices at
//!   `bladesrotation + π/n + 2πk/n`, so `aperture_rotation = rotation − π/n`; Cycles divides the
//!   lens-plane x by `aperture_ratio`, which is camsim's squeeze.
//! - **Emission.** An Emission shader of colour C and strength 1 has radiance C (measured), mixed
//!   with black on back faces (Geometry › Backfacing): one-sided like camsim. World: Background
//!   colour = camsim background, strength 1.
//! - **Geometry.** Rectangles are exact quads (`c ± u ± v`, winding so the normal is
//!   `normalize(u × v)`); disks are area-preserving regular polygons of `DISK_SEGMENTS` sides
//!   (boundary within `DISK_RADIAL_ERROR`·r of the circle); spheres are Cycles point-cloud points,
//!   exact ray-traced spheres.
//! - **Time.** Cycles' shutter opens at the frame (`motion_blur_position = START`) and lasts
//!   `motion_blur_shutter = 1` frame; camsim time `t(τ) = t_start + τ·T` for Cycles' normalised time
//!   τ ∈ [0, 1]. Moving objects get two linear `location` keyframes (τ = 0 and 1). Cycles samples
//!   time from a 256-entry table of the curve that never reaches its first and last ½/256 of
//!   mass, so the exporter writes a compensating 256-point curve and widens the frame around
//!   camsim's open interval (`cycles_shutter`: the realised law has camsim's mean and variance
//!   to 1e-4 and its CDF to 9.8e-4, the box's to 3e-7).
//! - **Rolling shutter.** Cycles ("TOP", duration D) exposes raster row r (from the top) over
//!   `τ ∈ [(1−D)(r+1)/H, (1−D)(r+1)/H + D]`. camsim's row r is exposed over
//!   `[open + R·r/(H−1), close + R·r/(H−1)]`; both agree with `T = E·s + R·H/(H−1)`,
//!   `D = E·s/T` and `t_start = open + E·x₀ − R/(H−1)` (E = exposure, R = readout, H = rows;
//!   `s`, `x₀` the shutter table's widening, 1 and 0 without compensation).

use super::cycles_shutter::{self, RealisedLaw};
use super::{CYCLES_EXPORTER_VERSION, ExportError};
use crate::optics::FocusSurface;
use crate::sampling::aperture::ShapeSpec;
use crate::sampling::shutter::{ReadoutDirection, RollingShutter, Shutter, ShutterCurve};
use crate::scene::{CameraDesc, Scene, Shape, Texture};
use glam::DVec3;
use serde::Serialize;

/// The Blender version the exporter's mapping was verified with.
pub(crate) const BLENDER_VERSION: &str = "5.0.1";

/// Sides of the regular polygon that stands for a disk.
pub(crate) const DISK_SEGMENTS: u32 = 1024;

/// Largest radial distance, as a fraction of the radius, between the disk's area-preserving
/// polygon and the circle: `max(ρ − 1, 1 − ρ·cos(π/N))` with `ρ` the polygon's circumradius
/// over r (see [`disk_polygon_radius`]); about 3.1e-6 for N = 1024.
#[cfg(test)]
pub(crate) const DISK_RADIAL_ERROR: f64 = 3.2e-6;

/// The Python that instantiates a [`BlenderScene`] (`build(d)`).
pub(crate) const BUILDER_PY: &str = include_str!("cycles_builder.py");

/// Cycles' seed is a non-negative 32-bit int; camsim's u64 seed is reduced modulo 2³¹.
const SEED_MODULUS: u64 = 1 << 31;

/// Nearest and farthest distances Cycles' camera sees, metres (camsim does not clip).
const CLIP_START_M: f64 = 1e-6;
const CLIP_END_M: f64 = 1e9;

/// Render and film settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct RenderOut {
    /// Image width, px.
    pub(crate) resolution_x: u32,
    /// Image height, px.
    pub(crate) resolution_y: u32,
    /// `render.spp`.
    pub(crate) samples: u32,
    /// `render.seed mod 2³¹`.
    pub(crate) seed: u64,
    /// `"BOX"` of width 1 px: each sample lands in its own pixel, uniformly over it.
    pub(crate) pixel_filter_type: &'static str,
    /// Filter width, px (1).
    pub(crate) filter_width_px: f64,
    /// 0: camera rays see emission only (camsim's emission-only scenes).
    pub(crate) max_bounces: u32,
    /// `"Standard"`: no tone curve (EXR values are scene-linear anyway).
    pub(crate) view_transform: &'static str,
    /// View exposure, stops (0).
    pub(crate) exposure_stops: f64,
    /// `"32"`: float32 OpenEXR.
    pub(crate) color_depth: &'static str,
}

/// Camera data and pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct CameraOut {
    /// `"HORIZONTAL"`: the sensor width spans the image width.
    pub(crate) sensor_fit: &'static str,
    /// Sensor width, mm.
    pub(crate) sensor_width_mm: f64,
    /// Unused under HORIZONTAL fit; written as `sensor_width·H/W` for completeness.
    pub(crate) sensor_height_mm: f64,
    /// The framing distance d, mm.
    pub(crate) lens_mm: f64,
    /// Near clip, metres (1e-6: camsim does not clip).
    pub(crate) clip_start_m: f64,
    /// Far clip, metres (1e9).
    pub(crate) clip_end_m: f64,
    /// Depth of field on.
    pub(crate) use_dof: bool,
    /// Focus distance S1, metres.
    pub(crate) focus_distance_m: f64,
    /// `d/A`, so that Cycles' radius `lens/(2·fstop)` is A/2.
    pub(crate) aperture_fstop: f64,
    /// camsim's f-number `f/A`, for reference (not applied).
    pub(crate) f_number_camsim: f64,
    /// Blade count n, 0 for a circle.
    pub(crate) aperture_blades: u32,
    /// `rotation − π/n` (0 for a circle), radians.
    pub(crate) aperture_rotation_rad: f64,
    /// camsim's squeeze.
    pub(crate) aperture_ratio: f64,
    /// Row-major 4×4 `matrix_world` in Blender's Z-up coordinates.
    pub(crate) matrix_world: [[f64; 4]; 4],
}

/// Cycles' rolling shutter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct RollingOut {
    /// `"TOP"`: rows exposed from the top of the image down (the only type Cycles has).
    #[serde(rename = "type")]
    pub(crate) kind: &'static str,
    /// `E/T`: the fraction of the frame's shutter that one row is exposed.
    pub(crate) duration: f64,
}

/// Motion blur: the shutter in frames and camsim's clock.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct MotionOut {
    /// The frame at which Cycles' shutter opens (τ = 0).
    pub(crate) frame_start: i32,
    /// Always 1: τ = 1 is `frame_start + 1`.
    pub(crate) shutter_frames: f64,
    /// `"START"`.
    pub(crate) position: &'static str,
    /// camsim time at τ = 0, seconds.
    pub(crate) time_start_s: f64,
    /// camsim seconds per Cycles frame, T.
    pub(crate) seconds_per_frame: f64,
    /// CurveMapping points `(x, y)`, x in [0, 1], max y = 1: the compensating curve
    /// ([`super::cycles_shutter`]), not the scene's curve as drawn.
    pub(crate) curve_points: Vec<[f64; 2]>,
    /// How the curve and the frame's timing compensate Cycles' shutter table.
    pub(crate) shutter_table: ShutterTableOut,
    /// Cycles' rolling shutter, if the scene has one.
    pub(crate) rolling: Option<RollingOut>,
}

/// The compensation of Cycles' shutter table (`papers/cycles-conventions.md`, difference 5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct ShutterTableOut {
    /// The scene's curve as drawn (piecewise linear, max 1): what an uncompensated export
    /// writes.
    pub(crate) drawn_curve_points: Vec<[f64; 2]>,
    /// camsim unit time `(t − open)/(close − open)` at Cycles' τ = 0 (negative: the shutter is
    /// widened).
    pub(crate) unit_time_at_tau0: f64,
    /// camsim open intervals per Cycles shutter (> 1).
    pub(crate) unit_time_per_tau: f64,
    /// Flat shelf cells at each end of the table holding the mass Cycles never samples.
    pub(crate) shelf_cells: usize,
    /// The law Cycles realises from the table, replayed in `f32`, against camsim's.
    pub(crate) realised: RealisedLaw,
}

/// What an object looks like in Blender.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub(crate) enum GeometryOut {
    /// A mesh with vertices relative to the object's location.
    Mesh {
        /// Vertices, metres, Blender axes.
        vertices_m: Vec<[f64; 3]>,
        /// Faces as vertex indices (winding sets the normal).
        faces: Vec<Vec<u32>>,
    },
    /// A regular polygon `polygon_radius_m·(cos a·b1 + sin a·b2)`, a = 2πk/segments.
    Disk {
        /// Polygon sides.
        segments: u32,
        /// camsim's radius r, metres.
        radius_m: f64,
        /// Circumradius of the area-preserving polygon, metres.
        polygon_radius_m: f64,
        /// First in-plane axis (camsim's tangent basis), Blender axes.
        b1: [f64; 3],
        /// Second in-plane axis, `n × b1`.
        b2: [f64; 3],
    },
    /// A point-cloud point of this radius at the object's location.
    Sphere {
        /// Radius, metres.
        radius_m: f64,
    },
}

/// Emitted radiance.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum EmissionOut {
    /// Constant radiance, W·sr⁻¹·m⁻² per channel.
    Rgb([f64; 3]),
    /// Cell `(floor(p·s_axis/size), floor(p·t_axis/size))` of the object-space point p; color0
    /// where the sum is even.
    Checkerboard {
        /// Radiance of even cells.
        color0: [f64; 3],
        /// Radiance of odd cells.
        color1: [f64; 3],
        /// Cell edge, metres.
        size_m: f64,
        /// Unit axis of the cell coordinate s, Blender axes.
        s_axis: [f64; 3],
        /// Unit axis of the cell coordinate t, Blender axes.
        t_axis: [f64; 3],
    },
}

/// One object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct ObjectOut {
    /// Blender object name (`camsim_object_<i>`).
    pub(crate) name: String,
    /// Where it came from in the camsim scene (`objects[3]`).
    pub(crate) json_path: String,
    /// Its geometry.
    pub(crate) geometry: GeometryOut,
    /// Location at τ = 0 (Blender coordinates, metres).
    pub(crate) location_m: [f64; 3],
    /// Location at τ = 1 for a moving object.
    pub(crate) location_end_m: Option<[f64; 3]>,
    /// Its emission (one-sided).
    pub(crate) emission: EmissionOut,
}

/// The complete scene in Blender's terms (`--format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct BlenderScene {
    /// [`CYCLES_EXPORTER_VERSION`].
    pub(crate) exporter_version: &'static str,
    /// `BLENDER_VERSION`.
    pub(crate) blender_version: &'static str,
    /// The scene file it came from.
    pub(crate) source: String,
    /// Render and film settings.
    pub(crate) render: RenderOut,
    /// Camera.
    pub(crate) camera: CameraOut,
    /// World background colour, strength 1.
    pub(crate) world_rgb: [f64; 3],
    /// Motion blur, when an object moves under a shutter.
    pub(crate) motion: Option<MotionOut>,
    /// Objects.
    pub(crate) objects: Vec<ObjectOut>,
}

fn unsupported(path: impl Into<String>, what: impl Into<String>) -> ExportError {
    ExportError::Unsupported {
        path: path.into(),
        what: what.into(),
    }
}

/// camsim world → Blender world.
#[must_use]
pub(crate) fn to_blender(p: DVec3) -> DVec3 {
    DVec3::new(p.x, -p.z, p.y)
}

fn arr(p: DVec3) -> [f64; 3] {
    p.to_array()
}

/// `matrix_world` of the Blender camera, row-major, Blender coordinates.
#[must_use]
pub(crate) fn camera_matrix_world(
    right: DVec3,
    image_up: DVec3,
    forward: DVec3,
    position: DVec3,
) -> [[f64; 4]; 4] {
    let (r, u, b, p) = (
        to_blender(right),
        to_blender(image_up),
        to_blender(-forward),
        to_blender(position),
    );
    [
        [r.x, u.x, b.x, p.x],
        [r.y, u.y, b.y, p.y],
        [r.z, u.z, b.z, p.z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Cycles' `aperture_rotation` for camsim's vertex-0 angle `rotation_rad` of an n-gon:
/// `rotation − π/n`, wrapped into `[0, 2π/n)` (an n-gon is symmetric under 2π/n).
#[must_use]
pub(crate) fn cycles_blade_rotation_rad(rotation_rad: f64, blades: u32) -> f64 {
    let step = std::f64::consts::TAU / f64::from(blades);
    (rotation_rad - 0.5 * step).rem_euclid(step)
}

/// Circumradius over r of the regular N-gon with the disk's area: `sqrt(2π/(N·sin(2π/N)))`.
#[must_use]
pub(crate) fn disk_polygon_radius(segments: u32) -> f64 {
    let a = std::f64::consts::TAU / f64::from(segments);
    (a / a.sin()).sqrt()
}

/// Blender's largest `aperture_blades`.
pub(crate) const MAX_BLADES: u32 = 16;

/// The camera in Blender's terms. Refuses, with the JSON path, a focal sphere, vignetting,
/// rounded or arbitrary convex apertures and more than `MAX_BLADES` blades.
///
/// Blender requires `sensor_width` and `lens` ≥ 1 mm; both are scaled by the same factor when
/// needed (the angle of view and, through `aperture_fstop = lens/A`, the lens radius are kept).
pub(crate) fn camera(c: &CameraDesc) -> Result<CameraOut, ExportError> {
    if c.lens_system.is_some() {
        return Err(unsupported(
            "camera.lens_system",
            "a real lens system (Cycles' camera is a thin lens; camsim will not substitute one)",
        ));
    }
    if c.focus_surface != FocusSurface::Plane {
        return Err(unsupported(
            "camera.focus_surface",
            "a focal sphere (Cycles focuses on a plane)",
        ));
    }
    if c.vignetting || c.vignetting_model.is_some() {
        return Err(unsupported(
            "camera.vignetting",
            "vignetting: cos⁴, exact or lens-barrel rims (Cycles weights every camera ray by 1)",
        ));
    }
    let (blades, rotation) = match c.aperture.spec().shape {
        ShapeSpec::Circle => (0, 0.0),
        ShapeSpec::Polygon { blades, .. } if blades > MAX_BLADES => {
            return Err(unsupported(
                "camera.aperture.blades",
                format!("{blades} blades (Blender's aperture_blades is at most {MAX_BLADES})"),
            ));
        }
        ShapeSpec::Polygon {
            blades,
            rotation_deg,
        } => (
            blades,
            cycles_blade_rotation_rad(rotation_deg.to_radians(), blades),
        ),
        ShapeSpec::Rounded { .. } | ShapeSpec::Convex { .. } => {
            return Err(unsupported(
                "camera.aperture.shape",
                "a rounded or arbitrary convex aperture (Cycles' thin lens takes a circle or \
                 regular blades; camsim will not approximate it)",
            ));
        }
    };
    let f = &c.frame;
    let d_mm = c.framing.sensor_distance_m(&c.lens) * 1e3;
    let w_mm = c.sensor_width_m * 1e3;
    let scale = 1.0_f64.max(1.0 / w_mm).max(1.0 / d_mm);
    let lens_mm = d_mm * scale;
    Ok(CameraOut {
        sensor_fit: "HORIZONTAL",
        sensor_width_mm: w_mm * scale,
        sensor_height_mm: c.sensor_height_m() * 1e3 * scale,
        lens_mm,
        clip_start_m: CLIP_START_M,
        clip_end_m: CLIP_END_M,
        use_dof: true,
        focus_distance_m: c.lens.focus_distance_m(),
        aperture_fstop: lens_mm * 1e-3 / c.lens.aperture_diameter_m(),
        f_number_camsim: c.lens.f_number(),
        aperture_blades: blades,
        aperture_rotation_rad: rotation,
        aperture_ratio: c.aperture.squeeze(),
        matrix_world: camera_matrix_world(f.right(), f.image_up(), f.forward(), f.position_m()),
    })
}

/// The camsim curve as CurveMapping points (piecewise linear, max 1).
#[must_use]
pub(crate) fn curve_points(curve: &ShutterCurve) -> Vec<[f64; 2]> {
    let pts: Vec<[f64; 2]> = match curve {
        ShutterCurve::Box => vec![[0.0, 1.0], [1.0, 1.0]],
        ShutterCurve::Triangle(t) => {
            let p = t.peak();
            let mut v = vec![[0.0, if p == 0.0 { 1.0 } else { 0.0 }]];
            if p > 0.0 && p < 1.0 {
                v.push([p, 1.0]);
            }
            v.push([1.0, if p == 1.0 { 1.0 } else { 0.0 }]);
            v
        }
        ShutterCurve::Trapezoid(t) => {
            let (r, f) = (t.rise(), t.fall());
            let mut v = vec![[0.0, if r == 0.0 { 1.0 } else { 0.0 }]];
            if r > 0.0 {
                v.push([r, 1.0]);
            }
            if f > 0.0 && 1.0 - f > r {
                v.push([1.0 - f, 1.0]);
            }
            v.push([1.0, if f == 0.0 { 1.0 } else { 0.0 }]);
            v
        }
        ShutterCurve::Tabulated(t) => {
            let vals = t.values();
            let m = (vals.len() - 1) as f64;
            let top = vals.iter().copied().fold(0.0, f64::max);
            vals.iter()
                .enumerate()
                .map(|(i, &y)| [i as f64 / m, y / top])
                .collect()
        }
    };
    pts
}

fn motion_out(scene: &Scene) -> Result<Option<MotionOut>, ExportError> {
    let any_moving = scene
        .objects
        .iter()
        .any(|o| o.velocity_m_per_s != DVec3::ZERO);
    let Some(shutter) = scene.camera.shutter.as_ref() else {
        return Ok(None);
    };
    if !any_moving {
        return Ok(None);
    }
    let table = cycles_shutter::compensated(shutter.curve().unit());
    if table.law.max_cdf_error > cycles_shutter::MAX_CDF_ERROR {
        return Err(unsupported(
            "camera.shutter.curve",
            format!(
                "a shutter curve finer than Cycles' 256-entry shutter table resolves (realised \
                 time CDF off by {:.2e}, more than one entry's {:.2e})",
                table.law.max_cdf_error,
                cycles_shutter::MAX_CDF_ERROR
            ),
        ));
    }
    let (time_start_s, seconds_per_frame, rolling) =
        timing(shutter, &table, scene.camera.rolling.as_ref())?;
    Ok(Some(MotionOut {
        frame_start: 1,
        shutter_frames: 1.0,
        position: "START",
        time_start_s,
        seconds_per_frame,
        shutter_table: ShutterTableOut {
            drawn_curve_points: curve_points(shutter.curve()),
            unit_time_at_tau0: table.unit_time_at_tau0,
            unit_time_per_tau: table.unit_time_per_tau,
            shelf_cells: cycles_shutter::SHELF_CELLS,
            realised: table.law,
        },
        curve_points: table.curve_points,
        rolling,
    }))
}

/// `(t_start, T, rolling)` for a shutter, its compensating table and an optional rolling shutter
/// over its image rows.
///
/// The table realises camsim's law over Cycles' normalised τ: unit time `x = x₀ + τ·s`
/// (`x₀ = unit_time_at_tau0`, `s = unit_time_per_tau`), camsim time `open + E·x`. Without a
/// rolling shutter, `t_start = open + E·x₀` and `T = E·s`. Cycles ("TOP", duration D) exposes
/// raster row r from the top at frame time `τ·D + (1 − D)(r + 1)/H` (`kernel/camera/camera.h`:
/// `s = 1 − y/H` with the integer raster y counted from the bottom); camsim's row r at
/// `open + E·(x₀ + τ·s) + δ`, `δ = R·r/(H − 1)`. Equal for every τ and r iff `D·T = E·s`,
/// `(1 − D)·T/H = R/(H − 1)` and `t_start + (1 − D)·T/H = open + E·x₀`.
fn timing(
    shutter: &Shutter,
    table: &cycles_shutter::ShutterTable,
    rolling: Option<&RollingShutter>,
) -> Result<(f64, f64, Option<RollingOut>), ExportError> {
    let exposed = shutter.duration_s() * table.unit_time_per_tau;
    let start = shutter.open_s() + shutter.duration_s() * table.unit_time_at_tau0;
    match rolling {
        Some(r) if r.direction() != ReadoutDirection::TopToBottom => Err(unsupported(
            "camera.shutter.rolling.direction",
            "a bottom-to-top rolling shutter (Cycles' only rolling type, TOP, exposes the top row \
             first)",
        )),
        Some(r) if r.readout_s() > 0.0 && r.rows() > 1 => {
            let per_row = r.readout_s() / f64::from(r.rows() - 1);
            let t = exposed + per_row * f64::from(r.rows());
            Ok((
                start - per_row,
                t,
                Some(RollingOut {
                    kind: "TOP",
                    duration: exposed / t,
                }),
            ))
        }
        _ => Ok((start, exposed, None)),
    }
}

fn emission_out(
    t: &Texture,
    axes: Option<(DVec3, DVec3)>,
    path: &str,
) -> Result<EmissionOut, ExportError> {
    match *t {
        Texture::Constant(c) => Ok(EmissionOut::Rgb(arr(c))),
        Texture::Checkerboard {
            color0,
            color1,
            size_m,
        } => {
            let (s, t) = axes.ok_or_else(|| {
                unsupported(
                    format!("{path}.emission"),
                    "a checkerboard on this object type",
                )
            })?;
            Ok(EmissionOut::Checkerboard {
                color0: arr(color0),
                color1: arr(color1),
                size_m,
                s_axis: arr(to_blender(s)),
                t_axis: arr(to_blender(t)),
            })
        }
    }
}

/// camsim's disk/plane tangent basis (`render::primitives::tangent_basis`) in f64.
fn tangent_basis(n: DVec3) -> (DVec3, DVec3) {
    let a = n.abs();
    let e = if a.x <= a.y && a.x <= a.z {
        DVec3::X
    } else if a.y <= a.z {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let b1 = n.cross(e).normalize();
    (b1, n.cross(b1))
}

/// Distance from `p` to the segment `a..b`.
fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * s - p).length()
}

fn objects_out(scene: &Scene, motion: Option<&MotionOut>) -> Result<Vec<ObjectOut>, ExportError> {
    if !scene.lights.is_empty() {
        return Err(unsupported(
            "lights",
            "lights (the exporter writes emission-only scenes)",
        ));
    }
    let cam_pos = scene.camera.frame.position_m();
    let mut out = Vec::with_capacity(scene.objects.len());
    for (i, o) in scene.objects.iter().enumerate() {
        let path = format!("objects[{i}]");
        if o.albedo.is_some() {
            return Err(unsupported(
                format!("{path}.albedo"),
                "a lit albedo surface (the exporter writes emission-only scenes)",
            ));
        }
        let (center, geometry, axes) = match &o.shape {
            Shape::Rectangle { center, u, v } => {
                let (ub, vb) = (to_blender(*u), to_blender(*v));
                let verts = [-ub - vb, ub - vb, ub + vb, -ub + vb].map(arr).to_vec();
                let g = GeometryOut::Mesh {
                    vertices_m: verts,
                    faces: vec![vec![0, 1, 2, 3]],
                };
                (*center, g, Some((u.normalize(), v.normalize())))
            }
            Shape::Disk {
                center,
                normal,
                radius,
            } => {
                let (b1, b2) = tangent_basis(normal.normalize());
                let g = GeometryOut::Disk {
                    segments: DISK_SEGMENTS,
                    radius_m: *radius,
                    polygon_radius_m: radius * disk_polygon_radius(DISK_SEGMENTS),
                    b1: arr(to_blender(b1)),
                    b2: arr(to_blender(b2)),
                };
                (*center, g, Some((b1, b2)))
            }
            Shape::Sphere { center, radius } => {
                let (t0, t1) = motion.map_or((0.0, 0.0), |m| {
                    (m.time_start_s, m.time_start_s + m.seconds_per_frame)
                });
                let v = o.velocity_m_per_s;
                if segment_distance(cam_pos, *center + v * t0, *center + v * t1) <= *radius {
                    return Err(unsupported(
                        format!("{path}.radius_m"),
                        "a sphere that encloses the camera (Cycles points are seen from outside only)",
                    ));
                }
                (
                    *center,
                    GeometryOut::Sphere { radius_m: *radius },
                    Some((DVec3::X, DVec3::Z)),
                )
            }
            Shape::Plane { .. } | Shape::Box { .. } | Shape::Sdf(_) => {
                return Err(unsupported(
                    format!("{path}.type"),
                    "this object type (exportable to Cycles: sphere, rectangle, disk)",
                ));
            }
        };
        let v = o.velocity_m_per_s;
        let (loc, loc_end) = match motion {
            Some(m) if v != DVec3::ZERO => (
                center + v * m.time_start_s,
                Some(arr(to_blender(
                    center + v * (m.time_start_s + m.seconds_per_frame),
                ))),
            ),
            _ => (
                center + v * scene.camera.shutter.as_ref().map_or(0.0, Shutter::open_s),
                None,
            ),
        };
        out.push(ObjectOut {
            name: format!("camsim_object_{i}"),
            json_path: path.clone(),
            geometry,
            location_m: arr(to_blender(loc)),
            location_end_m: loc_end,
            emission: emission_out(&o.emission, axes, &path)?,
        });
    }
    Ok(out)
}

/// Map a validated scene. Anything Cycles cannot express is an [`ExportError::Unsupported`]
/// naming its JSON path.
pub(crate) fn blender_scene(scene: &Scene, source: &str) -> Result<BlenderScene, ExportError> {
    let camera = camera(&scene.camera)?;
    let motion = motion_out(scene)?;
    let objects = objects_out(scene, motion.as_ref())?;
    Ok(BlenderScene {
        exporter_version: CYCLES_EXPORTER_VERSION,
        blender_version: BLENDER_VERSION,
        source: source.to_string(),
        render: RenderOut {
            resolution_x: scene.camera.width_px,
            resolution_y: scene.camera.height_px,
            samples: scene.render.spp,
            seed: scene.render.seed % SEED_MODULUS,
            pixel_filter_type: "BOX",
            filter_width_px: 1.0,
            max_bounces: 0,
            view_transform: "Standard",
            exposure_stops: 0.0,
            color_depth: "32",
        },
        camera,
        world_rgb: arr(scene.background),
        motion,
        objects,
    })
}

fn json_err(e: serde_json::Error) -> ExportError {
    ExportError::Field {
        path: "$".into(),
        message: e.to_string(),
    }
}

/// `--format json`: the `BlenderScene` as pretty JSON.
pub fn export_json(scene: &Scene, source: &str) -> Result<String, ExportError> {
    serde_json::to_string_pretty(&blender_scene(scene, source)?)
        .map(|s| s + "\n")
        .map_err(json_err)
}

/// `--format bpy`: a Python script that builds the scene in `bpy.context.scene` when run with
/// Blender's Python (`python script.py` with bpy installed, or `blender -b -P script.py`).
pub fn export_bpy(scene: &Scene, source: &str) -> Result<String, ExportError> {
    let d = blender_scene(scene, source)?;
    let json = serde_json::to_string(&d)
        .map_err(json_err)?
        .replace('\'', "\\u0027");
    Ok(format!(
        "# Blender/Cycles scene generated by `camsim export cycles` (exporter version {v}, verified \
         with Blender {bv}) from {src}.\n\
         # Run with Blender's Python; it replaces the open file with this scene. Then set\n\
         # bpy.context.scene.render.filepath and call bpy.ops.render.render(write_still=True).\n\
         # Mapping and its verification: papers/cycles-conventions.md.\n\
         import json\n\n\
         SCENE = json.loads(r'''{json}''')\n\n\
         {builder}\n\
         build(SCENE)\n",
        v = d.exporter_version,
        bv = BLENDER_VERSION,
        src = d.source.replace('\n', " "),
        builder = BUILDER_PY,
    ))
}

#[cfg(test)]
#[path = "cycles_tests.rs"]
mod tests;
