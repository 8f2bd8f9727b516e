//! Glass dispersion in a lens system: each medium's index at a wavelength from its d-line index
//! (the row's `eta`) and its Abbe number `V_d`, by the two-term Cauchy law `n(λ) = a + b/λ²`
//! through `n_d` with `(n_d − 1)/(n_F − n_C) = V_d` (`optics::chromatic`; derivation in
//! `papers/real-lens-systems.md` §10). pbrt-v4's lens files carry no Abbe numbers, so they are
//! given beside the rows, one per row.

use super::{LensSystem, LensSystemError};
use crate::optics::chromatic::{WAVELENGTH_RANGE_NM, cauchy_from_abbe};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// `camera.lens_dispersion`: trace each channel (R, G, B) through the lens system at its own
/// wavelength, every glass at its Cauchy index there (`papers/real-lens-systems.md` §10–11).
/// Absent (the default): every channel sees the rows' `eta`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LensDispersionSpec {
    /// Channel wavelengths `[R, G, B]`, nm, each in `[350, 900]`; default the Fraunhofer C, d
    /// and F lines `[656.27, 587.56, 486.13]`.
    #[serde(default = "crate::optics::chromatic::default_wavelengths")]
    pub wavelengths_nm: [f64; 3],
    /// Abbe number `V_d` of the medium after each row, one per row, each ≥ 0 (0 = undispersed);
    /// absent = the lens file's fifth column (required with inline rows).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub abbe_v_d: Option<Vec<f64>>,
}

/// Why a dispersed system cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DispersionError {
    /// One Abbe number per row is needed.
    #[error("abbe_v_d: expected one Abbe number per row ({rows}), got {got}")]
    Count {
        /// Rows of the system.
        rows: usize,
        /// Abbe numbers given.
        got: usize,
    },
    /// An Abbe number outside its range.
    #[error("abbe_v_d[{row}]: must be finite and > 0 (0 = no dispersion), got {got}")]
    AbbeNumber {
        /// 0-based row.
        row: usize,
        /// The value given.
        got: f64,
    },
    /// A wavelength outside the Cauchy law's visible-band fit.
    #[error("wavelength_nm must be in [{lo}, {hi}], got {got}")]
    Wavelength {
        /// Lower end, nm.
        lo: f64,
        /// Upper end, nm.
        hi: f64,
        /// The value given.
        got: f64,
    },
    /// The dispersed rows do not make a lens system.
    #[error("{0}")]
    System(#[from] LensSystemError),
}

impl LensSystem {
    /// The system at wavelength `wavelength_nm`: each row's medium index (its `eta`, read as
    /// `n_d` at 587.56 nm) replaced by the Cauchy index through `n_d` and `abbe_v_d[row]`; a row
    /// with `V_d = 0`, the stop and air rows keep their index.
    pub fn at_wavelength_nm(
        &self,
        abbe_v_d: &[f64],
        wavelength_nm: f64,
    ) -> Result<Self, DispersionError> {
        let rows = self.interfaces.len();
        if abbe_v_d.len() != rows {
            return Err(DispersionError::Count {
                rows,
                got: abbe_v_d.len(),
            });
        }
        let (lo, hi) = WAVELENGTH_RANGE_NM;
        if !(lo..=hi).contains(&wavelength_nm) {
            return Err(DispersionError::Wavelength {
                lo,
                hi,
                got: wavelength_nm,
            });
        }
        let mut interfaces = self.interfaces.clone();
        for (row, (i, &v_d)) in interfaces.iter_mut().zip(abbe_v_d).enumerate() {
            if !(v_d.is_finite() && v_d >= 0.0) {
                return Err(DispersionError::AbbeNumber { row, got: v_d });
            }
            if v_d > 0.0 && i.eta > 1.0 {
                let (a, b) = cauchy_from_abbe(i.eta, v_d);
                i.eta = a + b / (wavelength_nm * wavelength_nm);
            }
        }
        Ok(Self::new(interfaces)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::chromatic::{LAMBDA_C_NM, LAMBDA_D_NM, LAMBDA_F_NM};
    use crate::optics::lens_system::thin_limit::stopped_singlet;

    /// The thick lensmaker's equation, exact in paraxial optics:
    /// `1/f = (n − 1)(1/R₁ − 1/R₂ + (n − 1)t/(n R₁ R₂))`, the singlet's R = ±100 mm, t = 2 mm.
    fn lensmaker_mm(n: f64) -> f64 {
        let (r1, r2, t) = (100.0, -100.0, 2.0);
        1.0 / ((n - 1.0) * (1.0 / r1 - 1.0 / r2 + (n - 1.0) * t / (n * r1 * r2)))
    }

    #[test]
    fn each_channel_focuses_by_the_lensmakers_equation_at_its_cauchy_index() {
        // N-BK7 (n_d 1.5168, V_d 64.17) in the singlet's glass row; air and the stop undispersed.
        let lens = stopped_singlet(10.0).unwrap();
        let mut rows = lens.interfaces().to_vec();
        rows[1].eta = 1.5168;
        let lens = LensSystem::new(rows).unwrap();
        let abbe = [0.0, 64.17, 64.17];
        let (a, b) = cauchy_from_abbe(1.5168, 64.17);
        let efl = |l: f64| {
            lens.at_wavelength_nm(&abbe, l)
                .unwrap()
                .cardinal_points()
                .efl_mm
        };
        let channels = [LAMBDA_C_NM, LAMBDA_D_NM, LAMBDA_F_NM];
        for l in channels {
            let want = lensmaker_mm(a + b / (l * l));
            assert!(
                (efl(l) / want - 1.0).abs() < 1e-12,
                "{l} nm: {} vs {want}",
                efl(l)
            );
        }
        // Longitudinal colour: f_C − f_F ≈ f_d/V_d (thin-lens limit; 2 mm of glass shifts it
        // by well under 1 %).
        let (fc, fd, ff) = (efl(LAMBDA_C_NM), efl(LAMBDA_D_NM), efl(LAMBDA_F_NM));
        assert!(
            ((fc - ff) / (fd / 64.17) - 1.0).abs() < 0.01,
            "{fc} {fd} {ff}"
        );
        // Twin: the channels swapped (red given the F-line index) fail the same check.
        let swapped = lensmaker_mm(a + b / (LAMBDA_F_NM * LAMBDA_F_NM));
        assert!((fc / swapped - 1.0).abs() > 1e-3);
        // V_d = 0 leaves the system as it is.
        let plain = lens.at_wavelength_nm(&[0.0; 3], LAMBDA_F_NM).unwrap();
        assert_eq!(plain, lens);
    }

    #[test]
    fn bad_dispersion_inputs_are_refused_with_their_field() {
        let lens = stopped_singlet(10.0).unwrap();
        assert_eq!(
            lens.at_wavelength_nm(&[0.0; 2], 500.0).unwrap_err(),
            DispersionError::Count { rows: 3, got: 2 }
        );
        let e = lens.at_wavelength_nm(&[0.0, -1.0, 0.0], 500.0).unwrap_err();
        assert_eq!(e, DispersionError::AbbeNumber { row: 1, got: -1.0 });
        let e = lens.at_wavelength_nm(&[0.0; 3], 1000.0).unwrap_err();
        assert!(e.to_string().contains("[350, 900]"), "{e}");
    }
}
