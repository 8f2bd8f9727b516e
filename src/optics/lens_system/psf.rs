//! The exact footprint of a small source on the film (`papers/real-lens-systems.md` §12): for a
//! uniform unit-radiance disk perpendicular to the axis, the renderer's expected weight per film
//! cell, `Φ(C) = ∫_C g(p) dA(p)` with `g(p) = ∫ reach(p, x)·cos⁴θ/Δz² dA(x) / E_axis` over the
//! rear vertex plane (`reach`: the ray from film point `p` through `x` passes every interface and
//! meets the disk). `g` is the renderer's mean sample weight at `p` when the disk is the only
//! light, so `Φ` is what its Monte Carlo estimates.
//!
//! Per film point the reaching set is found around the rear-plane point whose ray meets the
//! disk's centre (Newton's method on the unvignetted system), its boundary by bisection along
//! Gauss–Legendre angles about the centroid of its points on a local grid (the set is taken to be
//! star-shaped about that centroid: it is the intersection of the near-convex pupil with the
//! near-elliptical preimage of the disk), and the film cell by tensor Gauss–Legendre. The stated
//! bound is the difference between that rule and one with twice the nodes per axis and twice the
//! angles, plus, where a local grid found no reaching point, the largest area a convex set between
//! its nodes could have.
//!
//! The stored study of the double-Gauss lens (`validation/lenses/psf_footprint.json`) and the
//! judge of the renderer against it are the application crate's (`camsim_lab::lens_study::psf`,
//! `camsim validate --group lens`).

use super::pupil::star_integral;
use super::{Interface, LensRay, LensSystem, at_plane};
use glam::{DMat2, DVec2, DVec3};

/// Gauss–Legendre on `[0, 1]`, 4 points (Abramowitz & Stegun Table 25.4 mapped from `[−1, 1]`).
const GL4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_9),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
];
/// Points per axis of the local grid that looks for the reaching set, and of the finer one
/// tried when it finds none.
const LOCAL_GRID: u32 = 12;
const FINE_GRID: u32 = 32;
/// The local box's half-widths over the linearised preimage of the disk (nonlinearity margin).
const BOX_MARGIN: f64 = 1.6;

/// A uniform disk source perpendicular to the axis, lens space (in front of the lens: `z < 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceDisk {
    /// The disk's centre, lens-space mm.
    pub(crate) centre_mm: DVec3,
    /// Its radius, mm, > 0.
    pub(crate) radius_mm: f64,
}

impl SourceDisk {
    /// The disk centred at `centre_mm` (lens space, in front of the lens) of radius `radius_mm`.
    #[must_use]
    pub fn new(centre_mm: DVec3, radius_mm: f64) -> Self {
        Self {
            centre_mm,
            radius_mm,
        }
    }

    /// Whether an object-space ray (travelling to `−z`) meets the disk.
    #[must_use]
    pub fn is_hit_by(&self, ray: &LensRay) -> bool {
        if ray.direction.z >= 0.0 || ray.origin_mm.z <= self.centre_mm.z {
            return false;
        }
        at_plane(ray, self.centre_mm.z).is_some_and(|q| {
            (q.truncate() - self.centre_mm.truncate()).length_squared()
                <= self.radius_mm * self.radius_mm
        })
    }
}

/// A film point's `g(p)` and its bound (the grid-miss term; 0 when the set was found).
#[derive(Debug, Clone, Copy, PartialEq)]
struct PointValue {
    g: f64,
    miss_bound: f64,
}

/// One film cell's `Φ(C)` (mm², renderer units) and its stated bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellFlux {
    /// `∫_C g dA`, mm² (the finer rule).
    pub flux_mm2: f64,
    /// `|fine − coarse|` plus the fine rule's grid-miss terms, mm².
    pub bound_mm2: f64,
}

/// The system with every clear aperture opened to its sphere (the stop to 1 m): a tracer for
/// Newton's method, whose iterates may leave the real pupil.
fn unvignetted(lens: &LensSystem) -> Option<LensSystem> {
    let rows = lens
        .interfaces()
        .iter()
        .map(|i| Interface {
            aperture_diameter_mm: if i.is_stop() {
                1e3
            } else {
                2.0 * i.radius_mm.abs() * (1.0 - 1e-9)
            },
            ..*i
        })
        .collect();
    LensSystem::new(rows).ok()
}

/// The footprint calculator of one lens, film position and source.
#[derive(Debug, Clone)]
pub struct Footprint<'a> {
    lens: &'a LensSystem,
    open: LensSystem,
    film_z_mm: f64,
    source: SourceDisk,
    axial_irradiance_sr: f64,
}

impl<'a> Footprint<'a> {
    /// The footprint of `source` on the film at `film_z_mm` through `lens`; `None` if the lens
    /// cannot be opened up (it always can for a valid system).
    #[must_use]
    pub fn new(lens: &'a LensSystem, film_z_mm: f64, source: SourceDisk) -> Option<Self> {
        Some(Self {
            open: unvignetted(lens)?,
            axial_irradiance_sr: lens.axial_irradiance_sr(film_z_mm),
            lens,
            film_z_mm,
            source,
        })
    }

    fn film(&self, p: DVec2) -> DVec3 {
        DVec3::new(p.x, p.y, self.film_z_mm)
    }

    /// Where the unvignetted ray from `p` through `x` meets the source plane (transverse, mm).
    fn intercept(&self, p: DVec2, x: DVec2) -> Option<DVec2> {
        let ray = self.open.ray_from_film(self.film(p), x)?;
        (ray.direction.z < 0.0)
            .then(|| at_plane(&ray, self.source.centre_mm.z))
            .flatten()
            .map(|q| q.truncate())
    }

    /// Jacobian `∂intercept/∂x` by central differences.
    fn jacobian(&self, p: DVec2, x: DVec2) -> Option<DMat2> {
        let h = 1e-5;
        let d = |e: DVec2| {
            Some((self.intercept(p, x + h * e)? - self.intercept(p, x - h * e)?) / (2.0 * h))
        };
        Some(DMat2::from_cols(d(DVec2::X)?, d(DVec2::Y)?))
    }

    /// The rear-plane point whose unvignetted ray meets the source centre, and the Jacobian there.
    fn chief_point(&self, p: DVec2) -> Option<(DVec2, DMat2)> {
        let target = self.source.centre_mm.truncate();
        let mut x = DVec2::ZERO;
        for _ in 0..40 {
            let j = self.jacobian(p, x)?;
            let residual = target - self.intercept(p, x)?;
            let mut step = j.inverse() * residual;
            // Damped: halve the step until the trace succeeds and the residual shrinks.
            let mut tries = 0;
            while !self.intercept(p, x + step).is_some_and(|q| {
                (target - q).length() < residual.length() || residual.length() < 1e-9
            }) {
                step *= 0.5;
                tries += 1;
                if tries > 30 {
                    return None;
                }
            }
            x += step;
            if !x.is_finite() {
                return None;
            }
            // 1e-9 mm: far below the local grid, above the intercept's rounding (~1e-13 of
            // metres of object distance, divided by ‖J‖).
            if step.length() < 1e-9 {
                return Some((x, self.jacobian(p, x)?));
            }
        }
        None
    }

    fn reaches(&self, p: DVec2, x: DVec2) -> bool {
        self.lens
            .ray_from_film(self.film(p), x)
            .is_some_and(|r| self.source.is_hit_by(&r))
    }

    /// `cos⁴θ/Δz²` of the ray from `p` to rear-plane point `x`.
    fn integrand(&self, p: DVec2, x: DVec2) -> f64 {
        let dz = self.film_z_mm - self.lens.rear_vertex_z_mm();
        let cos2 = dz * dz / ((x - p).length_squared() + dz * dz);
        cos2 * cos2 / (dz * dz)
    }

    /// The local search box around the reaching set: centred where the unvignetted ray meets
    /// the disk's centre, half-widths [`BOX_MARGIN`] times the linearised preimage of the disk;
    /// the whole rear search square when Newton's method fails (a film point near focus, where
    /// the map is singular). Never wider than that square.
    fn search_box(&self, p: DVec2) -> (DVec2, DVec2) {
        let search = self.lens.rear_search_radius_mm(self.film_z_mm, p.length());
        let whole = (DVec2::ZERO, DVec2::splat(search));
        let Some((chief, j)) = self.chief_point(p) else {
            return whole;
        };
        let inv = j.inverse();
        let half = BOX_MARGIN
            * self.source.radius_mm
            * DVec2::new(inv.row(0).length(), inv.row(1).length());
        if half.is_finite() {
            (chief, half.min(DVec2::splat(search)))
        } else {
            whole
        }
    }

    /// The centroid of the reaching points of an `n × n` midpoint grid over the box, if any.
    fn grid_centroid(&self, p: DVec2, (centre, half): (DVec2, DVec2), n: u32) -> Option<DVec2> {
        let (mut sum, mut count) = (DVec2::ZERO, 0.0);
        for b in 0..n {
            for a in 0..n {
                let t = (DVec2::new(f64::from(a), f64::from(b)) + 0.5) / f64::from(n) * 2.0
                    - DVec2::ONE;
                let x = centre + t * half;
                if self.reaches(p, x) {
                    sum += x;
                    count += 1.0;
                }
            }
        }
        (count > 0.0).then(|| sum / count)
    }

    /// `g(p)` with `panels` Gauss–Legendre panels of 8 angles each (module docs).
    fn point_value(&self, p: DVec2, panels: usize) -> PointValue {
        let (box_centre, half) = self.search_box(p);
        let found = self
            .grid_centroid(p, (box_centre, half), LOCAL_GRID)
            .or_else(|| self.grid_centroid(p, (box_centre, half), FINE_GRID));
        let Some(centre) = found else {
            return PointValue {
                g: 0.0,
                miss_bound: self.miss_bound(p, (box_centre, half)),
            };
        };
        let reach = 2.0 * half.length();
        let total = star_integral(
            centre,
            reach,
            1e-7 * reach,
            panels,
            |x| self.reaches(p, x),
            |x| self.integrand(p, x),
        );
        PointValue {
            g: total / self.axial_irradiance_sr,
            miss_bound: 0.0,
        }
    }

    /// The grid-miss term of a film point whose [`FINE_GRID`] found no reaching point: a convex
    /// set that holds no node of a grid of spacing `c` has an area of at most `c` times its
    /// diameter (here the box's diagonal), doubled for safety, times the integrand's peak
    /// `1/Δz²` — counted only where some node passes the lens with its unvignetted intercept
    /// within `ε + ‖J‖_F·c` of the disk's centre (the reaching set can only be that close to a
    /// node; elsewhere the term is 0).
    fn miss_bound(&self, p: DVec2, (centre, half): (DVec2, DVec2)) -> f64 {
        let n = FINE_GRID;
        let c = 2.0 * half.max_element() / f64::from(n);
        let lipschitz = self.chief_point(p).map_or(f64::INFINITY, |(_, j)| {
            (j.x_axis.length_squared() + j.y_axis.length_squared()).sqrt()
        });
        let near = self.source.radius_mm + lipschitz * c;
        let target = self.source.centre_mm.truncate();
        let close = (0..n * n).any(|k| {
            let t = (DVec2::new(f64::from(k % n), f64::from(k / n)) + 0.5) / f64::from(n) * 2.0
                - DVec2::ONE;
            let x = centre + t * half;
            self.lens.ray_from_film(self.film(p), x).is_some()
                && self
                    .intercept(p, x)
                    .is_some_and(|q| (q - target).length() <= near)
        });
        if !close {
            return 0.0;
        }
        let dz = self.film_z_mm - self.lens.rear_vertex_z_mm();
        2.0 * c * 2.0 * half.length() / (dz * dz) / self.axial_irradiance_sr
    }

    /// `∫ g` over the square `[min, min + side]²` by `split × split` sub-squares of tensor GL4,
    /// and the summed grid-miss terms.
    fn cell_rule(&self, min: DVec2, side: f64, split: u32, panels: usize) -> (f64, f64) {
        let sub = side / f64::from(split);
        let (mut flux, mut miss) = (0.0, 0.0);
        for b in 0..split {
            for a in 0..split {
                let corner = min + DVec2::new(f64::from(a), f64::from(b)) * sub;
                for &(ty, wy) in &GL4 {
                    for &(tx, wx) in &GL4 {
                        let v = self.point_value(corner + DVec2::new(tx, ty) * sub, panels);
                        let w = wx * wy * sub * sub;
                        flux += w * v.g;
                        miss += w * v.miss_bound;
                    }
                }
            }
        }
        (flux, miss)
    }

    /// Where the source's forward rays through a 96 × 96 grid over the front element land on the
    /// film: the footprint's bounding box (lower and upper corner, film mm), `None` if none
    /// passes. Where to lay the film cells of [`Footprint::cell_flux`].
    #[must_use]
    pub fn landing_box_mm(&self) -> Option<[DVec2; 2]> {
        let r = 0.5 * self.lens.interfaces()[0].aperture_diameter_mm;
        let n = 96;
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for b in 0..n {
            for a in 0..n {
                let t = (DVec2::new(f64::from(a), f64::from(b)) + 0.5) / f64::from(n) * 2.0
                    - DVec2::ONE;
                let front = DVec3::new(t.x * r, t.y * r, 0.0);
                let ray = LensRay {
                    origin_mm: self.source.centre_mm,
                    direction: (front - self.source.centre_mm).normalize(),
                };
                if let Some(q) = self
                    .lens
                    .trace_to_image(ray)
                    .ok()
                    .and_then(|o| at_plane(&o, self.film_z_mm))
                {
                    lo = lo.min(q.truncate());
                    hi = hi.max(q.truncate());
                }
            }
        }
        (lo.x <= hi.x).then_some([lo, hi])
    }

    /// `Φ` of the film cell `[min, min + side]²` (film-plane mm) with its stated bound.
    #[must_use]
    pub fn cell_flux(&self, min: DVec2, side: f64) -> CellFlux {
        let (coarse, _) = self.cell_rule(min, side, 1, 2);
        let (fine, miss) = self.cell_rule(min, side, 2, 4);
        CellFlux {
            flux_mm2: fine,
            bound_mm2: (fine - coarse).abs() + miss,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::lens_system::thin_limit::stopped_singlet;

    /// A disk on the axis far in front of a stopped singlet whose film is on its image: the
    /// reaching set of the centre film point is the whole pupil disc of radius ρ, so
    /// `g(0) = E_axis/E_axis = 1`; and a film point outside the image sees nothing.
    #[test]
    fn a_large_disk_fills_the_pupil_and_a_far_film_point_sees_nothing() {
        let lens = stopped_singlet(10.0).unwrap();
        let film_z = lens.film_z_mm(2000.0).unwrap();
        let z_h = lens.cardinal_points().front_principal_z_mm;
        let source = SourceDisk {
            centre_mm: DVec3::new(0.0, 0.0, z_h - 2000.0),
            radius_mm: 50.0,
        };
        let f = Footprint::new(&lens, film_z, source).unwrap();
        let centre = f.point_value(DVec2::ZERO, 4);
        // Measured 1 − 2.6e-7: the boundary's bisection stops at 1e-7 of the search radius.
        assert!((centre.g - 1.0).abs() < 1e-6, "{centre:?}");
        let far = f.point_value(DVec2::new(8.0, 0.0), 4);
        assert_eq!(far.g, 0.0);
    }
}
