//! Telling a wrong `--spp` from a wrong lens.
//!
//! With the right variances, `E[z²] = 1` for every entry whatever the law of a sample (the variance
//! of a mean of `n` samples is `σ²/n` exactly), so `Σz²/entries` over a whole image sits near 1.
//! The CoC fit removes a lens error's bias; what is left at the fitted lens is the noise level. An
//! image rendered at `n'` spp but judged at `--spp n` has `Σz²/entries ≈ n/n'`: 16 for a 16-spp
//! render judged at 256. No lens error produces that, so it is reported before the lens fit.

/// `Σz²/entries` well away from 1, in either direction.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NoiseScaleMismatch {
    /// `Σz² / entries` at the fitted lens.
    pub mean_z2: f64,
    /// The spp that would explain the noise: `spp / mean_z2`.
    pub(crate) implied_spp: f64,
}

/// Ratio beyond which (or below whose inverse) the noise level is called a mismatch: a factor 2 in
/// the spp, far outside what chance gives over a whole image yet well inside the 16× of a
/// mistyped `--spp`.
pub(crate) const MISMATCH_RATIO: f64 = 2.0;

/// The mismatch, if `chi2` over `entries` entries (pixels × channels) judged at `spp` is off
/// from 1 by more than [`MISMATCH_RATIO`] and by more than 8 standard deviations of a χ² mean
/// (`√(2/entries)`), so that a small image's chance excursion is not called one.
#[must_use]
pub(crate) fn noise_scale_mismatch(
    chi2: f64,
    entries: usize,
    spp: u32,
) -> Option<NoiseScaleMismatch> {
    if entries == 0 || !chi2.is_finite() {
        return None;
    }
    let mean_z2 = chi2 / entries as f64;
    let beyond_chance = (mean_z2 - 1.0).abs() > 8.0 * (2.0 / entries as f64).sqrt();
    let far = !(1.0 / MISMATCH_RATIO..=MISMATCH_RATIO).contains(&mean_z2);
    (beyond_chance && far && mean_z2 > 0.0).then(|| NoiseScaleMismatch {
        mean_z2,
        implied_spp: f64::from(spp) / mean_z2,
    })
}

impl NoiseScaleMismatch {
    /// One line for a person, naming the flag to check.
    #[must_use]
    pub fn message(&self, spp: u32) -> String {
        let (word, factor) = if self.mean_z2 > 1.0 {
            ("noisier", self.mean_z2)
        } else {
            ("less noisy", 1.0 / self.mean_z2)
        };
        format!(
            "check --spp: the image is {factor:.1}x {word} than {spp} spp predicts \
             (Σz²/entries = {:.2} at the best-fitting lens; ≈ 1 when --spp is right), \
             as if rendered at ≈ {:.0} spp. A lens error does not do this, so the lens fit is \
             not reported",
            self.mean_z2, self.implied_spp
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sixteenfold_spp_error_is_named_and_chance_is_not() {
        let entries = 3 * 4096;
        // 16-spp render judged at 256: Σz² ≈ 16 per entry.
        let m = noise_scale_mismatch(15.7 * entries as f64, entries, 256).unwrap();
        assert!((m.implied_spp - 256.0 / 15.7).abs() < 1e-9);
        assert!(m.message(256).starts_with("check --spp"));
        // The reverse: a 256-spp render judged at 16.
        let m = noise_scale_mismatch(entries as f64 / 16.0, entries, 16).unwrap();
        assert!((m.implied_spp - 256.0).abs() < 1e-9);
        // Right variances (χ² mean within chance) and a 1.5x excess are not called a mismatch.
        assert_eq!(
            noise_scale_mismatch(1.05 * entries as f64, entries, 64),
            None
        );
        assert_eq!(
            noise_scale_mismatch(1.5 * entries as f64, entries, 64),
            None
        );
        // A tiny image: 3x is within 8 sd of chance over 3 entries.
        assert_eq!(noise_scale_mismatch(9.0, 3, 64), None);
    }
}
