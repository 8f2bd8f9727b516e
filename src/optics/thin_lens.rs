//! The thin lens (Potmesil & Chakravarty 1981), with the circle of confusion settled by ray tracing.
//!
//! See `papers/thin-lens-coc.md` for the derivation and for the seed reference's variant.

use crate::param::{NotPositive, finite_positive};
use thiserror::Error;

/// Why a thin lens could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ThinLensError {
    /// A parameter is NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NonFinite {
        /// The parameter's name, with its unit (`focal_length_m`, ...).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter that must be positive is ≤ 0.
    #[error("{name} must be > 0, got {value}")]
    NonPositive {
        /// The parameter's name, with its unit (`focal_length_m`, ...).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The plane in focus is at or inside the focal length, so it has no real image.
    #[error(
        "focus_distance_m ({focus_distance_m} m) must exceed the focal length ({focal_length_m} m): \
         nearer objects form no real image"
    )]
    FocusInsideFocalLength {
        /// The focus distance given, metres.
        focus_distance_m: f64,
        /// The lens's focal length, metres.
        focal_length_m: f64,
    },
}

/// A thin lens focused at a plane, in SI units.
///
/// - `focal_length_m` `f`: focal length, metres, `> 0`.
/// - `aperture_diameter_m` `A`: entrance-pupil diameter, metres, `> 0` (`A = f / N`).
/// - `focus_distance_m` `S1`: distance of the plane in focus from the lens plane, along the optical
///   axis, metres, `> f`.
///
/// ```
/// use camsim::optics::ThinLens;
/// let lens = ThinLens::from_f_number(0.050, 2.0, 2.0).unwrap();
/// // A point at 4 m blurs to A·f·|S2−S1| / (S2·(S1−f)) on the sensor.
/// let c = lens.coc_diameter_m(4.0);
/// assert!((c - 0.025 * 0.050 * 2.0 / (4.0 * 1.95)).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThinLens {
    focal_length_m: f64,
    aperture_diameter_m: f64,
    focus_distance_m: f64,
}

fn positive(name: &'static str, value: f64) -> Result<f64, ThinLensError> {
    finite_positive(value).map_err(|e| match e {
        NotPositive::NonFinite(value) => ThinLensError::NonFinite { name, value },
        NotPositive::NonPositive(value) => ThinLensError::NonPositive { name, value },
    })
}

impl ThinLens {
    /// A lens from its aperture diameter.
    pub fn new(
        focal_length_m: f64,
        aperture_diameter_m: f64,
        focus_distance_m: f64,
    ) -> Result<Self, ThinLensError> {
        let focal_length_m = positive("focal_length_m", focal_length_m)?;
        let aperture_diameter_m = positive("aperture_diameter_m", aperture_diameter_m)?;
        let focus_distance_m = positive("focus_distance_m", focus_distance_m)?;
        if focus_distance_m <= focal_length_m {
            return Err(ThinLensError::FocusInsideFocalLength {
                focus_distance_m,
                focal_length_m,
            });
        }
        Ok(Self {
            focal_length_m,
            aperture_diameter_m,
            focus_distance_m,
        })
    }

    /// A lens from its f-number `N` (dimensionless, `> 0`): `A = f / N`.
    pub fn from_f_number(
        focal_length_m: f64,
        f_number: f64,
        focus_distance_m: f64,
    ) -> Result<Self, ThinLensError> {
        let f = positive("focal_length_m", focal_length_m)?;
        let n = positive("f_number", f_number)?;
        Self::new(f, f / n, focus_distance_m)
    }

    /// The same lens refocused at `focus_distance_m`.
    pub fn with_focus_distance(&self, focus_distance_m: f64) -> Result<Self, ThinLensError> {
        Self::new(
            self.focal_length_m,
            self.aperture_diameter_m,
            focus_distance_m,
        )
    }

    /// Focal length `f`, metres.
    #[must_use]
    pub fn focal_length_m(&self) -> f64 {
        self.focal_length_m
    }
    /// Aperture diameter `A`, metres.
    #[must_use]
    pub fn aperture_diameter_m(&self) -> f64 {
        self.aperture_diameter_m
    }
    /// Aperture radius `A/2`, metres (what Mitsuba and pbrt call the lens radius).
    #[must_use]
    pub fn aperture_radius_m(&self) -> f64 {
        0.5 * self.aperture_diameter_m
    }
    /// f-number `N = f / A`.
    #[must_use]
    pub fn f_number(&self) -> f64 {
        self.focal_length_m / self.aperture_diameter_m
    }
    /// Focus distance `S1`, metres.
    #[must_use]
    pub fn focus_distance_m(&self) -> f64 {
        self.focus_distance_m
    }

    /// Image distance of an object at `depth_m`: `v = f·S/(S−f)`, metres (Gaussian lens equation).
    /// Infinite for `S = f`, negative (virtual) for `S < f`.
    #[must_use]
    pub(crate) fn image_distance_of_m(&self, depth_m: f64) -> f64 {
        let f = self.focal_length_m;
        f * depth_m / (depth_m - f)
    }

    /// Sensor distance `v1 = f·S1/(S1−f)`: where the sensor sits for `S1` to be in focus, metres.
    #[must_use]
    pub fn image_distance_m(&self) -> f64 {
        self.image_distance_of_m(self.focus_distance_m)
    }

    /// Lateral magnification at the focus plane, `m = v1/S1 = f/(S1−f)` (unsigned).
    #[must_use]
    pub fn magnification(&self) -> f64 {
        self.focal_length_m / (self.focus_distance_m - self.focal_length_m)
    }

    /// Signed circle-of-confusion diameter on the sensor for an object at `depth_m` (`S2 > 0`):
    ///
    /// `c = A·f·(S2 − S1) / (S2·(S1 − f))`, metres.
    ///
    /// Positive behind the focal plane (`S2 > S1`), negative in front. Behind the plane the rays
    /// cross before reaching the sensor, so the blur spot is the aperture point-reflected; see
    /// [`ThinLens::sensor_blur_offset_m`]. Confirmed by ray tracing in `src/optics/coc_tests.rs`.
    ///
    /// `depth_m = +∞` (a ray that hits nothing) gives the limit at infinity, `A·f/(S1 − f)`
    /// (`ThinLens::coc_at_infinity_m`).
    #[must_use]
    pub fn signed_coc_m(&self, depth_m: f64) -> f64 {
        let (a, f, s1) = (
            self.aperture_diameter_m,
            self.focal_length_m,
            self.focus_distance_m,
        );
        let denominator = depth_m * (s1 - f);
        if denominator.is_finite() {
            a * f * (depth_m - s1) / denominator
        } else {
            // `S2·(S1 − f)` overflowed (S2 near f64::MAX, or +∞): the same value written as
            // `A·f/(S1 − f) · (1 − S1/S2)` has no product that can overflow and tends to the limit.
            self.coc_at_infinity_m() * (1.0 - s1 / depth_m)
        }
    }

    /// Signed CoC diameter of an object at infinity, `lim_{S2→∞} c = A·f/(S1 − f)`, metres (> 0).
    #[must_use]
    pub(crate) fn coc_at_infinity_m(&self) -> f64 {
        self.aperture_diameter_m * self.focal_length_m
            / (self.focus_distance_m - self.focal_length_m)
    }

    /// Unsigned circle-of-confusion diameter on the sensor, metres: `|signed_coc_m|`.
    #[must_use]
    pub fn coc_diameter_m(&self, depth_m: f64) -> f64 {
        self.signed_coc_m(depth_m).abs()
    }

    /// Where on the sensor, relative to the in-focus image point, the ray through lens point
    /// `lens_point_m` (lens-plane coordinates, metres) from an object at `depth_m` lands:
    /// `−lens_point · c_signed / A`. Sensor coordinates share the lens plane's axes (the sensor
    /// image is not yet flipped into an upright picture).
    #[must_use]
    pub fn sensor_blur_offset_m(&self, lens_point_m: [f64; 2], depth_m: f64) -> [f64; 2] {
        let k = -self.signed_coc_m(depth_m) / self.aperture_diameter_m;
        [k * lens_point_m[0], k * lens_point_m[1]]
    }

    /// The seed reference's formula, `|S2 − S1|·A·f / (S1·(S2 − f))`, metres.
    ///
    /// **Refuted by ray tracing**: it swaps the roles of `S1` and `S2` (it is the blur of an object
    /// at `S1` seen by a lens focused at `S2`). Its ratio to the true CoC is
    /// `S2·(S1−f) / (S1·(S2−f))`: 1 far from the lens, `1/2` for distant objects with `S1 = 2f`.
    /// Kept as a named variant so its error can be measured and rendered (power tests).
    #[must_use]
    pub fn seed_variant_coc_m(&self, depth_m: f64) -> f64 {
        let (a, f, s1) = (
            self.aperture_diameter_m,
            self.focal_length_m,
            self.focus_distance_m,
        );
        (depth_m - s1).abs() * a * f / (s1 * (depth_m - f))
    }

    /// The shader simplification `apertureSize · |depth − focalDistance| / depth`.
    #[must_use]
    pub fn shader_coc(aperture_size: f64, depth_m: f64, focus_distance_m: f64) -> f64 {
        aperture_size * (depth_m - focus_distance_m).abs() / depth_m
    }

    /// The `apertureSize` for which [`ThinLens::shader_coc`] equals the true sensor CoC at every
    /// depth: `A·f/(S1 − f) = A·m`, metres on the sensor. (It is exact, not an approximation, once
    /// this value is used; a constant `apertureSize` chosen any other way is wrong by a constant
    /// factor.)
    #[must_use]
    pub fn shader_aperture_size_m(&self) -> f64 {
        self.aperture_diameter_m * self.magnification()
    }

    /// Hyperfocal distance for a CoC limit `coc_limit_m` (sensor, metres), measured from the lens:
    /// `H = f²/(N·c) + f`. Focused at `H`, everything from `H/2` to infinity is acceptably sharp.
    #[must_use]
    pub fn hyperfocal_m(&self, coc_limit_m: f64) -> f64 {
        let f = self.focal_length_m;
        f * f / (self.f_number() * coc_limit_m) + f
    }

    /// Nearest depth whose CoC is at most `coc_limit_m`: `S1·A·f / (A·f + c·(S1−f))`, metres.
    #[must_use]
    pub fn dof_near_m(&self, coc_limit_m: f64) -> f64 {
        let (af, k) = self.dof_terms(coc_limit_m);
        self.focus_distance_m * af / (af + k)
    }

    /// Farthest depth whose CoC is at most `coc_limit_m`: `S1·A·f / (A·f − c·(S1−f))`, metres;
    /// `f64::INFINITY` at or beyond the hyperfocal focus.
    #[must_use]
    pub fn dof_far_m(&self, coc_limit_m: f64) -> f64 {
        let (af, k) = self.dof_terms(coc_limit_m);
        if af - k <= 0.0 {
            f64::INFINITY
        } else {
            self.focus_distance_m * af / (af - k)
        }
    }

    fn dof_terms(&self, coc_limit_m: f64) -> (f64, f64) {
        let af = self.aperture_diameter_m * self.focal_length_m;
        (
            af,
            coc_limit_m * (self.focus_distance_m - self.focal_length_m),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_reject_bad_input() {
        assert!(matches!(
            ThinLens::new(f64::NAN, 0.01, 1.0),
            Err(ThinLensError::NonFinite { .. })
        ));
        assert!(matches!(
            ThinLens::new(0.05, 0.0, 1.0),
            Err(ThinLensError::NonPositive { .. })
        ));
        assert!(matches!(
            ThinLens::new(0.05, 0.01, 0.05),
            Err(ThinLensError::FocusInsideFocalLength { .. })
        ));
        assert!(ThinLens::from_f_number(0.05, -2.0, 1.0).is_err());
        assert!(ThinLens::from_f_number(0.05, f64::INFINITY, 1.0).is_err());
    }

    #[test]
    fn in_focus_plane_has_zero_coc_and_sign_flips_across_it() {
        let lens = ThinLens::from_f_number(0.05, 2.0, 3.0).unwrap();
        assert_eq!(lens.signed_coc_m(3.0), 0.0);
        assert!(lens.signed_coc_m(5.0) > 0.0);
        assert!(lens.signed_coc_m(1.0) < 0.0);
    }

    #[test]
    fn coc_tends_to_the_limit_at_infinity_without_overflow() {
        // S1 − f > 1 m makes S2·(S1 − f) overflow for S2 near f64::MAX (the bug this guards).
        for focus_m in [1.0, 1.1, 2.0, 50.0] {
            let lens = ThinLens::from_f_number(0.05, 2.0, focus_m).unwrap();
            let limit = 0.025 * 0.05 / (focus_m - 0.05);
            assert_eq!(lens.coc_at_infinity_m(), limit);
            for depth in [1e3, 1e9, 1e308, f64::MAX, f64::INFINITY] {
                // c = A·f·(S2 − S1)/(S2·(S1 − f)) = limit·(1 − S1/S2), exactly in real numbers.
                let expected = limit * (1.0 - focus_m / depth);
                let got = lens.signed_coc_m(depth);
                assert!(
                    (got - expected).abs() <= 1e-14 * limit,
                    "focus {focus_m} depth {depth}: {got} vs {expected}"
                );
            }
            assert_eq!(lens.signed_coc_m(f64::INFINITY), limit);
            assert_eq!(lens.coc_diameter_m(1e308), lens.signed_coc_m(1e308));
        }
    }

    #[test]
    fn dof_limits_have_the_limit_coc() {
        let lens = ThinLens::from_f_number(0.035, 4.0, 3.0).unwrap();
        let c = 30e-6;
        let near = lens.dof_near_m(c);
        let far = lens.dof_far_m(c);
        assert!((lens.coc_diameter_m(near) - c).abs() < 1e-12);
        assert!((lens.coc_diameter_m(far) - c).abs() < 1e-12);
        let h = lens.hyperfocal_m(c);
        let at_h = lens.with_focus_distance(h).unwrap();
        assert!(at_h.dof_far_m(c).is_infinite());
        // Focused at H = f²/(Nc) + f, the near limit is exactly H/2.
        assert!((at_h.dof_near_m(c) - h / 2.0).abs() / h < 1e-12);
    }

    #[test]
    fn shader_form_is_exact_with_aperture_size_a_times_m() {
        let lens = ThinLens::from_f_number(0.1, 2.8, 0.35).unwrap();
        let size = lens.shader_aperture_size_m();
        for depth in [0.2, 0.3, 0.5, 1.0, 10.0, 1e4] {
            let shader = ThinLens::shader_coc(size, depth, lens.focus_distance_m());
            assert!((shader - lens.coc_diameter_m(depth)).abs() <= 1e-15 * (1.0 + shader));
        }
    }
}
