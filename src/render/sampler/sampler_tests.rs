//! Quality of the pixel samplers (`render::sampler`), through the API the renderer uses:
//! strata filled once, values in [0, 1), the 4-lane transpose, Sobol's (t, m, 2)-net projections
//! and time strata, decorrelation between dimensions and pixels, and the error slope on a
//! defocused edge against an exact 4-D volume. Each statistical check has a power twin.

#![allow(clippy::needless_range_loop)] // lane-by-lane comparisons read clearer with an index

use super::PixelSampler;
use super::sobol::SOBOL_BLOCK;
use crate::scene::SamplerKind;

/// Occupancy of the 4 × 4 grid by the first 16 film and lens points of one pixel.
fn grid_counts(kind: SamplerKind) -> [[u32; 16]; 2] {
    let s = PixelSampler::new(kind, 3, 5, 7, 64, 16);
    let mut count = [[0u32; 16]; 2];
    for i in 0..16 {
        let (f, l) = s.film_lens(i);
        for (c, p) in count.iter_mut().zip([f, l]) {
            assert!((0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y));
            c[(p.y * 4.0) as usize * 4 + (p.x * 4.0) as usize] += 1;
        }
    }
    count
}

#[test]
fn stratified_pairs_fill_every_stratum_once() {
    assert_eq!(grid_counts(SamplerKind::Stratified), [[1; 16]; 2]);
    // Power twin: 16 independent points leave some cell empty (P(all 16 filled) = 16!/16^16).
    assert_ne!(grid_counts(SamplerKind::Independent), [[1; 16]; 2]);
}

#[test]
fn values_stay_in_unit_interval() {
    for kind in [
        SamplerKind::Independent,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ] {
        let s = PixelSampler::new(kind, 0, 1, 2, 8, 9);
        for i in (0..64).chain(SOBOL_BLOCK - 2..SOBOL_BLOCK + 2) {
            let (f, l) = s.film_lens(i);
            let t = s.time(i);
            let q = s.light(i, 0);
            for v in [f.x, f.y, l.x, l.y, t, q.x, q.y] {
                assert!((0.0..1.0).contains(&v), "{kind:?} sample {i}: {v}");
            }
        }
    }
}

#[test]
fn film_lens4_is_the_transpose_of_film_lens() {
    for kind in [
        SamplerKind::Independent,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ] {
        let s = PixelSampler::new(kind, 9, 3, 4, 16, 64);
        for first in (0..64)
            .step_by(4)
            .chain([SOBOL_BLOCK - 4, SOBOL_BLOCK - 2, 70_000])
        {
            let rows = s.film_lens4(first);
            for k in 0..4 {
                let (f, l) = s.film_lens(first + k as u32);
                let lane = [rows[0][k], rows[1][k], rows[2][k], rows[3][k]].map(f32::to_bits);
                let one = [f.x, f.y, l.x, l.y].map(f32::to_bits);
                assert_eq!(lane, one, "{kind:?} first {first} lane {k}");
            }
        }
    }
}

/// Occupancy of `cells` equal cells by the first `n` points of `coord` (a cell index).
fn occupancy(n: u32, cells: usize, coord: impl Fn(u32) -> usize) -> Vec<u32> {
    let mut count = vec![0u32; cells];
    (0..n).for_each(|i| count[coord(i)] += 1);
    count
}

/// Whether `pts` (2^m points) projected on dimensions `(a, b)` is a (t, m, 2)-net in base 2:
/// every elementary box `2^-i × 2^-(m-t-i)` holds exactly 2^t points.
fn is_net(pts: &[[f32; 4]], a: usize, b: usize, m: u32, t: u32) -> bool {
    let k = m - t;
    (0..=k).all(|ea| {
        let eb = k - ea;
        let c = occupancy(pts.len() as u32, 1 << k, |i| {
            let p = pts[i as usize];
            let x = (p[a] * (1u32 << ea) as f32) as usize;
            let y = (p[b] * (1u32 << eb) as f32) as usize;
            (x << eb) | y
        });
        c.iter().all(|&n| n == 1 << t)
    })
}

#[test]
fn sobol_film_lens_projections_are_nets_and_time_is_stratified() {
    // 2^m samples of one pixel. Every 1-D projection: one point per 2^-m stratum. 2-D
    // projections of Sobol dimensions 0–3 (Joe–Kuo numbers) are (t, m, 2)-nets with the
    // t-values below (measured for m = 4, 6, 8, 10 and pinned here): film (0, 1) always
    // t = 0; film × lens and lens × lens t ≤ 2. Time: one point per 2^-m stratum.
    const T: [(u32, [u32; 6]); 4] = [
        (4, [0, 0, 2, 1, 1, 0]),
        (6, [0, 1, 1, 1, 0, 1]),
        (8, [0, 1, 1, 1, 2, 1]),
        (10, [0, 1, 2, 1, 1, 1]),
    ];
    for (m, t_of_pair) in T {
        let n = 1u32 << m;
        for pixel in 0..4 {
            let s = PixelSampler::new(SamplerKind::Sobol, 42, pixel, 1, 8, n);
            let pts: Vec<[f32; 4]> = (0..n)
                .map(|i| {
                    let (f, l) = s.film_lens(i);
                    [f.x, f.y, l.x, l.y]
                })
                .collect();
            for d in 0..4 {
                let c = occupancy(n, n as usize, |i| (pts[i as usize][d] * n as f32) as usize);
                assert_eq!(c, vec![1; n as usize], "m {m} dimension {d}");
            }
            let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
            for ((a, b), t) in pairs.into_iter().zip(t_of_pair) {
                assert!(
                    is_net(&pts, a, b, m, t),
                    "m {m} projection ({a}, {b}) t {t}"
                );
            }
            let c = occupancy(n, n as usize, |i| (s.time(i) * n as f32) as usize);
            assert_eq!(c, vec![1; n as usize], "m {m} time");
        }
    }
    // Power twin: independent points are not a (0, 8, 2)-net.
    let s = PixelSampler::new(SamplerKind::Independent, 42, 0, 1, 8, 256);
    let pts: Vec<[f32; 4]> = (0..256)
        .map(|i| {
            let (f, l) = s.film_lens(i);
            [f.x, f.y, l.x, l.y]
        })
        .collect();
    assert!(!is_net(&pts, 0, 1, 8, 0));
}

/// |Pearson correlation| of two sample streams over `n` samples × 64 pixels, in units of
/// its null standard deviation 1/√N.
fn correlation_z(
    kind: SamplerKind,
    n: u32,
    pick: impl Fn(&PixelSampler, u32) -> (f32, f32),
) -> f64 {
    let (mut sx, mut sy, mut sxx, mut syy, mut sxy, mut m) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for pixel in 0..64 {
        let s = PixelSampler::new(kind, 5, pixel % 8, pixel / 8, 8, n);
        for i in 0..n {
            let (x, y) = pick(&s, i);
            let (x, y) = (f64::from(x), f64::from(y));
            sx += x;
            sy += y;
            sxx += x * x;
            syy += y * y;
            sxy += x * y;
            m += 1.0;
        }
    }
    let cov = sxy / m - sx / m * sy / m;
    let r = cov / ((sxx / m - (sx / m).powi(2)) * (syy / m - (sy / m).powi(2))).sqrt();
    r.abs() * m.sqrt()
}

#[test]
fn sobol_dimensions_and_neighbour_pixels_are_decorrelated() {
    // z < 5: two-sided p < 6e-7 per pair under independence (N = 64 × 1024).
    let n = 1024;
    type Pick = fn(&PixelSampler, u32) -> (f32, f32);
    let pairs: [(&str, Pick); 6] = [
        ("film x / lens u", |s, i| {
            (s.film_lens(i).0.x, s.film_lens(i).1.x)
        }),
        ("film y / lens v", |s, i| {
            (s.film_lens(i).0.y, s.film_lens(i).1.y)
        }),
        ("film x / time", |s, i| (s.film_lens(i).0.x, s.time(i))),
        ("lens u / time", |s, i| (s.film_lens(i).1.x, s.time(i))),
        ("time / light u", |s, i| (s.time(i), s.light(i, 0).x)),
        ("lens u / light u", |s, i| {
            (s.film_lens(i).1.x, s.light(i, 0).x)
        }),
    ];
    for (name, pick) in pairs {
        let z = correlation_z(SamplerKind::Sobol, n, pick);
        assert!(z < 5.0, "{name}: z = {z}");
    }
    // Neighbouring pixels: the same sample index must not give correlated lens points.
    let z = correlation_z(SamplerKind::Sobol, n, |s, i| {
        let right = PixelSampler::new(SamplerKind::Sobol, 5, 100, 100, 8, 1024);
        (s.film_lens(i).1.x, right.film_lens(i).1.x)
    });
    assert!(z < 5.0, "neighbour pixels: z = {z}");
}

#[test]
fn decorrelation_check_rejects_a_correlated_stream() {
    // Power twin: time taken from the lens stream, as a sampler that reused a scramble would.
    let z = correlation_z(SamplerKind::Sobol, 1024, |s, i| {
        (
            s.film_lens(i).1.x,
            s.film_lens(i).1.x * 0.9 + s.time(i) * 0.1,
        )
    });
    assert!(z > 5.0, "z = {z}");
}

/// P(a · U > c) for U uniform on [0, 1)^4: the sum of scaled uniforms' CDF by
/// inclusion–exclusion, `F(s) = Σ_J (−1)^|J| (s − Σ_J b)₊ⁿ / (n! Π b)`, after flipping the
/// negative coefficients (`aU = |a|(1 − U) + a`).
fn half_space_volume(a: [f64; 4], c: f64) -> f64 {
    let b = a.map(f64::abs);
    let s = c - a.iter().map(|&x| x.min(0.0)).sum::<f64>();
    let mut cdf = 0.0;
    for j in 0u32..16 {
        let shift: f64 = (0..4).filter(|k| j >> k & 1 == 1).map(|k| b[k]).sum();
        let sign = if j.count_ones() % 2 == 0 { 1.0 } else { -1.0 };
        cdf += sign * (s - shift).max(0.0).powi(4);
    }
    1.0 - cdf / (24.0 * b.iter().product::<f64>())
}

/// RMSE over 256 pixels of the estimated volume of a 4-D half-space over (film, lens): a
/// defocused edge, the integrand of a blurred straight edge seen through a square lens.
fn edge_rmse(kind: SamplerKind, spp: u32) -> f64 {
    let a = [1.0, 0.3, 2.0, -0.7];
    let c = 1.4;
    let exact = half_space_volume(a, c);
    let mse: f64 = (0..256)
        .map(|p| {
            let s = PixelSampler::new(kind, 11, p % 16, p / 16, 16, spp);
            let hits = (0..spp)
                .filter(|&i| {
                    let (f, l) = s.film_lens(i);
                    let u = [f.x, f.y, l.x, l.y].map(f64::from);
                    (0..4).map(|k| a[k] * u[k]).sum::<f64>() > c
                })
                .count();
            (hits as f64 / f64::from(spp) - exact).powi(2)
        })
        .sum::<f64>()
        / 256.0;
    mse.sqrt()
}

/// Least-squares slope of log RMSE against log spp.
fn error_slope(kind: SamplerKind) -> (f64, f64) {
    let ladder = [16u32, 64, 256, 1024];
    let pts: Vec<(f64, f64)> = ladder
        .iter()
        .map(|&n| (f64::from(n).ln(), edge_rmse(kind, n).ln()))
        .collect();
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / 4.0,
        pts.iter().map(|p| p.1).sum::<f64>() / 4.0,
    );
    let num: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    (num / den, pts[3].1.exp())
}

#[test]
fn half_space_volume_is_exact() {
    // Symmetry, the corner simplices (volume s⁴/(4! Π b)) and the empty/full cases.
    let close = |a: [f64; 4], c: f64, want: f64| {
        let got = half_space_volume(a, c);
        assert!((got - want).abs() < 1e-12, "{a:?} {c}: {got} vs {want}");
    };
    close([1.0; 4], 2.0, 0.5);
    close([1.0; 4], 3.0, 1.0 / 24.0);
    close([1.0; 4], 1.0, 1.0 - 1.0 / 24.0);
    close([1.0, -1.0, 1.0, -1.0], 0.0, 0.5);
    close([2.0, 1.0, 1.0, 1.0], 4.5, 0.5f64.powi(4) / 48.0);
    close([1.0; 4], 4.0, 0.0);
    close([1.0; 4], 0.0, 1.0);
}

#[test]
fn sobol_error_on_a_defocused_edge_falls_faster_than_independent() {
    // Discontinuous 4-D integrand: randomised QMC gives RMSE ~ N^(−1/2 − 1/(2·4)) = N^−0.625,
    // independent sampling N^−0.5. Each RMSE is over 256 pixels (≈ 4.4 % relative noise,
    // slope noise ≈ 0.015): the −0.56 threshold sits ~4σ from either law.
    let (sobol, sobol_rmse) = error_slope(SamplerKind::Sobol);
    let (indep, indep_rmse) = error_slope(SamplerKind::Independent);
    assert!(sobol < -0.56, "Sobol slope {sobol}");
    // Power twin: the same harness on the independent sampler does not pass.
    assert!(indep > -0.56, "independent slope {indep}");
    assert!(
        sobol_rmse < 0.5 * indep_rmse,
        "{sobol_rmse} vs {indep_rmse} at 1024 spp"
    );
}
