//! `camera.lens_system` → [`RealLens`]: load the prescription, check it against the rest of the
//! camera, stop it down to the asked entrance pupil, focus it.

use super::SceneError;
use super::spec::{CameraSpec, LensSystemSpec};
use crate::camera::RealLens;
use crate::optics::lens_system::{DispersionError, Interface, LensDispersionSpec, LensSystem};
use crate::optics::{FocusSurface, Framing, ThinLens};
use crate::sampling::aperture::ShapeSpec;
use std::path::{Path, PathBuf};

const FIELD: &str = "camera.lens_system";
/// How far `camera.focal_length_mm` may be from the prescription's effective focal length.
pub(crate) const FOCAL_LENGTH_TOLERANCE: f64 = 0.01;

fn err<T>(path: &str, message: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError::Invalid {
        path: path.to_string(),
        message: message.into(),
    })
}

/// A loaded prescription: the system, its lens file (`None` for inline rows) and each row's Abbe
/// number from the file's fifth column (`None` for inline rows).
type Loaded = (LensSystem, Option<PathBuf>, Option<Vec<f64>>);

/// The prescription, its lens file and its Abbe numbers ([`Loaded`]).
fn load(spec: &LensSystemSpec, dir: Option<&Path>) -> Result<Loaded, SceneError> {
    match spec {
        LensSystemSpec::File(name) => {
            let path = dir.map_or_else(|| PathBuf::from(name), |d| d.join(name));
            LensSystem::from_file_with_abbe(&path)
                .map(|(s, abbe)| (s, Some(path), Some(abbe)))
                .or_else(|e| err(FIELD, e.to_string()))
        }
        LensSystemSpec::Rows(rows) => {
            let rows = rows.iter().copied().map(Interface::from_row).collect();
            LensSystem::new(rows)
                .map(|s| (s, None, None))
                .or_else(|e| err(FIELD, format!("row {e}").replace("row line ", "row ")))
        }
    }
}

/// Each channel's prescription under `camera.lens_dispersion`: `system` at the channel's
/// wavelength, with the spec's Abbe numbers or else the lens file's.
fn channel_systems(
    spec: &LensDispersionSpec,
    file_abbe: Option<Vec<f64>>,
    system: &LensSystem,
) -> Result<[LensSystem; 3], SceneError> {
    const AT: &str = "camera.lens_dispersion";
    let abbe = match (&spec.abbe_v_d, file_abbe) {
        (Some(v), _) => v.clone(),
        (None, Some(v)) => v,
        (None, None) => {
            return err(
                &format!("{AT}.abbe_v_d"),
                "is required with inline rows (one Abbe number per row; 0 = undispersed)",
            );
        }
    };
    if !abbe.iter().any(|&v| v > 0.0) {
        return err(
            &format!("{AT}.abbe_v_d"),
            "no row has an Abbe number > 0 (a lens file gives them in its fifth column), so \
             nothing disperses",
        );
    }
    let at = |c: usize| {
        let l = spec.wavelengths_nm[c];
        system.at_wavelength_nm(&abbe, l).or_else(|e| match e {
            DispersionError::Wavelength { lo, hi, got } => err(
                &format!("{AT}.wavelengths_nm[{c}]"),
                format!("must be in [{lo}, {hi}] nm, got {got}"),
            ),
            DispersionError::AbbeNumber { row, got } => err(
                &format!("{AT}.abbe_v_d[{row}]"),
                format!("must be finite and >= 0 (0 = undispersed), got {got}"),
            ),
            DispersionError::Count { rows, got } => err(
                &format!("{AT}.abbe_v_d"),
                format!("expected one Abbe number per row ({rows}), got {got}"),
            ),
            DispersionError::System(e) => err(FIELD, format!("at {l} nm: {e}")),
        })
    };
    Ok([at(0)?, at(1)?, at(2)?])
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
    let (system, source, file_abbe) = load(spec, dir)?;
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
    let real = RealLens::new(system, source, lens.focus_distance_m(), half_diagonal_mm)
        .or_else(|e| err("camera.focus_distance_m", e.to_string()))?;
    match &c.lens_dispersion {
        None => Ok(real),
        Some(d) => {
            let systems = channel_systems(d, file_abbe, real.system())?;
            Ok(real.with_dispersion(systems, d.wavelengths_nm))
        }
    }
}
