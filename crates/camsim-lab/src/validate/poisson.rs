//! Poisson group: Bridson spacing, containment and coverage; the seed set's and the kernel's ρ.

use super::{CheckKind, Outcome, Planned, case_seed};
use crate::poisson::{
    CoverageDecision, DISK_KERNEL_16, DISK_KERNEL_16_RHO, Domain, SEED_POISSON_16, annulus_offset,
    bridson, decide_coverage, min_distance, relative_radius,
};
use camsim::sampling::rng::{keyed_rng, u64_to_unit_f64};
use camsim::stats::ks::ks_test_cdf;
use glam::DVec2;
use rand::Rng;

/// Bridson radius for the validation sets (a few hundred points per set).
const RADIUS: f64 = 0.08;
/// Coverage guarantee of the generator with its gap-filling pass (`papers/bridson-2007-poisson.md`).
const COVERAGE_FACTOR: f64 = 1.5;

const GROUP: &str = "poisson";

/// Radius (in r) of the hole the coverage twin carves: just above the 1.5 r guarantee.
const COVERAGE_TWIN_HOLE: f64 = 1.6;

/// Plan the Poisson group: spacing, containment and coverage of `seeds` Bridson sets per domain,
/// the coverage twin, the seed set's domain and the disk kernel's ρ (exact checks: each is a
/// guarantee of the generator, not a statistical test); and the KS test of the candidate law per
/// seed with its near-threshold twin (goodness-of-fit, inside the suite's α split).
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
    for s in 0..seeds {
        let name = format!("candidate-annulus/radial-ks/seed={s}");
        let seed = case_seed(base_seed, GROUP, &name);
        plans.push(Planned::new(
            GROUP,
            name,
            CheckKind::GoodnessOfFit,
            move |alpha1| annulus_outcome(seed, 0.0, alpha1),
        ));
    }
    let name = format!(
        "twin/near-threshold/candidate-annulus-radial-u^{}",
        1.0 + NEAR_ANNULUS_WARP
    );
    let seed = case_seed(base_seed, GROUP, &name);
    plans.push(Planned::new(
        GROUP,
        name,
        CheckKind::PowerTwin,
        move |alpha1| annulus_outcome(seed, NEAR_ANNULUS_WARP, alpha1),
    ));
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

/// Candidate offsets per annulus test.
pub const ANNULUS_SAMPLES: usize = 100_000;

/// The near-threshold twin's warp of the radial uniform (`u^(1+d)`): a maximal cdf error of
/// about d/e ≈ 0.012 against a critical KS D of about 0.0083 at α₁ ≈ 1e-6.
pub const NEAR_ANNULUS_WARP: f64 = 0.033;

/// KS test of Bridson's candidate law ([`annulus_offset`]): `(ρ²/r² − 1)/3` must be U(0, 1). The
/// radial uniform is raised to `1 + warp` (0 for the real sampler, > 0 for the twin).
fn annulus_outcome(seed: u64, warp: f64, alpha1: f64) -> Outcome {
    let mut rng = keyed_rng(seed, &[0xA22]);
    let v: Vec<f64> = (0..ANNULUS_SAMPLES)
        .map(|_| {
            let (u, w) = (
                u64_to_unit_f64(rng.next_u64()),
                u64_to_unit_f64(rng.next_u64()),
            );
            let p = annulus_offset(RADIUS, u.powf(1.0 + warp), w);
            (p.length_squared() / (RADIUS * RADIUS) - 1.0) / 3.0
        })
        .collect();
    match ks_test_cdf(&v, |x| x.clamp(0.0, 1.0), 0.0, 1.0, alpha1) {
        Ok(o) => Outcome::PValue {
            statistic: o.statistic,
            p_value: o.p_value,
            detail: format!(
                "KS D of (ρ²/r² − 1)/3 over {ANNULUS_SAMPLES} candidate offsets against U(0, 1)"
            ),
        },
        Err(e) => Outcome::Error(e.to_string()),
    }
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

/// Power twin of the coverage check, near its threshold: carve a hole of radius 1.6 r (the
/// guarantee is 1.5 r) around the point nearest the origin of a valid set.
fn coverage_twin() -> Outcome {
    let set = bridson(Domain::Square, RADIUS, 1).expect("fixed valid set");
    let centre = set
        .points
        .iter()
        .copied()
        .min_by(|a, b| a.length().total_cmp(&b.length()))
        .expect("non-empty set");
    let holed: Vec<DVec2> = set
        .points
        .iter()
        .copied()
        .filter(|p| p.distance(centre) >= COVERAGE_TWIN_HOLE * RADIUS)
        .collect();
    // A failure must be proven too: the twin's statistic is the *lower* bound.
    let (lower, decision) = coverage_lower(&holed, Domain::Square);
    Outcome::Measured {
        error: lower,
        tolerance: COVERAGE_FACTOR,
        detail: format!(
            "a {COVERAGE_TWIN_HOLE}r hole must break the {COVERAGE_FACTOR}r guarantee: {decision:?}"
        ),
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
