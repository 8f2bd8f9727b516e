//! Poisson group: Bridson spacing, containment and coverage; the seed set's and the kernel's ρ.

use super::CheckResult;
use crate::sampling::poisson::{
    DISK_KERNEL_16, DISK_KERNEL_16_RHO, Domain, SEED_POISSON_16, bridson, coverage, min_distance,
    relative_radius,
};
use glam::DVec2;

/// Bridson radius for the validation sets (a few hundred points per set).
const RADIUS: f64 = 0.08;
/// Coverage guarantee of the generator with its gap-filling pass (`papers/bridson-2007-poisson.md`).
const COVERAGE_FACTOR: f64 = 1.5;

pub fn poisson(out: &mut Vec<CheckResult>, base_seed: u64, seeds: u32) {
    for domain in [Domain::Square, Domain::Disk] {
        for s in 0..seeds {
            let seed = crate::sampling::rng::hash_keys(base_seed, &[0x504F, u64::from(s)]);
            let name = |what: &str| format!("{}/{what}/seed={s}", domain.name());
            let set = match bridson(domain, RADIUS, seed) {
                Ok(set) => set,
                Err(e) => {
                    out.push(CheckResult::exact(
                        "poisson",
                        name("generate"),
                        f64::INFINITY,
                        0.0,
                        e.to_string(),
                    ));
                    continue;
                }
            };
            let spacing_deficit = (RADIUS - min_distance(&set.points)).max(0.0);
            out.push(CheckResult::exact(
                "poisson",
                name("spacing"),
                spacing_deficit,
                0.0,
                format!(
                    "r − min distance over {} points (must be ≤ 0)",
                    set.points.len()
                ),
            ));
            let outside = set.points.iter().filter(|p| !domain.contains(**p)).count();
            out.push(CheckResult::exact(
                "poisson",
                name("in-domain"),
                outside as f64,
                0.0,
                "points outside the domain".into(),
            ));
            let cover = coverage(&set.points, domain, RADIUS / 8.0);
            out.push(CheckResult::exact(
                "poisson",
                name("coverage"),
                cover.measured_radius / RADIUS,
                COVERAGE_FACTOR,
                format!("largest empty circle / r (guarantee ≤ {COVERAGE_FACTOR})"),
            ));
        }
    }
    coverage_twin(out);
    seed_set_and_kernel(out);
}

/// Power twin of the coverage check: carve a hole of radius 3r out of a valid set.
fn coverage_twin(out: &mut Vec<CheckResult>) {
    let set = bridson(Domain::Square, RADIUS, 1).expect("fixed valid set");
    let holed: Vec<DVec2> = set
        .points
        .iter()
        .copied()
        .filter(|p| p.length() > 3.0 * RADIUS)
        .collect();
    let ratio = coverage(&holed, Domain::Square, RADIUS / 8.0).measured_radius / RADIUS;
    out.push(CheckResult::exact_twin(
        "poisson",
        "square/coverage-with-hole (power twin)".into(),
        ratio,
        COVERAGE_FACTOR,
        "a 3r hole must break the coverage guarantee".into(),
    ));
}

fn seed_set_and_kernel(out: &mut Vec<CheckResult>) {
    let seed: Vec<DVec2> = SEED_POISSON_16
        .iter()
        .map(|p| DVec2::new(p[0], p[1]))
        .collect();
    let outside_disk = seed.iter().filter(|p| p.length() > 1.0).count();
    let rho_seed = relative_radius(&seed, Domain::Square);
    out.push(CheckResult::exact(
        "poisson",
        "seed-set/points-outside-unit-disk".into(),
        (outside_disk as f64 - 8.0).abs(),
        0.0,
        format!("{outside_disk} of 16 seed points lie outside the unit circle (documented: 8): not a disk kernel; ρ in [−1,1]² = {rho_seed:.4}"),
    ));
    let kernel: Vec<DVec2> = DISK_KERNEL_16
        .iter()
        .map(|p| DVec2::new(p[0], p[1]))
        .collect();
    let rho = relative_radius(&kernel, Domain::Disk);
    let in_disk = kernel.iter().all(|p| Domain::Disk.contains(*p));
    out.push(CheckResult::exact(
        "poisson",
        "disk-kernel-16/rho".into(),
        (rho - DISK_KERNEL_16_RHO).abs(),
        1e-9,
        format!(
            "ρ = {rho:.4} (seed set in its square: {rho_seed:.4}); all in unit disk: {in_disk}"
        ),
    ));
    if !in_disk {
        out.last_mut().expect("just pushed").passed = false;
    }
}
