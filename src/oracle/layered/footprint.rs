//! What a pixel's samples can reach: bounding boxes of the hit points at each layer's depth over a
//! film box and a time interval (nothing is integrated).

use super::layer::{contains_rect, layer_cells, layer_lines_crossing};
use super::{Layer, LayeredScene, Outcomes};
use crate::geometry::Rect;
use glam::DVec2;

impl LayeredScene {
    /// The layers (indices) whose rectangles rays from pixel `(x, y)` can hit during the row's
    /// exposure (bounding boxes, as [`LayeredScene::pixel_footprint`]; none behind a layer that
    /// covers the whole footprint).
    #[must_use]
    pub(crate) fn reachable_layers(&self, x: u32, y: u32) -> Vec<usize> {
        let (x0, y0) = (f64::from(x), f64::from(y));
        let (t0, t1) = self.row_exposure_s(y);
        self.reachable_layers_in([x0, x0 + 1.0], [y0, y0 + 1.0], [t0, t1])
    }

    /// [`LayeredScene::reachable_layers`] of film box `px × py` (pixels) during `t_s`.
    #[must_use]
    pub(crate) fn reachable_layers_in(
        &self,
        px: [f64; 2],
        py: [f64; 2],
        t_s: [f64; 2],
    ) -> Vec<usize> {
        let reach = FilmBox::new(self, px, py, t_s);
        let mut out = Vec::new();
        for (li, layer) in self.layers.iter().enumerate() {
            let (b, _) = reach.hit_box(layer);
            let r = layer.rect_m.intersect(&b);
            if r.max.x > r.min.x && r.max.y > r.min.y {
                out.push(li);
            }
            if contains_rect(&layer.rect_m, &b) {
                break;
            }
        }
        out
    }

    /// What a pixel's samples can return: the outcomes reachable by rays from the pixel box
    /// through the aperture during the exposure, found from bounding boxes of the hit points at
    /// each layer's depth (nothing is integrated). `dilation_rad` widens every ray by that angle
    /// (`reach_dilated`, `edge_sensitivity_per_rad`): the renderer's geometric precision.
    #[must_use]
    pub(crate) fn pixel_footprint(
        &self,
        x: u32,
        y: u32,
        o: &Outcomes,
        dilation_rad: f64,
    ) -> Footprint {
        let (x0, y0) = (f64::from(x), f64::from(y));
        let (t0, t1) = self.row_exposure_s(y);
        self.box_footprint([x0, x0 + 1.0], [y0, y0 + 1.0], [t0, t1], o, dilation_rad)
    }

    /// [`LayeredScene::pixel_footprint`] of film box `px × py` (pixels) during `t_s`; the edge
    /// sensitivity takes the film density of a unit-width box.
    #[must_use]
    pub(crate) fn box_footprint(
        &self,
        px: [f64; 2],
        py: [f64; 2],
        t_s: [f64; 2],
        o: &Outcomes,
        dilation_rad: f64,
    ) -> Footprint {
        let reach = FilmBox::new(self, px, py, t_s);
        let cam = &self.camera;
        let d = cam.sensor_distance_m;
        let pitch_m = cam.sensor().pixel_pitch_m();
        let ap = cam.aperture_bounds_m();
        let ap_area = cam.aperture_area_m2();
        let mut fp = Footprint::default();
        let (mut covered, mut covered_dilated) = (false, false);
        for (li, layer) in self.layers.iter().enumerate() {
            if covered_dilated {
                break;
            }
            let z = layer.depth_m;
            let (exact, (k_lo, k_hi)) = reach.hit_box(layer);
            let dilated = exact.expanded(dilation_rad * z);
            let ids = o.layer_ids[li];
            if !covered {
                let seen = layer_cells(layer, &exact, ids);
                fp.reach.extend(seen.iter().flatten());
                covered = contains_rect(&layer.rect_m, &exact);
            }
            let seen = layer_cells(layer, &dilated, ids);
            fp.reach_dilated.extend(seen.iter().flatten());
            if seen.iter().any(Option::is_some) {
                // Ray-direction error ε moves a hit at depth z by ε·z; a band of that half-width about
                // a line holds at most 2·ε·z·ρ of the samples, ρ the density of the hit coordinate,
                // at most 1/(pixel footprint) and 1/(aperture spread) (papers/layered-oracle.md §6).
                let k_min = if k_lo <= 0.0 && k_hi >= 0.0 {
                    0.0
                } else {
                    k_lo.abs().min(k_hi.abs())
                };
                for axis in 0..2 {
                    let across = ap.max[1 - axis] - ap.min[1 - axis];
                    let mut rho = d / (pitch_m * z);
                    if k_min > 0.0 {
                        rho = rho.min(across / (ap_area * k_min));
                    }
                    let lines = layer_lines_crossing(layer, &dilated, axis);
                    fp.edge_sensitivity_per_rad += 2.0 * z * rho * lines as f64;
                }
            }
            covered_dilated = contains_rect(&layer.rect_m, &dilated);
        }
        if !covered {
            fp.reach.push(o.background);
        }
        if !covered_dilated {
            fp.reach_dilated.push(o.background);
        }
        for v in [&mut fp.reach, &mut fp.reach_dilated] {
            v.sort_unstable();
            v.dedup();
        }
        fp
    }

    /// The one outcome every ray from film box `px × py` (pixels; a degenerate interval is a line
    /// or a point) during `t_s` returns, if there is only one: then the integrand over that box is
    /// that outcome exactly. Conservative: `None` may also mean "could not tell".
    #[must_use]
    pub(crate) fn single_outcome(
        &self,
        px: [f64; 2],
        py: [f64; 2],
        t_s: [f64; 2],
        o: &Outcomes,
    ) -> Option<usize> {
        let reach = FilmBox::new(self, px, py, t_s);
        let mut found: Option<usize> = None;
        let mut note = |id: usize| match found {
            None => {
                found = Some(id);
                true
            }
            Some(f) => f == id,
        };
        for (li, layer) in self.layers.iter().enumerate() {
            let (b, _) = reach.hit_box(layer);
            for id in layer_cells(layer, &b, o.layer_ids[li])
                .into_iter()
                .flatten()
            {
                if !note(id) {
                    return None;
                }
            }
            if contains_rect(&layer.rect_m, &b) {
                return found;
            }
        }
        if note(o.background) { found } else { None }
    }
}

/// A film box (pixels) and a time interval, prepared for bounding the hit points at each depth.
struct FilmBox<'a> {
    scene: &'a LayeredScene,
    film_m: Rect,
    focal_near: f64,
    focal_far: f64,
    aperture: Rect,
    t_s: [f64; 2],
}

impl<'a> FilmBox<'a> {
    fn new(scene: &'a LayeredScene, px: [f64; 2], py: [f64; 2], t_s: [f64; 2]) -> Self {
        let cam = &scene.camera;
        let film_m = Rect::from_corners(
            cam.film_point_m(px[0], py[0]),
            cam.film_point_m(px[1], py[1]),
        );
        // Focal depth over the box: extreme at the extreme distances from the axis.
        let nearest = DVec2::new(
            0.0_f64.clamp(film_m.min.x, film_m.max.x),
            0.0_f64.clamp(film_m.min.y, film_m.max.y),
        );
        let farthest = film_m
            .corners()
            .into_iter()
            .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
            .unwrap_or(film_m.min);
        Self {
            scene,
            film_m,
            focal_near: cam.focal_depth_m(nearest),
            focal_far: cam.focal_depth_m(farthest),
            aperture: cam.aperture_bounds_m(),
            t_s,
        }
    }

    /// Bounding box, in the layer's own t = 0 frame, of the points at its depth that the box's rays
    /// hit (with a hair of slack for rounding), and the range of `k = 1 − z/S1'`.
    fn hit_box(&self, layer: &Layer) -> (Rect, (f64, f64)) {
        let z = layer.depth_m;
        let d = self.scene.camera.sensor_distance_m;
        let (ka, kb) = (1.0 - z / self.focal_near, 1.0 - z / self.focal_far);
        let (k_lo, k_hi) = (ka.min(kb), ka.max(kb));
        let mut lo = DVec2::ZERO;
        let mut hi = DVec2::ZERO;
        for axis in 0..2 {
            let ap = &self.aperture;
            let prods = [
                k_lo * ap.min[axis],
                k_lo * ap.max[axis],
                k_hi * ap.min[axis],
                k_hi * ap.max[axis],
            ];
            let kl_lo = prods.iter().copied().fold(f64::INFINITY, f64::min);
            let kl_hi = prods.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            // In the layer's own (t = 0) frame: subtract its motion over the interval.
            let v = layer.velocity_m_per_s[axis];
            let (m0, m1) = (v * self.t_s[0], v * self.t_s[1]);
            lo[axis] = self.film_m.min[axis] * z / d + kl_lo - m0.max(m1);
            hi[axis] = self.film_m.max[axis] * z / d + kl_hi - m0.min(m1);
        }
        let hair = 1e-12 * (z + lo.abs().max_element() + hi.abs().max_element());
        (
            Rect::new(lo - DVec2::splat(hair), hi + DVec2::splat(hair)),
            (k_lo, k_hi),
        )
    }
}

trait Expand {
    fn expanded(&self, r: f64) -> Rect;
}

impl Expand for Rect {
    fn expanded(&self, r: f64) -> Rect {
        Rect::new(self.min - DVec2::splat(r), self.max + DVec2::splat(r))
    }
}

/// What one pixel's samples can return (`LayeredScene::pixel_footprint`).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Footprint {
    /// Outcome ids with positive probability possible (sorted).
    pub(crate) reach: Vec<usize>,
    /// Outcome ids reachable when rays are widened by the dilation angle (a superset, sorted).
    pub(crate) reach_dilated: Vec<usize>,
    /// Bound on the probability that a sample lands within angle `ε` of a layer edge or checker
    /// line, per radian of `ε`: the total-variation distance to a renderer whose rays are off by
    /// at most `ε` is at most `ε` times this (per radian).
    pub(crate) edge_sensitivity_per_rad: f64,
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{D, H, scene, uniform};
    use super::FilmBox;
    use glam::DVec2;

    /// A layer at 1 m (k = ½) covering camera x ≥ 0: film pixel column 4 straddles its edge,
    /// columns 6 and 1 see only the layer and only the background (4 mm pixels, d = 5 cm).
    fn half_plane() -> super::LayeredScene {
        scene(vec![uniform(1.0, [0.0, -1.0], [1.0, 1.0], 2.0)])
    }

    #[test]
    fn footprints_reach_the_outcomes_the_pixel_box_can_hit() {
        let s = half_plane();
        let o = s.outcomes();
        let (bg, layer) = (o.background, o.layer_ids[0][0]);
        assert_eq!(s.pixel_footprint(6, 1, &o, 0.0).reach, vec![layer]);
        assert_eq!(s.pixel_footprint(1, 1, &o, 0.0).reach, vec![bg]);
        let mut both = vec![bg, layer];
        both.sort_unstable();
        assert_eq!(s.pixel_footprint(4, 1, &o, 0.0).reach, both);
        // Widening rays by 0.2 rad moves hits at 1 m by 0.2 m, across the edge.
        let wide = s.pixel_footprint(6, 1, &o, 0.2);
        assert_eq!(wide.reach_dilated, both);
        assert!(wide.edge_sensitivity_per_rad > 0.0);
    }

    #[test]
    fn edge_sensitivity_is_twice_depth_times_hit_density_per_crossing_line() {
        let s = half_plane();
        let o = s.outcomes();
        assert_eq!(
            s.pixel_footprint(6, 1, &o, 0.0).edge_sensitivity_per_rad,
            0.0
        );
        // One vertical edge crosses pixel 4's box at z = 1 m; the hit density is
        // min(d/(pitch·z), aperture height/(aperture area·k)) = min(12.5, 100) per metre.
        let rho = (D / (0.004 * 1.0)).min(2.0 * H / (4.0 * H * H * 0.5));
        let got = s.pixel_footprint(4, 1, &o, 0.0).edge_sensitivity_per_rad;
        assert!((got - 2.0 * 1.0 * rho).abs() < 1e-9, "{got}");
    }

    #[test]
    fn single_outcome_agrees_with_the_footprint() {
        let s = half_plane();
        let o = s.outcomes();
        let px = |x: f64| [x, x + 1.0];
        assert_eq!(
            s.single_outcome(px(6.0), [1.0, 2.0], [0.0, 0.0], &o),
            Some(o.layer_ids[0][0])
        );
        assert_eq!(
            s.single_outcome(px(1.0), [1.0, 2.0], [0.0, 0.0], &o),
            Some(o.background)
        );
        assert_eq!(s.single_outcome(px(4.0), [1.0, 2.0], [0.0, 0.0], &o), None);
    }

    #[test]
    fn a_covering_near_layer_hides_the_layers_behind_it() {
        let mut s = half_plane();
        s.layers
            .insert(0, uniform(0.5, [-1.0, -1.0], [1.0, 1.0], 3.0));
        assert_eq!(s.reachable_layers(4, 1), vec![0]);
        s.layers[0].rect_m.min.x = 0.5;
        assert_eq!(s.reachable_layers(4, 1), vec![1]);
    }

    #[test]
    fn hit_boxes_hold_every_ray_from_the_film_box_through_the_aperture() {
        let mut s = half_plane();
        s.layers[0].velocity_m_per_s = DVec2::new(0.3, -0.2);
        let (t0, t1) = (0.0, 0.5);
        let reach = FilmBox::new(&s, [2.0, 3.5], [0.5, 1.0], [t0, t1]);
        let layer = &s.layers[0];
        let (b, (k_lo, k_hi)) = reach.hit_box(layer);
        let z = layer.depth_m;
        let k = 1.0 - z / s.camera.focus_distance_m;
        assert!(k_lo <= k && k <= k_hi);
        for (px, py) in [(2.0, 0.5), (3.5, 0.5), (2.0, 1.0), (3.5, 1.0), (2.7, 0.8)] {
            let q = s.camera.film_point_m(px, py);
            for l in [
                DVec2::new(H, H),
                DVec2::new(-H, H),
                DVec2::new(-H, -H),
                DVec2::ZERO,
            ] {
                for t in [t0, 0.2, t1] {
                    // The hit at depth z, in the layer's own t = 0 frame.
                    let x = l * k + q * z / D - layer.velocity_m_per_s * t;
                    assert!(b.contains(x), "{x:?} outside {b:?}");
                }
            }
        }
    }
}
