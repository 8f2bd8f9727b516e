//! Camera rays from the film through a lens system: exit-pupil bounds per film radius, ray
//! sampling inside them, and the radiometric weight (`papers/real-lens-systems.md` §3).
//!
//! A film point `p` (lens space, on the film plane) sees the scene through the set of points
//! `x` on the rear element's vertex plane from which the ray `p → x` passes every interface.
//! Its irradiance from a uniform radiance `L` is `E(p) = L ∫ pass(p, x) cos⁴θ / Δz² dA(x)`
//! (film and that plane parallel, `Δz` apart, `θ` the ray's angle to the axis). The bounds
//! hold, for each interval of film radius, an axis-aligned rectangle on that plane that contains
//! every passing `x` of a film point on the `+x` axis in the interval; other film points use
//! it rotated by their polar angle (the system is rotationally symmetric).

use super::{LensRay, LensSystem};
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// An axis-aligned rectangle on the rear vertex plane, mm: `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower corner, mm.
    pub min: DVec2,
    /// Upper corner, mm.
    pub max: DVec2,
}

impl Rect {
    /// Area, mm².
    #[must_use]
    pub(crate) fn area_mm2(&self) -> f64 {
        let d = (self.max - self.min).max(DVec2::ZERO);
        d.x * d.y
    }

    /// The point at `u ∈ [0,1)²`.
    #[must_use]
    pub(crate) fn at(&self, u: DVec2) -> DVec2 {
        self.min + u * (self.max - self.min)
    }

    /// The rectangle scaled by `factor` about its centre (the shrunk-bounds twin uses 0.95).
    #[must_use]
    pub(crate) fn scaled(&self, factor: f64) -> Self {
        let c = 0.5 * (self.min + self.max);
        let h = 0.5 * (self.max - self.min) * factor;
        Self {
            min: c - h,
            max: c + h,
        }
    }

    fn empty() -> Self {
        Self {
            min: DVec2::splat(f64::INFINITY),
            max: DVec2::splat(f64::NEG_INFINITY),
        }
    }

    fn grow(&mut self, p: DVec2) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
}

/// How finely [`ExitPupilBounds::new`] searches: film-radius intervals, film radii traced per
/// interval, grid points per axis on the rear element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundsResolution {
    /// Intervals of film radius over `[0, film_radius_max_mm]`.
    pub intervals: usize,
    /// Film radii traced per interval (its ends included).
    pub(crate) radii_per_interval: usize,
    /// Grid points per axis over the rear element's bounding square.
    pub grid: usize,
}

impl Default for BoundsResolution {
    fn default() -> Self {
        Self {
            intervals: 16,
            radii_per_interval: 3,
            grid: 96,
        }
    }
}

/// Exit-pupil bounds of a lens system with its film at one position.
#[derive(Debug, Clone, PartialEq)]
pub struct ExitPupilBounds {
    film_z_mm: f64,
    film_radius_max_mm: f64,
    rects: Vec<Rect>,
}

impl LensSystem {
    /// The object-space ray from film point `film_mm` (lens space) through rear-plane point
    /// `rear_xy_mm`, or `None` when the system blocks it.
    #[must_use]
    pub fn ray_from_film(&self, film_mm: DVec3, rear_xy_mm: DVec2) -> Option<LensRay> {
        let target = DVec3::new(rear_xy_mm.x, rear_xy_mm.y, self.rear_vertex_z_mm());
        self.trace_to_object(LensRay {
            origin_mm: film_mm,
            direction: (target - film_mm).normalize(),
        })
        .ok()
    }

    /// Radius on the rear vertex plane within which every ray from a film point up to
    /// `film_radius_max_mm` from the axis that meets the rear surface inside its clear aperture
    /// crosses that plane: the aperture radius `r` grown by `|sag|·(X + r)/(Δz − |sag|)`, with
    /// `sag` the rim's axial offset from the vertex and `X` the film radius (§3: the crossing
    /// and the rim differ by the rim's sag along a ray of slope at most `(X + r)/(Δz − |sag|)`).
    #[must_use]
    pub fn rear_search_radius_mm(&self, film_z_mm: f64, film_radius_max_mm: f64) -> f64 {
        let r = self.rear_aperture_radius_mm();
        let radius = self.interfaces.last().map_or(0.0, |i| i.radius_mm);
        let sag = if radius == 0.0 {
            0.0
        } else {
            radius.abs() - (radius * radius - r * r).sqrt()
        };
        let gap = film_z_mm - self.rear_vertex_z_mm() - sag;
        r + sag * (film_radius_max_mm + r) / gap.max(f64::MIN_POSITIVE)
    }

    /// On-axis irradiance integral `∫ pass cos⁴θ/Δz² dA = π ρ²/(Δz² + ρ²)` (sr), with `ρ` the
    /// radius of the passing disc on the rear plane found by bisection to 1e-12 of the rear
    /// aperture (§3: the axial passing set is a disc by symmetry).
    #[must_use]
    pub fn axial_irradiance_sr(&self, film_z_mm: f64) -> f64 {
        let film = DVec3::new(0.0, 0.0, film_z_mm);
        let (mut lo, mut hi) = (0.0, self.rear_aperture_radius_mm());
        if self.ray_from_film(film, DVec2::new(hi, 0.0)).is_some() {
            lo = hi;
        }
        while hi - lo > 1e-12 * self.rear_aperture_radius_mm() {
            let mid = 0.5 * (lo + hi);
            if self.ray_from_film(film, DVec2::new(mid, 0.0)).is_some() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let dz = film_z_mm - self.rear_vertex_z_mm();
        std::f64::consts::PI * lo * lo / (dz * dz + lo * lo)
    }
}

impl ExitPupilBounds {
    /// Bounds for film points up to `film_radius_max_mm` from the axis with the film at
    /// `film_z_mm`. Each rectangle is the hull of the passing grid points of the interval's
    /// traced radii, grown by one grid cell on every side (tested against sampling the whole
    /// rear element: `camsim validate`'s `lens` group, `exit-pupil-bounds`).
    #[must_use]
    pub fn new(
        lens: &LensSystem,
        film_z_mm: f64,
        film_radius_max_mm: f64,
        res: BoundsResolution,
    ) -> Self {
        let r_rear = lens.rear_search_radius_mm(film_z_mm, film_radius_max_mm);
        let cell = 2.0 * r_rear / (res.grid - 1) as f64;
        let rects = (0..res.intervals)
            .into_par_iter()
            .map(|k| {
                let mut rect = Rect::empty();
                for j in 0..res.radii_per_interval {
                    let t = (k as f64 + j as f64 / (res.radii_per_interval - 1) as f64)
                        / res.intervals as f64;
                    let film = DVec3::new(t * film_radius_max_mm, 0.0, film_z_mm);
                    for gy in 0..res.grid {
                        for gx in 0..res.grid {
                            let x = DVec2::new(gx as f64, gy as f64) * cell - DVec2::splat(r_rear);
                            if x.length_squared() <= r_rear * r_rear
                                && lens.ray_from_film(film, x).is_some()
                            {
                                rect.grow(x);
                            }
                        }
                    }
                }
                if rect.min.x > rect.max.x {
                    return Rect {
                        min: DVec2::ZERO,
                        max: DVec2::ZERO,
                    };
                }
                Rect {
                    min: (rect.min - DVec2::splat(cell)).max(DVec2::splat(-r_rear)),
                    max: (rect.max + DVec2::splat(cell)).min(DVec2::splat(r_rear)),
                }
            })
            .collect();
        Self {
            film_z_mm,
            film_radius_max_mm,
            rects,
        }
    }

    /// The same bounds with every rectangle scaled about its centre (a deliberately broken
    /// twin at 0.95).
    #[must_use]
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            rects: self.rects.iter().map(|r| r.scaled(factor)).collect(),
            ..self.clone()
        }
    }

    /// Film plane position, mm.
    #[must_use]
    pub fn film_z_mm(&self) -> f64 {
        self.film_z_mm
    }

    /// The rectangle of film radius `r_mm` (film point on `+x`), or `None` past the maximum.
    #[must_use]
    pub fn rect(&self, r_mm: f64) -> Option<&Rect> {
        if !(0.0..=self.film_radius_max_mm).contains(&r_mm) {
            return None;
        }
        let k = (r_mm / self.film_radius_max_mm * self.rects.len() as f64) as usize;
        self.rects.get(k.min(self.rects.len() - 1))
    }

    /// Whether rear-plane point `x_mm` lies in the (rotated) rectangle of film point `film_xy_mm`.
    #[must_use]
    pub fn contains(&self, film_xy_mm: DVec2, x_mm: DVec2) -> bool {
        let r = film_xy_mm.length();
        let Some(rect) = self.rect(r) else {
            return false;
        };
        let (c, s) = polar(film_xy_mm);
        // Rotate back to the +x axis.
        let p = DVec2::new(c * x_mm.x + s * x_mm.y, -s * x_mm.x + c * x_mm.y);
        (rect.min.x..=rect.max.x).contains(&p.x) && (rect.min.y..=rect.max.y).contains(&p.y)
    }

    /// A rear-plane point for film point `film_xy_mm` from `u ∈ [0,1)²`, uniform over the
    /// rotated rectangle, and that rectangle's area in mm² (the sample's inverse density).
    #[must_use]
    pub(crate) fn sample(&self, film_xy_mm: DVec2, u: DVec2) -> Option<(DVec2, f64)> {
        let r = film_xy_mm.length();
        let rect = self.rect(r)?;
        let p = rect.at(u);
        // Rotate from the +x axis to the film point's polar angle.
        let (c, s) = polar(film_xy_mm);
        Some((
            DVec2::new(c * p.x - s * p.y, s * p.x + c * p.y),
            rect.area_mm2(),
        ))
    }
}

/// `(cos φ, sin φ)` of a film point's polar angle (`φ = 0` at the centre).
fn polar(p: DVec2) -> (f64, f64) {
    let r = p.length();
    if r > 0.0 {
        (p.x / r, p.y / r)
    } else {
        (1.0, 0.0)
    }
}

/// One camera sample through a lens: the object-space ray (lens space) and its weight
/// `A·cos⁴θ/Δz² / E_axis` (so a uniform unit-radiance scene gives 1 at the film centre and the
/// exact relative illumination elsewhere), or weight 0 when blocked.
#[must_use]
pub fn film_sample(
    lens: &LensSystem,
    bounds: &ExitPupilBounds,
    axial_irradiance_sr: f64,
    film_xy_mm: DVec2,
    u: DVec2,
) -> (Option<LensRay>, f64) {
    let Some((x, area)) = bounds.sample(film_xy_mm, u) else {
        return (None, 0.0);
    };
    let film = DVec3::new(film_xy_mm.x, film_xy_mm.y, bounds.film_z_mm);
    match lens.ray_from_film(film, x) {
        None => (None, 0.0),
        Some(ray) => {
            let dz = bounds.film_z_mm - lens.rear_vertex_z_mm();
            let d2 = (x - film_xy_mm).length_squared() + dz * dz;
            let cos2 = dz * dz / d2;
            (
                Some(ray),
                area * cos2 * cos2 / (dz * dz) / axial_irradiance_sr,
            )
        }
    }
}

/// Gauss–Legendre nodes and weights on `[0, 1]`, 8 points (exact for degree ≤ 15; Abramowitz &
/// Stegun Table 25.4 mapped from `[−1, 1]`).
pub(super) const GL8: [(f64, f64); 8] = [
    (0.019_855_071_751_231_856, 0.050_614_268_145_188_13),
    (0.101_666_761_293_186_63, 0.111_190_517_226_687_24),
    (0.237_233_795_041_835_5, 0.156_853_322_938_943_64),
    (0.408_282_678_752_175, 0.181_341_891_689_181),
    (0.591_717_321_247_825, 0.181_341_891_689_181),
    (0.762_766_204_958_164_5, 0.156_853_322_938_943_64),
    (0.898_333_238_706_813_4, 0.111_190_517_226_687_24),
    (0.980_144_928_248_768_1, 0.050_614_268_145_188_13),
];

impl LensSystem {
    /// Exact relative illumination `E(p)/E_axis` at film point `film_xy_mm` with the film at
    /// `film_z_mm`: `∫ pass·cos⁴θ/Δz² dA` over the rear vertex plane in polar coordinates about
    /// `centre_mm` (a point inside the passing set, which is taken to be star-shaped about it),
    /// the boundary radius per angle by bisection to 1e-12 mm, composite 8-point Gauss–Legendre
    /// over `panels` angular panels and over the radius (§4 of `papers/real-lens-systems.md`;
    /// the error is bounded there by the difference of `panels` and `2·panels`).
    #[must_use]
    pub fn relative_illumination(
        &self,
        film_z_mm: f64,
        film_xy_mm: DVec2,
        centre_mm: DVec2,
        panels: usize,
    ) -> f64 {
        let film = DVec3::new(film_xy_mm.x, film_xy_mm.y, film_z_mm);
        let dz = film_z_mm - self.rear_vertex_z_mm();
        let reach = 2.0 * self.rear_search_radius_mm(film_z_mm, film_xy_mm.length());
        let passes = |x: DVec2| self.ray_from_film(film, x).is_some();
        if !passes(centre_mm) {
            return 0.0;
        }
        let integrand = |x: DVec2| {
            let cos2 = dz * dz / ((x - film_xy_mm).length_squared() + dz * dz);
            cos2 * cos2 / (dz * dz)
        };
        star_integral(centre_mm, reach, 1e-12, panels, passes, integrand)
            / self.axial_irradiance_sr(film_z_mm)
    }
}

/// `∫ integrand` over the set where `inside` holds, taken to be star-shaped about `centre`, in
/// polar coordinates: the boundary along each of `8·panels` Gauss–Legendre angles by bisection
/// of `[0, reach]` down to `tolerance` (same length unit as `centre`), the radius by 8-point
/// Gauss–Legendre. Shared by the relative-illumination curves and the PSF footprint.
pub(super) fn star_integral(
    centre: DVec2,
    reach: f64,
    tolerance: f64,
    panels: usize,
    inside: impl Fn(DVec2) -> bool,
    integrand: impl Fn(DVec2) -> f64,
) -> f64 {
    let panel = std::f64::consts::TAU / panels as f64;
    let mut total = 0.0;
    for k in 0..panels {
        for &(t, wt) in &GL8 {
            let phi = (k as f64 + t) * panel;
            let e = DVec2::new(phi.cos(), phi.sin());
            let (mut lo, mut hi) = (0.0, reach);
            while hi - lo > tolerance {
                let mid = 0.5 * (lo + hi);
                if inside(centre + mid * e) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let radial: f64 = GL8
                .iter()
                .map(|&(s, ws)| ws * lo * (s * lo) * integrand(centre + s * lo * e))
                .sum();
            total += wt * panel * radial;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::GL8;

    #[test]
    fn the_8_point_rule_is_exact_to_degree_15_and_not_16() {
        let integral = |k: i32| GL8.iter().map(|&(x, w)| w * x.powi(k)).sum::<f64>();
        for k in 0..=15 {
            assert!(
                (integral(k) - 1.0 / f64::from(k + 1)).abs() < 1e-15,
                "degree {k}"
            );
        }
        assert!((integral(16) - 1.0 / 17.0).abs() > 1e-12);
    }

    #[test]
    fn the_film_centre_weight_averages_to_one() {
        // The weight is normalised by the exact axial integral, so its mean at the centre is 1.
        // (The judges of the renderer against the stored exact curves and of the bounds against
        // the whole rear element are `camsim validate`'s `lens` group.)
        use super::{BoundsResolution, ExitPupilBounds, film_sample};
        use crate::sampling::rng::keyed_rng;
        use glam::DVec2;
        use rand::RngExt;
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lenses/dgauss.50mm.dat");
        let lens = crate::optics::lens_system::LensSystem::from_file(&path).unwrap();
        let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
        let bounds = ExitPupilBounds::new(&lens, film_z, 21.7, BoundsResolution::default());
        let e0 = lens.axial_irradiance_sr(film_z);
        let mut rng = keyed_rng(3, &[]);
        let n = 40_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let u = DVec2::new(rng.random(), rng.random());
            let (_, w) = film_sample(&lens, &bounds, e0, DVec2::ZERO, u);
            s += w;
            s2 += w * w;
        }
        let m = s / n as f64;
        let se = ((s2 / n as f64 - m * m) / n as f64).sqrt();
        eprintln!("centre weight mean {m:.5} ± {se:.5}");
        assert!((m - 1.0).abs() < 5.0 * se, "{m} ± {se}");
    }
}
