//! How a renderer's summation of a pixel's samples can move its mean: one model of accumulation
//! error, with a proven bound per summation algorithm (`papers/rounding-model.md`).
//!
//! Every bound is on `|ŝ/N − s/N|` for `N` samples `x_k` with `E|X| = m` (the bounds are linear in
//! `Σ|x_k|`, and the judge uses `Σ|x_k| ≈ N·m`), `u = 2⁻²⁴` (f32 unit roundoff):
//!
//! - recursive f32 (`s ← s + x` in f32): `|ŝ − s| ≤ u·Σ_{k=2}^{N} |ŝ_k|` (Higham 2002 eq. 4.3),
//!   with partial sums `ŝ_k ≈ k·m`: `u·(N/2 + 1)·m` on the mean;
//! - f64 (recursive f64 sums of f32 samples): `(N − 1)·2⁻⁵³·m ≤ u·m` for `N ≤ 2²⁹`;
//! - pairwise f32 (a complete binary tree): `γ_h·m`, `h = ⌈log₂ N⌉`, `γ_h = h·u/(1 − h·u)`
//!   (Higham 2002 eq. 4.6);
//! - compensated (Kahan) f32: `(2u + 2N·u²)·m` (Goldberg 1991, Theorem 8; Higham 2002 eq. 4.8).
//!
//! `Unknown` takes the largest of these, recursive f32. The probabilistic bound `λ·√N·u` of
//! Higham & Mary (2019) is *not* used: its model (independent, mean-zero rounding errors) fails for
//! the oracle's samples, which repeat a few values, so that every addition within one binade of the
//! partial sum rounds the same way and the error drifts like `N·u` (measured in
//! `papers/rounding-model.md`).

/// How the renderer sums a pixel's samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Accumulator {
    /// Recursive f32 sums (Mitsuba 3's `hdrfilm`, Cycles): error ≤ `u·(N/2 + 1)·E|X|` on the mean.
    F32,
    /// f64 sums of f32 samples (camsim, pbrt-v4's `RGBFilm`): error ≤ `u·E|X|` on the mean.
    F64,
    /// Pairwise (binary-tree) f32 sums: error ≤ `γ_{⌈log₂ N⌉}·E|X|`.
    Pairwise,
    /// Compensated (Kahan) f32 sums: error ≤ `(2u + 2N·u²)·E|X|`.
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

    /// The name used by the CLI, Python and the EXR attribute `camsim/accumulator`.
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

    /// The model of a name ([`Accumulator::name`]); `None` for anything else.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Bound on the accumulation error of an `n`-sample mean whose samples have `E|X| = mean_abs`.
    #[must_use]
    pub fn mean_slack(self, n: u32, mean_abs: f64) -> f64 {
        let nf = f64::from(n.max(1));
        let relative = match self {
            Accumulator::F32 | Accumulator::Unknown => U32 * (0.5 * nf + 1.0),
            Accumulator::F64 => U32,
            Accumulator::Pairwise => {
                let h = f64::from(n.max(1).next_power_of_two().trailing_zeros());
                h * U32 / (1.0 - h * U32)
            }
            Accumulator::Kahan => 2.0 * U32 + 2.0 * nf * U32 * U32,
        };
        relative * mean_abs
    }
}

/// The EXR text attribute in which camsim records its accumulator.
pub const ACCUMULATOR_ATTRIBUTE: &str = "camsim/accumulator";

#[cfg(test)]
mod tests {
    use super::*;

    /// Sum `xs` the way each model says, in f32 where it says f32.
    fn sum_as(acc: Accumulator, xs: &[f32]) -> f64 {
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
            let mean_abs = exact / f64::from(n);
            for acc in Accumulator::ALL {
                let err = (sum_as(acc, &xs) - exact).abs() / f64::from(n);
                // The bound uses E|X| for the sample's own mean |x|: exact here (all x > 0).
                assert!(err <= acc.mean_slack(n, mean_abs), "{acc:?} n={n}: {err}");
            }
            // The drift is systematic, not √N (why Higham–Mary's model is not used): at 65536
            // the f32 error is above 8·√N·u·m, where the probabilistic bound would put it.
            if n == 65536 {
                let err = (sum_as(Accumulator::F32, &xs) - exact).abs() / f64::from(n);
                assert!(err > 8.0 * 256.0 * U32 * mean_abs, "{err}");
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for a in Accumulator::ALL {
            assert_eq!(Accumulator::from_name(a.name()), Some(a));
        }
        assert_eq!(Accumulator::from_name("F32"), None);
    }
}
