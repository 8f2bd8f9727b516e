//! The lens-`x` events and time breaks of a pixel whose layers move along film `x` at their own
//! speeds (`papers/layered-oracle.md` §4, "Pixels with layers moving along x"): every film `x`
//! line is `c₀ + c₁·L + g·t` (pixels; `L` the lens `x` in metres, `t` seconds), two lines swap
//! on a line of the `(L, t)` plane, and the time integral of the film measures is a polynomial in
//! `L` between the `L` of the crossings of those swap loci (inside the pixel) with each other and
//! with the shutter's knots. Each position comes with a first-order bound on its rounding error.

/// A film `x` line `c0 + c1·L + g·t`, pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SweptLine {
    /// Pixels.
    pub(crate) c0: f64,
    /// Pixels per metre of lens `x`.
    pub(crate) c1: f64,
    /// Pixels per second.
    pub(crate) g: f64,
}

impl SweptLine {
    fn at(&self, l: f64, t: f64) -> f64 {
        self.c0 + self.c1 * l + self.g * t
    }
}

/// Where the lines may be: the lens `x` range, the pixel's film range (with a rounding margin),
/// and the shutter's knots (sorted; the first and last are the support's ends).
#[derive(Debug, Clone)]
pub(crate) struct Strip {
    /// Lens `x` bounds, metres.
    pub(crate) lens_m: [f64; 2],
    /// Film `x` range of the pixel, pixels.
    pub(crate) pixel_px: [f64; 2],
    /// Film positions within this of the pixel count as inside, pixels.
    pub(crate) margin_px: f64,
    /// Shutter knots, seconds, sorted.
    pub(crate) knots_s: Vec<f64>,
}

impl Strip {
    fn inside(&self, film_px: f64) -> bool {
        (self.pixel_px[0] - self.margin_px..=self.pixel_px[1] + self.margin_px).contains(&film_px)
    }
    fn in_lens(&self, l: f64) -> bool {
        l > self.lens_m[0] && l < self.lens_m[1]
    }
    fn support(&self) -> [f64; 2] {
        [self.knots_s[0], self.knots_s[self.knots_s.len() - 1]]
    }
}

/// One swap locus `α·L + β·t = γ` of lines `i < j`, with the magnitudes its coefficients were
/// computed from (for the rounding bound).
#[derive(Debug, Clone, Copy)]
struct Locus {
    alpha: f64,
    beta: f64,
    gamma: f64,
    /// `|c1ᵢ| + |c1ⱼ|`, `|gᵢ| + |gⱼ|`, `|c0ᵢ| + |c0ⱼ|`.
    mags: [f64; 3],
    line: usize,
}

/// `3u` per input coefficient (each line coefficient carries ≤ 2 roundings, the difference one).
const COEFF_ROUNDING: f64 = 1.5 * f64::EPSILON;

impl Locus {
    fn new(a: &SweptLine, b: &SweptLine, line: usize) -> Self {
        Self {
            alpha: a.c1 - b.c1,
            beta: a.g - b.g,
            gamma: b.c0 - a.c0,
            mags: [
                a.c1.abs() + b.c1.abs(),
                a.g.abs() + b.g.abs(),
                a.c0.abs() + b.c0.abs(),
            ],
            line,
        }
    }
    /// Bound on the residual `|Δα·L + Δβ·t − Δγ|` of the computed coefficients at `(L, t)`.
    fn residual(&self, l: f64, t: f64) -> f64 {
        COEFF_ROUNDING * (self.mags[2] + self.mags[0] * l.abs() + self.mags[1] * t.abs())
            + f64::EPSILON * (self.gamma.abs() + (self.beta * t).abs() + (self.alpha * l).abs())
    }
}

/// The sorted lens `x` events (the bounds included) and the largest first-order bound on an
/// event's displacement by rounding (metres, doubled for the second-order terms); `None` past
/// `budget` events or loci.
pub(crate) fn lens_events(
    lines: &[SweptLine],
    strip: &Strip,
    budget: usize,
) -> Option<(Vec<f64>, f64)> {
    let [t0, t1] = strip.support();
    let mut out = vec![strip.lens_m[0], strip.lens_m[1]];
    let mut displaced = 0.0_f64;
    let mut loci = Vec::new();
    let mut push = |l: f64, d: f64, out: &mut Vec<f64>| {
        out.push(l);
        displaced = displaced.max(2.0 * d);
    };
    for (i, a) in lines.iter().enumerate() {
        for b in &lines[i + 1..] {
            let q = Locus::new(a, b, i);
            if q.beta == 0.0 {
                // Same speed: a fixed lens position, relevant if inside the pixel at some time.
                if q.alpha == 0.0 {
                    continue;
                }
                let l = q.gamma / q.alpha;
                let (f0, f1) = (a.at(l, t0), a.at(l, t1));
                let hits = strip.inside(f0)
                    || strip.inside(f1)
                    || (f0 - strip.pixel_px[0]) * (f1 - strip.pixel_px[0]) < 0.0;
                if strip.in_lens(l) && hits {
                    push(l, q.residual(l, 0.0) / q.alpha.abs(), &mut out);
                }
                continue;
            }
            // A slanted (or horizontal) locus: its crossings with the knot levels.
            if q.alpha != 0.0 {
                for &tj in &strip.knots_s {
                    let l = (q.gamma - q.beta * tj) / q.alpha;
                    if strip.in_lens(l) && strip.inside(a.at(l, tj)) {
                        push(l, q.residual(l, tj) / q.alpha.abs(), &mut out);
                    }
                }
            }
            loci.push(q);
            if loci.len() > budget || out.len() > budget + 2 {
                return None;
            }
        }
    }
    for (i, p) in loci.iter().enumerate() {
        for q in &loci[i + 1..] {
            let det = p.alpha * q.beta - q.alpha * p.beta;
            if det == 0.0 {
                continue;
            }
            let l = (p.gamma * q.beta - q.gamma * p.beta) / det;
            let t = (p.alpha * q.gamma - q.alpha * p.gamma) / det;
            if !(strip.in_lens(l) && (t0..=t1).contains(&t)) {
                continue;
            }
            if !(strip.inside(lines[p.line].at(l, t)) && strip.inside(lines[q.line].at(l, t))) {
                continue;
            }
            // Row 1 of the inverse times the residuals, plus Cramer's own rounding.
            let d = (q.beta.abs() * p.residual(l, t) + p.beta.abs() * q.residual(l, t)) / det.abs()
                + 4.0 * f64::EPSILON * ((p.gamma * q.beta).abs() + (q.gamma * p.beta).abs())
                    / det.abs();
            push(l, d, &mut out);
            if out.len() > budget + 2 {
                return None;
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    Some((out, displaced))
}

/// The times in `(t0, t1)` at which two lines of different speeds swap at lens `x` = `l`, with
/// the knots, sorted, into `out`; returns the largest first-order bound on a break's displacement
/// by rounding (seconds, doubled).
pub(crate) fn time_breaks(lines: &[SweptLine], l: f64, knots_s: &[f64], out: &mut Vec<f64>) -> f64 {
    let (t0, t1) = (knots_s[0], knots_s[knots_s.len() - 1]);
    out.clear();
    out.extend_from_slice(knots_s);
    let mut displaced = 0.0_f64;
    for (i, a) in lines.iter().enumerate() {
        for b in &lines[i + 1..] {
            let q = Locus::new(a, b, i);
            if q.beta == 0.0 {
                continue;
            }
            let t = (q.gamma - q.alpha * l) / q.beta;
            if t > t0 && t < t1 {
                out.push(t);
                displaced = displaced.max(2.0 * q.residual(l, t) / q.beta.abs());
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    displaced
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strip() -> Strip {
        Strip {
            lens_m: [-1.0, 1.0],
            pixel_px: [0.0, 1.0],
            margin_px: 1e-9,
            knots_s: vec![0.0, 1.0],
        }
    }

    /// A static line at film 0.5 and one moving at 1 px/s with lens slope 1: the swap locus is
    /// `L + t = 0.5`; with the pixel sides, events at the knot crossings `L = 0.5, −0.5` and the
    /// crossings with the loci of the sides.
    #[test]
    fn a_moving_line_crossing_a_static_one_gives_the_knot_and_side_crossings() {
        let lines = [
            SweptLine {
                c0: 0.0,
                c1: 0.0,
                g: 0.0,
            },
            SweptLine {
                c0: 1.0,
                c1: 0.0,
                g: 0.0,
            },
            SweptLine {
                c0: 0.5,
                c1: 0.0,
                g: 0.0,
            },
            SweptLine {
                c0: 0.0,
                c1: 1.0,
                g: 1.0,
            },
        ];
        let (ev, d) = lens_events(&lines, &strip(), 400).unwrap();
        // Moving line vs film 0: L + t = 0 → knots give L = 0 (t = 0), −1 (bound, excluded).
        // vs 1: L + t = 1 → L = 1 (excluded), 0. vs 0.5: L = 0.5, −0.5.
        assert_eq!(ev, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert!(d < 1e-14, "{d}");
        let mut t = Vec::new();
        time_breaks(&lines, 0.2, &[0.0, 1.0], &mut t);
        // At L = 0.2 the moving line meets 0.5 at t = 0.3 and 1 at t = 0.8 (0 at t = −0.2: out).
        assert_eq!(t.len(), 4);
        assert!(
            (t[1] - 0.3).abs() < 1e-15 && (t[2] - 0.8).abs() < 1e-15,
            "{t:?}"
        );
    }
}

/// The swept closed form against an independent nested exact rule.
#[cfg(test)]
mod swept_tests {
    use super::super::lens_cells::tests::square_scene;
    use super::super::lens_cells::{Exact, LensCells};
    use crate::geometry::Rect;
    use crate::oracle::layered::{
        ABSENT, Layer, LayerEmission, LayeredScene, Scratch, TimeDensity,
    };
    use glam::DVec2;

    /// 3-point Gauss–Legendre on `[0, 1]`.
    const GL3: [(f64, f64); 3] = [
        (0.112_701_665_379_258_31, 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.887_298_334_620_741_7, 5.0 / 18.0),
    ];

    /// `∫_a^b f` by 3-point Gauss–Legendre between the sorted breaks inside `(a, b)`.
    fn pieces(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64, breaks: &[f64]) -> f64 {
        let mut at = vec![a, b];
        at.extend(breaks.iter().copied().filter(|&k| k > a && k < b));
        at.sort_by(f64::total_cmp);
        let mut sum = 0.0;
        for w in at.windows(2) {
            for &(x, wt) in &GL3 {
                sum += wt * f(w[0] + x * (w[1] - w[0])) * (w[1] - w[0]);
            }
        }
        sum
    }

    /// The front layer of [`square_scene`] at 0.6 m and a second one at 2.5 m (behind focus,
    /// wider), colours 1 and 2 over a background 0; `moving` (0 or 1) moves along `x`.
    fn two_layer_scene(moving: usize, speed_m_per_s: f64, time: &TimeDensity) -> LayeredScene {
        let mut scene = square_scene(0.6);
        let mut back = square_scene(2.5).layers.remove(0);
        back.rect_m = Rect::new(DVec2::new(-0.03, -0.05), DVec2::new(0.02, 0.06));
        back.emission = LayerEmission::Uniform([0.3, 0.6, 0.9]);
        scene.layers[0].rect_m.max.x = 0.012;
        scene.layers.push(back);
        scene.layers[moving].velocity_m_per_s = DVec2::new(speed_m_per_s, 0.0);
        scene.camera.time = Some(time.clone());
        scene
    }

    /// The exact outcome probabilities of pixel `(x, y)` by nested exact rules over film `y`,
    /// film `x` and time of the exact lens-space areas (`lens_outcome_areas`, square aperture):
    /// the lens `x` ends of every edge are affine in `(x, t)`, the `y` ends in `y`; the areas are
    /// piecewise polynomial between the film `y` where two `y` ends meet, the `t` where two `x`
    /// ends meet, and the `x` where two such meeting loci cross or meet a knot (no filtering).
    fn nested_reference(scene: &LayeredScene, x: u32, y: u32) -> Vec<f64> {
        let cam = &scene.camera;
        let time = cam.time.clone().unwrap();
        let h = cam.aperture_bounds_m().max.x;
        let d = cam.sensor_distance_m;
        let qx = |px: f64| cam.film_point_m(px, 0.0).x;
        let qy = |py: f64| cam.film_point_m(0.0, py).y;
        // (a0, ax, at) with E = a0 + ax·x + at·t; (b0, by) with E = b0 + by·y.
        let mut xe = vec![[h, 0.0, 0.0], [-h, 0.0, 0.0]];
        let mut ye = vec![[h, 0.0], [-h, 0.0]];
        for l in &scene.layers {
            let k = 1.0 - l.depth_m / cam.focus_distance_m;
            let (sx, sy) = (
                (qx(1.0) - qx(0.0)) * l.depth_m / d,
                (qy(1.0) - qy(0.0)) * l.depth_m / d,
            );
            for e in [l.rect_m.min.x, l.rect_m.max.x] {
                let a0 = (e - qx(0.0) * l.depth_m / d) / k;
                xe.push([a0, -sx / k, l.velocity_m_per_s.x / k]);
            }
            for e in [l.rect_m.min.y, l.rect_m.max.y] {
                ye.push([(e - qy(0.0) * l.depth_m / d) / k, -sy / k]);
            }
        }
        let mut y_breaks = Vec::new();
        for (i, a) in ye.iter().enumerate() {
            for b in &ye[i + 1..] {
                if a[1] != b[1] {
                    y_breaks.push((b[0] - a[0]) / (a[1] - b[1]));
                }
            }
        }
        // Meeting loci α·x + β·t = γ.
        let mut loci = Vec::new();
        for (i, a) in xe.iter().enumerate() {
            for b in &xe[i + 1..] {
                loci.push([a[1] - b[1], a[2] - b[2], b[0] - a[0]]);
            }
        }
        let knots: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        let mut x_breaks = Vec::new();
        for (i, p) in loci.iter().enumerate() {
            if p[1] == 0.0 && p[0] != 0.0 {
                x_breaks.push(p[2] / p[0]);
            }
            if p[0] != 0.0 {
                x_breaks.extend(knots.iter().map(|t| (p[2] - p[1] * t) / p[0]));
            }
            for q in &loci[i + 1..] {
                let det = p[0] * q[1] - q[0] * p[1];
                if det != 0.0 {
                    x_breaks.push((p[2] * q[1] - q[2] * p[1]) / det);
                }
            }
        }
        let o = scene.outcomes();
        let n = o.colours.len();
        let local: Vec<u32> = (0..n as u32).collect();
        let (t0, t1) = time.support_s();
        let mut s = Scratch::default();
        (0..n)
            .map(|k| {
                let mut fy = |py: f64| {
                    let mut fx = |px: f64| {
                        let tb: Vec<f64> = loci
                            .iter()
                            .filter(|p| p[1] != 0.0)
                            .map(|p| (p[2] - p[0] * px) / p[1])
                            .chain(knots.iter().copied())
                            .collect();
                        let mut ft = |t: f64| {
                            let mut acc = vec![0.0; n];
                            scene.lens_outcome_areas(px, py, t, &o, &local, &mut acc, &mut s);
                            acc[k] * time.pdf(t)
                        };
                        pieces(&mut ft, t0, t1, &tb)
                    };
                    pieces(&mut fx, f64::from(x), f64::from(x) + 1.0, &x_breaks)
                };
                pieces(&mut fy, f64::from(y), f64::from(y) + 1.0, &y_breaks)
            })
            .collect()
    }

    fn closed_form(scene: &LayeredScene, x: u32, y: u32, twin: bool) -> Exact {
        let o = scene.outcomes();
        let cam = &scene.camera;
        let pitch = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
        let layers: Vec<Layer> = scene.layers.iter().map(|l| l.at_time(0.0)).collect();
        let speeds: Vec<f64> = scene
            .layers
            .iter()
            .map(|l| l.velocity_m_per_s.x * cam.sensor_distance_m / (l.depth_m * pitch))
            .collect();
        let time = cam.time.clone().unwrap();
        let mut cells =
            LensCells::swept(scene, &layers, &o.layer_ids, &speeds, [x, y], &time).unwrap();
        if twin {
            cells.drop_motion_events();
        }
        let local: Vec<u32> = (0..o.colours.len() as u32).collect();
        assert!(local.iter().all(|&l| l != ABSENT));
        cells.integrate(&o, &local, o.colours.len())
    }

    /// Every pixel of a 12×8 image with one layer moving along `x` in front of or behind one at
    /// rest, under a box and a trapezoidal shutter (384 pixels): the swept closed form is within
    /// its proven bound of the nested exact rule. Twin: with the lens events of the `t = 0`
    /// picture (the motion's events dropped) it is outside its bound on many pixels.
    #[test]
    fn swept_closed_form_is_within_its_bound_of_a_nested_exact_rule() {
        let shutters = [
            TimeDensity::uniform(0.0, 0.02).unwrap(),
            TimeDensity::from_knots(vec![(0.0, 0.0), (0.005, 1.0), (0.015, 1.0), (0.02, 0.0)])
                .unwrap(),
        ];
        let (mut worst, mut largest, mut caught, mut pixels) = (0.0_f64, 0.0_f64, 0, 0);
        let mut worst_err = 0.0_f64;
        for moving in [0, 1] {
            for time in &shutters {
                let scene = two_layer_scene(moving, 0.4, time);
                for y in 0..8 {
                    for x in 0..12 {
                        let exact = nested_reference(&scene, x, y);
                        let e = closed_form(&scene, x, y, false);
                        let err = e
                            .probabilities
                            .iter()
                            .zip(&exact)
                            .map(|(a, b)| (a - b).abs())
                            .fold(0.0, f64::max);
                        assert!(
                            err <= e.bound,
                            "({x}, {y}) moving {moving}: error {err:e} > bound {:e}",
                            e.bound
                        );
                        assert!(e.bound < 1e-7, "{}", e.bound);
                        worst_err = worst_err.max(err);
                        assert!(e.missed.abs() < 1e-14);
                        worst = worst.max(err / e.bound);
                        largest = largest.max(e.bound);
                        let t = closed_form(&scene, x, y, true);
                        let terr = t
                            .probabilities
                            .iter()
                            .zip(&exact)
                            .map(|(a, b)| (a - b).abs())
                            .fold(0.0, f64::max);
                        caught += usize::from(terr > t.bound);
                        pixels += 1;
                    }
                }
            }
        }
        eprintln!(
            "worst error / bound {worst:.3e} (largest error {worst_err:.1e}, largest bound {largest:.1e}); twin outside its bound on {caught} of {pixels}"
        );
        assert!(caught > 40, "{caught}");
    }
}
