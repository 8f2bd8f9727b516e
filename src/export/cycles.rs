//! Blender/Cycles camera export: the parameters as JSON plus a bpy snippet that applies them.
//! **Not verified by a Blender render** (no Blender here); unit tests check the arithmetic.
//!
//! - Blender's world is right-handed and Z-up; camsim's scenes are right-handed with the scene's
//!   own `up`. Coordinates are rotated by +90° about x, `(x, y, z) ↦ (x, −z, y)`, a proper rotation,
//!   so the picture is unchanged (no mirror).
//! - A Blender camera looks down its local −Z with +Y up and +X image right: `matrix_world` columns
//!   are `(right, image_up, −forward, position)`.
//! - `sensor_fit = HORIZONTAL`, `lens` = the framing distance d in mm (v under physical framing,
//!   f under focal_length), so the angle of view is camsim's.
//! - Cycles derives the aperture radius as `lens / (2·fstop)`; with `lens = d`, the exported
//!   `aperture_fstop = d / A` keeps the radius `A/2`. (`f_number_camsim` is also given.)
//! - `aperture_blades` (0 = circle), `aperture_rotation` in radians, `aperture_ratio` = squeeze.
//! - Shutter: Cycles measures it in frames; given as seconds and as frames at `fps`.

use super::camera::CameraMapping;
use super::input::{ExportScene, TargetCamera};
use super::{EXPORTER_VERSION, ExportError};
use crate::sampling::aperture::ShapeSpec;
use glam::DVec3;
use serde::Serialize;

/// Frame rate assumed for the shutter in frames.
pub const FPS: f64 = 24.0;

/// The Cycles camera parameters.
#[derive(Debug, Clone, Serialize)]
pub struct CyclesCamera {
    /// [`EXPORTER_VERSION`] of the exporter that wrote it.
    pub exporter_version: &'static str,
    /// The scene file it was exported from (as given).
    pub source: String,
    /// Image width, px.
    pub resolution_x: u32,
    /// Image height, px.
    pub resolution_y: u32,
    /// Blender's `sensor_fit`: always `"HORIZONTAL"` (the sensor width is camsim's).
    pub sensor_fit: &'static str,
    /// Sensor width, mm.
    pub sensor_width_mm: f64,
    /// Blender's `lens`: camsim's framing distance d, mm (v physical, f focal-length framing).
    pub lens_mm: f64,
    /// Horizontal angle of view, degrees (for checking; Blender derives it from `lens`).
    pub angle_of_view_x_deg: f64,
    /// `dof.use_dof`: always true.
    pub dof_use: bool,
    /// Distance of the plane in focus from the lens, metres.
    pub focus_distance_m: f64,
    /// Cycles' `aperture_fstop = d / A`, so that its radius `lens/(2·fstop)` is camsim's `A/2`.
    pub aperture_fstop: f64,
    /// camsim's own f-number `f / A` (differs from `aperture_fstop` when d ≠ f).
    pub f_number_camsim: f64,
    /// Number of blades; 0 for a circular aperture.
    pub aperture_blades: u32,
    /// Blade rotation, radians.
    pub aperture_rotation_rad: f64,
    /// Cycles' `aperture_ratio`: camsim's anamorphic squeeze (1 = none).
    pub aperture_ratio: f64,
    /// Row-major 4×4 `matrix_world` in Blender's Z-up coordinates.
    pub matrix_world: [[f64; 4]; 4],
    /// Shutter opening time, seconds.
    pub shutter_open_s: f64,
    /// Shutter closing time, seconds.
    pub shutter_close_s: f64,
    /// Shutter duration in frames at [`Self::fps`] (Cycles' `motion_blur_shutter`).
    pub shutter_frames_at_fps: f64,
    /// Frame rate the shutter is measured at, frames per second ([`FPS`]).
    pub fps: f64,
    /// Whether a Blender render verified this mapping (false: no Blender here).
    pub verified_by_render: bool,
}

fn to_blender(p: DVec3) -> DVec3 {
    DVec3::new(p.x, -p.z, p.y)
}

/// What Cycles' thin-lens camera expresses: blade count, rotation and ratio (or a circle), focused
/// on a plane. Rounded or arbitrary convex apertures are refused.
pub const CYCLES_CAMERA: TargetCamera = TargetCamera {
    renderer: "Cycles",
    polygon_blades: true,
    squeeze: true,
    focal_sphere: false,
};

/// Build the parameters.
pub fn camera(scene: &ExportScene, source: &str) -> Result<CyclesCamera, ExportError> {
    let c = &scene.camera;
    scene.refuse(&CYCLES_CAMERA)?;
    let m = CameraMapping::new(c);
    let (blades, rot_deg) = match c.aperture.spec().shape {
        ShapeSpec::Polygon {
            blades,
            rotation_deg,
        } => (blades, rotation_deg),
        _ => (0, 0.0),
    };
    let ratio = c.aperture.squeeze();
    let (shutter_open_s, shutter_close_s) = c.shutter_interval_s();
    let (r, u, b, p) = (
        to_blender(m.right),
        to_blender(m.image_up),
        to_blender(-m.forward),
        to_blender(m.position),
    );
    let matrix_world = [
        [r.x, u.x, b.x, p.x],
        [r.y, u.y, b.y, p.y],
        [r.z, u.z, b.z, p.z],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let dur = (shutter_close_s - shutter_open_s).max(0.0);
    Ok(CyclesCamera {
        exporter_version: EXPORTER_VERSION,
        source: source.to_string(),
        resolution_x: m.resolution_px[0],
        resolution_y: m.resolution_px[1],
        sensor_fit: "HORIZONTAL",
        sensor_width_mm: c.sensor_width_m * 1e3,
        lens_mm: m.sensor_distance_m * 1e3,
        angle_of_view_x_deg: m.fov_x_deg,
        dof_use: true,
        focus_distance_m: c.lens.focus_distance_m(),
        aperture_fstop: m.sensor_distance_m / c.lens.aperture_diameter_m(),
        f_number_camsim: c.lens.f_number(),
        aperture_blades: blades,
        aperture_rotation_rad: rot_deg.to_radians(),
        aperture_ratio: ratio,
        matrix_world,
        shutter_open_s,
        shutter_close_s,
        shutter_frames_at_fps: dur * FPS,
        fps: FPS,
        verified_by_render: false,
    })
}

/// JSON text, then a bpy snippet as a trailing comment-free Python string.
pub fn export(scene: &ExportScene, source: &str, bpy: bool) -> Result<String, ExportError> {
    let cam = camera(scene, source)?;
    if !bpy {
        return serde_json::to_string_pretty(&cam)
            .map(|s| s + "\n")
            .map_err(|e| ExportError::Field {
                path: "$".into(),
                message: e.to_string(),
            });
    }
    let m: Vec<String> = cam
        .matrix_world
        .iter()
        .map(|r| format!("({:?}, {:?}, {:?}, {:?})", r[0], r[1], r[2], r[3]))
        .collect();
    Ok(format!(
        "# Blender/Cycles camera generated by `camsim export cycles` (exporter version {v}) from {src}\n\
         # Not verified by a Blender render; see papers/mitsuba-conventions.md.\n\
         import bpy\nfrom mathutils import Matrix\n\n\
         scene = bpy.context.scene\nscene.render.engine = 'CYCLES'\n\
         scene.render.resolution_x = {rx}\nscene.render.resolution_y = {ry}\nscene.render.resolution_percentage = 100\n\
         scene.render.fps = {fps}\nscene.render.motion_blur_shutter = {sh:?}\nscene.cycles.motion_blur_position = 'START'\n\
         cam_data = bpy.data.cameras.new('camsim')\ncam_data.sensor_fit = 'HORIZONTAL'\n\
         cam_data.sensor_width = {sw:?}\ncam_data.lens = {lens:?}\ncam_data.clip_start = 1e-4\n\
         cam_data.dof.use_dof = True\ncam_data.dof.focus_distance = {fd:?}\ncam_data.dof.aperture_fstop = {fs:?}\n\
         cam_data.dof.aperture_blades = {bl}\ncam_data.dof.aperture_rotation = {rot:?}\ncam_data.dof.aperture_ratio = {ratio:?}\n\
         cam = bpy.data.objects.new('camsim', cam_data)\nscene.collection.objects.link(cam)\n\
         cam.matrix_world = Matrix(({mw}))\nscene.camera = cam\n",
        v = cam.exporter_version,
        src = cam.source,
        rx = cam.resolution_x,
        ry = cam.resolution_y,
        fps = FPS as u32,
        sh = cam.shutter_frames_at_fps,
        sw = cam.sensor_width_mm,
        lens = cam.lens_mm,
        fd = cam.focus_distance_m,
        fs = cam.aperture_fstop,
        bl = cam.aperture_blades,
        rot = cam.aperture_rotation_rad,
        ratio = cam.aperture_ratio,
        mw = m.join(", ")
    ))
}
