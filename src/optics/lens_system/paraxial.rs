//! Paraxial (first-order) optics by the y–nu ray trace: refraction `n'u' = nu − y·φ` with
//! surface power `φ = (n' − n)/R`, transfer `y ← y + u'·t`. Linear in `(y, u)`, so two rays
//! give every cardinal point (`papers/real-lens-systems.md` §2).

use super::LensSystem;
use thiserror::Error;

/// First-order properties of a lens system, millimetres; every `*_z_mm` is a lens-space axial
/// position (front vertex at 0, `+z` towards the film).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CardinalPoints {
    /// Effective focal length `f`, mm (> 0 for a converging system).
    pub efl_mm: f64,
    /// Back focal distance: rear vertex to the rear focal point, mm.
    pub bfd_mm: f64,
    /// Front focal distance: front focal point to the front vertex, mm (> 0 when in front).
    pub ffd_mm: f64,
    /// Front (object-side) principal plane `H`.
    pub front_principal_z_mm: f64,
    /// Rear (image-side) principal plane `H'`.
    pub rear_principal_z_mm: f64,
    /// Entrance pupil: the stop's paraxial image through the elements in front of it.
    pub entrance_pupil_z_mm: f64,
    /// Entrance-pupil diameter, mm.
    pub entrance_pupil_diameter_mm: f64,
    /// Exit pupil: the stop's paraxial image through the elements behind it.
    pub exit_pupil_z_mm: f64,
    /// Exit-pupil diameter, mm.
    pub exit_pupil_diameter_mm: f64,
    /// Working f-number at infinity focus, `1/(2|u'|)` of the marginal ray = `f / D_entrance`.
    pub f_number: f64,
}

/// Why the film cannot be placed to focus at a distance.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FocusError {
    /// The object plane is at or inside the front focal length: no real image.
    #[error(
        "focus_distance_mm ({focus_distance_mm} mm from the front principal plane) must exceed the \
         effective focal length ({efl_mm} mm)"
    )]
    InsideFocalLength {
        /// Distance asked for, mm from `H`.
        focus_distance_mm: f64,
        /// The effective focal length, mm.
        efl_mm: f64,
    },
}

impl LensSystem {
    /// Paraxial ray `(y, u)` from interface `from`'s vertex (before it refracts) through
    /// interfaces `from..to`; it ends at vertex `to`, or at the rear vertex after the last
    /// refraction when `to` is the row count.
    fn paraxial(&self, from: usize, to: usize, (mut y, mut u): (f64, f64)) -> (f64, f64) {
        let n = self.interfaces.len();
        for i in from..to {
            let row = &self.interfaces[i];
            let (n1, n2) = (self.eta_before(i), row.eta_after());
            let power = if row.is_stop() {
                0.0
            } else {
                (n2 - n1) / row.radius_mm
            };
            u = (n1 * u - y * power) / n2;
            if i + 1 < n {
                y += u * row.thickness_mm;
            }
        }
        (y, u)
    }

    /// Paraxial ray from the front vertex to the rear vertex, after the last refraction.
    fn paraxial_through(&self, ray: (f64, f64)) -> (f64, f64) {
        self.paraxial(0, self.interfaces.len(), ray)
    }

    /// Effective focal length and back focal distance, mm, from a ray parallel to the axis.
    fn focal_and_back(&self) -> (f64, f64) {
        let (y, u) = self.paraxial_through((1.0, 0.0));
        (-1.0 / u, -y / u)
    }

    /// The cardinal points, pupils and f-number of this system.
    #[must_use]
    pub fn cardinal_points(&self) -> CardinalPoints {
        let n = self.interfaces.len();
        let rear = self.rear_vertex_z_mm();
        let (efl_mm, bfd_mm) = self.focal_and_back();
        let (_, ffd_mm) = self.reversed().focal_and_back();
        let stop_r = self.interfaces[self.stop].aperture_radius_mm();
        // At the stop: y_stop = a·y0 + b·u0 for a ray (y0, u0) at the front vertex.
        let (a, _) = self.paraxial(0, self.stop, (1.0, 0.0));
        let (b, _) = self.paraxial(0, self.stop, (0.0, 1.0));
        // The marginal ray at infinity, scaled to the stop's rim, behind the last surface.
        let (ym, um) = self.paraxial_through((stop_r / a, 0.0));
        // The chief ray from the stop's centre.
        let (yc, uc) = self.paraxial(self.stop, n, (0.0, 1.0));
        let exit_pupil_z_mm = rear - yc / uc;
        CardinalPoints {
            efl_mm,
            bfd_mm,
            ffd_mm,
            front_principal_z_mm: -ffd_mm + efl_mm,
            rear_principal_z_mm: rear + bfd_mm - efl_mm,
            entrance_pupil_z_mm: b / a,
            entrance_pupil_diameter_mm: 2.0 * (stop_r / a).abs(),
            exit_pupil_z_mm,
            exit_pupil_diameter_mm: 2.0 * (ym + um * (exit_pupil_z_mm - rear)).abs(),
            f_number: 1.0 / (2.0 * um.abs()),
        }
    }

    /// Film position, mm, that focuses the plane `focus_distance_mm` in front of the front
    /// principal plane `H` (`f::INFINITY` for infinity): the image `s' = f·s/(s − f)` behind `H'`.
    ///
    /// Focus breathing: the film moves back by `s' − f = f²/(s − f)` from the infinity position,
    /// so a fixed sensor sees a field narrower by the factor `f/s'` at close focus.
    pub fn film_z_mm(&self, focus_distance_mm: f64) -> Result<f64, FocusError> {
        let c = self.cardinal_points();
        let f = c.efl_mm;
        if focus_distance_mm.partial_cmp(&f) != Some(std::cmp::Ordering::Greater) {
            return Err(FocusError::InsideFocalLength {
                focus_distance_mm,
                efl_mm: f,
            });
        }
        let image = if focus_distance_mm.is_infinite() {
            f
        } else {
            f * focus_distance_mm / (focus_distance_mm - f)
        };
        Ok(c.rear_principal_z_mm + image)
    }

    /// Paraxial working f-number `1/(2|u'|)` for an object plane `focus_distance_mm` in front of
    /// `H` (infinity gives [`CardinalPoints::f_number`]).
    #[must_use]
    pub fn working_f_number(&self, focus_distance_mm: f64) -> f64 {
        let c = self.cardinal_points();
        if focus_distance_mm.is_infinite() {
            return c.f_number;
        }
        // An axial object point; the marginal ray aims at the entrance pupil's rim.
        let object_z = c.front_principal_z_mm - focus_distance_mm;
        let u0 = 0.5 * c.entrance_pupil_diameter_mm / (c.entrance_pupil_z_mm - object_z);
        let (_, u) = self.paraxial_through((u0 * (0.0 - object_z), u0));
        1.0 / (2.0 * u.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::lens_system::Interface;

    fn singlet(r1: f64, r2: f64, d: f64, n: f64) -> LensSystem {
        let row = |r, t, eta, dia| Interface::from_row([r, t, eta, dia]);
        LensSystem::new(vec![
            row(0.0, 3.0, 0.0, 10.0),
            row(r1, d, n, 20.0),
            row(r2, 0.0, 1.0, 20.0),
        ])
        .unwrap()
    }

    #[test]
    fn a_thick_singlet_matches_the_lensmaker_formula() {
        // 1/f = (n−1)[1/R1 − 1/R2 + (n−1)d/(n R1 R2)]; H' lies −f(n−1)d/(n R1) from the rear
        // vertex, H lies −f(n−1)d/(n R2) from the front vertex (Hecht, Optics, §6.2).
        let (r1, r2, d, n) = (40.0, -60.0, 6.0, 1.6);
        let lens = singlet(r1, r2, d, n);
        let c = lens.cardinal_points();
        let f = 1.0 / ((n - 1.0) * (1.0 / r1 - 1.0 / r2 + (n - 1.0) * d / (n * r1 * r2)));
        assert!((c.efl_mm - f).abs() < 1e-9 * f, "{} vs {f}", c.efl_mm);
        let h_rear = -f * (n - 1.0) * d / (n * r1);
        let h_front = -f * (n - 1.0) * d / (n * r2);
        assert!((c.rear_principal_z_mm - (3.0 + d + h_rear)).abs() < 1e-9);
        assert!((c.front_principal_z_mm - (3.0 + h_front)).abs() < 1e-9);
        assert!((c.bfd_mm - (f + h_rear)).abs() < 1e-9);
        // Stop in front of everything: the entrance pupil is the stop itself.
        assert!(c.entrance_pupil_z_mm.abs() < 1e-12);
        assert!((c.entrance_pupil_diameter_mm - 10.0).abs() < 1e-12);
        assert!((c.f_number - f / 10.0).abs() < 1e-9);
    }

    #[test]
    fn the_exit_pupil_is_the_stop_imaged_by_the_rear_group() {
        // Stop 3 mm before the singlet; its image by Newton's form x·x' = −f², with x and x'
        // measured from the front and rear focal points.
        let lens = singlet(40.0, -60.0, 6.0, 1.6);
        let c = lens.cardinal_points();
        let f = c.efl_mm;
        let front_focal = c.front_principal_z_mm - f;
        let x = 0.0 - front_focal; // stop relative to F (> 0: behind F)
        let rear_focal = c.rear_principal_z_mm + f;
        let image = rear_focal - f * f / x;
        assert!(
            (c.exit_pupil_z_mm - image).abs() < 1e-9,
            "{} vs {image}",
            c.exit_pupil_z_mm
        );
        let magnification = -f / x;
        assert!((c.exit_pupil_diameter_mm - 10.0 * magnification.abs()).abs() < 1e-9);
    }

    #[test]
    fn focusing_moves_the_film_by_f_squared_over_s_minus_f() {
        let lens = singlet(40.0, -60.0, 6.0, 1.6);
        let c = lens.cardinal_points();
        let f = c.efl_mm;
        let inf = lens.film_z_mm(f64::INFINITY).unwrap();
        assert!((inf - (lens.rear_vertex_z_mm() + c.bfd_mm)).abs() < 1e-9);
        let s = 1000.0;
        let near = lens.film_z_mm(s).unwrap();
        assert!((near - inf - f * f / (s - f)).abs() < 1e-9);
        assert!(lens.film_z_mm(f).is_err() && lens.film_z_mm(f64::NAN).is_err());
        // Stop at the front: N_w = N·(1 + |m|/m_p) with pupil magnification m_p = D_exit/D_entrance
        // and m = −s'/s (Smith, Modern Optical Engineering, §6.5).
        let m = f / (s - f);
        let m_p = c.exit_pupil_diameter_mm / c.entrance_pupil_diameter_mm;
        let expected = c.f_number * (1.0 + m / m_p);
        assert!((lens.working_f_number(s) - expected).abs() < 1e-9 * expected);
    }
}
