//! Aperture checks for `camsim validate`: every sampler × shape × seed through the 2D χ² harness,
//! the power twins (which must be rejected), and the rejection acceptance rates for n = 3..12.
//!
//! Each test runs at the suite's per-check level `α₁` (one Šidák split over every
//! goodness-of-fit check of the suite, `validate::run`).

use super::twins::{PowerRadiusDisk, RadialWarp, SwapAxes, WeightedFan};
use super::{CheckKind, Outcome, Planned, case_seed};
use camsim::sampling::aperture::{
    Aperture, ApertureSampler, ApertureShape, ApertureSpec, ConvexPolygon, PolarLinearDisk,
    RegularPolygon, RejectionSampler, RoundedPolygon, SamplerMethod, ShapeSpec,
};
use camsim::sampling::rng::keyed_rng;
use camsim::stats::chi2::{Chi2Config, Chi2Verdict, chi2_uniform_2d};
use glam::DVec2;
use rand::RngExt;
use std::f64::consts::PI;

const GROUP: &str = "aperture";

/// Samples per χ² test (31×31 cells: ~250 per cell inside the shape).
pub const SAMPLES: usize = 200_000;

fn spec(shape: ShapeSpec, squeeze: f64) -> Aperture {
    Aperture::new(&ApertureSpec { shape, squeeze }).expect("built-in aperture is valid")
}

fn polygon(blades: u32, rotation_deg: f64, squeeze: f64) -> Aperture {
    Aperture::regular_polygon(blades, rotation_deg, squeeze).expect("built-in aperture is valid")
}

/// The irregular convex pentagon of the suite (inside the unit disk).
pub(super) const PENTAGON: [[f64; 2]; 5] = [
    [0.9, -0.3],
    [0.7, 0.6],
    [-0.2, 0.95],
    [-0.8, 0.1],
    [-0.4, -0.7],
];

pub(super) fn built_in_shapes() -> Vec<(String, Aperture)> {
    let mut shapes = vec![
        ("circle".to_string(), Aperture::circle()),
        (
            "circle-squeeze1.5".to_string(),
            spec(ShapeSpec::Circle, 1.5),
        ),
    ];
    for (n, rot, sq) in [
        (3, 0.0, 1.0),
        (5, 18.0, 1.0),
        (6, 0.0, 1.0),
        (8, 22.5, 0.8),
        (12, 0.0, 2.0),
    ] {
        shapes.push((format!("{n}-gon-rot{rot}-sq{sq}"), polygon(n, rot, sq)));
    }
    let pentagon = ShapeSpec::Convex {
        vertices: PENTAGON.to_vec(),
    };
    shapes.push(("convex-pentagon".to_string(), spec(pentagon, 1.25)));
    let rounded = ShapeSpec::Rounded {
        blades: 7,
        rotation_deg: 10.0,
        roundness: 0.5,
    };
    shapes.push(("rounded-7-gon-r0.5".to_string(), spec(rounded, 1.0)));
    shapes
}

/// One χ² test: samples from `sampler`, tested against the uniform density on `truth`.
pub struct ApertureCase {
    /// Report name, unique within the group (also the seed key).
    pub name: String,
    /// What the test asserts.
    pub kind: CheckKind,
    /// The distribution the samples are tested against.
    pub truth: Aperture,
    /// The sampler under test.
    pub sampler: Box<dyn ApertureSampler>,
}

impl ApertureCase {
    /// Draw [`SAMPLES`] points with the case's generator for `seed` and run the χ² harness at
    /// per-test level `alpha1`.
    #[must_use]
    pub fn outcome(&self, seed: u64, alpha1: f64) -> Outcome {
        let mut rng = keyed_rng(seed, &[0xA9E7]);
        let samples: Vec<DVec2> = (0..SAMPLES)
            .map(|_| self.sampler.sample(&mut rng))
            .collect();
        chi2_outcome(&self.truth, &samples, alpha1)
    }
}

/// The χ² harness's result as a validate outcome: a p-value, or a domain rejection (samples
/// outside the shape or in zero-pdf cells) that is not a p-value.
#[must_use]
pub fn chi2_outcome(truth: &Aperture, samples: &[DVec2], alpha1: f64) -> Outcome {
    let config = Chi2Config {
        alpha: alpha1,
        test_count: 1,
        dump_dir: None,
        ..Chi2Config::default()
    };
    match chi2_uniform_2d(truth, samples, &config) {
        Ok(o) => match o.verdict {
            Chi2Verdict::Pass | Chi2Verdict::Rejected => Outcome::PValue {
                statistic: o.statistic,
                p_value: o.p_value,
                detail: format!("χ² {}×{} cells, dof {}", o.resolution, o.resolution, o.dof),
            },
            Chi2Verdict::OutsideDomain { count, first } => Outcome::OutsideDomain {
                count: count as f64,
                detail: format!(
                    "{count} samples outside the shape (first at ({:.4}, {:.4})); no χ² computed",
                    first[0], first[1]
                ),
            },
            Chi2Verdict::SamplesInZeroPdfCells { count } => Outcome::OutsideDomain {
                count: count as f64,
                detail: format!("{count} samples in cells the shape does not touch"),
            },
            Chi2Verdict::TooFewDegreesOfFreedom => {
                Outcome::Error(format!("too few degrees of freedom (dof {})", o.dof))
            }
        },
        Err(e) => Outcome::Error(e.to_string()),
    }
}

/// Every χ² case: each sampler × shape × `seeds`, an independent generator, and the twins.
#[must_use]
pub fn cases(seeds: u32) -> Vec<ApertureCase> {
    let mut cases = Vec::new();
    for (shape_name, aperture) in built_in_shapes() {
        for method in SamplerMethod::ALL {
            if method == SamplerMethod::PolarLinear {
                continue; // the wrong sampler is a twin below
            }
            if aperture.sampler(method).is_err() {
                continue; // e.g. the fan does not apply to the disk
            }
            for s in 0..seeds {
                cases.push(ApertureCase {
                    name: format!("{shape_name}/{}/seed={s}", method.name()),
                    kind: CheckKind::GoodnessOfFit,
                    truth: aperture.clone(),
                    sampler: aperture.sampler(method).expect("checked above"),
                });
            }
        }
    }
    cases.push(ApertureCase {
        name: "independent/rand_distr-UnitDisc".into(),
        kind: CheckKind::GoodnessOfFit,
        truth: Aperture::circle(),
        sampler: Box::new(IndependentUnitDisc),
    });
    cases.extend(twins());
    cases
}

/// The power twins (rejected by the statistic) and domain twins (rejected by the domain check).
#[must_use]
pub fn twins() -> Vec<ApertureCase> {
    let twin =
        |name: &str, kind, truth: Aperture, sampler: Box<dyn ApertureSampler>| ApertureCase {
            name: format!("twin/{name}"),
            kind,
            truth,
            sampler,
        };
    let hexagon = polygon(6, 0.0, 1.0);
    vec![
        twin(
            "r-instead-of-sqrt-r",
            CheckKind::PowerTwin,
            Aperture::circle(),
            Box::new(PolarLinearDisk),
        ),
        twin(
            "hexagon-rotated-half-a-blade-step",
            CheckKind::DomainTwin,
            hexagon.clone(),
            polygon(6, 30.0, 1.0)
                .sampler(SamplerMethod::Fan)
                .expect("fan applies"),
        ),
        twin(
            "hexagon-samples-tested-as-heptagon",
            CheckKind::DomainTwin,
            polygon(7, 0.0, 1.0),
            hexagon
                .sampler(SamplerMethod::Rejection)
                .expect("rejection applies"),
        ),
        twin(
            "squeeze-on-wrong-axis",
            CheckKind::DomainTwin,
            spec(ShapeSpec::Circle, 1.5),
            Box::new(SwapAxes(spec(ShapeSpec::Circle, 1.5))),
        ),
    ]
    .into_iter()
    .chain(near_threshold_twins())
    .collect()
}

/// Disk twin: the polar map with `r = u^(1/2 + d)`.
pub const NEAR_DISK_EXPONENT_ERROR: f64 = 0.025;
/// Polygon and convex twins: fan triangle weights alternately `1 ± d` of their areas.
pub const NEAR_FAN_WEIGHT_ERROR: f64 = 0.05;
/// Rounded twin: the curved fan's radial uniform raised to `1 + d`.
pub const NEAR_ROUNDED_WARP: f64 = 0.05;
/// Squeeze twin: samples of squeeze `s·(1 + d)` (narrower, inside the true shape) tested as `s`.
pub const NEAR_SQUEEZE_ERROR: f64 = 0.008;

/// One power twin per goodness-of-fit family (disk, polygon, convex, rounded, squeeze) whose error
/// sits near the χ² test's detection threshold at [`SAMPLES`]: every sample is inside the true
/// shape, so only the statistic can reject. The deviations and their measured power are in
/// `papers/chi2-harness.md` (`tests/aperture_gof.rs` shows that half of each error passes).
#[must_use]
pub fn near_threshold_twins() -> Vec<ApertureCase> {
    let twin = |name: String, truth: Aperture, sampler: Box<dyn ApertureSampler>| ApertureCase {
        name: format!("twin/near-threshold/{name}"),
        kind: CheckKind::PowerTwin,
        truth,
        sampler,
    };
    let hexagon = polygon(6, 0.0, 1.0);
    let pentagon = spec(
        ShapeSpec::Convex {
            vertices: PENTAGON.to_vec(),
        },
        1.25,
    );
    let fan = |a: &Aperture| {
        Box::new(WeightedFan::for_aperture(a, NEAR_FAN_WEIGHT_ERROR).expect("a polygon"))
    };
    let rounded = spec(
        ShapeSpec::Rounded {
            blades: 7,
            rotation_deg: 10.0,
            roundness: 0.5,
        },
        1.0,
    );
    let squeezed = spec(ShapeSpec::Circle, 1.5);
    let narrower = spec(ShapeSpec::Circle, 1.5 * (1.0 + NEAR_SQUEEZE_ERROR));
    vec![
        twin(
            format!("disk-r-u^{}", 0.5 + NEAR_DISK_EXPONENT_ERROR),
            Aperture::circle(),
            Box::new(PowerRadiusDisk {
                exponent: 0.5 + NEAR_DISK_EXPONENT_ERROR,
            }),
        ),
        twin(
            format!("hexagon-fan-weights-{}%-off", 100.0 * NEAR_FAN_WEIGHT_ERROR),
            hexagon.clone(),
            fan(&hexagon),
        ),
        twin(
            format!(
                "convex-pentagon-fan-weights-{}%-off",
                100.0 * NEAR_FAN_WEIGHT_ERROR
            ),
            pentagon.clone(),
            fan(&pentagon),
        ),
        twin(
            format!("rounded-7-gon-radial-u^{}", 1.0 + NEAR_ROUNDED_WARP),
            rounded.clone(),
            Box::new(RadialWarp {
                aperture: rounded,
                exponent: 1.0 + NEAR_ROUNDED_WARP,
            }),
        ),
        twin(
            format!(
                "circle-squeeze1.5-sampled-{}%-narrower",
                100.0 * NEAR_SQUEEZE_ERROR
            ),
            squeezed,
            narrower
                .sampler(SamplerMethod::Concentric)
                .expect("concentric applies to the circle"),
        ),
    ]
}

/// An independent generator (rand_distr's rejection-sampled `UnitDisc`, not camsim code): the
/// harness must accept it, as it would accept another renderer's correct disk sampler.
#[derive(Debug)]
struct IndependentUnitDisc;

impl ApertureSampler for IndependentUnitDisc {
    fn name(&self) -> &'static str {
        "rand_distr::UnitDisc"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        // Only `sample` is rand_distr's; this path is a plain square rejection for completeness.
        loop {
            let p = 2.0 * next_uniform() - DVec2::ONE;
            if p.length_squared() <= 1.0 {
                return p;
            }
        }
    }
    fn map(&self, _u: DVec2) -> Option<DVec2> {
        None
    }
    fn sample(&self, rng: &mut dyn rand::Rng) -> DVec2 {
        use rand_distr::Distribution;
        let [x, y]: [f64; 2] = rand_distr::UnitDisc.sample(rng);
        DVec2::new(x, y)
    }
}

/// Plan the aperture group.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64, seeds: u32) {
    for case in cases(seeds) {
        let seed = case_seed(base_seed, GROUP, &case.name);
        plans.push(Planned::new(
            GROUP,
            case.name.clone(),
            case.kind,
            move |alpha1| case.outcome(seed, alpha1),
        ));
    }
    acceptance_rates(plans, base_seed);
}

/// Accepted points per acceptance-rate test.
const ACCEPTED: u64 = 100_000;

/// Rejection from the unit disk: the number of candidate pairs `T` needed for [`ACCEPTED`]
/// accepted points, tested against the analytic acceptance rate `a` (negative binomial, exact
/// two-sided p-value). For the regular n-gons `a = (n/2π)·sin(2π/n)`; for the rounded and
/// irregular shapes `a = area()/π`, so the test checks the shape's `contains` against its own
/// area formula. The twin counts a hexagon's tries against the heptagon's rate.
fn acceptance_rates(plans: &mut Vec<Planned>, base_seed: u64) {
    let mut push = |name: String, kind, run: Box<dyn Fn(u64) -> Outcome + Send>| {
        let seed = case_seed(base_seed, GROUP, &name);
        // The p-value is judged at α₁ by the suite; the closure needs no level.
        plans.push(Planned::new(GROUP, name, kind, move |_| run(seed)));
    };
    for n in 3..=12 {
        push(
            format!("rejection-acceptance/n={n}"),
            CheckKind::GoodnessOfFit,
            Box::new(move |seed| {
                let shape = RegularPolygon::new(n, 0.0).expect("valid n");
                acceptance_outcome(
                    &RejectionSampler::new(shape),
                    RegularPolygon::rejection_acceptance_rate(n),
                    seed,
                )
            }),
        );
    }
    push(
        "rejection-acceptance/rounded-7-gon-r0.5".into(),
        CheckKind::GoodnessOfFit,
        Box::new(|seed| {
            let shape = RoundedPolygon::new(7, 10f64.to_radians(), 0.5).expect("valid");
            let rate = shape.area() / PI;
            acceptance_outcome(&RejectionSampler::new(shape), rate, seed)
        }),
    );
    push(
        "rejection-acceptance/convex-pentagon".into(),
        CheckKind::GoodnessOfFit,
        Box::new(|seed| {
            let shape = convex_pentagon();
            let rate = shape.area() / PI;
            acceptance_outcome(&RejectionSampler::new(shape), rate, seed)
        }),
    );
    push(
        "twin/rejection-acceptance/hexagon-tries-vs-heptagon-rate".into(),
        CheckKind::PowerTwin,
        Box::new(|seed| {
            let shape = RegularPolygon::new(6, 0.0).expect("valid");
            let rate = RegularPolygon::rejection_acceptance_rate(7);
            acceptance_outcome(&RejectionSampler::new(shape), rate, seed)
        }),
    );
}

fn convex_pentagon() -> ConvexPolygon {
    let v: Vec<DVec2> = PENTAGON.iter().map(|&[x, y]| DVec2::new(x, y)).collect();
    ConvexPolygon::new(&v).expect("valid convex polygon")
}

fn acceptance_outcome<S: ApertureShape>(
    sampler: &RejectionSampler<S>,
    rate: f64,
    seed: u64,
) -> Outcome {
    let mut rng = keyed_rng(seed, &[0xACCE]);
    let mut next = || DVec2::new(rng.random(), rng.random());
    let tries: u64 = (0..ACCEPTED)
        .map(|_| u64::from(sampler.sample_counting(&mut next).1))
        .sum();
    Outcome::PValue {
        statistic: ACCEPTED as f64 / tries as f64,
        p_value: tries_p_value(tries, ACCEPTED, rate),
        detail: format!(
            "measured acceptance {:.6} vs analytic {rate:.6} over {tries} tries (exact negative \
             binomial p)",
            ACCEPTED as f64 / tries as f64
        ),
    }
}

/// Two-sided exact p-value of needing `tries` Bernoulli(`rate`) trials for `accepted` successes:
/// `P(T ≤ t) = P(Bin(t, a) ≥ k)`, `P(T ≥ t) = P(Bin(t − 1, a) ≤ k − 1)`; `p = min(1, 2·min)`.
#[must_use]
pub fn tries_p_value(tries: u64, accepted: u64, rate: f64) -> f64 {
    use statrs::distribution::{Binomial, DiscreteCDF};
    let (Ok(at_t), Ok(before_t)) = (Binomial::new(rate, tries), Binomial::new(rate, tries - 1))
    else {
        return f64::NAN;
    };
    let lower = at_t.sf(accepted - 1);
    let upper = before_t.cdf(accepted - 1);
    (2.0 * lower.min(upper)).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tries_p_value_is_exact_and_two_sided() {
        // One success needed, rate ½: P(T = 1) = ½, P(T ≥ 2) = ½.
        assert!((tries_p_value(1, 1, 0.5) - 1.0).abs() < 1e-12);
        // T = 4 for one success at rate ½: P(T ≥ 4) = 1/8, so p = 1/4.
        assert!((tries_p_value(4, 1, 0.5) - 0.25).abs() < 1e-12);
        // Far too many tries for the claimed rate: p ≈ 0.
        assert!(tries_p_value(300_000, 100_000, 0.5) < 1e-100);
        let expected = (100_000.0 / 0.6f64).round() as u64;
        assert!(tries_p_value(expected, 100_000, 0.6) > 0.9);
    }

    #[test]
    fn every_case_has_a_valid_shape_and_the_twins_are_present() {
        let c = cases(1);
        assert!(c.iter().any(|c| c.kind == CheckKind::PowerTwin));
        assert!(c.iter().any(|c| c.kind == CheckKind::DomainTwin));
        assert!(c.iter().all(|c| c.truth.area() > 0.0));
        let mut names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        let before = names.len();
        names.dedup();
        assert_eq!(
            names.len(),
            before,
            "case names are seed keys and must be unique"
        );
    }
}
