//! Quality measurements of a hash used as a random field over (pixel x, pixel y, frame).
//!
//! Each measurement is a statistical test with a p-value under the null "the outputs are
//! independent uniform variates in [0, 1)":
//! - [`uniformity`]: Pearson χ² of the outputs on `R²` equal bins (`R = 255` by default), through
//!   the crate's 2-D harness (`stats::chi2`): the point `(u, frac(R·u))` is uniform on the unit
//!   square iff `u` is uniform at resolution `R²`.
//! - [`correlation`]: Pearson correlation of `u(k)` and `u(k + lag)` over the key grid;
//!   `z = r·√N` is standard normal under the null.
//! - [`pair_uniformity`]: χ² of the pairs `(u(k), u(k + lag))` on a 63 × 63 grid (catches
//!   non-linear dependence between neighbours that a correlation misses).
//! - [`avalanche`]: flip each of the low 16 bits of each key coordinate and count, for each of the
//!   24 output bits that reach the float, how often it flips over `M` random keys; under the null
//!   each count is Binomial(M, ½), and `Σ (c − M/2)²/(M/4)` is χ² with 48·24 degrees of freedom.
//!
//! Large coordinates: every test takes a key offset added to all three coordinates.

use super::HashKind;
use camsim::sampling::aperture::ConvexPolygon;
use camsim::sampling::rng::keyed_rng;
use camsim::stats::chi2::{Chi2Config, chi2_uniform_2d};
use glam::DVec2;
use rand::Rng;
use rayon::prelude::*;
use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// A field of uniform variates keyed by `(x, y, frame)`: a hash, or a deliberately broken twin.
pub trait UnitField: Sync {
    /// Name in reports.
    fn label(&self) -> String;
    /// The variate at key `k`, in `[0, 1)`.
    fn unit(&self, k: [u32; 3]) -> f32;
}

impl UnitField for HashKind {
    fn label(&self) -> String {
        self.name().to_owned()
    }
    fn unit(&self, k: [u32; 3]) -> f32 {
        HashKind::unit(*self, k)
    }
}

/// The key grid a test runs over: `width × height` pixels of frame `frame`, every coordinate
/// shifted by `offset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct KeyGrid {
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Frame (third coordinate) before the offset.
    pub frame: u32,
    /// Added to x, y and frame (wrapping).
    pub offset: u32,
}

impl KeyGrid {
    /// A `side × side` grid at frame 0 shifted by `offset`.
    #[must_use]
    pub const fn square(side: u32, offset: u32) -> Self {
        Self {
            width: side,
            height: side,
            frame: 0,
            offset,
        }
    }
    fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }
    fn key(&self, i: usize) -> [u32; 3] {
        let x = (i % self.width as usize) as u32;
        let y = (i / self.width as usize) as u32;
        [
            x.wrapping_add(self.offset),
            y.wrapping_add(self.offset),
            self.frame.wrapping_add(self.offset),
        ]
    }
}

/// One test's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestOutcome {
    /// Test name, e.g. `uniformity@0`, `corr(1,0,0)@4096`.
    pub test: String,
    /// χ² or |z|.
    pub statistic: f64,
    /// p-value under the null.
    pub p_value: f64,
    /// Sample count (keys, or key flips for avalanche).
    pub n: usize,
}

/// The square `[−s, s]²`, `s = 1/√2`: polygons are normalised to unit circumradius.
fn harness_square() -> ConvexPolygon {
    ConvexPolygon::new(&[
        DVec2::new(-1.0, -1.0),
        DVec2::new(1.0, -1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(-1.0, 1.0),
    ])
    .expect("a square is a valid convex polygon")
}

/// χ² of points in the unit square `[0, 1)²`, mapped onto [`harness_square`].
fn chi2_p(unit_points: &[DVec2], resolution: usize, label: &str) -> (f64, f64) {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let points: Vec<DVec2> = unit_points
        .iter()
        .map(|p| (*p * 2.0 - DVec2::ONE) * s)
        .collect();
    let cfg = Chi2Config {
        resolution,
        dump_dir: None,
        ..Chi2Config::labelled(label)
    };
    match chi2_uniform_2d(&harness_square(), &points, &cfg) {
        Ok(o) => (o.statistic, o.p_value),
        Err(_) => (f64::INFINITY, 0.0),
    }
}

/// χ² of the outputs on `resolution²` equal bins over `grid` (module docs). `resolution` odd,
/// in [3, 1001]; 255 resolves 16 bits.
#[must_use]
pub fn uniformity(f: &dyn UnitField, grid: KeyGrid, resolution: usize) -> TestOutcome {
    let r = resolution as f64;
    let points: Vec<DVec2> = (0..grid.len())
        .into_par_iter()
        .map(|i| {
            let u = f64::from(f.unit(grid.key(i)));
            let fine = (u * r).fract();
            DVec2::new(u, fine)
        })
        .collect();
    let (statistic, p_value) = chi2_p(&points, resolution, "uniformity");
    TestOutcome {
        test: format!("uniformity@{}", grid.offset),
        statistic,
        p_value,
        n: grid.len(),
    }
}

fn shifted(k: [u32; 3], lag: [u32; 3]) -> [u32; 3] {
    [
        k[0].wrapping_add(lag[0]),
        k[1].wrapping_add(lag[1]),
        k[2].wrapping_add(lag[2]),
    ]
}

/// Keys per chunk of [`correlation`]'s sums.
const SUM_CHUNK: usize = 1 << 14;

/// Pearson correlation of `u(k)` and `u(k + lag)` over `grid`; statistic `|z| = |r|·√N`,
/// two-sided p-value.
#[must_use]
pub fn correlation(f: &dyn UnitField, grid: KeyGrid, lag: [u32; 3]) -> TestOutcome {
    let n = grid.len();
    let add = |p: [f64; 5], q: [f64; 5]| std::array::from_fn(|j| p[j] + q[j]);
    // Fixed chunks summed in order, then the chunk sums in order: rayon's `reduce` associates
    // by work stealing, which changed the last digits of the table from run to run.
    let chunks: Vec<[f64; 5]> = (0..n.div_ceil(SUM_CHUNK))
        .into_par_iter()
        .map(|c| {
            (c * SUM_CHUNK..((c + 1) * SUM_CHUNK).min(n))
                .map(|i| {
                    let k = grid.key(i);
                    let a = f64::from(f.unit(k));
                    let b = f64::from(f.unit(shifted(k, lag)));
                    [a, b, a * a, b * b, a * b]
                })
                .fold([0.0; 5], add)
        })
        .collect();
    let sums = chunks.into_iter().fold([0.0; 5], add);
    let nf = n as f64;
    let (ma, mb) = (sums[0] / nf, sums[1] / nf);
    let va = sums[2] / nf - ma * ma;
    let vb = sums[3] / nf - mb * mb;
    let cov = sums[4] / nf - ma * mb;
    let r = if va > 0.0 && vb > 0.0 {
        cov / (va * vb).sqrt()
    } else {
        1.0
    };
    let z = r * nf.sqrt();
    TestOutcome {
        test: format!("corr({},{},{})@{}", lag[0], lag[1], lag[2], grid.offset),
        statistic: z.abs(),
        p_value: two_sided_normal_p(z),
        n,
    }
}

/// Two-sided p-value of a standard normal statistic.
#[must_use]
pub fn two_sided_normal_p(z: f64) -> f64 {
    let normal = Normal::standard();
    (2.0 * normal.sf(z.abs())).min(1.0)
}

/// χ² of the pairs `(u(k), u(k + lag))` on a 63 × 63 grid over `grid`.
#[must_use]
pub fn pair_uniformity(f: &dyn UnitField, grid: KeyGrid, lag: [u32; 3]) -> TestOutcome {
    let points: Vec<DVec2> = (0..grid.len())
        .into_par_iter()
        .map(|i| {
            let k = grid.key(i);
            DVec2::new(f64::from(f.unit(k)), f64::from(f.unit(shifted(k, lag))))
        })
        .collect();
    let (statistic, p_value) = chi2_p(&points, 63, "pairs");
    TestOutcome {
        test: format!("pairs({},{},{})@{}", lag[0], lag[1], lag[2], grid.offset),
        statistic,
        p_value,
        n: grid.len(),
    }
}

/// Input bits flipped by [`avalanche`]: the low 16 of each coordinate.
pub const AVALANCHE_INPUT_BITS: usize = 48;
/// Output bits observed by [`avalanche`]: the 24 that reach the float.
pub const AVALANCHE_OUTPUT_BITS: usize = 24;

/// The avalanche matrix and its χ² (module docs): `keys` random keys with coordinates below
/// 2¹⁶ (plus `offset`), drawn from `seed`.
#[must_use]
pub fn avalanche(f: &dyn UnitField, keys: usize, offset: u32, seed: u64) -> AvalancheOutcome {
    let bits = |k: [u32; 3]| (f.unit(k) * 16_777_216.0) as u32;
    let counts: Vec<u32> = (0..keys)
        .into_par_iter()
        .map(|i| {
            let mut rng = keyed_rng(seed, &[0xA7A1, i as u64]);
            let k = [0, 1, 2].map(|_| (rng.next_u32() & 0xFFFF).wrapping_add(offset));
            let base = bits(k);
            let mut c = vec![0u32; AVALANCHE_INPUT_BITS * AVALANCHE_OUTPUT_BITS];
            for ib in 0..AVALANCHE_INPUT_BITS {
                let mut kf = k;
                kf[ib / 16] ^= 1 << (ib % 16);
                let diff = base ^ bits(kf);
                for ob in 0..AVALANCHE_OUTPUT_BITS {
                    c[ib * AVALANCHE_OUTPUT_BITS + ob] += (diff >> ob) & 1;
                }
            }
            c
        })
        .reduce(
            || vec![0u32; AVALANCHE_INPUT_BITS * AVALANCHE_OUTPUT_BITS],
            |mut a, b| {
                a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                a
            },
        );
    let m = keys as f64;
    let chi2: f64 = counts
        .iter()
        .map(|&c| (f64::from(c) - m / 2.0).powi(2) / (m / 4.0))
        .sum();
    let dof = counts.len() as f64;
    let p_value = ChiSquared::new(dof).map_or(0.0, |d| d.sf(chi2));
    let worst_bias = counts
        .iter()
        .map(|&c| (f64::from(c) / m - 0.5).abs())
        .fold(0.0, f64::max);
    AvalancheOutcome {
        outcome: TestOutcome {
            test: format!("avalanche@{offset}"),
            statistic: chi2,
            p_value,
            n: keys,
        },
        worst_bias,
        flip_probability: counts.iter().map(|&c| f64::from(c) / m).collect(),
    }
}

/// [`avalanche`]'s result: the test, the worst `|P(flip) − ½|` and the full matrix
/// (row-major, input bit × output bit).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AvalancheOutcome {
    /// The χ² test.
    pub outcome: TestOutcome,
    /// `max |P(flip) − ½|` over the matrix.
    pub worst_bias: f64,
    /// `P(flip)` per (input bit, output bit), row-major.
    pub flip_probability: Vec<f64>,
}

/// How big a battery to run ([`battery`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct BatterySize {
    /// Side of the square key grid (pixels per row and rows).
    pub side: u32,
    /// Keys for the avalanche test.
    pub avalanche_keys: usize,
}

impl BatterySize {
    /// The full study (`camsim validate --suite shader`): 2048² keys, 2¹⁵ avalanche keys.
    pub const FULL: BatterySize = BatterySize {
        side: 2048,
        avalanche_keys: 1 << 15,
    };
    /// The reduced version the unit tests run: 512² keys, 2¹² avalanche keys.
    pub const REDUCED: BatterySize = BatterySize {
        side: 512,
        avalanche_keys: 1 << 12,
    };
}

/// Coordinate offsets of the battery: screen (0), a 4K frame (4096), 16-bit (65536), and 2²⁰
/// (sample indices, hour-long frame counts), where f32 keys have lost their half-pixel.
pub const OFFSETS: [u32; 4] = [0, 4096, 1 << 16, 1 << 20];

/// Neighbour lags of the battery: right, down, diagonal, next frame.
pub const LAGS: [[u32; 3]; 4] = [[1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 1]];

/// Every test of the table on one field: uniformity and the four correlations at each offset,
/// pair uniformity for the right and next-frame neighbours at offset 0, avalanche at offsets 0
/// and 2²⁰.
#[must_use]
pub fn battery(f: &dyn UnitField, size: BatterySize, seed: u64) -> Vec<TestOutcome> {
    let mut out = Vec::new();
    for offset in OFFSETS {
        let grid = KeyGrid::square(size.side, offset);
        out.push(uniformity(f, grid, 255));
        for lag in LAGS {
            out.push(correlation(f, grid, lag));
        }
    }
    let grid = KeyGrid::square(size.side, 0);
    out.push(pair_uniformity(f, grid, [1, 0, 0]));
    out.push(pair_uniformity(f, grid, [0, 0, 1]));
    for offset in [0, 1 << 20] {
        out.push(avalanche(f, size.avalanche_keys, offset, seed).outcome);
    }
    out
}

/// Number of tests [`battery`] runs per field.
pub const BATTERY_TESTS: usize = OFFSETS.len() * (1 + LAGS.len()) + 2 + 2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_grid_walks_rows_then_columns() {
        let g = KeyGrid {
            width: 3,
            height: 2,
            frame: 5,
            offset: 10,
        };
        assert_eq!(g.len(), 6);
        assert_eq!(g.key(0), [10, 10, 15]);
        assert_eq!(g.key(4), [11, 11, 15]);
    }

    #[test]
    fn correlation_is_bitwise_the_same_whatever_the_threads() {
        // The reduced battery's grid (16 chunks) and the row whose digits moved: before the
        // chunked sums, rayon's reduce made sin-fast's corr(1,0,0)@4096 130.13651157971233 in
        // one run and …216 in the next (found by the hash-table kill test, which compares an
        // interrupted run's files with an uninterrupted one's).
        let grid = KeyGrid::square(512, 4096);
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| correlation(&HashKind::SinFast, grid, [1, 0, 0]).statistic)
        };
        let one = run(1);
        for threads in [2, 2, 2, 3, 4, 4, 8] {
            assert_eq!(run(threads).to_bits(), one.to_bits(), "{threads} threads");
        }
    }

    #[test]
    fn battery_counts_its_tests() {
        struct Flat;
        impl UnitField for Flat {
            fn label(&self) -> String {
                "flat".into()
            }
            fn unit(&self, _: [u32; 3]) -> f32 {
                0.5
            }
        }
        let size = BatterySize {
            side: 16,
            avalanche_keys: 16,
        };
        let out = battery(&Flat, size, 1);
        assert_eq!(out.len(), BATTERY_TESTS);
        // A constant field fails uniformity, and has no flips at all.
        assert!(out[0].p_value < 1e-10);
        assert!(
            out.iter()
                .any(|t| t.test.starts_with("avalanche") && t.p_value < 1e-10)
        );
    }
}
