//! The equidistant fisheye's forward map and Jacobian over a box of normalised ideal points,
//! enclosed (`papers/lens-distortion.md` §9). With `s = r²`, `a(s) = atan(√s)/√s` and
//! `t = θ² = atan(√s)²`, the map is `x_d = σ(s)·x` with `σ = a·P(t)`,
//! `P(t) = 1 + k1t + k2t² + k3t³ + k4t⁴`, and its Jacobian `σ·I + 2σ_s·x xᵀ` with
//! `σ_s = a'·P + a²·P'(t)/(1 + s)`. Every factor is a function of `s` with no singularity at the
//! optical axis: `a` falls and `t` rises with `s`, and `a' = −∫₀¹ u²/(1 + su²)² du` rises, so each
//! is enclosed on `[s_lo, s_hi]` by its values at the ends.

use super::Iv;

/// Margin on libm's `atan` (documented within 1 ulp) and `sqrt` (exact rounding), as a relative
/// error of the pointwise `a`, `t` and `a'`, in units of `f64::EPSILON`.
const POINT_ULPS: f64 = 8.0;

/// Below this `s`, `a'(s)` is summed from its series (the closed form cancels).
const SERIES_BELOW: f64 = 1.0 / 16.0;

/// Terms of `a'(s) = Σ_{n≥1} (−1)ⁿ n sⁿ⁻¹/(2n + 1)` summed below [`SERIES_BELOW`]; the rest is
/// below the next term, `< 21·16⁻²⁰/43`.
const SERIES_TERMS: i32 = 20;

/// `[a(s), t(s), a'(s)]` at a point `s ≥ 0`, each with its absolute error bound.
fn point(s: f64) -> [(f64, f64); 3] {
    let eps = POINT_ULPS * f64::EPSILON;
    if s == 0.0 {
        return [(1.0, 0.0), (0.0, 0.0), (-1.0 / 3.0, eps)];
    }
    let r = s.sqrt();
    let theta = r.atan();
    let a = theta / r;
    let t = theta * theta;
    let da = if s < SERIES_BELOW {
        let sum: f64 = (1..=SERIES_TERMS)
            .rev()
            .map(|n| {
                let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
                sign * f64::from(n) * s.powi(n - 1) / f64::from(2 * n + 1)
            })
            .sum();
        (sum, eps)
    } else {
        let v = (1.0 / (1.0 + s) - a) / (2.0 * s);
        // |1/(1+s)| and |a| are ≤ 1: their errors (≤ eps each) over 2s, plus the last roundings.
        (v, 2.0 * eps / (2.0 * s) + eps * v.abs())
    };
    [(a, eps * a), (t, eps * t), da]
}

/// `a`, `t` and `a'` over the interval `s` (`s.lo ≥ 0`), enclosed by monotonicity.
fn radial_factors(s: Iv) -> [Iv; 3] {
    let [lo, hi] = [s.lo.max(0.0), s.hi].map(point);
    let widen = |(v, e): (f64, f64), down: bool| if down { v - e } else { v + e };
    let a = Iv::out(widen(hi[0], true), widen(lo[0], false));
    let t = Iv::out(widen(lo[1], true).max(0.0), widen(hi[1], false));
    let da = Iv::out(widen(lo[2], true), widen(hi[2], false));
    [a, t, da]
}

/// `σ` and `σ_s` over the normalised box with `s = x² + y²`, for coefficients `k`.
fn sigma(k: [f64; 4], s: Iv) -> [Iv; 2] {
    let [k1, k2, k3, k4] = k.map(Iv::point);
    let [a, t, da] = radial_factors(s);
    let one = Iv::point(1.0);
    let p = one.add(t.mul(k1.add(t.mul(k2.add(t.mul(k3.add(t.mul(k4))))))));
    let (two, three, four) = (Iv::point(2.0), Iv::point(3.0), Iv::point(4.0));
    let dp = k1.add(
        t.mul(
            two.mul(k2)
                .add(t.mul(three.mul(k3).add(t.mul(four.mul(k4))))),
        ),
    );
    let sig = a.mul(p);
    let dsig = da.mul(p).add(a.sqr().mul(dp).div(one.add(s)));
    [sig, dsig]
}

/// The forward map at the normalised box `x × y`, enclosed.
pub(super) fn forward(k: [f64; 4], x: Iv, y: Iv) -> [Iv; 2] {
    let s = x.sqr().add(y.sqr());
    let [sig, _] = sigma(k, s);
    [x.mul(sig), y.mul(sig)]
}

/// Sub-boxes per axis whose enclosures [`jacobian`] joins: an interval evaluation loses the
/// cancellation between `σ` and `2σ_s·x²` in proportion to the box's width, so the hull over
/// `n × n` sub-boxes is that much tighter (the Krawczyk test needs `‖I − B·J(Q)‖ < 1`).
const JACOBIAN_SPLITS: usize = 4;

/// The Jacobian `J[a][b] = ∂D_a/∂x_b` over the normalised box `x × y`, enclosed: the hull of
/// the enclosures over [`JACOBIAN_SPLITS`]² sub-boxes that share their cut points (so they
/// cover the box).
pub(super) fn jacobian(k: [f64; 4], x: Iv, y: Iv) -> [[Iv; 2]; 2] {
    let cuts = |v: Iv| {
        let n = JACOBIAN_SPLITS as f64;
        let mut c: Vec<f64> = (0..=JACOBIAN_SPLITS)
            .map(|i| v.lo + (v.hi - v.lo) * (i as f64 / n))
            .collect();
        c[JACOBIAN_SPLITS] = v.hi;
        c
    };
    let (cx, cy) = (cuts(x), cuts(y));
    let mut hull: Option<[[Iv; 2]; 2]> = None;
    for i in 0..JACOBIAN_SPLITS {
        for j in 0..JACOBIAN_SPLITS {
            let sub = box_jacobian(k, Iv::new(cx[i], cx[i + 1]), Iv::new(cy[j], cy[j + 1]));
            hull = Some(match hull {
                None => sub,
                Some(h) => [0, 1].map(|a| [0, 1].map(|b| h[a][b].join(sub[a][b]))),
            });
        }
    }
    hull.expect("at least one sub-box")
}

/// The Jacobian over one box, by interval evaluation of `σ·I + 2σ_s·x xᵀ`.
fn box_jacobian(k: [f64; 4], x: Iv, y: Iv) -> [[Iv; 2]; 2] {
    let (xx, yy, xy) = (x.sqr(), y.sqr(), x.mul(y));
    let [sig, dsig] = sigma(k, xx.add(yy));
    let two_ds = Iv::point(2.0).mul(dsig);
    let jxy = two_ds.mul(xy);
    [
        [sig.add(two_ds.mul(xx)), jxy],
        [jxy, sig.add(two_ds.mul(yy))],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::{Distortion, DistortionSpec};
    use glam::DVec2;

    const K: [f64; 4] = [-0.05, 0.004, 0.001, -0.0002];

    fn model() -> Distortion {
        let [k1, k2, k3, k4] = K;
        Distortion::new(DistortionSpec::Fisheye { k1, k2, k3, k4 }).unwrap()
    }

    fn contains(iv: Iv, v: f64) -> bool {
        iv.lo <= v && v <= iv.hi
    }

    /// `a'` from the series and from the closed form meet at the switch, and both match a
    /// central difference of `a`.
    #[test]
    fn the_derivative_of_atan_ratio_is_continuous_and_right() {
        for s in [
            1e-6,
            0.01,
            SERIES_BELOW * 0.999,
            SERIES_BELOW,
            0.5,
            3.0,
            40.0,
        ] {
            let h = 1e-6 * s.max(1e-3);
            let fd = (point(s + h)[0].0 - point(s - h)[0].0) / (2.0 * h);
            let (da, err) = point(s)[2];
            assert!((da - fd).abs() < 1e-7, "s {s}: {da} vs {fd}");
            assert!(err < 1e-13, "s {s}: error bound {err}");
        }
        let below = point(SERIES_BELOW.next_down())[2].0;
        let at = point(SERIES_BELOW)[2].0;
        assert!((below - at).abs() < 1e-14, "{below} vs {at}");
    }

    /// The enclosures contain the renderer's own forward map and Jacobian
    /// (`Distortion::distort`, `Distortion::jacobian`) at points of boxes on and off the axis.
    #[test]
    fn enclosures_hold_the_renderers_map_and_jacobian() {
        let d = model();
        for (c, w) in [
            (DVec2::ZERO, 0.01),
            (DVec2::new(0.3, -0.2), 0.05),
            (DVec2::new(1.5, 1.1), 0.1),
            (DVec2::new(-0.001, 0.002), 1e-4),
        ] {
            let (x, y) = (Iv::new(c.x - w, c.x + w), Iv::new(c.y - w, c.y + w));
            let f = forward(K, x, y);
            let j = jacobian(K, x, y);
            for i in 0..=8 {
                for k in 0..=8 {
                    let off = DVec2::new(f64::from(i) - 4.0, f64::from(k) - 4.0) * (w / 4.0);
                    let p = c + off;
                    let v = d.distort(p).unwrap();
                    assert!(contains(f[0], v.x) && contains(f[1], v.y), "{p}: {v} {f:?}");
                    let jp = d.jacobian(p);
                    let cols = [jp.x_axis, jp.y_axis];
                    for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                        let want = cols[b][a];
                        assert!(contains(j[a][b], want), "{p} J{a}{b}: {want} {:?}", j[a][b]);
                    }
                }
            }
            // Width O(box): a point box is a few ulps wide.
            let jp = jacobian(K, Iv::point(c.x), Iv::point(c.y));
            assert!(jp[0][0].hi - jp[0][0].lo < 1e-13, "{:?}", jp[0][0]);
        }
    }
}
