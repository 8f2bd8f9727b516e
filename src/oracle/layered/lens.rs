//! The exact lens-space outcome areas at one film point and instant: each layer's lens-space
//! preimage, minus the nearer layers, split by checker cell, measured on the aperture.

use super::{ABSENT, IN_FOCUS_K, Layer, LayerEmission, LayeredCamera, LayeredScene, Outcomes};
use crate::geometry::{Rect, subtract_rect_into};
use glam::DVec2;

impl LayeredScene {
    /// Aperture-averaged radiance `E_L[L]`, RGB, at film position `(px, py)` pixels and time `t_s`:
    /// the exact outcome areas weighted by their colours.
    #[must_use]
    #[cfg(test)]
    pub(crate) fn lens_mean(&self, px: f64, py: f64, t_s: f64) -> [f64; 3] {
        let o = self.outcomes();
        let local: Vec<u32> = (0..o.colours.len() as u32).collect();
        let mut areas = vec![0.0; o.colours.len()];
        let mut s = Scratch::default();
        self.lens_outcome_areas(px, py, t_s, &o, &local, &mut areas, &mut s);
        let mut m = [0.0; 3];
        for (a, c) in areas.iter().zip(&o.colours) {
            for ch in 0..3 {
                m[ch] += a * c[ch];
            }
        }
        m
    }

    /// Add to `acc[local[id]]` the fraction of the aperture whose rays through film position
    /// `(px, py)` at time `t_s` return outcome `id` (exact areas, no sampling). Outcomes whose
    /// `local` entry is [`ABSENT`] but receive area are summed in `s.missed` (a footprint error).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn lens_outcome_areas(
        &self,
        px: f64,
        py: f64,
        t_s: f64,
        o: &Outcomes,
        local: &[u32],
        acc: &mut [f64],
        s: &mut Scratch,
    ) {
        let cam = &self.camera;
        let q = cam.film_point_m(px, py);
        let s1 = cam.focal_depth_m(q);
        let bounds = cam.aperture_bounds_m();
        let ap_area = cam.aperture_area_m2();
        let inv = 1.0 / ap_area;
        let mut covered_area = 0.0;
        s.covered.clear();
        let mut add = |id: usize, area: f64, missed: &mut f64| {
            if area <= 0.0 {
                return;
            }
            match local[id] {
                ABSENT => *missed += area * inv,
                j => acc[j as usize] += area * inv,
            }
        };
        for (li, layer) in self.layers.iter().enumerate() {
            let k = 1.0 - layer.depth_m / s1;
            let m = q * (layer.depth_m / cam.sensor_distance_m);
            let Some(lens_rect) = lens_space_rect(&layer.rect_at(t_s), m, k, &bounds) else {
                continue;
            };
            // Visible part: the lens rectangle minus everything nearer, as disjoint rectangles.
            s.pieces.clear();
            s.pieces.push(lens_rect);
            for c in &s.covered {
                s.next.clear();
                for p in &s.pieces {
                    subtract_rect_into(p, c, &mut s.next);
                }
                std::mem::swap(&mut s.pieces, &mut s.next);
                if s.pieces.is_empty() {
                    break;
                }
            }
            let ids = o.layer_ids[li];
            for p in &s.pieces {
                covered_area += piece_areas(cam, layer, p, m, k, t_s, |which, area| {
                    add(ids[which], area, &mut s.missed);
                });
            }
            s.covered.extend_from_slice(&s.pieces);
        }
        // The background takes the rest; a residue at rounding level is not a sample outcome.
        let rest = ap_area - covered_area;
        if rest > 1e-12 * ap_area {
            add(o.background, rest, &mut s.missed);
        }
    }
}

/// Reusable buffers for [`LayeredScene::lens_outcome_areas`].
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    covered: Vec<Rect>,
    pieces: Vec<Rect>,
    next: Vec<Rect>,
    /// Aperture fraction that landed on outcomes the caller did not carry (should stay 0).
    pub(crate) missed: f64,
}

/// The lens-space preimage `(R − m)/k` of camera rectangle `r`, clipped to `bounds`; `None` if empty.
fn lens_space_rect(r: &Rect, m: DVec2, k: f64, bounds: &Rect) -> Option<Rect> {
    let lens = if k.abs() < IN_FOCUS_K {
        // In focus: every lens point hits the same point m.
        if r.contains(m) { *bounds } else { return None }
    } else {
        Rect::from_corners((r.min - m) / k, (r.max - m) / k)
    };
    let c = lens.intersect(bounds);
    (!c.is_empty()).then_some(c)
}

/// Report the aperture areas of one visible lens-space piece of `layer` by colour (0 = `color0` or
/// the uniform colour, 1 = `color1`) through `add`; returns the piece's total area in the aperture.
#[allow(clippy::too_many_arguments)]
fn piece_areas(
    cam: &LayeredCamera,
    layer: &Layer,
    p: &Rect,
    m: DVec2,
    k: f64,
    t_s: f64,
    mut add: impl FnMut(usize, f64),
) -> f64 {
    match &layer.emission {
        LayerEmission::Uniform(_) => {
            let a = cam.aperture_area_in_rect_m2(p);
            add(0, a);
            a
        }
        LayerEmission::Checkerboard { size_m, parity, .. } => {
            if k.abs() < IN_FOCUS_K {
                let a = cam.aperture_area_in_rect_m2(p);
                let rel = (m - layer.centre_at(t_s)) / *size_m;
                let cell = rel.x.floor() as i64 + rel.y.floor() as i64 + parity;
                add(usize::from(cell.rem_euclid(2) != 0), a);
                return a;
            }
            // Lens-space grid: origin (c − m)/k, spacing s/|k|. Flipping both axes (k < 0) maps cell
            // (a, b) to (−a−1, −b−1), which keeps the parity of a + b.
            let origin = (layer.centre_at(t_s) - m) / k;
            let step = size_m / k.abs();
            let ia0 = ((p.min.x - origin.x) / step).floor() as i64;
            let ia1 = ((p.max.x - origin.x) / step).floor() as i64;
            let ib0 = ((p.min.y - origin.y) / step).floor() as i64;
            let ib1 = ((p.max.y - origin.y) / step).floor() as i64;
            let mut total = 0.0;
            for a in ia0..=ia1 {
                for b in ib0..=ib1 {
                    let cell = Rect::new(
                        DVec2::new(origin.x + a as f64 * step, origin.y + b as f64 * step),
                        DVec2::new(
                            origin.x + (a + 1) as f64 * step,
                            origin.y + (b + 1) as f64 * step,
                        ),
                    )
                    .intersect(p);
                    if cell.is_empty() {
                        continue;
                    }
                    let area = cam.aperture_area_in_rect_m2(&cell);
                    add(usize::from((a + b + parity).rem_euclid(2) != 0), area);
                    total += area;
                }
            }
            total
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{H, camera, checker, scene, uniform};
    use super::{ABSENT, Scratch, lens_space_rect, piece_areas};
    use crate::geometry::Rect;
    use glam::DVec2;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    fn rect(min: [f64; 2], max: [f64; 2]) -> Rect {
        Rect::new(DVec2::from(min), DVec2::from(max))
    }

    #[test]
    fn lens_space_rect_is_the_scaled_preimage_flipped_behind_focus_and_clipped() {
        let bounds = rect([-H, -H], [H, H]);
        let small = rect([-0.001, -0.001], [0.001, 0.001]);
        let front = lens_space_rect(&small, DVec2::ZERO, 0.5, &bounds).unwrap();
        assert_eq!(front, rect([-0.002, -0.002], [0.002, 0.002]));
        let corner = rect([0.0, 0.0], [0.001, 0.001]);
        let behind = lens_space_rect(&corner, DVec2::ZERO, -0.5, &bounds).unwrap();
        assert_eq!(
            (behind.min, behind.max),
            (DVec2::splat(-0.002), DVec2::ZERO)
        );
        let shifted = lens_space_rect(&small, DVec2::splat(0.001), 0.5, &bounds).unwrap();
        assert_eq!(shifted, rect([-0.004, -0.004], [0.0, 0.0]));
        assert_eq!(
            lens_space_rect(&rect([-1.0, -1.0], [1.0, 1.0]), DVec2::ZERO, 0.5, &bounds),
            Some(bounds)
        );
        assert_eq!(
            lens_space_rect(&rect([1.0, 1.0], [2.0, 2.0]), DVec2::ZERO, 0.5, &bounds),
            None
        );
    }

    #[test]
    fn an_in_focus_layer_takes_the_whole_aperture_or_none_of_it() {
        let bounds = rect([-H, -H], [H, H]);
        let r = rect([0.0, 0.0], [1.0, 1.0]);
        assert_eq!(
            lens_space_rect(&r, DVec2::splat(0.5), 1e-14, &bounds),
            Some(bounds)
        );
        assert_eq!(
            lens_space_rect(&r, DVec2::splat(-0.5), 1e-14, &bounds),
            None
        );
    }

    #[test]
    fn uniform_piece_area_is_the_aperture_area_in_the_piece() {
        let cam = camera();
        let l = uniform(1.0, [-1.0, -1.0], [1.0, 1.0], 3.0);
        let mut got = Vec::new();
        let p = rect([0.0, 0.0], [2.0 * H, 2.0 * H]);
        let total = piece_areas(&cam, &l, &p, DVec2::ZERO, 0.5, 0.0, |i, a| got.push((i, a)));
        assert!(close(total, H * H));
        assert_eq!(got, vec![(0, total)]);
    }

    /// Areas per colour of a checker (cells 2H, centre (0, H/2)) on the lens piece `[0, H] × [−H, H]`.
    fn checker_split(k: f64, m: DVec2) -> [f64; 2] {
        let l = checker(1.0, [-1.0, -1.0 + 0.5 * H], [1.0, 1.0 + 0.5 * H], 2.0 * H);
        let p = rect([0.0, -H], [H, H]);
        let mut by = [0.0; 2];
        let total = piece_areas(&camera(), &l, &p, m, k, 0.0, |i, a| by[i] += a);
        assert!(close(total, 2.0 * H * H));
        by
    }

    #[test]
    fn checker_pieces_split_by_cell_parity_with_the_grid_flipped_behind_focus() {
        let h2 = H * H;
        // In front (k = 1): lens y < H/2 is cell (0, −1), odd.
        let [c0, c1] = checker_split(1.0, DVec2::ZERO);
        assert!(close(c0, 0.5 * h2) && close(c1, 1.5 * h2), "{c0} {c1}");
        // Behind (k = −1): the lens point L hits −L, so the split mirrors.
        let [c0, c1] = checker_split(-1.0, DVec2::ZERO);
        assert!(close(c0, 1.5 * h2) && close(c1, 0.5 * h2), "{c0} {c1}");
        // In focus: the whole piece sees the cell of m, here (0, 0), even.
        let [c0, c1] = checker_split(0.0, DVec2::new(0.5 * H, H));
        assert!(close(c0, 2.0 * h2) && c1 == 0.0, "{c0} {c1}");
    }

    #[test]
    fn outcome_areas_split_the_aperture_between_a_half_plane_layer_and_the_background() {
        // At the film centre a layer at 1 m (k = ½) covering x ≥ 0 takes the right half of the lens.
        let s = scene(vec![uniform(1.0, [0.0, -1.0], [1.0, 1.0], 2.0)]);
        let m = s.lens_mean(4.0, 2.0, 0.0);
        assert!(m.iter().all(|v| close(*v, 0.5 * 2.0 + 0.5 * 0.25)), "{m:?}");
        let o = s.outcomes();
        let mut acc = [0.0];
        let mut sc = Scratch::default();
        s.lens_outcome_areas(4.0, 2.0, 0.0, &o, &[ABSENT, 0], &mut acc, &mut sc);
        assert!(
            close(acc[0], 0.5) && close(sc.missed, 0.5),
            "{acc:?} {}",
            sc.missed
        );
    }

    #[test]
    fn a_nearer_layer_that_covers_the_lens_hides_everything_behind_it() {
        let s = scene(vec![
            uniform(0.5, [-1.0, -1.0], [1.0, 1.0], 3.0),
            uniform(1.0, [0.0, -1.0], [1.0, 1.0], 2.0),
        ]);
        let m = s.lens_mean(4.0, 2.0, 0.0);
        assert!(m.iter().all(|v| close(*v, 3.0)), "{m:?}");
    }
}
