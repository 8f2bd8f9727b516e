//! Pixels whose reachable layers move in any direction in their planes (oblique motion), each at
//! its own velocity or at rest, in closed form (`papers/layered-oracle.md` §4, "Oblique motion").
//!
//! At a lens point `L` the time integral `b(L) = ∫w(t)·a(L, t)dt` is exact: the film `x` lines are
//! `c₀ + c₁·L_x + g·t`, the `y` lines `c₀ + c₁·L_y + g·t`, and between the shutter's knots and the
//! times at which two lines of one axis swap, `w·a` is a cubic in `t` (2-point Gauss–Legendre). The
//! swap times are affine in `L_x` or in `L_y`, so `b` is a polynomial on each face of the
//! arrangement of the lens lines where two of those times (or one and a knot) coincide: vertical,
//! horizontal and slanted lines. A face's polynomial has degree ≤ 4 in one coordinate and ≤ 1 in
//! the other (monomials `L_xⁱL_yʲ`, `i + j ≤ 5`). Over a convex polygon aperture the integral is
//! then exact by a sweep along `L_x`: between the `L_x` of the arrangement's vertices inside the
//! polygon, `∫b dL_y` is a polynomial of degree ≤ 6 in `L_x` (4-point Gauss–Legendre), and at each
//! node `b` is a polynomial of degree ≤ 4 in `L_y` between the lines' crossings (3-point rule).
//! Elliptical apertures and rounded blades take an inscribed polygon `P ⊂ Q`: the error is at most
//! `(1 − |P|/|Q|)` times the oscillation of `b` over `Q` ([`oscillation`]), which is 0 when every
//! reachable layer is in focus.

use super::image::PROBABILITY_FLOOR;
use super::layered::{IN_FOCUS_K, Layer, LayeredScene, Outcomes, TimeDensity};
use super::lens_cells::{Buffers, Exact, LensCells, MovingPixel};
use super::rounded_cells::inscribed_aperture;
use super::sweep_events::{SweptLine, time_breaks};
use crate::geometry::Rect;
use glam::DVec2;

/// Gauss–Legendre on `[0, 1]`, 3 points (exact to degree 5).
const GL3: [(f64, f64); 3] = [
    (0.112_701_665_379_258_31, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Gauss–Legendre on `[0, 1]`, 4 points (exact to degree 7).
const GL4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// The most lens-plane lines (swap coincidences and aperture edges) and `L_x` events the closed
/// form takes on; past them the pixel is left to the adaptive quadrature.
const MAX_LENS_LINES: usize = 600;
const MAX_LENS_EVENTS: usize = 3000;

/// The most vertices of the polygon inscribed in an ellipse (doubling from 8).
const MAX_ELLIPSE_VERTICES: u32 = 512;

/// Rounding allowance per film-area chain, in units of `u` (as `lens_cells`).
const ROUNDING_STEPS: f64 = 64.0;

/// `u`, the unit roundoff of f64.
const U: f64 = 0.5 * f64::EPSILON;

/// A swap of two lines of one axis: `α·L + β·t = γ` (`L` that axis's lens coordinate, metres;
/// `t` seconds), with a bound on the residual of its computed coefficients over the pixel's
/// lens box and exposure.
#[derive(Debug, Clone, Copy)]
struct Swap {
    alpha: f64,
    beta: f64,
    gamma: f64,
    residual: f64,
}

impl Swap {
    fn new(a: &SweptLine, b: &SweptLine, l_max: f64, t_max: f64) -> Self {
        let (alpha, beta, gamma) = (a.c1 - b.c1, a.g - b.g, b.c0 - a.c0);
        // 3u per input coefficient's magnitude, u for the difference (as `sweep_events`).
        let residual = 3.0
            * U
            * ((a.c0.abs() + b.c0.abs())
                + (a.c1.abs() + b.c1.abs()) * l_max
                + (a.g.abs() + b.g.abs()) * t_max)
            + 2.0 * U * (gamma.abs() + (beta * t_max).abs() + (alpha * l_max).abs());
        Self {
            alpha,
            beta,
            gamma,
            residual,
        }
    }

    /// The swap time at lens coordinate `l` (`β ≠ 0`).
    fn time_at(&self, l: f64) -> f64 {
        (self.gamma - self.alpha * l) / self.beta
    }
}

/// A lens-plane line `a·L_x + b·L_y = c`, where it matters for `L_x` in `range`, with a bound on
/// the residual of its computed coefficients over the lens box.
#[derive(Debug, Clone, Copy)]
struct LensLine {
    a: f64,
    b: f64,
    c: f64,
    range: [f64; 2],
    residual: f64,
    edge: bool,
}

impl LensLine {
    fn y_at(&self, lx: f64) -> f64 {
        (self.c - self.a * lx) / self.b
    }
}

/// The swaps of every pair of `lines` (one axis), split into those at a time affine in `L` and the
/// lens coordinates of those at a fixed `L` (equal speeds, different slopes).
fn swaps(lines: &[SweptLine], l_max: f64, t_max: f64) -> (Vec<Swap>, Vec<(f64, f64)>) {
    let (mut timed, mut fixed) = (Vec::new(), Vec::new());
    for (i, a) in lines.iter().enumerate() {
        for b in &lines[i + 1..] {
            let s = Swap::new(a, b, l_max, t_max);
            if s.beta != 0.0 {
                timed.push(s);
            } else if s.alpha != 0.0 {
                let l = s.gamma / s.alpha;
                fixed.push((l, 2.0 * (s.residual + U * s.gamma.abs()) / s.alpha.abs()));
            }
        }
    }
    (timed, fixed)
}

/// The lens lines and vertical events (`L_x`, displacement bound) of a pixel.
struct Arrangement {
    lines: Vec<LensLine>,
    vertical: Vec<(f64, f64)>,
}

/// A vertical line `a·L_x = c` as an event, if `a ≠ 0`.
fn vertical_event(a: f64, c: f64, residual: f64) -> Option<(f64, f64)> {
    (a != 0.0).then(|| (c / a, 2.0 * (residual + U * c.abs()) / a.abs()))
}

/// Every line of the lens plane across which the order of two time breaks (swap times of either
/// axis, knots) changes, inside the exposure (`papers/layered-oracle.md` §4, "Oblique motion").
fn arrangement(
    x_lines: &[SweptLine],
    y_lines: &[SweptLine],
    knots_s: &[f64],
    bounds: &Rect,
) -> Option<Arrangement> {
    let [t0, t1] = [knots_s[0], knots_s[knots_s.len() - 1]];
    let t_max = t0.abs().max(t1.abs());
    let lx_max = bounds.min.x.abs().max(bounds.max.x.abs());
    let ly_max = bounds.min.y.abs().max(bounds.max.y.abs());
    let (sx, fx) = swaps(x_lines, lx_max, t_max);
    let (sy, fy) = swaps(y_lines, ly_max, t_max);
    let span = t1 - t0;
    let in_exposure = |t: f64| t >= t0 - 1e-9 * span && t <= t1 + 1e-9 * span;
    let mut out = Arrangement {
        lines: Vec::new(),
        vertical: fx,
    };
    let full = [f64::NEG_INFINITY, f64::INFINITY];
    // Equal speeds along y: a fixed L_y (its displacement bound, doubled, as the residual).
    out.lines.extend(fy.into_iter().map(|(l, d)| LensLine {
        a: 0.0,
        b: 1.0,
        c: l,
        range: full,
        residual: 0.5 * d,
        edge: false,
    }));
    // Knot levels and pairs within one axis: vertical (x) and horizontal (y) lines.
    for (axis, timed) in [(0, &sx), (1, &sy)] {
        let l_max = if axis == 0 { lx_max } else { ly_max };
        let add = |a: f64, c: f64, residual: f64, out: &mut Arrangement| {
            if a == 0.0 {
                return;
            }
            if axis == 0 {
                out.vertical.extend(vertical_event(a, c, residual));
            } else {
                out.lines.push(LensLine {
                    a: 0.0,
                    b: a,
                    c,
                    range: full,
                    residual,
                    edge: false,
                });
            }
        };
        for (i, p) in timed.iter().enumerate() {
            for &tj in knots_s {
                let residual = p.residual + 2.0 * U * (p.beta * tj).abs();
                add(p.alpha, p.gamma - p.beta * tj, residual, &mut out);
            }
            for q in &timed[i + 1..] {
                let a = q.beta * p.alpha - p.beta * q.alpha;
                let c = q.beta * p.gamma - p.beta * q.gamma;
                if a == 0.0 || !in_exposure(p.time_at(c / a)) {
                    continue;
                }
                let residual = q.beta.abs() * p.residual
                    + p.beta.abs() * q.residual
                    + 4.0
                        * U
                        * ((q.beta * p.alpha).abs() * l_max + (p.beta * q.alpha).abs() * l_max)
                    + 4.0 * U * ((q.beta * p.gamma).abs() + (p.beta * q.gamma).abs());
                add(a, c, residual, &mut out);
            }
        }
    }
    add_slanted(&mut out, &sx, &sy, [t0, t1], [lx_max, ly_max])?;
    Some(out)
}

/// The lines where an `x` swap happens at the time of a `y` swap, slanted (or vertical or
/// horizontal when one of the two times is constant), into `out`; `None` past the budget.
fn add_slanted(
    out: &mut Arrangement,
    sx: &[Swap],
    sy: &[Swap],
    [t0, t1]: [f64; 2],
    [lx_max, ly_max]: [f64; 2],
) -> Option<()> {
    let span = t1 - t0;
    let in_exposure = |t: f64| t >= t0 - 1e-9 * span && t <= t1 + 1e-9 * span;
    let full = [f64::NEG_INFINITY, f64::INFINITY];
    for p in sx {
        let range = if p.alpha == 0.0 {
            if !in_exposure(p.gamma / p.beta) {
                continue;
            }
            full
        } else {
            // τ(L_x) ∈ [t0, t1], widened a little (an extra event is harmless).
            let (la, lb) = (
                (p.gamma - p.beta * t0) / p.alpha,
                (p.gamma - p.beta * t1) / p.alpha,
            );
            let pad = 1e-9 * (la - lb).abs().max(lx_max);
            [la.min(lb) - pad, la.max(lb) + pad]
        };
        for q in sy {
            let (a, b) = (q.beta * p.alpha, -p.beta * q.alpha);
            let c = q.beta * p.gamma - p.beta * q.gamma;
            let residual = q.beta.abs() * p.residual
                + p.beta.abs() * q.residual
                + 4.0 * U * (a.abs() * lx_max + b.abs() * ly_max + (q.beta * p.gamma).abs())
                + 4.0 * U * (p.beta * q.gamma).abs();
            if b == 0.0 {
                if a != 0.0 && in_exposure(q.gamma / q.beta) {
                    out.vertical.extend(vertical_event(a, c, residual));
                }
                continue;
            }
            if a == 0.0 && !in_exposure(p.gamma / p.beta) {
                continue;
            }
            out.lines.push(LensLine {
                a,
                b,
                c,
                range,
                residual,
                edge: false,
            });
        }
        if out.lines.len() > MAX_LENS_LINES {
            return None;
        }
    }
    Some(())
}

/// The aperture polygon's edges as lens lines (the inside on the left of `a → b`).
fn edge_lines(poly: &[DVec2]) -> Vec<LensLine> {
    let n = poly.len();
    (0..n)
        .filter_map(|i| {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            let (a, b) = (q.y - p.y, p.x - q.x);
            let c = a * p.x + b * p.y;
            (b != 0.0).then(|| LensLine {
                a,
                b,
                c,
                range: [p.x.min(q.x), p.x.max(q.x)],
                residual: 4.0 * U * ((a * p.x).abs() + (b * p.y).abs() + c.abs()),
                edge: true,
            })
        })
        .collect()
}

/// Whether `p` lies in the convex polygon (CCW) up to `margin` metres.
fn inside(poly: &[DVec2], p: DVec2, margin: f64) -> bool {
    let n = poly.len();
    (0..n).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let e = b - a;
        e.perp_dot(p - a) >= -margin * e.length()
    })
}

/// The `L_y` range of the polygon at `L_x` (`None` outside its `x` range).
fn y_range(poly: &[DVec2], lx: f64) -> Option<[f64; 2]> {
    let n = poly.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (x0, x1) = (p.x.min(q.x), p.x.max(q.x));
        if lx < x0 || lx > x1 {
            continue;
        }
        let ys = if x1 > x0 {
            let y = p.y + (q.y - p.y) * (lx - p.x) / (q.x - p.x);
            [y, y]
        } else {
            [p.y, q.y]
        };
        for y in ys {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    (lo <= hi).then_some([lo, hi])
}

/// The sorted `L_x` events inside the polygon: its vertices, the vertical lines, and the crossings
/// of two lens lines (or a line and an edge) inside it; with the largest displacement bound.
fn lens_x_events(poly: &[DVec2], arr: &Arrangement, edges: &[LensLine]) -> Option<(Vec<f64>, f64)> {
    let (x_lo, x_hi) = poly
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v.x), b.max(v.x))
        });
    let extent = poly.iter().fold(0.0_f64, |m, v| m.max(v.length()));
    let margin = 1e-9 * extent;
    let mut out: Vec<f64> = poly.iter().map(|v| v.x).collect();
    let mut shift = 0.0_f64;
    for &(l, d) in &arr.vertical {
        if l > x_lo && l < x_hi {
            out.push(l);
            shift = shift.max(d);
        }
    }
    let all: Vec<&LensLine> = arr.lines.iter().chain(edges).collect();
    let within = |r: [f64; 2], x: f64| x >= r[0] - margin && x <= r[1] + margin;
    for (i, p) in all.iter().enumerate() {
        for q in &all[i + 1..] {
            if p.edge && q.edge {
                continue;
            }
            let det = p.a * q.b - q.a * p.b;
            if det == 0.0 {
                continue;
            }
            let lx = (p.c * q.b - q.c * p.b) / det;
            let ly = (p.a * q.c - q.a * p.c) / det;
            if !(within(p.range, lx) && within(q.range, lx) && lx > x_lo && lx < x_hi) {
                continue;
            }
            if !inside(poly, DVec2::new(lx, ly), margin) {
                continue;
            }
            let d = (q.b.abs() * p.residual + p.b.abs() * q.residual) / det.abs()
                + 4.0 * U * ((p.c * q.b).abs() + (q.c * p.b).abs()) / det.abs();
            out.push(lx);
            shift = shift.max(2.0 * d);
            if out.len() > MAX_LENS_EVENTS {
                return None;
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    Some((out, shift))
}

/// What the rounding bound collects over the cubature.
#[derive(Default)]
struct Tally {
    nodes: usize,
    time_pieces: usize,
    y_shift_m: f64,
    t_shift_s: f64,
}

/// The pixel's exposure and lines, and the film-area evaluator.
struct Pixel<'c, 'a> {
    cells: &'c LensCells<'a>,
    time: &'c TimeDensity,
    knots_s: Vec<f64>,
    x_lines: Vec<SweptLine>,
    y_lines: Vec<SweptLine>,
}

impl Pixel<'_, '_> {
    /// `b(L) = ∫w(t)·a(L, t)dt` into `out` (cleared), exact between the time breaks.
    fn node_value(&self, l: DVec2, carried: (&Outcomes, &[u32]), out: &mut [f64], s: &mut Work) {
        let (o, local) = carried;
        out.iter_mut().for_each(|v| *v = 0.0);
        let dx = time_breaks(&self.x_lines, l.x, &self.knots_s, &mut s.bx);
        let dy = time_breaks(&self.y_lines, l.y, &self.knots_s, &mut s.by);
        s.tally.t_shift_s = s.tally.t_shift_s.max(dx).max(dy);
        s.breaks.clear();
        s.breaks.extend_from_slice(&s.bx);
        s.breaks.extend_from_slice(&s.by);
        s.breaks.sort_by(f64::total_cmp);
        s.breaks.dedup();
        s.tally.time_pieces = s.tally.time_pieces.max(s.breaks.len() - 1);
        let node = 0.5 / 3.0_f64.sqrt();
        for i in 0..s.breaks.len() - 1 {
            let (a, b) = (s.breaks[i], s.breaks[i + 1]);
            let (mid, len) = (0.5 * (a + b), b - a);
            if len <= 0.0 {
                continue;
            }
            for t in [mid - node * len, mid + node * len] {
                s.area.iter_mut().for_each(|v| *v = 0.0);
                self.cells
                    .film_measures_at(l, t, local, o.background, &mut s.area, &mut s.buffers);
                let wt = 0.5 * len * self.time.pdf(t);
                for (v, a) in out.iter_mut().zip(&s.area) {
                    *v += wt * a;
                }
            }
        }
        s.tally.nodes += 1;
    }
}

/// Scratch space of the cubature.
#[derive(Default)]
struct Work {
    bx: Vec<f64>,
    by: Vec<f64>,
    breaks: Vec<f64>,
    area: Vec<f64>,
    value: Vec<f64>,
    ys: Vec<f64>,
    buffers: Buffers,
    tally: Tally,
}

/// `∫_P b(L) dL` (metres² × probability) over the convex polygon `poly`, exact between the events.
fn integrate_polygon(
    px: &Pixel<'_, '_>,
    poly: &[DVec2],
    arr: &Arrangement,
    carried: (&Outcomes, &[u32]),
    dim: usize,
    s: &mut Work,
) -> Option<(Vec<f64>, f64)> {
    let edges = edge_lines(poly);
    let (events, x_shift) = lens_x_events(poly, arr, &edges)?;
    let mut sum = vec![0.0; dim];
    s.area = vec![0.0; dim];
    s.value = vec![0.0; dim];
    let mut value = std::mem::take(&mut s.value);
    for w in events.windows(2) {
        let len = w[1] - w[0];
        if len <= 0.0 {
            continue;
        }
        for &(gx, wx) in &GL4 {
            let lx = w[0] + gx * len;
            let Some([lo, hi]) = y_range(poly, lx) else {
                continue;
            };
            s.ys.clear();
            s.ys.extend([lo, hi]);
            for line in &arr.lines {
                if line.b == 0.0 || lx < line.range[0] || lx > line.range[1] {
                    continue;
                }
                let ly = line.y_at(lx);
                if ly > lo && ly < hi {
                    s.ys.push(ly);
                    let d = (line.residual + 2.0 * U * (line.c.abs() + (line.a * lx).abs()))
                        / line.b.abs();
                    s.tally.y_shift_m = s.tally.y_shift_m.max(2.0 * d);
                }
            }
            s.ys.sort_by(f64::total_cmp);
            s.ys.dedup();
            let ys = std::mem::take(&mut s.ys);
            for v in ys.windows(2) {
                let dy = v[1] - v[0];
                for &(gy, wy) in &GL3 {
                    let l = DVec2::new(lx, v[0] + gy * dy);
                    px.node_value(l, carried, &mut value, s);
                    let weight = wx * len * wy * dy;
                    for (acc, b) in sum.iter_mut().zip(&value) {
                        *acc += weight * b;
                    }
                }
            }
            s.ys = ys;
        }
    }
    Some((sum, x_shift))
}

/// The bound on `|b(L) − b(L')|` over the lens box `bounds` (at most 1): every film line moves by
/// `|c₁|` pixels per metre of its lens coordinate over a pixel side of length 1, so the film area of
/// any outcome changes by at most `Σ|c₁|·ΔL` (papers/layered-oracle.md §4, "Oblique motion").
fn oscillation(x_lines: &[SweptLine], y_lines: &[SweptLine], bounds: &Rect) -> f64 {
    let slopes = |lines: &[SweptLine]| lines.iter().map(|l| l.c1.abs()).sum::<f64>();
    let size = bounds.size();
    (slopes(x_lines) * size.x + slopes(y_lines) * size.y).min(1.0)
}

/// The closed form of moving pixel `at` whose `reachable` layers (indices into `scene.layers`,
/// near to far) each move at their own velocity in their plane (or rest) during the row's exposure
/// `time`; `None` outside the class (sphere focus, past the event budget). It takes the swept
/// class too (the tests compare the two there); the oracle leaves that class to the swept form
/// ([`in_swept_class`]). Returns the
/// probabilities, their proven bound, and whether the bound stayed above
/// `tolerance·PROBABILITY_FLOOR` with an inscribed polygon (the pixel is then a loose bound).
pub(crate) fn oblique_pixel(pixel: MovingPixel<'_>, tolerance: f64) -> Option<(Exact, bool)> {
    let MovingPixel {
        scene,
        reachable,
        outcomes,
        time,
        ..
    } = pixel;
    let (local, dim) = pixel.carried;
    let cam = &scene.camera;
    let pitch = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
    let layers: Vec<Layer> = reachable
        .iter()
        .map(|&li| scene.layers[li].at_time(0.0))
        .collect();
    let speeds: Vec<DVec2> = reachable
        .iter()
        .map(|&li| {
            let l = &scene.layers[li];
            let alpha = cam.sensor_distance_m / (l.depth_m * pitch);
            // Film y runs down the image.
            DVec2::new(alpha * l.velocity_m_per_s.x, -alpha * l.velocity_m_per_s.y)
        })
        .collect();
    let ids: Vec<[usize; 2]> = reachable.iter().map(|&li| outcomes.layer_ids[li]).collect();
    let bounds = cam.aperture_bounds_m();
    let frame = |aperture_scene: &LayeredScene| {
        LensCells::oblique(
            aperture_scene,
            bounds,
            &layers,
            &ids,
            &speeds,
            pixel.at,
            time,
        )
    };
    let target = tolerance * PROBABILITY_FLOOR;
    if cam.aperture.vertices().is_some() {
        let cells = frame(scene)?;
        return Some((
            integrate(&cells, time, outcomes, local, dim, &layers, cam)?,
            false,
        ));
    }
    // An inscribed polygon: the error is its gap times b's oscillation over the aperture.
    let mut vertices = 8;
    loop {
        let (aperture, gap) = inscribed_aperture(&cam.aperture, vertices)?;
        let mut polygon = scene.clone();
        polygon.camera.aperture = aperture;
        let cells = frame(&polygon)?;
        let (x_lines, y_lines) = (cells.lines_along(0)?, cells.lines_along(1)?);
        let spread = oscillation(&x_lines, &y_lines, &bounds) + snapped(&layers, cam, &cells);
        let excess = gap.max(0.0) * spread.min(1.0);
        let last = vertices >= MAX_ELLIPSE_VERTICES
            || (cam.aperture.rounded().is_some() && vertices >= 64);
        if excess <= 0.5 * target || last {
            let mut e = integrate(&cells, time, outcomes, local, dim, &layers, cam)?;
            e.bound += excess;
            let saturated = e.bound > target;
            return Some((e, saturated));
        }
        vertices *= 2;
    }
}

/// Whether the swept closed form (motion along `x`, or along `y` through the transpose) takes the
/// pixel's class: then this form leaves it alone, whatever that one's bound.
pub(crate) fn in_swept_class(scene: &LayeredScene, reachable: &[usize]) -> bool {
    let a = &scene.camera.aperture;
    let v = || {
        reachable
            .iter()
            .map(|&li| scene.layers[li].velocity_m_per_s)
    };
    let along_x = v().all(|v| v.y == 0.0);
    let along_y = v().all(|v| v.x == 0.0);
    let transposable = a.vertices().is_some() || a.squeeze() == 1.0;
    a.rounded().is_none() && (along_x || along_y && transposable)
}

/// The change of `b` allowed for layers whose defocus was snapped to 0 (`|k| < IN_FOCUS_K`): their
/// lines' true lens slopes are at most `IN_FOCUS_K·d/(z·pitch)` pixels per metre.
fn snapped(layers: &[Layer], cam: &super::layered::LayeredCamera, cells: &LensCells<'_>) -> f64 {
    let pitch = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
    let extent = cells.lens_bounds().size().max_element();
    let lines = cells.line_count() as f64;
    layers
        .iter()
        .filter(|l| {
            let k = 1.0 - l.depth_m / cam.focus_distance_m;
            k != 0.0 && k.abs() < IN_FOCUS_K
        })
        .map(|l| lines * IN_FOCUS_K * cam.sensor_distance_m / (l.depth_m * pitch) * extent)
        .sum()
}

/// The cubature over the cells' polygon aperture, normalised, with its bound.
fn integrate(
    cells: &LensCells<'_>,
    time: &TimeDensity,
    outcomes: &Outcomes,
    local: &[u32],
    dim: usize,
    layers: &[Layer],
    cam: &super::layered::LayeredCamera,
) -> Option<Exact> {
    let poly = cells.polygon()?.to_vec();
    let mut knots_s: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
    knots_s.dedup();
    let px = Pixel {
        cells,
        time,
        knots_s,
        x_lines: cells.lines_along(0)?,
        y_lines: cells.lines_along(1)?,
    };
    let arr = arrangement(&px.x_lines, &px.y_lines, &px.knots_s, &cells.lens_bounds())?;
    let mut s = Work::default();
    // One slot per carried outcome and one for area on outcomes not carried.
    let (mut p, x_shift) = integrate_polygon(&px, &poly, &arr, (outcomes, local), dim + 1, &mut s)?;
    let area = cells.aperture_area_m2();
    p.iter_mut().for_each(|v| *v /= area);
    let missed = p.pop().unwrap_or(0.0);
    let bound = rounding(&px, &poly, cells, &s.tally, x_shift) + snapped(layers, cam, cells);
    Some(Exact {
        probabilities: p,
        bound,
        missed,
    })
}

/// The rounding bound of [`integrate`] (`papers/layered-oracle.md` §4, "Oblique motion"): the
/// node values' chains, the positive-weight cubature's sum, the misplaced events and time breaks
/// (twice the slope times the displacement over the pieces they bound), and the polygon's outline.
fn rounding(
    px: &Pixel<'_, '_>,
    poly: &[DVec2],
    cells: &LensCells<'_>,
    tally: &Tally,
    x_shift_m: f64,
) -> f64 {
    let slope = |lines: &[SweptLine]| lines.iter().map(|l| l.c1.abs()).sum::<f64>();
    let speed = |lines: &[SweptLine]| lines.iter().map(|l| l.g.abs()).sum::<f64>();
    let c0 = px
        .x_lines
        .iter()
        .chain(&px.y_lines)
        .fold(0.0_f64, |m, l| m.max(l.c0.abs()));
    let scale = 1.0 + cells.shift_px() + cells.motion_px() + c0;
    let chains = 1.0 + tally.time_pieces.div_ceil(16) as f64;
    let node = ROUNDING_STEPS * U * chains * scale + 1e-15;
    let sum = 4.0 * U * tally.nodes as f64;
    let area = cells.aperture_area_m2();
    let b = cells.lens_bounds();
    let box_ratio = b.area() / area;
    let (t0, t1) = (px.knots_s[0], px.knots_s[px.knots_s.len() - 1]);
    let misplaced =
        4.0 * (slope(&px.x_lines) * x_shift_m + slope(&px.y_lines) * tally.y_shift_m) * box_ratio
            + 8.0
                * (t1 - t0)
                * px.time.max_pdf()
                * (speed(&px.x_lines) + speed(&px.y_lines))
                * tally.t_shift_s;
    let n = poly.len();
    let perimeter: f64 = (0..n).map(|i| (poly[(i + 1) % n] - poly[i]).length()).sum();
    let extent = b.min.abs().max(b.max.abs()).max_element();
    let outline = 16.0 * U * extent * perimeter / area + 8.0 * U * n as f64;
    node + sum + misplaced + outline
}

#[cfg(test)]
mod tests {
    //! The oblique closed form against independent exact references: a square aperture and one
    //! rectangle make the pixel separable at each time; an in-focus rectangle makes it the time
    //! integral of two film overlaps (any aperture).

    use super::*;
    use crate::oracle::image::{ErrorKind, ExpectedImage, integrate_image};
    use crate::oracle::lens_cells::tests::square_scene;
    use crate::oracle::motion_cells::tests::gl3_pieces as pieces;

    /// The film-to-layer map of `scene`'s only layer along `axis`: `q(p)` (metres in the layer
    /// plane, up to the defocus term) is affine in the film coordinate `p`.
    struct Axis {
        qa: f64,
        qb: f64,
        ends: [f64; 2],
        speed: f64,
    }

    impl Axis {
        fn new(scene: &LayeredScene, axis: usize) -> Self {
            let cam = &scene.camera;
            let layer = &scene.layers[0];
            let scale = layer.depth_m / cam.sensor_distance_m;
            let at = |p: f64| cam.film_on_axis_m(axis, p) * scale;
            Self {
                qa: at(0.0),
                qb: at(1.0),
                ends: [layer.rect_m.min[axis], layer.rect_m.max[axis]],
                speed: layer.velocity_m_per_s[axis],
            }
        }
        fn q(&self, p: f64) -> f64 {
            self.qa + (self.qb - self.qa) * p
        }
        /// The film coordinate where `q = value`.
        fn film(&self, value: f64) -> f64 {
            (value - self.qa) / (self.qb - self.qa)
        }
        /// The times at which the film coordinate of `e + v·t − offset` is `p`.
        fn crossing_times(&self, offset: f64, p: f64) -> Vec<f64> {
            if self.speed == 0.0 {
                return Vec::new();
            }
            self.ends
                .iter()
                .map(|e| (self.q(p) + offset - e) / self.speed)
                .collect()
        }
        /// `∫` over film `[lo, hi]` at time `t` of the share of the square aperture's side
        /// (half-width `h`, defocus `k`) that sees the layer: piecewise linear in film, exact
        /// between the kinks where an end meets `±h`.
        fn lens_share(&self, k: f64, h: f64, t: f64, [lo, hi]: [f64; 2]) -> f64 {
            let len = |p: f64| {
                let ends = self.ends.map(|e| (e + self.speed * t - self.q(p)) / k);
                let (l0, l1) = (ends[0].min(ends[1]), ends[0].max(ends[1]));
                (l1.min(h) - l0.max(-h)).max(0.0) / (2.0 * h)
            };
            let kinks: Vec<f64> = self
                .ends
                .iter()
                .flat_map(|e| [-h, h].map(|l| self.film(e + self.speed * t - k * l)))
                .collect();
            pieces(&len, lo, hi, &kinks)
        }
    }

    /// The exact hit probability of pixel `(x, y)` with a square aperture of half-width `h`
    /// (defocus `k ≠ 0`): at each time the lens area is `len_x·len_y`, so the pixel mean is
    /// `X(t)·Y(t)`, `X` the film average of the clipped lens interval (piecewise linear in film,
    /// kinks where an end meets `±h`), piecewise quadratic in `t` between the times those kinks
    /// cross the pixel's sides; `w·X·Y` has degree 5 there.
    fn separable_reference(scene: &LayeredScene, time: &TimeDensity, x: u32, y: u32) -> f64 {
        let cam = &scene.camera;
        let k = 1.0 - scene.layers[0].depth_m / cam.focus_distance_m;
        let h = cam.aperture_bounds_m().max.x;
        let axes = [Axis::new(scene, 0), Axis::new(scene, 1)];
        let average = |axis: usize, p0: f64, t: f64| axes[axis].lens_share(k, h, t, [p0, p0 + 1.0]);
        let mut breaks: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        for (axis, p0) in [(0, f64::from(x)), (1, f64::from(y))] {
            for p in [p0, p0 + 1.0] {
                for l in [-h, h] {
                    breaks.extend(axes[axis].crossing_times(-k * l, p));
                }
            }
        }
        let (t0, t1) = time.support_s();
        let f = |t: f64| time.pdf(t) * average(0, f64::from(x), t) * average(1, f64::from(y), t);
        pieces(&f, t0, t1, &breaks)
    }

    /// The exact hit probability of pixel `(x, y)` of an in-focus layer: every lens point sees
    /// the same film picture, the overlap of the pixel with the layer's film image, a product
    /// of two piecewise-linear functions of `t`.
    fn in_focus_reference(scene: &LayeredScene, time: &TimeDensity, x: u32, y: u32) -> f64 {
        let axes = [Axis::new(scene, 0), Axis::new(scene, 1)];
        let overlap = |axis: usize, p0: f64, t: f64| {
            let a = &axes[axis];
            let f = a.ends.map(|e| a.film(e + a.speed * t));
            (f[0].max(f[1]).min(p0 + 1.0) - f[0].min(f[1]).max(p0)).max(0.0)
        };
        let mut breaks: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        for (axis, p0) in [(0, f64::from(x)), (1, f64::from(y))] {
            for p in [p0, p0 + 1.0] {
                breaks.extend(axes[axis].crossing_times(0.0, p));
            }
        }
        let (t0, t1) = time.support_s();
        let f = |t: f64| time.pdf(t) * overlap(0, f64::from(x), t) * overlap(1, f64::from(y), t);
        pieces(&f, t0, t1, &breaks)
    }

    /// Per pixel of `image`: the error of its hit probability (outcome `hit`) against
    /// `reference`, its bound and its kind.
    fn errors(
        image: &ExpectedImage,
        hit: u32,
        reference: &dyn Fn(u32, u32) -> f64,
    ) -> Vec<(f64, f64, ErrorKind)> {
        let w = image.width;
        (0..image.mean.len())
            .map(|i| {
                let law = image.pixel_law(i);
                let p = law
                    .ids
                    .iter()
                    .position(|&id| id == hit)
                    .map_or(0.0, |k| law.probabilities[k]);
                let e = law.errors.iter().copied().fold(0.0, f64::max);
                let exact = reference(i as u32 % w, i as u32 / w);
                ((p - exact).abs(), e, image.error_kinds[i])
            })
            .collect()
    }

    /// [`square_scene`] with its rectangle moving at `velocity` (m/s) under `time`.
    fn oblique_square(depth_m: f64, velocity: DVec2, time: &TimeDensity) -> LayeredScene {
        let mut s = square_scene(depth_m);
        s.layers[0].velocity_m_per_s = velocity;
        s.camera.time = Some(time.clone());
        s
    }

    fn shutters() -> [TimeDensity; 2] {
        [
            TimeDensity::uniform(0.0, 0.02).unwrap(),
            TimeDensity::from_knots(vec![(0.0, 0.0), (0.006, 1.0), (0.02, 0.0)]).unwrap(),
        ]
    }

    /// Every pixel of a 12×8 image with a square aperture, the rectangle in front of and behind
    /// focus moving obliquely, under a box and a triangular shutter (384 pixels): every pixel the
    /// closed form takes is within its bound of the separable exact value. Twins: the rectangle
    /// 10⁻³ faster, or the triangle's peak moved by 1 %, are outside the bound on many pixels.
    #[test]
    fn oblique_closed_form_is_within_its_bound_of_the_separable_exact_value() {
        let v = DVec2::new(-0.9, 0.4);
        let (mut worst, mut largest, mut proven, mut pixels) = (0.0_f64, 0.0_f64, 0, 0);
        let mut caught = [0usize; 2];
        let moved_peak =
            TimeDensity::from_knots(vec![(0.0, 0.0), (0.00606, 1.0), (0.02, 0.0)]).unwrap();
        for depth in [0.6, 2.5] {
            for (si, time) in shutters().iter().enumerate() {
                let scene = oblique_square(depth, v, time);
                let image = integrate_image(&scene, 1e-5);
                let reference = |x, y| separable_reference(&scene, time, x, y);
                let hit = scene.outcomes().layer_ids[0][0] as u32;
                let errs = errors(&image, hit, &reference);
                let faster = integrate_image(&oblique_square(depth, v * 1.001, time), 1e-5);
                let twins = [
                    errors(&faster, hit, &reference),
                    if si == 1 {
                        let moved = integrate_image(&oblique_square(depth, v, &moved_peak), 1e-5);
                        errors(&moved, hit, &reference)
                    } else {
                        Vec::new()
                    },
                ];
                for (i, &(err, bound, kind)) in errs.iter().enumerate() {
                    pixels += 1;
                    if kind != ErrorKind::MotionBound {
                        continue;
                    }
                    proven += 1;
                    assert!(err <= bound, "pixel {i} depth {depth}: {err:e} > {bound:e}");
                    worst = worst.max(err / bound);
                    largest = largest.max(bound);
                    for (c, twin) in caught.iter_mut().zip(&twins) {
                        *c += usize::from(twin.get(i).is_some_and(|t| t.0 > t.1));
                    }
                }
            }
        }
        eprintln!(
            "{proven} of {pixels} px proven; worst error/bound {worst:.3e}, largest bound {largest:.1e}; twins outside: 1e-3 faster {}, peak moved {}",
            caught[0], caught[1]
        );
        assert!(proven > 100 && largest < 1e-9, "{proven} {largest}");
        assert!(caught[0] > 50 && caught[1] > 20, "{caught:?}");
    }

    /// An edit of a scene's JSON.
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;

    /// `cycles_motion_triangle` (64×32 px, circle aperture, the rectangle in focus moving at
    /// (−1.4, 0.5, 0) m/s, triangle shutter) with `edit` applied to its JSON.
    fn triangle_scene(edit: impl Fn(&mut serde_json::Value)) -> LayeredScene {
        let path = format!(
            "{}/data/scenes/cycles_motion_triangle.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let mut j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        edit(&mut j);
        let scene = crate::scene::Scene::from_json_str(&j.to_string()).unwrap();
        crate::oracle::layered_from_scene(&scene).unwrap()
    }

    /// Every pixel of `cycles_motion_triangle` against the in-focus exact value (the time integral
    /// of the two film overlaps, independent of the aperture): every estimated pixel before this
    /// form is now proven and within its bound. Twins, judged against the same reference: a box
    /// shutter for the triangle and the motion 10 % longer (the Cycles twins), the triangle's
    /// peak moved by 0.1 %, the velocity 10⁻⁶, 10⁻¹¹ (near the threshold) and 3·10⁻¹² larger.
    #[test]
    fn cycles_motion_triangle_is_proven_and_its_twins_are_outside_the_bound() {
        let scene = triangle_scene(|_| {});
        let time = scene.camera.time.clone().unwrap();
        let hit = scene.outcomes().layer_ids[0][0] as u32;
        let reference = |x, y| in_focus_reference(&scene, &time, x, y);
        let image = integrate_image(&scene, 1e-5);
        let errs = errors(&image, hit, &reference);
        let (mut worst, mut largest) = (0.0_f64, 0.0_f64);
        for (i, &(err, bound, kind)) in errs.iter().enumerate() {
            assert!(kind.is_bound(), "pixel {i}: {kind:?}");
            assert!(err <= bound, "pixel {i}: {err:e} > {bound:e}");
            if kind == ErrorKind::MotionBound {
                worst = worst.max(err / bound);
                largest = largest.max(bound);
            }
        }
        let moving = image
            .error_kinds
            .iter()
            .filter(|&&k| k == ErrorKind::MotionBound)
            .count();
        assert_eq!(image.estimated_error_pixels, 0);
        let near = |eps: f64| -> Edit {
            Box::new(move |j| {
                j["objects"][0]["velocity_m_per_s"] =
                    serde_json::json!([-1.4 * (1.0 + eps), 0.5 * (1.0 + eps), 0.0]);
            })
        };
        let twins: [(&str, Edit); 6] = [
            (
                "box shutter",
                Box::new(|j| j["camera"]["shutter"]["curve"] = serde_json::json!({"type": "box"})),
            ),
            (
                "motion 10 % longer",
                Box::new(|j| {
                    j["objects"][0]["velocity_m_per_s"] = serde_json::json!([-1.54, 0.55, 0.0])
                }),
            ),
            (
                "peak 0.1 % later",
                Box::new(|j| j["camera"]["shutter"]["curve"]["peak"] = serde_json::json!(0.3003)),
            ),
            ("velocity 1e-6 larger", near(1e-6)),
            ("velocity 1e-11 larger", near(1e-11)),
            ("velocity 3e-12 larger", near(3e-12)),
        ];
        let (mut report, mut counts) = (Vec::new(), Vec::new());
        for (name, edit) in &twins {
            let twin = integrate_image(&triangle_scene(edit), 1e-5);
            let outside = errors(&twin, hit, &reference)
                .iter()
                .zip(&errs)
                .filter(|((e, b, _), (_, _, k))| *k == ErrorKind::MotionBound && e > b)
                .count();
            report.push(format!("{name}: {outside}"));
            counts.push(outside);
        }
        eprintln!(
            "{moving} moving px proven; worst error/bound {worst:.3e}, largest bound {largest:.1e}; twins outside their bound: {}",
            report.join(", ")
        );
        // Near the threshold: 10⁻¹¹ is caught, 3·10⁻¹² (below the bound's resolution) is not.
        assert!(counts[..4].iter().all(|&c| c > 400), "{counts:?}");
        assert!(counts[4] > 0 && counts[5] == 0, "{counts:?}");
    }

    /// Two layers (0.6 m and 2.5 m, focus at 1 m, square aperture), either one moving along `x`
    /// (the other at rest, occluding or occluded), box and triangular shutters, every pixel of
    /// 12×8: this form (time at each lens point, the `L_x` sweep) agrees with the swept closed
    /// form (`sweep_events`, proven against a nested exact rule) within the two bounds. Twin: the
    /// moving layer 10⁻³ faster in this form only.
    #[test]
    fn occlusion_under_motion_agrees_with_the_swept_closed_form() {
        use crate::oracle::lens_cells::swept_pixel;
        let (mut worst, mut caught, mut pixels) = (0.0_f64, 0, 0);
        for moving in [0, 1] {
            for time in &shutters() {
                let mut scene = square_scene(0.6);
                scene.layers[0].rect_m.max.x = 0.012;
                let mut back = square_scene(2.5).layers.remove(0);
                back.rect_m = Rect::new(DVec2::new(-0.03, -0.05), DVec2::new(0.02, 0.06));
                back.emission = crate::oracle::LayerEmission::Uniform([0.3, 0.6, 0.9]);
                scene.layers.push(back);
                scene.layers[moving].velocity_m_per_s = DVec2::new(0.4, 0.0);
                scene.camera.time = Some(time.clone());
                let mut faster = scene.clone();
                faster.layers[moving].velocity_m_per_s *= 1.001;
                let o = scene.outcomes();
                let n = o.colours.len();
                let local: Vec<u32> = (0..n as u32).collect();
                for y in 0..8 {
                    for x in 0..12 {
                        let reach = scene.reachable_layers(x, y);
                        if reach.is_empty() {
                            continue;
                        }
                        let carried = (&local[..], n);
                        let pixel = |scene| MovingPixel {
                            scene,
                            reachable: &reach,
                            outcomes: &o,
                            at: [x, y],
                            time,
                            carried,
                        };
                        let swept = swept_pixel(pixel(&scene)).unwrap();
                        let (mine, _) = oblique_pixel(pixel(&scene), 1e-5).unwrap();
                        let (twin, _) = oblique_pixel(pixel(&faster), 1e-5).unwrap();
                        let diff = |e: &Exact| {
                            e.probabilities
                                .iter()
                                .zip(&swept.probabilities)
                                .map(|(a, b)| (a - b).abs())
                                .fold(0.0, f64::max)
                        };
                        let allowed = mine.bound + swept.bound;
                        assert!(
                            diff(&mine) <= allowed,
                            "({x}, {y}) {moving}: {:e} > {allowed:e}",
                            diff(&mine)
                        );
                        assert!(mine.missed.abs() < 1e-14);
                        worst = worst.max(diff(&mine) / allowed);
                        caught += usize::from(diff(&twin) > twin.bound + swept.bound);
                        pixels += 1;
                    }
                }
            }
        }
        eprintln!("{pixels} px: worst |Δp|/(both bounds) {worst:.3e}; twin outside on {caught}");
        assert!(caught > 40, "{caught}");
    }

    /// `oracle_wide` at 32×24 with six rounded blades of `roundness`, its checker at 0.1 m (a
    /// defocus disk of radius 0.8 px about its lines) moving at (0.4, 0.25) m/s (1.4 × 0.9 px
    /// over the exposure) under a triangular shutter.
    fn rounded_moving_scene(roundness: f64) -> LayeredScene {
        let path = format!(
            "{}/data/scenes/oracle_wide.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let mut j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        j["camera"]["aperture"] =
            serde_json::json!({"shape": "rounded", "blades": 6, "roundness": roundness});
        let scene = crate::scene::Scene::from_json_str(&j.to_string()).unwrap();
        let mut s = crate::oracle::layered_from_scene(&scene).unwrap();
        s.layers[0].depth_m = 0.1;
        s.layers[0].velocity_m_per_s = DVec2::new(0.4, 0.25);
        s.camera.time = Some(shutters()[1].clone());
        s
    }

    /// Every outcome probability of pixel `at` by the midpoint rule on `m × m` film points, time
    /// by 3-point Gauss–Legendre between the scene's own time breakpoints, of the exact
    /// lens-space areas (`lens_outcome_areas`, rounded blades in closed form).
    fn midpoint_in_film_and_time(s: &LayeredScene, [x, y]: [u32; 2], m: u32) -> Vec<f64> {
        use crate::oracle::layered::Scratch;
        let o = s.outcomes();
        let local: Vec<u32> = (0..o.colours.len() as u32).collect();
        let time = s.camera.time.clone().unwrap();
        let (t0, t1) = time.support_s();
        let knots: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        let (mut acc, mut at) = (vec![0.0; o.colours.len()], vec![0.0; o.colours.len()]);
        let mut sc = Scratch::default();
        let h = 1.0 / f64::from(m);
        for j in 0..m {
            for i in 0..m {
                let px = f64::from(x) + (f64::from(i) + 0.5) * h;
                let py = f64::from(y) + (f64::from(j) + 0.5) * h;
                let mut breaks = s.time_breakpoints_s(px, py, t0, t1);
                breaks.extend_from_slice(&knots);
                breaks.retain(|&t| t > t0 && t < t1);
                breaks.extend([t0, t1]);
                breaks.sort_by(f64::total_cmp);
                for w in breaks.windows(2) {
                    for &(g, wt) in &GL3 {
                        let t = w[0] + g * (w[1] - w[0]);
                        at.iter_mut().for_each(|v| *v = 0.0);
                        s.lens_outcome_areas(px, py, t, &o, &local, &mut at, &mut sc);
                        let weight = wt * (w[1] - w[0]) * time.pdf(t) * h * h;
                        for (a, v) in acc.iter_mut().zip(&at) {
                            *a += weight * v;
                        }
                    }
                }
            }
        }
        acc
    }

    /// Moving pixels with rounded blades (item 2 of issue 19 B): the oblique form on the chord
    /// polygon plus the gap times `b`'s oscillation holds against a fine rule on a pixel near
    /// the checker's lines; blades of roundness 0.4 for 0.5 fall outside it.
    #[test]
    fn moving_rounded_blades_are_within_the_gap_bound_and_less_round_blades_are_not() {
        let (good, twin) = (rounded_moving_scene(0.5), rounded_moving_scene(0.4));
        let o = good.outcomes();
        let n = o.colours.len();
        let local: Vec<u32> = (0..n as u32).collect();
        let time = good.camera.time.clone().unwrap();
        let at = [15, 12];
        let reference = midpoint_in_film_and_time(&good, at, 100);
        let form = |s: &LayeredScene| {
            let reach = s.reachable_layers(at[0], at[1]);
            // A coarse tolerance: 16 chords per blade (the bound is then 3.7·10⁻⁴).
            let pixel = MovingPixel {
                scene: s,
                reachable: &reach,
                outcomes: &o,
                at,
                time: &time,
                carried: (&local[..], n),
            };
            oblique_pixel(pixel, 1.0).unwrap().0
        };
        let off = |e: &Exact| {
            e.probabilities
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / e.bound
        };
        let (e, t) = (form(&good), form(&twin));
        let (worst, twin_worst) = (off(&e), off(&t));
        eprintln!(
            "rounded, moving: |Δp|/bound {worst:.3} (bound {:.1e}); roundness 0.4: {twin_worst:.2} of its bound",
            e.bound
        );
        assert!(worst < 1.0 && twin_worst > 1.0, "{worst} {twin_worst}");
    }

    /// An in-focus card at 1 m moving at `front` (m/s) in front of a defocused rectangle at
    /// 2.5 m moving at `back`, square aperture, 12×8 px.
    fn occluding_scene(front: DVec2, back: DVec2, time: &TimeDensity) -> LayeredScene {
        let mut s = square_scene(1.0);
        s.layers[0].rect_m = Rect::new(DVec2::new(-0.02, -0.015), DVec2::new(0.025, 0.012));
        s.layers[0].velocity_m_per_s = front;
        let mut b = square_scene(2.5).layers.remove(0);
        b.emission = crate::oracle::LayerEmission::Uniform([0.3, 0.6, 0.9]);
        b.velocity_m_per_s = back;
        s.layers.push(b);
        s.camera.time = Some(time.clone());
        s
    }

    /// The exact `[p_front, p_back]` of pixel `(x, y)` of [`occluding_scene`]: the front card is in
    /// focus, so at film point `q` it blocks the whole aperture or nothing; elsewhere the back
    /// layer's lens area is `len_x·len_y`. So `p_front = ∫w·ox·oy` (the film overlaps) and
    /// `p_back = ∫w·(X(pixel)·Y(pixel) − X(pixel ∩ card)·Y(pixel ∩ card))`, `X(a, b)` the film
    /// integral of the back layer's clipped lens interval over `[a, b]`: between the times at
    /// which two of the film positions involved (its kinks, the card's edges, the pixel's sides)
    /// meet, `w·X·Y` is a polynomial of degree ≤ 5.
    fn occlusion_reference(s: &LayeredScene, time: &TimeDensity, x: u32, y: u32) -> [f64; 2] {
        let cam = &s.camera;
        let h = cam.aperture_bounds_m().max.x;
        let k = 1.0 - s.layers[1].depth_m / cam.focus_distance_m;
        let axis_of = |li: usize, axis: usize| {
            let mut one = s.clone();
            one.layers = vec![s.layers[li].clone()];
            Axis::new(&one, axis)
        };
        let (front, back) = (
            [axis_of(0, 0), axis_of(0, 1)],
            [axis_of(1, 0), axis_of(1, 1)],
        );
        let p0 = [f64::from(x), f64::from(y)];
        // Film positions affine in t: (position at 0, pixels per second).
        let moving = |a: &Axis, value: f64| (a.film(value), a.speed / (a.qb - a.qa));
        let card = |axis: usize, t: f64| {
            let a = &front[axis];
            let f = a.ends.map(|e| a.film(e + a.speed * t));
            [
                f[0].min(f[1]).max(p0[axis]),
                f[0].max(f[1]).min(p0[axis] + 1.0),
            ]
        };
        let integral = |axis: usize, [lo, hi]: [f64; 2], t: f64| {
            if lo >= hi {
                return 0.0;
            }
            back[axis].lens_share(k, h, t, [lo, hi])
        };
        let mut breaks: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        for axis in 0..2 {
            let mut at: Vec<(f64, f64)> = vec![(p0[axis], 0.0), (p0[axis] + 1.0, 0.0)];
            at.extend(front[axis].ends.iter().map(|&e| moving(&front[axis], e)));
            for &e in &back[axis].ends {
                at.extend([-h, h].map(|l| moving(&back[axis], e - k * l)));
            }
            for (i, a) in at.iter().enumerate() {
                for b in &at[i + 1..] {
                    if a.1 != b.1 {
                        breaks.push((b.0 - a.0) / (a.1 - b.1));
                    }
                }
            }
        }
        let (t0, t1) = time.support_s();
        let pixel = |axis: usize| [p0[axis], p0[axis] + 1.0];
        let p_front = pieces(
            &|t| {
                let (cx, cy) = (card(0, t), card(1, t));
                time.pdf(t) * (cx[1] - cx[0]).max(0.0) * (cy[1] - cy[0]).max(0.0)
            },
            t0,
            t1,
            &breaks,
        );
        let p_back = pieces(
            &|t| {
                let all = integral(0, pixel(0), t) * integral(1, pixel(1), t);
                let hidden = integral(0, card(0, t), t) * integral(1, card(1, t), t);
                time.pdf(t) * (all - hidden)
            },
            t0,
            t1,
            &breaks,
        );
        [p_front, p_back]
    }

    /// Every pixel of [`occluding_scene`] (the card and the rectangle behind it moving obliquely
    /// at different velocities; box and triangular shutters): every outcome probability within
    /// the bound of the exact value. Twin: the card 10⁻³ faster.
    #[test]
    fn occluding_layers_at_two_velocities_are_within_the_bound_of_the_exact_value() {
        let (front, back) = (DVec2::new(-0.5, 0.3), DVec2::new(0.6, 0.45));
        let (mut worst, mut largest, mut proven, mut caught) = (0.0_f64, 0.0_f64, 0, 0);
        for time in &shutters() {
            let scene = occluding_scene(front, back, time);
            let twin = integrate_image(&occluding_scene(front * 1.001, back, time), 1e-5);
            let image = integrate_image(&scene, 1e-5);
            let ids = scene.outcomes().layer_ids;
            let [w, h] = scene.camera.resolution_px;
            for y in 0..h {
                for x in 0..w {
                    let i = image.index(x, y);
                    if image.error_kinds[i] != ErrorKind::MotionBound {
                        continue;
                    }
                    proven += 1;
                    let exact = occlusion_reference(&scene, time, x, y);
                    let off = |e: &ExpectedImage| {
                        let law = e.pixel_law(i);
                        let bound = law.errors.iter().copied().fold(0.0, f64::max);
                        let err = (0..2)
                            .map(|li| {
                                let id = ids[li][0] as u32;
                                let p = law
                                    .ids
                                    .iter()
                                    .position(|&j| j == id)
                                    .map_or(0.0, |k| law.probabilities[k]);
                                (p - exact[li]).abs()
                            })
                            .fold(0.0, f64::max);
                        (err, bound)
                    };
                    let (err, bound) = off(&image);
                    assert!(err <= bound, "({x}, {y}): {err:e} > {bound:e}");
                    worst = worst.max(err / bound);
                    largest = largest.max(bound);
                    let (terr, tbound) = off(&twin);
                    caught += usize::from(terr > tbound);
                }
            }
        }
        eprintln!(
            "{proven} px: worst error/bound {worst:.3e}, largest bound {largest:.1e}; card 1e-3 faster outside on {caught}"
        );
        assert!(proven > 100 && caught > 30, "{proven} {caught}");
    }
}
