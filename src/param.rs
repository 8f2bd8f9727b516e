//! The one check of a scalar parameter that must be a finite number > 0, shared by the
//! constructors (thin lens, shutter angle, χ² settings, exact areas), the scene reader and the
//! CLI, each of which words the error in its own terms.

/// Why a value is not a finite number > 0.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub(crate) enum NotPositive {
    /// NaN or ±∞.
    #[error("must be a finite number, got {0}")]
    NonFinite(f64),
    /// Finite but ≤ 0.
    #[error("must be > 0, got {0}")]
    NonPositive(f64),
}

/// `value` if it is finite and > 0.
pub(crate) fn finite_positive(value: f64) -> Result<f64, NotPositive> {
    if !value.is_finite() {
        Err(NotPositive::NonFinite(value))
    } else if value <= 0.0 {
        Err(NotPositive::NonPositive(value))
    } else {
        Ok(value)
    }
}

/// Whether `value` is finite and > 0.
pub(crate) fn is_finite_positive(value: f64) -> bool {
    finite_positive(value).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_only_finite_positive_values() {
        assert_eq!(finite_positive(2.5), Ok(2.5));
        assert_eq!(finite_positive(f64::MIN_POSITIVE), Ok(f64::MIN_POSITIVE));
        assert_eq!(finite_positive(0.0), Err(NotPositive::NonPositive(0.0)));
        assert_eq!(finite_positive(-1.0), Err(NotPositive::NonPositive(-1.0)));
        assert_eq!(
            finite_positive(f64::INFINITY),
            Err(NotPositive::NonFinite(f64::INFINITY))
        );
        assert!(matches!(
            finite_positive(f64::NAN),
            Err(NotPositive::NonFinite(_))
        ));
        assert!(!is_finite_positive(-0.0));
    }
}
