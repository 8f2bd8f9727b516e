//! [`LensInfo`]: the first-order description of a lens file (`camsim lens info`,
//! `camsim.lens_info`).

use super::ParamError;
use crate::optics::lens_system::{CardinalPoints, LensFileError, LensSystem};
use std::path::PathBuf;

/// A request for a lens file's first-order numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct LensInfo {
    /// The pbrt-v4 lens file (`docs/scene-format.md`, "Real lens systems").
    pub path: PathBuf,
    /// Distance of the plane in focus from the front principal plane, metres, > the effective
    /// focal length; `None` (the default) = infinity. Sets `film_z_mm` and `working_f_number`.
    pub focus_distance_m: Option<f64>,
}

/// Why a [`LensInfo`] could not be answered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LensInfoError {
    /// The file is unreadable or not a lens system.
    #[error(transparent)]
    File(#[from] LensFileError),
    /// A request field out of its range.
    #[error(transparent)]
    Param(#[from] ParamError),
}

/// The answer: millimetres; every `*_z_mm` is an axial position measured from the front vertex
/// towards the film.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LensInfoReport {
    /// The file as given.
    pub file: String,
    /// Interfaces in the file (the stop included).
    pub interfaces: usize,
    /// Paraxial cardinal points and pupils at infinity focus.
    #[serde(flatten)]
    pub cardinal: CardinalPoints,
    /// Front vertex to rear vertex, mm.
    pub(crate) length_mm: f64,
    /// The focus distance asked for, metres from `H` (`null` = infinity).
    pub focus_distance_m: Option<f64>,
    /// Film position for that focus, mm from the front vertex.
    pub film_z_mm: f64,
    /// Paraxial working f-number `1/(2|u'|)` at that focus.
    pub working_f_number: f64,
}

impl LensInfo {
    /// Reads the file and answers.
    pub fn run(&self) -> Result<LensInfoReport, LensInfoError> {
        let lens = LensSystem::from_file(&self.path)?;
        let cardinal = lens.cardinal_points();
        let focus_mm = match self.focus_distance_m {
            None => f64::INFINITY,
            Some(s) if s.is_finite() && s * 1e3 > cardinal.efl_mm => s * 1e3,
            Some(s) => {
                return Err(ParamError::new(
                    "focus_distance_m",
                    format!(
                        "a finite number > the effective focal length, {} m",
                        cardinal.efl_mm * 1e-3
                    ),
                    s,
                )
                .into());
            }
        };
        let film_z_mm = lens
            .film_z_mm(focus_mm)
            .map_err(|e| ParamError::new("focus_distance_m", e.to_string(), focus_mm * 1e-3))?;
        Ok(LensInfoReport {
            file: self.path.display().to_string(),
            interfaces: lens.interfaces().len(),
            cardinal,
            length_mm: lens.rear_vertex_z_mm(),
            focus_distance_m: self.focus_distance_m,
            film_z_mm,
            working_f_number: lens.working_f_number(focus_mm),
        })
    }
}

impl LensInfoReport {
    /// The report as text lines, one quantity a line, units in the names.
    #[must_use]
    pub fn text(&self) -> String {
        let c = &self.cardinal;
        let rows = [
            ("effective_focal_length_mm", c.efl_mm),
            ("back_focal_distance_mm", c.bfd_mm),
            ("front_focal_distance_mm", c.ffd_mm),
            ("front_principal_z_mm", c.front_principal_z_mm),
            ("rear_principal_z_mm", c.rear_principal_z_mm),
            ("entrance_pupil_z_mm", c.entrance_pupil_z_mm),
            ("entrance_pupil_diameter_mm", c.entrance_pupil_diameter_mm),
            ("exit_pupil_z_mm", c.exit_pupil_z_mm),
            ("exit_pupil_diameter_mm", c.exit_pupil_diameter_mm),
            ("f_number", c.f_number),
            ("working_f_number", self.working_f_number),
            ("film_z_mm", self.film_z_mm),
            ("length_mm", self.length_mm),
        ];
        let mut out = format!(
            "{} ({} interfaces; z from the front vertex towards the film)\n",
            self.file, self.interfaces
        );
        for (name, value) in rows {
            out += &format!("{name:<28} {value:.6}\n");
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dgauss() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/lenses/dgauss.50mm.dat")
    }

    #[test]
    fn answers_the_cardinal_points_and_refuses_a_focus_inside_f() {
        let report = LensInfo {
            path: dgauss(),
            focus_distance_m: None,
        }
        .run()
        .unwrap();
        assert!((report.cardinal.efl_mm - 50.358_166_958).abs() < 1e-6);
        assert_eq!(report.working_f_number, report.cardinal.f_number);
        let near = LensInfo {
            path: dgauss(),
            focus_distance_m: Some(1.0),
        }
        .run()
        .unwrap();
        assert!(
            near.film_z_mm > report.film_z_mm && near.working_f_number > report.working_f_number
        );
        let e = LensInfo {
            path: dgauss(),
            focus_distance_m: Some(0.04),
        }
        .run()
        .unwrap_err();
        assert!(
            matches!(
                e,
                LensInfoError::Param(ParamError {
                    field: "focus_distance_m",
                    ..
                })
            ),
            "{e}"
        );
        let e = LensInfo {
            path: "no/such.dat".into(),
            focus_distance_m: None,
        }
        .run()
        .unwrap_err();
        assert!(
            matches!(e, LensInfoError::File(LensFileError::Io { .. })),
            "{e}"
        );
    }
}
