//! The thin-lens limit study (`papers/real-lens-systems.md` §5): the real CoC of a thin stopped
//! singlet against the thin lens's for an on-axis point, at three f-numbers. The difference is
//! the singlet's spherical aberration, `K/N²`, and its paraxial limit (`N → ∞`) vanishes for the
//! thin lens of the singlet's EFL. Judged by `camsim validate`'s `lens/thin-lens-limit`.

use camsim::optics::ThinLens;
use camsim::optics::lens_system::thin_limit::{front_stop_coc_mm, stopped_singlet};

/// f-numbers of the thin-limit study.
pub const F_NUMBERS: [f64; 3] = [8.0, 16.0, 32.0];
/// Focus distance and on-axis point depth of the thin-limit study, m.
pub const FOCUS_AND_DEPTH_M: (f64, f64) = (2.0, 4.0);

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
            let thin = ThinLens::from_f_number(thin_focal_mm * 1e-3, n, focus_m).ok()?;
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

#[cfg(test)]
mod tests {
    use super::ThinLimit;

    #[test]
    fn a_thin_singlet_reproduces_the_thin_lens_coc_within_its_spherical_aberration() {
        let study = ThinLimit::measure(ThinLimit::singlet_efl_mm()).unwrap();
        let k = study.k();
        eprintln!(
            "relative differences {:?}, K = e·N²: {k:.3?}",
            study.relative_difference
        );
        // Spherical aberration: the marginal ray's transverse error grows as y³ and the CoC as y, so
        // the relative difference is K/N² + c with c the paraxial residual. Measured K ≈ 16.
        assert!(
            k.iter().all(|&v| (v / k[2] - 1.0).abs() < 0.05),
            "not ∝ 1/N²: {k:?}"
        );
        assert!(study.paraxial_residual().abs() < 1e-3, "{study:?}");
        // Twin: the thin lens given the lensmaker's thin focal length R/(2(n − 1)) = 100 mm instead of
        // the singlet's EFL (its 2 mm thickness ignored) leaves a residual the check catches.
        let thin = ThinLimit::measure(100.0).unwrap();
        eprintln!(
            "thin-formula twin residual {:.2e}",
            thin.paraxial_residual()
        );
        assert!(thin.paraxial_residual().abs() > 1e-3, "{thin:?}");
    }
}
