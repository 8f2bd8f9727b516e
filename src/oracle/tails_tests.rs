//! The judge's tails are exact or proven upper bounds (issue 19 A, `papers/layered-oracle.md` §5
//! "Bounds"): against an independent exact computation, on 31 laws at N = 16…65536, every
//! reported tail in [1e-12, 1e-2] is at least the exact one, both tails, strict and non-strict.
//!
//! The exact reference is computed here, independently of `src/oracle/law.rs`:
//! - lattice laws (`v_j = k_j·h`): the pmf of the sum's lattice index from the characteristic
//!   function of the *tilted* law by one FFT, untilted in log space. Tilting puts the tail being
//!   measured at the peak of the computed pmf, where the FFT's absolute rounding (≈ ε·peak) is a
//!   relative error ≈ 1e-13, so the exact tails are good to far better than the 1e-9 allowed;
//! - non-lattice laws: every count vector of a multinomial, in log space.
//!
//! Power twin: the Lugannani–Rice saddlepoint the judge used before fails the same check.

use crate::oracle::law::{FiniteLaw, LATTICE_FUZZ, TailMethod, lugannani_rice_upper};
use std::f64::consts::PI;

/// Rounding allowed between two exact computations (relative).
const SAME: f64 = 1e-9;

/// In-place iterative radix-2 DFT, `X_m = Σ_k x_k e^{−2πi·mk/L}`.
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        for k in 0..half {
            // Twiddles from the exact angle each time (no recurrence drift).
            let a = -2.0 * PI * k as f64 / len as f64;
            let (s, c) = a.sin_cos();
            for start in (0..n).step_by(len) {
                let (u, v) = (start + k, start + k + half);
                let tr = re[v] * c - im[v] * s;
                let ti = re[v] * s + im[v] * c;
                re[v] = re[u] - tr;
                im[v] = im[u] - ti;
                re[u] += tr;
                im[u] += ti;
            }
        }
        len <<= 1;
    }
}

/// A lattice law: value `k_j·h` with probability `q_j`.
#[derive(Clone)]
struct Lattice {
    k: Vec<usize>,
    q: Vec<f64>,
    h: f64,
}

impl Lattice {
    fn law(&self) -> FiniteLaw {
        FiniteLaw::new(
            self.k
                .iter()
                .map(|&k| k as f64 * self.h)
                .zip(self.q.clone()),
        )
        .unwrap()
    }

    fn mirrored(&self) -> Self {
        let top = *self.k.iter().max().unwrap();
        Self {
            k: self.k.iter().map(|k| top - k).collect(),
            q: self.q.clone(),
            h: self.h,
        }
    }

    /// Mean and sd of the index of one draw tilted by `t`.
    fn tilted(&self, t: f64) -> (f64, f64) {
        let w: Vec<f64> = self
            .k
            .iter()
            .zip(&self.q)
            .map(|(&k, q)| q * (t * k as f64).exp())
            .collect();
        let s: f64 = w.iter().sum();
        let m = self
            .k
            .iter()
            .zip(&w)
            .map(|(&k, w)| k as f64 * w)
            .sum::<f64>()
            / s;
        let v = self
            .k
            .iter()
            .zip(&w)
            .map(|(&k, w)| (k as f64 - m).powi(2) * w)
            .sum::<f64>()
            / s;
        (m, v.sqrt())
    }

    /// Exact `P(index sum ≥ j)` for every `j` (log-space untilting), tilted so that index
    /// `target` is the tilted mean.
    fn upper_tails(&self, n: usize, target: f64) -> Vec<f64> {
        let top = *self.k.iter().max().unwrap();
        let len = (n * top + 1).next_power_of_two();
        // Bisection for the tilt whose mean index per draw is target/n.
        let (mut a, mut b) = (0.0_f64, 60.0_f64);
        for _ in 0..200 {
            let t = 0.5 * (a + b);
            if self.tilted(t).0 * n as f64 > target {
                b = t;
            } else {
                a = t;
            }
        }
        let t = 0.5 * (a + b);
        let ln_m = self
            .k
            .iter()
            .zip(&self.q)
            .map(|(&k, q)| q * (t * k as f64).exp())
            .sum::<f64>()
            .ln();
        let (mut re, mut im) = (vec![0.0; len], vec![0.0; len]);
        let nf = n as f64;
        for m in 0..len {
            let omega = 2.0 * PI * m as f64 / len as f64;
            let (mut cr, mut ci) = (0.0, 0.0);
            for (&k, q) in self.k.iter().zip(&self.q) {
                let w = q * (t * k as f64 - ln_m).exp();
                let (s, c) = (omega * k as f64).sin_cos();
                cr += w * c;
                ci += w * s;
            }
            let (r, arg) = (cr.hypot(ci), ci.atan2(cr));
            let mag = (nf * r.ln()).exp();
            // The forward DFT of φ(ω_m)^N is L·pmf (the tilted one).
            re[m] = mag * (nf * arg).cos();
            im[m] = mag * (nf * arg).sin();
        }
        fft(&mut re, &mut im);
        let mut tails = vec![0.0; len + 1];
        for j in (0..len).rev() {
            let tilted = re[j] / len as f64;
            tails[j] = tails[j + 1] + tilted * (nf * ln_m - t * j as f64).exp();
        }
        tails
    }

    /// Exact `P(index sum ≥ j)` for every `j` by direct convolution (all terms positive, so
    /// relative rounding ≈ N·ε), for `n ≤ 1024`.
    fn upper_tails_dp(&self, n: usize) -> Vec<f64> {
        let top = *self.k.iter().max().unwrap();
        let mut pmf = vec![1.0];
        for _ in 0..n {
            let mut next = vec![0.0; pmf.len() + top];
            for (i, p) in pmf.iter().enumerate() {
                for (&k, q) in self.k.iter().zip(&self.q) {
                    next[i + k] += p * q;
                }
            }
            pmf = next;
        }
        let mut tails = vec![0.0; pmf.len() + 1];
        for j in (0..pmf.len()).rev() {
            tails[j] = tails[j + 1] + pmf[j];
        }
        tails
    }

    fn exact_upper_tails(&self, n: u32) -> Vec<f64> {
        let nf = f64::from(n);
        if n <= 1024 {
            return self.upper_tails_dp(n as usize);
        }
        let (m, sd) = self.tilted(0.0);
        self.upper_tails(n as usize, nf * m + 4.5 * sd * nf.sqrt())
    }
}

/// One checked point: the tail `P(S ≥ s)` (`P(S > s)` when strict; lower tails when `lower`).
#[derive(Debug, Clone)]
struct Point {
    law: String,
    n: u32,
    s: f64,
    lower: bool,
    strict: bool,
    z: f64,
    exact: f64,
    reported: f64,
    method: TailMethod,
}

/// The lattice points whose exact tail is in [1e-12, 1e-2] (about 10 per tail, each strict and
/// non-strict), with the law's reported tail.
fn lattice_points(name: &str, lat: &Lattice, n: u32) -> Vec<Point> {
    let law = lat.law();
    let top = *lat.k.iter().max().unwrap() * n as usize;
    let nf = f64::from(n);
    let mut out = Vec::new();
    for (lower, l) in [(false, lat.clone()), (true, lat.mirrored())] {
        let (m_l, sd) = l.tilted(0.0);
        let tails = l.exact_upper_tails(n);
        // The mirror's sums reach n·max(mirrored k) ≤ top: its own table's length bounds j.
        // Above the mean only: the FFT reference (N > 1024) is tilted to z = 4.5 and its rounding
        // grows like e^{Δz²/2} away from there, beyond use below the mean.
        let inside: Vec<usize> = (0..tails.len().min(top + 1))
            .filter(|&j| j as f64 > nf * m_l && (1e-12..=1e-2).contains(&tails[j]))
            .collect();
        let step = (inside.len() / 10).max(1);
        for &j in inside.iter().step_by(step) {
            let z = (j as f64 - nf * m_l) / (sd * nf.sqrt());
            for strict in [false, true] {
                // Strict at j − 1 is the event non-strict at j.
                let at = if strict { j - 1 } else { j };
                // Index j of the mirror is index top − j of the law: its lower tail.
                let s = if lower {
                    (top - at) as f64 * lat.h
                } else {
                    at as f64 * lat.h
                };
                let got = if lower {
                    law.sum_lower_tail(n, s, strict)
                } else {
                    law.sum_upper_tail(n, s, strict)
                };
                out.push(Point {
                    law: name.to_string(),
                    n,
                    s,
                    lower,
                    strict,
                    z,
                    exact: tails[j],
                    reported: got.p,
                    method: got.method,
                });
            }
        }
    }
    out
}

fn lattice_laws() -> Vec<(String, Lattice)> {
    let mut laws = Vec::new();
    let mut add = |name: &str, k: &[usize], q: &[f64], h: f64| {
        let total: f64 = q.iter().sum();
        laws.push((
            name.to_string(),
            Lattice {
                k: k.to_vec(),
                q: q.iter().map(|p| p / total).collect(),
                h,
            },
        ));
    };
    // The three laws of issue 19 ({0,.25,.5,1} at two N; {.1,.2,.3,.9}), with several weightings.
    for (i, q) in [
        [0.4, 0.3, 0.2, 0.1],
        [0.25; 4],
        [0.1, 0.2, 0.3, 0.4],
        [0.7, 0.1, 0.1, 0.1],
    ]
    .iter()
    .enumerate()
    {
        add(&format!("{{0,.25,.5,1}} w{i}"), &[0, 1, 2, 4], q, 0.25);
        add(&format!("{{.1,.2,.3,.9}} w{i}"), &[1, 2, 3, 9], q, 0.1);
    }
    add("{0,1,2} uniform", &[0, 1, 2], &[1.0, 1.0, 1.0], 0.5);
    add("{0,1,3} skew", &[0, 1, 3], &[0.9, 0.08, 0.02], 0.25);
    add("{0,1,2,3,4} uniform", &[0, 1, 2, 3, 4], &[1.0; 5], 0.25);
    add(
        "{0..5} decreasing",
        &[0, 1, 2, 3, 4, 5],
        &[6.0, 5.0, 4.0, 3.0, 2.0, 1.0],
        0.125,
    );
    add(
        "{0,2,3,8} mixed",
        &[0, 2, 3, 8],
        &[0.3, 0.3, 0.3, 0.1],
        0.125,
    );
    add(
        "{1,2,4,8} octaves",
        &[1, 2, 4, 8],
        &[0.4, 0.3, 0.2, 0.1],
        0.125,
    );
    add(
        "rare bright 1e-3",
        &[0, 1, 2, 8],
        &[0.5, 0.3, 0.199, 0.001],
        0.125,
    );
    add(
        "pushed 1e-6 up",
        &[1, 2, 3, 8],
        &[0.5, 0.3, 0.2 - 1e-6, 1e-6],
        0.125,
    );
    add(
        "pushed 1e-6 down",
        &[0, 5, 6, 7],
        &[1e-6, 0.4, 0.4, 0.2 - 1e-6],
        0.125,
    );
    add(
        "checker edge",
        &[0, 1, 7, 8],
        &[0.45, 0.05, 0.05, 0.45],
        0.125,
    );
    add("layer edge", &[2, 3, 6], &[0.6, 0.3, 0.1], 0.125);
    add(
        "background 5",
        &[0, 1, 3, 4, 8],
        &[0.2, 0.2, 0.2, 0.2, 0.2],
        0.125,
    );
    add("two-valued", &[0, 8], &[0.9, 0.1], 0.125);
    add("two-valued rare", &[1, 6], &[0.999, 0.001], 0.125);
    add(
        "six near-flat",
        &[0, 1, 2, 3, 4, 6],
        &[1.0, 1.1, 1.2, 1.3, 1.4, 1.5],
        0.125,
    );
    add("gap 0/1/8", &[0, 1, 8], &[0.5, 0.45, 0.05], 0.125);
    add("{0,3,5} coprime", &[0, 3, 5], &[0.5, 0.3, 0.2], 0.2);
    add(
        "{0,1,2,9} far bright",
        &[0, 1, 2, 9],
        &[0.3, 0.3, 0.38, 0.02],
        0.1,
    );
    laws
}

/// Exact tails of a non-lattice law by enumerating count vectors: (sum, probability) pairs sorted
/// by sum, with count windows of ±10 sd (the mass outside < 1e-21, 1e-9 of the smallest tail checked).
fn multinomial_atoms(values: &[f64], probs: &[f64], n: u32) -> Vec<(f64, f64)> {
    use statrs::function::gamma::ln_gamma;
    let nf = f64::from(n);
    let lnf = |m: u32| ln_gamma(f64::from(m) + 1.0);
    let window = |q: f64| {
        let sd = (nf * q * (1.0 - q)).sqrt();
        let lo = (nf * q - 10.0 * sd - 2.0).max(0.0) as u32;
        let hi = ((nf * q + 10.0 * sd + 2.0) as u32).min(n);
        lo..=hi
    };
    let mut atoms = Vec::new();
    let j = values.len();
    let mut counts = vec![0u32; j];
    fn rec(
        d: usize,
        left: u32,
        counts: &mut Vec<u32>,
        f: &mut dyn FnMut(&[u32]),
        windows: &[std::ops::RangeInclusive<u32>],
    ) {
        if d + 1 == counts.len() {
            counts[d] = left;
            f(counts);
            return;
        }
        for m in windows[d].clone() {
            if m > left {
                break;
            }
            counts[d] = m;
            rec(d + 1, left - m, counts, f, windows);
        }
    }
    let windows: Vec<_> = probs.iter().map(|&q| window(q)).collect();
    let mut visit = |c: &[u32]| {
        let mut lp = lnf(n);
        let mut s = 0.0;
        for i in 0..j {
            lp += f64::from(c[i]) * probs[i].ln() - lnf(c[i]);
            s += f64::from(c[i]) * values[i];
        }
        atoms.push((s, lp.exp()));
    };
    rec(0, n, &mut counts, &mut visit, &windows);
    atoms.sort_by(|a, b| a.0.total_cmp(&b.0));
    atoms
}

fn non_lattice_points(name: &str, values: &[f64], probs: &[f64], n: u32) -> Vec<Point> {
    let law = FiniteLaw::new(values.iter().copied().zip(probs.iter().copied())).unwrap();
    let atoms = multinomial_atoms(law.values(), law.probs(), n);
    let nf = f64::from(n);
    let (mu, sd) = (law.mean(), (law.variance() / nf).sqrt());
    // Cumulative masses; thresholds compared with the law's own fuzz (`LATTICE_FUZZ`), which
    // defines which sums count as equal.
    let fuzz = LATTICE_FUZZ * nf * law.values().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut below = vec![0.0; atoms.len() + 1];
    for i in 0..atoms.len() {
        below[i + 1] = below[i] + atoms[i].1;
    }
    let total = below[atoms.len()];
    let cut = |x: f64| atoms.partition_point(|a| a.0 < x);
    let cut_le = |x: f64| atoms.partition_point(|a| a.0 <= x);
    let step = (atoms.len() / 400).max(1);
    let mut out = Vec::new();
    for i in (0..atoms.len()).step_by(step) {
        let s = atoms[i].0;
        let z = (s / nf - mu) / sd;
        let upper = [
            total - below[cut(s - fuzz)],
            total - below[cut_le(s + fuzz)],
        ];
        let lower = [below[cut_le(s + fuzz)], below[cut(s - fuzz)]];
        for (exact, lower, strict) in [
            (upper[0], false, false),
            (upper[1], false, true),
            (lower[0], true, false),
            (lower[1], true, true),
        ] {
            if (1e-12..=1e-2).contains(&exact) {
                let got = if lower {
                    law.sum_lower_tail(n, s, strict)
                } else {
                    law.sum_upper_tail(n, s, strict)
                };
                out.push(Point {
                    law: name.to_string(),
                    n,
                    s,
                    lower,
                    strict,
                    z,
                    exact,
                    reported: got.p,
                    method: got.method,
                });
            }
        }
    }
    out
}

fn non_lattice_laws() -> Vec<(&'static str, Vec<f64>, Vec<f64>)> {
    let r2 = std::f64::consts::SQRT_2;
    vec![
        (
            "{.1,√2/10,π/10,.9}",
            vec![0.1, r2 / 10.0, PI / 10.0, 0.9],
            vec![0.4, 0.3, 0.2, 0.1],
        ),
        (
            "{0,e/10,√3/4,1}",
            vec![0.0, std::f64::consts::E / 10.0, 3f64.sqrt() / 4.0, 1.0],
            vec![0.25; 4],
        ),
        (
            "{.07,.31,.77,√.5}",
            vec![0.07, 0.31, 0.77, 0.5f64.sqrt()],
            vec![0.5, 0.2, 0.2, 0.1],
        ),
        (
            "{0.13,0.5√2,0.93} 3",
            vec![0.13, 0.5 * r2, 0.93],
            vec![0.5, 0.3, 0.2],
        ),
        (
            "{ln2,ln3,ln5}/2 3",
            vec![0.5 * 2f64.ln(), 0.5 * 3f64.ln(), 0.5 * 5f64.ln()],
            vec![0.2, 0.5, 0.3],
        ),
    ]
}

/// Laws checked at N = 16384 and 65536 in the fast tier (every law in the full one).
const LARGE_N_LAWS: [&str; 4] = [
    "{0,.25,.5,1} w0",
    "{.1,.2,.3,.9} w0",
    "checker edge",
    "six near-flat",
];

fn all_points(full: bool) -> Vec<Point> {
    use rayon::prelude::*;
    let jobs: Vec<(String, Lattice, u32)> = lattice_laws()
        .into_iter()
        .flat_map(|(name, lat)| {
            let large = full || LARGE_N_LAWS.contains(&name.as_str());
            let ns: &[u32] = if large {
                &[16, 64, 256, 1024, 4096, 16384, 65536]
            } else {
                &[16, 64, 256, 1024, 4096]
            };
            ns.iter()
                .map(move |&n| (name.clone(), lat.clone(), n))
                .collect::<Vec<_>>()
        })
        .collect();
    let mut pts: Vec<Point> = jobs
        .par_iter()
        .flat_map_iter(|(name, lat, n)| lattice_points(name, lat, *n))
        .collect();
    let jobs: Vec<(&str, Vec<f64>, Vec<f64>, u32)> = non_lattice_laws()
        .into_iter()
        .flat_map(|(name, v, p)| {
            // Four values at N = 512 enumerate ~2·10⁷ count vectors each (30 CPU-s in all):
            // full tier only.
            let ns: &[u32] = if v.len() == 3 {
                &[16, 64, 256, 1024, 4096]
            } else if full {
                &[16, 64, 256, 512]
            } else {
                &[16, 64, 256]
            };
            ns.iter()
                .map(move |&n| (name, v.clone(), p.clone(), n))
                .collect::<Vec<_>>()
        })
        .collect();
    pts.par_extend(
        jobs.par_iter()
            .flat_map_iter(|(name, v, p, n)| non_lattice_points(name, v, p, *n)),
    );
    pts
}

#[test]
fn every_reported_tail_is_at_least_the_exact_one() {
    check_points(&all_points(false));
}

#[test]
#[ignore = "every lattice law at N = 16384 and 65536, four-value laws at 512: ~3 min on 2 cores"]
fn every_reported_tail_is_at_least_the_exact_one_full() {
    check_points(&all_points(true));
}

fn check_points(pts: &[Point]) {
    let laws = lattice_laws().len() + non_lattice_laws().len();
    assert!(laws >= 30, "{laws} laws");
    let bad: Vec<&Point> = pts
        .iter()
        .filter(|p| p.reported < p.exact * (1.0 - SAME))
        .collect();
    assert!(pts.len() > 2000, "{} points", pts.len());
    assert!(
        bad.is_empty(),
        "{} of {} below exact, e.g. {:?}",
        bad.len(),
        pts.len(),
        &bad[..bad.len().min(5)]
    );
    // Exact methods agree with the reference (to their rounding margin and added truncated mass);
    // bounds cost at most a small factor.
    for p in pts {
        match p.method {
            TailMethod::Exact(_) => assert!(p.reported <= p.exact * (1.0 + 1e-6) + 1e-13, "{p:?}"),
            // The cost of the bounds, stated in the table; at N = 16 Berry–Esseen's term is large.
            TailMethod::Bound(_) => assert!(p.n < 64 || p.reported <= 20.0 * p.exact, "{p:?}"),
        }
    }
    print_power(pts);
}

/// The power the bounds cost: ratio reported/exact, and the equivalent shift in normal score,
/// per N over the bound-decided points (printed for `papers/layered-oracle.md`).
fn print_power(pts: &[Point]) {
    use statrs::distribution::{ContinuousCDF, Normal};
    let std = Normal::standard();
    println!("N | points | exact | bound | median ratio | max ratio | max Δz");
    for n in [16, 64, 256, 1024, 4096, 16384, 65536] {
        let at: Vec<&Point> = pts.iter().filter(|p| p.n == n).collect();
        let mut ratios: Vec<f64> = at
            .iter()
            .filter(|p| matches!(p.method, TailMethod::Bound(_)))
            .map(|p| p.reported / p.exact)
            .collect();
        let dz = at
            .iter()
            .filter(|p| matches!(p.method, TailMethod::Bound(_)))
            .map(|p| std.inverse_cdf(1.0 - p.exact) - std.inverse_cdf(1.0 - p.reported.min(0.5)))
            .fold(0.0_f64, f64::max);
        ratios.sort_by(f64::total_cmp);
        let med = ratios.get(ratios.len() / 2).copied().unwrap_or(f64::NAN);
        let max = ratios.last().copied().unwrap_or(f64::NAN);
        println!(
            "{n} | {} | {} | {} | {med:.3} | {max:.3} | {dz:.3}",
            at.len(),
            at.len() - ratios.len(),
            ratios.len()
        );
    }
    for name in ["{0,.25,.5,1} w0", "{.1,.2,.3,.9} w0"] {
        for n in [256, 1024, 65536] {
            for z in [4.0, 5.0, 6.0] {
                if let Some(p) = pts
                    .iter()
                    .filter(|p| p.law == name && p.n == n)
                    .min_by(|a, b| (a.z - z).abs().total_cmp(&(b.z - z).abs()))
                {
                    println!(
                        "{name} N={n} z={:.2}: exact {:.4e} reported {:.4e} ({:.3}×, {})",
                        p.z,
                        p.exact,
                        p.reported,
                        p.reported / p.exact,
                        p.method
                    );
                }
            }
        }
    }
}

#[test]
fn the_old_saddlepoint_fails_the_same_check() {
    // Power twin: Lugannani–Rice in place of the judge's tails on the laws, upper
    // non-strict tails (the only ones it computes).
    let mut worst = f64::INFINITY;
    let mut checked = 0;
    for (name, lat) in lattice_laws()
        .into_iter()
        .filter(|(n, _)| n.starts_with("{0,.25"))
    {
        let law = lat.law();
        for n in [256u32, 1024] {
            for p in lattice_points(&name, &lat, n)
                .iter()
                .filter(|p| !p.lower && !p.strict)
            {
                worst = worst.min(lugannani_rice_upper(&law, n, p.s) / p.exact);
                checked += 1;
            }
        }
    }
    assert!(checked > 40, "{checked}");
    assert!(
        worst < 0.95,
        "Lugannani–Rice never fell 5 % below exact (worst ratio {worst})"
    );
}
