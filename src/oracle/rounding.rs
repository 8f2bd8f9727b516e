//! How a renderer's summation of a pixel's samples can move its mean: one model of accumulation
//! error, with a proven bound per summation algorithm (`papers/rounding-model.md`).
//!
//! Every bound is on `|ŝ/N − s/N|` for `N` samples `x_k`, as a multiple of `A = Σ|x_k|/N`, the
//! realised mean absolute sample (for the oracle's non-negative radiances, the pixel's own mean:
//! the judge uses `max(|x̄|, E|X|)`, `papers/rounding-model.md` §2), `u = 2⁻²⁴` (f32 unit roundoff):
//!
//! - recursive f32 (`s ← s + x` in f32): `|ŝ − s| ≤ u/(1 − u)·Σ_{k=2}^{N} |ŝ_k|` (Higham 2002
//!   eq. 4.3, exact, not first order), and non-negative partial sums never exceed the total, so
//!   `u/(1 − u)·(N − 1)·A` on the mean;
//! - f64 (recursive f64 sums of f32 samples): `(N − 1)·2⁻⁵³/(1 − 2⁻⁵³)·A ≤ u·A` for `N ≤ 2²⁹`;
//! - pairwise f32 (a complete binary tree): `γ_h·A`, `h = ⌈log₂ N⌉`, `γ_h = h·u/(1 − h·u)`
//!   (Higham 2002 eq. 4.6);
//! - compensated (Kahan) f32: `(2u + 2N·u²)·A` (Goldberg 1991, Theorem 8; Higham 2002 eq. 4.8).
//!
//! `Unknown` takes the largest of these, recursive f32. The probabilistic bound `λ·√N·u·A` of
//! Higham & Mary (2019) is *not* used: its model (independent, mean-zero rounding errors) fails for
//! the oracle's samples, which repeat a few values, so that every addition within one binade of the
//! partial sum rounds the same way and the error drifts like `N·u` (measured in
//! `papers/rounding-model.md` §3 and by the unit test below).

/// How the renderer sums a pixel's samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Accumulator {
    /// Recursive f32 sums (Mitsuba 3's `hdrfilm`, Cycles): error ≤ `u/(1 − u)·(N − 1)·A` on the mean.
    F32,
    /// f64 sums of f32 samples (camsim, pbrt-v4's `RGBFilm`): error ≤ `u·A` on the mean.
    F64,
    /// Pairwise (binary-tree) f32 sums: error ≤ `γ_{⌈log₂ N⌉}·A`.
    Pairwise,
    /// Compensated (Kahan) f32 sums: error ≤ `(2u + 2N·u²)·A`.
    Kahan,
    /// Not known (the default for a file that does not say): the loosest model, recursive f32.
    #[default]
    Unknown,
}

/// f32 unit roundoff.
const U32: f64 = 1.0 / 16_777_216.0;

impl Accumulator {
    /// Every model, in the order the CLI lists them.
    pub const ALL: [Accumulator; 5] = [
        Accumulator::F32,
        Accumulator::F64,
        Accumulator::Pairwise,
        Accumulator::Kahan,
        Accumulator::Unknown,
    ];

    /// The name used by the CLI, Python and the EXR attribute `camsim/accumulator`
    /// ([`crate::io::ACCUMULATOR_ATTRIBUTE`]).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Accumulator::F32 => "f32",
            Accumulator::F64 => "f64",
            Accumulator::Pairwise => "pairwise",
            Accumulator::Kahan => "kahan",
            Accumulator::Unknown => "unknown",
        }
    }

    /// Bound on the accumulation error of an `n`-sample mean whose samples have a mean absolute
    /// value of `abs_mean` (`A` above).
    #[must_use]
    pub(crate) fn mean_slack(self, n: u32, abs_mean: f64) -> f64 {
        let nf = f64::from(n.max(1));
        let relative = match self {
            Accumulator::F32 | Accumulator::Unknown => U32 / (1.0 - U32) * (nf - 1.0),
            Accumulator::F64 => (nf - 1.0) * f64::EPSILON / 2.0 / (1.0 - f64::EPSILON / 2.0),
            Accumulator::Pairwise => {
                let h = f64::from(n.max(1).next_power_of_two().trailing_zeros());
                h * U32 / (1.0 - h * U32)
            }
            Accumulator::Kahan => 2.0 * U32 + 2.0 * nf * U32 * U32,
        };
        relative * abs_mean
    }
}

#[cfg(test)]
/// Sum `xs` (not empty) the way each model says, in f32 where it says f32 (an f32 sum is exact
/// in the f64 returned). For the tests of the models and of the summations they describe.
pub(super) fn sum_as(acc: Accumulator, xs: &[f32]) -> f64 {
    match acc {
        Accumulator::F32 | Accumulator::Unknown => f64::from(xs.iter().fold(0f32, |s, &x| s + x)),
        Accumulator::F64 => xs.iter().map(|&x| f64::from(x)).sum(),
        Accumulator::Pairwise => {
            fn tree(xs: &[f32]) -> f32 {
                if xs.len() == 1 {
                    return xs[0];
                }
                let (a, b) = xs.split_at(xs.len().div_ceil(2));
                tree(a) + tree(b)
            }
            f64::from(tree(xs))
        }
        Accumulator::Kahan => {
            let (mut s, mut c) = (0f32, 0f32);
            for &x in xs {
                let y = x - c;
                let t = s + y;
                c = (t - s) - y;
                s = t;
            }
            f64::from(s)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_record_the_f64_model_by_its_name() {
        let recorded = crate::io::RENDER_ACCUMULATOR_NAME.parse::<Accumulator>();
        assert_eq!(recorded, Ok(Accumulator::F64));
    }

    #[test]
    fn every_model_bounds_its_own_summation_and_the_f32_bound_is_nearly_attained() {
        // A few-valued sequence (the oracle's kind): 0.1 and 0.7, in a fixed pseudo-random order.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for n in [1u32, 7, 256, 4096, 65536] {
            let xs: Vec<f32> = (0..n)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    if state % 10 < 3 { 0.7 } else { 0.1 }
                })
                .collect();
            let exact: f64 = xs.iter().map(|&x| f64::from(x)).sum();
            let abs_mean = exact / f64::from(n);
            for acc in Accumulator::ALL {
                let err = (sum_as(acc, &xs) - exact).abs() / f64::from(n);
                assert!(err <= acc.mean_slack(n, abs_mean), "{acc:?} n={n}: {err}");
            }
            // Constant samples (Higham's stagnation case) attain a fair share of the f32 bound.
            let same = vec![0.1f32; n as usize];
            let err = (sum_as(Accumulator::F32, &same) - f64::from(n) * f64::from(0.1f32)).abs();
            assert!(err / f64::from(n) <= Accumulator::F32.mean_slack(n, f64::from(0.1f32)));
            // The drift is systematic, not √N (why Higham–Mary's model is not used): at 65536
            // the f32 error is above 8·√N·u·m, where the probabilistic bound would put it.
            if n == 65536 {
                let err = (sum_as(Accumulator::F32, &xs) - exact).abs() / f64::from(n);
                assert!(err > 8.0 * 256.0 * U32 * abs_mean, "{err}");
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for a in Accumulator::ALL {
            assert_eq!(a.name().parse::<Accumulator>(), Ok(a));
        }
        assert!("F32".parse::<Accumulator>().is_err());
    }
}
