//! `camera.lens_system` → [`RealLens`]: load the prescription, check it against the rest of the
//! camera, stop it down to the asked entrance pupil, focus it.

use super::SceneError;
use super::spec::{CameraSpec, LensSystemSpec};
use crate::camera::RealLens;
use crate::optics::lens_system::{Interface, LensSystem};
use crate::optics::{FocusSurface, Framing, ThinLens};
use crate::sampling::aperture::ShapeSpec;
use std::path::{Path, PathBuf};

const FIELD: &str = "camera.lens_system";
/// How far `camera.focal_length_mm` may be from the prescription's effective focal length.
pub const FOCAL_LENGTH_TOLERANCE: f64 = 0.01;

fn err<T>(path: &str, message: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError::Invalid {
        path: path.to_string(),
        message: message.into(),
    })
}

fn load(
    spec: &LensSystemSpec,
    dir: Option<&Path>,
) -> Result<(LensSystem, Option<PathBuf>), SceneError> {
    match spec {
        LensSystemSpec::File(name) => {
            let path = dir.map_or_else(|| PathBuf::from(name), |d| d.join(name));
            LensSystem::from_file(&path)
                .map(|s| (s, Some(path)))
                .or_else(|e| err(FIELD, e.to_string()))
        }
        LensSystemSpec::Rows(rows) => {
            let rows = rows.iter().copied().map(Interface::from_row).collect();
            LensSystem::new(rows)
                .map(|s| (s, None))
                .or_else(|e| err(FIELD, format!("row {e}").replace("row line ", "row ")))
        }
    }
}

/// The camera's real lens: `lens` carries the asked focal length, aperture and focus.
pub(super) fn real_lens(
    spec: &LensSystemSpec,
    dir: Option<&Path>,
    c: &CameraSpec,
    lens: &ThinLens,
    sensor_width_m: f64,
) -> Result<RealLens, SceneError> {
    if c.aperture.shape != ShapeSpec::Circle || c.aperture.squeeze != 1.0 {
        return err(
            "camera.aperture",
            "must be the default circle with a lens_system (its stop is circular)",
        );
    }
    if c.framing != Framing::Physical {
        return err(
            "camera.framing",
            "must be `physical` with a lens_system (focusing places the film)",
        );
    }
    if c.focus_surface != FocusSurface::Plane {
        return err("camera.focus_surface", "must be `plane` with a lens_system");
    }
    let (system, source) = load(spec, dir)?;
    let card = system.cardinal_points();
    let f_mm = lens.focal_length_m() * 1e3;
    if ((f_mm - card.efl_mm) / card.efl_mm).abs() > FOCAL_LENGTH_TOLERANCE {
        return err(
            "camera.focal_length_mm",
            format!(
                "must match the lens system's effective focal length {} mm within 1 %, got {f_mm}",
                card.efl_mm
            ),
        );
    }
    // The entrance pupil scales linearly with the stop (paraxial): stop down by the ratio.
    let asked_mm = lens.aperture_diameter_m() * 1e3;
    let open_mm = card.entrance_pupil_diameter_mm;
    if asked_mm > open_mm * (1.0 + 1e-9) {
        let path = if c.f_number.is_some() {
            "camera.f_number"
        } else {
            "camera.aperture_diameter_mm"
        };
        return err(
            path,
            format!(
                "the lens system opens to an entrance pupil of {open_mm} mm (f/{}) at most, got {asked_mm} mm",
                card.f_number
            ),
        );
    }
    let stop = system.interfaces()[system.stop_index()].aperture_diameter_mm;
    let system = system
        .with_stop_diameter_mm(stop * (asked_mm / open_mm).min(1.0))
        .or_else(|e| err(FIELD, e.to_string()))?;
    let aspect = f64::from(c.resolution_px[1]) / f64::from(c.resolution_px[0]);
    let half_diagonal_mm = 0.5 * sensor_width_m * 1e3 * (1.0 + aspect * aspect).sqrt();
    RealLens::new(system, source, lens.focus_distance_m(), half_diagonal_mm)
        .or_else(|e| err("camera.focus_distance_m", e.to_string()))
}
