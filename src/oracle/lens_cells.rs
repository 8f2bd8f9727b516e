//! Exact outcome probabilities of a static pixel under a plane focus, with a proven error bound
//! (`papers/layered-oracle.md` §4, "Static pixels in closed form").
//!
//! The order of integration is swapped: at a fixed lens point `L`, the film points of the pixel
//! whose rays hit layer `i`'s rectangle `R` form the film rectangle `(R − L·k_i)·d/z_i`, and
//! occlusion is rectangle subtraction in film space. Every film `x` coordinate involved (a layer
//! edge, a checker line, a pixel side) is affine in `L_x` alone and every `y` coordinate in `L_y`
//! alone, so between the lens `x` where two of the `x` lines cross inside the pixel (and likewise in
//! `y`) the outcome's film area is bilinear in `(L_x, L_y)`. Its integral over each grid cell of
//! the lens plane ∩ the aperture follows from the four corner values and four moments of the
//! cell ∩ aperture, which are closed forms for a convex polygon (Green's theorem) and for an
//! ellipse (the chord antiderivatives). Nothing is approximated; the reported error is a bound
//! on floating-point rounding ([`rounding_bound`]).
//!
//! With a film weight (`LensCells::weighted`: one reachable layer moving along `x`, film `x`
//! and time folded) the same construction gives a cubic in `L_x` per cell
//! (`super::motion_cells`, [`motion_rounding_bound`]).

use super::layered::{
    ABSENT, IN_FOCUS_K, Layer, LayerEmission, LayeredScene, Outcomes, TimeDensity,
};
use super::motion_cells::{
    FilmWeight, ellipse_moments_31, lagrange_weights_31, polygon_moments_31,
};
use super::sweep_events::{Strip, SweptLine, lens_events, time_breaks};
use crate::geometry::{Rect, circle_chord_antiderivative, clip_convex_by_rect, subtract_rect_into};
use crate::optics::FocusSurface;
use glam::DVec2;
use std::cell::Cell;

/// The most lens-plane events per axis the closed form takes on; a pixel with more (a fine checker
/// far out of focus) is left to the adaptive quadrature.
pub(crate) const MAX_EVENTS_PER_AXIS: usize = 400;

/// Rounding allowance per floating-point step chain, in units of the f64 unit roundoff
/// (`papers/layered-oracle.md` §4): each node value and each cell moment is a chain of fewer than
/// this many operations on quantities bounded by the scales the bound carries.
const ROUNDING_STEPS: f64 = 64.0;

/// An affine film coordinate `c0 + c1·L` (pixels, `L` the lens coordinate in metres).
#[derive(Debug, Clone, Copy)]
struct Line {
    c0: f64,
    c1: f64,
}

/// A layer as seen from the film of one pixel: pixels per metre at its depth and its defocus `k`.
#[derive(Debug, Clone, Copy)]
struct View<'a> {
    layer: &'a Layer,
    ids: [usize; 2],
    /// `d/(z·pitch)`: film pixels per metre of the layer plane.
    alpha: f64,
    k: f64,
    /// Film `x` speed of the layer's lines, pixels per second (0 unless swept).
    speed_px_per_s: f64,
    /// Film `y` speed of the layer's lines, pixels per second (0 unless oblique).
    speed_y_px_per_s: f64,
}

/// The aperture's outline, metres: a convex polygon or an ellipse centred at the origin.
#[derive(Debug, Clone)]
enum Outline {
    Polygon(Vec<DVec2>),
    Ellipse { semi_x: f64, semi_y: f64 },
}

/// The closed-form evaluation of one pixel.
pub(crate) struct LensCells<'a> {
    views: Vec<View<'a>>,
    pixel: Rect,
    half: DVec2,
    outline: Outline,
    bounds: Rect,
    nodes: [Vec<f64>; 2],
    aperture_area_m2: f64,
    /// Largest film shift across the aperture of any layer's lines, pixels (the bound's scale).
    shift_px: f64,
    /// The folded film-`x` weight replacing the pixel's box in `x` (one layer moving along `x`;
    /// `pixel`'s `x` range is then the weight's support), or `None` for a static pixel.
    weight: Option<FilmWeight>,
    /// Layers moving along film `x` at their own speeds: the shutter and the lines (swept pixel).
    sweep: Option<Sweep>,
    /// The time the film intervals are taken at, seconds (0 unless swept).
    now_s: Cell<f64>,
}

/// The exposure of a swept pixel: its time density, its film `x` lines `c₀ + c₁·L + g·t`, and
/// what the rounding bound needs.
struct Sweep {
    time: TimeDensity,
    knots_s: Vec<f64>,
    lines: Vec<SweptLine>,
    /// Largest film distance a line moves over the exposure, pixels.
    motion_px: f64,
    /// Largest rounding displacement of a lens `x` event, metres.
    event_shift_m: f64,
}

/// Probabilities (summing to 1 up to rounding), their proven error bound, and the probability
/// that landed on outcomes the caller did not carry (a footprint error; should be 0).
pub(crate) struct Exact {
    pub(crate) probabilities: Vec<f64>,
    pub(crate) bound: f64,
    pub(crate) missed: f64,
}

/// Reusable rectangle lists of the film-space occlusion.
#[derive(Default)]
pub(crate) struct Buffers {
    covered: Vec<Rect>,
    pieces: Vec<Rect>,
    next: Vec<Rect>,
}

impl<'a> LensCells<'a> {
    /// The closed form for pixel `(x, y)` over `layers` (the reachable ones, at rest), or `None`
    /// if the camera is outside its class (sphere focus, rounded blades) or the pixel has more
    /// than [`MAX_EVENTS_PER_AXIS`] events on an axis.
    pub(crate) fn new(
        scene: &LayeredScene,
        layers: &'a [Layer],
        ids: &[[usize; 2]],
        at: [u32; 2],
    ) -> Option<Self> {
        Self::weighted(scene, layers, ids, at, None)
    }

    /// [`LensCells::new`] over the film rectangle `rect_px` (pixel coordinates, any position and
    /// size) instead of a pixel: the probabilities it integrates are then areas of `rect_px`
    /// (divide by its area for shares); used by the distorted oracle
    /// (`papers/lens-distortion.md` §8).
    pub(crate) fn over_film_rect(
        scene: &LayeredScene,
        layers: &'a [Layer],
        ids: &[[usize; 2]],
        rect_px: Rect,
    ) -> Option<Self> {
        let mut cells = Self::framed(scene, [0, 0], None)?;
        cells.pixel = rect_px;
        cells.add_views(scene, layers, ids, &vec![0.0; layers.len()]);
        for axis in 0..2 {
            cells.nodes[axis] = cells.events(axis)?;
        }
        Some(cells)
    }

    /// [`LensCells::new`] for a pixel whose film `x` is weighted by `weight` (the folded motion of
    /// its one reachable layer, given at its `t = 0` position in `layers`).
    pub(crate) fn weighted(
        scene: &LayeredScene,
        layers: &'a [Layer],
        ids: &[[usize; 2]],
        at: [u32; 2],
        weight: Option<FilmWeight>,
    ) -> Option<Self> {
        let mut cells = Self::framed(scene, at, weight)?;
        cells.add_views(scene, layers, ids, &vec![0.0; layers.len()]);
        for axis in 0..2 {
            cells.nodes[axis] = cells.events(axis)?;
        }
        Some(cells)
    }

    /// [`LensCells::new`] for a pixel whose reachable `layers` (at their `t = 0` positions) move
    /// along film `x` at `speeds_px_per_s` (0 for a layer at rest) during the exposure `time`
    /// (`papers/layered-oracle.md` §4, "Pixels with layers moving along x").
    pub(crate) fn swept(
        scene: &LayeredScene,
        layers: &'a [Layer],
        ids: &[[usize; 2]],
        speeds_px_per_s: &[f64],
        at: [u32; 2],
        time: &TimeDensity,
    ) -> Option<Self> {
        let mut cells = Self::framed(scene, at, None)?;
        let mut knots_s: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        knots_s.dedup();
        let [t0, t1] = [knots_s[0], knots_s[knots_s.len() - 1]];
        cells.sweep = Some(Sweep {
            time: time.clone(),
            knots_s,
            lines: Vec::new(),
            motion_px: speeds_px_per_s.iter().fold(0.0_f64, |m, g| m.max(g.abs())) * (t1 - t0),
            event_shift_m: 0.0,
        });
        cells.add_views(scene, layers, ids, speeds_px_per_s);
        let lines = cells.swept_lines()?;
        let strip = Strip {
            lens_m: [cells.bounds.min.x, cells.bounds.max.x],
            pixel_px: [cells.pixel.min.x, cells.pixel.max.x],
            margin_px: 1e-9 * (1.0 + cells.shift_px + cells.motion_px()),
            knots_s: cells.sweep.as_ref()?.knots_s.clone(),
        };
        let (events, shift) = lens_events(&lines, &strip, MAX_EVENTS_PER_AXIS)?;
        cells.nodes[0] = events;
        cells.nodes[1] = cells.events(1)?;
        let sweep = cells.sweep.as_mut()?;
        sweep.lines = lines;
        sweep.event_shift_m = shift;
        Some(cells)
    }

    /// The frame of a pixel whose reachable `layers` (at their `t = 0` positions) move in their
    /// planes at film velocities `speeds_px_per_s` (film `x`, film `y`; zero at rest) during
    /// `time`, with the layers some ray through the lens box `reach_m` can hit (for
    /// `super::oblique_cells`, which integrates it; no lens events here).
    pub(crate) fn oblique(
        scene: &LayeredScene,
        reach_m: Rect,
        layers: &'a [Layer],
        ids: &[[usize; 2]],
        speeds_px_per_s: &[DVec2],
        at: [u32; 2],
        time: &TimeDensity,
    ) -> Option<Self> {
        let mut cells = Self::framed(scene, at, None)?;
        cells.bounds = reach_m;
        let mut knots_s: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        knots_s.dedup();
        let [t0, t1] = [knots_s[0], knots_s[knots_s.len() - 1]];
        let fastest = speeds_px_per_s
            .iter()
            .fold(0.0_f64, |m, g| m.max(g.length()));
        cells.sweep = Some(Sweep {
            time: time.clone(),
            knots_s,
            lines: Vec::new(),
            motion_px: fastest * (t1 - t0),
            event_shift_m: 0.0,
        });
        cells.add_views_moving(scene, layers, ids, speeds_px_per_s);
        Some(cells)
    }

    /// The film lines along `axis` (`c₀ + c₁·L + g·t`): the pixel's sides and every view's edges
    /// and checker lines; `None` past the event budget.
    pub(crate) fn lines_along(&self, axis: usize) -> Option<Vec<SweptLine>> {
        let mut out = vec![
            SweptLine {
                c0: self.pixel.min[axis],
                c1: 0.0,
                g: 0.0,
            },
            SweptLine {
                c0: self.pixel.max[axis],
                c1: 0.0,
                g: 0.0,
            },
        ];
        for v in &self.views {
            let g = if axis == 0 {
                v.speed_px_per_s
            } else {
                v.speed_y_px_per_s
            };
            for e in self.plane_lines(v, axis) {
                if e.is_nan() {
                    return None;
                }
                let line = self.line(v, axis, e);
                out.push(SweptLine {
                    c0: line.c0,
                    c1: line.c1,
                    g,
                });
            }
        }
        Some(out)
    }

    /// The number of film lines of both axes (pixel sides included).
    pub(crate) fn line_count(&self) -> usize {
        (0..2)
            .map(|axis| {
                2 + self
                    .views
                    .iter()
                    .map(|v| self.plane_lines(v, axis).len())
                    .sum::<usize>()
            })
            .sum()
    }

    /// Film area (pixel units) of each outcome at lens point `l` and time `t_s` (seconds; the
    /// frame's velocities), into `acc[local[id]]`, the last slot for outcomes not carried.
    pub(crate) fn film_measures_at(
        &self,
        l: DVec2,
        t_s: f64,
        local: &[u32],
        background: usize,
        acc: &mut [f64],
        s: &mut Buffers,
    ) {
        self.now_s.set(t_s);
        self.node_areas(l, local, background, acc, s);
        self.now_s.set(0.0);
    }

    /// The aperture's vertices, metres, if it is a polygon.
    pub(crate) fn polygon(&self) -> Option<&[DVec2]> {
        match &self.outline {
            Outline::Polygon(v) => Some(v),
            Outline::Ellipse { .. } => None,
        }
    }

    /// The lens box the lines and reach were computed over, metres.
    pub(crate) fn lens_bounds(&self) -> Rect {
        self.bounds
    }

    /// The aperture's area, metres².
    pub(crate) fn aperture_area_m2(&self) -> f64 {
        self.aperture_area_m2
    }

    /// Largest film shift across the lens box of any layer's lines, pixels.
    pub(crate) fn shift_px(&self) -> f64 {
        self.shift_px
    }

    /// The pixel's frame (aperture outline, film box, no layers yet), or `None` outside the class.
    fn framed(scene: &LayeredScene, [x, y]: [u32; 2], weight: Option<FilmWeight>) -> Option<Self> {
        let cam = &scene.camera;
        if cam.focus_surface != FocusSurface::Plane {
            return None;
        }
        let r = cam.aperture_radius_m;
        let outline = if let Some(v) = cam.aperture.vertices() {
            Outline::Polygon(v.into_iter().map(|p| p * r).collect())
        } else if cam.aperture.rounded().is_none() {
            Outline::Ellipse {
                semi_x: r / cam.aperture.squeeze(),
                semi_y: r,
            }
        } else {
            return None;
        };
        let [w, h] = cam.resolution_px;
        let bounds = cam.aperture_bounds_m();
        let (x0, x1) = weight
            .as_ref()
            .map_or((f64::from(x), f64::from(x) + 1.0), |w| {
                (w.kinks()[0], w.kinks()[w.kinks().len() - 1])
            });
        let pixel = Rect::new(
            DVec2::new(x0, f64::from(y)),
            DVec2::new(x1, f64::from(y) + 1.0),
        );
        let half = DVec2::new(f64::from(w), f64::from(h)) * 0.5;
        Some(Self {
            views: Vec::new(),
            pixel,
            half,
            outline,
            bounds,
            nodes: [Vec::new(), Vec::new()],
            aperture_area_m2: cam.aperture_area_m2(),
            shift_px: 0.0,
            weight,
            sweep: None,
            now_s: Cell::new(0.0),
        })
    }

    /// Adds the layers some ray from the pixel can hit (during the exposure, if swept).
    fn add_views(
        &mut self,
        scene: &LayeredScene,
        layers: &'a [Layer],
        ids: &[[usize; 2]],
        speeds_px_per_s: &[f64],
    ) {
        let speeds: Vec<DVec2> = speeds_px_per_s
            .iter()
            .map(|&g| DVec2::new(g, 0.0))
            .collect();
        self.add_views_moving(scene, layers, ids, &speeds);
    }

    /// [`LensCells::add_views`] with film `(x, y)` velocities, pixels per second.
    fn add_views_moving(
        &mut self,
        scene: &LayeredScene,
        layers: &'a [Layer],
        ids: &[[usize; 2]],
        speeds_px_per_s: &[DVec2],
    ) {
        let cam = &scene.camera;
        let pitch = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
        let b = &self.bounds;
        let lens_extent = b.min.abs().max(b.max.abs()).max_element();
        for ((layer, &ids), &speed) in layers.iter().zip(ids).zip(speeds_px_per_s) {
            let k = 1.0 - layer.depth_m / cam.focus_distance_m;
            let view = View {
                layer,
                ids,
                alpha: cam.sensor_distance_m / (layer.depth_m * pitch),
                k: if k.abs() < IN_FOCUS_K { 0.0 } else { k },
                speed_px_per_s: speed.x,
                speed_y_px_per_s: speed.y,
            };
            if self.reaches(&view) {
                self.shift_px = self.shift_px.max((view.alpha * view.k).abs() * lens_extent);
                self.views.push(view);
            }
        }
    }

    /// The swept pixel's film `x` lines: its sides and every view's edges and checker lines.
    fn swept_lines(&self) -> Option<Vec<SweptLine>> {
        self.lines_along(0)
    }

    /// The swept pixel's exposure ends, seconds (`[0, 0]` otherwise).
    fn exposure_s(&self) -> [f64; 2] {
        self.sweep
            .as_ref()
            .map_or([0.0; 2], |s| [s.knots_s[0], s.knots_s[s.knots_s.len() - 1]])
    }

    /// Largest film distance a line moves over the exposure, pixels (0 unless swept).
    pub(crate) fn motion_px(&self) -> f64 {
        self.sweep.as_ref().map_or(0.0, |s| s.motion_px)
    }

    /// The film line of camera coordinate `e` (metres) of `v`'s plane along `axis`.
    fn line(&self, v: &View<'_>, axis: usize, e: f64) -> Line {
        // Film y runs down the image: the camera's y is flipped.
        let sign = if axis == 0 { 1.0 } else { -1.0 };
        Line {
            c0: self.half[axis] + sign * v.alpha * e,
            c1: -sign * v.alpha * v.k,
        }
    }

    /// Film interval (pixels) that camera interval `[lo, hi]` of `v`'s plane covers along `axis`
    /// at lens coordinate `l`.
    fn film_interval(&self, v: &View<'_>, axis: usize, [lo, hi]: [f64; 2], l: f64) -> [f64; 2] {
        let shift = self.time_shift_px(v, axis);
        let at = |e: f64| {
            let line = self.line(v, axis, e);
            let f = line.c0 + line.c1 * l;
            // Only when moving: `+ 0.0` would turn a −0 into +0.
            if shift == 0.0 { f } else { f + shift }
        };
        let (a, b) = (at(lo), at(hi));
        [a.min(b), a.max(b)]
    }

    /// How far `v`'s lines along `axis` have moved at the current time, pixels (0 unless swept;
    /// along `y` only when oblique).
    fn time_shift_px(&self, v: &View<'_>, axis: usize) -> f64 {
        let speed = if axis == 0 {
            v.speed_px_per_s
        } else {
            v.speed_y_px_per_s
        };
        if speed != 0.0 {
            speed * self.now_s.get()
        } else {
            0.0
        }
    }

    /// The range of film coordinates (pixels) that camera interval `[lo, hi]` covers along `axis`
    /// for some lens point in the aperture's bounds (and time in the exposure, if swept).
    fn swept_range(&self, v: &View<'_>, axis: usize, span: [f64; 2]) -> [f64; 2] {
        let mut out = [f64::INFINITY, f64::NEG_INFINITY];
        let before = self.now_s.get();
        for t in self.exposure_s() {
            self.now_s.set(t);
            for l in [self.bounds.min[axis], self.bounds.max[axis]] {
                let a = self.film_interval(v, axis, span, l);
                out = [out[0].min(a[0]), out[1].max(a[1])];
            }
        }
        self.now_s.set(before);
        out
    }

    /// Whether some ray from the pixel through the aperture's bounds hits `v`'s rectangle.
    fn reaches(&self, v: &View<'_>) -> bool {
        (0..2).all(|axis| {
            let r = &v.layer.rect_m;
            let [lo, hi] = self.swept_range(v, axis, [r.min[axis], r.max[axis]]);
            hi > self.pixel.min[axis] && lo < self.pixel.max[axis]
        })
    }

    /// Camera coordinates (metres) of `v`'s edges and checker lines along `axis` that can appear in
    /// the pixel.
    fn plane_lines(&self, v: &View<'_>, axis: usize) -> Vec<f64> {
        let r = &v.layer.rect_m;
        let mut out = vec![r.min[axis], r.max[axis]];
        if let LayerEmission::Checkerboard { size_m, .. } = v.layer.emission {
            // Camera coordinates whose film image can lie in the pixel: invert the swept range.
            let inv = |px: f64, l: f64| {
                let line = self.line(v, axis, 0.0);
                let slope = self.line(v, axis, 1.0).c0 - line.c0;
                (px - line.c0 - line.c1 * l) / slope
            };
            let ls = [self.bounds.min[axis], self.bounds.max[axis]];
            let shifts: Vec<f64> = if axis == 0 {
                self.exposure_s()
                    .iter()
                    .map(|t| v.speed_px_per_s * t)
                    .collect()
            } else if v.speed_y_px_per_s != 0.0 {
                self.exposure_s()
                    .iter()
                    .map(|t| v.speed_y_px_per_s * t)
                    .collect()
            } else {
                vec![0.0]
            };
            let ends: Vec<f64> = shifts
                .iter()
                .flat_map(|s| [self.pixel.min[axis] - s, self.pixel.max[axis] - s])
                .collect();
            let cands: Vec<f64> = ends
                .iter()
                .flat_map(|&p| ls.iter().map(move |&l| (p, l)))
                .map(|(p, l)| inv(p, l))
                .collect();
            let lo = cands
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
                .max(r.min[axis]);
            let hi = cands
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max)
                .min(r.max[axis]);
            let c = r.center()[axis];
            if lo < hi {
                let (n0, n1) = (((lo - c) / size_m).floor(), ((hi - c) / size_m).ceil());
                if n1 - n0 > MAX_EVENTS_PER_AXIS as f64 {
                    return vec![f64::NAN];
                }
                out.extend((n0 as i64..=n1 as i64).map(|n| c + n as f64 * size_m));
            }
        }
        out
    }

    /// Lens coordinates along `axis`, sorted, from the aperture's bound to bound: where two film
    /// lines of different slopes cross inside the pixel's range (their order there changes), and
    /// the bounds. `None` past [`MAX_EVENTS_PER_AXIS`].
    fn events(&self, axis: usize) -> Option<Vec<f64>> {
        let mut lines = vec![
            Line {
                c0: self.pixel.min[axis],
                c1: 0.0,
            },
            Line {
                c0: self.pixel.max[axis],
                c1: 0.0,
            },
        ];
        // The weight's kinks are film lines too: `H` changes its cubic there.
        if let (0, Some(w)) = (axis, &self.weight) {
            lines.extend(w.kinks().iter().map(|&c0| Line { c0, c1: 0.0 }));
        }
        for v in &self.views {
            for e in self.plane_lines(v, axis) {
                if e.is_nan() {
                    return None;
                }
                lines.push(self.line(v, axis, e));
            }
        }
        let (lo, hi) = (self.bounds.min[axis], self.bounds.max[axis]);
        let (p0, p1) = (self.pixel.min[axis], self.pixel.max[axis]);
        let margin = 1e-9 * (1.0 + self.shift_px);
        let mut out = vec![lo, hi];
        for (i, a) in lines.iter().enumerate() {
            for b in &lines[i + 1..] {
                if a.c1 == b.c1 {
                    continue;
                }
                let l = (b.c0 - a.c0) / (a.c1 - b.c1);
                let film = a.c0 + a.c1 * l;
                if l > lo && l < hi && film >= p0 - margin && film <= p1 + margin {
                    out.push(l);
                }
            }
            if out.len() > MAX_EVENTS_PER_AXIS + 2 {
                return None;
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        Some(out)
    }

    /// Film area (pixel units) of each outcome at lens point `l`, into `acc[local[id]]`; area on an
    /// outcome `local` does not carry goes to the last slot of `acc`.
    fn node_areas(
        &self,
        l: DVec2,
        local: &[u32],
        background: usize,
        acc: &mut [f64],
        s: &mut Buffers,
    ) {
        let mut covered_total = 0.0;
        let missed = acc.len() - 1;
        let mut add = |id: usize, a: f64| {
            if a > 0.0 {
                match local[id] {
                    ABSENT => acc[missed] += a,
                    j => acc[j as usize] += a,
                }
            }
        };
        s.covered.clear();
        for v in &self.views {
            let r = &v.layer.rect_m;
            let [x0, x1] = self.film_interval(v, 0, [r.min.x, r.max.x], l.x);
            let [y0, y1] = self.film_interval(v, 1, [r.min.y, r.max.y], l.y);
            let film = Rect::new(DVec2::new(x0, y0), DVec2::new(x1, y1)).intersect(&self.pixel);
            if film.is_empty() {
                continue;
            }
            s.pieces.clear();
            s.pieces.push(film);
            for c in &s.covered {
                s.next.clear();
                for p in &s.pieces {
                    subtract_rect_into(p, c, &mut s.next);
                }
                std::mem::swap(&mut s.pieces, &mut s.next);
            }
            for p in &s.pieces {
                let measure = self.measure(p);
                covered_total += measure;
                match v.layer.emission {
                    LayerEmission::Uniform(_) => add(v.ids[0], measure),
                    LayerEmission::Checkerboard { size_m, parity, .. } => {
                        self.checker_areas(v, p, l, size_m, parity, |which, a| {
                            add(v.ids[which], a);
                        });
                    }
                }
            }
            s.covered.extend_from_slice(&s.pieces);
        }
        // A unit pixel's area is exactly 1.
        let total = self
            .weight
            .as_ref()
            .map_or(self.pixel.area(), FilmWeight::total);
        let rest = total - covered_total;
        if rest > 1e-15 {
            add(background, rest);
        }
    }

    /// The film areas of the checker cells of `v` within film piece `p` at lens point `l`, by colour.
    fn checker_areas(
        &self,
        v: &View<'_>,
        p: &Rect,
        l: DVec2,
        size_m: f64,
        parity: i64,
        mut add: impl FnMut(usize, f64),
    ) {
        let c = v.layer.rect_m.center();
        // Camera coordinate of film coordinate `px` along `axis` at this lens point.
        let camera = |axis: usize, px: f64| {
            let line = self.line(v, axis, 0.0);
            let slope = self.line(v, axis, 1.0).c0 - line.c0;
            (px - self.time_shift_px(v, axis) - line.c0 - line.c1 * l[axis]) / slope
        };
        let range = |axis: usize| {
            let (a, b) = (camera(axis, p.min[axis]), camera(axis, p.max[axis]));
            let cell = |e: f64| ((e - c[axis]) / size_m).floor() as i64;
            (cell(a.min(b)), cell(a.max(b)))
        };
        let ((a0, a1), (b0, b1)) = (range(0), range(1));
        for a in a0..=a1 {
            let xs = [c.x + a as f64 * size_m, c.x + (a + 1) as f64 * size_m];
            let [fx0, fx1] = self.film_interval(v, 0, xs, l.x);
            for b in b0..=b1 {
                let ys = [c.y + b as f64 * size_m, c.y + (b + 1) as f64 * size_m];
                let [fy0, fy1] = self.film_interval(v, 1, ys, l.y);
                let cell = Rect::new(DVec2::new(fx0, fy0), DVec2::new(fx1, fy1)).intersect(p);
                if !cell.is_empty() {
                    add(
                        usize::from((a + b + parity).rem_euclid(2) != 0),
                        self.measure(&cell),
                    );
                }
            }
        }
    }

    /// Twin (tests): the swept pixel's lens `x` events as if nothing moved (the static events
    /// of the `t = 0` picture): the cubic pieces then straddle the motion's events.
    #[cfg(test)]
    pub(crate) fn drop_motion_events(&mut self) {
        self.nodes[0] = self.events(0).expect("fewer events");
    }

    /// Twin (tests): the lens `x` events recomputed without the weight's interior kinks.
    #[cfg(test)]
    pub(crate) fn drop_weight_kink_events(&mut self) {
        let w = self.weight.take();
        self.nodes[0] = self.events(0).expect("fewer events");
        self.weight = w;
    }

    /// The film measure of a piece (pixel units): its area, or with a weight `ΔH·height`.
    fn measure(&self, p: &Rect) -> f64 {
        match &self.weight {
            None => p.area(),
            Some(w) => (w.cumulative(p.max.x) - w.cumulative(p.min.x)) * (p.max.y - p.min.y),
        }
    }

    /// The outcome probabilities, in `local`'s slots (`dim` of them), and their rounding bound.
    pub(crate) fn integrate(&self, o: &Outcomes, local: &[u32], dim: usize) -> Exact {
        if self.weight.is_some() || self.sweep.is_some() {
            return self.integrate_cubic(o, local, dim);
        }
        self.integrate_bilinear(o, local, dim)
    }

    /// The static pixel: bilinear on each cell, four corner nodes.
    fn integrate_bilinear(&self, o: &Outcomes, local: &[u32], dim: usize) -> Exact {
        let [xs, ys] = &self.nodes;
        let (nx, ny) = (xs.len(), ys.len());
        // One slot per carried outcome, and one for area on outcomes not carried.
        let dim = dim + 1;
        let f = self.node_values(xs, ys, o, local, dim);
        let mut p = vec![0.0; dim];
        let mut cells = 0usize;
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let cell = Rect::new(DVec2::new(xs[i], ys[j]), DVec2::new(xs[i + 1], ys[j + 1]));
                let Some(w) = self.corner_weights(&cell) else {
                    continue;
                };
                cells += 1;
                let corner = |di: usize, dj: usize| &f[((j + dj) * nx + i + di) * dim..][..dim];
                let quad = [corner(0, 0), corner(1, 0), corner(0, 1), corner(1, 1)];
                for (c, pk) in p.iter_mut().enumerate() {
                    *pk += (0..4).map(|q| w[q] * quad[q][c]).sum::<f64>();
                }
            }
        }
        let inv = 1.0 / self.aperture_area_m2;
        p.iter_mut().for_each(|v| *v *= inv);
        let missed = p.pop().unwrap_or(0.0);
        Exact {
            probabilities: p,
            bound: rounding_bound(nx * ny, cells, self.shift_px),
            missed,
        }
    }

    /// The weighted pixel: on each cell a cubic in `L_x` times an affine function of `L_y`, from
    /// 4 × 2 nodes (`ξ = 0, ⅓, ⅔, 1`; `η = 0, 1`) and the moments of degree (3, 1).
    fn integrate_cubic(&self, o: &Outcomes, local: &[u32], dim: usize) -> Exact {
        let [events, ys] = &self.nodes;
        let mut xs = Vec::with_capacity(3 * events.len());
        for w in events.windows(2) {
            let d = w[1] - w[0];
            xs.extend([w[0], w[0] + d / 3.0, w[0] + 2.0 * d / 3.0]);
        }
        xs.push(events[events.len() - 1]);
        let (nx, ny) = (xs.len(), ys.len());
        let dim = dim + 1;
        let (f, evaluations, t_shift_s) = match &self.sweep {
            Some(sweep) => self.swept_node_values(sweep, &xs, ys, o, local, dim),
            None => (self.node_values(&xs, ys, o, local, dim), nx * ny, 0.0),
        };
        let mut p = vec![0.0; dim];
        let mut cells = 0usize;
        for j in 0..ny - 1 {
            for i in (0..nx - 1).step_by(3) {
                let cell = Rect::new(DVec2::new(xs[i], ys[j]), DVec2::new(xs[i + 3], ys[j + 1]));
                let moments = match &self.outline {
                    Outline::Polygon(v) => polygon_moments_31(v, &cell),
                    Outline::Ellipse { semi_x, semi_y } => {
                        ellipse_moments_31(*semi_x, *semi_y, &cell)
                    }
                };
                let Some(m) = moments else { continue };
                cells += 1;
                let w = lagrange_weights_31(&m);
                for (q, wq) in w.iter().enumerate() {
                    let node = &f[((j + q / 4) * nx + i + q % 4) * dim..][..dim];
                    for (pk, v) in p.iter_mut().zip(node) {
                        *pk += wq * v;
                    }
                }
            }
        }
        let inv = 1.0 / self.aperture_area_m2;
        p.iter_mut().for_each(|v| *v *= inv);
        let missed = p.pop().unwrap_or(0.0);
        let bound = match &self.sweep {
            Some(sweep) => {
                let (slopes, speeds) = sweep
                    .lines
                    .iter()
                    .fold((0.0, 0.0), |(a, b), l| (a + l.c1.abs(), b + l.g.abs()));
                let [t0, t1] = self.exposure_s();
                let misplaced = 6.0 * slopes * sweep.event_shift_m
                    + 8.0 * (t1 - t0) * sweep.time.max_pdf() * speeds * t_shift_s;
                swept_rounding_bound(
                    evaluations,
                    cells,
                    self.shift_px + sweep.motion_px,
                    misplaced,
                )
            }
            None => {
                let h = self
                    .weight
                    .as_ref()
                    .map_or([0.0; 2], FilmWeight::derivative_bounds);
                motion_rounding_bound(evaluations, cells, self.shift_px, h)
            }
        };
        Exact {
            probabilities: p,
            bound,
            missed,
        }
    }

    /// The swept pixel's node values: at each node the film measures integrated over the
    /// exposure, `∫w(t)·a(L, t)dt`, exactly (2-point Gauss–Legendre between the times at which two
    /// lines swap and the shutter's knots, where `w·a` is a quadratic in `t`); also the number of
    /// 64-operation chains they amount to and the largest rounding displacement of a time break,
    /// seconds.
    fn swept_node_values(
        &self,
        sweep: &Sweep,
        xs: &[f64],
        ys: &[f64],
        o: &Outcomes,
        local: &[u32],
        dim: usize,
    ) -> (Vec<f64>, usize, f64) {
        let mut s = Buffers::default();
        let mut f = vec![0.0; xs.len() * ys.len() * dim];
        let mut area = vec![0.0; dim];
        let mut breaks = Vec::new();
        let (mut pieces, mut t_shift) = (1usize, 0.0_f64);
        let node = 0.5 / 3.0_f64.sqrt();
        for (i, &lx) in xs.iter().enumerate() {
            t_shift = t_shift.max(time_breaks(&sweep.lines, lx, &sweep.knots_s, &mut breaks));
            pieces = pieces.max(breaks.len() - 1);
            for (j, &ly) in ys.iter().enumerate() {
                let at = (j * xs.len() + i) * dim;
                for w in breaks.windows(2) {
                    let (mid, len) = (0.5 * (w[0] + w[1]), w[1] - w[0]);
                    if len <= 0.0 {
                        continue;
                    }
                    for t in [mid - node * len, mid + node * len] {
                        self.now_s.set(t);
                        area.iter_mut().for_each(|v| *v = 0.0);
                        self.node_areas(DVec2::new(lx, ly), local, o.background, &mut area, &mut s);
                        let wt = 0.5 * len * sweep.time.pdf(t);
                        for (fk, a) in f[at..at + dim].iter_mut().zip(&area) {
                            *fk += wt * a;
                        }
                    }
                }
            }
        }
        self.now_s.set(0.0);
        // A node value is a positive-weighted mean (weights summing to 1) of film measures, each
        // one static chain: the chain grows by 4 operations per piece, 64 per chain allowed.
        let chains = xs.len() * ys.len() * (1 + pieces.div_ceil(16));
        (f, chains, t_shift)
    }

    /// Every node's outcome film measures, `dim` slots per node, row-major over `ys` × `xs`.
    fn node_values(
        &self,
        xs: &[f64],
        ys: &[f64],
        o: &Outcomes,
        local: &[u32],
        dim: usize,
    ) -> Vec<f64> {
        let mut s = Buffers::default();
        let mut f = vec![0.0; xs.len() * ys.len() * dim];
        for (j, &ly) in ys.iter().enumerate() {
            for (i, &lx) in xs.iter().enumerate() {
                let at = (j * xs.len() + i) * dim;
                self.node_areas(
                    DVec2::new(lx, ly),
                    local,
                    o.background,
                    &mut f[at..at + dim],
                    &mut s,
                );
            }
        }
        f
    }

    /// `∫_{cell ∩ aperture}` of the four bilinear corner weights `(1−ξ)(1−η)`, `ξ(1−η)`, `(1−ξ)η`,
    /// `ξη` (`ξ, η` the cell's local coordinates), metres²; `None` if the cell misses the aperture.
    fn corner_weights(&self, cell: &Rect) -> Option<[f64; 4]> {
        let [m, mx, my, mxy] = match &self.outline {
            Outline::Polygon(v) => polygon_moments(v, cell)?,
            Outline::Ellipse { semi_x, semi_y } => ellipse_moments(*semi_x, *semi_y, cell)?,
        };
        Some([m - mx - my + mxy, mx - mxy, my - mxy, mxy])
    }
}

/// A moving pixel as the motion closed forms take it: the pixel `at` of `scene`, the layers it
/// reaches (indices into `scene.layers`, near to far), the scene's `outcomes`, its row's time
/// density and the outcome slice carried (`local`, `dim`).
#[derive(Clone, Copy)]
pub(crate) struct MovingPixel<'a> {
    pub(crate) scene: &'a LayeredScene,
    pub(crate) reachable: &'a [usize],
    pub(crate) outcomes: &'a Outcomes,
    pub(crate) at: [u32; 2],
    pub(crate) time: &'a TimeDensity,
    pub(crate) carried: (&'a [u32], usize),
}

/// The closed form of pixel `at` whose `reachable` layers (indices into `scene.layers`, near to
/// far) move along film `x` only, each at its own speed or at rest, during the row's exposure
/// `time` (`papers/layered-oracle.md` §4, "Pixels with layers moving along x"); `None` outside
/// the class (a layer moving along `y`, a sphere focus, rounded blades, past the event budget).
pub(crate) fn swept_pixel(pixel: MovingPixel<'_>) -> Option<Exact> {
    let MovingPixel {
        scene,
        reachable,
        outcomes,
        at,
        time,
        carried: (local, dim),
    } = pixel;
    let cam = &scene.camera;
    let pitch = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
    let moving = reachable.iter().map(|&li| &scene.layers[li]);
    if moving.clone().any(|l| l.velocity_m_per_s.y != 0.0) {
        return None;
    }
    let layers: Vec<Layer> = moving.clone().map(|l| l.at_time(0.0)).collect();
    let speeds: Vec<f64> = moving
        .map(|l| l.velocity_m_per_s.x * cam.sensor_distance_m / (l.depth_m * pitch))
        .collect();
    let ids: Vec<[usize; 2]> = reachable.iter().map(|&li| outcomes.layer_ids[li]).collect();
    let cells = LensCells::swept(scene, &layers, &ids, &speeds, at, time)?;
    Some(cells.integrate(outcomes, local, dim))
}

/// The proven rounding bound on every outcome probability of a pixel evaluated at `nodes` lens
/// points over `cells` cells, with film lines moving by at most `shift_px` across the aperture
/// (`papers/layered-oracle.md` §4): `ROUNDING_STEPS·u·(nodes + cells)·(1 + shift_px)`.
#[must_use]
pub(crate) fn rounding_bound(nodes: usize, cells: usize, shift_px: f64) -> f64 {
    ROUNDING_STEPS * f64::EPSILON * 0.5 * (nodes + cells) as f64 * (1.0 + shift_px)
}

/// [`rounding_bound`] for the weighted (folded-motion) pixel, whose node values are cubic in
/// `L_x`: the moments of degree `n` lose `2ⁿ` more to cancellation in local coordinates, the
/// interpolant's `n`-th coefficient is at most `(shift_px)ⁿ·max|h⁽ⁿ⁻¹⁾|` (`h ≤ 1`, `h_derivs` its
/// derivative bounds), and the Lagrange coefficients are at most 22.5, covered by the factor 32:
/// `32·rounding_bound·(1 + 2s + 4s²·|h'| + 8s³·|h''|)`, `s = shift_px`
/// (`papers/layered-oracle.md` §4, "Moving pixels in closed form").
#[must_use]
pub(crate) fn motion_rounding_bound(
    nodes: usize,
    cells: usize,
    shift_px: f64,
    h_derivs: [f64; 2],
) -> f64 {
    let s = shift_px;
    let scale = 1.0 + 2.0 * s + 4.0 * s * s * h_derivs[0] + 8.0 * s * s * s * h_derivs[1];
    32.0 * rounding_bound(nodes, cells, shift_px) * scale
}

/// The bound on every outcome probability of a swept pixel (layers moving along film `x`;
/// `papers/layered-oracle.md` §4, "Pixels with layers moving along x"): [`rounding_bound`] over
/// its node values (`evaluations` chains of ≤ 64 operations) and `cells` cells, with film lines moving by at most
/// `scale_px` across the aperture and the exposure, times 4096 (the cubic's coefficients are at
/// most the Lagrange basis's column sums, ≤ 54, times the node values, ≤ 1, and multiply moments
/// that lose ≤ 2ⁿ⁺¹ to cancellation: `Σₙ colsumₙ·2ⁿ·5 = 2725`), plus `misplaced`, the
/// interpolation error of events and time breaks displaced by rounding.
#[must_use]
pub fn swept_rounding_bound(
    evaluations: usize,
    cells: usize,
    scale_px: f64,
    misplaced: f64,
) -> f64 {
    4096.0 * rounding_bound(evaluations, cells, scale_px) + misplaced
}

/// `[∫1, ∫ξ, ∫η, ∫ξη]` over `cell ∩ polygon`, metres² (`ξ, η` the cell's local coordinates):
/// Green's theorem over the clipped polygon in local coordinates.
fn polygon_moments(poly: &[DVec2], cell: &Rect) -> Option<[f64; 4]> {
    let clipped = clip_convex_by_rect(poly, cell);
    if clipped.len() < 3 {
        return None;
    }
    let size = cell.size();
    let local: Vec<DVec2> = clipped.iter().map(|&v| (v - cell.min) / size).collect();
    let mut m = [0.0; 4];
    for (i, &a) in local.iter().enumerate() {
        let b = local[(i + 1) % local.len()];
        let cross = a.perp_dot(b);
        m[0] += cross / 2.0;
        m[1] += (a.x + b.x) * cross / 6.0;
        m[2] += (a.y + b.y) * cross / 6.0;
        m[3] += (a.x * b.y + 2.0 * a.x * a.y + 2.0 * b.x * b.y + b.x * a.y) * cross / 24.0;
    }
    let jac = size.x * size.y;
    (m[0] > 0.0).then(|| m.map(|v| v * jac))
}

/// `[∫1, ∫ξ, ∫η, ∫ξη]` over `cell ∩ {(x/a)² + (y/b)² ≤ 1}`, metres²: in unit-disk coordinates
/// `u = x/a`, `v = y/b`, between the `u` where the disk's outline crosses the cell's `v` sides the
/// `v`-integrals are a polynomial in `u` plus a constant times `s(u) = √(1 − u²)`; the polynomial
/// part by 2-point Gauss–Legendre (exact to degree 3), the `s` part by its antiderivatives.
fn ellipse_moments(a: f64, b: f64, cell: &Rect) -> Option<[f64; 4]> {
    let (u0, strips) = disk_strips(a, b, cell)?;
    // ∫ s, ∫ u·s: the chord antiderivative and −s³/3.
    let s_int = |x: f64| circle_chord_antiderivative(x, 1.0);
    let us_int = |x: f64| -(1.0 - x * x).max(0.0).powf(1.5) / 3.0;
    let mut j = [0.0; 4];
    let node = 0.5 / 3.0_f64.sqrt();
    for strip in strips {
        let (lo, hi) = (strip.lo, strip.hi);
        let h0_poly = |_: f64| strip.h0_const();
        let h0_s = strip.h0_s();
        let h1_poly = |u: f64| strip.h1_poly(u);
        let h1_s = strip.h1_s();
        let (c, len) = (strip.mid, hi - lo);
        let gl = |g: &dyn Fn(f64) -> f64| 0.5 * len * (g(c - node * len) + g(c + node * len));
        let (si, usi) = (s_int(hi) - s_int(lo), us_int(hi) - us_int(lo));
        j[0] += gl(&h0_poly) + h0_s * si;
        j[1] += gl(&|u| (u - u0) * h0_poly(u)) + h0_s * (usi - u0 * si);
        j[2] += gl(&h1_poly) + h1_s * si;
        j[3] += gl(&|u| (u - u0) * h1_poly(u)) + h1_s * (usi - u0 * si);
    }
    let size = cell.size();
    let jac = a * b;
    let m = [
        jac * j[0],
        jac * j[1] * a / size.x,
        jac * j[2] * b / size.y,
        jac * j[3] * a * b / (size.x * size.y),
    ];
    (m[0] > 0.0).then_some(m)
}

/// A strip `lo ≤ u ≤ hi` of `cell ∩ unit disk` in unit-disk coordinates (`u = x/a`, `v = y/b`)
/// between consecutive breakpoints, where neither of the cell's `v` sides crosses the outline
/// `±s(u)`, `s = √(1 − u²)`: its `v`-range runs from `v0` or `−s` to `v1` or `s`. Its
/// `v`-integrals of 1 and of `(v − v0)` are a polynomial in `u` plus a constant times `s(u)`.
pub(crate) struct DiskStrip {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) mid: f64,
    top_is_s: bool,
    bottom_is_s: bool,
    v0: f64,
    v1: f64,
}

impl DiskStrip {
    /// `∫ dv`'s polynomial part (a constant).
    pub(crate) fn h0_const(&self) -> f64 {
        (if self.top_is_s { 0.0 } else { self.v1 }) - (if self.bottom_is_s { 0.0 } else { self.v0 })
    }

    /// `∫ dv`'s coefficient of `s(u)`.
    pub(crate) fn h0_s(&self) -> f64 {
        f64::from(u8::from(self.top_is_s) + u8::from(self.bottom_is_s))
    }

    /// `∫(v − v0) dv`'s polynomial part at `u`.
    pub(crate) fn h1_poly(&self, u: f64) -> f64 {
        let (v0, v1) = (self.v0, self.v1);
        let sq = 0.5 * (1.0 - u * u + v0 * v0);
        (if self.top_is_s {
            sq
        } else {
            0.5 * (v1 - v0) * (v1 - v0)
        }) - (if self.bottom_is_s { sq } else { 0.0 })
    }

    /// `∫(v − v0) dv`'s coefficient of `s(u)`.
    pub(crate) fn h1_s(&self) -> f64 {
        let v0 = self.v0;
        (if self.top_is_s { -v0 } else { 0.0 }) - (if self.bottom_is_s { v0 } else { 0.0 })
    }
}

/// `cell ∩ {(x/a)² + (y/b)² ≤ 1}` as [`DiskStrip`]s, with the cell's left side `u0 = min.x/a`;
/// None where they do not meet.
pub(crate) fn disk_strips(a: f64, b: f64, cell: &Rect) -> Option<(f64, Vec<DiskStrip>)> {
    let (u0, u1) = (cell.min.x / a, cell.max.x / a);
    let (v0, v1) = (cell.min.y / b, cell.max.y / b);
    let (ua, ub) = (u0.max(-1.0), u1.min(1.0));
    if ua >= ub || v0 >= 1.0 || v1 <= -1.0 {
        return None;
    }
    let mut edges = vec![ua, ub];
    // A side at |v| = 1 touches the outline at u = 0: a breakpoint too.
    for v in [v0, v1] {
        if v.abs() <= 1.0 {
            let c = (1.0 - v * v).sqrt();
            edges.extend([-c, c].into_iter().filter(|&x| x > ua && x < ub));
        }
    }
    edges.sort_by(f64::total_cmp);
    let strips = edges
        .windows(2)
        .filter(|w| w[1] > w[0])
        .filter_map(|w| {
            let (lo, hi) = (w[0], w[1]);
            let mid = 0.5 * (lo + hi);
            let sm = (1.0 - mid * mid).max(0.0).sqrt();
            (sm.min(v1) > (-sm).max(v0)).then_some(DiskStrip {
                lo,
                hi,
                mid,
                top_is_s: sm < v1,
                bottom_is_s: -sm > v0,
                v0,
                v1,
            })
        })
        .collect();
    Some((u0, strips))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Moments of a rectangle inside the aperture: `[A, A/2, A/2, A/4]`.
    #[test]
    fn interior_cells_have_the_rectangle_moments() {
        let cell = Rect::new(DVec2::new(-0.1, 0.2), DVec2::new(0.15, 0.3));
        let a = cell.area();
        let want = [a, a / 2.0, a / 2.0, a / 4.0];
        let square = [
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 1.0),
        ];
        let got = [
            polygon_moments(&square, &cell).unwrap(),
            ellipse_moments(1.0, 0.9, &cell).unwrap(),
        ];
        for g in got {
            for (x, y) in g.iter().zip(want) {
                assert!((x - y).abs() < 1e-15, "{g:?}");
            }
        }
    }

    /// The quarter disk `[0, 1]²` ∩ unit disk: `∫1 = π/4`, `∫x = ∫y = 1/3`, `∫xy = 1/8`.
    #[test]
    fn a_quarter_disk_has_its_closed_form_moments() {
        let cell = Rect::new(DVec2::ZERO, DVec2::ONE);
        let m = ellipse_moments(1.0, 1.0, &cell).unwrap();
        let want = [std::f64::consts::FRAC_PI_4, 1.0 / 3.0, 1.0 / 3.0, 0.125];
        for (x, y) in m.iter().zip(want) {
            assert!((x - y).abs() < 1e-15, "{m:?}");
        }
        // Stretched to an ellipse with semi-axes 2 and 0.5 over [0, 2] × [0, 0.5]: the same
        // fractions of a cell four times… the local moments scale with the Jacobian only.
        // A cell whose side is tangent to the disk (v = ±1): the whole disk.
        let whole = ellipse_moments(1.0, 1.0, &Rect::new(DVec2::splat(-1.0), DVec2::ONE)).unwrap();
        let pi = std::f64::consts::PI;
        for (x, y) in whole.iter().zip([pi, pi / 2.0, pi / 2.0, pi / 4.0]) {
            assert!((x - y).abs() < 1e-14, "{whole:?}");
        }
        let e = ellipse_moments(2.0, 0.5, &Rect::new(DVec2::ZERO, DVec2::new(2.0, 0.5))).unwrap();
        for (x, y) in e.iter().zip(want) {
            assert!((x - y).abs() < 1e-15, "{e:?}");
        }
    }

    use crate::optics::FocusSurface;
    use crate::oracle::layered::{LayeredCamera, Outcomes};
    use crate::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};

    /// A 12×8 px camera with a square aperture (half-width `R/√2`) focused at 1 m, and one uniform
    /// rectangle at `depth_m`.
    pub(crate) fn square_scene(depth_m: f64) -> LayeredScene {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let aperture = Aperture::new(&ApertureSpec {
            shape: ShapeSpec::Convex {
                vertices: vec![[-h, -h], [h, -h], [h, h], [-h, h]],
            },
            squeeze: 1.0,
        })
        .unwrap();
        LayeredScene {
            camera: LayeredCamera {
                resolution_px: [12, 8],
                sensor_width_m: 0.006,
                sensor_distance_m: 0.05 / (1.0 - 0.05),
                focus_distance_m: 1.0,
                focus_surface: FocusSurface::Plane,
                aperture,
                aperture_radius_m: 0.02,
                time: None,
                rolling: None,
            },
            layers: vec![Layer {
                depth_m,
                rect_m: Rect::new(
                    DVec2::new(-0.0123 * depth_m, -0.0071 * depth_m),
                    DVec2::new(0.0467 * depth_m, 0.0333 * depth_m),
                ),
                emission: LayerEmission::Uniform([1.0, 0.5, 0.25]),
                velocity_m_per_s: DVec2::ZERO,
                object_index: 0,
            }],
            background: [0.0; 3],
        }
    }

    /// The exact probability that a sample of pixel `(x, y)` hits the only layer, computed
    /// independently: a square aperture and one rectangle make it separable,
    /// `P = P_x·P_y`, each the pixel average of the clipped lens interval, piecewise linear in the
    /// film coordinate with its kinks known, so the trapezoid rule over the kinks is exact.
    fn separable_hit_probability(scene: &LayeredScene, x: u32, y: u32) -> f64 {
        let cam = &scene.camera;
        let layer = &scene.layers[0];
        let k = 1.0 - layer.depth_m / cam.focus_distance_m;
        let half = cam.aperture_bounds_m().max.x;
        let scale = layer.depth_m / cam.sensor_distance_m;
        let axis_share = |axis: usize, p0: f64| {
            let q = |p: f64| cam.film_on_axis_m(axis, p) * scale;
            let (e0, e1) = (layer.rect_m.min[axis], layer.rect_m.max[axis]);
            let length = |p: f64| {
                let (a, b) = ((e0 - q(p)) / k, (e1 - q(p)) / k);
                (a.max(b).min(half) - a.min(b).max(-half)).max(0.0)
            };
            // Kinks: a lens-interval end at ±half, i.e. q = e ∓ k·half, mapped back to pixels.
            let mut at = vec![p0, p0 + 1.0];
            for e in [e0, e1] {
                for l in [-half, half] {
                    let m = e - k * l;
                    let (qa, qb) = (q(p0), q(p0 + 1.0));
                    let t = (m - qa) / (qb - qa);
                    if t > 0.0 && t < 1.0 {
                        at.push(p0 + t);
                    }
                }
            }
            at.sort_by(f64::total_cmp);
            let area: f64 = at
                .windows(2)
                .map(|w| 0.5 * (w[1] - w[0]) * (length(w[0]) + length(w[1])))
                .sum();
            area / (2.0 * half)
        };
        axis_share(0, f64::from(x)) * axis_share(1, f64::from(y))
    }

    fn closed_form(scene: &LayeredScene, x: u32, y: u32, nodes: Option<[Vec<f64>; 2]>) -> Exact {
        let ids = [[0, 0]];
        let outcomes = Outcomes {
            colours: vec![[1.0, 0.5, 0.25], [0.0; 3]],
            layer_ids: vec![[0, 0]],
            background: 1,
        };
        let mut cells = LensCells::new(scene, &scene.layers, &ids, [x, y]).unwrap();
        if let Some(n) = nodes {
            cells.nodes = n;
        }
        cells.integrate(&outcomes, &[0, 1], 2)
    }

    /// Every pixel, in front of and behind focus: the closed form is within its proven bound of
    /// the independent exact value (and the bound is small enough for any judge); twin: without
    /// the events (cells = the whole aperture) the bilinear interpolation is wrong far beyond
    /// the bound.
    #[test]
    fn closed_form_is_within_its_bound_of_an_independent_exact_value() {
        let mut worst_ratio = 0.0_f64;
        let mut twin_caught = 0;
        for depth in [0.6, 2.5] {
            let scene = square_scene(depth);
            for y in 0..8 {
                for x in 0..12 {
                    let exact = separable_hit_probability(&scene, x, y);
                    let e = closed_form(&scene, x, y, None);
                    let err = (e.probabilities[0] - exact)
                        .abs()
                        .max((e.probabilities[1] - (1.0 - exact)).abs());
                    assert!(
                        err <= e.bound,
                        "({x}, {y}) at {depth} m: error {err:e} > bound {:e}",
                        e.bound
                    );
                    assert!(e.bound < 1e-12, "{}", e.bound);
                    assert_eq!(e.missed, 0.0);
                    worst_ratio = worst_ratio.max(err / e.bound);
                    let b = scene.camera.aperture_bounds_m();
                    let coarse = [vec![b.min.x, b.max.x], vec![b.min.y, b.max.y]];
                    let t = closed_form(&scene, x, y, Some(coarse));
                    twin_caught += usize::from((t.probabilities[0] - exact).abs() > t.bound);
                }
            }
        }
        eprintln!(
            "worst error / bound {worst_ratio:.3e}; twin outside its bound on {twin_caught} of 192 pixels"
        );
        assert!(twin_caught > 20, "{twin_caught}");
    }
}
