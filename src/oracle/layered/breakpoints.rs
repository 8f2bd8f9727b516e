//! Where the oracle's integrands kink or jump: the film positions and times at which a layer's
//! edge or checker line meets an aperture extreme in lens space (`papers/layered-oracle.md` §4).

use super::layer::layer_edges;
use super::{IN_FOCUS_K, Layer, LayeredScene, Omit};
use crate::optics::FocusSurface;
use glam::DVec2;

impl LayeredScene {
    /// Film positions (pixels, along `axis`: 0 = x, 1 = y) in `(lo, hi)` where the integrand may
    /// have a kink or jump, for the layers not moving along `axis` (at time `t_s`) under a plane focus (`k` constant over the film):
    /// a layer edge or checker line `e` crosses an aperture extreme coordinate `a` in lens space at
    /// film `q = (e − k·a)·d/z`, and two layers' edges cross each other where
    /// `(e₁ − q·z₁/d)/k₁ = (e₂ − q·z₂/d)/k₂`. Splitting the quadrature there keeps it fast.
    #[must_use]
    pub(crate) fn film_breakpoints_px(&self, axis: usize, lo: f64, hi: f64, t_s: f64) -> Vec<f64> {
        let cam = &self.camera;
        if cam.focus_surface != FocusSurface::Plane {
            return Vec::new();
        }
        let d = cam.sensor_distance_m;
        let s1 = cam.focus_distance_m;
        let (w, extent) = if axis == 0 {
            (f64::from(cam.resolution_px[0]), cam.sensor_width_m)
        } else {
            (f64::from(cam.resolution_px[1]), cam.sensor_height_m())
        };
        // Film metres for pixel coordinate bounds, then back.
        let to_px = |q: f64| {
            if axis == 0 {
                (q / extent + 0.5) * w
            } else {
                (0.5 - q / extent) * w
            }
        };
        let q_lo = if axis == 0 {
            (lo / w - 0.5) * extent
        } else {
            (0.5 - hi / w) * extent
        };
        let q_hi = if axis == 0 {
            (hi / w - 0.5) * extent
        } else {
            (0.5 - lo / w) * extent
        };
        let ap = cam.aperture_coords_m(axis);
        let mut out = Vec::new();
        // Layers moving along `axis` smear their kinks over the exposure: no fixed breakpoints.
        let statics: Vec<Layer> = self
            .layers
            .iter()
            .filter(|l| l.velocity_m_per_s[axis] == 0.0)
            .map(|l| l.at_time(t_s))
            .collect();
        for l in &statics {
            let z = l.depth_m;
            let k = 1.0 - z / s1;
            // e − k·a ∈ [q_lo, q_hi]·z/d  selects the edges that matter.
            let reach = k.abs() * ap.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
            let (e_lo, e_hi) = (q_lo * z / d - reach, q_hi * z / d + reach);
            for e in layer_edges(l, axis, e_lo, e_hi) {
                for a in &ap {
                    out.push(to_px((e - k * a) * d / z));
                }
                out.push(to_px(e * d / z));
            }
        }
        for (i, a) in statics.iter().enumerate() {
            for b in &statics[i + 1..] {
                let (ka, kb) = (1.0 - a.depth_m / s1, 1.0 - b.depth_m / s1);
                if ka.abs() < IN_FOCUS_K || kb.abs() < IN_FOCUS_K {
                    continue;
                }
                let denom = b.depth_m / (d * kb) - a.depth_m / (d * ka);
                if denom == 0.0 {
                    continue;
                }
                for ea in a.rect_m.edges(axis) {
                    for eb in b.rect_m.edges(axis) {
                        out.push(to_px((eb / kb - ea / ka) / denom));
                    }
                }
            }
        }
        out.retain(|x| *x > lo && *x < hi && x.is_finite());
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// Every film `x` (pixels, in `(lo, hi)`) at film row `py` where the aperture areas of
    /// `layers` (taken as static; plane focus) change form (`papers/layered-oracle.md` §4): a
    /// vertical lens line (layer edge or checker line, moving linearly in `x`) meets a critical
    /// lens `x` (an outline corner or extreme, or where a horizontal lens line meets the outline),
    /// or two layers' vertical lens lines meet. Between these, for a polygonal aperture, every
    /// outcome area is a quadratic in `x`; for other outlines a smooth function. `omit` drops an
    /// event class (tests only).
    #[must_use]
    pub(crate) fn film_x_events_px(
        &self,
        layers: &[Layer],
        py: f64,
        [lo, hi]: [f64; 2],
        omit: Omit,
    ) -> Vec<f64> {
        let cam = &self.camera;
        let (d, s1) = (cam.sensor_distance_m, cam.focus_distance_m);
        let (w, extent) = (f64::from(cam.resolution_px[0]), cam.sensor_width_m);
        let to_px = |q: f64| (q / extent + 0.5) * w;
        let (q_lo, q_hi) = ((lo / w - 0.5) * extent, (hi / w - 0.5) * extent);
        let qy = cam.film_point_m(0.0, py).y;
        let bounds = cam.aperture_bounds_m();
        let mut crit = cam.aperture_coords_m(0);
        if !omit.crossings {
            for l in layers {
                let (z, k) = (l.depth_m, 1.0 - l.depth_m / s1);
                if k.abs() < IN_FOCUS_K {
                    continue;
                }
                // World y lines whose lens image (e − qy·z/d)/k lies within the aperture's y range.
                let (ea, eb) = (qy * z / d + k * bounds.min.y, qy * z / d + k * bounds.max.y);
                for e in layer_edges(l, 1, ea.min(eb), ea.max(eb)) {
                    crit.extend(cam.aperture_crossings_at_y_m((e - qy * z / d) / k));
                }
            }
        }
        let reach = bounds.min.x.abs().max(bounds.max.x.abs());
        let mut out = Vec::new();
        let mut lines: Vec<(f64, f64, Vec<f64>)> = Vec::with_capacity(layers.len());
        for l in layers {
            let (z, k) = (l.depth_m, 1.0 - l.depth_m / s1);
            let r = k.abs() * reach;
            let es = layer_edges(l, 0, q_lo * z / d - r, q_hi * z / d + r);
            for &e in &es {
                out.extend(crit.iter().map(|c| to_px((e - k * c) * d / z)));
                out.push(to_px(e * d / z));
            }
            if k.abs() >= IN_FOCUS_K {
                lines.push((z, k, es));
            }
        }
        if !omit.pairs {
            for (i, (za, ka, la)) in lines.iter().enumerate() {
                for (zb, kb, lb) in &lines[i + 1..] {
                    let denom = zb / (d * kb) - za / (d * ka);
                    if denom == 0.0 {
                        continue;
                    }
                    for ea in la {
                        out.extend(lb.iter().map(|eb| to_px((eb / kb - ea / ka) / denom)));
                    }
                }
            }
        }
        out.retain(|x| *x > lo && *x < hi && x.is_finite());
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// Times in `(t0, t1)` where, at film point `(px, py)`, a moving layer's edge or checker line
    /// crosses an aperture extreme coordinate in lens space (kinks of the time integrand).
    #[must_use]
    pub(crate) fn time_breakpoints_s(&self, px: f64, py: f64, t0: f64, t1: f64) -> Vec<f64> {
        let cam = &self.camera;
        let q = cam.film_point_m(px, py);
        let s1 = cam.focal_depth_m(q);
        let d = cam.sensor_distance_m;
        let mut out = Vec::new();
        for l in self
            .layers
            .iter()
            .filter(|l| l.velocity_m_per_s != DVec2::ZERO)
        {
            let z = l.depth_m;
            let k = 1.0 - z / s1;
            for axis in 0..2 {
                let v = l.velocity_m_per_s[axis];
                if v == 0.0 {
                    continue;
                }
                let m = q[axis] * z / d;
                let ap = cam.aperture_coords_m(axis);
                let reach = k.abs() * ap.iter().fold(0.0_f64, |acc, a| acc.max(a.abs()));
                // Edge at time t is e0 + v·t; it matters when within `reach` of m.
                let (sa, sb) = (m - reach - v * t0, m + reach - v * t0);
                let (sc, sd) = (m - reach - v * t1, m + reach - v * t1);
                let e_lo = sa.min(sb).min(sc).min(sd);
                let e_hi = sa.max(sb).max(sc).max(sd);
                for e0 in layer_edges(l, axis, e_lo, e_hi) {
                    for a in ap.iter().chain(std::iter::once(&0.0)) {
                        out.push((k * a + m - e0) / v);
                    }
                }
            }
        }
        out.retain(|t| *t > t0 && *t < t1 && t.is_finite());
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{scene, uniform};
    use super::Omit;
    use crate::optics::FocusSurface;
    use glam::DVec2;

    /// Film px of camera x `e` (metres) at depth `z` seen from lens x `a` (k = 1 − z/2, d = 5 cm,
    /// 32 mm over 8 px): `(e − k·a)·d/z` metres on the film.
    fn film_px(e: f64, z: f64, a: f64) -> f64 {
        let q = (e - (1.0 - z / 2.0) * a) * 0.05 / z;
        (q / 0.032 + 0.5) * 8.0
    }

    fn assert_close(got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn film_breakpoints_are_where_an_edge_meets_an_aperture_extreme() {
        let s = scene(vec![uniform(1.0, [0.1, -1.0], [1.0, 1.0], 2.0)]);
        let h = super::super::fixture::H;
        let want = [
            film_px(0.1, 1.0, h),
            film_px(0.1, 1.0, 0.0),
            film_px(0.1, 1.0, -h),
        ];
        assert_close(&s.film_breakpoints_px(0, 0.0, 8.0, 0.0), &want);
        assert_eq!(want, [5.1875, 5.25, 5.3125]);
        assert!(s.film_breakpoints_px(1, 0.0, 4.0, 0.0).is_empty());
        let mut sphere = s.clone();
        sphere.camera.focus_surface = FocusSurface::Sphere;
        assert!(sphere.film_breakpoints_px(0, 0.0, 8.0, 0.0).is_empty());
        // A layer moving along x has no fixed breakpoints in x.
        let mut moving = s;
        moving.layers[0].velocity_m_per_s.x = 1.0;
        assert!(moving.film_breakpoints_px(0, 0.0, 8.0, 0.0).is_empty());
    }

    #[test]
    fn two_layers_add_the_film_points_where_their_lens_lines_meet() {
        // Lens lines (e − q·z/d)/k: 2·e_a − 40·q at 1 m, 80·q − e_b at 4 m; they meet at
        // q = (2·e_a + e_b)/120: (0.1, −0.08) → 1 mm (4.25 px), (0.1, 1) → 10 mm (6.5 px).
        let s = scene(vec![
            uniform(1.0, [0.1, -1.0], [1.0, 1.0], 2.0),
            uniform(4.0, [-0.08, -1.0], [1.0, 1.0], 3.0),
        ]);
        let got = s.film_breakpoints_px(0, 0.0, 8.0, 0.0);
        for want in [4.25, 6.5] {
            assert!(
                got.iter().any(|g| (g - want).abs() < 1e-9),
                "{want} not in {got:?}"
            );
        }
        let all = s.film_x_events_px(&s.layers, 2.0, [0.0, 8.0], Omit::default());
        let no_pairs = Omit {
            pairs: true,
            ..Omit::default()
        };
        let fewer = s.film_x_events_px(&s.layers, 2.0, [0.0, 8.0], no_pairs);
        assert!(all.iter().any(|g| (g - 4.25).abs() < 1e-9), "{all:?}");
        assert!(!fewer.iter().any(|g| (g - 4.25).abs() < 1e-9), "{fewer:?}");
    }

    #[test]
    fn film_x_events_of_one_layer_are_its_film_breakpoints() {
        let s = scene(vec![uniform(1.0, [0.1, -1.0], [1.0, 1.0], 2.0)]);
        let all = Omit {
            crossings: true,
            pairs: true,
        };
        let events = s.film_x_events_px(&s.layers, 2.0, [0.0, 8.0], all);
        assert_close(&events, &s.film_breakpoints_px(0, 0.0, 8.0, 0.0));
    }

    #[test]
    fn time_breakpoints_are_when_a_moving_edge_meets_an_aperture_extreme() {
        // At the film centre (m = 0) the edge at 0.1 m moving at −1 m/s meets lens x = a
        // (k·a = ±5 mm) at t = 0.1 − k·a.
        let mut s = scene(vec![uniform(1.0, [0.1, -1.0], [1.0, 1.0], 2.0)]);
        s.layers[0].velocity_m_per_s = DVec2::new(-1.0, 0.0);
        assert_close(
            &s.time_breakpoints_s(4.0, 2.0, 0.0, 0.2),
            &[0.095, 0.1, 0.105],
        );
        s.layers[0].velocity_m_per_s = DVec2::ZERO;
        assert!(s.time_breakpoints_s(4.0, 2.0, 0.0, 0.2).is_empty());
    }
}
