//! The exact law of an N-sample mean when one sample takes finitely many values.
//!
//! In the oracle's exact class every camera sample returns one of finitely many radiances (the
//! background, a layer's colour, one of a checker's two colours), so one channel of an N-spp
//! pixel mean is `S/N` with `S` a sum of N independent draws of a finite law `{(v_j, q_j)}`. Its
//! tails are computed exactly where that is cheap and by a saddlepoint otherwise
//! (`papers/layered-oracle.md` §5):
//!
//! - one value: `S = N·v` surely;
//! - two values: `S = N·v₀ + (v₁ − v₀)·B`, `B ~ Binomial(N, q₁)`, exact (regularised incomplete
//!   beta);
//! - three or more: condition on the count `m ~ Binomial(N, q)` of the rarest value and recurse
//!   on the rest (exact, truncated where the binomial mass is below 1e-60, the dropped mass added
//!   to the tail so the result stays an upper bound), while the work stays below
//!   [`EXACT_BUDGET`] binomial tails;
//! - beyond that budget, the Lugannani–Rice saddlepoint formula (Lugannani & Rice 1980; Daniels
//!   1987 eq. 4.5), relative error O(1/N) uniformly in the tail.
//!
//! Comparisons of `S` with a threshold treat values within [`LATTICE_FUZZ`] (relative to
//! `N·max|v|`) as equal, so that a threshold computed in floating point on a lattice point is
//! not mistaken for a point just beside it.

use statrs::function::beta::beta_reg;

/// Work limit (number of binomial tails) of the exact recursion for three or more values.
pub const EXACT_BUDGET: f64 = 2e4;

/// Relative fuzz of threshold comparisons on the lattice of sums.
pub const LATTICE_FUZZ: f64 = 1e-11;

/// Why a finite law could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawError {
    /// A value or probability is not finite, or a probability is negative.
    #[error("value {value} with probability {probability}: both must be finite, probability ≥ 0")]
    NotFinite {
        /// The value.
        value: f64,
        /// Its probability.
        probability: f64,
    },
    /// The probabilities sum to zero.
    #[error("the probabilities sum to zero")]
    NoMass,
}

/// A law on finitely many real values: distinct values in increasing order, each with a positive
/// probability, the probabilities summing to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct FiniteLaw {
    values: Vec<f64>,
    probs: Vec<f64>,
}

impl FiniteLaw {
    /// A law from `(value, probability)` pairs: equal values are merged, zero probabilities
    /// dropped, the rest normalised to sum 1.
    pub fn new(pairs: impl IntoIterator<Item = (f64, f64)>) -> Result<Self, LawError> {
        let mut v: Vec<(f64, f64)> = Vec::new();
        for (value, probability) in pairs {
            if !value.is_finite() || !probability.is_finite() || probability < 0.0 {
                return Err(LawError::NotFinite { value, probability });
            }
            if probability > 0.0 {
                v.push((value, probability));
            }
        }
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut values: Vec<f64> = Vec::with_capacity(v.len());
        let mut probs: Vec<f64> = Vec::with_capacity(v.len());
        for (x, p) in v {
            if values.last() == Some(&x) {
                *probs.last_mut().expect("same length") += p;
            } else {
                values.push(x);
                probs.push(p);
            }
        }
        let total: f64 = probs.iter().sum();
        if total <= 0.0 {
            return Err(LawError::NoMass);
        }
        probs.iter_mut().for_each(|p| *p /= total);
        Ok(Self { values, probs })
    }

    /// The distinct values, increasing.
    #[must_use]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Their probabilities.
    #[must_use]
    pub fn probs(&self) -> &[f64] {
        &self.probs
    }

    /// `E[X]`.
    #[must_use]
    pub fn mean(&self) -> f64 {
        self.values
            .iter()
            .zip(&self.probs)
            .map(|(v, p)| v * p)
            .sum()
    }

    /// `Var X`, computed about the mean (no cancellation).
    #[must_use]
    pub fn variance(&self) -> f64 {
        let m = self.mean();
        self.values
            .iter()
            .zip(&self.probs)
            .map(|(v, p)| p * (v - m) * (v - m))
            .sum()
    }

    /// `E|X|`.
    #[must_use]
    pub fn mean_abs(&self) -> f64 {
        self.values
            .iter()
            .zip(&self.probs)
            .map(|(v, p)| v.abs() * p)
            .sum()
    }

    /// The stochastically largest law within total-variation distance `e` of this one whose
    /// support lies in `self.values() ∪ support`: mass `e` taken from the lowest values and
    /// given to the highest of them.
    #[must_use]
    pub fn pushed_up(&self, e: f64, support: &[f64]) -> Self {
        self.pushed(e, support, true)
    }

    /// The stochastically smallest such law (mass moved from the highest values to the lowest).
    #[must_use]
    pub fn pushed_down(&self, e: f64, support: &[f64]) -> Self {
        self.pushed(e, support, false)
    }

    fn pushed(&self, e: f64, support: &[f64], up: bool) -> Self {
        if e <= 0.0 {
            return self.clone();
        }
        let pairs = self
            .values
            .iter()
            .copied()
            .zip(self.probs.iter().copied())
            .chain(support.iter().map(|&v| (v, 0.0)));
        let mut all: Vec<(f64, f64)> = Vec::new();
        for (x, p) in pairs.filter(|(x, _)| x.is_finite()) {
            match all.iter_mut().find(|(y, _)| *y == x) {
                Some(slot) => slot.1 += p,
                None => all.push((x, p)),
            }
        }
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !up {
            all.reverse();
        }
        // Take from the front (the lowest values for `up`), give to the back.
        let mut left = e.min(1.0);
        let n = all.len();
        for slot in all.iter_mut().take(n.saturating_sub(1)) {
            let take = slot.1.min(left);
            slot.1 -= take;
            left -= take;
            if left <= 0.0 {
                break;
            }
        }
        let moved = e.min(1.0) - left;
        if let Some(last) = all.last_mut() {
            last.1 += moved;
        }
        Self::new(all).expect("mass preserved")
    }

    /// The law of `−X`.
    #[must_use]
    pub fn negated(&self) -> Self {
        Self {
            values: self.values.iter().rev().map(|v| -v).collect(),
            probs: self.probs.iter().rev().copied().collect(),
        }
    }

    /// `P(S ≥ s)` (or `P(S > s)` when `strict`) for `S` the sum of `n` independent draws.
    #[must_use]
    pub fn sum_upper_tail(&self, n: u32, s: f64, strict: bool) -> f64 {
        let scale = f64::from(n.max(1)) * self.values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let fuzz = LATTICE_FUZZ * scale.max(f64::MIN_POSITIVE);
        upper_tail(&self.values, &self.probs, n, s, strict, fuzz)
    }

    /// `P(S ≤ s)` (or `P(S < s)` when `strict`).
    #[must_use]
    pub fn sum_lower_tail(&self, n: u32, s: f64, strict: bool) -> f64 {
        self.negated().sum_upper_tail(n, -s, strict)
    }
}

/// `P(B ≥ k)` for `B ~ Binomial(n, p)`: `I_p(k, n − k + 1)`.
fn binomial_at_least(n: u32, k: i64, p: f64) -> f64 {
    if k <= 0 {
        return 1.0;
    }
    if k > i64::from(n) || p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return 1.0;
    }
    let k = k as f64;
    beta_reg(k, f64::from(n) - k + 1.0, p).clamp(0.0, 1.0)
}

/// `ln P(B = m)` for `B ~ Binomial(n, p)` (with `ln q = ln(1 − p)` passed in, accurate for small p).
fn ln_binomial_pmf(n: u32, m: u32, ln_p: f64, ln_q: f64) -> f64 {
    use statrs::function::factorial::ln_binomial;
    ln_binomial(u64::from(n), u64::from(m)) + f64::from(m) * ln_p + f64::from(n - m) * ln_q
}

/// Smallest integer count `b` with `base + step·b ≥ s` (or `> s` when strict), `step > 0`,
/// comparisons fuzzy by `fuzz`.
fn threshold_count(base: f64, step: f64, s: f64, strict: bool, fuzz: f64) -> i64 {
    let b = (s - base) / step;
    let f = fuzz / step;
    let k = if strict {
        (b + f).floor() + 1.0
    } else {
        (b - f).ceil()
    };
    k.clamp(-1.0, 4.0e9) as i64
}

fn upper_tail(values: &[f64], probs: &[f64], n: u32, s: f64, strict: bool, fuzz: f64) -> f64 {
    match values.len() {
        0 => 0.0,
        _ if n == 0 => f64::from(u8::from(if strict {
            0.0 > s + fuzz
        } else {
            0.0 >= s - fuzz
        })),
        1 => {
            let total = f64::from(n) * values[0];
            f64::from(u8::from(if strict {
                total > s + fuzz
            } else {
                total >= s - fuzz
            }))
        }
        2 => {
            let k = threshold_count(
                f64::from(n) * values[0],
                values[1] - values[0],
                s,
                strict,
                fuzz,
            );
            binomial_at_least(n, k, probs[1])
        }
        _ => {
            if exact_cost(probs, n) <= EXACT_BUDGET {
                conditioned_tail(values, probs, n, s, strict, fuzz)
            } else {
                let law = FiniteLaw {
                    values: values.to_vec(),
                    probs: probs.to_vec(),
                };
                lugannani_rice_upper(&law, n, s)
            }
        }
    }
}

/// Estimated number of binomial tails the exact recursion needs.
fn exact_cost(probs: &[f64], n: u32) -> f64 {
    let mut p: Vec<f64> = probs.to_vec();
    p.sort_by(f64::total_cmp);
    let mut cost = 1.0;
    let mut rest = 1.0;
    // Conditioning on the rarest values first; the last two form the binomial base case.
    for &q in p.iter().take(p.len().saturating_sub(2)) {
        let q = (q / rest).min(1.0);
        let sd = (f64::from(n) * q * (1.0 - q)).sqrt();
        cost *= (2.0 * (17.0 * sd + 8.0)).min(f64::from(n) + 1.0);
        rest -= q * rest;
    }
    cost
}

/// Exact tail by conditioning on the count of the rarest value.
fn conditioned_tail(values: &[f64], probs: &[f64], n: u32, s: f64, strict: bool, fuzz: f64) -> f64 {
    let j = probs
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i);
    let q = probs[j];
    let rest_mass: f64 = probs
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != j)
        .map(|(_, p)| p)
        .sum();
    let rest_v: Vec<f64> = (0..values.len())
        .filter(|&i| i != j)
        .map(|i| values[i])
        .collect();
    let rest_p: Vec<f64> = (0..probs.len())
        .filter(|&i| i != j)
        .map(|i| probs[i] / rest_mass)
        .collect();
    let (ln_p, ln_q) = (q.ln(), rest_mass.ln());
    let mode = ((f64::from(n) + 1.0) * q).floor().min(f64::from(n)) as u32;
    let mut total = 0.0;
    let term = |m: u32| -> (f64, f64) {
        let w = ln_binomial_pmf(n, m, ln_p, ln_q).exp();
        let tail = upper_tail(
            &rest_v,
            &rest_p,
            n - m,
            s - f64::from(m) * values[j],
            strict,
            fuzz,
        );
        (w, w * tail)
    };
    // The pmf is unimodal: walk out from the mode and stop once the remaining mass is negligible
    // (bounded by pmf × count of remaining terms); that bound is added, keeping an upper bound.
    const NEGLIGIBLE: f64 = 1e-60;
    let mut m = mode;
    loop {
        let (w, t) = term(m);
        total += t;
        if w * f64::from(n - m + 1) < NEGLIGIBLE || m == n {
            if m < n {
                total += w * f64::from(n - m);
            }
            break;
        }
        m += 1;
    }
    if mode > 0 {
        let mut m = mode - 1;
        loop {
            let (w, t) = term(m);
            total += t;
            if w * f64::from(m + 1) < NEGLIGIBLE || m == 0 {
                if m > 0 {
                    total += w * f64::from(m);
                }
                break;
            }
            m -= 1;
        }
    }
    total.clamp(0.0, 1.0)
}

/// Cumulant generating function `K(θ) = ln E e^{θX}` and its first two derivatives.
fn cgf(law: &FiniteLaw, theta: f64) -> (f64, f64, f64) {
    let top = law
        .values
        .iter()
        .map(|v| theta * v)
        .fold(f64::NEG_INFINITY, f64::max);
    let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
    for (v, p) in law.values.iter().zip(&law.probs) {
        let w = p * (theta * v - top).exp();
        s0 += w;
        s1 += w * v;
        s2 += w * v * v;
    }
    let k1 = s1 / s0;
    (top + s0.ln(), k1, (s2 / s0 - k1 * k1).max(0.0))
}

/// Lugannani–Rice approximation of `P(S ≥ s)`, `S` the sum of `n` draws of `law`.
#[must_use]
pub fn lugannani_rice_upper(law: &FiniteLaw, n: u32, s: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    let nf = f64::from(n);
    let xbar = s / nf;
    let (lo, hi) = (law.values[0], law.values[law.values.len() - 1]);
    if xbar > hi {
        return 0.0;
    }
    if xbar <= lo {
        return 1.0;
    }
    if xbar == hi {
        return law.probs[law.probs.len() - 1].powf(nf);
    }
    let mu = law.mean();
    let sd = law.variance().sqrt();
    let std = Normal::standard();
    let phi = |w: f64| (-0.5 * w * w).exp() / (2.0 * std::f64::consts::PI).sqrt();
    // Near the mean the formula is 0/0: use the one-term Edgeworth expansion instead.
    let z = (xbar - mu) / (sd / nf.sqrt());
    if z.abs() < 1e-3 {
        let k3: f64 = law
            .values
            .iter()
            .zip(&law.probs)
            .map(|(v, p)| p * (v - mu).powi(3))
            .sum();
        let gamma = k3 / sd.powi(3);
        return (std.sf(z) + phi(z) * gamma / (6.0 * nf.sqrt()) * (z * z - 1.0)).clamp(0.0, 1.0);
    }
    // Solve K'(θ) = x̄ by safeguarded Newton (K' is increasing).
    let (mut a, mut b) = (-1.0, 1.0);
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    while cgf(law, a / span).1 > xbar {
        a *= 2.0;
        if a < -1e300 {
            break;
        }
    }
    while cgf(law, b / span).1 < xbar {
        b *= 2.0;
        if b > 1e300 {
            break;
        }
    }
    let (mut a, mut b) = (a / span, b / span);
    let mut theta = 0.0_f64.clamp(a, b);
    for _ in 0..200 {
        let (_, k1, k2) = cgf(law, theta);
        if k1 > xbar {
            b = theta;
        } else {
            a = theta;
        }
        let step = (k1 - xbar) / k2;
        if step.abs() <= 1e-15 * (1.0 + theta.abs()) || b - a <= 1e-15 * (1.0 + theta.abs()) {
            break;
        }
        let next = theta - step;
        theta = if next.is_finite() && next > a && next < b {
            next
        } else {
            0.5 * (a + b)
        };
    }
    let (k, _, k2) = cgf(law, theta);
    let w2 = 2.0 * nf * (theta * xbar - k);
    let w = theta.signum() * w2.max(0.0).sqrt();
    let u = theta * (nf * k2).sqrt();
    (std.sf(w) + phi(w) * (1.0 / u - 1.0 / w)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force law of the sum by enumerating all `J^n` sequences.
    fn brute(values: &[f64], probs: &[f64], n: u32, s: f64, strict: bool) -> f64 {
        let j = values.len();
        let mut total = 0.0;
        for code in 0..j.pow(n) {
            let (mut c, mut sum, mut p) = (code, 0.0, 1.0);
            for _ in 0..n {
                sum += values[c % j];
                p *= probs[c % j];
                c /= j;
            }
            let hit = if strict {
                sum > s + 1e-9
            } else {
                sum >= s - 1e-9
            };
            if hit {
                total += p;
            }
        }
        total
    }

    #[test]
    fn exact_tails_match_enumeration() {
        let cases: [(&[f64], &[f64]); 3] = [
            (&[0.1, 1.0], &[0.7, 0.3]),
            (&[0.05, 0.2, 0.9], &[0.5, 0.3, 0.2]),
            (&[0.0, 0.3, 0.5, 1.0], &[0.4, 0.1, 0.3, 0.2]),
        ];
        for (v, p) in cases {
            let law = FiniteLaw::new(v.iter().copied().zip(p.iter().copied())).unwrap();
            for n in [1u32, 2, 5] {
                let nf = f64::from(n);
                for s in [0.0, 0.1 * nf, 0.35 * nf, 0.5 * nf, 0.9 * nf, nf, v[1] * nf] {
                    for strict in [false, true] {
                        let want = brute(v, p, n, s, strict);
                        let got = law.sum_upper_tail(n, s, strict);
                        assert!(
                            (got - want).abs() < 1e-12,
                            "{v:?} n={n} s={s} {strict}: {got} vs {want}"
                        );
                        let want_lo = 1.0 - brute(v, p, n, s, strict);
                        let got_lo = law.sum_lower_tail(n, s, !strict);
                        assert!((got_lo - want_lo).abs() < 1e-12, "lower {v:?} n={n} s={s}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_lattice_point_computed_in_floating_point_counts_as_reached() {
        // 0.1·3 = 0.30000000000000004 > 0.3: the fuzz makes S = 3·0.1 satisfy S ≥ 0.3.
        let law = FiniteLaw::new([(0.0, 0.5), (0.1, 0.5)]).unwrap();
        assert!((law.sum_upper_tail(3, 0.3, false) - 0.125).abs() < 1e-15);
        assert_eq!(law.sum_upper_tail(3, 0.3, true), 0.0);
    }

    #[test]
    fn saddlepoint_agrees_with_the_exact_recursion_in_the_tail() {
        let law = FiniteLaw::new([(0.05, 0.6), (0.3, 0.25), (0.8, 0.1), (1.0, 0.05)]).unwrap();
        let n = 400;
        let mu = law.mean();
        let sd = (law.variance() / f64::from(n)).sqrt();
        // Near the centre too (a Newton exit that dropped the converged root once returned 0 here).
        for z in [-4.0, -2.0, -0.13, 0.05, 0.5, 2.0, 4.0, 6.0] {
            let s = f64::from(n) * (mu + z * sd);
            let exact = conditioned_tail(law.values(), law.probs(), n, s, false, 1e-9);
            let lr = lugannani_rice_upper(&law, n, s);
            assert!(
                (lr / exact - 1.0).abs() < 0.05,
                "z={z}: LR {lr:e} vs exact {exact:e}"
            );
        }
    }

    #[test]
    fn pushing_mass_moves_it_between_the_extremes_of_the_support() {
        let law = FiniteLaw::new([(0.1, 1.0)]).unwrap();
        let up = law.pushed_up(1e-3, &[1.0]);
        assert_eq!(up.values(), &[0.1, 1.0]);
        assert!((up.probs()[1] - 1e-3).abs() < 1e-15);
        let down = law.pushed_down(1e-3, &[1.0]);
        assert_eq!(down.values(), &[0.1]);
        let law = FiniteLaw::new([(0.2, 0.5), (0.5, 0.5)]).unwrap();
        let down = law.pushed_down(0.1, &[0.0]);
        assert_eq!(down.values(), &[0.0, 0.2, 0.5]);
        assert!((down.probs()[0] - 0.1).abs() < 1e-15 && (down.probs()[2] - 0.4).abs() < 1e-15);
    }

    #[test]
    fn large_n_binomial_tails_stay_finite_and_monotone() {
        let law = FiniteLaw::new([(0.0, 0.999), (1.0, 0.001)]).unwrap();
        let n = 1 << 20;
        let mut last = 1.0;
        for k in [900.0, 1000.0, 1100.0, 1300.0, 1500.0] {
            let t = law.sum_upper_tail(n, k, false);
            assert!(t.is_finite() && t <= last, "{k}: {t}");
            last = t;
        }
        assert!(last < 1e-30 && last > 0.0, "{last}");
    }
}
