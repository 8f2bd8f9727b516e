//! One generic consistency check for every 1D distribution in the crate (statrs-style): it
//! proves that pdf, cdf, inverse cdf, mean and variance describe the same distribution.
//!
//! Checks, for a distribution with finite support `[min, max]`:
//! 1. `pdf(±∞) = 0`, `pdf = 0` just outside the support;
//! 2. `cdf(−∞) = 0`, `cdf(+∞) = 1`, `cdf(min) = 0`, `cdf(max) = 1`;
//! 3. `∫_min^max pdf = 1` and `∫_min^x pdf = cdf(x)` at interior points, by adaptive Gauss–Kronrod;
//! 4. `(cdf(x + h) − cdf(x − h))/2h ≈ pdf(x)` at interior points (central difference);
//! 5. `cdf(inverse_cdf(u)) ≈ u` on a grid of `u`, and `inverse_cdf(u) ∈ [min, max]`;
//! 6. `mean = ∫x·pdf`, `variance = ∫(x − mean)²·pdf` by quadrature.
//!
//! Interior probe points sit at irrational fractions of the support so that they avoid the
//! knots of piecewise densities.

use super::quadrature::{Tolerance as QuadTolerance, integrate};
use statrs::distribution::{Continuous, ContinuousCDF};
use statrs::statistics::Distribution;
use thiserror::Error;

/// Tolerances of [`check_continuous`]; absolute, in units of the cdf (probability) except
/// `derivative_rel` (relative to the largest density) and the moment tolerances (relative to
/// the support width, resp. its square).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tolerances {
    /// `|∫pdf − cdf|`, `|cdf(inverse_cdf(u)) − u|`, limits. Default 1e-9.
    pub probability: f64,
    /// `|Δcdf/Δx − pdf| / max pdf`. Default 1e-4.
    pub(crate) derivative_rel: f64,
    /// `|mean − ∫x·pdf| / width` and `|var − ∫(x−μ)²pdf| / width²`. Default 1e-9.
    pub(crate) moment_rel: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            probability: 1e-9,
            derivative_rel: 1e-4,
            moment_rel: 1e-9,
        }
    }
}

/// Which check failed, with the values that disagree.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConsistencyError {
    /// The support `[min, max]` is infinite, NaN or empty.
    #[error("support [{min}, {max}] must be finite and non-empty")]
    BadSupport {
        /// `d.min()`.
        min: f64,
        /// `d.max()`.
        max: f64,
    },
    /// The pdf is not 0 at a point outside the support (or at ±∞).
    #[error("pdf({x}) = {pdf}, expected 0 outside the support")]
    PdfOutsideSupport {
        /// The probe point.
        x: f64,
        /// The pdf there.
        pdf: f64,
    },
    /// The cdf misses 0 at `min` and −∞, or 1 at `max` and +∞.
    #[error("cdf({x}) = {cdf}, expected {expected}")]
    CdfLimit {
        /// The probe point.
        x: f64,
        /// The cdf there.
        cdf: f64,
        /// The limit it should have (0 or 1).
        expected: f64,
    },
    /// The pdf's integral from `min` to `x` differs from `cdf(x)` (at `x = max`: the total mass
    /// differs from 1).
    #[error("∫pdf from min to {x} = {integral}, cdf = {cdf}")]
    IntegralMismatch {
        /// The upper limit of the integral.
        x: f64,
        /// `∫_min^x pdf` by adaptive quadrature.
        integral: f64,
        /// `cdf(x)`.
        cdf: f64,
    },
    /// The cdf's central difference differs from the pdf (relative to the pdf's maximum).
    #[error("d cdf/dx at {x} = {derivative}, pdf = {pdf}")]
    DerivativeMismatch {
        /// The probe point.
        x: f64,
        /// The cdf's central difference there.
        derivative: f64,
        /// The pdf there.
        pdf: f64,
    },
    /// `cdf(inverse_cdf(u))` differs from `u`, or `inverse_cdf(u)` leaves the support.
    #[error("cdf(inverse_cdf({u})) = {cdf} (inverse_cdf = {x})")]
    InverseMismatch {
        /// The probability probed, in `[0, 1]`.
        u: f64,
        /// `inverse_cdf(u)`.
        x: f64,
        /// `cdf(x)`.
        cdf: f64,
    },
    /// A closed-form moment differs from its quadrature (relative to the support width or its
    /// square).
    #[error("{what}: closed form {closed}, quadrature {quadrature}")]
    MomentMismatch {
        /// Which moment: `"mean"` or `"variance"`.
        what: &'static str,
        /// The distribution's `mean()` / `variance()` (NaN if it has none).
        closed: f64,
        /// The same moment by quadrature of the pdf.
        quadrature: f64,
    },
    /// The pdf is negative or NaN inside the support.
    #[error("pdf({x}) = {pdf} is negative or NaN")]
    BadDensity {
        /// The probe point.
        x: f64,
        /// The pdf there.
        pdf: f64,
    },
}

/// What the check measured (the largest discrepancies), for reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConsistencyReport {
    /// `∫pdf` over the support (1 for a normalised density).
    pub(crate) total_mass: f64,
    /// Largest `|∫_min^x pdf − cdf(x)|` over the probes (probability, absolute).
    pub(crate) max_integral_error: f64,
    /// Largest `|cdf(inverse_cdf(u)) − u|` over the probes (probability, absolute).
    pub(crate) max_inverse_error: f64,
    /// Largest `|cdf′(x) − pdf(x)|` over the probes, relative to the pdf's maximum.
    pub(crate) max_derivative_error_rel: f64,
    /// `|mean − quadrature mean|` relative to the support width.
    pub(crate) mean_error: f64,
    /// `|variance − quadrature variance|` relative to the squared support width.
    pub(crate) variance_error: f64,
}

/// `err > tol`, and NaN counts as exceeding.
fn exceeds(err: f64, tol: f64) -> bool {
    err.is_nan() || err > tol
}

/// Irrational interior fractions for probes (golden-ratio sequence, away from knots).
fn probe_fractions(n: usize) -> impl Iterator<Item = f64> {
    const PHI: f64 = 0.618_033_988_749_894_8;
    (1..=n).map(|k| ((k as f64 * PHI + 0.0137) % 1.0).clamp(0.003, 0.997))
}

/// Run every check on `d`; `breaks` lists interior points where the pdf has kinks or jumps
/// (quadrature is split there; pass `&[]` if unknown — adaptive Gauss–Kronrod still converges).
pub(crate) fn check_continuous<D>(
    d: &D,
    breaks: &[f64],
    tol: &Tolerances,
) -> Result<ConsistencyReport, ConsistencyError>
where
    D: Continuous<f64, f64> + ContinuousCDF<f64, f64> + Distribution<f64>,
{
    let (min, max) = (d.min(), d.max());
    if !(min.is_finite() && max.is_finite() && max > min) {
        return Err(ConsistencyError::BadSupport { min, max });
    }
    let width = max - min;
    let mut report = ConsistencyReport::default();
    check_outside(d, min, max, width)?;
    check_limits(d, min, max, tol)?;
    let quad_tol = tol.probability * 1e-2;
    let pdf = |x: f64| d.pdf(x);
    report.total_mass = integral_1d(pdf, min, max, breaks, quad_tol);
    if exceeds((report.total_mass - 1.0).abs(), tol.probability) {
        return Err(ConsistencyError::IntegralMismatch {
            x: max,
            integral: report.total_mass,
            cdf: 1.0,
        });
    }
    let mut pdf_max: f64 = 0.0;
    for frac in probe_fractions(24) {
        let x = min + frac * width;
        let p = d.pdf(x);
        if p.is_nan() || p < 0.0 {
            return Err(ConsistencyError::BadDensity { x, pdf: p });
        }
        pdf_max = pdf_max.max(p);
        let integral = integral_1d(pdf, min, x, breaks, quad_tol);
        let err = (integral - d.cdf(x)).abs();
        report.max_integral_error = report.max_integral_error.max(err);
        if exceeds(err, tol.probability) {
            return Err(ConsistencyError::IntegralMismatch {
                x,
                integral,
                cdf: d.cdf(x),
            });
        }
    }
    report.max_derivative_error_rel = check_derivative(d, min, width, breaks, pdf_max, tol)?;
    report.max_inverse_error = check_inverse(d, min, max, tol)?;
    let (mean_err, var_err) = check_moments(d, min, max, breaks, tol, quad_tol)?;
    report.mean_error = mean_err;
    report.variance_error = var_err;
    Ok(report)
}

/// `∫_a^b f` split at `breaks`, to absolute tolerance `abs_tol`.
fn integral_1d<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, breaks: &[f64], abs_tol: f64) -> f64 {
    integrate(|x| [f(x)], a, b, breaks, QuadTolerance::absolute(abs_tol)).value[0]
}

fn check_outside<D: Continuous<f64, f64>>(
    d: &D,
    min: f64,
    max: f64,
    width: f64,
) -> Result<(), ConsistencyError> {
    let outside = [
        f64::NEG_INFINITY,
        f64::INFINITY,
        min - 1e-9 * width.max(1.0),
        max + 1e-9 * width.max(1.0),
        min - width,
        max + width,
    ];
    for x in outside {
        let pdf = d.pdf(x);
        if pdf != 0.0 {
            return Err(ConsistencyError::PdfOutsideSupport { x, pdf });
        }
    }
    Ok(())
}

fn check_limits<D: ContinuousCDF<f64, f64>>(
    d: &D,
    min: f64,
    max: f64,
    tol: &Tolerances,
) -> Result<(), ConsistencyError> {
    let limits = [
        (f64::NEG_INFINITY, 0.0),
        (min, 0.0),
        (max, 1.0),
        (f64::INFINITY, 1.0),
    ];
    for (x, expected) in limits {
        let cdf = d.cdf(x);
        let err = (cdf - expected).abs();
        if err.is_nan() || err > tol.probability {
            return Err(ConsistencyError::CdfLimit { x, cdf, expected });
        }
    }
    Ok(())
}

fn check_derivative<D>(
    d: &D,
    min: f64,
    width: f64,
    breaks: &[f64],
    pdf_max: f64,
    tol: &Tolerances,
) -> Result<f64, ConsistencyError>
where
    D: Continuous<f64, f64> + ContinuousCDF<f64, f64>,
{
    let h = 1e-6 * width;
    let mut worst: f64 = 0.0;
    for frac in probe_fractions(24) {
        let x = min + frac * width;
        // A difference straddling a kink is still fine; one straddling a jump is not.
        if breaks.iter().any(|&b| (b - x).abs() <= 2.0 * h) {
            continue;
        }
        let derivative = (d.cdf(x + h) - d.cdf(x - h)) / (2.0 * h);
        let err = (derivative - d.pdf(x)).abs() / pdf_max.max(f64::MIN_POSITIVE);
        worst = worst.max(err);
        if exceeds(err, tol.derivative_rel) {
            return Err(ConsistencyError::DerivativeMismatch {
                x,
                derivative,
                pdf: d.pdf(x),
            });
        }
    }
    Ok(worst)
}

fn check_inverse<D: ContinuousCDF<f64, f64>>(
    d: &D,
    min: f64,
    max: f64,
    tol: &Tolerances,
) -> Result<f64, ConsistencyError> {
    let mut worst: f64 = 0.0;
    for k in 0..=64 {
        let u = k as f64 / 64.0;
        for u in [u, (u + 0.5 / 64.0).min(1.0)] {
            let x = d.inverse_cdf(u);
            let cdf = d.cdf(x);
            let err = (cdf - u).abs();
            worst = worst.max(err);
            if exceeds(err, tol.probability) || !(min..=max).contains(&x) {
                return Err(ConsistencyError::InverseMismatch { u, x, cdf });
            }
        }
    }
    Ok(worst)
}

fn check_moments<D>(
    d: &D,
    min: f64,
    max: f64,
    breaks: &[f64],
    tol: &Tolerances,
    quad_tol: f64,
) -> Result<(f64, f64), ConsistencyError>
where
    D: Continuous<f64, f64> + Distribution<f64>,
{
    let width = max - min;
    let closed_mean = d.mean().unwrap_or(f64::NAN);
    let closed_var = d.variance().unwrap_or(f64::NAN);
    let quad_mean = integral_1d(|x| x * d.pdf(x), min, max, breaks, quad_tol * width);
    let quad_var = integral_1d(
        |x| (x - quad_mean).powi(2) * d.pdf(x),
        min,
        max,
        breaks,
        quad_tol * width * width,
    );
    let mean_err = (closed_mean - quad_mean).abs() / width;
    if mean_err.is_nan() || mean_err > tol.moment_rel {
        return Err(ConsistencyError::MomentMismatch {
            what: "mean",
            closed: closed_mean,
            quadrature: quad_mean,
        });
    }
    let var_err = (closed_var - quad_var).abs() / (width * width);
    if var_err.is_nan() || var_err > tol.moment_rel {
        return Err(ConsistencyError::MomentMismatch {
            what: "variance",
            closed: closed_var,
            quadrature: quad_var,
        });
    }
    Ok((mean_err, var_err))
}

#[cfg(test)]
mod tests {
    use super::*;
    use statrs::distribution::Uniform;

    /// A distribution on [0, 1] assembled from parts, so each part can be broken on purpose.
    struct Parts {
        pdf: fn(f64) -> f64,
        cdf: fn(f64) -> f64,
        inv: fn(f64) -> f64,
        mean: f64,
        var: f64,
    }
    impl Continuous<f64, f64> for Parts {
        fn pdf(&self, x: f64) -> f64 {
            if (0.0..=1.0).contains(&x) {
                (self.pdf)(x)
            } else {
                0.0
            }
        }
        fn ln_pdf(&self, x: f64) -> f64 {
            self.pdf(x).ln()
        }
    }
    impl ContinuousCDF<f64, f64> for Parts {
        fn cdf(&self, x: f64) -> f64 {
            (self.cdf)(x.clamp(0.0, 1.0))
        }
        fn inverse_cdf(&self, p: f64) -> f64 {
            (self.inv)(p)
        }
    }
    impl statrs::statistics::Min<f64> for Parts {
        fn min(&self) -> f64 {
            0.0
        }
    }
    impl statrs::statistics::Max<f64> for Parts {
        fn max(&self) -> f64 {
            1.0
        }
    }
    impl Distribution<f64> for Parts {
        fn mean(&self) -> Option<f64> {
            Some(self.mean)
        }
        fn variance(&self) -> Option<f64> {
            Some(self.var)
        }
    }

    /// p(x) = 2x: F = x², F⁻¹ = √u, mean 2/3, variance 1/18.
    fn ramp() -> Parts {
        Parts {
            pdf: |x| 2.0 * x,
            cdf: |x| x * x,
            inv: f64::sqrt,
            mean: 2.0 / 3.0,
            var: 1.0 / 18.0,
        }
    }

    #[test]
    fn accepts_correct_distributions() {
        let u = Uniform::new(0.0, 1.0).unwrap();
        check_continuous(&u, &[], &Tolerances::default()).unwrap();
        check_continuous(&ramp(), &[], &Tolerances::default()).unwrap();
    }

    #[test]
    fn rejects_each_kind_of_inconsistency() {
        let tol = Tolerances::default();
        let wrong_var = Parts {
            var: 1.0 / 12.0,
            ..ramp()
        };
        assert!(matches!(
            check_continuous(&wrong_var, &[], &tol),
            Err(ConsistencyError::MomentMismatch {
                what: "variance",
                ..
            })
        ));
        let wrong_mean = Parts {
            mean: 0.5,
            ..ramp()
        };
        assert!(matches!(
            check_continuous(&wrong_mean, &[], &tol),
            Err(ConsistencyError::MomentMismatch { what: "mean", .. })
        ));
        let wrong_inverse = Parts {
            inv: |u| u,
            ..ramp()
        };
        assert!(matches!(
            check_continuous(&wrong_inverse, &[], &tol),
            Err(ConsistencyError::InverseMismatch { .. })
        ));
        // Density of the right total mass but the wrong shape: ∫pdf ≠ cdf inside.
        let wrong_pdf = Parts {
            pdf: |x| 6.0 * x * (1.0 - x),
            ..ramp()
        };
        assert!(matches!(
            check_continuous(&wrong_pdf, &[], &tol),
            Err(ConsistencyError::IntegralMismatch { .. })
        ));
        // Unnormalised density.
        let heavy = Parts {
            pdf: |x| 2.2 * x,
            ..ramp()
        };
        assert!(matches!(
            check_continuous(&heavy, &[], &tol),
            Err(ConsistencyError::IntegralMismatch { .. })
        ));
    }
}
