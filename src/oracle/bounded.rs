//! A distribution-free two-sample test for the means of bounded samples (`papers/render-pair-test.md`):
//! valid at every sample count, for any law on `[0, M]`.
//!
//! Two images each average `n` (resp. `m`) i.i.d. samples per entry, every sample in `[0, M]`.
//! Under H0 (equal means) the difference `D` of their averages over `P` entries is a sum of
//! independent bounded terms, so Bernstein's inequality (Boucheron, Lugosi & Massart 2013,
//! Thm 2.10 and Cor. 2.11) bounds its tails by the true variances; those are bounded above by the
//! empirical variances through the self-bounding lower tail (Maurer & Pontil 2009, Thm 10, summed
//! over entries). Without variances Hoeffding's inequality (1963, Thm 2) is used. All quantities
//! here are in units of `M` (samples in `[0, 1]`).

/// One image's side of a comparison, in units of the per-sample bound `M`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Side {
    /// Samples averaged per entry (the spp, or the batches for batch-variance inputs), ≥ 1.
    pub(crate) samples: f64,
    /// Sum over the entries of the unbiased one-sample variances, in units of `M²`; `None` when
    /// unknown (one sample, or no variance given).
    pub(crate) variance_sum: Option<f64>,
}

impl Side {
    /// Whether this side contributes an empirical variance (two or more samples).
    fn has_variance(&self) -> bool {
        self.samples >= 2.0 && self.variance_sum.is_some_and(f64::is_finite)
    }

    /// Upper confidence bound on `s = √(Σσ²)` failing with probability ≤ `e^{−t}`: the
    /// self-bounding lower tail of `(n − 1)ΣV` (Maurer & Pontil Thm 7, as in their Thm 10, summed
    /// over entries) gives `s² − ΣV ≤ s·√(2t/(n − 1))`, solved exactly:
    /// `s ≤ √a + √(a + ΣV)`, `a = t/(2(n − 1))`; capped at `√P/2` (σ ≤ ½ on `[0, 1]`).
    fn sigma_sum_ucb(&self, entries: f64, t: f64) -> f64 {
        let cap = 0.5 * entries.sqrt();
        match self.variance_sum {
            Some(v) if self.has_variance() => {
                let a = t / (2.0 * (self.samples - 1.0));
                (a.sqrt() + (a + v.max(0.0)).sqrt()).min(cap)
            }
            _ => cap,
        }
    }

    /// The same side without its variance when, at level `t`, the variance bound is at its cap
    /// even for zero variance (`2√a ≥ ½`, i.e. `n − 1 ≤ 8t`): Hoeffding is then the better test.
    fn useful_at(self, t: f64) -> Self {
        if self.has_variance() && self.samples - 1.0 > 8.0 * t {
            self
        } else {
            Self {
                variance_sum: None,
                ..self
            }
        }
    }
}

/// The difference of two images' averages over `entries` entries (1 for one pixel's channel,
/// all pixels for the image-wide test).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MeanDifference {
    /// Entries averaged, ≥ 1.
    pub(crate) entries: f64,
    /// The first image.
    pub(crate) a: Side,
    /// The second image.
    pub(crate) b: Side,
}

/// Smallest level the p-value resolves (below it the p-value is reported as 0).
pub(crate) const P_FLOOR: f64 = 1e-300;

impl MeanDifference {
    /// The comparison of `entries` entries for a test designed at level `design_eta` (a level
    /// fixed before seeing the data, e.g. the per-pixel level): a side keeps its variance only
    /// if its variance bound can beat the trivial σ ≤ ½ there ([`Side`]). The choice depends on
    /// the sample counts and `design_eta` alone, so the test stays valid at every level.
    #[must_use]
    pub(crate) fn designed_at(entries: f64, a: Side, b: Side, design_eta: f64) -> Self {
        let t = (4.0 / design_eta).ln();
        Self {
            entries,
            a: a.useful_at(t),
            b: b.useful_at(t),
        }
    }

    fn variance_sides(&self) -> usize {
        usize::from(self.a.has_variance()) + usize::from(self.b.has_variance())
    }

    /// The threshold on `|D|` (units of `M`) that a true H0 exceeds with probability ≤ `eta`.
    ///
    /// - no variance on either side: Hoeffding, `√((1/n + 1/m)·t/(2P))`, `t = ln(2/η)`;
    /// - otherwise: half of `η` to the two tails of `D`, half split over the `k` variance bounds:
    ///   `√(2vt) + bt/3`, `t = ln(4/η)`, `v = (s_a²/n + s_b²/m)/P²` with `s` the upper bound on
    ///   `√(Σσ²)` at `ln(2k/η)`, `b = max(1/n, 1/m)/P`.
    #[must_use]
    pub(crate) fn threshold(&self, eta: f64) -> f64 {
        let (n, m, p) = (self.a.samples, self.b.samples, self.entries);
        let k = self.variance_sides();
        if k == 0 {
            let t = (2.0 / eta).ln();
            return ((1.0 / n + 1.0 / m) * t / (2.0 * p)).sqrt();
        }
        let t = (4.0 / eta).ln();
        let tv = (2.0 * k as f64 / eta).ln();
        let (sa, sb) = (self.a.sigma_sum_ucb(p, tv), self.b.sigma_sum_ucb(p, tv));
        let v = (sa * sa / n + sb * sb / m) / (p * p);
        let b = (1.0 / n).max(1.0 / m) / p;
        (2.0 * v * t).sqrt() + b * t / 3.0
    }

    /// Two-sided p-value of an observed `|D|` minus its rounding slack (`excess`, units of `M`):
    /// the smallest `η` with `threshold(η) ≤ excess`, in `[P_FLOOR, 1]` (1 if `excess ≤ 0`).
    #[must_use]
    pub(crate) fn p_value(&self, excess: f64) -> f64 {
        if excess.is_nan() {
            return 0.0;
        }
        if excess <= 0.0 || self.threshold(1.0) >= excess {
            return 1.0;
        }
        if self.threshold(P_FLOOR) > excess {
            // Threshold is decreasing in η: bisect ln η.
            let (mut lo, mut hi) = (P_FLOOR.ln(), 0.0_f64);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if self.threshold(mid.exp()) > excess {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return hi.exp().min(1.0);
        }
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::rng::keyed_rng;
    use rand::RngExt;

    fn entry(n: f64, va: Option<f64>, m: f64, vb: Option<f64>) -> MeanDifference {
        MeanDifference {
            entries: 1.0,
            a: Side {
                samples: n,
                variance_sum: va,
            },
            b: Side {
                samples: m,
                variance_sum: vb,
            },
        }
    }

    #[test]
    fn p_value_inverts_the_threshold_and_is_monotone() {
        for d in [
            entry(1.0, None, 1.0, None),
            entry(16.0, Some(0.01), 16.0, Some(0.02)),
            entry(16.0, Some(0.01), 256.0, None),
            entry(4096.0, Some(1e-6), 4096.0, Some(0.0)),
        ] {
            let mut last = 1.0;
            for i in 1..200 {
                let x = f64::from(i) * 0.005;
                let p = d.p_value(x);
                assert!(p <= last, "{d:?}: p not monotone at {x}");
                last = p;
                if p > P_FLOOR && p < 1.0 {
                    let t = d.threshold(p);
                    assert!(
                        (t - x).abs() < 1e-9 * x.max(1.0),
                        "{d:?}: {t} vs {x} at p {p}"
                    );
                }
            }
        }
        // Hoeffding's closed form at n = m = 1: p = 2·exp(−x²) for P = 1.
        let d = entry(1.0, None, 1.0, None);
        assert!((d.p_value(1.5) - 2.0 * (-2.25f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn threshold_matches_a_direct_evaluation() {
        // n = m = 1024, V = 0.01 and 0.02, η = 1e-3: both variance bounds at ln(4/η).
        let d = entry(1024.0, Some(0.01), 1024.0, Some(0.02));
        let (eta, n) = (1e-3_f64, 1024.0_f64);
        let tv = (4.0 / eta).ln();
        let a = tv / (2.0 * (n - 1.0));
        let s = |v: f64| a.sqrt() + (a + v).sqrt();
        let v = (s(0.01).powi(2) + s(0.02).powi(2)) / n;
        let t = (4.0 / eta).ln();
        let want = (2.0 * v * t).sqrt() + t / (3.0 * n);
        assert!((d.threshold(eta) - want).abs() < 1e-14);
    }

    /// Fraction of `trials` two-point (Bernoulli(q)·1) image pairs with per-entry p ≤ `level`.
    fn rejection_rate(q: f64, n: u32, level: f64, trials: u32, seed: u64) -> f64 {
        let mut rng = keyed_rng(seed, &[0xB0, u64::from(n)]);
        let mut side = || {
            let k = (0..n).filter(|_| rng.random::<f64>() < q).count() as f64;
            let nf = f64::from(n);
            let mean = k / nf;
            let var = if n >= 2 {
                Some((k - nf * mean * mean) / (nf - 1.0))
            } else {
                None
            };
            (mean, var)
        };
        let mut hits = 0;
        for _ in 0..trials {
            let ((ma, va), (mb, vb)) = (side(), side());
            let d = entry(f64::from(n), va, f64::from(n), vb);
            hits += u32::from(d.p_value((ma - mb).abs()) <= level);
        }
        f64::from(hits) / f64::from(trials)
    }

    #[test]
    fn per_entry_p_is_super_uniform_on_a_rare_two_point_law() {
        // Worst case for normal scores: a sample is M with probability 1 %, else 0. At each level
        // the rejection rate must stay ≤ level (plus 4 binomial σ of the Monte-Carlo count).
        let trials = 20_000;
        for n in [1, 4, 16] {
            for level in [0.05, 0.2, 0.5, 0.9] {
                let r = rejection_rate(0.01, n, level, trials, 7);
                let slack = 4.0 * (level * (1.0 - level) / f64::from(trials)).sqrt();
                assert!(r <= level + slack, "n = {n}, level {level}: rate {r}");
            }
        }
        // A fair coin (σ at its cap) too.
        for n in [1, 4, 16] {
            let r = rejection_rate(0.5, n, 0.5, trials, 8);
            assert!(r <= 0.5 + 0.015, "n = {n}: rate {r}");
        }
    }

    #[test]
    fn global_variance_bound_tightens_with_entries() {
        // 1000 entries, n = 256, each σ² = 0.01: the upper bound on √Σσ² is within 20 % of √10.
        let s = Side {
            samples: 256.0,
            variance_sum: Some(10.0),
        };
        let ucb = s.sigma_sum_ucb(1000.0, (1e4f64).ln());
        assert!(ucb > 10f64.sqrt() && ucb < 1.2 * 10f64.sqrt(), "{ucb}");
    }
}
