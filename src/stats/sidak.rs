//! Šidák correction for a family of independent tests.
//!
//! Running `m` independent tests each at level `α₁` rejects at least one true null with
//! probability `1 − (1 − α₁)^m`. To hold that family-wise rate at `α`, test each at
//! `α₁ = 1 − (1 − α)^(1/m)` (Šidák 1967; Mitsuba 3's `chi2.py` does the same).

/// Invalid Šidák parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SidakError {
    /// The family-wise level must lie in (0, 1).
    #[error("significance level must be in (0, 1), got {0}")]
    BadAlpha(f64),
    /// At least one test.
    #[error("test count must be ≥ 1, got 0")]
    NoTests,
}

/// Per-test level `α₁ = 1 − (1 − α)^(1/m)` for a family-wise level `α` over `m` tests.
///
/// Computed as `−expm1(ln1p(−α)/m)` so tiny levels keep full precision.
pub(crate) fn sidak_per_test_alpha(
    family_alpha: f64,
    test_count: usize,
) -> Result<f64, SidakError> {
    if !(family_alpha > 0.0 && family_alpha < 1.0) {
        return Err(SidakError::BadAlpha(family_alpha));
    }
    if test_count == 0 {
        return Err(SidakError::NoTests);
    }
    Ok(-((-family_alpha).ln_1p() / test_count as f64).exp_m1())
}

/// Family-wise level `1 − (1 − α₁)^m` of `m` tests each at `α₁` (the inverse of
/// [`sidak_per_test_alpha`]).
#[cfg(test)]
pub(crate) fn sidak_family_alpha(
    per_test_alpha: f64,
    test_count: usize,
) -> Result<f64, SidakError> {
    if !(per_test_alpha > 0.0 && per_test_alpha < 1.0) {
        return Err(SidakError::BadAlpha(per_test_alpha));
    }
    if test_count == 0 {
        return Err(SidakError::NoTests);
    }
    Ok(-((-per_test_alpha).ln_1p() * test_count as f64).exp_m1())
}

/// Infallible form of `sidak_per_test_alpha` for fixed, known-good levels: `α` is clamped into
/// (0, 1) and `m` to at least 1.
#[must_use]
pub fn sidak(family_alpha: f64, test_count: usize) -> f64 {
    let alpha = family_alpha.clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON);
    sidak_per_test_alpha(alpha, test_count.max(1)).expect("clamped inputs are valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_known_values() {
        assert!((sidak_per_test_alpha(0.05, 1).unwrap() - 0.05).abs() < 1e-16);
        // 1 − 0.95^(1/2) = 0.025320565519103666...
        assert!((sidak_per_test_alpha(0.05, 2).unwrap() - 0.025_320_565_519_103_666).abs() < 1e-15);
        let a1 = sidak_per_test_alpha(1e-4, 40).unwrap();
        // Slightly above Bonferroni α/m: relative excess ≈ (m − 1)α/(2m).
        assert!(a1 > 1e-4 / 40.0 && a1 < 1e-4 / 40.0 * (1.0 + 1e-4));
        assert!((sidak_family_alpha(a1, 40).unwrap() - 1e-4).abs() < 1e-18);
        assert_eq!(sidak_per_test_alpha(0.0, 3), Err(SidakError::BadAlpha(0.0)));
        assert_eq!(sidak_per_test_alpha(0.1, 0), Err(SidakError::NoTests));
    }
}
