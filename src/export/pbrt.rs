//! pbrt-v4 export: `Camera "perspective"` plus emitting shapes. **Not verified by a pbrt render**
//! (no pbrt-v4 here); the camera block is checked against pbrt-v4's documented conventions by unit
//! tests of the numbers it writes. See `papers/mitsuba-conventions.md` § pbrt-v4.
//!
//! - pbrt's `fov` is the angle of the **shorter** image axis; `screenwindow` is written explicitly as
//!   pbrt's default for the aspect ratio, so pixels are square.
//! - pbrt's camera +x is image **right** where Mitsuba's is image left: the same `LookAt` renders
//!   the mirror image. `Scale -1 1 1` before `LookAt` undoes it, so world +x appears on the image
//!   left as in camsim and Mitsuba.
//! - `lensradius = A/2`, `focaldistance = S1` (a plane, as in camsim).
//! - pbrt's diffuse area light takes no texture, so a checkerboard is written as one quad per cell
//!   (clipped to the rectangle): exact, not approximated.

use super::camera::CameraMapping;
use super::input::{Emission, ExportScene, Object, TargetCamera};
use super::{EXPORTER_VERSION, ExportError};
use crate::camera::CameraDesc;
use glam::DVec3;
use std::fmt::Write;

/// Most quads a checkerboard may expand into.
pub(crate) const MAX_CELLS: usize = 100_000;

fn v3(p: DVec3) -> String {
    format!("{:?} {:?} {:?}", p.x, p.y, p.z)
}

fn rgb(c: &[f64; 3]) -> String {
    format!("\"rgb L\" [ {:?} {:?} {:?} ]", c[0], c[1], c[2])
}

/// A quad `center ± a ± b` with emission `c`, normal `n` (explicit normals fix its facing).
fn quad(out: &mut String, center: DVec3, a: DVec3, b: DVec3, n: DVec3, c: &[f64; 3]) {
    let p = [
        center - a - b,
        center + a - b,
        center + a + b,
        center - a + b,
    ];
    let _ = writeln!(
        out,
        "AttributeBegin\n  AreaLightSource \"diffuse\" {}",
        rgb(c)
    );
    let _ = writeln!(out, "  Material \"diffuse\" \"rgb reflectance\" [ 0 0 0 ]");
    let _ = writeln!(
        out,
        "  Shape \"trianglemesh\" \"integer indices\" [ 0 1 2 0 2 3 ]\n    \"point3 P\" [ {} ]\n    \"normal N\" [ {} ]\nAttributeEnd",
        p.map(v3).join("  "),
        [n; 4].map(v3).join("  ")
    );
}

/// Cell edges along one half-extent `h` for cell size `s`: the clipped interval ends in [−h, h].
fn cell_edges(h: f64, s: f64) -> Vec<f64> {
    let mut e = vec![-h];
    let mut k = (-h / s).floor() + 1.0;
    while k * s < h {
        e.push(k * s);
        k += 1.0;
    }
    e.push(h);
    e
}

fn rectangle(
    out: &mut String,
    center: DVec3,
    u: DVec3,
    v: DVec3,
    e: &Emission,
    path: &str,
) -> Result<(), ExportError> {
    let n = u.cross(v).normalize();
    match e {
        Emission::Rgb(c) => quad(out, center, u, v, n, c),
        Emission::Checkerboard {
            color0,
            color1,
            size_m,
        } => {
            let (hu, hv) = (u.length(), v.length());
            let (eu, ev) = (cell_edges(hu, *size_m), cell_edges(hv, *size_m));
            if (eu.len() - 1) * (ev.len() - 1) > MAX_CELLS {
                return Err(ExportError::Field {
                    path: format!("{path}.emission.checkerboard.size_m"),
                    message: format!("more than {MAX_CELLS} cells for pbrt's per-cell quads"),
                });
            }
            let (du, dv) = (u / hu, v / hv);
            for w in eu.windows(2) {
                for z in ev.windows(2) {
                    let (s, t) = (0.5 * (w[0] + w[1]), 0.5 * (z[0] + z[1]));
                    let i = (s / size_m).floor() as i64;
                    let j = (t / size_m).floor() as i64;
                    let c = if (i + j).rem_euclid(2) == 0 {
                        color0
                    } else {
                        color1
                    };
                    let cc = center + du * s + dv * t;
                    quad(
                        out,
                        cc,
                        du * (0.5 * (w[1] - w[0])),
                        dv * (0.5 * (z[1] - z[0])),
                        n,
                        c,
                    );
                }
            }
        }
    }
    Ok(())
}

fn constant(e: &Emission, path: &str) -> Result<[f64; 3], ExportError> {
    match e {
        Emission::Rgb(c) => Ok(*c),
        Emission::Checkerboard { .. } => Err(ExportError::Unsupported {
            path: format!("{path}.emission"),
            what: "a checkerboard on a sphere or disk".into(),
        }),
    }
}

/// What pbrt-v4's `perspective` camera expresses: `lensradius` and `focaldistance`, a disk
/// (concentric mapping) focused on a plane. Its only aperture images belong to the `realistic`
/// camera, which camsim does not write.
pub(crate) const PBRT_CAMERA: TargetCamera = TargetCamera {
    renderer: "pbrt-v4",
    polygon_blades: false,
    squeeze: false,
    focal_sphere: false,
    lens_file: true,
};

/// pbrt-v4 `realistic` camera parameters for a real lens.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RealisticParams {
    /// The lens file, as camsim resolved it.
    pub(crate) lens_file: String,
    /// The stop's diameter, mm (`aperturediameter`; pbrt clamps it to the file's).
    pub(crate) aperture_diameter_mm: f64,
    /// pbrt's `focusdistance`, metres: from the **film** to the plane in focus,
    /// `s + (z_H' − z_H) + s'` with camsim's `s` from `H` and `s' = f·s/(s − f)` behind `H'`.
    pub(crate) focus_distance_m: f64,
}

/// The `realistic` parameters of `real` focused at `focus_distance_m` from `H`.
#[must_use]
pub(crate) fn realistic_camera(
    real: &crate::camera::RealLens,
    focus_distance_m: f64,
) -> RealisticParams {
    let sys = real.system();
    let c = sys.cardinal_points();
    let film_to_h_prime_mm = real.film_z_mm() - c.rear_principal_z_mm;
    let h_gap_mm = c.rear_principal_z_mm - c.front_principal_z_mm;
    RealisticParams {
        lens_file: real
            .source()
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
        aperture_diameter_mm: sys.interfaces()[sys.stop_index()].aperture_diameter_mm,
        focus_distance_m: focus_distance_m + (h_gap_mm + film_to_h_prime_mm) * 1e-3,
    }
}

/// The pbrt-v4 scene text.
pub fn export(scene: &ExportScene, source: &str) -> Result<String, ExportError> {
    let cam_in = &scene.camera;
    scene.refuse(&PBRT_CAMERA)?;
    // The CLI reads pbrt scenes emission-only; a library caller may hand a lit one.
    scene.refuse_lit()?;
    if let Some(p) = scene.moving.first() {
        return Err(ExportError::Unsupported {
            path: p.clone(),
            what: "object motion (not written by camsim's pbrt exporter)".into(),
        });
    }
    let cam = CameraMapping::new(cam_in);
    let [w, h] = cam.resolution_px;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# pbrt-v4 scene generated by `camsim export pbrt` (exporter version {EXPORTER_VERSION}) from {source}"
    );
    let _ = writeln!(
        out,
        "# Mirror: pbrt's camera +x is image right; Scale -1 1 1 puts world +x on the image left as in camsim."
    );
    let film_extra = camera(&mut out, cam_in, &cam);
    let _ = writeln!(
        out,
        "Film \"rgb\" \"integer xresolution\" [ {w} ] \"integer yresolution\" [ {h} ] \"string filename\" [ \"camsim.exr\" ]{film_extra}"
    );
    let _ = writeln!(
        out,
        "PixelFilter \"box\" \"float xradius\" [ 0.5 ] \"float yradius\" [ 0.5 ]"
    );
    let _ = writeln!(
        out,
        "Sampler \"independent\" \"integer pixelsamples\" [ {} ] \"integer seed\" [ {} ]",
        scene.spp, scene.seed
    );
    let _ = writeln!(
        out,
        "Integrator \"path\" \"integer maxdepth\" [ 1 ]\nWorldBegin"
    );
    if scene.background != [0.0; 3] {
        let _ = writeln!(out, "LightSource \"infinite\" {}", rgb(&scene.background));
    }
    for (i, obj) in scene.objects.iter().enumerate() {
        object(&mut out, obj, &format!("objects[{i}]"))?;
    }
    Ok(out)
}

/// The camera lines (transform and `Camera`); returns the `Film` line's extra parameters.
fn camera(out: &mut String, cam_in: &CameraDesc, cam: &CameraMapping) -> String {
    let (shutter_open_s, shutter_close_s) = cam_in.shutter_interval_s();
    let [w, h] = cam.resolution_px;
    let aspect = f64::from(w) / f64::from(h);
    let (fov, window) = if aspect >= 1.0 {
        (cam.fov_y_deg, [-aspect, aspect, -1.0, 1.0])
    } else {
        (cam.fov_x_deg, [-1.0, 1.0, -1.0 / aspect, 1.0 / aspect])
    };
    let _ = writeln!(out, "Scale -1 1 1");
    let target = cam.position + cam.forward;
    let _ = writeln!(
        out,
        "LookAt {}  {}  {}",
        v3(cam.position),
        v3(target),
        v3(cam.image_up)
    );
    if let Some(real) = &cam_in.lens_system {
        let p = realistic_camera(real, cam_in.lens.focus_distance_m());
        let _ = writeln!(
            out,
            "Camera \"realistic\" \"string lensfile\" [ \"{}\" ] \"float aperturediameter\" [ {:?} ] \"float focusdistance\" [ {:?} ]\n    \"float shutteropen\" [ {:?} ] \"float shutterclose\" [ {:?} ]",
            p.lens_file,
            p.aperture_diameter_mm,
            p.focus_distance_m,
            shutter_open_s,
            shutter_close_s.max(shutter_open_s)
        );
        let s = cam_in.sensor();
        format!(
            " \"float diagonal\" [ {:?} ]",
            s.sensor_width_m.hypot(s.height_m()) * 1e3
        )
    } else {
        let _ = writeln!(
            out,
            "Camera \"perspective\" \"float fov\" [ {fov:?} ] \"float lensradius\" [ {:?} ] \"float focaldistance\" [ {:?} ]\n    \"float screenwindow\" [ {:?} {:?} {:?} {:?} ]\n    \"float shutteropen\" [ {:?} ] \"float shutterclose\" [ {:?} ]",
            cam.lens_radius_m,
            cam.focus_distance_m,
            window[0],
            window[1],
            window[2],
            window[3],
            shutter_open_s,
            shutter_close_s.max(shutter_open_s)
        );
        String::new()
    }
}

/// One object's lines.
fn object(out: &mut String, obj: &Object, path: &str) -> Result<(), ExportError> {
    match obj {
        Object::Rectangle {
            center,
            u,
            v,
            emission,
        } => rectangle(out, *center, *u, *v, emission, path)?,
        Object::Disk {
            center,
            normal,
            radius_m,
            emission,
        } => {
            let c = constant(emission, path)?;
            let (t1, t2) = normal.any_orthonormal_pair();
            let m = [t1, t2, *normal, *center];
            // pbrt's ConcatTransform lists the matrix column by column.
            let cols: Vec<String> = m
                .iter()
                .zip([0.0, 0.0, 0.0, 1.0])
                .map(|(c, w)| format!("{} {w:?}", v3(*c)))
                .collect();
            let _ = writeln!(
                out,
                "AttributeBegin\n  ConcatTransform [ {} ]\n  AreaLightSource \"diffuse\" {}\n  Material \"diffuse\" \"rgb reflectance\" [ 0 0 0 ]\n  Shape \"disk\" \"float radius\" [ {radius_m:?} ]\nAttributeEnd",
                cols.join("  "),
                rgb(&c)
            );
        }
        Object::Sphere {
            center,
            radius_m,
            emission,
        } => {
            let c = constant(emission, path)?;
            let _ = writeln!(
                out,
                "AttributeBegin\n  Translate {}\n  AreaLightSource \"diffuse\" {}\n  Material \"diffuse\" \"rgb reflectance\" [ 0 0 0 ]\n  Shape \"sphere\" \"float radius\" [ {radius_m:?} ]\nAttributeEnd",
                v3(*center),
                rgb(&c)
            );
        }
    }
    Ok(())
}
