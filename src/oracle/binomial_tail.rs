//! `P(B ≥ k)` for `B ~ Binomial(n, p)` as statrs computes it, `I_p(k, n − k + 1)` by its
//! `beta_reg` (a Lentz continued fraction, statrs 0.19 `function::beta`), bitwise the same value,
//! with the three `ln Γ` of integer arguments taken from a per-thread table and `ln p`,
//! `ln(1 − p)` computed once per law instead of once per call (`papers/layered-oracle.md` §5,
//! "Exact tails at interactive speed"). The judge's p-values are built from these tails and must
//! stay bitwise what they were; `tests` compares every branch with statrs itself.

use statrs::function::beta::beta_reg;
use statrs::function::gamma::ln_gamma;

/// statrs's `prec::F64_PREC`, the continued fraction's convergence threshold.
const CF_EPS: f64 = 0.000_000_000_000_000_111_022_302_462_515_65;

/// Above this `p` statrs's own call decides (it treats `p` within 1e-15 of 1 as 1); a margin,
/// so the replica never has to reproduce that test.
const NEAR_ONE: f64 = 1.0 - 1e-12;

thread_local! {
    /// The tails computed so far inside [`sharing_tails`], by `(n, k, p bits)`.
    static SHARED: std::cell::RefCell<Option<TailMap>> = const { std::cell::RefCell::new(None) };
    /// `ln Γ(i)` for `i = 0, 1, …` as far as asked (entry 0 unused), each statrs's `ln_gamma`.
    static LN_GAMMA_INT: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

type TailMap = rustc_hash::FxHashMap<(u32, u32, u64), f64>;

/// Runs `f` with the binomial tails it computes shared: a tail asked for twice (the judge asks
/// for `P(S ≥ x − δ)` and `P(S > x + δ)` of one law, whose conditioned walks mostly need the same
/// binomial tails) is computed once. A tail is a pure function of `(n, k, p)`, so a shared value
/// is bitwise the one a fresh call returns. The memo lives only for the call, so it stays small.
pub(crate) fn sharing_tails<R>(f: impl FnOnce() -> R) -> R {
    let outer = SHARED.with(|m| {
        let mut m = m.borrow_mut();
        let outer = m.is_some();
        if !outer {
            *m = Some(TailMap::default());
        }
        outer
    });
    let r = f();
    if !outer {
        SHARED.with(|m| *m.borrow_mut() = None);
    }
    r
}

/// The binomial tails of one success probability `p`, `0 < p < 1`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BinomialTails {
    p: f64,
    /// `ln p` and `ln(1 − p)` as statrs's `beta_reg` computes them (`x.ln()`, `(1.0 - x).ln()`).
    ln_p: f64,
    ln_1mp: f64,
}

impl BinomialTails {
    pub(crate) fn new(p: f64) -> Self {
        Self {
            p,
            ln_p: p.ln(),
            ln_1mp: (1.0 - p).ln(),
        }
    }

    /// The success probability.
    pub(crate) fn p(&self) -> f64 {
        self.p
    }

    /// `P(B ≥ k)`, `1 ≤ k ≤ n`: bitwise `beta_reg(k, n − k + 1, p)`.
    pub(crate) fn at_least(&self, n: u32, k: u32) -> f64 {
        debug_assert!(k >= 1 && k <= n);
        if !(self.p > 0.0 && self.p < NEAR_ONE) {
            return beta_reg(f64::from(k), f64::from(n) - f64::from(k) + 1.0, self.p);
        }
        let key = (n, k, self.p.to_bits());
        if let Some(v) = SHARED.with(|m| m.borrow().as_ref().and_then(|m| m.get(&key).copied())) {
            return v;
        }
        let (lg_ab, lg_a, lg_b) = ln_gammas(n + 1, k, n - k + 1);
        let a = f64::from(k);
        let v = self.continued_fraction(a, f64::from(n) - a + 1.0, [lg_ab, lg_a, lg_b]);
        SHARED.with(|m| {
            if let Some(m) = m.borrow_mut().as_mut() {
                m.insert(key, v);
            }
        });
        v
    }

    /// statrs's `checked_beta_reg` for `0 < x < 1 − 1e-12`, with the `ln Γ` values given, in
    /// its order of operations.
    fn continued_fraction(&self, a: f64, b: f64, lg: [f64; 3]) -> f64 {
        let x = self.p;
        let bt = (lg[0] - lg[1] - lg[2] + a * self.ln_p + b * self.ln_1mp).exp();
        let symm_transform = x >= (a + 1.0) / (a + b + 2.0);
        let fpmin = f64::MIN_POSITIVE / CF_EPS;
        let (a, b, x) = if symm_transform {
            (b, a, 1.0 - x)
        } else {
            (a, b, x)
        };
        let qab = a + b;
        let qap = a + 1.0;
        let qam = a - 1.0;
        let mut c = 1.0;
        let mut d = 1.0 - qab * x / qap;
        if d.abs() < fpmin {
            d = fpmin;
        }
        d = 1.0 / d;
        let mut h = d;
        for m in 1..141 {
            let m = f64::from(m);
            let m2 = m * 2.0;
            let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
            d = floor_abs(1.0 + aa * d, fpmin);
            c = floor_abs(1.0 + aa / c, fpmin);
            d = 1.0 / d;
            h = h * d * c;
            let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
            d = floor_abs(1.0 + aa * d, fpmin);
            c = floor_abs(1.0 + aa / c, fpmin);
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() <= CF_EPS {
                break;
            }
        }
        if symm_transform {
            1.0 - bt * h / a
        } else {
            bt * h / a
        }
    }
}

/// `v`, or `fpmin` where `|v| < fpmin` (the continued fraction's guard against division by 0).
fn floor_abs(v: f64, fpmin: f64) -> f64 {
    if v.abs() < fpmin { fpmin } else { v }
}

/// `(ln Γ(i), ln Γ(j), ln Γ(k))` from the per-thread table, extended to `max(i, j, k)` if needed.
fn ln_gammas(i: u32, j: u32, k: u32) -> (f64, f64, f64) {
    LN_GAMMA_INT.with(|t| {
        let mut t = t.borrow_mut();
        let top = i.max(j).max(k) as usize;
        if t.len() <= top {
            let start = t.len();
            t.extend((start..=top).map(|v| ln_gamma(v as f64)));
        }
        (t[i as usize], t[j as usize], t[k as usize])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::rng::{hash_keys, u64_to_unit_f64};

    fn check(n: u32, k: u32, p: f64) {
        let want = beta_reg(f64::from(k), f64::from(n) - f64::from(k) + 1.0, p);
        let got = BinomialTails::new(p).at_least(n, k);
        assert_eq!(
            got.to_bits(),
            want.to_bits(),
            "n={n} k={k} p={p:e}: {got:e} vs {want:e}"
        );
    }

    #[test]
    fn tails_are_bitwise_statrs() {
        // Both sides of the symmetry switch, the fpmin guard (p tiny), the fallback near 1,
        // and pseudo-random (n, k, p) over the judge's range.
        for (n, k, p) in [
            (1, 1, 0.5),
            (1024, 1, 1e-300),
            (1024, 1024, 0.999),
            (1024, 512, 0.5),
            (1024, 513, 0.5),
            (5000, 4000, 1.0 - 1e-13),
            (65536, 70, 1e-3),
        ] {
            check(n, k, p);
        }
        for i in 0..20_000u64 {
            let u = |j: u64| u64_to_unit_f64(hash_keys(0x7461_696c, &[i, j]));
            let n = 1 + (u(0) * 4096.0) as u32;
            let k = 1 + (u(1) * f64::from(n)) as u32;
            let p = if i % 3 == 0 { u(2).powi(8) } else { u(2) };
            if p > 0.0 {
                check(n, k.min(n), p);
            }
        }
    }
}
