//! The weighted least-squares quasi-likelihood of an image under an oracle, and its one-parameter profile
//! (`papers/diagnosis.md` §2–3).

use super::super::image::ExpectedImage;

/// The generalised sum of squares of an N-spp image against an oracle, with weights fixed by a
/// reference oracle (the quasi-likelihood of `papers/diagnosis.md` §2):
/// `Q(m) = Σ_pixels (x − m)ᵀ W (x − m)`, `W = N (Σ + F)⁻¹` from the reference, with `Σ` the
/// pixel's one-sample covariance of its three channels (they are one sample's outcome colour, so
/// they are correlated: perfectly for two outcomes) and `F` the diagonal floor (`entry_floor`).
/// With the scene's own oracle as the reference, `W ≤ NΣ⁻¹`: the inverse covariance of each pixel
/// under "the renderer is right", or less where floored, which is what makes the likelihood-ratio
/// test calibrated (conservative where floored).
#[derive(Debug, Clone)]
pub(crate) struct Likelihood<'a> {
    /// The judged image, row-major RGB.
    pub image: &'a [[f64; 3]],
    /// Per-pixel weight matrices `W`, symmetric, upper triangle `[rr, rg, rb, gg, gb, bb]`.
    pub weights: Vec<[f64; 6]>,
}

/// The per-channel variance floor of a scene whose largest radiance per channel is `max_radiance`.
#[must_use]
pub(crate) fn variance_floor(max_radiance: [f64; 3]) -> [f64; 3] {
    max_radiance.map(|m| (FLOOR_SHARE * m * m).max(1e-300))
}

/// Share of the squared largest radiance below which an entry's one-sample variance is taken as
/// that floor: the variance of a pixel that sees full contrast with probability 1e-6.
pub(crate) const FLOOR_SHARE: f64 = 1e-6;

/// The variance floor of pixel `i`'s channels in an `spp`-spp image: the larger of the scene's
/// floor ([`variance_floor`]) and the one-sample variance of an outcome seen once in `spp`
/// samples, `Δ²/N` with `Δ` the spread of the outcomes the pixel can reach (`papers/diagnosis.md`
/// §2). An outcome the oracle puts at probability ≈ 0 that a sample hits once then adds ≈ 1 per
/// channel to `Q`, not `N·Δ²/floor`.
#[must_use]
pub(crate) fn entry_floor(
    expected: &ExpectedImage,
    i: usize,
    spp: u32,
    scene_floor: [f64; 3],
) -> [f64; 3] {
    let n = f64::from(spp.max(1));
    let spread = outcome_spread(expected, i);
    std::array::from_fn(|c| (spread[c] * spread[c] / n).max(scene_floor[c]))
}

/// Per channel, the largest minus the smallest value of the outcomes pixel `i` can reach
/// (including those of probability 0).
fn outcome_spread(expected: &ExpectedImage, i: usize) -> [f64; 3] {
    let law = expected.pixel_law(i);
    std::array::from_fn(|c| {
        let (lo, hi) = law.ids.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &id| {
            let v = expected.outcomes[id as usize][c];
            (lo.min(v), hi.max(v))
        });
        (hi - lo).max(0.0)
    })
}

/// Index of `(c, d)` in a symmetric 3×3 matrix's upper triangle.
const SYM: [[usize; 3]; 3] = [[0, 1, 2], [1, 3, 4], [2, 4, 5]];

/// `aᵀ M b` for a symmetric `M`.
fn quad(m: &[f64; 6], a: [f64; 3], b: [f64; 3]) -> f64 {
    let mut s = 0.0;
    for c in 0..3 {
        for d in 0..3 {
            s += a[c] * m[SYM[c][d]] * b[d];
        }
    }
    s
}

/// `aᵀ |M| b` (entrywise absolute value), for bounds.
fn abs_quad(m: &[f64; 6], a: [f64; 3], b: [f64; 3]) -> f64 {
    let mut s = 0.0;
    for c in 0..3 {
        for d in 0..3 {
            s += a[c] * m[SYM[c][d]].abs() * b[d];
        }
    }
    s
}

/// The inverse of a symmetric positive definite 3×3 matrix (adjugate over determinant) and its
/// determinant.
fn inverse_and_det(m: &[f64; 6]) -> ([f64; 6], f64) {
    let [a, b, c, d, e, f] = *m;
    let (ca, cb, cc) = (d * f - e * e, c * e - b * f, b * e - c * d);
    let det = a * ca + b * cb + c * cc;
    let inv = [
        ca / det,
        cb / det,
        cc / det,
        (a * f - c * c) / det,
        (b * c - a * e) / det,
        (a * d - b * b) / det,
    ];
    (inv, det)
}

/// Pixel `i`'s one-sample channel covariance plus the diagonal floor `floor`.
fn floored_covariance(expected: &ExpectedImage, i: usize, floor: [f64; 3]) -> [f64; 6] {
    let law = expected.pixel_law(i);
    let m = expected.mean[i];
    let mut cov = [0.0; 6];
    for (&id, &p) in law.ids.iter().zip(law.probabilities) {
        let o = expected.outcomes[id as usize];
        let r: [f64; 3] = std::array::from_fn(|c| o[c] - m[c]);
        for (k, (c, d)) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
            .into_iter()
            .enumerate()
        {
            cov[k] += p * r[c] * r[d];
        }
    }
    for c in 0..3 {
        let k = SYM[c][c];
        cov[k] = cov[k].max(0.0) + floor[c];
    }
    cov
}

fn residual(x: [f64; 3], m: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|c| x[c] - m[c])
}

impl<'a> Likelihood<'a> {
    /// The weights of `reference` for `image` at `spp` in a scene whose largest radiance per
    /// channel is `max_radiance`.
    #[must_use]
    pub fn new(
        image: &'a [[f64; 3]],
        spp: u32,
        reference: &ExpectedImage,
        max_radiance: [f64; 3],
    ) -> Self {
        let n = f64::from(spp.max(1));
        let floor = variance_floor(max_radiance);
        let weights = (0..reference.mean.len())
            .map(|i| {
                let f = entry_floor(reference, i, spp, floor);
                inverse_and_det(&floored_covariance(reference, i, f))
                    .0
                    .map(|w| n * w)
            })
            .collect();
        Self { image, weights }
    }

    /// `Q` under `expected` (+∞ for an image of another size).
    #[must_use]
    pub(crate) fn deviance(&self, expected: &ExpectedImage) -> f64 {
        self.deviance_of_mean(&expected.mean)
    }

    /// `Q` under an oracle whose means are `mean` (+∞ for an image of another size).
    #[must_use]
    pub(crate) fn deviance_of_mean(&self, mean: &[[f64; 3]]) -> f64 {
        if mean.len() != self.image.len() || self.weights.len() != self.image.len() {
            return f64::INFINITY;
        }
        let mut q = 0.0;
        for ((x, m), w) in self.image.iter().zip(mean).zip(&self.weights) {
            let r = residual(*x, *m);
            q += quad(w, r, r);
        }
        q
    }

    /// The linear statistic of a simple alternative `alt` against `null`: `T = Σ (x − m₀)ᵀW Δ`
    /// with `Δ = m₁ − m₀`, and its null variance `K = Σ ΔᵀWΔ` (`Q(m₀) − Q(m₁) = 2T − K`).
    #[must_use]
    pub(crate) fn shift_statistic(&self, null: &ExpectedImage, alt: &ExpectedImage) -> (f64, f64) {
        let (mut t, mut k) = (0.0, 0.0);
        for (i, x) in self
            .image
            .iter()
            .enumerate()
            .take(null.mean.len().min(alt.mean.len()))
        {
            let w = &self.weights[i];
            let r = residual(*x, null.mean[i]);
            let delta = residual(alt.mean[i], null.mean[i]);
            t += quad(w, r, delta);
            k += quad(w, delta, delta);
        }
        (t, k)
    }

    /// The Gaussian deviance of the image under `expected` with that oracle's own covariances,
    /// `Σ N rᵀ(Σ + F)⁻¹r + ln det(Σ + F)`, the floor `F` = `entry_floor` of `floor_from` (the
    /// scene's oracle: one floor for every candidate, so that they differ only by their means and
    /// covariances, not by which outcomes each can reach): for ranking candidate cameras that are
    /// all significant, never for a p-value (§3).
    #[must_use]
    pub(crate) fn own_variance_deviance(
        &self,
        expected: &ExpectedImage,
        spp: u32,
        floor_from: &ExpectedImage,
        floor: [f64; 3],
    ) -> f64 {
        let n = f64::from(spp.max(1));
        let mut d = 0.0;
        let pixels = expected.mean.len().min(floor_from.mean.len());
        for (i, x) in self.image.iter().enumerate().take(pixels) {
            let f = entry_floor(floor_from, i, spp, floor);
            let (inv, det) = inverse_and_det(&floored_covariance(expected, i, f));
            let r = residual(*x, expected.mean[i]);
            d += n * quad(&inv, r, r) + det.ln();
        }
        d
    }

    /// The oracle's error in the means: `ε = TV error × the channel's outcome spread` per entry.
    fn mean_errors(expected: &ExpectedImage, i: usize) -> [f64; 3] {
        let tv = expected.tv_error_estimate(i);
        if tv <= 0.0 {
            return [0.0; 3];
        }
        outcome_spread(expected, i).map(|d| tv * d)
    }

    /// A bound on `|Q − Q_exact|` from the oracle's error in the means (`|m − m_exact| ≤ ε`
    /// per channel): `Σ 2|r|ᵀ|W|ε + εᵀ|W|ε`.
    #[must_use]
    pub(crate) fn error_bound(&self, expected: &ExpectedImage) -> f64 {
        let mut b = 0.0;
        for (i, x) in self.image.iter().enumerate().take(expected.mean.len()) {
            let eps = Self::mean_errors(expected, i);
            let r = residual(*x, expected.mean[i]).map(f64::abs);
            let w = &self.weights[i];
            b += 2.0 * abs_quad(w, r, eps) + abs_quad(w, eps, eps);
        }
        b
    }

    /// A bound on `T`'s error from both oracles' errors:
    /// `Σ |x − m₀|ᵀ|W|(ε₀ + ε₁) + (|Δ| + ε₀ + ε₁)ᵀ|W|ε₀`, with `ε₀, ε₁` the null's and the
    /// alternative's mean errors.
    #[must_use]
    pub(crate) fn shift_error_bound(&self, null: &ExpectedImage, alt: &ExpectedImage) -> f64 {
        let mut b = 0.0;
        for (i, x) in self
            .image
            .iter()
            .enumerate()
            .take(null.mean.len().min(alt.mean.len()))
        {
            let (e0, e1) = (Self::mean_errors(null, i), Self::mean_errors(alt, i));
            let w = &self.weights[i];
            let r = residual(*x, null.mean[i]).map(f64::abs);
            let delta = residual(alt.mean[i], null.mean[i]).map(f64::abs);
            let e01: [f64; 3] = std::array::from_fn(|c| e0[c] + e1[c]);
            let reach: [f64; 3] = std::array::from_fn(|c| delta[c] + e01[c]);
            b += abs_quad(w, r, e01) + abs_quad(w, reach, e0);
        }
        b
    }
}

/// The range a parameter is searched over, in its own unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    /// Lower end.
    pub(crate) lo: f64,
    /// Upper end (`lo` + one period when `periodic`).
    pub(crate) hi: f64,
    /// The scene's value (inside the range).
    pub(crate) null: f64,
    /// Search `ln θ` (scales) rather than `θ`.
    pub(crate) log: bool,
    /// The parameter is periodic with period `hi − lo` (blade rotation).
    pub(crate) periodic: bool,
    /// Grid points of the coarse search.
    pub(crate) grid: usize,
}

/// The profile of `D` along one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Profile {
    /// Where `D` is least.
    pub(crate) estimate: f64,
    /// `D` there.
    pub(crate) deviance_at_estimate: f64,
    /// `D` at the scene's value.
    pub(crate) deviance_at_null: f64,
    /// `{θ : D(θ) − D(θ̂) ≤ crit}` (its hull), in the parameter's unit.
    pub(crate) interval: [f64; 2],
    /// Whether the interval reaches the end of the searched range on that side.
    pub(crate) open: [bool; 2],
    /// Calls of the deviance (an evaluator may answer some without integrating, from a cache).
    pub(crate) evaluations: usize,
}

/// Golden-section iterations inside the best grid cell pair (shrinks it by 0.618¹² ≈ 3e-3).
const GOLDEN_STEPS: usize = 12;
/// Bisection steps for each interval end.
const BISECT_STEPS: usize = 7;

impl Axis {
    /// The scene's value as the search evaluates it (through the search coordinate and back).
    #[must_use]
    pub(crate) fn searched_null(&self) -> f64 {
        self.value_at(self.coordinate(self.null))
    }
    fn coordinate(&self, t: f64) -> f64 {
        if self.log { t.ln() } else { t }
    }
    fn value_at(&self, u: f64) -> f64 {
        if self.log { u.exp() } else { u }
    }
}

/// Minimise `deviance(θ)` over `axis` (grid, then golden section between the best point's grid
/// neighbours) and bound the interval where it is within `crit` of the minimum (bisection between
/// the last grid point inside and the first outside). `deviance` returns +∞ where the camera is
/// invalid.
pub(crate) fn profile(deviance: &(dyn Fn(f64) -> f64 + Sync), axis: &Axis, crit: f64) -> Profile {
    use rayon::prelude::*;
    let (ulo, uhi) = (axis.coordinate(axis.lo), axis.coordinate(axis.hi));
    let g = axis.grid.max(3);
    let step = if axis.periodic {
        (uhi - ulo) / g as f64
    } else {
        (uhi - ulo) / (g - 1) as f64
    };
    let mut us: Vec<f64> = (0..g).map(|k| ulo + step * k as f64).collect();
    let u_null = axis.coordinate(axis.null);
    let f = |u: f64| deviance(axis.value_at(u));
    let grid: Vec<f64> = us.par_iter().map(|&u| f(u)).collect();
    let d_null = f(u_null);
    let mut evaluations = g + 1;
    if grid.iter().all(|&d| d == d_null) {
        // The parameter does not change the image: the search below would only confirm it.
        return Profile {
            estimate: axis.null,
            deviance_at_estimate: d_null,
            deviance_at_null: d_null,
            interval: [axis.lo, axis.hi],
            open: [true, true],
            evaluations,
        };
    }
    let best = (0..g)
        .min_by(|&a, &b| grid[a].total_cmp(&grid[b]))
        .unwrap_or(0);
    // The bracket around the best grid point; for a periodic axis it may cross the wrap.
    let (a, b) = if axis.periodic {
        (us[best] - step, us[best] + step)
    } else {
        (us[best.saturating_sub(1)], us[(best + 1).min(g - 1)])
    };
    let (mut u_hat, mut d_hat) = golden_section(&f, [a, b]);
    evaluations += 2 + GOLDEN_STEPS;
    if grid[best] < d_hat {
        (u_hat, d_hat) = (us[best], grid[best]);
    }
    if d_null <= d_hat {
        (u_hat, d_hat) = (u_null, d_null);
    }
    if axis.periodic {
        // Grid points unrolled around the estimate: half a period each side.
        let period = uhi - ulo;
        for u in &mut us {
            *u += ((u_hat - *u) / period).round() * period;
        }
    }
    let mut ends = [0.0; 2];
    let mut open = [false; 2];
    for (side, sign) in [(0usize, -1.0f64), (1, 1.0)] {
        let end = interval_end(&f, (&us, &grid), (u_hat, d_hat), sign, crit);
        let Some((u, spent)) = end else {
            open[side] = true;
            ends[side] = if axis.periodic {
                u_hat + sign * 0.5 * (uhi - ulo)
            } else if side == 0 {
                ulo
            } else {
                uhi
            };
            continue;
        };
        ends[side] = u;
        evaluations += spent;
    }
    Profile {
        estimate: axis.value_at(u_hat),
        deviance_at_estimate: d_hat,
        deviance_at_null: d_null,
        interval: [axis.value_at(ends[0]), axis.value_at(ends[1])],
        open,
        evaluations,
    }
}

/// Golden-section minimisation of `f` on `[a, b]` ([`GOLDEN_STEPS`] steps after the first two
/// evaluations): the best point and its value.
fn golden_section(f: &impl Fn(f64) -> f64, [mut a, mut b]: [f64; 2]) -> (f64, f64) {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..GOLDEN_STEPS {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - ratio * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + ratio * (b - a);
            fd = f(d);
        }
    }
    if fc < fd { (c, fc) } else { (d, fd) }
}

/// The end of the interval on the side `sign` of the estimate `u_hat` (deviance `d_hat`) where
/// the deviance is within `crit` of it: bisection between the last grid point `(us, grid)` inside
/// and the first outside. `None` where no grid point on that side is outside; else the end and
/// the evaluations spent.
fn interval_end(
    f: &impl Fn(f64) -> f64,
    (us, grid): (&[f64], &[f64]),
    (u_hat, d_hat): (f64, f64),
    sign: f64,
    crit: f64,
) -> Option<(f64, usize)> {
    let mut outward: Vec<(f64, f64)> = us
        .iter()
        .zip(grid)
        .filter(|(u, _)| sign * (**u - u_hat) > 0.0)
        .map(|(u, v)| (*u, *v))
        .collect();
    outward.sort_by(|p, q| (sign * p.0).total_cmp(&(sign * q.0)));
    let outside = outward.iter().find(|(_, v)| *v - d_hat > crit).copied();
    let (u_out, _) = outside?;
    let mut inside = outward
        .iter()
        .take_while(|(u, _)| sign * (*u - u_out) < 0.0)
        .filter(|(_, v)| *v - d_hat <= crit)
        .map(|(u, _)| *u)
        .last()
        .unwrap_or(u_hat);
    let mut out = u_out;
    for _ in 0..BISECT_STEPS {
        let mid = 0.5 * (inside + out);
        if f(mid) - d_hat > crit {
            out = mid;
        } else {
            inside = mid;
        }
    }
    Some((out, BISECT_STEPS))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oracle::image::{ErrorKind, PixelResult};
    use crate::sampling::rng::keyed_rng;
    use rand::RngExt;

    /// `pixels` pixels, each black with probability `1 − p` and `colour` with probability `p`.
    fn two_outcome_image(pixels: u32, p: f64, colour: [f64; 3]) -> ExpectedImage {
        let law = PixelResult {
            ids: vec![0, 1],
            probabilities: vec![1.0 - p, p],
            errors: vec![0.0, 0.0],
            edge_sensitivity_per_rad: 0.0,
            converged: true,
            error_kind: ErrorKind::Bound,
        };
        let laws = vec![law; pixels as usize];
        ExpectedImage::from_pixel_laws(pixels, 1, vec![[0.0; 3], colour], laws, 1e-6)
    }

    #[test]
    fn a_grey_two_outcome_pixel_counts_once_not_once_per_channel() {
        // One sample's colour fills all three channels: a residual along the colour is one
        // standard deviation's worth of evidence, not three.
        let (p, n) = (0.3, 100u32);
        let e = two_outcome_image(1, p, [1.0, 1.0, 1.0]);
        let sd = (p * (1.0 - p) / f64::from(n)).sqrt();
        let x = [[p + sd; 3]];
        let q = Likelihood::new(&x, n, &e, [1.0; 3]);
        let d = q.deviance(&e);
        // 1, less the one-hit floor 1/N per channel added to the variance 3p(1 − p) along grey.
        let v = 3.0 * p * (1.0 - p);
        let expected = v / (v + 1.0 / f64::from(n));
        assert!((d - expected).abs() < 1e-9, "{d} {expected}");
    }

    #[test]
    fn the_linear_statistic_has_the_variance_it_claims_on_correlated_channels() {
        // T = Σ rᵀWΔ over 400 pixels of a coloured two-outcome law at N = 64: Var T = K.
        let (p, n, pixels) = (0.2, 64u32, 400u32);
        let null = two_outcome_image(pixels, p, [1.0, 0.7, 0.4]);
        let alt = two_outcome_image(pixels, p + 0.01, [1.0, 0.7, 0.4]);
        let mut rng = keyed_rng(7, &[0xD1A6]);
        let trials = 400;
        let mut z2 = 0.0;
        for _ in 0..trials {
            let x: Vec<[f64; 3]> = (0..pixels)
                .map(|_| {
                    let hits = (0..n).filter(|_| rng.random::<f64>() < p).count() as f64;
                    [1.0, 0.7, 0.4].map(|c| c * hits / f64::from(n))
                })
                .collect();
            let q = Likelihood::new(&x, n, &null, [1.0, 0.7, 0.4]);
            let (t, k) = q.shift_statistic(&null, &alt);
            z2 += t * t / k;
        }
        // Mean of z² is 1 (3 if the channels were counted as independent); its standard error
        // over 400 trials is ≈ 0.07.
        let mean = z2 / f64::from(trials);
        assert!((0.75..1.3).contains(&mean), "{mean}");
    }

    #[test]
    fn an_outcome_the_oracle_misses_costs_one_hit_not_the_scene_floor() {
        // The oracle puts the white outcome at probability 0; the image saw it once in N.
        let n = 1024u32;
        let e = two_outcome_image(1, 0.0, [1.0; 3]);
        let x = [[1.0 / f64::from(n); 3]];
        let q = Likelihood::new(&x, n, &e, [1.0; 3]);
        let d = q.deviance(&e);
        // 1 per channel (the floor is per channel), not N/FLOOR_SHARE/N² ≈ 1000 per channel.
        assert!((d - 3.0).abs() < 1e-9, "{d}");
    }

    #[test]
    fn the_three_by_three_inverse_is_the_inverse() {
        let m = [4.0, 1.0, 0.5, 3.0, 0.2, 2.0];
        let (inv, det) = inverse_and_det(&m);
        for c in 0..3 {
            for d in 0..3 {
                let prod: f64 = (0..3).map(|k| m[SYM[c][k]] * inv[SYM[k][d]]).sum();
                assert!((prod - f64::from(u8::from(c == d))).abs() < 1e-12);
            }
        }
        assert!((det - (4.0 * (6.0 - 0.04) - (2.0 - 0.1) + 0.5 * (0.2 - 1.5))).abs() < 1e-12);
    }

    #[test]
    fn a_parabola_profile_has_its_minimum_and_its_crit_interval() {
        // D(θ) = 4(θ − 1.3)²: minimum at 1.3, D − D̂ ≤ 1 on [0.8, 1.8].
        let d = |t: f64| 4.0 * (t - 1.3) * (t - 1.3);
        let axis = Axis {
            lo: 0.0,
            hi: 4.0,
            null: 1.0,
            log: false,
            periodic: false,
            grid: 9,
        };
        let p = profile(&d, &axis, 1.0);
        assert!((p.estimate - 1.3).abs() < 1e-3, "{p:?}");
        // The ends are the first bisection points outside: within a grid step / 2⁷ beyond.
        let [lo, hi] = p.interval;
        assert!(
            lo <= 0.8 && 0.8 - lo < 5e-3 && hi >= 1.8 && hi - 1.8 < 5e-3,
            "{p:?}"
        );
        assert_eq!(p.open, [false, false]);
        assert!((p.deviance_at_null - 0.36).abs() < 1e-12);
    }

    #[test]
    fn a_periodic_profile_finds_a_minimum_across_the_wrap() {
        // Period 60 on [−30, 30): minimum at 29 ≡ −31, interval ±2 around it.
        let d = |t: f64| {
            let x = (t - 29.0 + 30.0).rem_euclid(60.0) - 30.0;
            x * x
        };
        let axis = Axis {
            lo: -30.0,
            hi: 30.0,
            null: 0.0,
            log: false,
            periodic: true,
            grid: 12,
        };
        let p = profile(&d, &axis, 4.0);
        let off = (p.estimate - 29.0 + 30.0).rem_euclid(60.0) - 30.0;
        assert!(off.abs() < 3e-2, "{p:?}");
        let width = p.interval[1] - p.interval[0];
        assert!((4.0..4.1).contains(&width), "{p:?}");
    }

    #[test]
    fn a_flat_profile_is_open_on_both_sides() {
        let axis = Axis {
            lo: 0.5,
            hi: 2.0,
            null: 1.0,
            log: true,
            periodic: false,
            grid: 5,
        };
        let p = profile(&|_| 3.0, &axis, 1.0);
        assert_eq!(p.open, [true, true]);
        assert_eq!(p.estimate, 1.0, "ties go to the scene's value");
    }
}
