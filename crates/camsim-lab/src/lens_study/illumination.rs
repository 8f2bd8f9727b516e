//! Stored exact relative-illumination curves (`validation/lenses/relative_illumination.json`,
//! written by this crate's `examples/lens_illumination.rs`; `papers/real-lens-systems.md` §4a):
//! for a prescription at infinity focus and full aperture, [`LensSystem::relative_illumination`]
//! at evenly spaced film radii on the `+x` axis, with the quadrature's stated bound.

use camsim::optics::lens_system::LensSystem;
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// Angular panels of the stored values; the stated bound is their difference from half as many.
pub const PANELS: usize = 64;
/// Grid points per axis of [`passing_centre_mm`]'s search.
const CENTRE_GRID: u32 = 96;

/// One film point of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurvePoint {
    /// Film radius, mm (the point is `(r, 0)` on the film).
    pub film_radius_mm: f64,
    /// `E(p)/E_axis`, dimensionless, in `[0, 1]`-ish (it can exceed 1 off axis in principle).
    pub relative_illumination: f64,
    /// `|RI(PANELS/2) − RI(PANELS)|`: the stated bound on the stored value's quadrature error.
    pub quadrature_difference: f64,
    /// The polar integral's centre on the rear vertex plane, mm (`None`: no ray passes).
    pub passing_centre_mm: Option<[f64; 2]>,
}

/// One prescription's curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curve {
    /// The lens file's name in `data/lenses/`.
    pub lens: String,
    /// Film plane position in lens space, mm (infinity focus).
    pub film_z_mm: f64,
    /// The largest film radius, mm (the frame's half-diagonal).
    pub film_radius_max_mm: f64,
    /// Angular panels of the stored values.
    pub panels: usize,
    /// The film points, centre first.
    pub points: Vec<CurvePoint>,
}

/// The stored file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curves {
    /// How to regenerate the file.
    pub regenerate: String,
    /// One curve per prescription.
    pub curves: Vec<Curve>,
}

/// The centroid of the passing points of a `96 × 96` midpoint grid over the square of
/// half-width `search_mm` on `lens`'s rear vertex plane: a point inside the passing set (which
/// [`LensSystem::relative_illumination`] needs as its polar centre), `None` if none passes.
#[must_use]
pub fn passing_centre_mm(lens: &LensSystem, film_mm: DVec3, search_mm: f64) -> Option<DVec2> {
    let half = f64::from(CENTRE_GRID) / 2.0;
    let (mut sum, mut n) = (DVec2::ZERO, 0.0);
    for j in 0..CENTRE_GRID {
        for i in 0..CENTRE_GRID {
            let x = (DVec2::new(f64::from(i) + 0.5, f64::from(j) + 0.5) / half - DVec2::ONE)
                * search_mm;
            if lens.ray_from_film(film_mm, x).is_some() {
                sum += x;
                n += 1.0;
            }
        }
    }
    (n > 0.0).then(|| sum / n)
}

/// The exact relative illumination of `lens` at film radius `r_mm` (infinity focus) about a
/// stored or found centre: `(RI at PANELS, |RI at PANELS/2 − RI at PANELS|)`.
#[must_use]
pub fn relative_illumination_with_bound(
    lens: &LensSystem,
    film_z_mm: f64,
    r_mm: f64,
    centre_mm: DVec2,
) -> (f64, f64) {
    let p = DVec2::new(r_mm, 0.0);
    let fine = lens.relative_illumination(film_z_mm, p, centre_mm, PANELS);
    let coarse = lens.relative_illumination(film_z_mm, p, centre_mm, PANELS / 2);
    (fine, (fine - coarse).abs())
}

/// The curve of `lens` (named `name`) at infinity focus over `intervals + 1` film radii from 0 to
/// `film_radius_max_mm`, or `None` if the lens cannot focus at infinity.
#[must_use]
pub fn curve(
    lens: &LensSystem,
    name: &str,
    film_radius_max_mm: f64,
    intervals: u32,
) -> Option<Curve> {
    let film_z_mm = lens.film_z_mm(f64::INFINITY).ok()?;
    let search = lens.rear_search_radius_mm(film_z_mm, film_radius_max_mm);
    let points = (0..=intervals)
        .map(|k| {
            let r = film_radius_max_mm * f64::from(k) / f64::from(intervals);
            let centre = passing_centre_mm(lens, DVec3::new(r, 0.0, film_z_mm), search);
            let (ri, diff) = centre.map_or((0.0, 0.0), |c| {
                relative_illumination_with_bound(lens, film_z_mm, r, c)
            });
            CurvePoint {
                film_radius_mm: r,
                relative_illumination: ri,
                quadrature_difference: diff,
                passing_centre_mm: centre.map(|c| c.to_array()),
            }
        })
        .collect();
    Some(Curve {
        lens: name.into(),
        film_z_mm,
        film_radius_max_mm,
        panels: PANELS,
        points,
    })
}

impl Curves {
    /// The curves as a Markdown table per prescription.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "# Exact relative illumination of the shipped prescriptions\n\n\
             Infinity focus, full aperture; `E(p)/E_axis` at film radius `r` (the integral over \
             the rear vertex plane of the pass indicator times `cos⁴θ/Δz²`, boundary per angle by \
             bisection to 1e-12 mm, composite 8-point Gauss–Legendre in angle and radius; \
             `papers/real-lens-systems.md` §4). \"bound\" is the stated bound on the quadrature \
             error: the difference between the values at 64 and 32 angular panels.\n\n",
        );
        s.push_str(&format!("Regenerate: `{}`\n", self.regenerate));
        for c in &self.curves {
            s.push_str(&format!(
                "\n## {} (film at z = {:.4} mm)\n\n| film radius (mm) | RI | bound |\n|---|---|---|\n",
                c.lens, c.film_z_mm
            ));
            for p in &c.points {
                s.push_str(&format!(
                    "| {:.4} | {:.6} | {:.1e} |\n",
                    p.film_radius_mm, p.relative_illumination, p.quadrature_difference
                ));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    fn lens(name: &str) -> LensSystem {
        LensSystem::from_file(&root().join("data/lenses").join(name)).unwrap()
    }

    #[test]
    fn the_stored_relative_illumination_curves_are_reproduced() {
        // Value stability of validation/lenses/relative_illumination.json (examples/lens_illumination.rs):
        // every second stored value recomputed about its stored centre, with its quadrature bound
        // (all 44 cost 3.5 s); all are checked for monotone fall-off and their bound.
        let path = root().join("validation/lenses/relative_illumination.json");
        let stored: Curves = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert_eq!(stored.curves.len(), 4);
        for c in &stored.curves {
            let lens = lens(&c.lens);
            assert!((lens.film_z_mm(f64::INFINITY).unwrap() - c.film_z_mm).abs() < 1e-9);
            assert_eq!((c.points.len(), c.panels), (11, PANELS));
            let mut previous = f64::INFINITY;
            for (k, p) in c.points.iter().enumerate() {
                let (ri, bound) = (p.relative_illumination, p.quadrature_difference);
                assert!(ri <= previous + 1e-12 && bound < 2.5e-5, "{} {p:?}", c.lens);
                previous = ri;
                if k % 2 == 1 {
                    continue;
                }
                let centre = DVec2::from(p.passing_centre_mm.unwrap());
                let (ri, bound) =
                    relative_illumination_with_bound(&lens, c.film_z_mm, p.film_radius_mm, centre);
                assert!(
                    (ri - p.relative_illumination).abs() < 1e-9
                        && (bound - p.quadrature_difference).abs() < 1e-9,
                    "{} r = {}: {ri} ± {bound} vs stored {p:?}",
                    c.lens,
                    p.film_radius_mm
                );
            }
        }
    }
}
