//! Bridson's (2007) fast Poisson-disk sampling, grid-accelerated and O(n), for the square
//! `[−1, 1]²` and the unit disk, followed by a deterministic gap-filling pass that makes the
//! coverage guarantee provable.
//!
//! Algorithm (Bridson 2007, "Fast Poisson disk sampling in arbitrary dimensions"):
//! 1. background grid with cell size `r/√2`, so each cell holds at most one sample;
//! 2. one initial sample, uniform in the domain; it becomes active;
//! 3. while the active list is non-empty: pick a random active sample `x`; draw up to `k = 30`
//!    candidates uniformly (by area) in the annulus `r ≤ |y − x| ≤ 2r`; accept the first that is
//!    in the domain and at distance ≥ r from every sample (checked in the 5×5 neighbouring cells),
//!    making it active; if none is accepted, retire `x`.
//!
//! Bridson's termination (k failed candidates) is probabilistic: it does not prove that no gap
//! remains. So a gap-filling pass follows: probes at the centres of a lattice of spacing
//! `h = r/√2` covering `[−1, 1]²`, projected onto the domain, are visited in a fixed order and
//! each probe at distance ≥ r from every sample is inserted. Afterwards every probe is within
//! `r` of a sample, and every domain point is within `h/√2 = r/2` of a probe (projection onto a
//! convex domain is non-expansive), so **every point of the domain is within `1.5·r` of a
//! sample**. That is the guarantee the tests check; spacing ≥ r and containment hold by
//! construction.

use super::Domain;
use camsim::sampling::rng::{CamsimRng, keyed_rng, u64_to_unit_f64};
use glam::DVec2;
use rand::Rng;
use serde::Serialize;
use thiserror::Error;

/// Candidates per active sample (Bridson's `k`).
pub(crate) const BRIDSON_K: u32 = 30;

/// Why a Poisson-disk set could not be generated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PoissonError {
    /// The radius is NaN, infinite, ≤ 0 or so small the grid would not fit in memory.
    #[error("radius must be finite and in [{min}, {max}], got {radius}")]
    BadRadius {
        /// The radius given, in domain units.
        radius: f64,
        /// The smallest radius allowed, in domain units.
        min: f64,
        /// The largest radius allowed, in domain units.
        max: f64,
    },
    /// The requested count is 0 or too large.
    #[error("count must be in [1, {max}], got {n}")]
    BadCount {
        /// The count requested.
        n: usize,
        /// The largest count allowed.
        max: usize,
    },
    /// The radius search did not hit the requested count exactly.
    #[error("no radius gave exactly {n} points (closest: {closest})")]
    CountNotReached {
        /// The count requested.
        n: usize,
        /// The count of the closest set the search found.
        closest: usize,
    },
}

/// A generated set: its domain, Bridson radius `r` and points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoissonSet {
    /// Domain the points lie in.
    pub domain: Domain,
    /// Bridson radius `r` (length unit of the domain): every pair is at distance ≥ r.
    pub radius: f64,
    /// The points.
    pub points: Vec<DVec2>,
    /// How many of them the gap-filling pass inserted.
    pub filled: usize,
}

/// Smallest accepted radius (bounds the grid at ~ (2√2/1e-3)² ≈ 8·10⁶ cells).
pub const MIN_RADIUS: f64 = 1e-3;
/// Largest accepted radius (larger than any distance in either domain: one point).
pub const MAX_RADIUS: f64 = 4.0;
/// Largest accepted `--n`.
pub const MAX_COUNT: usize = 1_000_000;

struct Grid {
    cell: f64,
    dim: usize,
    slots: Vec<u32>,
    /// Points whose cell was taken (only possible through rounding at a cell edge).
    overflow: Vec<u32>,
    points: Vec<DVec2>,
    r2: f64,
}

const EMPTY: u32 = u32::MAX;

impl Grid {
    fn new(radius: f64) -> Self {
        let cell = radius / std::f64::consts::SQRT_2;
        let dim = ((2.0 / cell).ceil() as usize).max(1);
        Grid {
            cell,
            dim,
            slots: vec![EMPTY; dim * dim],
            overflow: Vec::new(),
            points: Vec::new(),
            r2: radius * radius,
        }
    }
    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let ix = (((p.x + 1.0) / self.cell) as usize).min(self.dim - 1);
        let iy = (((p.y + 1.0) / self.cell) as usize).min(self.dim - 1);
        (ix, iy)
    }
    fn is_far(&self, p: DVec2) -> bool {
        let (ix, iy) = self.cell_of(p);
        let (x0, x1) = (ix.saturating_sub(2), (ix + 2).min(self.dim - 1));
        let (y0, y1) = (iy.saturating_sub(2), (iy + 2).min(self.dim - 1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let s = self.slots[y * self.dim + x];
                if s != EMPTY && self.points[s as usize].distance_squared(p) < self.r2 {
                    return false;
                }
            }
        }
        self.overflow
            .iter()
            .all(|&s| self.points[s as usize].distance_squared(p) >= self.r2)
    }
    fn insert(&mut self, p: DVec2) -> usize {
        let (ix, iy) = self.cell_of(p);
        let idx = self.points.len();
        let slot = &mut self.slots[iy * self.dim + ix];
        if *slot == EMPTY {
            *slot = idx as u32;
        } else {
            self.overflow.push(idx as u32);
        }
        self.points.push(p);
        idx
    }
}

fn unit(rng: &mut CamsimRng) -> f64 {
    u64_to_unit_f64(rng.next_u64())
}

fn uniform_in(domain: Domain, rng: &mut CamsimRng) -> DVec2 {
    loop {
        let p = DVec2::new(2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0);
        if domain.contains(p) {
            return p;
        }
    }
}

/// A Poisson-disk set with radius `radius` in `domain`, reproducible from `seed`
/// (`keyed_rng(seed, [domain, radius bits])`).
pub fn bridson(domain: Domain, radius: f64, seed: u64) -> Result<PoissonSet, PoissonError> {
    if !(radius.is_finite() && (MIN_RADIUS..=MAX_RADIUS).contains(&radius)) {
        return Err(PoissonError::BadRadius {
            radius,
            min: MIN_RADIUS,
            max: MAX_RADIUS,
        });
    }
    let mut rng = keyed_rng(seed, &[domain.key(), radius.to_bits()]);
    let mut grid = Grid::new(radius);
    let first = uniform_in(domain, &mut rng);
    let mut active = vec![grid.insert(first)];
    while !active.is_empty() {
        let slot = ((unit(&mut rng) * active.len() as f64) as usize).min(active.len() - 1);
        let centre = grid.points[active[slot]];
        match try_candidates(domain, &grid, centre, radius, &mut rng) {
            Some(p) => active.push(grid.insert(p)),
            None => {
                active.swap_remove(slot);
            }
        }
    }
    let bridson_count = grid.points.len();
    fill_gaps(domain, &mut grid);
    let filled = grid.points.len() - bridson_count;
    Ok(PoissonSet {
        domain,
        radius,
        points: grid.points,
        filled,
    })
}

fn try_candidates(
    domain: Domain,
    grid: &Grid,
    centre: DVec2,
    radius: f64,
    rng: &mut CamsimRng,
) -> Option<DVec2> {
    for _ in 0..BRIDSON_K {
        let (u_rho, u_theta) = (unit(rng), unit(rng));
        let p = centre + annulus_offset(radius, u_rho, u_theta);
        if domain.contains(p) && grid.is_far(p) {
            return Some(p);
        }
    }
    None
}

/// Bridson's candidate offset from its parent: uniform by area in the annulus `r ≤ ρ ≤ 2r`, from
/// two uniforms in [0, 1). `ρ² = r²·(1 + 3·u_rho)` is uniform in [r², 4r²], so
/// `P(ρ ≤ x) = (x² − r²)/(3r²)`; the angle is `2π·u_theta`.
#[must_use]
pub fn annulus_offset(radius: f64, u_rho: f64, u_theta: f64) -> DVec2 {
    let rho = radius * (1.0 + 3.0 * u_rho).sqrt();
    let theta = std::f64::consts::TAU * u_theta;
    rho * DVec2::new(theta.cos(), theta.sin())
}

/// Insert every lattice probe (spacing r/√2, projected onto the domain) that is ≥ r from all
/// samples, in row-major order: afterwards the coverage radius is ≤ 1.5·r.
fn fill_gaps(domain: Domain, grid: &mut Grid) {
    let h = grid.cell;
    let n = (2.0 / h).ceil() as usize;
    for iy in 0..n {
        for ix in 0..n {
            let c = DVec2::new(-1.0 + (ix as f64 + 0.5) * h, -1.0 + (iy as f64 + 0.5) * h);
            let p = domain.project(c);
            if grid.is_far(p) {
                grid.insert(p);
            }
        }
    }
}

/// A Poisson-disk set with exactly `n` points: bisection on the radius (the count falls as the
/// radius grows), retried with new seed keys if the count jumps over `n`.
pub fn bridson_with_count(domain: Domain, n: usize, seed: u64) -> Result<PoissonSet, PoissonError> {
    if n == 0 || n > MAX_COUNT {
        return Err(PoissonError::BadCount { n, max: MAX_COUNT });
    }
    let d_max = super::hexagonal_spacing(domain.area(), n);
    let mut closest = 0usize;
    for attempt in 0..32u64 {
        let sub_seed = camsim::sampling::rng::hash_keys(seed, &[0xC0_0A7, attempt]);
        let (mut lo, mut hi) = ((0.2 * d_max).max(MIN_RADIUS), MAX_RADIUS);
        for _ in 0..60 {
            let mid = (lo * hi).sqrt();
            let set = bridson(domain, mid, sub_seed)?;
            let count = set.points.len();
            if count.abs_diff(n) < closest.abs_diff(n) || closest == 0 {
                closest = count;
            }
            match count.cmp(&n) {
                std::cmp::Ordering::Equal => return Ok(set),
                std::cmp::Ordering::Greater => lo = mid,
                std::cmp::Ordering::Less => hi = mid,
            }
            if hi / lo < 1.0 + 1e-12 {
                break;
            }
        }
    }
    Err(PoissonError::CountNotReached { n, closest })
}
