//! Poisson group: Bridson spacing, containment and coverage; the seed set's and the kernel's ρ.

use super::{CheckKind, Outcome, Planned, case_seed};
use crate::sampling::poisson::{
    CoverageDecision, DISK_KERNEL_16, DISK_KERNEL_16_RHO, Domain, SEED_POISSON_16, bridson,
    decide_coverage, min_distance, relative_radius,
};
use glam::DVec2;

/// Bridson radius for the validation sets (a few hundred points per set).
const RADIUS: f64 = 0.08;
/// Coverage guarantee of the generator with its gap-filling pass (`papers/bridson-2007-poisson.md`).
const COVERAGE_FACTOR: f64 = 1.5;

const GROUP: &str = "poisson";

/// Plan the Poisson group: spacing, containment and coverage of `seeds` Bridson sets per domain,
/// the coverage twin, the seed set's domain and the disk kernel's ρ. All exact checks: each is a
/// guarantee of the generator, not a statistical test.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64, seeds: u32) {
    for domain in [Domain::Square, Domain::Disk] {
        for s in 0..seeds {
            let set_name = format!("{}/seed={s}", domain.name());
            let seed = case_seed(base_seed, GROUP, &set_name);
            for what in ["spacing", "in-domain", "coverage"] {
                plans.push(Planned::new(
                    GROUP,
                    format!("{}/{what}/seed={s}", domain.name()),
                    CheckKind::Exact,
                    move |_| guarantee(domain, seed, what),
                ));
            }
        }
    }
    plans.push(Planned::new(
        GROUP,
        "square/coverage-with-hole (power twin)",
        CheckKind::PowerTwin,
        |_| coverage_twin(),
    ));
    plans.push(Planned::new(
        GROUP,
        "seed-set/points-outside-unit-disk",
        CheckKind::Exact,
        |_| seed_set_domain(),
    ));
    plans.push(Planned::new(
        GROUP,
        "disk-kernel-16/rho",
        CheckKind::Exact,
        |_| kernel_rho(),
    ));
}

/// One guarantee of one Bridson set.
fn guarantee(domain: Domain, seed: u64, what: &str) -> Outcome {
    let set = match bridson(domain, RADIUS, seed) {
        Ok(set) => set,
        Err(e) => return Outcome::Error(e.to_string()),
    };
    match what {
        "spacing" => Outcome::Measured {
            error: (RADIUS - min_distance(&set.points)).max(0.0),
            tolerance: 0.0,
            detail: format!(
                "r − min distance over {} points (must be ≤ 0)",
                set.points.len()
            ),
        },
        "in-domain" => Outcome::Measured {
            error: set.points.iter().filter(|p| !domain.contains(**p)).count() as f64,
            tolerance: 0.0,
            detail: "points outside the domain".into(),
        },
        _ => {
            // A pass must be proven: the statistic is the *upper* bound on the largest empty
            // circle, which has to be ≤ 1.5 r.
            let (upper, decision) = coverage_bracket(&set.points, domain);
            Outcome::Measured {
                error: upper,
                tolerance: COVERAGE_FACTOR,
                detail: format!(
                    "upper bound on the largest empty circle / r (guarantee ≤ \
                     {COVERAGE_FACTOR}): {decision:?}"
                ),
            }
        }
    }
}

/// The coverage decision at bound 1.5 r, probe lattice refined from r/8 to r/128 while
/// undecided; returns (upper bound / r, decision).
fn coverage_bracket(points: &[DVec2], domain: Domain) -> (f64, CoverageDecision) {
    let d = decide_coverage(
        points,
        domain,
        COVERAGE_FACTOR * RADIUS,
        RADIUS / 8.0,
        RADIUS / 128.0,
    );
    let (CoverageDecision::Within { upper, .. }
    | CoverageDecision::Exceeds { upper, .. }
    | CoverageDecision::Undecided { upper, .. }) = d;
    (upper / RADIUS, d)
}

/// The lower bound / r of the same decision: what a twin must push above 1.5.
fn coverage_lower(points: &[DVec2], domain: Domain) -> (f64, CoverageDecision) {
    let (_, d) = coverage_bracket(points, domain);
    let (CoverageDecision::Within { lower, .. }
    | CoverageDecision::Exceeds { lower, .. }
    | CoverageDecision::Undecided { lower, .. }) = d;
    (lower / RADIUS, d)
}

/// Power twin of the coverage check: carve a hole of radius 3r out of a valid set.
fn coverage_twin() -> Outcome {
    let set = bridson(Domain::Square, RADIUS, 1).expect("fixed valid set");
    let holed: Vec<DVec2> = set
        .points
        .iter()
        .copied()
        .filter(|p| p.length() > 3.0 * RADIUS)
        .collect();
    // A failure must be proven too: the twin's statistic is the *lower* bound.
    let (lower, decision) = coverage_lower(&holed, Domain::Square);
    Outcome::Measured {
        error: lower,
        tolerance: COVERAGE_FACTOR,
        detail: format!("a 3r hole must break the coverage guarantee: {decision:?}"),
    }
}

fn seed_points() -> Vec<DVec2> {
    SEED_POISSON_16
        .iter()
        .map(|p| DVec2::new(p[0], p[1]))
        .collect()
}

fn seed_set_domain() -> Outcome {
    let seed = seed_points();
    let outside_disk = seed.iter().filter(|p| p.length() > 1.0).count();
    let rho_seed = relative_radius(&seed, Domain::Square);
    Outcome::Measured {
        error: (outside_disk as f64 - 8.0).abs(),
        tolerance: 0.0,
        detail: format!(
            "{outside_disk} of 16 seed points lie outside the unit circle (documented: 8): not a \
             disk kernel; ρ in [−1,1]² = {rho_seed:.4}"
        ),
    }
}

fn kernel_rho() -> Outcome {
    let rho_seed = relative_radius(&seed_points(), Domain::Square);
    let kernel: Vec<DVec2> = DISK_KERNEL_16
        .iter()
        .map(|p| DVec2::new(p[0], p[1]))
        .collect();
    let rho = relative_radius(&kernel, Domain::Disk);
    let in_disk = kernel.iter().all(|p| Domain::Disk.contains(*p));
    Outcome::Measured {
        // A kernel point outside the disk fails the check whatever its ρ.
        error: if in_disk {
            (rho - DISK_KERNEL_16_RHO).abs()
        } else {
            f64::INFINITY
        },
        tolerance: 1e-9,
        detail: format!(
            "ρ = {rho:.4} (seed set in its square: {rho_seed:.4}); all in unit disk: {in_disk}"
        ),
    }
}
