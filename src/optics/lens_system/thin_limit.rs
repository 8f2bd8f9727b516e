//! The thin-lens limit of a real lens system (`papers/real-lens-systems.md` §5): a thin stopped
//! singlet, and the CoC of the real rays from an on-axis point through its stop's rim. The study
//! that compares them with the thin lens's CoC is the application crate's
//! (`camsim_lab::lens_study::thin_limit`, `camsim validate`'s `lens` group).

use super::{Interface, LensRay, LensSystem, LensSystemError, at_plane};
use glam::DVec3;

/// A 2 mm biconvex singlet, n = 1.5, R = ±100 mm (f ≈ 100.3 mm), its stop `stop_diameter_mm`
/// wide at its front vertex (the entrance pupil is then the stop itself).
pub fn stopped_singlet(stop_diameter_mm: f64) -> Result<LensSystem, LensSystemError> {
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
pub fn front_stop_coc_mm(lens: &LensSystem, focus_m: f64, depth_m: f64) -> Option<f64> {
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
