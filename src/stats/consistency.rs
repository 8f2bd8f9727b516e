//! One generic consistency check for every 1D distribution in the crate (statrs-style): it
//! proves that pdf, cdf, inverse cdf, mean and variance describe the same distribution.
//!
//! Checks, for a distribution with finite support `[min, max]`:
//! 1. `pdf(±∞) = 0`, `pdf = 0` just outside the support;
//! 2. `cdf(−∞) = 0`, `cdf(+∞) = 1`, `cdf(min) = 0`, `cdf(max) = 1`;
//! 3. `∫_min^max pdf = 1` and `∫_min^x pdf = cdf(x)` at interior points, by adaptive Simpson;
//! 4. `(cdf(x + h) − cdf(x − h))/2h ≈ pdf(x)` at interior points (central difference);
//! 5. `cdf(inverse_cdf(u)) ≈ u` on a grid of `u`, and `inverse_cdf(u) ∈ [min, max]`;
//! 6. `mean = ∫x·pdf`, `variance = ∫(x − mean)²·pdf` by quadrature.
//!
//! Interior probe points sit at irrational fractions of the support so that they avoid the
//! knots of piecewise densities.

use super::quadrature::integrate_piecewise;
use statrs::distribution::{Continuous, ContinuousCDF};
use statrs::statistics::Distribution;
use thiserror::Error;

/// Tolerances of [`check_continuous`]; absolute, in units of the cdf (probability) except
/// `derivative_rel` (relative to the largest density) and the moment tolerances (relative to
/// the support width, resp. its square).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// `|∫pdf − cdf|`, `|cdf(inverse_cdf(u)) − u|`, limits. Default 1e-9.
    pub probability: f64,
    /// `|Δcdf/Δx − pdf| / max pdf`. Default 1e-4.
    pub derivative_rel: f64,
    /// `|mean − ∫x·pdf| / width` and `|var − ∫(x−μ)²pdf| / width²`. Default 1e-9.
    pub moment_rel: f64,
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
    #[error("support [{min}, {max}] must be finite and non-empty")]
    BadSupport { min: f64, max: f64 },
    #[error("pdf({x}) = {pdf}, expected 0 outside the support")]
    PdfOutsideSupport { x: f64, pdf: f64 },
    #[error("cdf({x}) = {cdf}, expected {expected}")]
    CdfLimit { x: f64, cdf: f64, expected: f64 },
    #[error("∫pdf from min to {x} = {integral}, cdf = {cdf}")]
    IntegralMismatch { x: f64, integral: f64, cdf: f64 },
    #[error("d cdf/dx at {x} = {derivative}, pdf = {pdf}")]
    DerivativeMismatch { x: f64, derivative: f64, pdf: f64 },
    #[error("cdf(inverse_cdf({u})) = {cdf} (inverse_cdf = {x})")]
    InverseMismatch { u: f64, x: f64, cdf: f64 },
    #[error("{what}: closed form {closed}, quadrature {quadrature}")]
    MomentMismatch {
        what: &'static str,
        closed: f64,
        quadrature: f64,
    },
    #[error("pdf({x}) = {pdf} is negative or NaN")]
    BadDensity { x: f64, pdf: f64 },
}

/// What the check measured (the largest discrepancies), for reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConsistencyReport {
    pub total_mass: f64,
    pub max_integral_error: f64,
    pub max_inverse_error: f64,
    pub max_derivative_error_rel: f64,
    pub mean_error: f64,
    pub variance_error: f64,
}

/// Irrational interior fractions for probes (golden-ratio sequence, away from knots).
fn probe_fractions(n: usize) -> impl Iterator<Item = f64> {
    const PHI: f64 = 0.618_033_988_749_894_8;
    (1..=n).map(|k| ((k as f64 * PHI + 0.0137) % 1.0).clamp(0.003, 0.997))
}

/// Run every check on `d`; `breaks` lists interior points where the pdf has kinks or jumps
/// (quadrature is split there; pass `&[]` if unknown — adaptive Simpson still converges).
pub fn check_continuous<D>(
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
    report.total_mass = integrate_piecewise(pdf, min, max, breaks, quad_tol);
    if (report.total_mass - 1.0).abs() > tol.probability {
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
        if !(p >= 0.0) {
            return Err(ConsistencyError::BadDensity { x, pdf: p });
        }
        pdf_max = pdf_max.max(p);
        let integral = integrate_piecewise(pdf, min, x, breaks, quad_tol);
        let err = (integral - d.cdf(x)).abs();
        report.max_integral_error = report.max_integral_error.max(err);
        if err > tol.probability {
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
        if !((cdf - expected).abs() <= tol.probability) {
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
        if err > tol.derivative_rel {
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
            if err > tol.probability || !(min..=max).contains(&x) {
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
    let quad_mean = integrate_piecewise(|x| x * d.pdf(x), min, max, breaks, quad_tol * width);
    let quad_var = integrate_piecewise(
        |x| (x - quad_mean).powi(2) * d.pdf(x),
        min,
        max,
        breaks,
        quad_tol * width * width,
    );
    let mean_err = (closed_mean - quad_mean).abs() / width;
    if !(mean_err <= tol.moment_rel) {
        return Err(ConsistencyError::MomentMismatch {
            what: "mean",
            closed: closed_mean,
            quadrature: quad_mean,
        });
    }
    let var_err = (closed_var - quad_var).abs() / (width * width);
    if !(var_err <= tol.moment_rel) {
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

    /// A uniform whose closed-form variance is wrong: the checker must catch it.
    struct WrongVariance(Uniform);
    impl Continuous<f64, f64> for WrongVariance {
        fn pdf(&self, x: f64) -> f64 {
            self.0.pdf(x)
        }
        fn ln_pdf(&self, x: f64) -> f64 {
            self.0.ln_pdf(x)
        }
    }
    impl ContinuousCDF<f64, f64> for WrongVariance {
        fn cdf(&self, x: f64) -> f64 {
            self.0.cdf(x)
        }
        fn inverse_cdf(&self, p: f64) -> f64 {
            self.0.inverse_cdf(p)
        }
    }
    impl statrs::statistics::Min<f64> for WrongVariance {
        fn min(&self) -> f64 {
            0.0
        }
    }
    impl statrs::statistics::Max<f64> for WrongVariance {
        fn max(&self) -> f64 {
            1.0
        }
    }
    impl Distribution<f64> for WrongVariance {
        fn mean(&self) -> Option<f64> {
            Some(0.5)
        }
        fn variance(&self) -> Option<f64> {
            Some(1.0 / 6.0)
        }
    }

    #[test]
    fn accepts_statrs_uniform_and_rejects_a_wrong_variance() {
        let u = Uniform::new(0.0, 1.0).unwrap();
        check_continuous(&u, &[], &Tolerances::default()).unwrap();
        let bad = WrongVariance(u);
        let err = check_continuous(&bad, &[], &Tolerances::default()).unwrap_err();
        assert!(matches!(
            err,
            ConsistencyError::MomentMismatch {
                what: "variance",
                ..
            }
        ));
    }
}
