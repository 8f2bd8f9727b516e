//! The weighted least-squares quasi-likelihood of an image under an oracle, and its one-parameter profile
//! (`papers/diagnosis.md` §2–3).

use super::super::image::ExpectedImage;

/// The weighted sum of squares of an N-spp image against an oracle, with weights fixed by a
/// reference oracle (the quasi-likelihood of `papers/diagnosis.md` §2):
/// `Q(m) = Σ a·(x − m)²`, `a = N / max(Var X, floor)` from the reference. With the scene's own
/// oracle as the reference, `a` is the exact inverse variance of each entry under "the renderer
/// is right", which is what makes the likelihood-ratio test calibrated.
#[derive(Debug, Clone)]
pub struct Likelihood<'a> {
    /// The judged image, row-major RGB.
    pub image: &'a [[f64; 3]],
    /// Per-entry weights `a`, row-major RGB.
    pub weights: Vec<[f64; 3]>,
}

/// The per-channel variance floor of a scene whose largest radiance per channel is `max_radiance`.
#[must_use]
pub fn variance_floor(max_radiance: [f64; 3]) -> [f64; 3] {
    max_radiance.map(|m| (FLOOR_SHARE * m * m).max(1e-300))
}

/// Share of the squared largest radiance below which an entry's one-sample variance is taken as
/// that floor: the variance of a pixel that sees full contrast with probability 1e-6.
pub const FLOOR_SHARE: f64 = 1e-6;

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
        let weights = reference
            .variance_1spp
            .iter()
            .map(|v| std::array::from_fn(|c| n / v[c].max(floor[c])))
            .collect();
        Self { image, weights }
    }

    /// `Q` under `expected` (+∞ for an image of another size).
    #[must_use]
    pub fn deviance(&self, expected: &ExpectedImage) -> f64 {
        if expected.mean.len() != self.image.len() || self.weights.len() != self.image.len() {
            return f64::INFINITY;
        }
        let mut q = 0.0;
        for ((x, m), a) in self.image.iter().zip(&expected.mean).zip(&self.weights) {
            for c in 0..3 {
                let r = x[c] - m[c];
                q += a[c] * r * r;
            }
        }
        q
    }

    /// The linear statistic of a simple alternative `alt` against `null`: `T = Σ a·(x − m₀)·Δ`
    /// with `Δ = m₁ − m₀`, and its null variance `K = Σ a·Δ²` (`Q(m₀) − Q(m₁) = 2T − K`).
    #[must_use]
    pub fn shift_statistic(&self, null: &ExpectedImage, alt: &ExpectedImage) -> (f64, f64) {
        let (mut t, mut k) = (0.0, 0.0);
        for (i, x) in self
            .image
            .iter()
            .enumerate()
            .take(null.mean.len().min(alt.mean.len()))
        {
            for (c, &xc) in x.iter().enumerate() {
                let a = self.weights[i][c];
                let delta = alt.mean[i][c] - null.mean[i][c];
                t += a * (xc - null.mean[i][c]) * delta;
                k += a * delta * delta;
            }
        }
        (t, k)
    }

    /// The Gaussian deviance of the image under `expected` with that oracle's own variances,
    /// `Σ N(x − m)²/w + ln w`, `w = max(Var X, floor)`: for ranking candidate cameras that are
    /// all significant (each with its own variance), never for a p-value (§3).
    #[must_use]
    pub fn own_variance_deviance(
        &self,
        expected: &ExpectedImage,
        spp: u32,
        floor: [f64; 3],
    ) -> f64 {
        let n = f64::from(spp.max(1));
        let mut d = 0.0;
        for (i, x) in self.image.iter().enumerate().take(expected.mean.len()) {
            for c in 0..3 {
                let w = expected.variance_1spp[i][c].max(floor[c]);
                let r = x[c] - expected.mean[i][c];
                d += n * r * r / w + w.ln();
            }
        }
        d
    }

    /// The oracle's error in the means: `ε = TV error × the channel's outcome spread` per entry.
    fn mean_errors(expected: &ExpectedImage, i: usize) -> [f64; 3] {
        let tv = expected.tv_error_estimate(i);
        if tv <= 0.0 {
            return [0.0; 3];
        }
        let law = expected.pixel_law(i);
        std::array::from_fn(|c| {
            let (lo, hi) = law.ids.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &id| {
                let v = expected.outcomes[id as usize][c];
                (lo.min(v), hi.max(v))
            });
            tv * (hi - lo).max(0.0)
        })
    }

    /// A bound on `|Q − Q_exact|` from the oracle's error in the means (`|m − m_exact| ≤ ε`):
    /// `Σ a(2|x − m|ε + ε²)`.
    #[must_use]
    pub fn error_bound(&self, expected: &ExpectedImage) -> f64 {
        let mut b = 0.0;
        for (i, x) in self.image.iter().enumerate().take(expected.mean.len()) {
            let eps = Self::mean_errors(expected, i);
            for c in 0..3 {
                let r = (x[c] - expected.mean[i][c]).abs();
                b += self.weights[i][c] * (2.0 * r * eps[c] + eps[c] * eps[c]);
            }
        }
        b
    }

    /// A bound on `T`'s error from both oracles' errors: `Σ a(|x − m₀|ε₁ + (|Δ| + ε₁)ε₀)`, with
    /// `ε₀, ε₁` the null's and the alternative's mean errors.
    #[must_use]
    pub fn shift_error_bound(&self, null: &ExpectedImage, alt: &ExpectedImage) -> f64 {
        let mut b = 0.0;
        for (i, x) in self
            .image
            .iter()
            .enumerate()
            .take(null.mean.len().min(alt.mean.len()))
        {
            let (e0, e1) = (Self::mean_errors(null, i), Self::mean_errors(alt, i));
            for c in 0..3 {
                let r = (x[c] - null.mean[i][c]).abs();
                let delta = (alt.mean[i][c] - null.mean[i][c]).abs();
                b += self.weights[i][c] * (r * (e0[c] + e1[c]) + (delta + e0[c] + e1[c]) * e0[c]);
            }
        }
        b
    }
}

/// The range a parameter is searched over, in its own unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Lower end.
    pub lo: f64,
    /// Upper end (`lo` + one period when `periodic`).
    pub hi: f64,
    /// The scene's value (inside the range).
    pub null: f64,
    /// Search `ln θ` (scales) rather than `θ`.
    pub log: bool,
    /// The parameter is periodic with period `hi − lo` (blade rotation).
    pub periodic: bool,
    /// Grid points of the coarse search.
    pub grid: usize,
}

/// The profile of `D` along one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    /// Where `D` is least.
    pub estimate: f64,
    /// `D` there.
    pub deviance_at_estimate: f64,
    /// `D` at the scene's value.
    pub deviance_at_null: f64,
    /// `{θ : D(θ) − D(θ̂) ≤ crit}` (its hull), in the parameter's unit.
    pub interval: [f64; 2],
    /// Whether the interval reaches the end of the searched range on that side.
    pub open: [bool; 2],
    /// Oracle evaluations spent.
    pub evaluations: usize,
}

/// Golden-section iterations inside the best grid cell pair (shrinks it by 0.618¹² ≈ 3e-3).
const GOLDEN_STEPS: usize = 12;
/// Bisection steps for each interval end.
const BISECT_STEPS: usize = 7;

impl Axis {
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
pub fn profile(deviance: &(dyn Fn(f64) -> f64 + Sync), axis: &Axis, crit: f64) -> Profile {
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
    let best = (0..g)
        .min_by(|&a, &b| grid[a].total_cmp(&grid[b]))
        .unwrap_or(0);
    // The bracket around the best grid point; for a periodic axis it may cross the wrap.
    let (mut a, mut b) = if axis.periodic {
        (us[best] - step, us[best] + step)
    } else {
        (us[best.saturating_sub(1)], us[(best + 1).min(g - 1)])
    };
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    evaluations += 2;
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
        evaluations += 1;
    }
    let (mut u_hat, mut d_hat) = if fc < fd { (c, fc) } else { (d, fd) };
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
        let mut outward: Vec<(f64, f64)> = us
            .iter()
            .zip(&grid)
            .filter(|(u, _)| sign * (**u - u_hat) > 0.0)
            .map(|(u, v)| (*u, *v))
            .collect();
        outward.sort_by(|p, q| (sign * p.0).total_cmp(&(sign * q.0)));
        let outside = outward.iter().find(|(_, v)| *v - d_hat > crit).copied();
        let Some((u_out, _)) = outside else {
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
            evaluations += 1;
        }
        ends[side] = out;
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

#[cfg(test)]
mod tests {
    use super::*;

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
