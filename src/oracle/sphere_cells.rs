//! Static pixels under a sphere focus, with a proven error bound (`papers/layered-oracle.md` §4,
//! "Static pixels under a sphere focus").
//!
//! Under the sphere the defocus `k = 1 − z·ρ(q)/(S1·d)` of a layer at depth `z` depends on the film
//! point (`ρ = |(q, d)|`), so film preimages are not rectangles and the plane's closed form
//! ([`LensCells`]) does not apply. On an `n × n` grid of sub-pixels it applies to a *plane* focus
//! at each sub-pixel's centre focal depth; the sphere differs from that plane only where some ray's
//! hit point crosses a layer edge or checker line when `k` moves from its centre value to its
//! value at the film point. That set is a union of thin strips whose measure is bounded per line
//! ([`perturbation_bound`]): the error is that bound plus the closed form's rounding, never an
//! estimate. The bound falls as `1/n`; `n` is chosen from the tolerance, up to
//! [`MAX_SUBDIVISION`].

use super::image::PROBABILITY_FLOOR;
use super::layered::{
    IN_FOCUS_K, Layer, LayeredCamera, LayeredScene, Outcomes, layer_lines_crossing,
};
use super::lens_cells::{Exact, LensCells};
use crate::geometry::Rect;
use crate::optics::FocusSurface;
use glam::DVec2;

/// The most sub-pixels per axis a sphere-focus pixel is split into (`n²` plane closed forms).
pub(crate) const MAX_SUBDIVISION: u32 = 24;

/// Relative widening of every interval the bound is computed on (rounding of `k`, `ρ`, corners).
const WIDEN: f64 = 1e-12;

/// A sphere-focus pixel's probabilities and their proven bound, and whether the bound stayed above
/// the tolerance's target at the largest subdivision (`saturated`).
pub(crate) struct SphereExact {
    pub(crate) exact: Exact,
    pub(crate) saturated: bool,
}

/// The closed form of static pixel `(x, y)` over `layers` (the reachable ones, at rest) under a
/// sphere focus, or `None` outside the class (a plane focus, rounded blades, too many events).
/// Each probability is within `exact.bound` of the true one; `n` is the smallest subdivision whose
/// bound meets `tolerance·PROBABILITY_FLOOR`, capped at [`MAX_SUBDIVISION`].
pub(crate) fn sphere_pixel(
    scene: &LayeredScene,
    layers: &[Layer],
    ids: &[[usize; 2]],
    [x, y]: [u32; 2],
    (outcomes, local, dim): (&Outcomes, &[u32], usize),
    tolerance: f64,
) -> Option<SphereExact> {
    let cam = &scene.camera;
    if cam.focus_surface != FocusSurface::Sphere {
        return None;
    }
    let (x0, y0) = (f64::from(x), f64::from(y));
    let target = tolerance * PROBABILITY_FLOOR;
    let whole = perturbation_bound(cam, layers, [x0, x0 + 1.0], [y0, y0 + 1.0]);
    let n = subdivision(whole, target);
    let mut fine = scene.clone();
    fine.camera.focus_surface = FocusSurface::Plane;
    fine.camera.resolution_px = cam.resolution_px.map(|r| r * n);
    let share = 1.0 / f64::from(n * n);
    let step = 1.0 / f64::from(n);
    let mut p = vec![0.0; dim];
    let (mut rounding, mut perturbation, mut missed) = (0.0_f64, 0.0, 0.0);
    for j in 0..n {
        for i in 0..n {
            let (a, b) = (x0 + f64::from(i) * step, y0 + f64::from(j) * step);
            let q = cam.film_point_m(a + 0.5 * step, b + 0.5 * step);
            fine.camera.focus_distance_m = cam.focal_depth_m(q);
            let cells = LensCells::new(&fine, layers, ids, [x * n + i, y * n + j])?;
            let e = cells.integrate(outcomes, local, dim);
            for (pk, v) in p.iter_mut().zip(&e.probabilities) {
                *pk += share * v;
            }
            rounding = rounding.max(e.bound);
            missed += share * e.missed;
            perturbation += share * perturbation_bound(cam, layers, [a, a + step], [b, b + step]);
        }
    }
    let bound = rounding + perturbation;
    (bound.is_finite()).then_some(SphereExact {
        exact: Exact {
            probabilities: p,
            bound,
            missed,
        },
        saturated: bound > target,
    })
}

/// Sub-pixels per axis for a pixel whose one-cell bound is `whole`: the bound falls about as `1/n`.
fn subdivision(whole: f64, target: f64) -> u32 {
    if whole <= target {
        return 1;
    }
    let n = (whole / target).ceil();
    if n >= f64::from(MAX_SUBDIVISION) {
        MAX_SUBDIVISION
    } else {
        n as u32
    }
}

/// Bound on `|f_sphere − f_plane|` averaged over film cell `[x0, x1] × [y0, y1]` (pixels), for
/// every outcome's aperture share `f`, the plane focused at the cell centre's sphere depth
/// (`papers/layered-oracle.md` §4). Per layer and axis: the lines (edges, checker lines) its hit
/// points can reach from the cell times the larger-of-two strip bound, in lens space
/// (`half·δk/|k|·extent/A`) and in film space (`2·half·δk·d/(z·pitch·h)`); infinite when `k`
/// can vanish on the cell and the film bound is not finite either.
#[must_use]
pub(crate) fn perturbation_bound(
    cam: &LayeredCamera,
    layers: &[Layer],
    [x0, x1]: [f64; 2],
    [y0, y1]: [f64; 2],
) -> f64 {
    let d = cam.sensor_distance_m;
    let s1 = cam.focus_distance_m;
    let pitch = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
    let corners = [cam.film_point_m(x0, y0), cam.film_point_m(x1, y1)];
    let q_lo = corners[0].min(corners[1]);
    let q_hi = corners[0].max(corners[1]);
    let rho = |q: DVec2| (q.length_squared() + d * d).sqrt();
    let nearest = DVec2::ZERO.clamp(q_lo, q_hi);
    let farthest = DVec2::new(
        if q_lo.x.abs() > q_hi.x.abs() {
            q_lo.x
        } else {
            q_hi.x
        },
        if q_lo.y.abs() > q_hi.y.abs() {
            q_lo.y
        } else {
            q_hi.y
        },
    );
    let (rho_lo, rho_hi) = (rho(nearest) * (1.0 - WIDEN), rho(farthest) * (1.0 + WIDEN));
    let centre = cam.film_point_m(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let bounds = cam.aperture_bounds_m();
    let area = cam.aperture_area_m2();
    let half = bounds.min.abs().max(bounds.max.abs());
    let extent = bounds.max - bounds.min;
    let cell_px = [x1 - x0, y1 - y0];
    let mut total = 0.0;
    for layer in layers {
        let z = layer.depth_m;
        let k_of = |rho: f64| 1.0 - z * rho / (s1 * d);
        let (k_lo, k_hi) = (k_of(rho_hi), k_of(rho_lo));
        let k_c = 1.0 - z / cam.focal_depth_m(centre);
        let slack = 4.0 * f64::EPSILON * (1.0 + z * rho_hi / (s1 * d));
        let dk = (k_hi - k_c).max(k_c - k_lo).max(0.0) + IN_FOCUS_K + slack;
        let k_min = if k_lo > 0.0 || k_hi < 0.0 {
            k_lo.abs().min(k_hi.abs()) - slack
        } else {
            0.0
        };
        // Camera-space box every hit point lies in, over the cell, the aperture and k's range.
        let reach = |axis: usize| {
            let m = [q_lo[axis] * z / d, q_hi[axis] * z / d];
            let kl = [
                k_lo * bounds.min[axis],
                k_lo * bounds.max[axis],
                k_hi * bounds.min[axis],
                k_hi * bounds.max[axis],
            ];
            let lo = kl.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = kl.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let margin = WIDEN * (1.0 + m[0].abs().max(m[1].abs()) + lo.abs().max(hi.abs()));
            [m[0] + lo - margin, m[1] + hi + margin]
        };
        let [rx, ry] = [reach(0), reach(1)];
        let fp = Rect::new(DVec2::new(rx[0], ry[0]), DVec2::new(rx[1], ry[1]));
        for axis in 0..2 {
            let lines = layer_lines_crossing(layer, &fp, axis);
            if lines == 0 {
                continue;
            }
            let lens = if k_min > 0.0 {
                half[axis] * dk / k_min * extent[1 - axis] / area
            } else {
                f64::INFINITY
            };
            let film = 2.0 * half[axis] * dk * d / (z * pitch * cell_px[axis]);
            total += lines as f64 * lens.min(film).min(1.0);
        }
    }
    total
}

#[cfg(test)]
/// Independent reference: the exact lens-space outcome areas at the centres of an `m × m`
/// grid of film points of pixel `(x, y)` (the midpoint rule), all outcomes. `map` takes each
/// film point (pixels) to where the areas are evaluated: the identity, or a camera's inverse
/// distortion (the distorted oracle's tests).
pub(crate) fn midpoint_reference_mapped(
    s: &LayeredScene,
    [x, y]: [u32; 2],
    m: u32,
    map: impl Fn(DVec2) -> DVec2,
) -> Vec<f64> {
    use crate::oracle::layered::Scratch;
    let o = s.outcomes();
    let local: Vec<u32> = (0..o.colours.len() as u32).collect();
    let mut acc = vec![0.0; o.colours.len()];
    let mut sc = Scratch::default();
    let h = 1.0 / f64::from(m);
    for j in 0..m {
        for i in 0..m {
            let q = map(DVec2::new(
                f64::from(x) + (f64::from(i) + 0.5) * h,
                f64::from(y) + (f64::from(j) + 0.5) * h,
            ));
            s.lens_outcome_areas(q.x, q.y, 0.0, &o, &local, &mut acc, &mut sc);
        }
    }
    acc.iter().map(|a| a * h * h).collect()
}

#[cfg(test)]
/// [`midpoint_reference_mapped`] at the film points themselves.
pub(crate) fn midpoint_reference(s: &LayeredScene, px: [u32; 2], m: u32) -> Vec<f64> {
    midpoint_reference_mapped(s, px, m, |q| q)
}

/// A closed form under test: probabilities and bound of one static pixel.
#[cfg(test)]
pub(crate) type ClosedForm<'a> = dyn Fn(
        &LayeredScene,
        &[Layer],
        &[[usize; 2]],
        [u32; 2],
        (&Outcomes, &[u32], usize),
    ) -> Option<Exact>
    + 'a;

/// Per pixel: `form` on `closed` (the layers of `s`, maybe with a wrong geometry) against
/// [`midpoint_reference`] on `s` at `m × m`: the worst `|Δp|/bound`, the pixels outside their
/// bound, the largest bound; over `pixels` (all if `None`).
#[cfg(test)]
pub(crate) fn worst_against_reference(
    closed: &LayeredScene,
    s: &LayeredScene,
    m: u32,
    form: &ClosedForm<'_>,
    pixels: Option<&[[u32; 2]]>,
) -> (f64, usize, f64) {
    let o = s.outcomes();
    let local: Vec<u32> = (0..o.colours.len() as u32).collect();
    let dim = o.colours.len();
    let (mut worst, mut outside, mut largest) = (0.0_f64, 0, 0.0_f64);
    let [w, h] = s.camera.resolution_px;
    let all: Vec<[u32; 2]> = (0..h).flat_map(|y| (0..w).map(move |x| [x, y])).collect();
    for &[x, y] in pixels.unwrap_or(&all) {
        {
            let reach = closed.reachable_layers(x, y);
            let layers: Vec<Layer> = reach
                .iter()
                .map(|&li| closed.layers[li].at_time(0.0))
                .collect();
            let ids: Vec<[usize; 2]> = reach.iter().map(|&li| o.layer_ids[li]).collect();
            let e = form(closed, &layers, &ids, [x, y], (&o, &local, dim)).expect("in the class");
            let r = midpoint_reference(s, [x, y], m);
            let d = e
                .probabilities
                .iter()
                .zip(&r)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            worst = worst.max(d / e.bound);
            outside += usize::from(d > e.bound);
            largest = largest.max(e.bound);
        }
    }
    (worst, outside, largest)
}

#[cfg(test)]
mod tests {
    //! The sphere closed form against an independent fine rule, its bound against a twin whose
    //! plane sits at the wrong depth, and the sliver the old quadrature estimate missed.

    use super::*;
    use crate::oracle::layered_from_scene;
    use crate::scene::Scene;

    fn oracle_wide_sphere(resolution_px: [u32; 2]) -> LayeredScene {
        let path = format!(
            "{}/data/scenes/oracle_wide.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let mut j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        j["camera"]["resolution_px"] = serde_json::json!(resolution_px);
        j["camera"]["focus_surface"] = serde_json::json!("sphere");
        layered_from_scene(&Scene::from_json_str(&j.to_string()).unwrap()).unwrap()
    }

    #[test]
    fn subdivision_scales_with_the_bound_and_stops_at_the_cap() {
        assert_eq!(subdivision(1e-9, 1e-8), 1);
        assert_eq!(subdivision(3.5e-8, 1e-8), 4);
        assert_eq!(subdivision(1.0, 1e-8), MAX_SUBDIVISION);
        assert_eq!(subdivision(f64::INFINITY, 1e-8), MAX_SUBDIVISION);
    }

    fn sphere(
        s: &LayeredScene,
        layers: &[Layer],
        ids: &[[usize; 2]],
        at: [u32; 2],
        carried: (&Outcomes, &[u32], usize),
    ) -> Option<Exact> {
        Some(sphere_pixel(s, layers, ids, at, carried, 1e-5)?.exact)
    }

    fn defocused(resolution_px: [u32; 2], depth_m: f64) -> LayeredScene {
        let mut s = oracle_wide_sphere(resolution_px);
        s.layers[0].depth_m = depth_m;
        s
    }

    /// The sliver the quadrature's estimate missed (closing note of stop 30): on `oracle_wide`
    /// under a sphere focus, pixel (15, 7) sees the checker's second colour on a thin sliver
    /// (≈ 5.8·10⁻⁴; the midpoint rule on 1500² film points gives 5.81·10⁻⁴). The adaptive
    /// quadrature (the integration before this closed form) reports it as 0 with an error of
    /// 3·10⁻⁹; the closed form's proven interval holds it.
    #[test]
    fn the_sliver_the_quadrature_estimate_missed_is_inside_the_proven_bound() {
        use crate::oracle::image::{ErrorKind, Shortcuts, pixel_result};
        let s = oracle_wide_sphere([32, 24]);
        let reference = midpoint_reference(&s, [15, 7], 1000);
        let holds = |shortcuts| {
            let r = pixel_result(&s, [15, 7], 1e-5, shortcuts);
            let ok = r
                .ids
                .iter()
                .zip(&r.probabilities)
                .zip(&r.errors)
                .all(|((&id, p), e)| (p - reference[id as usize]).abs() <= *e);
            eprintln!(
                "{shortcuts:?}: {:?} ± {:?} ({:?}), reference {reference:?}",
                r.probabilities, r.errors, r.error_kind
            );
            (ok, r.error_kind)
        };
        assert!(
            reference.iter().any(|p| *p > 1e-4 && *p < 1e-3),
            "{reference:?}"
        );
        assert_eq!(
            holds(Shortcuts::QuadratureOnly),
            (false, ErrorKind::Estimate)
        );
        let (ok, kind) = holds(Shortcuts::On);
        assert!(ok && kind.is_bound(), "{kind:?}");
    }

    /// Measured (2026-12-24), 8 × 6 px, the checker at 0.5 m (k from 0.25 to 0.5): the worst
    /// `|Δp|/bound` against the midpoint rule at m = 100, 200, 400 is 1.30, 0.275, 0.040 (the
    /// reference converging; largest bound 7.6·10⁻⁴). Twins, a sphere of radius 1 %, 2 %, 3 %, 5 %
    /// too long: worst 0.71, 1.15, 1.60, 2.53 (0, 4, 4, 4 of 48 pixels outside).
    #[test]
    fn sphere_closed_form_is_within_its_bound_and_a_wrong_sphere_is_not() {
        let s = defocused([8, 6], 0.5);
        let (worst, outside, largest) = worst_against_reference(&s, &s, 200, &sphere, None);
        eprintln!("correct: worst |Δp|/bound {worst:.3}, largest bound {largest:.2e}");
        assert_eq!(outside, 0, "{worst}");
        let mut twin = s.clone();
        twin.camera.focus_distance_m *= 1.03;
        let (worst, outside, _) = worst_against_reference(&twin, &s, 200, &sphere, None);
        eprintln!("sphere 3 % too long: worst |Δp|/bound {worst:.3}, {outside} of 48 px outside");
        assert!(outside > 0, "{worst}");
    }
}
