//! The closed form of a pixel whose one reachable layer moves along film `x` (plane focus;
//! `papers/layered-oracle.md` §4, "Moving pixels in closed form"): the folded film weight `h(u)`
//! and the lens-cell moments of degree (3, 1) it needs.
//!
//! Folding film `x` and time (`u = x − γ·t`) turns the pixel's box in `x` into a weight `h(u)`,
//! piecewise quadratic with known kinks ([`FilmWeight`]); at a fixed lens point a film piece
//! `[x_a, x_b] × [y_a, y_b]` then carries `(H(x_b) − H(x_a))·(y_b − y_a)`, `H = ∫h` piecewise
//! cubic, so between the lens-plane events (now including every kink) an outcome's share is a
//! cubic in `L_x` times an affine function of `L_y`. Its integral over a cell ∩ aperture follows
//! from 4 × 2 node values (Lagrange nodes `ξ ∈ {0, ⅓, ⅔, 1}`, `η ∈ {0, 1}`) and the moments
//! `∫ξⁿηᵐ`, `n ≤ 3`, `m ≤ 1` ([`polygon_moments_31`], [`ellipse_moments_31`]).

use super::layered::TimeDensity;
use crate::geometry::{Rect, circle_chord_antiderivative, clip_convex_by_rect};
use glam::DVec2;

/// 3-point Gauss–Legendre nodes and weights on `[0, 1]` (exact to degree 5).
const GL3: [(f64, f64); 3] = [
    (0.112_701_665_379_258_31, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Monomial coefficients `[c0, c1, c2, c3]` of the cubic Lagrange basis on `ξ ∈ {0, ⅓, ⅔, 1}`.
pub(crate) const LAGRANGE_31: [[f64; 4]; 4] = [
    [1.0, -5.5, 9.0, -4.5],
    [0.0, 9.0, -22.5, 13.5],
    [0.0, -4.5, 18.0, -13.5],
    [0.0, 1.0, -4.5, 4.5],
];

/// The folded film-`x` weight of pixel column `x₀`: `h(u) = P(u + γ·t ∈ [x₀, x₀ + 1])`, `t` from
/// the shutter density (pixels⁻¹, `∫h = 1`), piecewise quadratic between its kinks
/// `x₀ − γ·t_j`, `x₀ + 1 − γ·t_j` (`t_j` the density's knots).
#[derive(Debug, Clone)]
pub(crate) struct FilmWeight {
    x0: f64,
    gamma_px_per_s: f64,
    time: TimeDensity,
    /// Sorted, distinct; the support is `[kinks[0], kinks[last]]`.
    kinks: Vec<f64>,
    /// `H(kinks[i]) = ∫_{kinks[0]}^{kinks[i]} h`.
    cumulative: Vec<f64>,
}

impl FilmWeight {
    /// The weight of column `x0` for an image speed `gamma_px_per_s ≠ 0` under `time`.
    pub(crate) fn new(x0: f64, gamma_px_per_s: f64, time: &TimeDensity) -> Self {
        let mut kinks: Vec<f64> = time
            .knots()
            .iter()
            .flat_map(|&(t, _)| [x0 - gamma_px_per_s * t, x0 + 1.0 - gamma_px_per_s * t])
            .collect();
        kinks.sort_by(f64::total_cmp);
        kinks.dedup();
        let mut w = Self {
            x0,
            gamma_px_per_s,
            time: time.clone(),
            kinks,
            cumulative: Vec::new(),
        };
        let mut acc = 0.0;
        w.cumulative.push(0.0);
        for k in w.kinks.windows(2) {
            acc += w.piece_integral(k[0], k[1]);
            w.cumulative.push(acc);
        }
        w
    }

    /// `h(u)`, pixels⁻¹.
    pub(crate) fn density(&self, u: f64) -> f64 {
        let g = self.gamma_px_per_s;
        let (a, b) = ((self.x0 - u) / g, (self.x0 + 1.0 - u) / g);
        self.time.mass_between(a.min(b), a.max(b))
    }

    /// `∫_a^b h` for `[a, b]` within one kink interval: 3-point Gauss–Legendre, exact there.
    fn piece_integral(&self, a: f64, b: f64) -> f64 {
        GL3.iter()
            .map(|&(x, w)| w * self.density(a + x * (b - a)))
            .sum::<f64>()
            * (b - a)
    }

    /// `H(u) = ∫_{−∞}^u h`.
    pub(crate) fn cumulative(&self, u: f64) -> f64 {
        let last = self.kinks.len() - 1;
        if u <= self.kinks[0] {
            return 0.0;
        }
        if u >= self.kinks[last] {
            return self.cumulative[last];
        }
        let i = self.kinks.partition_point(|&k| k <= u) - 1;
        self.cumulative[i] + self.piece_integral(self.kinks[i], u)
    }

    /// `∫h` over the support (1 up to rounding).
    pub(crate) fn total(&self) -> f64 {
        self.cumulative[self.cumulative.len() - 1]
    }

    /// The kinks (pixels): film lines of slope 0 in the lens plane.
    pub(crate) fn kinks(&self) -> &[f64] {
        &self.kinks
    }

    /// Bounds on `|h'|` (pixels⁻²) and `|h''|` (pixels⁻³) within a kink interval: `h` is a
    /// difference of two values of the shutter CDF at `t = (x₀ − u)/γ`, `(x₀ + 1 − u)/γ`.
    pub(crate) fn derivative_bounds(&self) -> [f64; 2] {
        let g = self.gamma_px_per_s.abs();
        let slope = self
            .time
            .knots()
            .windows(2)
            .filter(|w| w[1].0 > w[0].0)
            .map(|w| ((w[1].1 - w[0].1) / (w[1].0 - w[0].0)).abs())
            .fold(0.0, f64::max);
        [2.0 * self.time.max_pdf() / g, 2.0 * slope / (g * g)]
    }
}

/// `M[n][m] = ∫ ξⁿ ηᵐ` (`n ≤ 3`, `m ≤ 1`) over `cell ∩ polygon`, metres², `ξ, η` the cell's local
/// coordinates: Green's theorem, `∫∫ ξⁿηᵐ = ∮ ξⁿ⁺¹ηᵐ/(n + 1) dη`, each edge's polynomial of degree
/// ≤ 5 by 3-point Gauss–Legendre (exact). `None` if the cell misses the polygon.
pub(crate) fn polygon_moments_31(poly: &[DVec2], cell: &Rect) -> Option<[[f64; 2]; 4]> {
    let clipped = clip_convex_by_rect(poly, cell);
    if clipped.len() < 3 {
        return None;
    }
    let size = cell.size();
    let local: Vec<DVec2> = clipped.iter().map(|&v| (v - cell.min) / size).collect();
    let mut m = [[0.0; 2]; 4];
    for (i, &a) in local.iter().enumerate() {
        let b = local[(i + 1) % local.len()];
        let dy = b.y - a.y;
        for &(s, w) in &GL3 {
            let p = a + (b - a) * s;
            let mut xp = p.x;
            for (n, row) in m.iter_mut().enumerate() {
                let f = w * xp * dy / (n as f64 + 1.0);
                row[0] += f;
                row[1] += f * p.y;
                xp *= p.x;
            }
        }
    }
    let jac = size.x * size.y;
    (m[0][0] > 0.0).then(|| m.map(|r| r.map(|v| v * jac)))
}

/// `∫_lo^hi uⁱ·√(1 − u²) du`, `i ≤ 3`: the recurrence
/// `Jᵢ = −uⁱ⁻¹(1 − u²)^{3/2}/(i + 2) + (i − 1)/(i + 2)·Jᵢ₋₂`, `J₀ = ½(u·s + asin u)`, `J₁ = −s³/3`.
fn s_power_integrals(lo: f64, hi: f64) -> [f64; 4] {
    let anti = |u: f64| {
        let s3 = (1.0 - u * u).max(0.0).powf(1.5);
        let j0 = circle_chord_antiderivative(u, 1.0);
        let j1 = -s3 / 3.0;
        [
            j0,
            j1,
            -u * s3 / 4.0 + j0 / 4.0,
            -u * u * s3 / 5.0 + 0.4 * j1,
        ]
    };
    let (a, b) = (anti(lo), anti(hi));
    std::array::from_fn(|i| b[i] - a[i])
}

/// `M[n][m]` as [`polygon_moments_31`] over `cell ∩ {(x/a)² + (y/b)² ≤ 1}`: in unit-disk
/// coordinates, between the `u` where the outline crosses the cell's `v` sides, `∫dv` and
/// `∫(v − v₀)dv` are a polynomial of degree ≤ 2 in `u` plus a constant times `s(u) = √(1 − u²)`;
/// times `(u − u₀)ⁿ` the polynomial part by 3-point Gauss–Legendre (exact to degree 5), the `s`
/// part by [`s_power_integrals`].
pub(crate) fn ellipse_moments_31(a: f64, b: f64, cell: &Rect) -> Option<[[f64; 2]; 4]> {
    let (u0, strips) = super::lens_cells::disk_strips(a, b, cell)?;
    let mut j = [[0.0; 2]; 4];
    for strip in strips {
        let (lo, hi) = (strip.lo, strip.hi);
        // ∫1 dv and ∫(v − v0) dv: polynomial parts and the coefficients of s(u).
        let h0_const = strip.h0_const();
        let h0_poly = |_: f64| h0_const;
        let h0_s = strip.h0_s();
        let h1_poly = |u: f64| strip.h1_poly(u);
        let h1_s = strip.h1_s();
        let s_int = s_power_integrals(lo, hi);
        // ∫(u − u0)ⁿ s = Σᵢ C(n, i)(−u0)ⁿ⁻ⁱ ∫uⁱ s.
        let binom = [
            [1.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0],
            [1.0, 2.0, 1.0, 0.0],
            [1.0, 3.0, 3.0, 1.0],
        ];
        for (n, row) in j.iter_mut().enumerate() {
            let shifted_s: f64 = (0..=n)
                .map(|i| binom[n][i] * (-u0).powi((n - i) as i32) * s_int[i])
                .sum();
            let poly = |h: &dyn Fn(f64) -> f64| {
                GL3.iter()
                    .map(|&(x, w)| {
                        let u = lo + x * (hi - lo);
                        w * (u - u0).powi(n as i32) * h(u)
                    })
                    .sum::<f64>()
                    * (hi - lo)
            };
            row[0] += poly(&h0_poly) + h0_s * shifted_s;
            row[1] += poly(&h1_poly) + h1_s * shifted_s;
        }
    }
    let size = cell.size();
    let (sx, sy) = (a / size.x, b / size.y);
    let jac = a * b;
    let m: [[f64; 2]; 4] = std::array::from_fn(|n| {
        [
            jac * j[n][0] * sx.powi(n as i32),
            jac * j[n][1] * sx.powi(n as i32) * sy,
        ]
    });
    (m[0][0] > 0.0).then_some(m)
}

/// `∫_{cell ∩ aperture} ℓᵢ(ξ)·(1 − η or η)` for the cubic Lagrange basis `ℓᵢ` ([`LAGRANGE_31`]):
/// index `j·4 + i`, `j = 0` the `η = 0` side.
pub(crate) fn lagrange_weights_31(m: &[[f64; 2]; 4]) -> [f64; 8] {
    let mut w = [0.0; 8];
    for (i, basis) in LAGRANGE_31.iter().enumerate() {
        let at = |col: usize| (0..4).map(|n| basis[n] * m[n][col]).sum::<f64>();
        let (all, top) = (at(0), at(1));
        w[i] = all - top;
        w[4 + i] = top;
    }
    w
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A regular `n`-gon of circumradius 1 (for comparing the ellipse's moments).
    fn ngon(n: usize, a: f64, b: f64) -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                DVec2::new(a * t.cos(), b * t.sin())
            })
            .collect()
    }

    /// The ellipse's moments against a 200 000-gon inscribed in it (area deficit ≈ 5·10⁻¹⁰), on
    /// cells inside, across the outline, tangent to it and containing it; the degree-1 moments
    /// against the static closed form's.
    #[test]
    fn ellipse_moments_31_match_a_fine_polygon() {
        let poly = ngon(200_000, 1.3, 0.9);
        let cells = [
            Rect::new(DVec2::new(-0.2, 0.1), DVec2::new(0.3, 0.4)),
            Rect::new(DVec2::new(0.5, -0.3), DVec2::new(1.5, 0.95)),
            Rect::new(DVec2::new(-1.3, -0.9), DVec2::new(1.3, 0.9)),
            Rect::new(DVec2::new(-2.0, 0.2), DVec2::new(-0.4, 1.0)),
            Rect::new(DVec2::new(1.2, -0.1), DVec2::new(1.2001, 0.1)),
        ];
        for cell in cells {
            let e = ellipse_moments_31(1.3, 0.9, &cell).unwrap();
            let p = polygon_moments_31(&poly, &cell).unwrap();
            for n in 0..4 {
                for m in 0..2 {
                    let tol = 2e-9 * e[0][0].max(1e-300) + 1e-15;
                    assert!(
                        (e[n][m] - p[n][m]).abs() < tol,
                        "{cell:?} {n} {m}: {e:?} vs {p:?}"
                    );
                }
            }
        }
    }

    /// Interior cells: `∫ξⁿηᵐ = A/((n + 1)(m + 1))`; the Lagrange weights integrate the basis.
    #[test]
    fn interior_cells_have_the_rectangle_moments() {
        let cell = Rect::new(DVec2::new(-0.1, 0.2), DVec2::new(0.15, 0.3));
        let a = cell.area();
        let square = [
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 1.0),
        ];
        for m in [
            polygon_moments_31(&square, &cell).unwrap(),
            ellipse_moments_31(1.0, 0.9, &cell).unwrap(),
        ] {
            for n in 0..4 {
                for k in 0..2 {
                    let want = a / ((n + 1) * (k + 1)) as f64;
                    assert!((m[n][k] - want).abs() < 1e-15, "{m:?}");
                }
            }
            // Simpson's 3/8 weights times ½ per η side.
            let w = lagrange_weights_31(&m);
            for (i, want) in [1.0, 3.0, 3.0, 1.0].iter().enumerate() {
                assert!((w[i] - a * want / 16.0).abs() < 1e-15, "{w:?}");
                assert!((w[4 + i] - a * want / 16.0).abs() < 1e-15, "{w:?}");
            }
        }
    }

    /// `H` against a fine midpoint sum of `h`, and `∫h = 1`, under a trapezoidal shutter.
    #[test]
    fn film_weight_integrates_to_one_and_its_cumulative_matches_a_fine_sum() {
        let time =
            TimeDensity::from_knots(vec![(0.0, 0.0), (0.005, 1.0), (0.015, 1.0), (0.02, 0.0)])
                .unwrap();
        for gamma in [130.0, -45.0, 0.7] {
            let w = FilmWeight::new(3.0, gamma, &time);
            assert!((w.total() - 1.0).abs() < 1e-14, "{}", w.total());
            let (lo, hi) = (w.kinks()[0], w.kinks()[w.kinks().len() - 1]);
            let n = 200_000;
            let du = (hi - lo) / f64::from(n);
            let mut acc = 0.0;
            for i in 0..n {
                let u = lo + (f64::from(i) + 0.5) * du;
                acc += w.density(u) * du;
                if i % 40_000 == 39_999 {
                    let at = lo + f64::from(i + 1) * du;
                    assert!((w.cumulative(at) - acc).abs() < 1e-8, "{gamma} {at}");
                }
            }
        }
    }

    use crate::oracle::layered::{LayeredScene, Outcomes};
    use crate::oracle::lens_cells::tests::square_scene;
    use crate::oracle::lens_cells::{Exact, LensCells};

    /// [`square_scene`] with its rectangle narrowed (so that its motion stays in the image) and
    /// moving along `x` at `speed_m_per_s`.
    fn moving_square_scene(depth_m: f64, speed_m_per_s: f64) -> LayeredScene {
        let mut scene = square_scene(depth_m);
        let layer = &mut scene.layers[0];
        layer.rect_m.max.x = 0.0267 * depth_m;
        layer.velocity_m_per_s = DVec2::new(speed_m_per_s, 0.0);
        scene
    }

    /// `∫_a^b f` by 3-point Gauss–Legendre on each piece between the sorted `kinks` (exact where
    /// `f` is a polynomial of degree ≤ 5 on each piece).
    pub(crate) fn gl3_pieces(f: &dyn Fn(f64) -> f64, a: f64, b: f64, kinks: &[f64]) -> f64 {
        let mut at = vec![a, b];
        at.extend(kinks.iter().copied().filter(|&k| k > a && k < b));
        at.sort_by(f64::total_cmp);
        at.windows(2)
            .map(|w| {
                GL3.iter()
                    .map(|&(x, wt)| wt * f(w[0] + x * (w[1] - w[0])))
                    .sum::<f64>()
                    * (w[1] - w[0])
            })
            .sum()
    }

    /// The exact hit probability of pixel `(x, y)`, independently of the fold and the lens cells:
    /// separable, `P_x·P_y`. `P_y` (static) is the pixel average of the clipped lens interval,
    /// piecewise linear in film `y`. `P_x = ∫dx ∫w(t)·len(x − γt) dt/(2·half)` as two nested exact
    /// rules: in `t` the integrand is piecewise quadratic with kinks at the shutter knots and where
    /// `x − γt` meets a kink `u_i` of `len`; in `x` the result is piecewise cubic with kinks at
    /// `u_i + γ·t_j`.
    fn separable_reference(
        scene: &LayeredScene,
        time: &TimeDensity,
        gamma: f64,
        x: u32,
        y: u32,
    ) -> f64 {
        let cam = &scene.camera;
        let layer = &scene.layers[0];
        let k = 1.0 - layer.depth_m / cam.focus_distance_m;
        let half = cam.aperture_bounds_m().max.x;
        let scale = layer.depth_m / cam.sensor_distance_m;
        let q = |axis: usize, p: f64| {
            let film = if axis == 0 {
                cam.film_point_m(p, 0.0)
            } else {
                cam.film_point_m(0.0, p)
            };
            film[axis] * scale
        };
        let length = |axis: usize, p: f64| {
            let (e0, e1) = (layer.rect_m.min[axis], layer.rect_m.max[axis]);
            let (a, b) = ((e0 - q(axis, p)) / k, (e1 - q(axis, p)) / k);
            (a.max(b).min(half) - a.min(b).max(-half)).max(0.0) / (2.0 * half)
        };
        // Film positions where a lens-interval end crosses ±half (len's kinks), per axis.
        let kinks = |axis: usize| -> Vec<f64> {
            let (qa, qb) = (q(axis, 0.0), q(axis, 1.0));
            let mut out = Vec::new();
            for e in [layer.rect_m.min[axis], layer.rect_m.max[axis]] {
                for l in [-half, half] {
                    out.push((e - k * l - qa) / (qb - qa));
                }
            }
            out
        };
        let (ky, kx) = (kinks(1), kinks(0));
        let y0 = f64::from(y);
        let py = gl3_pieces(&|p| length(1, p), y0, y0 + 1.0, &ky);
        let knots: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
        let (t0, t1) = time.support_s();
        let inner = |px: f64| {
            let mut tk = knots.clone();
            tk.extend(kx.iter().map(|u| (px - u) / gamma));
            gl3_pieces(&|t| time.pdf(t) * length(0, px - gamma * t), t0, t1, &tk)
        };
        let xk: Vec<f64> = kx
            .iter()
            .flat_map(|u| knots.iter().map(move |t| u + gamma * t))
            .collect();
        let x0 = f64::from(x);
        gl3_pieces(&inner, x0, x0 + 1.0, &xk) * py
    }

    fn closed_form(
        scene: &LayeredScene,
        time: &TimeDensity,
        gamma: f64,
        x: u32,
        y: u32,
        twin: bool,
    ) -> Exact {
        let ids = [[0, 0]];
        let outcomes = Outcomes {
            colours: vec![[1.0, 0.5, 0.25], [0.0; 3]],
            layer_ids: vec![[0, 0]],
            background: 1,
        };
        let layers = [scene.layers[0].at_time(0.0)];
        let weight = FilmWeight::new(f64::from(x), gamma, time);
        let mut cells = LensCells::weighted(scene, &layers, &ids, [x, y], Some(weight)).unwrap();
        if twin {
            cells.drop_weight_kink_events();
        }
        cells.integrate(&outcomes, &[0, 1], 2)
    }

    /// Every pixel of a 12×8 image, in front of and behind focus, under a box and a trapezoidal
    /// shutter (384 pixels): the folded closed form is within its proven bound of the independent
    /// exact value. Twin: without the weight's kinks among the lens events the cubic pieces are
    /// wrong, far outside the bound.
    #[test]
    fn motion_closed_form_is_within_its_bound_of_an_independent_exact_value() {
        let shutters = [
            TimeDensity::uniform(0.0, 0.02).unwrap(),
            TimeDensity::from_knots(vec![(0.0, 0.0), (0.005, 1.0), (0.015, 1.0), (0.02, 0.0)])
                .unwrap(),
        ];
        let (mut worst, mut worst_bound, mut caught, mut pixels) = (0.0_f64, 0.0_f64, 0, 0);
        for depth in [0.6, 2.5] {
            for time in &shutters {
                let scene = moving_square_scene(depth, 0.9);
                let cam = &scene.camera;
                let gamma = 0.9 * cam.sensor_distance_m * f64::from(cam.resolution_px[0])
                    / (depth * cam.sensor_width_m);
                for y in 0..8 {
                    for x in 0..12 {
                        let exact = separable_reference(&scene, time, gamma, x, y);
                        let e = closed_form(&scene, time, gamma, x, y, false);
                        let err = (e.probabilities[0] - exact)
                            .abs()
                            .max((e.probabilities[1] - (1.0 - exact)).abs());
                        assert!(
                            err <= e.bound,
                            "({x}, {y}) {depth} m: error {err:e} > bound {:e}",
                            e.bound
                        );
                        assert!(e.bound < 1e-8, "{}", e.bound);
                        assert!(e.missed.abs() < 1e-14);
                        worst = worst.max(err / e.bound);
                        worst_bound = worst_bound.max(e.bound);
                        let t = closed_form(&scene, time, gamma, x, y, true);
                        caught += usize::from((t.probabilities[0] - exact).abs() > t.bound);
                        pixels += 1;
                    }
                }
            }
        }
        eprintln!(
            "worst error / bound {worst:.3e} (largest bound {worst_bound:.1e}); twin outside its bound on {caught} of {pixels}"
        );
        assert!(caught > 40, "{caught}");
    }
}
