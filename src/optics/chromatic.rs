//! Chromatic aberration of a thin lens: per-channel focal length (longitudinal) and per-channel
//! magnification (lateral). Derivation: `papers/lens-distortion.md` §6.
//!
//! The sensor stays where the design (d-line, green) lens puts it, at the image distance
//! `v = f·S1/(S1 − f)`; channel `c` with focal length `f_c` is then in focus at
//! `S1_c = 1/(1/f_c − 1/v)`, and its blur of a point at depth `z` is `A·v·|1/z − 1/S1_c|` on the
//! sensor. Lateral colour scales channel `c`'s image about the image centre by `m_c`.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The Fraunhofer lines that define the Abbe number (nm): F (blue, H β), d (yellow, He), C (red,
/// H α).
pub(crate) const LAMBDA_F_NM: f64 = 486.13;
/// The d line (He), nm: where `n_d` is measured and the design focal length holds.
pub(crate) const LAMBDA_D_NM: f64 = 587.56;
/// The C line (H α), nm.
pub(crate) const LAMBDA_C_NM: f64 = 656.27;
/// Default wavelengths of the R, G, B channels, nm: the C, d and F lines.
pub(crate) const DEFAULT_WAVELENGTHS_NM: [f64; 3] = [LAMBDA_C_NM, LAMBDA_D_NM, LAMBDA_F_NM];
/// Accepted wavelength range, nm (Cauchy's two-term law is a visible-band fit).
pub(crate) const WAVELENGTH_RANGE_NM: (f64, f64) = (350.0, 900.0);

/// Serde default of the channel wavelengths (`camera.chromatic` and `camera.lens_dispersion`).
pub(crate) fn default_wavelengths() -> [f64; 3] {
    DEFAULT_WAVELENGTHS_NM
}

/// Chromatic aberration as written in a scene file (`camera.chromatic`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChromaticSpec {
    /// Longitudinal colour (per-channel focal length); absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub longitudinal: Option<LongitudinalSpec>,
    /// Lateral colour: per-channel magnification `[m_R, m_G, m_B]`, dimensionless, each in
    /// `[0.5, 2]`; absent = `[1, 1, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_magnification: Option<[f64; 3]>,
}

/// Per-channel focal length, JSON-tagged by `"type"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum LongitudinalSpec {
    /// A singlet of one glass: Cauchy's `n(λ) = a + b/λ²` fitted to `n_d` and the Abbe number
    /// `V_d = (n_d − 1)/(n_F − n_C)`; `f(λ) = f·(n_d − 1)/(n(λ) − 1)` (lensmaker's equation).
    Abbe {
        /// Refractive index at the d line (587.56 nm), > 1 (N-BK7: 1.5168).
        n_d: f64,
        /// Abbe number, > 0 (N-BK7: 64.17).
        v_d: f64,
        /// Channel wavelengths `[R, G, B]`, nm, each in `[350, 900]`; default the C, d, F lines.
        #[serde(default = "default_wavelengths")]
        wavelengths_nm: [f64; 3],
    },
    /// Explicit offsets of each channel's focal length: `f_c = f + offset_c`.
    FocalLengthOffsets {
        /// `[δ_R, δ_G, δ_B]`, millimetres; each `f + δ_c` must stay in `(0, v)`.
        offsets_mm: [f64; 3],
    },
}

crate::tagged::internally_tagged!(LongitudinalSpec, "type");

/// Why a chromatic model is invalid; `field` is the path inside `camera.chromatic`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field}: {message}")]
pub struct ChromaticError {
    /// Path inside `camera.chromatic` (`longitudinal.n_d`, `lateral_magnification[2]`, ...).
    pub field: String,
    /// What is wrong, with the allowed range.
    pub message: String,
}

fn bad(field: impl Into<String>, message: impl Into<String>) -> ChromaticError {
    ChromaticError {
        field: field.into(),
        message: message.into(),
    }
}

/// Validated per-channel thin lenses (R, G, B).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chromatic {
    spec: ChromaticSpec,
    focal_length_m: [f64; 3],
    focus_distance_m: [f64; 3],
    magnification: [f64; 3],
}

/// Cauchy coefficients `(a, b)` of `n(λ) = a + b/λ²` (λ in nm) through `n_d` with Abbe number
/// `v_d`: `b = (n_d − 1)/(V_d·(λ_F⁻² − λ_C⁻²))`, `a = n_d − b/λ_d²`.
#[must_use]
pub(crate) fn cauchy_from_abbe(n_d: f64, v_d: f64) -> (f64, f64) {
    let b = (n_d - 1.0) / (v_d * (LAMBDA_F_NM.powi(-2) - LAMBDA_C_NM.powi(-2)));
    (n_d - b / (LAMBDA_D_NM * LAMBDA_D_NM), b)
}

impl Chromatic {
    /// Validate `spec` for a thin lens of focal length `focal_length_m` whose sensor sits at the
    /// image distance `image_distance_m` (v).
    pub fn new(
        spec: ChromaticSpec,
        focal_length_m: f64,
        image_distance_m: f64,
    ) -> Result<Self, ChromaticError> {
        let f = focal_length_m;
        let focal = match spec.longitudinal {
            None => [f; 3],
            Some(LongitudinalSpec::Abbe {
                n_d,
                v_d,
                wavelengths_nm,
            }) => {
                if !(n_d.is_finite() && n_d > 1.0) {
                    return Err(bad(
                        "longitudinal.n_d",
                        format!("must be a finite number > 1, got {n_d}"),
                    ));
                }
                if !(v_d.is_finite() && v_d > 0.0) {
                    return Err(bad(
                        "longitudinal.v_d",
                        format!("must be a finite number > 0, got {v_d}"),
                    ));
                }
                let (lo, hi) = WAVELENGTH_RANGE_NM;
                let (a, b) = cauchy_from_abbe(n_d, v_d);
                let mut out = [0.0; 3];
                for (c, &l) in wavelengths_nm.iter().enumerate() {
                    if !(lo..=hi).contains(&l) {
                        return Err(bad(
                            format!("longitudinal.wavelengths_nm[{c}]"),
                            format!("must be in [{lo}, {hi}] nm, got {l}"),
                        ));
                    }
                    out[c] = f * (n_d - 1.0) / (a + b / (l * l) - 1.0);
                }
                out
            }
            Some(LongitudinalSpec::FocalLengthOffsets { offsets_mm }) => {
                let mut out = [0.0; 3];
                for (c, &o) in offsets_mm.iter().enumerate() {
                    out[c] = f + o * 1e-3;
                    if !(o.is_finite() && out[c] > 0.0) {
                        return Err(bad(
                            format!("longitudinal.offsets_mm[{c}]"),
                            format!("focal length + offset must be > 0 mm, got offset {o}"),
                        ));
                    }
                }
                out
            }
        };
        let mut focus = [0.0; 3];
        for c in 0..3 {
            let w = 1.0 / focal[c] - 1.0 / image_distance_m;
            if w.is_nan() || w <= 0.0 {
                return Err(bad(
                    "longitudinal",
                    format!(
                        "channel {c}'s focal length {:.6} mm must be shorter than the image distance {:.6} mm (else it focuses beyond infinity)",
                        focal[c] * 1e3,
                        image_distance_m * 1e3
                    ),
                ));
            }
            focus[c] = 1.0 / w;
        }
        let magnification = spec.lateral_magnification.unwrap_or([1.0; 3]);
        for (c, &m) in magnification.iter().enumerate() {
            if !(0.5..=2.0).contains(&m) {
                return Err(bad(
                    format!("lateral_magnification[{c}]"),
                    format!("must be in [0.5, 2], got {m}"),
                ));
            }
        }
        Ok(Self {
            spec,
            focal_length_m: focal,
            focus_distance_m: focus,
            magnification,
        })
    }

    /// The model as given.
    #[must_use]
    pub fn spec(&self) -> &ChromaticSpec {
        &self.spec
    }
    /// Per-channel focal length `f_c`, metres.
    #[must_use]
    pub fn focal_length_m(&self) -> [f64; 3] {
        self.focal_length_m
    }
    /// Per-channel distance in focus `S1_c = 1/(1/f_c − 1/v)`, metres.
    #[must_use]
    pub fn focus_distance_m(&self) -> [f64; 3] {
        self.focus_distance_m
    }
    /// Per-channel lateral magnification `m_c`.
    #[must_use]
    pub fn magnification(&self) -> [f64; 3] {
        self.magnification
    }

    /// Channel `c`'s signed blur diameter of depth `depth_m` on the film at `sensor_distance_m`
    /// (`d`), metres, positive behind the channel's focus: `A·d·m_c·(1/S_c − 1/z)`
    /// (`papers/lens-distortion.md` §6; `+∞` depth gives the limit). With `f_c = f`, `m_c = 1`
    /// and `d = v` it is [`crate::optics::ThinLens::signed_coc_m`].
    #[must_use]
    pub fn signed_coc_m(
        &self,
        c: usize,
        aperture_diameter_m: f64,
        sensor_distance_m: f64,
        depth_m: f64,
    ) -> f64 {
        let inverse_focus = 1.0 / self.focus_distance_m[c];
        aperture_diameter_m
            * sensor_distance_m
            * self.magnification[c]
            * (inverse_focus - 1.0 / depth_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn abbe_model_reproduces_n_d_and_the_abbe_number() {
        // N-BK7 (Schott datasheet): n_d = 1.5168, V_d = 64.17.
        let (a, b) = cauchy_from_abbe(1.5168, 64.17);
        let n = |l: f64| a + b / (l * l);
        assert!((n(LAMBDA_D_NM) - 1.5168).abs() < 1e-14);
        let v = (n(LAMBDA_D_NM) - 1.0) / (n(LAMBDA_F_NM) - n(LAMBDA_C_NM));
        assert!((v - 64.17).abs() < 1e-10, "{v}");
        // With the default C, d, F wavelengths: 1/f_B − 1/f_R = 1/(f·V_d) exactly.
        let spec = ChromaticSpec {
            longitudinal: Some(LongitudinalSpec::Abbe {
                n_d: 1.5168,
                v_d: 64.17,
                wavelengths_nm: DEFAULT_WAVELENGTHS_NM,
            }),
            lateral_magnification: None,
        };
        let ch = Chromatic::new(spec, 0.05, 0.05 * 2.0 / 1.95).unwrap();
        let [fr, fg, fb] = ch.focal_length_m();
        assert!((fg - 0.05).abs() < 1e-17);
        assert!((1.0 / fb - 1.0 / fr - 1.0 / (0.05 * 64.17)).abs() < 1e-12);
        assert!((ch.focus_distance_m()[1] - 2.0).abs() < 1e-12);
        // The design channel's blur is the thin lens's; blue (shorter f) is in focus nearer.
        let lens = crate::optics::ThinLens::from_f_number(0.05, 2.0, 2.0).unwrap();
        let v = lens.image_distance_m();
        for z in [0.5, 2.0, 7.0, f64::INFINITY] {
            let g = ch.signed_coc_m(1, lens.aperture_diameter_m(), v, z);
            assert!((g - lens.signed_coc_m(z)).abs() < 1e-15, "{z}: {g}");
        }
        assert!(ch.signed_coc_m(2, 0.025, v, 4.0) > ch.signed_coc_m(0, 0.025, v, 4.0));
    }

    #[test]
    fn out_of_range_fields_are_named() {
        let e = |longitudinal, lateral| {
            Chromatic::new(
                ChromaticSpec {
                    longitudinal,
                    lateral_magnification: lateral,
                },
                0.05,
                0.0513,
            )
            .unwrap_err()
            .field
        };
        let abbe = |n_d, v_d, w| {
            Some(LongitudinalSpec::Abbe {
                n_d,
                v_d,
                wavelengths_nm: w,
            })
        };
        assert_eq!(
            e(abbe(1.0, 60.0, DEFAULT_WAVELENGTHS_NM), None),
            "longitudinal.n_d"
        );
        assert_eq!(
            e(abbe(1.5, -1.0, DEFAULT_WAVELENGTHS_NM), None),
            "longitudinal.v_d"
        );
        assert_eq!(
            e(abbe(1.5, 60.0, [600.0, 550.0, 100.0]), None),
            "longitudinal.wavelengths_nm[2]"
        );
        let off = |o| Some(LongitudinalSpec::FocalLengthOffsets { offsets_mm: o });
        assert_eq!(
            e(off([0.0, -60.0, 0.0]), None),
            "longitudinal.offsets_mm[1]"
        );
        assert_eq!(e(off([2.0, 0.0, 0.0]), None), "longitudinal");
        assert_eq!(e(None, Some([1.0, 1.0, 3.0])), "lateral_magnification[2]");
    }
}
