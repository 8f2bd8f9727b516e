//! Point-set quality measures (Lagae & Dutré 2008): spacing, relative radius, coverage (the
//! largest empty circle centred in the domain) and the radially averaged power spectrum.

use super::Domain;
use glam::DVec2;
use serde::Serialize;

/// Spacing of a hexagonal lattice with `n` points in area `area`: `d_max = √(2A/(√3·n))`.
#[must_use]
pub fn hexagonal_spacing(area: f64, n: usize) -> f64 {
    (2.0 * area / (3f64.sqrt() * n as f64)).sqrt()
}

/// Minimum pairwise distance (`∞` for fewer than 2 points). Sort-and-sweep, O(n log n) typical.
#[must_use]
pub fn min_distance(points: &[DVec2]) -> f64 {
    let mut sorted: Vec<DVec2> = points.to_vec();
    sorted.sort_by(|a, b| a.x.total_cmp(&b.x));
    let mut best = f64::INFINITY;
    for i in 0..sorted.len() {
        for j in i + 1..sorted.len() {
            if sorted[j].x - sorted[i].x >= best {
                break;
            }
            best = best.min(sorted[i].distance(sorted[j]));
        }
    }
    best
}

/// `ρ = d_min/d_max` with `d_max` the hexagonal spacing for the domain's area.
#[must_use]
pub fn relative_radius(points: &[DVec2], domain: Domain) -> f64 {
    min_distance(points) / hexagonal_spacing(domain.area(), points.len())
}

/// The quality measures of one point set (`camsim poisson` prints them for every set).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoissonMetrics {
    /// Number of points.
    pub n: usize,
    /// Minimum pairwise distance `d_min`, domain units (∞ for fewer than 2 points).
    pub min_distance: f64,
    /// Hexagonal-lattice spacing `√(2A/(√3·N))` for the domain's area `A`, domain units.
    pub hexagonal_spacing: f64,
    /// Relative radius `ρ = d_min / hexagonal_spacing`.
    pub relative_radius: f64,
    /// Largest empty circle centred in the domain, lower bound from a probe lattice, domain units…
    pub coverage_radius: f64,
    /// …and its upper bound.
    pub coverage_radius_upper: f64,
    /// Points outside the unit disk.
    pub outside_unit_disk: usize,
    /// Points outside the square `[−1, 1]²`.
    pub outside_square: usize,
    /// Largest distance of a point from the origin, domain units.
    pub max_radius: f64,
}

impl PoissonMetrics {
    /// Measure `points` in `domain`; coverage uses a probe lattice of spacing `d_min/16`, clamped
    /// to `[1e-3, 1/64]`.
    #[must_use]
    pub fn measure(points: &[DVec2], domain: Domain) -> Self {
        let d_min = min_distance(points);
        let spacing = if d_min.is_finite() {
            d_min / 16.0
        } else {
            1.0 / 64.0
        };
        let cov = coverage(points, domain, spacing.clamp(1e-3, 1.0 / 64.0));
        let outside = |d: Domain| points.iter().filter(|p| !d.contains(**p)).count();
        Self {
            n: points.len(),
            min_distance: d_min,
            hexagonal_spacing: hexagonal_spacing(domain.area(), points.len()),
            relative_radius: relative_radius(points, domain),
            coverage_radius: cov.measured_radius,
            coverage_radius_upper: cov.upper_bound,
            outside_unit_disk: outside(Domain::Disk),
            outside_square: outside(Domain::Square),
            max_radius: points.iter().map(|p| p.length()).fold(0.0, f64::max),
        }
    }
}

/// Coverage of a domain by a point set, measured on a probe lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct CoverageReport {
    /// Largest distance from a probe to its nearest sample: a lower bound on the radius of the
    /// largest empty circle centred in the domain.
    pub(crate) measured_radius: f64,
    /// `measured_radius + probe_spacing/√2`: an upper bound on that radius.
    pub(crate) upper_bound: f64,
    /// Where the measured maximum occurs.
    pub(crate) worst_probe: [f64; 2],
    /// Probe lattice spacing.
    pub(crate) probe_spacing: f64,
}

/// Largest empty circle centred in the domain, bracketed with a probe lattice of spacing
/// `probe_spacing` (cell centres covering `[−1, 1]²`, projected onto the domain, so every domain
/// point is within `probe_spacing/√2` of a probe).
#[must_use]
pub(crate) fn coverage(points: &[DVec2], domain: Domain, probe_spacing: f64) -> CoverageReport {
    let index = NearestIndex::new(points);
    let n = (2.0 / probe_spacing).ceil() as usize;
    let mut worst = (0.0, DVec2::ZERO);
    for iy in 0..n {
        for ix in 0..n {
            let c = DVec2::new(
                -1.0 + (ix as f64 + 0.5) * probe_spacing,
                -1.0 + (iy as f64 + 0.5) * probe_spacing,
            );
            let p = domain.project(c);
            let d = index.nearest_distance(p);
            if d > worst.0 {
                worst = (d, p);
            }
        }
    }
    CoverageReport {
        measured_radius: worst.0,
        upper_bound: worst.0 + probe_spacing / std::f64::consts::SQRT_2,
        worst_probe: [worst.1.x, worst.1.y],
        probe_spacing,
    }
}

/// Whether the largest empty circle centred in the domain is within a bound, as far as the probe
/// lattice can prove it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "decision", rename_all = "snake_case")]
pub enum CoverageDecision {
    /// Proven: the upper bound on the largest empty radius is ≤ the bound.
    Within {
        /// The bracket `[lower, upper]` at the finest lattice used.
        lower: f64,
        /// Upper bound on the largest empty radius.
        upper: f64,
    },
    /// Proven: an empty circle of radius `lower` > bound exists.
    Exceeds {
        /// A measured empty radius larger than the bound.
        lower: f64,
        /// Upper bound on the largest empty radius.
        upper: f64,
    },
    /// The bound lies inside the bracket even at the finest lattice tried.
    Undecided {
        /// Lower bound on the largest empty radius.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
}

/// Decide whether the largest empty circle centred in `domain` has radius ≤ `bound`.
///
/// `coverage` brackets that radius by `[measured_radius, upper_bound]`: a pass needs the upper
/// bound ≤ `bound` (the lower bound alone proves nothing), a failure needs the lower bound >
/// `bound`. While the bound lies in the bracket, the probe spacing is halved, from
/// `probe_spacing` down to at most `min_probe_spacing`.
#[must_use]
pub fn decide_coverage(
    points: &[DVec2],
    domain: Domain,
    bound: f64,
    probe_spacing: f64,
    min_probe_spacing: f64,
) -> CoverageDecision {
    let mut spacing = probe_spacing;
    loop {
        let c = coverage(points, domain, spacing);
        let (lower, upper) = (c.measured_radius, c.upper_bound);
        if upper <= bound {
            return CoverageDecision::Within { lower, upper };
        }
        if lower > bound {
            return CoverageDecision::Exceeds { lower, upper };
        }
        if spacing / 2.0 < min_probe_spacing {
            return CoverageDecision::Undecided { lower, upper };
        }
        spacing /= 2.0;
    }
}

/// Bucket grid over `[−1, 1]²` for nearest-sample queries.
struct NearestIndex<'a> {
    points: &'a [DVec2],
    cell: f64,
    dim: usize,
    buckets: Vec<Vec<u32>>,
}

impl<'a> NearestIndex<'a> {
    fn new(points: &'a [DVec2]) -> Self {
        let dim = ((points.len() as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let cell = 2.0 / dim as f64;
        let mut buckets = vec![Vec::new(); dim * dim];
        for (i, p) in points.iter().enumerate() {
            let (x, y) = Self::cell_of(*p, cell, dim);
            buckets[y * dim + x].push(i as u32);
        }
        NearestIndex {
            points,
            cell,
            dim,
            buckets,
        }
    }
    fn cell_of(p: DVec2, cell: f64, dim: usize) -> (usize, usize) {
        let f = |v: f64| (((v + 1.0) / cell).max(0.0) as usize).min(dim - 1);
        (f(p.x), f(p.y))
    }
    /// Exact nearest distance: rings of cells until the ring is farther than the best hit.
    fn nearest_distance(&self, p: DVec2) -> f64 {
        if self.points.is_empty() {
            return f64::INFINITY;
        }
        let (cx, cy) = Self::cell_of(p, self.cell, self.dim);
        let mut best = f64::INFINITY;
        for ring in 0..=self.dim {
            // Any point in ring k is at least (k − 1)·cell away.
            if ring >= 1 && (ring as f64 - 1.0) * self.cell > best {
                break;
            }
            let (x0, x1) = (cx as isize - ring as isize, cx as isize + ring as isize);
            let (y0, y1) = (cy as isize - ring as isize, cy as isize + ring as isize);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let on_ring = x == x0 || x == x1 || y == y0 || y == y1;
                    if !on_ring
                        || x < 0
                        || y < 0
                        || x >= self.dim as isize
                        || y >= self.dim as isize
                    {
                        continue;
                    }
                    for &i in &self.buckets[y as usize * self.dim + x as usize] {
                        best = best.min(self.points[i as usize].distance(p));
                    }
                }
            }
        }
        best
    }
}

/// One radial bin of a power spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpectrumBin {
    /// Bin centre, cycles per unit length.
    pub frequency: f64,
    /// Mean power in the bin (1 for white noise in the square domain).
    pub power: f64,
}

/// Radially averaged power spectrum over several realisations.
///
/// Frequencies are `f = k/2` for integer vectors `k ∈ [−K, K]²`, `k ≠ 0` (the square's period
/// is 2), binned by `round(|k|)`, `K = max_index`. Power `P(f) = |Σ_j e^{−2πi f·x_j} − N·φ(f)|²/N`,
/// where `φ` is the characteristic function of the uniform density on the domain: 0 at these
/// frequencies for the square (so iid uniform points have `E[P] = 1` exactly), and
/// `2J₁(2π|f|)/(2π|f|)` for the disk (its window leakage removed; iid points have
/// `E[P] = 1 − φ²`).
#[must_use]
pub fn radial_power_spectrum(
    sets: &[Vec<DVec2>],
    domain: Domain,
    max_index: usize,
) -> Vec<SpectrumBin> {
    let k_max = max_index as isize;
    let mut sum = vec![0.0; max_index + 1];
    let mut count = vec![0usize; max_index + 1];
    // The window depends on |k|² only, and the disk's costs a quadrature: evaluate it once per
    // distinct |k|², not per frequency vector and set.
    let mut window = std::collections::HashMap::new();
    for set in sets {
        let n = set.len() as f64;
        for ky in -k_max..=k_max {
            for kx in -k_max..=k_max {
                let k = ((kx * kx + ky * ky) as f64).sqrt();
                let bin = k.round() as usize;
                if (kx == 0 && ky == 0) || bin > max_index {
                    continue;
                }
                let f = DVec2::new(kx as f64, ky as f64) * 0.5;
                let (mut re, mut im) = (0.0, 0.0);
                for p in set {
                    let phase = -std::f64::consts::TAU * f.dot(*p);
                    re += phase.cos();
                    im += phase.sin();
                }
                let w = *window
                    .entry(kx * kx + ky * ky)
                    .or_insert_with(|| window_transform(domain, f.length()));
                re -= n * w;
                sum[bin] += (re * re + im * im) / n;
                count[bin] += 1;
            }
        }
    }
    (1..=max_index)
        .filter(|&b| count[b] > 0)
        .map(|b| SpectrumBin {
            frequency: b as f64 * 0.5,
            power: sum[b] / count[b] as f64,
        })
        .collect()
}

/// Characteristic function of the uniform density on the domain at radial frequency `f` (real,
/// since both domains are centrally symmetric); 0 for the square at the spectrum's frequencies.
fn window_transform(domain: Domain, f: f64) -> f64 {
    match domain {
        Domain::Square => 0.0,
        Domain::Disk => {
            let x = std::f64::consts::TAU * f;
            2.0 * bessel_j1(x) / x
        }
    }
}

/// `J₁(x) = (1/π)∫_0^π cos(τ − x·sin τ) dτ` by adaptive Gauss–Kronrod (deterministic,
/// |err| < 1e-10, far below the spectrum estimator's own noise).
fn bessel_j1(x: f64) -> f64 {
    use camsim::stats::quadrature::{Tolerance, integrate};
    let pi = std::f64::consts::PI;
    let tol = Tolerance::absolute(1e-10);
    integrate(|t| [(t - x * t.sin()).cos()], 0.0, pi, &[], tol).value[0] / pi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hexagonal_lattice_has_rho_near_one() {
        // A hexagonal patch with spacing 0.1, clipped to the square: ρ ≈ 1 up to boundary effects.
        let d = 0.1;
        let mut pts = Vec::new();
        for j in 0..24 {
            for i in 0..21 {
                let x = -1.0 + i as f64 * d + if j % 2 == 1 { 0.5 * d } else { 0.0 };
                let y = -1.0 + j as f64 * d * 3f64.sqrt() / 2.0;
                if x <= 1.0 && y <= 1.0 {
                    pts.push(DVec2::new(x, y));
                }
            }
        }
        assert!((min_distance(&pts) - d).abs() < 1e-12);
        let rho = relative_radius(&pts, Domain::Square);
        assert!((0.9..1.1).contains(&rho), "rho = {rho}");
    }

    #[test]
    fn bessel_and_coverage_basics() {
        assert!((bessel_j1(1.0) - 0.440_050_585_744_933_5).abs() < 1e-12);
        let c = coverage(&[DVec2::ZERO], Domain::Disk, 0.01);
        assert!(c.measured_radius <= 1.0 && c.upper_bound >= 1.0);
    }

    #[test]
    fn coverage_decisions_need_the_right_bound() {
        // One point at the centre of the unit disk: the largest empty circle has radius exactly 1.
        let one = [DVec2::ZERO];
        let d = |bound| decide_coverage(&one, Domain::Disk, bound, 0.1, 0.001);
        assert!(
            matches!(d(1.05), CoverageDecision::Within { .. }),
            "{:?}",
            d(1.05)
        );
        assert!(
            matches!(d(0.95), CoverageDecision::Exceeds { .. }),
            "{:?}",
            d(0.95)
        );
        // Exactly on the bound no lattice can prove either side.
        assert!(
            matches!(d(1.0), CoverageDecision::Undecided { .. }),
            "{:?}",
            d(1.0)
        );
        // The lower bound alone would "pass" a bound it does not prove: at spacing 0.1 the
        // measured radius is below 1.0 + 0.03 but the upper bound is above it.
        let c = coverage(&one, Domain::Disk, 0.1);
        assert!(c.measured_radius <= 1.03 && c.upper_bound > 1.03);
        assert!(matches!(
            decide_coverage(&one, Domain::Disk, 1.03, 0.1, 0.1),
            CoverageDecision::Undecided { .. }
        ));
    }
}
