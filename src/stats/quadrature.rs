//! Globally adaptive Gauss–Kronrod (7–15) quadrature of vector-valued integrands, nested for 2D/3D:
//! the crate's one deterministic 1D integrator (the image oracle, the distribution consistency
//! checks in `super::consistency` (test-only), the Bessel function in the Poisson-disk spectrum).
//!
//! The oracle's integrands (aperture-averaged radiance as a function of film position and time) are
//! continuous but have kinks, and in focus even jumps, along lines we do not locate in advance. A
//! fixed rule would converge slowly there; bisection with the Kronrod error estimate concentrates
//! the nodes near the kinks. See `papers/layered-oracle.md` §4.
//!
//! Error control (QUADPACK QAG style): keep the subintervals in a list; repeatedly bisect the one with
//! the largest error estimate `|K15 − G7|` (max over components) until the summed estimate is below
//! `max(abs_tol, rel_tol·|I|)` (max-norm over components) or the subdivision cap is reached.

/// Kronrod 15-point nodes on `[-1, 1]` (non-negative half; the rule is symmetric).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights for [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss 7-point weights, for the odd-indexed Kronrod nodes 1, 3, 5, 7.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Subdivision cap per 1D integral; reaching it is reported through [`Estimate::converged`].
pub(crate) const MAX_INTERVALS: usize = 200;

/// An integral estimate with its error bound (max-norm over the `N` components).
#[derive(Debug, Clone, Copy)]
pub struct Estimate<const N: usize> {
    /// The integral, per component.
    pub value: [f64; N],
    /// Estimated absolute error (max over components).
    pub error: f64,
    /// Whether the requested tolerance was met within `MAX_INTERVALS` subintervals.
    pub converged: bool,
}

/// Tolerance of one integral: accept when `error ≤ max(abs, rel·max_k |I_k|)`.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    /// Absolute tolerance, in the integrand's units × the interval's.
    pub abs: f64,
    /// Relative tolerance, dimensionless.
    pub rel: f64,
}

impl Tolerance {
    /// A purely absolute tolerance (`rel = 0`).
    #[must_use]
    pub const fn absolute(abs: f64) -> Self {
        Self { abs, rel: 0.0 }
    }
}

fn max_abs<const N: usize>(v: &[f64; N]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// One Gauss–Kronrod 7–15 panel on `[a, b]`: (Kronrod value, |K15 − G7| max-norm).
fn gk15<const N: usize, F: FnMut(f64) -> [f64; N]>(f: &mut F, a: f64, b: f64) -> ([f64; N], f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut k = [0.0; N];
    let mut g = [0.0; N];
    let fc = f(c);
    for i in 0..N {
        k[i] = WGK[7] * fc[i];
        g[i] = WG[3] * fc[i];
    }
    for j in 0..7 {
        let dx = h * XGK[j];
        let f1 = f(c - dx);
        let f2 = f(c + dx);
        for i in 0..N {
            let s = f1[i] + f2[i];
            k[i] += WGK[j] * s;
            if j % 2 == 1 {
                g[i] += WG[j / 2] * s;
            }
        }
    }
    let mut err = 0.0_f64;
    for i in 0..N {
        k[i] *= h;
        g[i] *= h;
        err = err.max((k[i] - g[i]).abs());
    }
    (k, err)
}

/// Integrate `f` over `[a, b]`, first split at the `breakpoints` (any order) inside it (known kinks
/// or jumps). Deterministic: the same `f`, interval and tolerance give bitwise-identical results.
pub fn integrate<const N: usize, F: FnMut(f64) -> [f64; N]>(
    mut f: F,
    a: f64,
    b: f64,
    breakpoints: &[f64],
    tol: Tolerance,
) -> Estimate<N> {
    let mut edges = vec![a];
    edges.extend(breakpoints.iter().copied().filter(|&x| x > a && x < b));
    edges.push(b);
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    let mut panels: Vec<(f64, f64, [f64; N], f64)> = edges
        .windows(2)
        .map(|w| {
            let (v, e) = gk15(&mut f, w[0], w[1]);
            (w[0], w[1], v, e)
        })
        .collect();
    loop {
        let mut total = [0.0; N];
        let mut err = 0.0;
        for p in &panels {
            for (t, v) in total.iter_mut().zip(&p.2) {
                *t += v;
            }
            err += p.3;
        }
        let target = tol.abs.max(tol.rel * max_abs(&total));
        if err <= target || panels.len() >= MAX_INTERVALS {
            return Estimate {
                value: total,
                error: err,
                converged: err <= target,
            };
        }
        let worst = panels
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.3.total_cmp(&y.1.3))
            .map(|(i, _)| i)
            .unwrap_or(0);
        let (lo, hi, _, _) = panels.swap_remove(worst);
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            // Interval at floating-point resolution: cannot refine further.
            return Estimate {
                value: total,
                error: err,
                converged: false,
            };
        }
        let (v1, e1) = gk15(&mut f, lo, mid);
        let (v2, e2) = gk15(&mut f, mid, hi);
        panels.push((lo, mid, v1, e1));
        panels.push((mid, hi, v2, e2));
    }
}

/// Per-component tolerance of [`integrate_components`]: component `k` is accepted when its summed
/// error estimate is at most `max(abs[k], rel·|I_k|)`, so a dim component is not controlled only
/// relative to a bright one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ComponentTolerance<'a> {
    /// Absolute floor per component, in the integrand's units × the interval's.
    pub(crate) abs: &'a [f64],
    /// Relative tolerance, the same for every component.
    pub(crate) rel: f64,
}

/// An integral of a vector integrand of run-time length, with per-component error estimates.
#[derive(Debug, Clone)]
pub(crate) struct ComponentEstimate {
    /// The integral, per component.
    pub(crate) value: Vec<f64>,
    /// Estimated absolute error per component (summed `|K15 − G7|` over the panels).
    pub(crate) error: Vec<f64>,
    /// Whether every component met its tolerance within [`MAX_INTERVALS`] subintervals.
    pub(crate) converged: bool,
}

/// One Gauss–Kronrod 7–15 panel of a slice-valued integrand: Kronrod values into `k`, per-component
/// `|K15 − G7|` into `err` (the same rule and summation order as [`gk15`]).
fn gk15_slice<F: FnMut(f64, &mut [f64])>(
    f: &mut F,
    a: f64,
    b: f64,
    k: &mut [f64],
    err: &mut [f64],
    buf: &mut [f64],
) {
    let n = k.len();
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let (f1, rest) = buf.split_at_mut(n);
    let (f2, g) = rest.split_at_mut(n);
    let g = &mut g[..n];
    f(c, f1);
    for i in 0..n {
        k[i] = WGK[7] * f1[i];
        g[i] = WG[3] * f1[i];
    }
    for j in 0..7 {
        let dx = h * XGK[j];
        f(c - dx, f1);
        f(c + dx, f2);
        for i in 0..n {
            let s = f1[i] + f2[i];
            k[i] += WGK[j] * s;
            if j % 2 == 1 {
                g[i] += WG[j / 2] * s;
            }
        }
    }
    for i in 0..n {
        k[i] *= h;
        g[i] *= h;
        err[i] = (k[i] - g[i]).abs();
    }
}

/// Integrate a vector integrand of length `dim` (`f(x, out)` fills `out`) over `[a, b]`, split
/// first at `breakpoints`, with a per-component tolerance (QUADPACK QAG style: bisect the panel
/// whose error is largest relative to its component's target). Deterministic.
pub(crate) fn integrate_components<F: FnMut(f64, &mut [f64])>(
    mut f: F,
    dim: usize,
    a: f64,
    b: f64,
    breakpoints: &[f64],
    tol: ComponentTolerance<'_>,
) -> ComponentEstimate {
    assert_eq!(tol.abs.len(), dim, "one absolute tolerance per component");
    let mut edges = vec![a];
    edges.extend(breakpoints.iter().copied().filter(|&x| x > a && x < b));
    edges.push(b);
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    let mut buf = vec![0.0; 3 * dim];
    // Panels: bounds, and per-component values and errors in flat arrays (panel i at i·dim).
    let mut bounds: Vec<(f64, f64)> = Vec::with_capacity(edges.len() + 8);
    let mut vals: Vec<f64> = Vec::with_capacity((edges.len() + 8) * dim);
    let mut errs: Vec<f64> = Vec::with_capacity((edges.len() + 8) * dim);
    let mut push = |lo: f64,
                    hi: f64,
                    bounds: &mut Vec<(f64, f64)>,
                    vals: &mut Vec<f64>,
                    errs: &mut Vec<f64>,
                    buf: &mut [f64]| {
        let at = vals.len();
        vals.resize(at + dim, 0.0);
        errs.resize(at + dim, 0.0);
        gk15_slice(&mut f, lo, hi, &mut vals[at..], &mut errs[at..], buf);
        bounds.push((lo, hi));
    };
    for w in edges.windows(2) {
        push(w[0], w[1], &mut bounds, &mut vals, &mut errs, &mut buf);
    }
    let mut total = vec![0.0; dim];
    let mut err = vec![0.0; dim];
    let mut target = vec![0.0; dim];
    loop {
        total.iter_mut().for_each(|t| *t = 0.0);
        err.iter_mut().for_each(|t| *t = 0.0);
        for p in 0..bounds.len() {
            for i in 0..dim {
                total[i] += vals[p * dim + i];
                err[i] += errs[p * dim + i];
            }
        }
        let mut ok = true;
        for i in 0..dim {
            target[i] = tol.abs[i].max(tol.rel * total[i].abs());
            ok &= err[i] <= target[i];
        }
        if ok || bounds.len() >= MAX_INTERVALS {
            return ComponentEstimate {
                value: total,
                error: err,
                converged: ok,
            };
        }
        // The panel contributing most to the worst component, relative to that target.
        let score = |p: usize| {
            (0..dim)
                .map(|i| errs[p * dim + i] / target[i].max(f64::MIN_POSITIVE))
                .fold(0.0_f64, f64::max)
        };
        let worst = (0..bounds.len())
            .max_by(|&x, &y| score(x).total_cmp(&score(y)))
            .unwrap_or(0);
        let (lo, hi) = bounds.swap_remove(worst);
        let last = bounds.len();
        if worst != last {
            for i in 0..dim {
                vals[worst * dim + i] = vals[last * dim + i];
                errs[worst * dim + i] = errs[last * dim + i];
            }
        }
        vals.truncate(last * dim);
        errs.truncate(last * dim);
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            return ComponentEstimate {
                value: total,
                error: err,
                converged: false,
            };
        }
        push(lo, mid, &mut bounds, &mut vals, &mut errs, &mut buf);
        push(mid, hi, &mut bounds, &mut vals, &mut errs, &mut buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TIGHT: Tolerance = Tolerance {
        abs: 1e-12,
        rel: 1e-10,
    };

    #[test]
    fn polynomials_up_to_degree_22_are_exact_on_one_panel() {
        // K15 integrates degree 3·7+1 = 22 exactly.
        let e = integrate(|x| [x.powi(22)], 0.0, 1.0, &[], TIGHT);
        assert!((e.value[0] - 1.0 / 23.0).abs() < 1e-15);
    }

    #[test]
    fn a_jump_is_resolved_by_subdivision() {
        let jump = 0.3271; // off every dyadic point
        let e = integrate(
            |x| [if x < jump { 1.0 } else { 3.0 }],
            0.0,
            1.0,
            &[],
            Tolerance {
                abs: 1e-9,
                rel: 0.0,
            },
        );
        assert!(e.converged);
        let exact = jump + 3.0 * (1.0 - jump);
        assert!((e.value[0] - exact).abs() < 1e-9, "{}", e.value[0] - exact);
    }

    #[test]
    fn a_kink_meets_a_relative_tolerance() {
        let e = integrate(|x| [(x - 0.3).abs(), x], -1.0, 1.0, &[], TIGHT);
        assert!(e.converged);
        assert!((e.value[0] - (1.3f64.powi(2) + 0.7f64.powi(2)) / 2.0).abs() < 1e-10);
        assert!(e.value[1].abs() < 1e-14);
    }

    #[test]
    fn component_tolerance_controls_a_dim_component_on_its_own_scale() {
        // A bright kinked component beside one 1e-6 times dimmer: the dim one must meet its own
        // relative target, not one relative to the bright component.
        let kink = 0.3137;
        let f = |x: f64, out: &mut [f64]| {
            out[0] = (x - kink).abs();
            out[1] = 1e-6 * (x - kink).abs().sqrt();
        };
        let exact_dim = 1e-6 * (2.0 / 3.0) * (kink.powf(1.5) + (1.0 - kink).powf(1.5));
        let e = integrate_components(
            f,
            2,
            0.0,
            1.0,
            &[],
            ComponentTolerance {
                abs: &[1e-15, 1e-21],
                rel: 1e-8,
            },
        );
        assert!(e.converged);
        assert!(
            ((e.value[1] - exact_dim) / exact_dim).abs() < 1e-7,
            "{:e}",
            e.value[1] - exact_dim
        );
        assert!(e.error[1] <= 1e-8 * e.value[1] + 1e-21);
        // The same integrand through the const-size integrator agrees on the bright component.
        let c = integrate(|x| [(x - kink).abs()], 0.0, 1.0, &[], TIGHT);
        assert!((c.value[0] - e.value[0]).abs() < 1e-9);
    }

    #[test]
    fn smooth_functions_and_unsorted_breakpoints() {
        let abs = Tolerance::absolute(1e-12);
        let cubic = integrate(|x| [x * x * x], 0.0, 2.0, &[], abs);
        assert!((cubic.value[0] - 4.0).abs() < 1e-12);
        let sine = integrate(|x| [x.sin()], 0.0, std::f64::consts::PI, &[], abs);
        assert!((sine.value[0] - 2.0).abs() < 1e-10);
        let kink = |x: f64| [(x - 0.3137).abs() + (x - 0.71).abs()];
        let exact =
            0.5 * (0.3137f64.powi(2) + 0.6863f64.powi(2) + 0.71f64.powi(2) + 0.29f64.powi(2));
        let split = integrate(kink, 0.0, 1.0, &[0.71, 0.3137, 5.0], abs);
        assert!(split.converged);
        assert!((split.value[0] - exact).abs() < 1e-12);
    }
}
