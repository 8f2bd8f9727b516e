//! Aperture checks for `camsim validate`: every sampler × shape × seed through the 2D χ² harness,
//! the power twins (which must be rejected), and the rejection acceptance rates for n = 3..12.
//!
//! The Šidák share is taken over this group's own statistical tests (`alpha` is the family level
//! handed to the group).

use super::{CheckKind, CheckResult};
use crate::sampling::aperture::{
    Aperture, ApertureSampler, ApertureSpec, Circle, PolarLinearDisk, RegularPolygon,
    RejectionSampler, SamplerMethod, ShapeSpec,
};
use crate::sampling::rng::keyed_rng;
use crate::stats::chi2::{Chi2Config, chi2_uniform_2d};
use crate::stats::sidak::sidak;
use glam::DVec2;
use rand::RngExt;

/// Samples per χ² test (31×31 cells: ~250 per cell inside the shape).
const SAMPLES: usize = 200_000;

struct Case {
    name: String,
    truth: Aperture,
    sampler: Box<dyn ApertureSampler>,
    kind: CheckKind,
    seed: u64,
}

fn spec(shape: ShapeSpec, squeeze: f64) -> Aperture {
    Aperture::new(&ApertureSpec { shape, squeeze }).expect("built-in aperture is valid")
}

fn polygon(blades: u32, rotation_deg: f64, squeeze: f64) -> Aperture {
    Aperture::regular_polygon(blades, rotation_deg, squeeze).expect("built-in aperture is valid")
}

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
        vertices: vec![
            [0.9, -0.3],
            [0.7, 0.6],
            [-0.2, 0.95],
            [-0.8, 0.1],
            [-0.4, -0.7],
        ],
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

fn cases(base_seed: u64, seeds: u32) -> Vec<Case> {
    let mut cases = Vec::new();
    for (shape_index, (shape_name, aperture)) in built_in_shapes().into_iter().enumerate() {
        for method in SamplerMethod::ALL {
            if method == SamplerMethod::PolarLinear {
                continue; // the wrong sampler is a twin below
            }
            let Ok(_) = aperture.sampler(method) else {
                continue;
            };
            for s in 0..seeds {
                cases.push(Case {
                    name: format!("{shape_name}/{}/seed={s}", method.name()),
                    truth: aperture.clone(),
                    sampler: aperture.sampler(method).expect("checked above"),
                    kind: CheckKind::GoodnessOfFit,
                    seed: base_seed
                        ^ ((shape_index as u64) << 32 | (method as u64) << 16 | u64::from(s)),
                });
            }
        }
    }
    let twin = |name: &str, truth: Aperture, sampler: Box<dyn ApertureSampler>, k: u64| Case {
        name: name.to_string(),
        truth,
        sampler,
        kind: CheckKind::PowerTwin,
        seed: base_seed ^ (0xDEAD_0000 + k),
    };
    cases.push(Case {
        name: "independent/rand_distr-UnitDisc".into(),
        truth: Aperture::circle(),
        sampler: Box::new(IndependentUnitDisc),
        kind: CheckKind::GoodnessOfFit,
        seed: base_seed ^ 0xD15C,
    });
    let hexagon = polygon(6, 0.0, 1.0);
    cases.push(twin(
        "twin/r-instead-of-sqrt-r",
        Aperture::circle(),
        Box::new(PolarLinearDisk),
        1,
    ));
    cases.push(twin(
        "twin/hexagon-rotated-half-a-blade-step",
        hexagon.clone(),
        polygon(6, 30.0, 1.0)
            .sampler(SamplerMethod::Fan)
            .expect("fan applies"),
        2,
    ));
    cases.push(twin(
        "twin/hexagon-samples-tested-as-heptagon",
        polygon(7, 0.0, 1.0),
        hexagon
            .sampler(SamplerMethod::Rejection)
            .expect("rejection applies"),
        3,
    ));
    cases.push(twin(
        "twin/squeeze-on-wrong-axis",
        spec(ShapeSpec::Circle, 1.5),
        Box::new(SwapAxes(spec(ShapeSpec::Circle, 1.5))),
        4,
    ));
    cases
}

/// A squeezed disk sampled correctly and then transposed (squeeze applied to y, not x).
#[derive(Debug)]
struct SwapAxes(Aperture);
impl ApertureSampler for SwapAxes {
    fn name(&self) -> &'static str {
        "swapped-axes"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        let p = self.0.map_uniform(next_uniform());
        DVec2::new(p.y, p.x)
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let p = self.0.map_uniform(u);
        Some(DVec2::new(p.y, p.x))
    }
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

/// Run the aperture group.
pub fn aperture(out: &mut Vec<CheckResult>, family_alpha: f64, base_seed: u64, seeds: u32) {
    let cases = cases(base_seed, seeds);
    let alpha = sidak(family_alpha, cases.len());
    for case in &cases {
        let mut rng = keyed_rng(case.seed, &[0xA9E7]);
        let samples: Vec<DVec2> = (0..SAMPLES)
            .map(|_| case.sampler.sample(&mut rng))
            .collect();
        let config = Chi2Config {
            // α₁ is applied here directly (test_count 1): Šidák was taken over the group above.
            alpha,
            test_count: 1,
            dump_dir: None,
            label: case.name.clone(),
            ..Chi2Config::default()
        };
        let row = match chi2_uniform_2d(&case.truth, &samples, &config) {
            Ok(o) => {
                // A hard failure (samples outside the shape) counts as p = 0.
                let p = if o.passed || o.verdict == crate::stats::chi2::Chi2Verdict::Rejected {
                    o.p_value
                } else {
                    0.0
                };
                CheckResult::statistical(
                    "aperture",
                    case.name.clone(),
                    case.kind,
                    o.statistic,
                    p,
                    alpha,
                    format!(
                        "χ² {}×{} cells, dof {}, {:?}",
                        o.resolution, o.resolution, o.dof, o.verdict
                    ),
                )
            }
            Err(e) => CheckResult::exact(
                "aperture",
                case.name.clone(),
                f64::INFINITY,
                0.0,
                e.to_string(),
            ),
        };
        out.push(row);
    }
    acceptance_rates(out, base_seed);
    disk_rejection_sanity(out);
}

/// Rejection from the unit disk: measured acceptance within 5 binomial σ of `(n/2π)·sin(2π/n)`.
fn acceptance_rates(out: &mut Vec<CheckResult>, base_seed: u64) {
    const ACCEPTED: usize = 100_000;
    for n in 3..=12 {
        let sampler = RejectionSampler::new(RegularPolygon::new(n, 0.0).expect("valid n"));
        let mut rng = keyed_rng(base_seed, &[0xACCE, u64::from(n)]);
        let mut next = || DVec2::new(rng.random(), rng.random());
        let tries: u64 = (0..ACCEPTED)
            .map(|_| u64::from(sampler.sample_counting(&mut next).1))
            .sum();
        let measured = ACCEPTED as f64 / tries as f64;
        let analytic = RegularPolygon::rejection_acceptance_rate(n);
        let sigma = (analytic * (1.0 - analytic) / tries as f64).sqrt();
        out.push(CheckResult::exact(
            "aperture",
            format!("rejection-acceptance/n={n}"),
            (measured - analytic).abs() / sigma,
            5.0,
            format!("measured {measured:.6} vs analytic {analytic:.6} over {tries} tries (statistic in σ)"),
        ));
    }
}

/// The disk's own rejection sampler accepts every pair (acceptance exactly 1).
fn disk_rejection_sanity(out: &mut Vec<CheckResult>) {
    let sampler = RejectionSampler::new(Circle);
    let mut rng = keyed_rng(1, &[0xD15C]);
    let mut next = || DVec2::new(rng.random(), rng.random());
    let extra: u32 = (0..1000)
        .map(|_| sampler.sample_counting(&mut next).1 - 1)
        .sum();
    out.push(CheckResult::exact(
        "aperture",
        "rejection-acceptance/circle".into(),
        f64::from(extra),
        0.0,
        "rejected pairs for the disk itself (must be 0)".into(),
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::aperture::ApertureShape;

    #[test]
    fn every_case_has_a_valid_shape_and_the_twins_are_present() {
        let c = cases(0, 1);
        assert!(c.iter().filter(|c| c.kind == CheckKind::PowerTwin).count() >= 4);
        assert!(c.iter().all(|c| c.truth.area() > 0.0));
    }
}
