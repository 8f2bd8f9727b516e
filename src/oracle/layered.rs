//! The layered fronto-parallel scene and its exact lens-space radiance integral.
//!
//! Camera space: `x` = image right (`forward × up`), `y` = image up, `z` = forward depth, metres,
//! origin at the lens centre. A film point `(px, py)` (pixels from the top-left corner, rows down)
//! sits on the virtual image plane at `q = ((px/W − ½)·w, (½ − py/H)·h)` metres at sensor distance
//! `d` (the framing's). The chief ray through `q` meets the focus surface at depth `S1'` (`S1` for
//! the plane; `S1·d/|(q, d)|` for the sphere). The ray from lens point `L` to that focal point
//! crosses depth `z` at
//!
//! `X(z) = L·k(z) + q·z/d`, with `k(z) = 1 − z/S1'`,
//!
//! so it hits a layer rectangle `R` iff `L ∈ (R − q·z/d) / k`: an axis-aligned rectangle in lens space
//! (flipped when `k < 0`, behind focus). See `papers/layered-oracle.md` §1.

use crate::geometry::{Rect, subtract_rect_into};
use crate::optics::FocusSurface;
use crate::sampling::aperture::{Aperture, ApertureShape};
use crate::sampling::shutter::RollingShutter;
use glam::DVec2;

/// The shutter's time density as a piecewise-linear pdf over sorted knots `(t_s, pdf_per_s)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDensity {
    knots: Vec<(f64, f64)>,
}

impl TimeDensity {
    /// A density from knots; normalised here so that it integrates to 1. `None` if fewer than two
    /// knots, unsorted times, a negative or non-finite value, or zero mass.
    #[must_use]
    pub fn from_knots(knots: Vec<(f64, f64)>) -> Option<Self> {
        if knots.len() < 2
            || knots
                .windows(2)
                .any(|w| w[1].0.partial_cmp(&w[0].0).is_none_or(|o| o.is_lt()))
            || knots
                .iter()
                .any(|k| !k.0.is_finite() || !k.1.is_finite() || k.1 < 0.0)
        {
            return None;
        }
        let mass: f64 = knots
            .windows(2)
            .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
            .sum();
        if mass.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        Some(Self {
            knots: knots.into_iter().map(|(t, p)| (t, p / mass)).collect(),
        })
    }
    /// The box density on `[open_s, close_s]`.
    #[must_use]
    pub fn uniform(open_s: f64, close_s: f64) -> Option<Self> {
        Self::from_knots(vec![(open_s, 1.0), (close_s, 1.0)])
    }
    /// The knots `(t_s, pdf_per_s)`, normalised.
    #[must_use]
    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }
    /// `[open, close]`, seconds.
    #[must_use]
    pub fn support_s(&self) -> (f64, f64) {
        (self.knots[0].0, self.knots[self.knots.len() - 1].0)
    }
    /// The density at `t_s`, per second (0 outside the support).
    #[must_use]
    pub fn pdf(&self, t_s: f64) -> f64 {
        let (a, b) = self.support_s();
        if t_s < a || t_s > b {
            return 0.0;
        }
        for w in self.knots.windows(2) {
            if t_s <= w[1].0 {
                let span = w[1].0 - w[0].0;
                if span <= 0.0 {
                    return w[1].1;
                }
                let u = (t_s - w[0].0) / span;
                return w[0].1 + u * (w[1].1 - w[0].1);
            }
        }
        0.0
    }
    /// The same density shifted by `dt_s` seconds.
    #[must_use]
    pub fn shifted(&self, dt_s: f64) -> Self {
        Self {
            knots: self.knots.iter().map(|&(t, p)| (t + dt_s, p)).collect(),
        }
    }
    /// The exact CDF at `t_s` (the piecewise-linear density integrated piece by piece).
    #[must_use]
    pub fn cdf(&self, t_s: f64) -> f64 {
        let mut acc = 0.0;
        for w in self.knots.windows(2) {
            let ((a, pa), (b, pb)) = (w[0], w[1]);
            if t_s <= a {
                break;
            }
            let e = t_s.min(b);
            let slope = if b > a { (pb - pa) / (b - a) } else { 0.0 };
            acc += pa * (e - a) + 0.5 * slope * (e - a) * (e - a);
        }
        acc.clamp(0.0, 1.0)
    }
    /// Shutter mass in `[a_s, b_s]`.
    #[must_use]
    pub fn mass_between(&self, a_s: f64, b_s: f64) -> f64 {
        (self.cdf(b_s) - self.cdf(a_s)).max(0.0)
    }
    /// Upper bound of the pdf (its largest knot value).
    #[must_use]
    pub fn max_pdf(&self) -> f64 {
        self.knots.iter().fold(0.0, |m, k| m.max(k.1))
    }
}

/// The camera of a layered scene, in camera space (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredCamera {
    /// Image width and height, pixels.
    pub resolution_px: [u32; 2],
    /// Sensor width `w`, metres; the height is `w·H/W` (square pixels).
    pub sensor_width_m: f64,
    /// Lens-to-sensor distance `d`, metres (`v` for physical framing, `f` for focal-length framing).
    pub sensor_distance_m: f64,
    /// Focus distance `S1`, metres.
    pub focus_distance_m: f64,
    /// Focus surface.
    pub focus_surface: FocusSurface,
    /// The aperture's shape: unit circumradius, squeeze applied, `+x` = camera right (the scene's
    /// validated aperture, any shape).
    pub aperture: Aperture,
    /// Aperture radius `A/2`, metres: the lens-plane aperture is `aperture` scaled by it.
    pub aperture_radius_m: f64,
    /// Shutter time density (of the first-exposed row); `None` = an instantaneous exposure at
    /// t = 0 s.
    pub time: Option<TimeDensity>,
    /// Rolling shutter: row `r` (0 = top) sees `time` shifted by its readout delay; `None` = a
    /// global shutter.
    pub rolling: Option<RollingShutter>,
}

impl LayeredCamera {
    /// Sensor height, metres.
    #[must_use]
    pub fn sensor_height_m(&self) -> f64 {
        self.sensor_width_m * f64::from(self.resolution_px[1]) / f64::from(self.resolution_px[0])
    }
    /// Virtual-image-plane point of film position `(px, py)` in pixels: metres, `+y` up.
    #[must_use]
    pub fn film_point_m(&self, px: f64, py: f64) -> DVec2 {
        let [w, h] = self.resolution_px;
        DVec2::new(
            (px / f64::from(w) - 0.5) * self.sensor_width_m,
            (0.5 - py / f64::from(h)) * self.sensor_height_m(),
        )
    }
    /// Time density of image row `row` (0 = top): `time` shifted by the rolling shutter's delay
    /// of that row (rows past the last are clamped to it).
    #[must_use]
    pub fn row_time(&self, row: u32) -> Option<TimeDensity> {
        let t = self.time.as_ref()?;
        Some(match &self.rolling {
            None => t.clone(),
            Some(r) => t.shifted(r.clamped_row_offset_s(row)),
        })
    }
    /// Depth `S1'` at which the chief ray through film point `q` meets the focus surface.
    #[must_use]
    pub fn focal_depth_m(&self, q: DVec2) -> f64 {
        self.focus_surface
            .focal_depth_m(self.focus_distance_m, q.x, q.y, self.sensor_distance_m)
    }

    /// Area of the lens-plane aperture, metres².
    #[must_use]
    pub fn aperture_area_m2(&self) -> f64 {
        self.aperture.area() * self.aperture_radius_m * self.aperture_radius_m
    }

    /// Tight axis-aligned bounds of the lens-plane aperture, metres.
    #[must_use]
    pub fn aperture_bounds_m(&self) -> Rect {
        let b = self.aperture.bounds();
        Rect::new(
            b.min * self.aperture_radius_m,
            b.max * self.aperture_radius_m,
        )
    }

    /// Exact area of lens-plane aperture ∩ `r` (metres), metres²: the shape's closed form on `r`
    /// scaled to unit circumradius.
    #[must_use]
    pub fn aperture_area_in_rect_m2(&self, r: &Rect) -> f64 {
        if r.is_empty() {
            return 0.0;
        }
        let radius = self.aperture_radius_m;
        let unit = Rect::new(r.min / radius, r.max / radius);
        self.aperture.area_in_rect(&unit) * radius * radius
    }

    /// Whether the lens-plane point `p` (metres) lies in the closed aperture.
    #[must_use]
    pub fn aperture_contains_m(&self, p: DVec2) -> bool {
        self.aperture.contains(p / self.aperture_radius_m)
    }

    /// Lens-plane `x` (metres) where the aperture outline meets the horizontal line `y = y_m`:
    /// the edge crossings of a polygon, `±√(r² − y²)` (squeezed) for the circle, none for rounded
    /// blades or a line that misses the aperture (`papers/layered-oracle.md` §4).
    #[must_use]
    pub fn aperture_crossings_at_y_m(&self, y_m: f64) -> Vec<f64> {
        let r = self.aperture_radius_m;
        let y = y_m / r;
        if let Some(v) = self.aperture.vertices() {
            let mut out = Vec::new();
            for (i, a) in v.iter().enumerate() {
                let b = v[(i + 1) % v.len()];
                if a.y != b.y && y >= a.y.min(b.y) && y <= a.y.max(b.y) {
                    out.push((a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y)) * r);
                }
            }
            return out;
        }
        if self.aperture.rounded().is_some() || y.abs() >= 1.0 {
            return Vec::new();
        }
        let x = (1.0 - y * y).sqrt() / self.aperture.squeeze() * r;
        vec![-x, x]
    }

    /// Whether the lens-space outcome areas are piecewise quadratic in film `x` between the
    /// events `LayeredScene::film_x_events_px` lists: a polygonal aperture under a plane focus.
    #[must_use]
    pub fn areas_piecewise_quadratic(&self) -> bool {
        self.focus_surface == FocusSurface::Plane && self.aperture.vertices().is_some()
    }

    /// Lens-plane coordinates along `axis`, metres, where the aperture outline has a corner or an
    /// extreme ([`Aperture::outline_coords`]).
    #[must_use]
    pub fn aperture_coords_m(&self, axis: usize) -> Vec<f64> {
        let mut c = self.aperture.outline_coords(axis);
        for x in &mut c {
            *x *= self.aperture_radius_m;
        }
        c
    }
}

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
    fn max_radiance(&self) -> f64 {
        self.max_radiance_rgb().into_iter().fold(0.0, f64::max)
    }

    fn max_radiance_rgb(&self) -> [f64; 3] {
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
    pub object_index: usize,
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

    fn rect_at(&self, t_s: f64) -> Rect {
        self.rect_m.translated(self.velocity_m_per_s * t_s)
    }
    fn centre_at(&self, t_s: f64) -> DVec2 {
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

/// A layered scene: a camera, rectangles sorted near to far, and a constant background radiance.
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredScene {
    /// The camera.
    pub camera: LayeredCamera,
    /// Layers, sorted by depth, near to far; layers at one depth have disjoint interiors at every
    /// instant of the exposure (`convert` refuses overlapping coplanar objects).
    pub layers: Vec<Layer>,
    /// Radiance of rays that hit nothing.
    pub background: [f64; 3],
}

/// Below this `|k|` a layer counts as exactly in focus (all lens points hit the same point).
const IN_FOCUS_K: f64 = 1e-13;

impl LayeredScene {
    /// Largest radiance anywhere in the scene (≥ a tiny floor, so it can normalise).
    #[must_use]
    pub fn max_radiance(&self) -> f64 {
        self.layers
            .iter()
            .map(|l| l.emission.max_radiance())
            .fold(
                self.background.iter().fold(0.0_f64, |a, b| a.max(b.abs())),
                f64::max,
            )
            .max(1e-300)
    }

    /// Largest radiance per channel over the background and every layer: in this class one
    /// camera sample returns one of these colours (ray weight 1), so it bounds every sample
    /// (`camsim compare --scene`).
    #[must_use]
    pub fn max_radiance_rgb(&self) -> [f64; 3] {
        let mut m = self.background.map(f64::abs);
        for l in &self.layers {
            let e = l.emission.max_radiance_rgb();
            m = std::array::from_fn(|c| m[c].max(e[c]));
        }
        m
    }

    /// Film positions (pixels, along `axis`: 0 = x, 1 = y) in `(lo, hi)` where the integrand may
    /// have a kink or jump, for the layers not moving along `axis` (at time `t_s`) under a plane focus (`k` constant over the film):
    /// a layer edge or checker line `e` crosses an aperture extreme coordinate `a` in lens space at
    /// film `q = (e − k·a)·d/z`, and two layers' edges cross each other where
    /// `(e₁ − q·z₁/d)/k₁ = (e₂ − q·z₂/d)/k₂`. Splitting the quadrature there keeps it fast.
    #[must_use]
    pub fn film_breakpoints_px(&self, axis: usize, lo: f64, hi: f64, t_s: f64) -> Vec<f64> {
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

    /// The layers (indices) whose rectangles rays from pixel `(x, y)` can hit during the row's
    /// exposure (bounding boxes, as [`LayeredScene::pixel_footprint`]; none behind a layer that
    /// covers the whole footprint).
    #[must_use]
    pub(crate) fn reachable_layers(&self, x: u32, y: u32) -> Vec<usize> {
        let (x0, y0) = (f64::from(x), f64::from(y));
        let (t0, t1) = self.row_exposure_s(y);
        let reach = FilmBox::new(self, [x0, x0 + 1.0], [y0, y0 + 1.0], [t0, t1]);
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

    /// Times in `(t0, t1)` where, at film point `(px, py)`, a moving layer's edge or checker line
    /// crosses an aperture extreme coordinate in lens space (kinks of the time integrand).
    #[must_use]
    pub fn time_breakpoints_s(&self, px: f64, py: f64, t0: f64, t1: f64) -> Vec<f64> {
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

    /// Whether any layer moves (otherwise the time integral is trivial).
    #[must_use]
    pub fn has_motion(&self) -> bool {
        self.layers
            .iter()
            .any(|l| l.velocity_m_per_s != DVec2::ZERO)
    }

    /// The scene's distinct sample outcomes (see [`Outcomes`]).
    #[must_use]
    pub fn outcomes(&self) -> Outcomes {
        let mut colours: Vec<[f64; 3]> = Vec::new();
        let mut id = |c: [f64; 3]| match colours.iter().position(|x| *x == c) {
            Some(i) => i,
            None => {
                colours.push(c);
                colours.len() - 1
            }
        };
        let background = id(self.background);
        let layer_ids = self
            .layers
            .iter()
            .map(|l| match &l.emission {
                LayerEmission::Uniform(c) => {
                    let i = id(*c);
                    [i, i]
                }
                LayerEmission::Checkerboard { color0, color1, .. } => [id(*color0), id(*color1)],
            })
            .collect();
        Outcomes {
            colours,
            layer_ids,
            background,
        }
    }

    /// Aperture-averaged radiance `E_L[L]`, RGB, at film position `(px, py)` pixels and time `t_s`:
    /// the exact outcome areas weighted by their colours.
    #[must_use]
    pub fn lens_mean(&self, px: f64, py: f64, t_s: f64) -> [f64; 3] {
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

    /// What a pixel's samples can return: the outcomes reachable by rays from the pixel box
    /// through the aperture during the exposure, found from bounding boxes of the hit points at
    /// each layer's depth (nothing is integrated). `dilation_rad` widens every ray by that angle
    /// (`reach_dilated`, `edge_sensitivity_per_rad`): the renderer's geometric precision.
    #[must_use]
    pub fn pixel_footprint(&self, x: u32, y: u32, o: &Outcomes, dilation_rad: f64) -> Footprint {
        let (x0, y0) = (f64::from(x), f64::from(y));
        let (t0, t1) = self.row_exposure_s(y);
        let reach = FilmBox::new(self, [x0, x0 + 1.0], [y0, y0 + 1.0], [t0, t1]);
        let cam = &self.camera;
        let d = cam.sensor_distance_m;
        let pitch_m = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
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
    pub fn single_outcome(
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

    /// The shutter's support, seconds (`(0, 0)` for an instantaneous exposure).
    #[must_use]
    pub fn exposure_s(&self) -> (f64, f64) {
        self.camera
            .time
            .as_ref()
            .map_or((0.0, 0.0), TimeDensity::support_s)
    }

    /// Image row `row`'s exposure, seconds: the shutter's support delayed by a rolling shutter's
    /// readout offset of that row (`(0, 0)` for an instantaneous exposure).
    #[must_use]
    pub fn row_exposure_s(&self, row: u32) -> (f64, f64) {
        self.camera
            .row_time(row)
            .as_ref()
            .map_or((0.0, 0.0), TimeDensity::support_s)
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

/// Event classes [`LayeredScene::film_x_events_px`] may drop: twins that show each class matters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Omit {
    /// Vertical lens lines meeting the outline where a horizontal lens line meets it.
    pub(crate) crossings: bool,
    /// Two layers' vertical lens lines meeting.
    pub(crate) pairs: bool,
}

/// Marks an outcome that a pixel's quadrature does not carry (see [`LayeredScene::lens_outcome_areas`]).
pub(crate) const ABSENT: u32 = u32::MAX;

/// The distinct radiances one camera sample of a layered scene can return: the background, each
/// uniform layer's colour, each checkerboard's two colours, equal colours merged. One sample's
/// value is one of these, so an N-spp pixel mean has a multinomial law (`oracle::law`).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcomes {
    /// Outcome colours, RGB radiance.
    pub colours: Vec<[f64; 3]>,
    /// Per layer (in [`LayeredScene::layers`] order): the outcome ids of `color0` and `color1`
    /// (both the layer's colour when uniform).
    pub layer_ids: Vec<[usize; 2]>,
    /// Outcome id of the background.
    pub background: usize,
}

/// What one pixel's samples can return ([`LayeredScene::pixel_footprint`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Footprint {
    /// Outcome ids with positive probability possible (sorted).
    pub reach: Vec<usize>,
    /// Outcome ids reachable when rays are widened by the dilation angle (a superset, sorted).
    pub reach_dilated: Vec<usize>,
    /// Bound on the probability that a sample lands within angle `ε` of a layer edge or checker
    /// line, per radian of `ε`: the total-variation distance to a renderer whose rays are off by
    /// at most `ε` is at most `ε` times this (per radian).
    pub edge_sensitivity_per_rad: f64,
}

/// `inner ⊆ outer` (closed).
fn contains_rect(outer: &Rect, inner: &Rect) -> bool {
    inner.min.x >= outer.min.x
        && inner.max.x <= outer.max.x
        && inner.min.y >= outer.min.y
        && inner.max.y <= outer.max.y
}

/// The outcome ids a box (in the layer's t = 0 frame) overlaps with positive area: none if it misses
/// the layer, one colour if inside one checker cell, both otherwise.
fn layer_cells(layer: &Layer, fp: &Rect, ids: [usize; 2]) -> [Option<usize>; 2] {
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
fn layer_lines_crossing(layer: &Layer, fp: &Rect, axis: usize) -> usize {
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
fn layer_edges(l: &Layer, axis: usize, lo: f64, hi: f64) -> Vec<f64> {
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
