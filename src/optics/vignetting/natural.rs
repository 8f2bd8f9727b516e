//! Natural vignetting: the irradiance a uniform circular aperture gives an off-axis film point,
//! exactly (Foote 1915), beside the cos⁴ law it tends to for a small aperture
//! (`papers/vignetting.md` §2).

/// Exact relative illumination `E(h)/E(0)` at a film point at height `h = τ·z` from the axis, for a
/// Lambertian disk of radius `R = ρ·z` at axial distance `z` (a thin lens's aperture seen from its
/// sensor, `z = v`):
///
/// `E(h) = (πL/2)·[1 − (z² + h² − R²)/√((z² + h² + R²)² − 4h²R²)]`, `E(0) = πL·R²/(z² + R²)`,
///
/// evaluated without cancellation as `RI = 2(1 + ρ²)/(D·(D + 1 + τ² − ρ²))` with
/// `D = √((1 + τ² + ρ²)² − 4τ²ρ²)` (the paper's §2.2). `tan_theta = τ ≥ 0` is the tangent of the
/// chief ray's angle to the axis, `rho = R/z > 0`.
#[must_use]
pub fn relative_illumination_exact(tan_theta: f64, rho: f64) -> f64 {
    let (t2, r2) = (tan_theta * tan_theta, rho * rho);
    let a = 1.0 + t2;
    let d = ((a + r2).powi(2) - 4.0 * t2 * r2).sqrt();
    2.0 * (1.0 + r2) / (d * (d + a - r2))
}

/// The cos⁴ law, `1/(1 + τ²)²`: the small-aperture limit of [`relative_illumination_exact`].
#[must_use]
pub fn relative_illumination_cos4(tan_theta: f64) -> f64 {
    let c2 = 1.0 / (1.0 + tan_theta * tan_theta);
    c2 * c2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exact_law_is_one_on_axis_and_tends_to_cos4_for_a_small_aperture() {
        for rho in [1e-4, 0.1, 0.5, 2.0] {
            assert!((relative_illumination_exact(0.0, rho) - 1.0).abs() < 1e-14);
        }
        for tau in [0.1, 0.5, 1.0] {
            let (e, c) = (
                relative_illumination_exact(tau, 1e-4),
                relative_illumination_cos4(tau),
            );
            assert!((e / c - 1.0).abs() < 1e-7, "{e} {c}");
        }
    }

    #[test]
    fn the_stable_form_equals_footes_formula() {
        let (z, r) = (1.0, 0.5);
        for h in [0.0, 0.2, 0.7, 1.5] {
            let foote = |h: f64| {
                0.5 * (1.0
                    - (z * z + h * h - r * r)
                        / ((z * z + h * h + r * r).powi(2) - 4.0 * h * h * r * r).sqrt())
            };
            let want = foote(h) / (r * r / (z * z + r * r));
            let got = relative_illumination_exact(h / z, r / z);
            assert!((got - want).abs() < 1e-12, "{h}: {got} {want}");
        }
    }
}
