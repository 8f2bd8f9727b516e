//! Static pixels with a rounded-blade aperture, with a proven error bound
//! (`papers/layered-oracle.md` §4, "Rounded blades").
//!
//! Each blade's arc is replaced by `m` of its chords: a convex polygon `P` inside the aperture
//! `Q`, on which the polygon closed form applies (plane focus: [`LensCells`]; sphere focus:
//! [`super::sphere_cells`]). An outcome's share of `Q` is its share of `P` moved by at most the
//! gap `1 − |P|/|Q|` (the rays through `Q \ P` can return anything), so the error is that gap plus
//! the closed form's own bound. The gap falls as `1/m²`; `m` is chosen from the tolerance, up to
//! [`MAX_CHORDS`].

use super::image::PROBABILITY_FLOOR;
use super::layered::{Layer, LayeredScene, Outcomes};
use super::lens_cells::{Exact, LensCells};
use super::sphere_cells::sphere_pixel;
use crate::optics::FocusSurface;
use crate::sampling::aperture::{Aperture, ApertureShape, ApertureSpec, RoundedPolygon, ShapeSpec};
use glam::DVec2;

/// The most chords per blade.
pub(crate) const MAX_CHORDS: u32 = 64;

/// Slack for the inner polygon's rescaling to unit circumradius by the aperture's constructor
/// (its sharp vertices lie on the unit circle to rounding).
const RESCALE_SLACK: f64 = 1e-13;

/// The closed form of static pixel `(x, y)` over `layers` (the reachable ones, at rest) for a
/// rounded-blade aperture, or `None` outside the class (no rounded blades, or the inner form
/// declined). Returns the probabilities, their proven bound, and whether the bound stayed above
/// `tolerance·PROBABILITY_FLOOR` (saturated).
pub(crate) fn rounded_pixel(
    scene: &LayeredScene,
    layers: &[Layer],
    ids: &[[usize; 2]],
    at: [u32; 2],
    carried: (&Outcomes, &[u32], usize),
    tolerance: f64,
) -> Option<(Exact, bool)> {
    let cam = &scene.camera;
    let rounded = cam.aperture.rounded()?;
    let target = tolerance * PROBABILITY_FLOOR;
    let (mut inner, mut chords) = (None, 4);
    while chords <= MAX_CHORDS {
        let aperture = inner_polygon(rounded, chords, cam.aperture.squeeze())?;
        let gap = 1.0 - aperture.area() / cam.aperture.area() + RESCALE_SLACK;
        inner = Some((aperture, gap));
        if gap <= 0.5 * target {
            break;
        }
        chords *= 2;
    }
    let (aperture, gap) = inner?;
    let mut polygon = scene.clone();
    polygon.camera.aperture = aperture;
    let (mut exact, saturated) = if cam.focus_surface == FocusSurface::Sphere {
        let e = sphere_pixel(&polygon, layers, ids, at, carried, tolerance)?;
        (e.exact, e.saturated)
    } else {
        let (outcomes, local, dim) = carried;
        let e = LensCells::new(&polygon, layers, ids, at)?.integrate(outcomes, local, dim);
        let saturated = e.bound > target;
        (e, saturated)
    };
    exact.bound += gap.max(0.0);
    let saturated = saturated || exact.bound > target;
    Some((exact, saturated))
}

/// A convex polygon inside `aperture` (rounded blades: `m` chords per blade's arc; an ellipse:
/// the regular `m`-gon inscribed in its unsqueezed circle, then squeezed) and the proven bound on
/// its gap `1 − |P|/|Q|`; `None` for a polygon aperture (no gap) or if the constructor declines.
pub(crate) fn inscribed_aperture(aperture: &Aperture, m: u32) -> Option<(Aperture, f64)> {
    let squeeze = aperture.squeeze();
    let inner = if let Some(rounded) = aperture.rounded() {
        inner_polygon(rounded, m, squeeze)?
    } else if aperture.vertices().is_none() {
        let vertices = (0..m)
            .map(|i| {
                let phi = std::f64::consts::TAU * f64::from(i) / f64::from(m);
                [phi.cos(), phi.sin()]
            })
            .collect();
        Aperture::new(&ApertureSpec {
            shape: ShapeSpec::Convex { vertices },
            squeeze,
        })
        .ok()?
    } else {
        return None;
    };
    let gap = 1.0 - inner.area() / aperture.area() + RESCALE_SLACK;
    Some((inner, gap))
}

/// The convex polygon through the sharp vertices and `chords − 1` points of every blade's arc
/// (unsqueezed, then squeezed by `squeeze`), inside the rounded outline: chords of a convex arc.
fn inner_polygon(shape: &RoundedPolygon, chords: u32, squeeze: f64) -> Option<Aperture> {
    let sharp = shape.polygon().polygon();
    let roundness = shape.roundness();
    let mut vertices = Vec::new();
    for k in 0..sharp.len() {
        let (a, b) = sharp.edge(k);
        vertices.push([a.x, a.y]);
        if roundness == 0.0 {
            continue;
        }
        // The arc through a and b bulging outwards by sagitta s (the shape's own construction).
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a).length());
        let normal = mid.normalize();
        let s = roundness * (1.0 - mid.length());
        let radius = (half * half + s * s) / (2.0 * s);
        let centre = mid + normal * (s - radius);
        let (phi_a, phi_b) = ((a - centre).to_angle(), (b - centre).to_angle());
        let span = (phi_b - phi_a).rem_euclid(std::f64::consts::TAU);
        for i in 1..chords {
            let phi = phi_a + span * f64::from(i) / f64::from(chords);
            let p = centre + radius * DVec2::from_angle(phi);
            vertices.push([p.x, p.y]);
        }
    }
    Aperture::new(&ApertureSpec {
        shape: ShapeSpec::Convex { vertices },
        squeeze,
    })
    .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inner_polygon_lies_inside_the_blades_and_its_gap_falls_as_one_over_m_squared() {
        let shape = RoundedPolygon::new(6, 0.3, 0.5).unwrap();
        let gaps: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|&m| {
                let p = inner_polygon(&shape, m, 1.0).unwrap();
                for v in p.vertices().unwrap() {
                    assert!(shape.contains(v * (1.0 - 1e-12)), "{v:?}");
                }
                1.0 - p.area() / shape.area()
            })
            .collect();
        eprintln!("gaps {gaps:?}");
        assert!(gaps.iter().all(|g| *g > 0.0));
        for w in gaps.windows(2) {
            let ratio = w[0] / w[1];
            assert!((3.9..4.1).contains(&ratio), "{ratio}");
        }
    }

    /// `oracle_wide` (plane focus) with rounded blades of `roundness`, the checker at 0.1 m (a
    /// defocus disk of radius 0.8 px about its lines through the image centre).
    fn rounded_scene(roundness: f64) -> LayeredScene {
        let path = format!(
            "{}/data/scenes/oracle_wide.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let mut j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        j["camera"]["resolution_px"] = serde_json::json!([32, 24]);
        j["camera"]["aperture"] =
            serde_json::json!({"shape": "rounded", "blades": 6, "roundness": roundness});
        let scene = crate::scene::Scene::from_json_str(&j.to_string()).unwrap();
        let mut s = crate::oracle::layered_from_scene(&scene).unwrap();
        s.layers[0].depth_m = 0.1;
        s
    }

    /// Pixels within the defocus disk of the checker's lines.
    const PIXELS: [[u32; 2]; 8] = [
        [15, 12],
        [16, 12],
        [15, 11],
        [16, 11],
        [14, 11],
        [17, 12],
        [15, 5],
        [5, 11],
    ];

    /// Measured (2026-12-24): the worst `|Δp|/bound` against the midpoint rule at m = 50, 100,
    /// 200 is 0.55, 0.061, 0.073 (bound 2.3·10⁻⁵: 64 chords per blade); twins with blades of
    /// roundness 0.49, 0.48, 0.45 for 0.5: worst 9.4, 19, 51, all 8 pixels outside.
    #[test]
    fn rounded_closed_form_is_within_its_bound_and_less_round_blades_are_not() {
        use crate::oracle::sphere_cells::{ClosedForm, worst_against_reference};
        let rounded: &ClosedForm<'_> = &|s, layers, ids, at, carried| {
            Some(rounded_pixel(s, layers, ids, at, carried, 1e-5)?.0)
        };
        let s = rounded_scene(0.5);
        let (worst, outside, largest) =
            worst_against_reference(&s, &s, 100, rounded, Some(&PIXELS));
        eprintln!("correct: worst |Δp|/bound {worst:.3}, largest bound {largest:.2e}");
        assert_eq!(outside, 0, "{worst}");
        let twin = rounded_scene(0.49);
        let (worst, outside, _) = worst_against_reference(&twin, &s, 100, rounded, Some(&PIXELS));
        eprintln!("roundness 0.49: worst |Δp|/bound {worst:.3}, {outside} of 8 px outside");
        assert!(outside > 0, "{worst}");
    }
}
