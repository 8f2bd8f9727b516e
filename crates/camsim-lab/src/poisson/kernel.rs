//! A 16-point disk-domain Poisson kernel with a better relative radius than the seed's set: a
//! drop-in replacement for shader authors (all points in the unit disk, unlike the seed's).
//!
//! Built by [`optimise_disk_kernel`] (16 points, seed 2007, 48 restarts, 3000 iterations):
//! best of many Bridson sets with exactly 16 points in the unit disk, each relaxed by pushing
//! near-closest pairs apart (step decaying geometrically, points projected into the disk),
//! keeping the configuration with the largest minimum distance.

#[cfg(test)]
use super::{Domain, bridson_with_count, min_distance};
#[cfg(test)]
use camsim::sampling::rng::{hash_keys, keyed_rng, u64_to_unit_f64};
#[cfg(test)]
use glam::DVec2;
#[cfg(test)]
use rand::Rng;

/// The optimised 16-point kernel in the unit disk (regenerate with
/// `optimise_disk_kernel(16, 2007, 48, 3000)`).
#[allow(clippy::excessive_precision)]
pub const DISK_KERNEL_16: [[f64; 2]; 16] = [
    [-0.47291314852123550, 0.88110904770960763],
    [-0.46009523579574718, 0.10602499690597585],
    [-0.94874678081256170, -0.17843495938684698],
    [0.58951123706659936, 0.80776017565376890],
    [-0.87636709299777282, 0.48164376702147083],
    [-0.26142060315678345, -0.40604865557373720],
    [0.40807826577809492, 0.23541983642816042],
    [0.92408756264366210, 0.38218081658724806],
    [0.27371283889429937, -0.30367748780212156],
    [0.98883681366267095, -0.14900253670812394],
    [-0.07459282212617285, 0.47958124508033756],
    [0.07832059918649509, 0.99692822396753722],
    [0.74618633082381303, -0.62970897154020866],
    [-0.23518657056271097, -0.97195024411075215],
    [0.30908098419168184, -0.95103572236330902],
    [-0.72006909309097100, -0.69390237150131318],
];

/// ρ of [`DISK_KERNEL_16`] in the unit disk (`A = π`), as measured when it was generated.
pub const DISK_KERNEL_16_RHO: f64 = 1.123_822_220_880_617;

/// Minimum pairwise distance of [`DISK_KERNEL_16`] (unit-disk units).
#[cfg(test)]
pub(crate) const DISK_KERNEL_16_MIN_DISTANCE: f64 = 0.535_115_146_791_453_3;

/// Best-of-`restarts` relaxed Bridson sets of `n` points in the unit disk; deterministic in
/// `seed`. Returns the points (every one strictly inside the disk).
#[must_use]
#[cfg(test)]
pub(crate) fn optimise_disk_kernel(
    n: usize,
    seed: u64,
    restarts: u64,
    iterations: u32,
) -> Vec<DVec2> {
    let mut best: Vec<DVec2> = Vec::new();
    let mut best_d = 0.0;
    for restart in 0..restarts {
        let start = match bridson_with_count(Domain::Disk, n, hash_keys(seed, &[restart])) {
            Ok(set) => set.points,
            Err(_) => random_disk_points(n, hash_keys(seed, &[restart, 1])),
        };
        let relaxed = relax(start, iterations);
        let d = min_distance(&relaxed);
        if d > best_d {
            best_d = d;
            best = relaxed;
        }
    }
    best
}

#[cfg(test)]
fn random_disk_points(n: usize, seed: u64) -> Vec<DVec2> {
    let mut rng = keyed_rng(seed, &[]);
    let mut pts = Vec::with_capacity(n);
    while pts.len() < n {
        let p = DVec2::new(
            2.0 * u64_to_unit_f64(rng.next_u64()) - 1.0,
            2.0 * u64_to_unit_f64(rng.next_u64()) - 1.0,
        );
        if p.length_squared() < 1.0 {
            pts.push(p);
        }
    }
    pts
}

/// Push pairs closer than 1.1·d_min apart, weight `1 − d/(1.1·d_min)`; keep the best state.
#[cfg(test)]
fn relax(mut pts: Vec<DVec2>, iterations: u32) -> Vec<DVec2> {
    let mut best = pts.clone();
    let mut best_d = min_distance(&pts);
    let mut step = 0.02;
    let decay = (1e-7f64 / step).powf(1.0 / f64::from(iterations.max(1)));
    for _ in 0..iterations {
        let d_min = min_distance(&pts);
        let reach = 1.1 * d_min;
        let mut moves = vec![DVec2::ZERO; pts.len()];
        for i in 0..pts.len() {
            for j in i + 1..pts.len() {
                let delta = pts[i] - pts[j];
                let d = delta.length();
                if d < reach && d > 0.0 {
                    let push = delta / d * (1.0 - d / reach);
                    moves[i] += push;
                    moves[j] -= push;
                }
            }
        }
        for (p, m) in pts.iter_mut().zip(&moves) {
            *p = Domain::Disk.project(*p + step * *m);
        }
        let d = min_distance(&pts);
        if d > best_d {
            best_d = d;
            best.clone_from(&pts);
        }
        step *= decay;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poisson::relative_radius;

    fn kernel() -> Vec<DVec2> {
        DISK_KERNEL_16
            .iter()
            .map(|&[x, y]| DVec2::new(x, y))
            .collect()
    }

    #[test]
    fn stored_kernel_is_what_the_optimiser_produces() {
        let pts = optimise_disk_kernel(16, 2007, 48, 3000);
        for (a, b) in pts.iter().zip(kernel()) {
            assert!(a.distance(b) < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn stored_kernel_metrics() {
        let pts = kernel();
        assert!(pts.iter().all(|p| p.length_squared() <= 1.0));
        assert!((min_distance(&pts) - DISK_KERNEL_16_MIN_DISTANCE).abs() < 1e-15);
        assert!((relative_radius(&pts, Domain::Disk) - DISK_KERNEL_16_RHO).abs() < 1e-12);
    }
}
