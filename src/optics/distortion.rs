//! Lens distortion as OpenCV defines it: Brown–Conrady (`cv2.projectPoints`, with the optional
//! rational `k4–k6`) and the equidistant fisheye (`cv2.fisheye`). Derivation, Jacobian and the
//! convergence argument of the inverse: `papers/lens-distortion.md`.
//!
//! # Units and axes
//! Both maps act on *normalised image coordinates*: `(x, y) = (X/Z, Y_down/Z)` of a camera-space
//! point with `x` = image right and `y` = image **down** (OpenCV's camera frame: camsim's camera
//! space with `y` negated). They are dimensionless (tangents of the field angle). The camera turns
//! them into film pixels with `u = f_px·x + W/2`, `v = f_px·y + H/2`, `f_px = d / pitch`
//! ([`crate::camera::Camera::normalised_from_film_px`]).
//!
//! The forward map ([`Distortion::distort`]) takes an ideal (pinhole) point to where the lens
//! images it; the inverse ([`Distortion::undistort`]) is Newton's method with a backtracking line
//! search, stopped when the residual `|distort(x) − x_d|` is at most [`UNDISTORT_TOLERANCE`].

use glam::{DMat2, DVec2};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Residual at which [`Distortion::undistort`] stops, in normalised units (`× f_px` in pixels:
/// 1e-13 × 10⁴ px = 1e-9 px for a 10⁴ px focal length).
pub(crate) const UNDISTORT_TOLERANCE: f64 = 1e-13;
/// Newton iterations [`Distortion::undistort`] takes at most.
pub(crate) const UNDISTORT_MAX_ITERATIONS: u32 = 100;
/// The largest ideal radius `r = tan θ` a Brown–Conrady model is scanned to (θ ≈ 84.3°): beyond
/// it the model is not used.
pub(crate) const BROWN_CONRADY_MAX_RADIUS: f64 = 10.0;
/// Grid steps of the scan for the first fold (in `s = r²` or `s = θ²`), refined by bisection.
const FOLD_SCAN_STEPS: usize = 20_000;

/// A distortion model as written in a scene file (`camera.distortion`), JSON-tagged by `"type"`;
/// coefficients are dimensionless and default to 0.
///
/// ```
/// use camsim::optics::DistortionSpec;
/// let s: DistortionSpec = serde_json::from_str(r#"{"type": "brown_conrady", "k1": -0.1}"#).unwrap();
/// assert!(matches!(s, DistortionSpec::BrownConrady { k1, .. } if k1 == -0.1));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum DistortionSpec {
    /// OpenCV's pinhole model: radial `k1, k2, k3` (numerator), `k4, k5, k6` (rational
    /// denominator), tangential `p1, p2` (OpenCV's order and signs).
    BrownConrady {
        /// `r²` radial coefficient.
        #[serde(default)]
        k1: f64,
        /// `r⁴` radial coefficient.
        #[serde(default)]
        k2: f64,
        /// `r⁶` radial coefficient.
        #[serde(default)]
        k3: f64,
        /// `r²` coefficient of the rational denominator.
        #[serde(default)]
        k4: f64,
        /// `r⁴` coefficient of the rational denominator.
        #[serde(default)]
        k5: f64,
        /// `r⁶` coefficient of the rational denominator.
        #[serde(default)]
        k6: f64,
        /// First tangential coefficient (OpenCV `p1`: `2·p1·x·y` in `x`).
        #[serde(default)]
        p1: f64,
        /// Second tangential coefficient (OpenCV `p2`: `2·p2·x·y` in `y`).
        #[serde(default)]
        p2: f64,
    },
    /// OpenCV's equidistant fisheye: `θ_d = θ·(1 + k1θ² + k2θ⁴ + k3θ⁶ + k4θ⁸)`, θ the field angle.
    Fisheye {
        /// `θ²` coefficient.
        #[serde(default)]
        k1: f64,
        /// `θ⁴` coefficient.
        #[serde(default)]
        k2: f64,
        /// `θ⁶` coefficient.
        #[serde(default)]
        k3: f64,
        /// `θ⁸` coefficient.
        #[serde(default)]
        k4: f64,
    },
}

crate::tagged::internally_tagged!(DistortionSpec, "type");

/// Why a distortion model could not be built or applied.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum DistortionError {
    /// A coefficient is NaN or infinite.
    #[error("{name}: must be finite, got {value}")]
    NonFinite {
        /// The coefficient (`k1`, `p2`, ...).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The point lies beyond the radius where the model folds back (or its denominator vanishes),
    /// so no ray reaches it; radii are `r = tan θ` (Brown–Conrady) or `θ` in radians (fisheye).
    #[error("radius {radius} is outside the model's invertible domain (< {max_radius})")]
    OutsideDomain {
        /// The point's (ideal) radius.
        radius: f64,
        /// The first fold of the model.
        max_radius: f64,
    },
    /// Newton's method did not reach `UNDISTORT_TOLERANCE`.
    #[error("undistortion did not converge: residual {residual:e} after {iterations} iterations")]
    NotConverged {
        /// Iterations taken.
        iterations: u32,
        /// Final residual `|distort(x) − x_d|`, normalised units.
        residual: f64,
    },
}

/// A validated distortion model. Built by [`Distortion::new`], which also finds the first fold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distortion {
    spec: DistortionSpec,
    /// Ideal radius (`tan θ`, or θ for the fisheye) of the first fold: the model is a bijection
    /// inside it.
    max_radius: f64,
}

/// Smallest `s ∈ (0, s_max]` where `f(s) ≤ 0`, by a grid scan and bisection; `s_max` if none.
fn first_nonpositive(f: impl Fn(f64) -> f64, s_max: f64) -> f64 {
    let h = s_max / FOLD_SCAN_STEPS as f64;
    let Some(k) = (1..=FOLD_SCAN_STEPS).find(|&k| f(k as f64 * h) <= 0.0) else {
        return s_max;
    };
    let (mut lo, mut hi) = ((k - 1) as f64 * h, k as f64 * h);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

impl Distortion {
    /// Validate the coefficients (finite) and find the model's invertible domain.
    pub fn new(spec: DistortionSpec) -> Result<Self, DistortionError> {
        for (name, value) in coefficients(&spec) {
            if !value.is_finite() {
                return Err(DistortionError::NonFinite { name, value });
            }
        }
        let max_radius = match spec {
            DistortionSpec::BrownConrady { .. } => {
                let (k, _) = brown_conrady_coefficients(&spec);
                // g(r) = r·N(s)/D(s), s = r²: g' = [(N + 2sN')·D − 2s·N·D'] / D².
                let fold = |s: f64| {
                    let [n, dn, d, dd] = brown_conrady_radial(k, s);
                    if d <= 0.0 {
                        return -1.0;
                    }
                    (n + 2.0 * s * dn) * d - 2.0 * s * n * dd
                };
                first_nonpositive(fold, BROWN_CONRADY_MAX_RADIUS.powi(2)).sqrt()
            }
            DistortionSpec::Fisheye { k1, k2, k3, k4 } => {
                // θ < π/2 (ideal r = tan θ).
                let fold = |s: f64| fisheye_slope([k1, k2, k3, k4], s);
                first_nonpositive(fold, std::f64::consts::FRAC_PI_2.powi(2)).sqrt()
            }
        };
        Ok(Self { spec, max_radius })
    }

    /// The coefficients as given.
    #[must_use]
    pub fn spec(&self) -> &DistortionSpec {
        &self.spec
    }

    /// The ideal radius of the first fold: `tan θ` (Brown–Conrady; at most
    /// `BROWN_CONRADY_MAX_RADIUS`) or the field angle θ in radians (fisheye; at most π/2).
    #[must_use]
    pub fn max_radius(&self) -> f64 {
        self.max_radius
    }

    /// Whether the map is the identity: a Brown–Conrady model with every coefficient 0 (a fisheye
    /// never is: with zero coefficients it is the equidistant projection `r_d = atan r`).
    #[must_use]
    pub(crate) fn is_identity(&self) -> bool {
        matches!(self.spec, DistortionSpec::BrownConrady { .. })
            && coefficients(&self.spec).iter().all(|&(_, v)| v == 0.0)
    }

    /// The model's own radius of ideal point `x`: `|x|`, or `θ = atan|x|` for the fisheye.
    fn model_radius(&self, x: DVec2) -> f64 {
        match self.spec {
            DistortionSpec::BrownConrady { .. } => x.length(),
            DistortionSpec::Fisheye { .. } => x.length().atan(),
        }
    }

    /// Forward map, ideal → distorted normalised coordinates (OpenCV's formulas); refused beyond
    /// the first fold.
    pub fn distort(&self, ideal: DVec2) -> Result<DVec2, DistortionError> {
        let radius = self.model_radius(ideal);
        if radius.is_nan() || radius >= self.max_radius {
            return Err(DistortionError::OutsideDomain {
                radius,
                max_radius: self.max_radius,
            });
        }
        Ok(self.distort_unchecked(ideal))
    }

    fn distort_unchecked(&self, p: DVec2) -> DVec2 {
        match self.spec {
            DistortionSpec::BrownConrady { .. } => {
                let (k, [p1, p2]) = brown_conrady_coefficients(&self.spec);
                let (x, y) = (p.x, p.y);
                let r2 = x * x + y * y;
                let [n, _, d, _] = brown_conrady_radial(k, r2);
                let radial = n / d;
                DVec2::new(
                    x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                    y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
                )
            }
            DistortionSpec::Fisheye { .. } => {
                let r = p.length();
                if r == 0.0 {
                    return p;
                }
                p * (self.fisheye_theta_d(r.atan()) / r)
            }
        }
    }

    fn fisheye_theta_d(&self, theta: f64) -> f64 {
        let DistortionSpec::Fisheye { k1, k2, k3, k4 } = self.spec else {
            unreachable!("fisheye only")
        };
        let s = theta * theta;
        theta * (1.0 + s * (k1 + s * (k2 + s * (k3 + s * k4))))
    }

    /// Jacobian `∂distort/∂ideal` of the forward map at `p` (columns: ∂/∂x, ∂/∂y), analytic for
    /// both models (`papers/lens-distortion.md` §2–3).
    #[must_use]
    pub(crate) fn jacobian(&self, p: DVec2) -> DMat2 {
        match self.spec {
            DistortionSpec::BrownConrady { .. } => {
                let (k, [p1, p2]) = brown_conrady_coefficients(&self.spec);
                let (x, y) = (p.x, p.y);
                let s = x * x + y * y;
                let [n, dn, d, dd] = brown_conrady_radial(k, s);
                let l = n / d;
                // dL/ds, and ∂s/∂x = 2x.
                let dl = (dn * d - n * dd) / (d * d);
                let xx = l + 2.0 * x * x * dl + 2.0 * p1 * y + 6.0 * p2 * x;
                let xy = 2.0 * x * y * dl + 2.0 * p1 * x + 2.0 * p2 * y;
                let yx = 2.0 * x * y * dl + 2.0 * p1 * x + 2.0 * p2 * y;
                let yy = l + 2.0 * y * y * dl + 6.0 * p1 * y + 2.0 * p2 * x;
                DMat2::from_cols(DVec2::new(xx, yx), DVec2::new(xy, yy))
            }
            DistortionSpec::Fisheye { k1, k2, k3, k4 } => {
                // x_d = σ(r)·x with σ = θ_d(atan r)/r: ∂x_d/∂x = σ·I + (σ'/r)·x xᵀ.
                let r = p.length();
                if r == 0.0 {
                    return DMat2::IDENTITY;
                }
                let theta = r.atan();
                let t2 = theta * theta;
                let slope = fisheye_slope([k1, k2, k3, k4], t2);
                let sigma = self.fisheye_theta_d(theta) / r;
                let dsigma = (slope / (1.0 + r * r) - sigma) / r;
                let k = dsigma / r;
                DMat2::from_cols(
                    DVec2::new(sigma + k * p.x * p.x, k * p.x * p.y),
                    DVec2::new(k * p.x * p.y, sigma + k * p.y * p.y),
                )
            }
        }
    }

    /// Inverse map, distorted → ideal normalised coordinates, by Newton's method (see the module
    /// docs); the solution lies inside the first fold.
    pub fn undistort(&self, distorted: DVec2) -> Result<DVec2, DistortionError> {
        match self.spec {
            DistortionSpec::BrownConrady { .. } => self.undistort_brown_conrady(distorted),
            DistortionSpec::Fisheye { .. } => self.undistort_fisheye(distorted),
        }
    }

    fn undistort_brown_conrady(&self, xd: DVec2) -> Result<DVec2, DistortionError> {
        let residual = |x: DVec2| self.distort_unchecked(x) - xd;
        let inside = |x: DVec2| x.length() < self.max_radius;
        let mut x = if inside(xd) {
            xd
        } else {
            xd * (0.5 * self.max_radius / xd.length())
        };
        let mut f = residual(x);
        for iteration in 0..UNDISTORT_MAX_ITERATIONS {
            if f.length() <= UNDISTORT_TOLERANCE {
                return Ok(x);
            }
            let j = self.jacobian(x);
            if j.determinant().abs() < 1e-300 {
                return Err(DistortionError::NotConverged {
                    iterations: iteration,
                    residual: f.length(),
                });
            }
            let step = -(j.inverse() * f);
            // Backtracking: halve the step until it stays inside the fold and lowers |F|.
            let mut t = 1.0;
            loop {
                let trial = x + step * t;
                if inside(trial) {
                    let ft = residual(trial);
                    if ft.length() < f.length() {
                        x = trial;
                        f = ft;
                        break;
                    }
                }
                t *= 0.5;
                if t < 1e-12 {
                    return Err(DistortionError::NotConverged {
                        iterations: iteration,
                        residual: f.length(),
                    });
                }
            }
        }
        if f.length() <= UNDISTORT_TOLERANCE {
            return Ok(x);
        }
        Err(DistortionError::NotConverged {
            iterations: UNDISTORT_MAX_ITERATIONS,
            residual: f.length(),
        })
    }

    fn undistort_fisheye(&self, xd: DVec2) -> Result<DVec2, DistortionError> {
        let rho = xd.length();
        if rho == 0.0 {
            return Ok(xd);
        }
        let theta_max = self.max_radius;
        let rho_max = self.fisheye_theta_d(theta_max);
        if rho >= rho_max {
            return Err(DistortionError::OutsideDomain {
                radius: rho,
                max_radius: rho_max,
            });
        }
        // θ_d(θ) is increasing on [0, θ_max): bracketed Newton (bisection when a step leaves the
        // bracket), so it always converges.
        let (mut lo, mut hi) = (0.0, theta_max);
        let mut theta = rho.min(0.5 * theta_max);
        for iteration in 0..UNDISTORT_MAX_ITERATIONS {
            let f = self.fisheye_theta_d(theta) - rho;
            if f.abs() <= UNDISTORT_TOLERANCE {
                return Ok(xd * (theta.tan() / rho));
            }
            if f > 0.0 {
                hi = theta;
            } else {
                lo = theta;
            }
            let DistortionSpec::Fisheye { k1, k2, k3, k4 } = self.spec else {
                unreachable!("fisheye only")
            };
            let s = theta * theta;
            let slope = 1.0 + s * (3.0 * k1 + s * (5.0 * k2 + s * (7.0 * k3 + s * 9.0 * k4)));
            let next = theta - f / slope;
            theta = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= f64::EPSILON * hi && iteration > 0 {
                break;
            }
        }
        let residual = (self.fisheye_theta_d(theta) - rho).abs();
        if residual <= UNDISTORT_TOLERANCE {
            return Ok(xd * (theta.tan() / rho));
        }
        Err(DistortionError::NotConverged {
            iterations: UNDISTORT_MAX_ITERATIONS,
            residual,
        })
    }
}

fn coefficients(spec: &DistortionSpec) -> Vec<(&'static str, f64)> {
    match *spec {
        DistortionSpec::BrownConrady { .. } => {
            let ([k1, k2, k3, k4, k5, k6], [p1, p2]) = brown_conrady_coefficients(spec);
            vec![
                ("k1", k1),
                ("k2", k2),
                ("k3", k3),
                ("k4", k4),
                ("k5", k5),
                ("k6", k6),
                ("p1", p1),
                ("p2", p2),
            ]
        }
        DistortionSpec::Fisheye { k1, k2, k3, k4 } => {
            vec![("k1", k1), ("k2", k2), ("k3", k3), ("k4", k4)]
        }
    }
}

/// Brown–Conrady's radial `[k1, …, k6]` and tangential `[p1, p2]` coefficients (zeros for a
/// fisheye, which callers never ask for).
fn brown_conrady_coefficients(spec: &DistortionSpec) -> ([f64; 6], [f64; 2]) {
    spec.brown_conrady().unwrap_or(([0.0; 6], [0.0; 2]))
}

impl DistortionSpec {
    /// Brown–Conrady's radial `[k1, …, k6]` and tangential `[p1, p2]` coefficients; `None` for
    /// the fisheye.
    #[must_use]
    pub(crate) fn brown_conrady(&self) -> Option<([f64; 6], [f64; 2])> {
        match *self {
            DistortionSpec::BrownConrady {
                k1,
                k2,
                k3,
                k4,
                k5,
                k6,
                p1,
                p2,
            } => Some(([k1, k2, k3, k4, k5, k6], [p1, p2])),
            DistortionSpec::Fisheye { .. } => None,
        }
    }

    /// The Brown–Conrady model of radial `k` and tangential `p` (the inverse of
    /// [`DistortionSpec::brown_conrady`]).
    #[cfg(test)]
    pub(crate) fn brown_conrady_from(
        [k1, k2, k3, k4, k5, k6]: [f64; 6],
        [p1, p2]: [f64; 2],
    ) -> Self {
        DistortionSpec::BrownConrady {
            k1,
            k2,
            k3,
            k4,
            k5,
            k6,
            p1,
            p2,
        }
    }
}

/// Brown–Conrady's radial factor `N(s)/D(s)` at `s = r²`: `[N, N', D, D']` (′ = d/ds), with
/// `N = 1 + k1·s + k2·s² + k3·s³` and `D = 1 + k4·s + k5·s² + k6·s³`.
fn brown_conrady_radial([k1, k2, k3, k4, k5, k6]: [f64; 6], s: f64) -> [f64; 4] {
    let n = 1.0 + s * (k1 + s * (k2 + s * k3));
    let dn = k1 + s * (2.0 * k2 + s * 3.0 * k3);
    let d = 1.0 + s * (k4 + s * (k5 + s * k6));
    let dd = k4 + s * (2.0 * k5 + s * 3.0 * k6);
    [n, dn, d, dd]
}

/// The fisheye's `dθ_d/dθ = 1 + 3k1·s + 5k2·s² + 7k3·s³ + 9k4·s⁴` at `s = θ²`.
fn fisheye_slope([k1, k2, k3, k4]: [f64; 4], s: f64) -> f64 {
    1.0 + s * (3.0 * k1 + s * (5.0 * k2 + s * (7.0 * k3 + s * 9.0 * k4)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bc(k1: f64, k2: f64, k3: f64, p1: f64, p2: f64) -> Distortion {
        Distortion::new(DistortionSpec::BrownConrady {
            k1,
            k2,
            k3,
            k4: 0.0,
            k5: 0.0,
            k6: 0.0,
            p1,
            p2,
        })
        .unwrap()
    }

    fn grid() -> impl Iterator<Item = DVec2> {
        (-4..=4)
            .flat_map(|i| (-3..=3).map(move |j| DVec2::new(0.1 * f64::from(i), 0.1 * f64::from(j))))
    }

    #[test]
    fn opencv_formula_by_hand_at_one_point() {
        // x = 0.3, y = -0.2: r² = 0.13; radial = 1 + k1·0.13 + k2·0.0169 + k3·0.002197.
        let d = bc(-0.2, 0.05, 0.01, 0.001, -0.002);
        let radial = 1.0 - 0.2 * 0.13 + 0.05 * 0.0169 + 0.01 * 0.002197;
        let want = DVec2::new(
            0.3 * radial + 2.0 * 0.001 * 0.3 * -0.2 + -0.002 * (0.13 + 2.0 * 0.09),
            -0.2 * radial + 0.001 * (0.13 + 2.0 * 0.04) + 2.0 * -0.002 * 0.3 * -0.2,
        );
        let got = d.distort(DVec2::new(0.3, -0.2)).unwrap();
        assert!((got - want).length() < 1e-16, "{got} vs {want}");
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let fisheye = Distortion::new(DistortionSpec::Fisheye {
            k1: 0.05,
            k2: -0.01,
            k3: 0.002,
            k4: -0.0003,
        })
        .unwrap();
        let bc = Distortion::new(DistortionSpec::BrownConrady {
            k1: -0.3,
            k2: 0.1,
            k3: -0.02,
            k4: 0.05,
            k5: -0.01,
            k6: 0.002,
            p1: 0.003,
            p2: -0.004,
        })
        .unwrap();
        for (d, p) in [bc, fisheye]
            .into_iter()
            .flat_map(|d| grid().map(move |p| (d, p)))
        {
            let h = 1e-6;
            let fd = DMat2::from_cols(
                (d.distort_unchecked(p + DVec2::X * h) - d.distort_unchecked(p - DVec2::X * h))
                    / (2.0 * h),
                (d.distort_unchecked(p + DVec2::Y * h) - d.distort_unchecked(p - DVec2::Y * h))
                    / (2.0 * h),
            );
            let j = d.jacobian(p);
            assert!(
                (j - fd).to_cols_array().iter().all(|e| e.abs() < 1e-8),
                "{p}: {j} vs {fd}"
            );
        }
    }

    #[test]
    fn undistort_inverts_distort_on_a_grid() {
        let models = [
            bc(-0.28, 0.07, 0.0, 0.001, -0.0005),
            bc(0.4, 0.2, 0.05, -0.002, 0.003),
            Distortion::new(DistortionSpec::Fisheye {
                k1: 0.05,
                k2: -0.01,
                k3: 0.002,
                k4: -0.0003,
            })
            .unwrap(),
        ];
        for d in models {
            for p in grid() {
                let q = d.distort(p).unwrap();
                let back = d.undistort(q).unwrap();
                assert!((back - p).length() < 1e-12, "{:?} {p}: {back}", d.spec());
            }
        }
    }

    #[test]
    fn folds_are_found_and_points_beyond_them_refused() {
        // 1 + k1 r²: g' = 1 + 3k1 r² = 0 at r² = 1/(−3k1).
        let d = bc(-0.5, 0.0, 0.0, 0.0, 0.0);
        let fold = (1.0f64 / 1.5).sqrt();
        assert!((d.max_radius() - fold).abs() < 1e-12, "{}", d.max_radius());
        assert!(matches!(
            d.distort(DVec2::new(0.9, 0.0)),
            Err(DistortionError::OutsideDomain { .. })
        ));
        // The fold's image is the largest distorted radius; beyond it there is no solution.
        let beyond = DVec2::new(fold * (1.0 - 0.5 * fold * fold) * 1.01, 0.0);
        assert!(d.undistort(beyond).is_err());
        assert_eq!(
            bc(0.0, 0.0, 0.0, 0.0, 0.0).max_radius(),
            BROWN_CONRADY_MAX_RADIUS
        );
        let e = Distortion::new(DistortionSpec::Fisheye {
            k1: f64::NAN,
            k2: 0.0,
            k3: 0.0,
            k4: 0.0,
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "k1: must be finite, got NaN");
    }

    #[test]
    fn zero_coefficients_are_the_identity() {
        let d = bc(0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(d.is_identity());
        for p in grid() {
            assert_eq!(d.distort(p).unwrap(), p);
            assert_eq!(d.undistort(p).unwrap(), p);
        }
    }
}
