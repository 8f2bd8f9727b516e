//! One fronto-parallel layer: its rectangle, motion and emission, and the outcome ids, edges and
//! lines a camera-space box of it holds.

use crate::geometry::Rect;
use glam::DVec2;

/// Emission of a layer, radiance per RGB channel (W·sr⁻¹·m⁻² per channel unit).
#[derive(Debug, Clone, PartialEq)]
pub enum LayerEmission {
    /// Constant radiance.
    Uniform([f64; 3]),
    /// A checkerboard of square cells of side `size_m`, aligned to the camera axes with a corner at
    /// the layer centre. Camera-grid cell `(a, b)` (cell `[cx + a·s, cx + (a+1)·s] × …`) shows `color0`
    /// when `a + b + parity` is even; `parity` folds in the directions of the scene's `u`, `v`.
    Checkerboard {
        /// Radiance of even cells.
        color0: [f64; 3],
        /// Radiance of odd cells.
        color1: [f64; 3],
        /// Cell side, metres.
        size_m: f64,
        /// 0 or 1: folds the scene's `u`, `v` directions into the cell parity.
        parity: i64,
    },
}

impl LayerEmission {
    pub(super) fn max_radiance(&self) -> f64 {
        self.max_radiance_rgb().into_iter().fold(0.0, f64::max)
    }

    pub(super) fn max_radiance_rgb(&self) -> [f64; 3] {
        let m = |a: &[f64; 3], b: &[f64; 3]| std::array::from_fn(|c| a[c].abs().max(b[c].abs()));
        match self {
            LayerEmission::Uniform(c) => m(c, c),
            LayerEmission::Checkerboard { color0, color1, .. } => m(color0, color1),
        }
    }
}

/// One fronto-parallel rectangle at a fixed depth, moving parallel to the sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Axial depth `z`, metres, `> 0`.
    pub depth_m: f64,
    /// Rectangle in camera `(x, y)` at time 0, metres.
    pub rect_m: Rect,
    /// Emission.
    pub emission: LayerEmission,
    /// In-plane velocity, camera `(x, y)`, metres per second.
    pub velocity_m_per_s: DVec2,
    /// Index of the scene object it came from (for messages).
    pub(crate) object_index: usize,
}

impl Layer {
    /// The layer moved to its position at `t_s` (then static).
    #[must_use]
    pub fn at_time(&self, t_s: f64) -> Layer {
        Layer {
            rect_m: self.rect_at(t_s),
            velocity_m_per_s: DVec2::ZERO,
            ..self.clone()
        }
    }

    pub(super) fn rect_at(&self, t_s: f64) -> Rect {
        self.rect_m.translated(self.velocity_m_per_s * t_s)
    }
    pub(super) fn centre_at(&self, t_s: f64) -> DVec2 {
        self.rect_m.center() + self.velocity_m_per_s * t_s
    }
    /// Radiance at camera point `p` at time `t_s` (assumes `p` is on the layer).
    #[must_use]
    pub fn radiance_at(&self, p: DVec2, t_s: f64) -> [f64; 3] {
        match &self.emission {
            LayerEmission::Uniform(c) => *c,
            LayerEmission::Checkerboard {
                color0,
                color1,
                size_m,
                parity,
            } => {
                let rel = (p - self.centre_at(t_s)) / *size_m;
                let a = rel.x.floor() as i64;
                let b = rel.y.floor() as i64;
                if (a + b + parity).rem_euclid(2) == 0 {
                    *color0
                } else {
                    *color1
                }
            }
        }
    }
}

/// `inner ⊆ outer` (closed).
pub(super) fn contains_rect(outer: &Rect, inner: &Rect) -> bool {
    inner.min.x >= outer.min.x
        && inner.max.x <= outer.max.x
        && inner.min.y >= outer.min.y
        && inner.max.y <= outer.max.y
}

/// The outcome ids a box (in the layer's t = 0 frame) overlaps with positive area: none if it misses
/// the layer, one colour if inside one checker cell, both otherwise.
pub(super) fn layer_cells(layer: &Layer, fp: &Rect, ids: [usize; 2]) -> [Option<usize>; 2] {
    let r = layer.rect_m.intersect(fp);
    if !(r.max.x > r.min.x && r.max.y > r.min.y) {
        return [None, None];
    }
    match &layer.emission {
        LayerEmission::Uniform(_) => [Some(ids[0]), None],
        LayerEmission::Checkerboard { size_m, parity, .. } => {
            let c = layer.rect_m.center();
            let cell = |lo: f64, hi: f64, c: f64| {
                (
                    ((lo - c) / size_m).floor() as i64,
                    ((hi - c) / size_m).ceil() as i64 - 1,
                )
            };
            let (a0, a1) = cell(r.min.x, r.max.x, c.x);
            let (b0, b1) = cell(r.min.y, r.max.y, c.y);
            if a0 >= a1 && b0 >= b1 {
                let i = usize::from((a0 + b0 + parity).rem_euclid(2) != 0);
                [Some(ids[i]), None]
            } else {
                [Some(ids[0]), Some(ids[1])]
            }
        }
    }
}

/// Number of the layer's edges and checker lines perpendicular to `axis` that cross the box.
pub(crate) fn layer_lines_crossing(layer: &Layer, fp: &Rect, axis: usize) -> usize {
    let other = 1 - axis;
    let r = &layer.rect_m;
    if r.max[other] < fp.min[other] || r.min[other] > fp.max[other] {
        return 0;
    }
    let (lo, hi) = (fp.min[axis], fp.max[axis]);
    let mut n = r
        .edges(axis)
        .into_iter()
        .filter(|e| *e >= lo && *e <= hi)
        .count();
    if let LayerEmission::Checkerboard { size_m, .. } = layer.emission {
        let c = r.center()[axis];
        let (from, to) = (lo.max(r.min[axis]), hi.min(r.max[axis]));
        if from <= to {
            let n0 = ((from - c) / size_m).ceil();
            let n1 = ((to - c) / size_m).floor();
            n += (n1 - n0 + 1.0).max(0.0) as usize;
        }
    }
    n
}

/// The layer's edges and checker lines along `axis` (at t = 0) within `[lo, hi]`, metres.
pub(super) fn layer_edges(l: &Layer, axis: usize, lo: f64, hi: f64) -> Vec<f64> {
    let [a, b] = l.rect_m.edges(axis);
    let mut out: Vec<f64> = [a, b]
        .into_iter()
        .filter(|e| *e >= lo && *e <= hi)
        .collect();
    if let LayerEmission::Checkerboard { size_m, .. } = l.emission {
        let c = 0.5 * (a + b);
        let (from, to) = (lo.max(a), hi.min(b));
        if from < to {
            let n0 = ((from - c) / size_m).ceil() as i64;
            let n1 = ((to - c) / size_m).floor() as i64;
            if n1 - n0 < 100_000 {
                out.extend((n0..=n1).map(|n| c + n as f64 * size_m));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{checker, uniform};
    use super::{contains_rect, layer_cells, layer_edges, layer_lines_crossing};
    use crate::geometry::Rect;
    use glam::DVec2;

    fn rect(min: [f64; 2], max: [f64; 2]) -> Rect {
        Rect::new(DVec2::from(min), DVec2::from(max))
    }

    #[test]
    fn checker_radiance_follows_the_cell_parity_from_the_centre() {
        let l = checker(1.0, [-1.0, -1.0], [1.0, 1.0], 0.1);
        assert_eq!(l.radiance_at(DVec2::new(0.05, 0.05), 0.0), [1.0; 3]);
        assert_eq!(l.radiance_at(DVec2::new(0.15, 0.05), 0.0), [2.0; 3]);
        assert_eq!(l.radiance_at(DVec2::new(-0.05, 0.05), 0.0), [2.0; 3]);
        assert_eq!(l.radiance_at(DVec2::new(-0.05, -0.05), 0.0), [1.0; 3]);
    }

    #[test]
    fn a_moving_layer_at_a_time_is_translated_and_static() {
        let mut l = checker(1.0, [-1.0, -1.0], [1.0, 1.0], 0.1);
        l.velocity_m_per_s = DVec2::new(2.0, 0.0);
        let at = l.at_time(0.5);
        assert_eq!(at.rect_m, rect([0.0, -1.0], [2.0, 1.0]));
        assert_eq!(at.velocity_m_per_s, DVec2::ZERO);
        // The checker moves with the layer: the cell left of the moved centre is odd.
        assert_eq!(l.radiance_at(DVec2::new(0.95, 0.05), 0.5), [2.0; 3]);
    }

    #[test]
    fn contains_rect_is_closed() {
        let outer = rect([0.0, 0.0], [1.0, 1.0]);
        assert!(contains_rect(&outer, &outer));
        assert!(contains_rect(&outer, &rect([0.2, 0.0], [0.3, 1.0])));
        assert!(!contains_rect(&outer, &rect([0.2, 0.0], [0.3, 1.1])));
    }

    #[test]
    fn layer_cells_name_the_checker_colours_a_box_overlaps_with_positive_area() {
        let l = checker(1.0, [-1.0, -1.0], [1.0, 1.0], 0.1);
        let ids = [5, 7];
        assert_eq!(
            layer_cells(&l, &rect([2.0, 2.0], [3.0, 3.0]), ids),
            [None, None]
        );
        assert_eq!(
            layer_cells(&l, &rect([1.0, 0.0], [2.0, 0.05]), ids),
            [None, None]
        );
        assert_eq!(
            layer_cells(&l, &rect([0.0, 0.0], [0.1, 0.1]), ids),
            [Some(5), None]
        );
        assert_eq!(
            layer_cells(&l, &rect([0.11, 0.01], [0.19, 0.09]), ids),
            [Some(7), None]
        );
        assert_eq!(
            layer_cells(&l, &rect([0.05, 0.01], [0.15, 0.09]), ids),
            [Some(5), Some(7)]
        );
        let u = uniform(1.0, [-1.0, -1.0], [1.0, 1.0], 3.0);
        assert_eq!(
            layer_cells(&u, &rect([-2.0, -2.0], [2.0, 2.0]), ids),
            [Some(5), None]
        );
    }

    #[test]
    fn lines_crossing_a_box_count_edges_and_checker_lines() {
        let u = uniform(1.0, [0.0, 0.0], [1.0, 1.0], 3.0);
        let b = rect([-0.5, 0.2], [0.5, 0.3]);
        assert_eq!(layer_lines_crossing(&u, &b, 0), 1);
        assert_eq!(layer_lines_crossing(&u, &b, 1), 0);
        assert_eq!(
            layer_lines_crossing(&u, &rect([-0.5, 2.0], [0.5, 3.0]), 0),
            0
        );
        let c = checker(1.0, [-1.0, -1.0], [1.0, 1.0], 0.5);
        assert_eq!(
            layer_lines_crossing(&c, &rect([-0.6, 0.0], [0.6, 0.1]), 0),
            3
        );
    }

    #[test]
    fn edges_list_the_rectangle_sides_then_the_checker_lines_in_range() {
        let c = checker(1.0, [-1.0, -1.0], [1.0, 1.0], 0.5);
        assert_eq!(
            layer_edges(&c, 0, -0.6, 2.0),
            vec![1.0, -0.5, 0.0, 0.5, 1.0]
        );
        let u = uniform(1.0, [0.0, 0.0], [1.0, 1.0], 3.0);
        assert_eq!(layer_edges(&u, 1, -1.0, 0.5), vec![0.0]);
    }
}
