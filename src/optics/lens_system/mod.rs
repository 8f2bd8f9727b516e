//! Real lens systems: a sequence of spherical interfaces and one aperture stop, read from
//! pbrt-v4's lens-file format, traced exactly (real rays) and paraxially (cardinal points).
//!
//! # Conventions (derivations: `papers/real-lens-systems.md`)
//! - Lengths are millimetres, as in the lens file.
//! - Rows run from the object side to the film. Row `i` is one interface: curvature radius `R`
//!   (> 0: centre of curvature on the film side; 0: the flat aperture stop), thickness (axial
//!   distance from this vertex to the next one), `eta` (refractive index of the medium *after*
//!   this interface, towards the film; 0 on the stop row means air), and aperture **diameter**
//!   (not radius).
//! - The last row's thickness is the distance to the film; focusing replaces it
//!   ([`LensSystem::film_z_mm`]).
//! - Lens space: `z` along the axis from the front vertex (row 0) towards the film, light
//!   travelling to `+z`; `x`, `y` transverse. Every `*_z_mm` is in this space.

mod dispersion;
mod paraxial;
mod parse;
pub mod psf;
mod pupil;
pub mod thin_limit;
mod trace;

pub use dispersion::{DispersionError, LensDispersionSpec};
pub use paraxial::{CardinalPoints, FocusError};
pub use parse::LensFileError;
pub use pupil::{BoundsResolution, ExitPupilBounds, Rect, film_sample};
pub use trace::LensRay;
pub(crate) use trace::at_plane;

use thiserror::Error;

/// One interface of a prescription (one row of a lens file), millimetres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interface {
    /// Curvature radius, mm: > 0 centre on the film side, < 0 on the object side, 0 = the stop.
    pub radius_mm: f64,
    /// Axial distance to the next vertex, mm, ≥ 0 (the last row's is replaced by focusing).
    pub(crate) thickness_mm: f64,
    /// Refractive index after this interface (towards the film), ≥ 1; 0 on the stop row = air.
    pub eta: f64,
    /// Clear aperture **diameter**, mm, > 0.
    pub aperture_diameter_mm: f64,
}

impl Interface {
    pub(crate) fn from_row([radius_mm, thickness_mm, eta, aperture_diameter_mm]: [f64; 4]) -> Self {
        Self {
            radius_mm,
            thickness_mm,
            eta,
            aperture_diameter_mm,
        }
    }

    /// Whether this row is the aperture stop (radius 0).
    #[must_use]
    pub(crate) fn is_stop(&self) -> bool {
        self.radius_mm == 0.0
    }

    /// The index after the interface, with the stop's 0 read as air.
    #[must_use]
    pub(crate) fn eta_after(&self) -> f64 {
        if self.is_stop() && self.eta == 0.0 {
            1.0
        } else {
            self.eta
        }
    }

    /// Clear aperture radius, mm.
    #[must_use]
    pub(crate) fn aperture_radius_mm(&self) -> f64 {
        0.5 * self.aperture_diameter_mm
    }
}

/// Why rows do not make a lens system; `line` is the lens file's line (or the 1-based row of
/// inline rows).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LensSystemError {
    /// No radius-0 row.
    #[error("a lens system needs one aperture stop (a radius-0 row), got none")]
    NoStop,
    /// More than one radius-0 row.
    #[error("line {line}: a second aperture stop (radius 0); a lens system has one")]
    TwoStops {
        /// The second stop's line.
        line: usize,
    },
    /// A value outside its range.
    #[error("line {line}: {field} must be {allowed}, got {got}")]
    OutOfRange {
        /// The row's line.
        line: usize,
        /// `radius_mm`, `thickness_mm`, `eta` or `aperture_diameter_mm`.
        field: &'static str,
        /// The range, in words.
        allowed: &'static str,
        /// The value given.
        got: f64,
    },
    /// A lens whose paraxial power is zero or negative forms no real image of a distant object.
    #[error("the system's effective focal length is {efl_mm} mm; a camera lens needs one > 0")]
    NotConverging {
        /// The paraxial effective focal length, mm.
        efl_mm: f64,
    },
}

/// A prescription: interfaces from the object side to the film, exactly one of them the stop.
#[derive(Debug, Clone, PartialEq)]
pub struct LensSystem {
    interfaces: Vec<Interface>,
    vertex_z_mm: Vec<f64>,
    stop: usize,
}

fn check_row(line: usize, row: &Interface) -> Result<(), LensSystemError> {
    let bad = |field, allowed, got| LensSystemError::OutOfRange {
        line,
        field,
        allowed,
        got,
    };
    if !row.radius_mm.is_finite() {
        return Err(bad("radius_mm", "finite", row.radius_mm));
    }
    if !(row.thickness_mm.is_finite() && row.thickness_mm >= 0.0) {
        return Err(bad("thickness_mm", "finite and >= 0", row.thickness_mm));
    }
    let eta_ok = (row.is_stop() && row.eta == 0.0) || (row.eta.is_finite() && row.eta >= 1.0);
    if !eta_ok {
        return Err(bad("eta", "finite and >= 1 (0 on the stop row)", row.eta));
    }
    if !(row.aperture_diameter_mm.is_finite() && row.aperture_diameter_mm > 0.0) {
        return Err(bad(
            "aperture_diameter_mm",
            "finite and > 0",
            row.aperture_diameter_mm,
        ));
    }
    if !row.is_stop() && row.aperture_diameter_mm > 2.0 * row.radius_mm.abs() {
        return Err(bad(
            "aperture_diameter_mm",
            "at most twice |radius_mm| (a spherical cap)",
            row.aperture_diameter_mm,
        ));
    }
    Ok(())
}

/// Each vertex's axial position, mm: the running sum of the thicknesses before it.
fn vertex_positions(interfaces: &[Interface]) -> Vec<f64> {
    interfaces
        .iter()
        .scan(0.0, |z, row| {
            let here = *z;
            *z += row.thickness_mm;
            Some(here)
        })
        .collect()
}

impl LensSystem {
    /// A lens system from its rows (object side first); errors name the 1-based row. Crate-only:
    /// outside it a lens comes from a lens file ([`LensSystem::parse`], [`LensSystem::from_file`]).
    pub(crate) fn new(interfaces: Vec<Interface>) -> Result<Self, LensSystemError> {
        let rows: Vec<usize> = (1..=interfaces.len()).collect();
        Self::with_row_names(interfaces, &rows)
    }

    pub(crate) fn with_row_names(
        interfaces: Vec<Interface>,
        lines: &[usize],
    ) -> Result<Self, LensSystemError> {
        let mut stop = None;
        for (row, &line) in interfaces.iter().zip(lines) {
            check_row(line, row)?;
            if row.is_stop() {
                if stop.is_some() {
                    return Err(LensSystemError::TwoStops { line });
                }
                stop = Some(line);
            }
        }
        stop.ok_or(LensSystemError::NoStop)?;
        let stop = interfaces.iter().position(Interface::is_stop).unwrap_or(0);
        let vertex_z_mm = vertex_positions(&interfaces);
        let lens = Self {
            interfaces,
            vertex_z_mm,
            stop,
        };
        let efl_mm = lens.cardinal_points().efl_mm;
        if !(efl_mm.is_finite() && efl_mm > 0.0) {
            return Err(LensSystemError::NotConverging { efl_mm });
        }
        Ok(lens)
    }

    /// The rows, object side first.
    #[must_use]
    pub fn interfaces(&self) -> &[Interface] {
        &self.interfaces
    }

    /// Index of the stop row.
    #[must_use]
    pub(crate) fn stop_index(&self) -> usize {
        self.stop
    }

    /// Axial position of the rear (last) vertex, mm.
    #[must_use]
    pub fn rear_vertex_z_mm(&self) -> f64 {
        *self.vertex_z_mm.last().unwrap_or(&0.0)
    }

    /// The rear element's clear aperture radius, mm.
    #[must_use]
    pub(crate) fn rear_aperture_radius_mm(&self) -> f64 {
        self.interfaces
            .last()
            .map_or(0.0, Interface::aperture_radius_mm)
    }

    /// The index before interface `i` (towards the object): air in front of row 0.
    #[must_use]
    pub(crate) fn eta_before(&self, i: usize) -> f64 {
        if i == 0 {
            1.0
        } else {
            self.interfaces[i - 1].eta_after()
        }
    }

    /// The same system with the stop's diameter set to `diameter_mm` (stopping down).
    pub(crate) fn with_stop_diameter_mm(&self, diameter_mm: f64) -> Result<Self, LensSystemError> {
        let mut rows = self.interfaces.clone();
        rows[self.stop].aperture_diameter_mm = diameter_mm;
        Self::new(rows)
    }

    /// The system turned around (film side first): radii negated, media and gaps mirrored.
    #[must_use]
    pub fn reversed(&self) -> Self {
        let n = self.interfaces.len();
        let interfaces: Vec<Interface> = (0..n)
            .rev()
            .map(|i| {
                let row = &self.interfaces[i];
                Interface {
                    radius_mm: -row.radius_mm,
                    thickness_mm: if i == 0 {
                        0.0
                    } else {
                        self.interfaces[i - 1].thickness_mm
                    },
                    eta: self.eta_before(i),
                    aperture_diameter_mm: row.aperture_diameter_mm,
                }
            })
            .collect();
        let vertex_z_mm = vertex_positions(&interfaces);
        Self {
            stop: n - 1 - self.stop,
            interfaces,
            vertex_z_mm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> LensSystem {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("data/lenses")
            .join(name);
        LensSystem::from_file(&path).unwrap()
    }

    #[test]
    fn the_shipped_prescriptions_have_their_nominal_focal_lengths() {
        for (name, nominal_mm) in [
            ("dgauss.50mm.dat", 50.0),
            ("wide.22mm.dat", 22.0),
            ("telephoto.250mm.dat", 250.0),
            ("fisheye.10mm.dat", 10.0),
            ("dgauss.100mm.dat", 100.0),
        ] {
            let c = shipped(name).cardinal_points();
            eprintln!("{name}: {c:?}");
            assert!(
                (c.efl_mm / nominal_mm - 1.0).abs() < 0.06,
                "{name}: {}",
                c.efl_mm
            );
        }
    }

    #[test]
    fn the_abbe_numbered_double_gauss_has_the_books_focal_lengths() {
        // Smith, Modern Lens Design, p. 305: EFL 100.4 mm, BFL 55.07 mm. The EFL agrees to the
        // book's rounding. The BFL (55.145) is 0.075 mm long; the book prints each index to 3
        // decimals, and rounding them (±0.0005 per glass, one index per glass name) moves the BFL
        // by up to the sum below, so the book's value is inside what the printed indices allow.
        let lens = shipped("dgauss.100mm.dat");
        let c = lens.cardinal_points();
        assert!((c.efl_mm - 100.4).abs() < 0.05, "{}", c.efl_mm);
        let mut glasses: Vec<f64> = lens
            .interfaces
            .iter()
            .map(|i| i.eta)
            .filter(|&n| n > 1.0)
            .collect();
        glasses.sort_by(f64::total_cmp);
        glasses.dedup();
        let envelope_mm: f64 = glasses
            .iter()
            .map(|&n| {
                let mut rows = lens.interfaces.clone();
                rows.iter_mut()
                    .filter(|i| i.eta == n)
                    .for_each(|i| i.eta += 0.0005);
                (LensSystem::new(rows).unwrap().cardinal_points().bfd_mm - c.bfd_mm).abs()
            })
            .sum();
        eprintln!(
            "BFL {} mm, rounding envelope ±{envelope_mm:.3} mm",
            c.bfd_mm
        );
        assert!(
            (c.bfd_mm - 55.07).abs() < envelope_mm,
            "{} ± {envelope_mm}",
            c.bfd_mm
        );
        assert!((c.bfd_mm - 55.07).abs() < 0.1, "{}", c.bfd_mm);
    }

    #[test]
    fn reversing_twice_is_the_identity() {
        let lens = shipped("dgauss.50mm.dat");
        let mut back = lens.reversed().reversed();
        // The last thickness (the focus gap) is not part of the prescription's geometry.
        back.interfaces.last_mut().unwrap().thickness_mm =
            lens.interfaces.last().unwrap().thickness_mm;
        // The stop's eta 0 comes back as air, 1.
        let air = |rows: &[Interface]| {
            rows.iter()
                .map(|r| Interface {
                    eta: r.eta_after(),
                    ..*r
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(air(&back.interfaces), air(&lens.interfaces));
        assert!(
            (lens.reversed().cardinal_points().efl_mm - lens.cardinal_points().efl_mm).abs() < 1e-9
        );
    }

    #[test]
    fn bad_rows_are_refused_with_their_row() {
        let row = Interface::from_row;
        let two = LensSystem::new(vec![row([0.0, 1.0, 0.0, 5.0]), row([0.0, 1.0, 0.0, 5.0])]);
        assert_eq!(two.unwrap_err(), LensSystemError::TwoStops { line: 2 });
        let cap = LensSystem::new(vec![row([5.0, 1.0, 1.5, 12.0]), row([0.0, 1.0, 0.0, 5.0])]);
        assert!(matches!(
            cap.unwrap_err(),
            LensSystemError::OutOfRange {
                line: 1,
                field: "aperture_diameter_mm",
                ..
            }
        ));
        let eta = LensSystem::new(vec![row([50.0, 1.0, 0.5, 12.0]), row([0.0, 1.0, 0.0, 5.0])]);
        assert!(matches!(
            eta.unwrap_err(),
            LensSystemError::OutOfRange { field: "eta", .. }
        ));
        let diverging = LensSystem::new(vec![
            row([-50.0, 2.0, 1.5, 12.0]),
            row([50.0, 1.0, 1.0, 12.0]),
            row([0.0, 1.0, 0.0, 5.0]),
        ]);
        assert!(matches!(
            diverging.unwrap_err(),
            LensSystemError::NotConverging { .. }
        ));
    }
}
