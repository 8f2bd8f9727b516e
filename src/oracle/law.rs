//! The exact law of an N-sample mean when one sample takes finitely many values.
//!
//! In the oracle's exact class every camera sample returns one of finitely many radiances (the
//! background, a layer's colour, one of a checker's two colours), so one channel of an N-spp
//! pixel mean is `S/N` with `S` a sum of N independent draws of a finite law `{(v_j, q_j)}`. Its
//! tails are exact where that is affordable and a proven upper bound otherwise, never an
//! approximation that can fall below the exact value (`papers/layered-oracle.md` §5); each result
//! says which ([`TailMethod`]):
//!
//! - one value: `S = N·v` surely;
//! - two values: `S = N·v₀ + (v₁ − v₀)·B`, `B ~ Binomial(N, q₁)`, exact (regularised incomplete
//!   beta);
//! - three or more: condition on the count `m ~ Binomial(N, q)` of the rarest value and recurse
//!   on the rest (exact, truncated where the binomial mass is below 1e-60, the dropped mass added
//!   to the tail so the result stays an upper bound), while the work stays below
//!   `EXACT_BUDGET` binomial tails;
//! - beyond that budget, the least of three upper bounds: Berry–Esseen at the mean, Chernoff
//!   `e^{−N·I(x̄)}`, and Chernoff times a Berry–Esseen bound on the tilted sum (Shevtsova's
//!   constant `BERRY_ESSEEN_C`). The non-strict event is bounded, which also covers the strict
//!   one, so the lattice needs no correction.
//!
//! Comparisons of `S` with a threshold treat values within `LATTICE_FUZZ` (relative to
//! `N·max|v|`) as equal, so that a threshold computed in floating point on a lattice point is
//! not mistaken for a point just beside it.

use super::binomial_tail::BinomialTails;

/// Work limit (number of binomial tails) of the exact recursion for three or more values.
pub(crate) const EXACT_BUDGET: f64 = 2e4;

/// Relative fuzz of threshold comparisons on the lattice of sums.
pub(crate) const LATTICE_FUZZ: f64 = 1e-11;

/// Why a finite law could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum LawError {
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
pub(crate) struct FiniteLaw {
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
    #[cfg(test)]
    pub(crate) fn probs(&self) -> &[f64] {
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

    /// The stochastically largest law within total-variation distance `e` of this one whose
    /// support lies in `self.values() ∪ support`: mass `e` taken from the lowest values and
    /// given to the highest of them.
    #[must_use]
    pub(crate) fn pushed_up(&self, e: f64, support: &[f64]) -> Self {
        self.pushed(e, support, true)
    }

    /// The stochastically smallest such law (mass moved from the highest values to the lowest).
    #[must_use]
    pub(crate) fn pushed_down(&self, e: f64, support: &[f64]) -> Self {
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
    pub(crate) fn negated(&self) -> Self {
        Self {
            values: self.values.iter().rev().map(|v| -v).collect(),
            probs: self.probs.iter().rev().copied().collect(),
        }
    }

    /// `P(S ≥ s)` (or `P(S > s)` when `strict`) for `S` the sum of `n` independent draws: exact,
    /// or a proven upper bound where the exact recursion is too expensive ([`Tail::method`]).
    #[must_use]
    pub(crate) fn sum_upper_tail(&self, n: u32, s: f64, strict: bool) -> Tail {
        let scale = f64::from(n.max(1)) * self.values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let fuzz = LATTICE_FUZZ * scale.max(f64::MIN_POSITIVE);
        upper_tail(&self.values, &self.probs, n, s, strict, fuzz)
    }

    /// `P(S ≤ s)` (or `P(S < s)` when `strict`), exact or a proven upper bound.
    #[must_use]
    pub(crate) fn sum_lower_tail(&self, n: u32, s: f64, strict: bool) -> Tail {
        self.negated().sum_upper_tail(n, -s, strict)
    }
}

/// `P(B ≥ k)` for `B ~ Binomial(n, p)`: `I_p(k, n − k + 1)`, statrs's `beta_reg` bitwise
/// ([`BinomialTails`]), `tails` being those of `p`.
fn binomial_at_least(n: u32, k: i64, tails: &BinomialTails) -> f64 {
    let p = tails.p();
    if k <= 0 {
        return 1.0;
    }
    if k > i64::from(n) || p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return 1.0;
    }
    tails.at_least(n, k as u32).clamp(0.0, 1.0)
}

/// `P(S ≥ s)` (`> s` when strict) for a two-value law `values` whose upper value has the
/// binomial tails `tails`.
fn two_value_upper(
    values: &[f64],
    tails: &BinomialTails,
    n: u32,
    s: f64,
    strict: bool,
    fuzz: f64,
) -> f64 {
    let k = threshold_count(
        f64::from(n) * values[0],
        values[1] - values[0],
        s,
        strict,
        fuzz,
    );
    binomial_at_least(n, k, tails)
}

/// `ln P(B = m)` for `B ~ Binomial(n, p)` (with `ln q = ln(1 − p)` passed in, accurate for small p).
fn ln_binomial_pmf(n: u32, m: u32, ln_p: f64, ln_q: f64) -> f64 {
    ln_binomial(n, m) + f64::from(m) * ln_p + f64::from(n - m) * ln_q
}

thread_local! {
    /// `ln k!` for `k = 0, 1, …` as far as asked, each from statrs's own `ln_factorial`.
    static LN_FACTORIALS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// `ln C(n, m)`, `m ≤ n`: statrs's `ln_binomial` (`ln n! − ln m! − ln (n−m)!`, in that order) from a
/// per-thread table of its `ln_factorial`, so bitwise the same value without its `ln Γ` calls for
/// `n > 170` (a 15 % share of check-image's instructions, validation/bench/results.md).
fn ln_binomial(n: u32, m: u32) -> f64 {
    use statrs::function::factorial::ln_factorial;
    LN_FACTORIALS.with(|t| {
        let mut t = t.borrow_mut();
        let n_us = n as usize;
        if t.len() <= n_us {
            let start = t.len();
            t.extend((start..=n_us).map(|k| ln_factorial(k as u64)));
        }
        t[n_us] - t[m as usize] - t[(n - m) as usize]
    })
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

/// Which computation decided a tail probability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TailMethod {
    /// The exact probability, up to floating-point rounding.
    Exact(ExactTail),
    /// A proven upper bound on the exact probability.
    Bound(TailBound),
}

/// The exact computations (`papers/layered-oracle.md` §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExactTail {
    /// One value, no samples, or a threshold at or beyond the support's ends: 0, 1 or `q_max^N`.
    Degenerate,
    /// Two values: a binomial tail (regularised incomplete beta).
    Binomial,
    /// Three or more values: the recursion over the counts of the rarer values (a dropped mass
    /// below 1e-60 is added, so it is exact to that).
    Counts,
}

/// The upper bounds used where the exact recursion is too expensive (`papers/layered-oracle.md`
/// §5, "Bounds").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TailBound {
    /// Berry–Esseen at the mean: `Φ̄(z) + C·ρ/(σ³√N)`.
    BerryEsseen,
    /// Chernoff: `e^{−(θs − N·K(θ))}`.
    Chernoff,
    /// Chernoff times the Berry–Esseen bound on the tilted sum's Laplace transform.
    TiltedBerryEsseen,
}

impl std::fmt::Display for TailMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self {
            TailMethod::Exact(ExactTail::Degenerate) => "exact:degenerate",
            TailMethod::Exact(ExactTail::Binomial) => "exact:binomial",
            TailMethod::Exact(ExactTail::Counts) => "exact:counts",
            TailMethod::Bound(TailBound::BerryEsseen) => "bound:berry-esseen",
            TailMethod::Bound(TailBound::Chernoff) => "bound:chernoff",
            TailMethod::Bound(TailBound::TiltedBerryEsseen) => "bound:tilted-berry-esseen",
        };
        f.write_str(name)
    }
}

/// A tail probability and the computation that decided it: exact, or an upper bound on the exact
/// value, never an approximation that can fall below it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tail {
    /// The probability (exact) or its upper bound, in [0, 1].
    pub(crate) p: f64,
    /// How it was computed.
    pub(crate) method: TailMethod,
}

impl Tail {
    /// An exact tail, raised by its rounding margin ([`EXACT_ROUNDING`]) unless it is 0 or 1
    /// (so that it stays at or above the exact value; an exact 0 is an impossible event).
    fn exact(kind: ExactTail, p: f64) -> Self {
        let p = if p > 0.0 && p < 1.0 && kind != ExactTail::Degenerate {
            (p * (1.0 + EXACT_ROUNDING.0) + EXACT_ROUNDING.1).min(1.0)
        } else {
            p
        };
        Self {
            p,
            method: TailMethod::Exact(kind),
        }
    }

    fn bound(kind: TailBound, p: f64) -> Self {
        Self {
            p: p.clamp(0.0, 1.0),
            method: TailMethod::Bound(kind),
        }
    }

    /// The smaller of two valid results (both exact or upper bounds, so the smaller is too).
    fn min(self, other: Self) -> Self {
        if other.p < self.p { other } else { self }
    }
}

/// Shevtsova's (2011) Berry–Esseen constant for i.i.d. summands:
/// `sup_x |P(S ≤ x) − Φ((x − Nμ)/(σ√N))| ≤ C·ρ/(σ³√N)`, `ρ = E|X − μ|³`.
pub(crate) const BERRY_ESSEEN_C: f64 = 0.4748;

/// Rounding margin (relative, absolute) added to the exact tails: their regularised incomplete
/// beta functions and sums of binomial terms are accurate to about 1e-16 absolute, measured up to
/// 1e-16 below an independent exact computation (`src/oracle/tails_tests.rs`).
pub(crate) const EXACT_ROUNDING: (f64, f64) = (1e-12, 1e-15);

/// Relative margin added to every bound for floating-point rounding in its evaluation (the terms
/// are sums of at most a few dozen rounded operations, each off by 2⁻⁵³).
const BOUND_ROUNDING: f64 = 1e-9;

fn upper_tail(values: &[f64], probs: &[f64], n: u32, s: f64, strict: bool, fuzz: f64) -> Tail {
    let kind = match values.len() {
        _ if n == 0 => ExactTail::Degenerate,
        0 | 1 => ExactTail::Degenerate,
        2 => ExactTail::Binomial,
        _ if exact_cost(probs, n) <= EXACT_BUDGET => ExactTail::Counts,
        _ => {
            // `S > s + fuzz` implies `S ≥ s + fuzz`: the non-strict bound there covers both.
            let t = if strict { s + fuzz } else { s - fuzz };
            return bounded_upper(values, probs, n, t);
        }
    };
    Tail::exact(kind, exact_upper(values, probs, n, s, strict, fuzz))
}

fn exact_upper(values: &[f64], probs: &[f64], n: u32, s: f64, strict: bool, fuzz: f64) -> f64 {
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
        2 => two_value_upper(values, &BinomialTails::new(probs[1]), n, s, strict, fuzz),
        _ => conditioned_tail(values, probs, n, s, strict, fuzz),
    }
}

/// A proven upper bound on `P(S ≥ t)`, `S` the sum of `n ≥ 1` draws of a law with ≥ 2 values:
/// the least of Berry–Esseen at the mean, Chernoff, and Chernoff with the tilted Berry–Esseen
/// factor (`papers/layered-oracle.md` §5, "Bounds").
fn bounded_upper(values: &[f64], probs: &[f64], n: u32, t: f64) -> Tail {
    let nf = f64::from(n);
    let xbar = t / nf;
    let (lo, hi) = (values[0], values[values.len() - 1]);
    if xbar <= lo {
        return Tail::exact(ExactTail::Degenerate, 1.0);
    }
    if xbar > hi {
        return Tail::exact(ExactTail::Degenerate, 0.0);
    }
    if xbar == hi {
        return Tail::exact(ExactTail::Degenerate, probs[probs.len() - 1].powf(nf));
    }
    let central = Tail::bound(
        TailBound::BerryEsseen,
        berry_esseen_upper(values, probs, n, xbar),
    );
    let theta = saddlepoint(values, probs, xbar);
    if theta > 0.0 && theta.is_finite() {
        central.min(tilted_upper(values, probs, n, xbar, theta))
    } else {
        central
    }
}

/// `P(S ≥ N·x̄) ≤ Φ̄(z) + C·ρ/(σ³√N)`: `P(S ≥ t) = 1 − F(t⁻)` and `F(t⁻) ≥ Φ(z) − Δ` by
/// Berry–Esseen, which holds for lattice laws too.
fn berry_esseen_upper(values: &[f64], probs: &[f64], n: u32, xbar: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    let m = tilted_moments(values, probs, 0.0);
    if m.var <= 0.0 {
        return 1.0;
    }
    let root_n = f64::from(n).sqrt();
    let z = (xbar - m.mean) * root_n / m.var.sqrt();
    let delta = BERRY_ESSEEN_C * m.rho3 / (m.var.powf(1.5) * root_n);
    let z = z - BOUND_ROUNDING * (1.0 + z.abs());
    (Normal::standard().sf(z) + delta) * (1.0 + BOUND_ROUNDING)
}

/// Chernoff's bound and its tilted Berry–Esseen refinement at tilt `θ > 0` (any `θ > 0` is
/// valid; the saddlepoint makes them tight). With `P_θ` the tilted law and `Y = S − t`,
/// `P(S ≥ t) = e^{−(θt − N·K(θ))}·E_θ[e^{−θY}; Y ≥ 0]`, and
/// `E_θ[e^{−θY}; Y ≥ 0] = ∫₀^∞ θe^{−θy}·P_θ(0 ≤ Y ≤ y) dy ≤ ψ(λ) + 2Δ_θ + 2φ(0)·|E_θY|/σ_N`,
/// `λ = θσ_N`, `σ_N² = N·K''(θ)`, `ψ(λ) = e^{λ²/2}Φ̄(λ)`, `Δ_θ` Berry–Esseen's error of `P_θ`.
fn tilted_upper(values: &[f64], probs: &[f64], n: u32, xbar: f64, theta: f64) -> Tail {
    let nf = f64::from(n);
    let m = tilted_moments(values, probs, theta);
    let rate = nf * (theta * xbar - m.cgf);
    // Rounding of `θx̄ − K(θ)`: a few ulps of its largest terms, N times.
    let slack = 64.0 * f64::EPSILON * nf * (theta * xbar).abs().max(m.cgf.abs()).max(1.0);
    let chernoff = Tail::bound(
        TailBound::Chernoff,
        (slack - rate).exp() * (1.0 + BOUND_ROUNDING),
    );
    if m.var <= 0.0 {
        return chernoff;
    }
    let sigma_n = (nf * m.var).sqrt();
    let delta = BERRY_ESSEEN_C * m.rho3 / (m.var.powf(1.5) * nf.sqrt());
    let phi0 = 1.0 / (2.0 * std::f64::consts::PI).sqrt();
    let shift = 2.0 * phi0 * nf * (m.mean - xbar).abs() / sigma_n;
    let factor = (mills_psi(theta * sigma_n) + 2.0 * delta + shift) * (1.0 + BOUND_ROUNDING);
    chernoff.min(Tail::bound(
        TailBound::TiltedBerryEsseen,
        chernoff.p * factor,
    ))
}

/// `ψ(λ) = e^{λ²/2}·Φ̄(λ)` for `λ ≥ 0`, or above 8 its upper bound `φ(0)/λ` (Mills' ratio,
/// `Φ̄(λ) ≤ φ(λ)/λ`; 1.6 % high there), which cannot overflow.
fn mills_psi(lambda: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    if lambda > 8.0 {
        return 1.0 / (lambda * (2.0 * std::f64::consts::PI).sqrt());
    }
    (0.5 * lambda * lambda).exp() * Normal::standard().sf(lambda)
}

/// Moments of the tilted law `q_j·e^{θv_j}/M(θ)`.
struct Tilted {
    /// `K(θ) = ln M(θ)`.
    cgf: f64,
    mean: f64,
    var: f64,
    /// `E_θ|X − mean|³`.
    rho3: f64,
}

fn tilted_moments(values: &[f64], probs: &[f64], theta: f64) -> Tilted {
    let top = values
        .iter()
        .map(|v| theta * v)
        .fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = values
        .iter()
        .zip(probs)
        .map(|(v, p)| p * (theta * v - top).exp())
        .collect();
    let total: f64 = w.iter().sum();
    let moment = |f: &dyn Fn(f64) -> f64| -> f64 {
        values.iter().zip(&w).map(|(v, wi)| wi * f(*v)).sum::<f64>() / total
    };
    let mean = moment(&|v| v);
    Tilted {
        cgf: top + total.ln(),
        mean,
        var: moment(&|v| (v - mean) * (v - mean)),
        rho3: moment(&|v| (v - mean).abs().powi(3)),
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
    // Two values left: their binomial's logarithms once for the whole walk.
    let rest_tails = (rest_v.len() == 2).then(|| BinomialTails::new(rest_p[1]));
    let rest_upper = |m: u32| -> f64 {
        let (n_rest, s_rest) = (n - m, s - f64::from(m) * values[j]);
        match &rest_tails {
            Some(t) if n_rest > 0 => two_value_upper(&rest_v, t, n_rest, s_rest, strict, fuzz),
            _ => exact_upper(&rest_v, &rest_p, n_rest, s_rest, strict, fuzz),
        }
    };
    let mut total = 0.0;
    // Adds the term of count `m` and returns its weight. The term is `w·tail` with
    // `0 ≤ tail ≤ 1`, so `fl(w·tail) ≤ w`, and rounding is monotone: where `total + w` rounds to
    // `total`, so does `total + w·tail`, and the tail need not be computed (bitwise the same sum).
    let add = |m: u32, total: &mut f64| -> f64 {
        let w = ln_binomial_pmf(n, m, ln_p, ln_q).exp();
        if *total + w != *total {
            *total += w * rest_upper(m);
        }
        w
    };
    // The pmf is unimodal: walk out from the mode and stop once the remaining mass is negligible
    // (bounded by pmf × count of remaining terms); that bound is added, keeping an upper bound.
    const NEGLIGIBLE: f64 = 1e-60;
    let mut m = mode;
    loop {
        let w = add(m, &mut total);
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
            let w = add(m, &mut total);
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

/// The root `θ` of `K'(θ) = x̄` for `lo < x̄ < hi`, by safeguarded Newton (`K'` is increasing).
fn saddlepoint(values: &[f64], probs: &[f64], xbar: f64) -> f64 {
    let (lo, hi) = (values[0], values[values.len() - 1]);
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let slope = |theta: f64| tilted_moments(values, probs, theta);
    let (mut a, mut b) = (-1.0, 1.0);
    while slope(a / span).mean > xbar && a > -1e300 {
        a *= 2.0;
    }
    while slope(b / span).mean < xbar && b < 1e300 {
        b *= 2.0;
    }
    let (mut a, mut b) = (a / span, b / span);
    let mut theta = 0.0_f64.clamp(a, b);
    for _ in 0..200 {
        let m = slope(theta);
        if m.mean > xbar {
            b = theta;
        } else {
            a = theta;
        }
        let step = (m.mean - xbar) / m.var;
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
    theta
}

/// The Lugannani–Rice approximation of `P(S ≥ s)` (Lugannani & Rice 1980; Daniels 1987 eq. 4.5).
/// **Not used by the judge**: it ignores the lattice and was measured 5–12 % *below* the exact
/// tail (`src/oracle/tails_tests.rs`, whose power twin it is). Kept so that the property test shows
/// it catches such an approximation.
#[must_use]
#[cfg(test)]
pub(crate) fn lugannani_rice_upper(law: &FiniteLaw, n: u32, s: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    let (values, probs) = (law.values(), law.probs());
    let nf = f64::from(n);
    let xbar = s / nf;
    let (lo, hi) = (values[0], values[values.len() - 1]);
    if xbar > hi {
        return 0.0;
    }
    if xbar <= lo {
        return 1.0;
    }
    if xbar == hi {
        return probs[probs.len() - 1].powf(nf);
    }
    let std = Normal::standard();
    let phi = |w: f64| (-0.5 * w * w).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let theta = saddlepoint(values, probs, xbar);
    let m = tilted_moments(values, probs, theta);
    if theta.abs() < 1e-9 {
        return std.sf((xbar - m.mean) * nf.sqrt() / m.var.sqrt());
    }
    let w2 = 2.0 * nf * (theta * xbar - m.cgf);
    let w = theta.signum() * w2.max(0.0).sqrt();
    let u = theta * (nf * m.var).sqrt();
    (std.sf(w) + phi(w) * (1.0 / u - 1.0 / w)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabled_ln_binomial_is_bitwise_statrs() {
        for (n, m) in [
            (0, 0),
            (5, 2),
            (170, 3),
            (171, 85),
            (1024, 1),
            (1024, 512),
            (4096, 4000),
        ] {
            let want = statrs::function::factorial::ln_binomial(u64::from(n), u64::from(m));
            assert_eq!(ln_binomial(n, m).to_bits(), want.to_bits(), "C({n}, {m})");
        }
    }

    #[test]
    fn shared_and_skipped_tails_are_bitwise_the_plain_ones() {
        // The judge's pattern: P(S ≥ s − δ) and P(S > s + δ) of one three-value law, inside
        // `sharing_tails`, against statrs's incomplete beta summed over every count with no skip.
        let law = FiniteLaw::new([(0.05, 0.55), (0.3, 0.3), (0.9, 0.15)]).unwrap();
        let (values, probs, n) = (law.values(), law.probs(), 1024u32);
        let plain = |s: f64, strict: bool| -> f64 {
            let fuzz = LATTICE_FUZZ * (f64::from(n) * 0.9);
            let (q, rest) = (probs[2], probs[0] + probs[1]);
            let (ln_p, ln_q) = (q.ln(), rest.ln());
            let mode = ((f64::from(n) + 1.0) * q).floor() as u32;
            let term = |m: u32| {
                let w = ln_binomial_pmf(n, m, ln_p, ln_q).exp();
                let base = f64::from(n - m) * values[0];
                let k = threshold_count(
                    base,
                    values[1] - values[0],
                    s - f64::from(m) * values[2],
                    strict,
                    fuzz,
                );
                let p1 = probs[1] / rest;
                let t = if k <= 0 {
                    1.0
                } else if k > i64::from(n - m) {
                    0.0
                } else {
                    let k = k as f64;
                    statrs::function::beta::beta_reg(k, f64::from(n - m) - k + 1.0, p1)
                        .clamp(0.0, 1.0)
                };
                (w, w * t)
            };
            let mut total = 0.0;
            let mut m = mode;
            loop {
                let (w, t) = term(m);
                total += t;
                if w * f64::from(n - m + 1) < 1e-60 || m == n {
                    total += w * f64::from(n - m);
                    break;
                }
                m += 1;
            }
            let mut m = mode - 1;
            loop {
                let (w, t) = term(m);
                total += t;
                if w * f64::from(m + 1) < 1e-60 || m == 0 {
                    if m > 0 {
                        total += w * f64::from(m);
                    }
                    break;
                }
                m -= 1;
            }
            Tail::exact(ExactTail::Counts, total.clamp(0.0, 1.0)).p
        };
        for mean in [0.12, 0.2, 0.2315, 0.3, 0.45] {
            let s = f64::from(n) * mean;
            let (lo, hi) = (s - 1e-4, s + 1e-4);
            let (a, b) = super::super::binomial_tail::sharing_tails(|| {
                (
                    law.sum_upper_tail(n, lo, false).p,
                    law.sum_upper_tail(n, hi, true).p,
                )
            });
            assert_eq!(a.to_bits(), plain(lo, false).to_bits(), "mean {mean}");
            assert_eq!(b.to_bits(), plain(hi, true).to_bits(), "mean {mean}");
        }
    }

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
                        let got = law.sum_upper_tail(n, s, strict).p;
                        // Exact up to the rounding margin, which only raises a tail.
                        assert!(
                            got >= want.min(1.0) - 1e-15 && got - want < 3e-12,
                            "{v:?} n={n} s={s} {strict}: {got} vs {want}"
                        );
                        let want_lo = 1.0 - brute(v, p, n, s, strict);
                        let got_lo = law.sum_lower_tail(n, s, !strict).p;
                        assert!((got_lo - want_lo).abs() < 3e-12, "lower {v:?} n={n} s={s}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_lattice_point_computed_in_floating_point_counts_as_reached() {
        // 0.1·3 = 0.30000000000000004 > 0.3: the fuzz makes S = 3·0.1 satisfy S ≥ 0.3.
        let law = FiniteLaw::new([(0.0, 0.5), (0.1, 0.5)]).unwrap();
        assert!((law.sum_upper_tail(3, 0.3, false).p - 0.125).abs() < 2e-13);
        assert_eq!(law.sum_upper_tail(3, 0.3, true).p, 0.0);
    }

    #[test]
    fn bounds_lie_above_the_exact_recursion_and_within_a_small_factor() {
        // The bound path at N = 400 against the exact recursion, forced past its budget; both
        // tails (src/oracle/tails_tests.rs checks ≥ 30 laws up to N = 65536).
        let law = FiniteLaw::new([(0.05, 0.6), (0.3, 0.25), (0.8, 0.1), (1.0, 0.05)]).unwrap();
        let n = 400;
        let mu = law.mean();
        let sd = (law.variance() / f64::from(n)).sqrt();
        for z in [-6.0, -4.0, -2.0, -0.13, 0.05, 0.5, 2.0, 4.0, 6.0] {
            let s = f64::from(n) * (mu + z * sd);
            let exact = conditioned_tail(law.values(), law.probs(), n, s, false, 1e-9);
            let tail = upper_tail(law.values(), law.probs(), n, s, false, 1e-9);
            assert!(matches!(tail.method, TailMethod::Bound(_)), "{tail:?}");
            assert!(tail.p >= exact, "z={z}: {tail:?} below exact {exact:e}");
            assert!(
                tail.p <= 4.0 * exact.max(0.01),
                "z={z}: {tail:?} vs {exact:e}"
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
            let t = law.sum_upper_tail(n, k, false).p;
            assert!(t.is_finite() && t <= last, "{k}: {t}");
            last = t;
        }
        // The exact tail is below 1e-30; the rounding margin's absolute part floors it at 1e-15.
        assert!(last <= 1.01e-15 && last > 0.0, "{last}");
    }
}
