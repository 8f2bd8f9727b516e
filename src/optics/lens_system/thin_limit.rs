//! The thin-lens limit of a real lens system (`papers/real-lens-systems.md` §5): a thin stopped
//! singlet, and the CoC of the real rays from an on-axis point through its stop's rim. Used by
//! `tests/lens_thin_limit.rs` and by `camsim validate`'s `lens` group.

use super::{Interface, LensRay, LensSystem, LensSystemError, at_plane};
use glam::DVec3;

/// A 2 mm biconvex singlet, n = 1.5, R = ±100 mm (f ≈ 100.3 mm), its stop `stop_diameter_mm`
/// wide at its front vertex (the entrance pupil is then the stop itself).
pub(crate) fn stopped_singlet(stop_diameter_mm: f64) -> Result<LensSystem, LensSystemError> {
    let row = |radius_mm, thickness_mm, eta, aperture_diameter_mm| Interface {
        radius_mm,
        thickness_mm,
        eta,
        aperture_diameter_mm,
    };
    LensSystem::new(vec![
        row(0.0, 0.0, 0.0, stop_diameter_mm),
        row(100.0, 2.0, 1.5, 30.0),
        row(-100.0, 0.0, 1.0, 30.0),
    ])
}

/// CoC diameter, mm, of the real ray from the on-axis point `depth_m` in front of the front
/// principal plane through the rim of a front stop, on the film focused at `focus_m` (the
/// stop must be the first row: its rim is then the entrance pupil's). `None` when the ray is
/// blocked or the focus is not real.
#[must_use]
pub(crate) fn front_stop_coc_mm(lens: &LensSystem, focus_m: f64, depth_m: f64) -> Option<f64> {
    let c = lens.cardinal_points();
    let film_z = lens.film_z_mm(focus_m * 1e3).ok()?;
    let object = DVec3::new(0.0, 0.0, c.front_principal_z_mm - depth_m * 1e3);
    let rim = DVec3::new(0.5 * c.entrance_pupil_diameter_mm * (1.0 - 1e-9), 0.0, 0.0);
    let out = lens
        .trace_to_image(LensRay {
            origin_mm: object,
            direction: (rim - object).normalize(),
        })
        .ok()?;
    Some(2.0 * at_plane(&out, film_z)?.x.abs())
}

/// f-numbers of the thin-limit study.
pub(crate) const F_NUMBERS: [f64; 3] = [8.0, 16.0, 32.0];
/// Focus distance and on-axis point depth of the thin-limit study, m.
pub(crate) const FOCUS_AND_DEPTH_M: (f64, f64) = (2.0, 4.0);

/// The singlet's real CoC against the thin-lens CoC of focal length `thin_focal_mm` at each of
/// `F_NUMBERS` (stop `f/N` wide, f the singlet's EFL).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThinLimit {
    /// `(real − thin)/thin` per f-number.
    pub relative_difference: [f64; 3],
}

impl ThinLimit {
    /// The study with the thin lens of focal length `thin_focal_mm` (the singlet's EFL is the
    /// right one), or `None` if a ray is blocked.
    #[must_use]
    pub fn measure(thin_focal_mm: f64) -> Option<Self> {
        let (focus_m, depth_m) = FOCUS_AND_DEPTH_M;
        let f_mm = stopped_singlet(10.0).ok()?.cardinal_points().efl_mm;
        let mut relative_difference = [0.0; 3];
        for (d, n) in relative_difference.iter_mut().zip(F_NUMBERS) {
            let lens = stopped_singlet(f_mm / n).ok()?;
            let thin =
                crate::optics::ThinLens::from_f_number(thin_focal_mm * 1e-3, n, focus_m).ok()?;
            let expected = thin.coc_diameter_m(depth_m) * 1e3;
            *d = (front_stop_coc_mm(&lens, focus_m, depth_m)? - expected) / expected;
        }
        Some(Self {
            relative_difference,
        })
    }

    /// The singlet's own EFL, mm (the thin lens the study should use).
    #[must_use]
    pub fn singlet_efl_mm() -> f64 {
        stopped_singlet(10.0).map_or(f64::NAN, |l| l.cardinal_points().efl_mm)
    }

    /// `K = difference·N²` per f-number: constant when the difference is spherical aberration.
    #[must_use]
    pub fn k(&self) -> [f64; 3] {
        let mut k = self.relative_difference;
        for (v, n) in k.iter_mut().zip(F_NUMBERS) {
            *v *= n * n;
        }
        k
    }

    /// The paraxial residual, the difference's `N → ∞` limit by one Richardson step on the last
    /// two f-numbers (`K/N²` cancels): 0 for the right thin lens.
    #[must_use]
    pub fn paraxial_residual(&self) -> f64 {
        let [_, e16, e32] = self.relative_difference;
        (4.0 * e32 - e16) / 3.0
    }
}
