//! Real rays through every interface: sphere (or stop-plane) intersection, the clear-aperture
//! test, Snell refraction in vector form; total internal reflection ends the ray.

use super::LensSystem;
use glam::DVec3;

/// A ray in lens space: `origin_mm + s·direction`, `direction` of unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LensRay {
    /// A point on the ray, lens-space millimetres.
    pub(crate) origin_mm: DVec3,
    /// Unit direction.
    pub(crate) direction: DVec3,
}

/// Where and why a ray did not get through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Blocked {
    /// It met the interface outside its clear aperture (the stop included).
    Aperture {
        /// Row index.
        interface: usize,
    },
    /// It does not meet the interface's spherical cap at all.
    Missed {
        /// Row index.
        interface: usize,
    },
    /// Total internal reflection at the interface.
    TotalInternalReflection {
        /// Row index.
        interface: usize,
    },
}

impl Blocked {
    /// The row at which the ray stopped.
    #[must_use]
    #[cfg(test)]
    pub(crate) fn interface(&self) -> usize {
        match *self {
            Self::Aperture { interface }
            | Self::Missed { interface }
            | Self::TotalInternalReflection { interface } => interface,
        }
    }
}

/// Refraction of unit `d` at a surface with unit normal `n` facing the incoming side
/// (`d·n < 0`), `eta = n1/n2`; `None` on total internal reflection (Snell in vector form).
#[must_use]
pub(crate) fn refract(d: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((eta * d + (eta * cos_i - cos_t) * n).normalize())
}

impl LensSystem {
    /// Where `ray` meets interface `i`: the hit point and the surface normal facing the ray.
    fn hit(&self, i: usize, ray: &LensRay) -> Result<(DVec3, DVec3), Blocked> {
        let row = &self.interfaces[i];
        let z = self.vertex_z_mm[i];
        let (o, d) = (ray.origin_mm, ray.direction);
        let (point, normal) = if row.is_stop() {
            if d.z == 0.0 {
                return Err(Blocked::Missed { interface: i });
            }
            let s = (z - o.z) / d.z;
            (o + s * d, DVec3::Z)
        } else {
            let r = row.radius_mm;
            let centre = DVec3::new(0.0, 0.0, z + r);
            let oc = o - centre;
            let b = oc.dot(d);
            let disc = b * b - (oc.length_squared() - r * r);
            if disc < 0.0 {
                return Err(Blocked::Missed { interface: i });
            }
            let root = disc.sqrt();
            // The cap around the vertex is the half of the sphere where (p.z − centre.z)·R < 0.
            let on_cap = |s: f64| s > 0.0 && ((o.z + s * d.z) - centre.z) * r < 0.0;
            let s = [-b - root, -b + root]
                .into_iter()
                .find(|&s| on_cap(s))
                .ok_or(Blocked::Missed { interface: i })?;
            let p = o + s * d;
            (p, (p - centre) / r.abs())
        };
        if point.x * point.x + point.y * point.y > row.aperture_radius_mm().powi(2) {
            return Err(Blocked::Aperture { interface: i });
        }
        let facing = if normal.dot(d) > 0.0 { -normal } else { normal };
        Ok((point, facing))
    }

    /// Refraction at interface `i` from index `n1` into `n2`.
    fn cross(&self, i: usize, ray: &LensRay, n1: f64, n2: f64) -> Result<LensRay, Blocked> {
        let (point, normal) = self.hit(i, ray)?;
        let direction = if n1 == n2 {
            ray.direction
        } else {
            refract(ray.direction, normal, n1 / n2)
                .ok_or(Blocked::TotalInternalReflection { interface: i })?
        };
        Ok(LensRay {
            origin_mm: point,
            direction,
        })
    }

    /// Traces a ray from object space through every interface; the result starts on the rear
    /// vertex's surface, in image space (air).
    pub(crate) fn trace_to_image(&self, ray: LensRay) -> Result<LensRay, Blocked> {
        (0..self.interfaces.len()).try_fold(ray, |r, i| {
            self.cross(i, &r, self.eta_before(i), self.interfaces[i].eta_after())
        })
    }

    /// Traces a ray from the film side (travelling to `−z`) through every interface, rear first;
    /// the result starts on the front surface, in object space (air).
    pub(crate) fn trace_to_object(&self, ray: LensRay) -> Result<LensRay, Blocked> {
        (0..self.interfaces.len()).rev().try_fold(ray, |r, i| {
            self.cross(i, &r, self.interfaces[i].eta_after(), self.eta_before(i))
        })
    }
}

/// Where `ray` meets the plane `z = z_mm`, or `None` if parallel to it.
#[must_use]
pub(crate) fn at_plane(ray: &LensRay, z_mm: f64) -> Option<DVec3> {
    (ray.direction.z != 0.0).then(|| {
        let s = (z_mm - ray.origin_mm.z) / ray.direction.z;
        ray.origin_mm + s * ray.direction
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::lens_system::Interface;

    fn singlet() -> LensSystem {
        let row = |r, t, eta, d| Interface::from_row([r, t, eta, d]);
        LensSystem::new(vec![
            row(50.0, 5.0, 1.5, 20.0),
            row(-50.0, 2.0, 1.0, 20.0),
            row(0.0, 40.0, 0.0, 12.0),
        ])
        .unwrap()
    }

    #[test]
    fn snell_holds_at_an_interface() {
        let d = DVec3::new(0.3, 0.1, 1.0).normalize();
        let n = DVec3::new(0.0, 0.2, -1.0).normalize();
        let t = refract(d, n, 1.0 / 1.7).unwrap();
        let sin = |v: DVec3| v.cross(n).length();
        assert!((sin(d) - 1.7 * sin(t)).abs() < 1e-12);
        // Coplanar with d and n.
        assert!(t.dot(d.cross(n)).abs() < 1e-12);
    }

    #[test]
    fn total_internal_reflection_is_rejected() {
        // From glass (1.5) at 45° > asin(1/1.5) = 41.8°.
        let d = DVec3::new(1.0, 0.0, 1.0).normalize();
        assert_eq!(refract(d, -DVec3::Z, 1.5), None);
        assert!(refract(DVec3::new(0.6, 0.0, 0.8), -DVec3::Z, 1.5).is_some()); // 36.9°
    }

    #[test]
    fn near_axis_rays_converge_on_the_paraxial_focus() {
        let lens = singlet();
        let c = lens.cardinal_points();
        let rear = lens.rear_vertex_z_mm();
        for h in [0.01, -0.02] {
            let ray = LensRay {
                origin_mm: DVec3::new(h, 0.0, -10.0),
                direction: DVec3::Z,
            };
            let out = lens.trace_to_image(ray).unwrap();
            // Axis crossing of the outgoing ray.
            let s = -out.origin_mm.x / out.direction.x;
            let z = out.origin_mm.z + s * out.direction.z;
            assert!(
                (z - (rear + c.bfd_mm)).abs() < 1e-4,
                "{z} vs {}",
                rear + c.bfd_mm
            );
        }
    }

    #[test]
    fn tracing_back_from_the_film_retraces_the_forward_ray() {
        let lens = singlet();
        let ray = LensRay {
            origin_mm: DVec3::new(2.0, -1.0, -5.0),
            direction: DVec3::new(0.01, 0.02, 1.0).normalize(),
        };
        let out = lens.trace_to_image(ray).unwrap();
        let back = lens
            .trace_to_object(LensRay {
                origin_mm: out.origin_mm + 3.0 * out.direction,
                direction: -out.direction,
            })
            .unwrap();
        assert!((back.direction + ray.direction).length() < 1e-12);
        let p = at_plane(&back, -5.0).unwrap();
        assert!((p - ray.origin_mm).length() < 1e-10);
    }

    #[test]
    fn rays_outside_an_aperture_are_blocked_there() {
        let lens = singlet();
        let ray = |h| LensRay {
            origin_mm: DVec3::new(h, 0.0, -1.0),
            direction: DVec3::Z,
        };
        assert_eq!(
            lens.trace_to_image(ray(11.0)),
            Err(Blocked::Aperture { interface: 0 })
        );
        // Inside the front element but outside the stop (radius 6) after refraction.
        assert_eq!(lens.trace_to_image(ray(9.0)).unwrap_err().interface(), 2);
    }
}
