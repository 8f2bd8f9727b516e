//! The renderer's real lens (`camera.lens_system`): a prescription focused by moving the film,
//! with its exit-pupil bounds and the normalisation of the radiometric weight.
//!
//! Placement: the camera's `position_m` is the lens's front principal point `H`, and
//! `focus_distance_m` is measured from `H` (the thick-lens analogue of the thin lens's lens
//! plane). Lens space (`z` from the front vertex towards the film) maps to camera space (`z`
//! forward) by the half-turn about `y`: `(x, y, z) → (−x, y, z_H − z)`. The virtual-sensor point
//! `q` of a pixel (camera conventions in `camera/mod.rs`) is the physical film point
//! `(q.x, −q.y, z_film)` in lens space: the real image is inverted, the picture upright.

use crate::optics::lens_system::{
    BoundsResolution, ExitPupilBounds, LensRay, LensSystem, film_sample,
};
use glam::{DVec2, DVec3};

/// A lens system ready to generate camera rays.
#[derive(Debug, Clone, PartialEq)]
pub struct RealLens {
    system: LensSystem,
    source: Option<std::path::PathBuf>,
    film_z_mm: f64,
    front_principal_z_mm: f64,
    bounds: ExitPupilBounds,
    axial_irradiance_sr: f64,
}

impl RealLens {
    /// `system` (already stopped down) focused at `focus_distance_m` from `H`, for film points
    /// up to `film_radius_max_mm` from the axis; `source` is the lens file, if any.
    pub fn new(
        system: LensSystem,
        source: Option<std::path::PathBuf>,
        focus_distance_m: f64,
        film_radius_max_mm: f64,
    ) -> Result<Self, crate::optics::lens_system::FocusError> {
        let film_z_mm = system.film_z_mm(focus_distance_m * 1e3)?;
        let bounds = ExitPupilBounds::new(
            &system,
            film_z_mm,
            film_radius_max_mm,
            BoundsResolution::default(),
        );
        Ok(Self {
            axial_irradiance_sr: system.axial_irradiance_sr(film_z_mm),
            front_principal_z_mm: system.cardinal_points().front_principal_z_mm,
            system,
            source,
            film_z_mm,
            bounds,
        })
    }

    /// The prescription (stopped down).
    #[must_use]
    pub fn system(&self) -> &LensSystem {
        &self.system
    }
    /// The lens file it came from, `None` for inline rows.
    #[must_use]
    pub fn source(&self) -> Option<&std::path::Path> {
        self.source.as_deref()
    }
    /// Film position, lens-space mm.
    #[must_use]
    pub fn film_z_mm(&self) -> f64 {
        self.film_z_mm
    }

    /// A camera-space ray (metres, origin on the front element) and its weight for the
    /// virtual-sensor point `q_m` (camera space, metres) and lens sample `u ∈ [0,1)²`; weight 0
    /// (and the chief direction) when the lens blocks it.
    #[must_use]
    pub(crate) fn camera_ray(&self, q_m: DVec2, u: DVec2) -> (DVec3, DVec3, f64) {
        let film = DVec2::new(q_m.x, -q_m.y) * 1e3;
        match film_sample(
            &self.system,
            &self.bounds,
            self.axial_irradiance_sr,
            film,
            u,
        ) {
            (Some(ray), w) => {
                let (o, d) = self.camera_from_lens(&ray);
                (o, d, w)
            }
            _ => (DVec3::ZERO, DVec3::new(q_m.x, q_m.y, 1.0).normalize(), 0.0),
        }
    }

    fn camera_from_lens(&self, ray: &LensRay) -> (DVec3, DVec3) {
        let o = ray.origin_mm;
        let d = ray.direction;
        (
            DVec3::new(-o.x, o.y, self.front_principal_z_mm - o.z) * 1e-3,
            DVec3::new(-d.x, d.y, -d.z),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_pixel_looks_along_the_axis_and_images_stay_upright() {
        let p =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lenses/dgauss.50mm.dat");
        let lens = RealLens::new(LensSystem::from_file(&p).unwrap(), Some(p), 5.0, 21.7).unwrap();
        // Average direction of the passing rays of a film point: up-right on the virtual sensor
        // looks up-right in camera space.
        let q = DVec2::new(0.004, 0.003);
        let (mut sum, mut n) = (DVec3::ZERO, 0);
        for i in 0..32 {
            for j in 0..32 {
                let u = DVec2::new((f64::from(i) + 0.5) / 32.0, (f64::from(j) + 0.5) / 32.0);
                let (_, d, w) = lens.camera_ray(q, u);
                if w > 0.0 {
                    sum += d;
                    n += 1;
                }
            }
        }
        assert!(n > 100, "{n}");
        let d = sum / f64::from(n);
        assert!(d.x > 0.0 && d.y > 0.0 && d.z > 0.0, "{d}");
        // Paraxially the chief ray's slope is q / (s' ≈ film distance from H').
        let c = lens.system().cardinal_points();
        let s_image = lens.film_z_mm() - c.rear_principal_z_mm;
        assert!(
            (d.x / d.z - 4.0 / s_image).abs() < 0.02 * 4.0 / s_image,
            "{}",
            d.x / d.z
        );
    }
}
