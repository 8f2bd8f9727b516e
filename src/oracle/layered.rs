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

use super::area::{LensRect, convex_polygon_rect_area, ellipse_rect_area};
use glam::DVec2;

/// Number of moment components carried per evaluation: `E[L^p]`, `p = 1..4`, for R, G, B.
pub const MOMENTS: usize = 12;

/// Index of moment `p` (1..=4) of channel `c` (0..3) in a moments array.
#[must_use]
pub const fn moment_index(channel: usize, power: usize) -> usize {
    channel * 4 + power - 1
}

/// The aperture in the lens plane (metres, centred on the optical axis, `+x` = camera right).
#[derive(Debug, Clone, PartialEq)]
pub enum ApertureGeom {
    /// An ellipse with semi-axes `rx_m`, `ry_m` (a disk when equal).
    Ellipse { rx_m: f64, ry_m: f64 },
    /// A convex polygon, vertices counter-clockwise, metres.
    Polygon { vertices_m: Vec<DVec2> },
}

impl ApertureGeom {
    /// A disk of radius `radius_m`.
    #[must_use]
    pub fn disk(radius_m: f64) -> Self {
        ApertureGeom::Ellipse {
            rx_m: radius_m,
            ry_m: radius_m,
        }
    }

    /// Area, metres².
    #[must_use]
    pub fn area_m2(&self) -> f64 {
        match self {
            ApertureGeom::Ellipse { rx_m, ry_m } => std::f64::consts::PI * rx_m * ry_m,
            ApertureGeom::Polygon { vertices_m } => super::area::polygon_area(vertices_m).abs(),
        }
    }

    /// Tight axis-aligned bounds.
    #[must_use]
    pub fn bounds(&self) -> LensRect {
        match self {
            ApertureGeom::Ellipse { rx_m, ry_m } => LensRect {
                x0: -rx_m,
                x1: *rx_m,
                y0: -ry_m,
                y1: *ry_m,
            },
            ApertureGeom::Polygon { vertices_m } => vertices_m.iter().fold(
                LensRect {
                    x0: f64::INFINITY,
                    x1: f64::NEG_INFINITY,
                    y0: f64::INFINITY,
                    y1: f64::NEG_INFINITY,
                },
                |b, v| LensRect {
                    x0: b.x0.min(v.x),
                    x1: b.x1.max(v.x),
                    y0: b.y0.min(v.y),
                    y1: b.y1.max(v.y),
                },
            ),
        }
    }

    /// Exact area of aperture ∩ `r`, metres².
    #[must_use]
    pub fn area_in_rect_m2(&self, r: &LensRect) -> f64 {
        match self {
            ApertureGeom::Ellipse { rx_m, ry_m } => ellipse_rect_area(*rx_m, *ry_m, r),
            ApertureGeom::Polygon { vertices_m } => convex_polygon_rect_area(vertices_m, r),
        }
    }

    /// Whether `p` lies in the closed aperture.
    #[must_use]
    pub fn contains(&self, p: DVec2) -> bool {
        match self {
            ApertureGeom::Ellipse { rx_m, ry_m } => {
                (p.x / rx_m).powi(2) + (p.y / ry_m).powi(2) <= 1.0
            }
            ApertureGeom::Polygon { vertices_m } => {
                let n = vertices_m.len();
                (0..n).all(|i| {
                    (vertices_m[(i + 1) % n] - vertices_m[i]).perp_dot(p - vertices_m[i]) >= 0.0
                })
            }
        }
    }

    /// The same aperture scaled by `s` about the axis.
    #[must_use]
    pub fn scaled(&self, s: f64) -> Self {
        match self {
            ApertureGeom::Ellipse { rx_m, ry_m } => ApertureGeom::Ellipse {
                rx_m: rx_m * s,
                ry_m: ry_m * s,
            },
            ApertureGeom::Polygon { vertices_m } => ApertureGeom::Polygon {
                vertices_m: vertices_m.iter().map(|v| *v * s).collect(),
            },
        }
    }
}

/// Where the ray from each lens point is aimed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FocusSurfaceKind {
    /// The plane `z = S1` (a thin lens; Mitsuba, pbrt, Cycles).
    #[default]
    Plane,
    /// The sphere `|p| = S1` about the lens centre (the shader shortcut).
    Sphere,
}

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
    pub focus_surface: FocusSurfaceKind,
    /// The aperture, metres in the lens plane.
    pub aperture: ApertureGeom,
    /// Shutter time density; `None` = an instantaneous exposure at t = 0 s.
    pub time: Option<TimeDensity>,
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
    /// Depth `S1'` at which the chief ray through film point `q` meets the focus surface.
    #[must_use]
    pub fn focal_depth_m(&self, q: DVec2) -> f64 {
        match self.focus_surface {
            FocusSurfaceKind::Plane => self.focus_distance_m,
            FocusSurfaceKind::Sphere => {
                let d = self.sensor_distance_m;
                self.focus_distance_m * d / (q.length_squared() + d * d).sqrt()
            }
        }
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
        color0: [f64; 3],
        color1: [f64; 3],
        size_m: f64,
        parity: i64,
    },
}

impl LayerEmission {
    fn max_radiance(&self) -> f64 {
        let m = |c: &[f64; 3]| c.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        match self {
            LayerEmission::Uniform(c) => m(c),
            LayerEmission::Checkerboard { color0, color1, .. } => m(color0).max(m(color1)),
        }
    }
}

/// One fronto-parallel rectangle at a fixed depth, moving parallel to the sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Axial depth `z`, metres, `> 0`.
    pub depth_m: f64,
    /// Rectangle in camera `(x, y)` at time 0, metres.
    pub rect_m: LensRect,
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

    fn rect_at(&self, t_s: f64) -> LensRect {
        let o = self.velocity_m_per_s * t_s;
        LensRect {
            x0: self.rect_m.x0 + o.x,
            x1: self.rect_m.x1 + o.x,
            y0: self.rect_m.y0 + o.y,
            y1: self.rect_m.y1 + o.y,
        }
    }
    fn centre_at(&self, t_s: f64) -> DVec2 {
        DVec2::new(
            0.5 * (self.rect_m.x0 + self.rect_m.x1),
            0.5 * (self.rect_m.y0 + self.rect_m.y1),
        ) + self.velocity_m_per_s * t_s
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
    /// Layers, sorted by increasing depth (strictly).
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

    /// Film positions (pixels, along `axis`: 0 = x, 1 = y) in `(lo, hi)` where the integrand may
    /// have a kink or jump, for the layers not moving along `axis` (at time `t_s`) under a plane focus (`k` constant over the film):
    /// a layer edge or checker line `e` crosses an aperture extreme coordinate `a` in lens space at
    /// film `q = (e − k·a)·d/z`, and two layers' edges cross each other where
    /// `(e₁ − q·z₁/d)/k₁ = (e₂ − q·z₂/d)/k₂`. Splitting the quadrature there keeps it fast.
    #[must_use]
    pub fn film_breakpoints_px(&self, axis: usize, lo: f64, hi: f64, t_s: f64) -> Vec<f64> {
        let cam = &self.camera;
        if cam.focus_surface != FocusSurfaceKind::Plane {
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
        let ap = aperture_coords(&cam.aperture, axis);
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
                for ea in rect_edges(&a.rect_m, axis) {
                    for eb in rect_edges(&b.rect_m, axis) {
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
                let ap = aperture_coords(&cam.aperture, axis);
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

    /// Aperture-averaged moments `E_L[L^p]`, `p = 1..4` (see [`moment_index`]), at film position
    /// `(px, py)` pixels and time `t_s`: exact areas, no sampling.
    #[must_use]
    pub fn lens_moments(&self, px: f64, py: f64, t_s: f64) -> [f64; MOMENTS] {
        let mut scratch = Scratch::default();
        self.lens_moments_with(px, py, t_s, [0.0; 3], &mut scratch)
    }

    pub(crate) fn lens_moments_with(
        &self,
        px: f64,
        py: f64,
        t_s: f64,
        shift: [f64; 3],
        s: &mut Scratch,
    ) -> [f64; MOMENTS] {
        let cam = &self.camera;
        let q = cam.film_point_m(px, py);
        let s1 = cam.focal_depth_m(q);
        let bounds = cam.aperture.bounds();
        let ap_area = cam.aperture.area_m2();
        let mut acc = [0.0; MOMENTS];
        let mut covered_area = 0.0;
        s.covered.clear();
        for layer in &self.layers {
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
                    p.subtract_into(c, &mut s.next);
                }
                std::mem::swap(&mut s.pieces, &mut s.next);
                if s.pieces.is_empty() {
                    break;
                }
            }
            for p in &s.pieces {
                covered_area += add_piece(&cam.aperture, layer, p, m, k, t_s, shift, &mut acc);
            }
            s.covered.extend_from_slice(&s.pieces);
        }
        let bg_area = (ap_area - covered_area).max(0.0);
        add_radiance(&mut acc, bg_area, &self.background, shift);
        for a in &mut acc {
            *a /= ap_area;
        }
        acc
    }
}

/// Lens-plane coordinates along `axis` where the aperture's outline has a vertex or an extreme.
fn aperture_coords(ap: &ApertureGeom, axis: usize) -> Vec<f64> {
    match ap {
        ApertureGeom::Ellipse { rx_m, ry_m } => {
            let r = if axis == 0 { *rx_m } else { *ry_m };
            vec![-r, r]
        }
        ApertureGeom::Polygon { vertices_m } => vertices_m.iter().map(|v| v[axis]).collect(),
    }
}

fn rect_edges(r: &LensRect, axis: usize) -> [f64; 2] {
    if axis == 0 {
        [r.x0, r.x1]
    } else {
        [r.y0, r.y1]
    }
}

/// The layer's edges and checker lines along `axis` (at t = 0) within `[lo, hi]`, metres.
fn layer_edges(l: &Layer, axis: usize, lo: f64, hi: f64) -> Vec<f64> {
    let [a, b] = rect_edges(&l.rect_m, axis);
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

/// Reusable buffers for [`LayeredScene::lens_moments_with`].
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    covered: Vec<LensRect>,
    pieces: Vec<LensRect>,
    next: Vec<LensRect>,
}

/// The lens-space preimage `(R − m)/k` of camera rectangle `r`, clipped to `bounds`; `None` if empty.
fn lens_space_rect(r: &LensRect, m: DVec2, k: f64, bounds: &LensRect) -> Option<LensRect> {
    let lens = if k.abs() < IN_FOCUS_K {
        // In focus: every lens point hits the same point m.
        if r.contains(m) { *bounds } else { return None }
    } else {
        let (ax, bx) = ((r.x0 - m.x) / k, (r.x1 - m.x) / k);
        let (ay, by) = ((r.y0 - m.y) / k, (r.y1 - m.y) / k);
        LensRect {
            x0: ax.min(bx),
            x1: ax.max(bx),
            y0: ay.min(by),
            y1: ay.max(by),
        }
    };
    let c = lens.intersect(bounds);
    (!c.is_empty()).then_some(c)
}

/// Add `area·(L − shift)^p`, p = 1..4 (a shift by the pixel mean gives central moments directly,
/// without the cancellation of `E[L²] − E[L]²`).
fn add_radiance(acc: &mut [f64; MOMENTS], area: f64, l: &[f64; 3], shift: [f64; 3]) {
    if area <= 0.0 {
        return;
    }
    for (c, &v) in l.iter().enumerate() {
        let v = v - shift[c];
        let v2 = v * v;
        acc[moment_index(c, 1)] += area * v;
        acc[moment_index(c, 2)] += area * v2;
        acc[moment_index(c, 3)] += area * v2 * v;
        acc[moment_index(c, 4)] += area * v2 * v2;
    }
}

/// Add the radiance of one visible lens-space piece of `layer`; returns its area inside the aperture.
#[allow(clippy::too_many_arguments)]
fn add_piece(
    ap: &ApertureGeom,
    layer: &Layer,
    p: &LensRect,
    m: DVec2,
    k: f64,
    t_s: f64,
    shift: [f64; 3],
    acc: &mut [f64; MOMENTS],
) -> f64 {
    match &layer.emission {
        LayerEmission::Uniform(c) => {
            let a = ap.area_in_rect_m2(p);
            add_radiance(acc, a, c, shift);
            a
        }
        LayerEmission::Checkerboard {
            color0,
            color1,
            size_m,
            parity,
        } => {
            if k.abs() < IN_FOCUS_K {
                let a = ap.area_in_rect_m2(p);
                add_radiance(acc, a, &layer.radiance_at(m, t_s), shift);
                return a;
            }
            // Lens-space grid: origin (c − m)/k, spacing s/|k|. Flipping both axes (k < 0) maps cell
            // (a, b) to (−a−1, −b−1), which keeps the parity of a + b.
            let origin = (layer.centre_at(t_s) - m) / k;
            let step = size_m / k.abs();
            let ia0 = ((p.x0 - origin.x) / step).floor() as i64;
            let ia1 = ((p.x1 - origin.x) / step).floor() as i64;
            let ib0 = ((p.y0 - origin.y) / step).floor() as i64;
            let ib1 = ((p.y1 - origin.y) / step).floor() as i64;
            let mut total = 0.0;
            for a in ia0..=ia1 {
                for b in ib0..=ib1 {
                    let cell = LensRect {
                        x0: origin.x + a as f64 * step,
                        x1: origin.x + (a + 1) as f64 * step,
                        y0: origin.y + b as f64 * step,
                        y1: origin.y + (b + 1) as f64 * step,
                    }
                    .intersect(p);
                    if cell.is_empty() {
                        continue;
                    }
                    let area = ap.area_in_rect_m2(&cell);
                    let colour = if (a + b + parity).rem_euclid(2) == 0 {
                        color0
                    } else {
                        color1
                    };
                    add_radiance(acc, area, colour, shift);
                    total += area;
                }
            }
            total
        }
    }
}
