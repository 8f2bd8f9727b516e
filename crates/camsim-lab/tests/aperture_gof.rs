//! Goodness-of-fit tier for the aperture samplers: χ² against the exact uniform density, fixed
//! seeds, family-wise α = 1e-4 Šidák-corrected over every test in this file. Each uniform test
//! has a power twin that runs the same harness on a known-wrong sampler and asserts rejection.

use camsim::sampling::aperture::{
    Aperture, ApertureSampler, ApertureShape, ApertureSpec, Circle, ConvexPolygon, FanSampler,
    PolarLinearDisk, RegularPolygon, RejectionSampler, RoundedPolygon, SamplerMethod, ShapeSpec,
};
use camsim::sampling::rng::keyed_rng;
use camsim::stats::chi2::{Chi2Config, Chi2Outcome, Chi2Verdict, chi2_uniform_2d};
use camsim::stats::ks::{KsOutcome, two_level};
use camsim_lab::validate::twins::{PowerRadiusDisk, RadialWarp, WeightedFan};
use glam::DVec2;

/// Upper bound on the number of tests in this file (67 today: uniform tests, power twins, the
/// near-threshold twins and their half-strength copies, the two-level tests), for the Šidák
/// correction; rounding up only makes each test stricter.
const FAMILY: usize = 72;
/// Samples per test: ~250 per cell at resolution 31.
const N: usize = 200_000;

fn config(label: &str) -> Chi2Config {
    Chi2Config {
        resolution: 31,
        alpha: 1e-4,
        test_count: FAMILY,
        label: label.into(),
        // Failing tables and heat maps (every twin's) land here for a person to look at.
        dump_dir: Some(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("chi2-failures")),
        ..Chi2Config::default()
    }
}

fn draw(sampler: &dyn ApertureSampler, n: usize, seed: u64) -> Vec<DVec2> {
    let mut rng = keyed_rng(seed, &[0xA9E7]);
    (0..n).map(|_| sampler.sample(&mut rng)).collect()
}

fn test_sampler(
    shape: &dyn ApertureShape,
    sampler: &dyn ApertureSampler,
    seed: u64,
    label: &str,
) -> Chi2Outcome {
    chi2_uniform_2d(shape, &draw(sampler, N, seed), &config(label)).expect("harness runs")
}

fn assert_uniform(out: &Chi2Outcome) {
    assert!(
        out.passed,
        "{}: {:?} (X² = {}, dof = {}, p = {:e}, α₁ = {:e})",
        out.label, out.verdict, out.statistic, out.dof, out.p_value, out.alpha_per_test
    );
}

/// A power twin: the χ² *statistic* must reject (p < α₁). A domain rejection, or a harness that
/// could not compute a statistic, does not count.
fn assert_rejected(out: &Chi2Outcome) {
    assert_eq!(
        out.verdict,
        Chi2Verdict::Rejected,
        "power twin {}: not rejected by the statistic (p = {:e}, α₁ = {:e})",
        out.label,
        out.p_value,
        out.alpha_per_test
    );
}

/// A domain twin: the harness must refuse the samples (outside the shape, or in cells the shape
/// does not touch) before any statistic is computed. Reported apart from power twins because it
/// says nothing about the statistic's power.
fn assert_domain_rejected(out: &Chi2Outcome) {
    assert!(
        matches!(
            out.verdict,
            Chi2Verdict::OutsideDomain { .. } | Chi2Verdict::SamplesInZeroPdfCells { .. }
        ),
        "domain twin {}: {:?}",
        out.label,
        out.verdict
    );
}

fn aperture(shape: ShapeSpec, squeeze: f64) -> Aperture {
    Aperture::new(&ApertureSpec { shape, squeeze }).expect("valid aperture")
}

fn polygon(blades: u32, rotation_deg: f64, squeeze: f64) -> Aperture {
    Aperture::regular_polygon(blades, rotation_deg, squeeze).expect("valid aperture")
}

fn irregular() -> ShapeSpec {
    ShapeSpec::Convex {
        vertices: vec![
            [0.9, -0.3],
            [0.7, 0.6],
            [-0.2, 0.95],
            [-0.8, 0.1],
            [-0.4, -0.7],
        ],
    }
}

// ---- disk ----------------------------------------------------------------------------------

#[test]
fn polar_sqrt_disk_is_uniform() {
    let a = Aperture::circle();
    assert_uniform(&test_sampler(
        &a,
        a.sampler(SamplerMethod::Polar).unwrap().as_ref(),
        11,
        "polar",
    ));
}

#[test]
fn twin_polar_linear_radius_is_rejected() {
    let out = test_sampler(&Circle, &PolarLinearDisk, 11, "twin-polar-linear");
    assert_rejected(&out);
}

#[test]
fn concentric_disk_is_uniform() {
    let a = Aperture::circle();
    assert_uniform(&test_sampler(
        &a,
        a.sampler(SamplerMethod::Concentric).unwrap().as_ref(),
        12,
        "concentric",
    ));
}

/// A concentric map that forgets Shirley–Chiu's equal-area wedge law: θ = (π/4)·(b/a)³.
#[derive(Debug)]
struct BrokenConcentric;
impl ApertureSampler for BrokenConcentric {
    fn name(&self) -> &'static str {
        "broken-concentric"
    }
    fn sample_with(&self, next: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next()).unwrap()
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let a = 2.0 * u - DVec2::ONE;
        let (r, theta) = if a.x.abs() > a.y.abs() {
            (a.x, std::f64::consts::FRAC_PI_4 * (a.y / a.x).powi(3))
        } else {
            (
                a.y,
                std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_4 * (a.x / a.y).powi(3),
            )
        };
        Some(r * DVec2::new(theta.cos(), theta.sin()))
    }
}

#[test]
fn twin_concentric_with_wrong_angle_law_is_rejected() {
    let out = test_sampler(&Circle, &BrokenConcentric, 12, "twin-concentric-angle");
    assert_rejected(&out);
}

#[test]
fn squeezed_disk_is_uniform() {
    for (k, squeeze) in [0.6, 1.7].into_iter().enumerate() {
        let a = aperture(ShapeSpec::Circle, squeeze);
        let s = a.sampler(SamplerMethod::Concentric).unwrap();
        assert_uniform(&test_sampler(
            &a,
            s.as_ref(),
            13 + k as u64,
            &format!("concentric-squeeze-{squeeze}"),
        ));
    }
}

#[test]
fn domain_twin_squeeze_on_wrong_axis_is_refused() {
    // Samples squeezed in x (Cycles) tested against the same ratio applied to y instead.
    let a = aperture(ShapeSpec::Circle, 1.7);
    let samples: Vec<DVec2> = draw(
        a.sampler(SamplerMethod::Concentric).unwrap().as_ref(),
        N,
        15,
    )
    .into_iter()
    .map(|p| DVec2::new(p.y, p.x))
    .collect();
    let out = chi2_uniform_2d(&a, &samples, &config("twin-squeeze-axis")).unwrap();
    assert_domain_rejected(&out);
}

// ---- polygons ------------------------------------------------------------------------------

/// (blades, rotation °, squeeze): a spread over n = 3..12.
const POLYGONS: [(u32, f64, f64); 6] = [
    (3, 0.0, 1.0),
    (5, 17.0, 1.0),
    (6, 0.0, 1.33),
    (8, 22.5, 0.75),
    (9, -40.0, 1.0),
    (12, 5.0, 2.0),
];

#[test]
fn rejection_over_regular_polygons_is_uniform() {
    for (k, &(n, rot, sq)) in POLYGONS.iter().enumerate() {
        let a = polygon(n, rot, sq);
        let s = a.sampler(SamplerMethod::Rejection).unwrap();
        assert_uniform(&test_sampler(
            &a,
            s.as_ref(),
            100 + k as u64,
            &format!("rejection-n{n}-rot{rot}-sq{sq}"),
        ));
    }
}

#[test]
fn fan_over_regular_polygons_is_uniform() {
    for (k, &(n, rot, sq)) in POLYGONS.iter().enumerate() {
        let a = polygon(n, rot, sq);
        let s = a.sampler(SamplerMethod::Fan).unwrap();
        assert_uniform(&test_sampler(
            &a,
            s.as_ref(),
            200 + k as u64,
            &format!("fan-n{n}-rot{rot}-sq{sq}"),
        ));
    }
}

#[test]
fn rejection_and_fan_over_irregular_convex_polygon_are_uniform() {
    let a = aperture(irregular(), 1.25);
    for (k, m) in [SamplerMethod::Rejection, SamplerMethod::Fan]
        .into_iter()
        .enumerate()
    {
        let s = a.sampler(m).unwrap();
        assert_uniform(&test_sampler(
            &a,
            s.as_ref(),
            300 + k as u64,
            &format!("convex-{}", m.name()),
        ));
    }
}

#[test]
fn map_uniform_with_sobol_points_is_uniform() {
    // The renderer feeds Owen-scrambled Sobol pairs into `map_uniform`; stratified points must
    // pass too (they fit better than random ones, so p is large). sobol_burley indices must stay
    // below 2^16 per seed.
    let a = polygon(7, 3.0, 1.1);
    let samples: Vec<DVec2> = (0..1u32 << 16)
        .map(|i| {
            let u = DVec2::new(
                f64::from(sobol_burley::sample(i, 0, 7)),
                f64::from(sobol_burley::sample(i, 1, 7)),
            );
            a.map_uniform(u)
        })
        .collect();
    assert_uniform(&chi2_uniform_2d(&a, &samples, &config("map-uniform-sobol")).unwrap());
}

#[test]
fn domain_twin_polygon_rotated_by_half_a_blade_step_is_refused() {
    for (k, &(n, rot, sq)) in POLYGONS.iter().enumerate() {
        let truth = polygon(n, rot, sq);
        let rotated = polygon(n, rot + 180.0 / f64::from(n), sq);
        let s = rotated.sampler(SamplerMethod::Fan).unwrap();
        let out = test_sampler(
            &truth,
            s.as_ref(),
            400 + k as u64,
            &format!("twin-half-step-n{n}"),
        );
        assert_domain_rejected(&out);
    }
}

#[test]
fn domain_twin_hexagon_tested_as_heptagon_is_refused() {
    let hexagon = polygon(6, 0.0, 1.0);
    let heptagon = polygon(7, 0.0, 1.0);
    for (k, m) in [SamplerMethod::Rejection, SamplerMethod::Fan]
        .into_iter()
        .enumerate()
    {
        let s = hexagon.sampler(m).unwrap();
        let out = test_sampler(
            &heptagon,
            s.as_ref(),
            500 + k as u64,
            &format!("twin-hex-as-hept-{}", m.name()),
        );
        assert_domain_rejected(&out);
    }
}

/// Fan sampling with a linear radial law `s = u'` instead of `sqrt(u')`.
#[derive(Debug)]
struct LinearFan(FanSampler);
impl ApertureSampler for LinearFan {
    fn name(&self) -> &'static str {
        "linear-fan"
    }
    fn sample_with(&self, next: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next()).unwrap()
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        // Squaring u' inside the triangle-local coordinate undoes the sqrt warp of the fan.
        let n = self.0.polygon().len() as f64;
        let k = (u.x * n).floor().min(n - 1.0);
        let u_prime = u.x * n - k;
        self.0.map(DVec2::new((k + u_prime * u_prime) / n, u.y))
    }
}

#[test]
fn twin_fan_with_linear_radius_is_rejected() {
    let hex = RegularPolygon::new(6, 0.0).unwrap();
    let broken = LinearFan(FanSampler::new(hex.polygon().clone()));
    let out = test_sampler(&hex, &broken, 600, "twin-fan-linear-radius");
    assert_rejected(&out);
}

/// Fan sampling of an irregular polygon that picks triangles with equal probability instead of
/// in proportion to their areas: every sample is inside, only the density is wrong.
#[derive(Debug)]
struct EqualWeightFan(ConvexPolygon);
impl ApertureSampler for EqualWeightFan {
    fn name(&self) -> &'static str {
        "equal-weight-fan"
    }
    fn sample_with(&self, next: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next()).unwrap()
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let v = self.0.vertices();
        let n = v.len();
        let c = v.iter().copied().sum::<DVec2>() / n as f64;
        let k = ((u.x * n as f64) as usize).min(n - 1);
        let s = (u.x * n as f64 - k as f64).sqrt();
        let (a, b) = self.0.edge(k);
        Some(c + s * (a - c) + s * u.y * (b - a))
    }
}

#[test]
fn twin_fan_with_equal_triangle_weights_is_rejected() {
    let a = aperture(irregular(), 1.0);
    let broken = EqualWeightFan(a.polygon().unwrap().clone());
    let out = test_sampler(&a, &broken, 700, "twin-fan-equal-weights");
    assert_rejected(&out);
}

// ---- rounded blades ------------------------------------------------------------------------

#[test]
fn rejection_over_rounded_polygons_is_uniform() {
    for (k, (n, rot, roundness)) in [(6, 0.0, 0.5), (5, 0.4, 0.2), (9, -0.1, 0.9)]
        .into_iter()
        .enumerate()
    {
        let shape = RoundedPolygon::new(n, rot, roundness).unwrap();
        let sampler = RejectionSampler::new(shape.clone());
        assert_uniform(&test_sampler(
            &shape,
            &sampler,
            1000 + k as u64,
            &format!("rounded-n{n}-r{roundness}"),
        ));
    }
}

fn rounded(blades: u32, rotation_deg: f64, roundness: f64, squeeze: f64) -> Aperture {
    aperture(
        ShapeSpec::Rounded {
            blades,
            rotation_deg,
            roundness,
        },
        squeeze,
    )
}

#[test]
fn curved_fan_over_rounded_polygons_is_uniform() {
    for (k, (n, rot, roundness, sq)) in [
        (6, 0.0, 0.5, 1.0),
        (5, 20.0, 0.2, 1.3),
        (9, -5.0, 0.9, 0.8),
        (12, 0.0, 0.01, 1.0),
    ]
    .into_iter()
    .enumerate()
    {
        let a = rounded(n, rot, roundness, sq);
        let s = a.sampler(SamplerMethod::Fan).unwrap();
        assert_uniform(&test_sampler(
            &a,
            s.as_ref(),
            1100 + k as u64,
            &format!("rounded-fan-n{n}-r{roundness}"),
        ));
    }
}

/// The curved-sector fan with a linear radial law (`u2` instead of `sqrt(u2)`): all inside.
#[derive(Debug)]
struct LinearRadiusRoundedFan(Aperture);
impl ApertureSampler for LinearRadiusRoundedFan {
    fn name(&self) -> &'static str {
        "linear-radius-rounded-fan"
    }
    fn sample_with(&self, next: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next()).unwrap()
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        Some(self.0.map_uniform(DVec2::new(u.x, u.y * u.y)))
    }
}

#[test]
fn twin_curved_fan_with_linear_radius_is_rejected_and_wrong_roundness_refused() {
    let a = rounded(6, 0.0, 0.5, 1.0);
    let out = test_sampler(
        &a,
        &LinearRadiusRoundedFan(a.clone()),
        1110,
        "twin-rounded-fan-linear-radius",
    );
    assert_rejected(&out);
    let rounder = rounded(6, 0.0, 0.7, 1.0);
    let s = rounder.sampler(SamplerMethod::Fan).unwrap();
    // Rounder blades bulge out of the true shape: a domain twin.
    let out = test_sampler(&a, s.as_ref(), 1111, "twin-rounded-wrong-roundness");
    assert_domain_rejected(&out);
}

#[test]
fn twin_sharp_and_rounded_blades_are_told_apart() {
    let rounded = RoundedPolygon::new(6, 0.0, 0.5).unwrap();
    let sharp = RegularPolygon::new(6, 0.0).unwrap();
    // Sharp samples are all inside the rounded shape; only the empty segments give them away.
    let out = test_sampler(
        &rounded,
        &RejectionSampler::new(sharp.clone()),
        1010,
        "twin-sharp-as-rounded",
    );
    assert_rejected(&out);
    let out = test_sampler(
        &sharp,
        &RejectionSampler::new(rounded),
        1011,
        "twin-rounded-as-sharp",
    );
    // Rounded samples leave the sharp hexagon: a domain twin.
    assert_domain_rejected(&out);
}

/// Cycles' `regular_polygon_sample` law, re-derived: corner `k = floor(u1·n)`, then a point of
/// the triangle (origin, angle −π/n, angle +π/n) rotated by `β + 2πk/n`.
fn cycles_polygon_point(n: u32, beta: f64, u: DVec2) -> DVec2 {
    let nf = f64::from(n);
    let k = (u.x * nf).floor();
    let s = (u.x * nf - k).sqrt();
    let (wa, wb) = (1.0 - s, u.y * s); // weights of the vertices at +π/n and −π/n
    let half = std::f64::consts::PI / nf;
    let local = DVec2::new((wa + wb) * half.cos(), (wa - wb) * half.sin());
    let rot = beta + 2.0 * half * k;
    DVec2::from_angle(rot).rotate(local)
}

#[test]
fn cycles_polygon_convention_matches_from_cycles() {
    let (n, beta) = (5, 0.3);
    let mut rng = keyed_rng(900, &[]);
    let samples: Vec<DVec2> = (0..N)
        .map(|_| {
            use rand::RngExt;
            cycles_polygon_point(n, beta, DVec2::new(rng.random(), rng.random()))
        })
        .collect();
    let ours = RegularPolygon::from_cycles(n, beta).unwrap();
    assert_uniform(&chi2_uniform_2d(&ours, &samples, &config("cycles-convention")).unwrap());
    // Twin: reading Cycles' bladesrotation as camsim's rotation (forgetting the π/n) fails.
    let naive = RegularPolygon::new(n, beta).unwrap();
    let out = chi2_uniform_2d(&naive, &samples, &config("twin-cycles-convention")).unwrap();
    assert_domain_rejected(&out);
}

#[test]
fn rejection_acceptance_rate_matches_analytic() {
    // Measured acceptance = accepted / tries over 100k accepted points; within 5σ of A/π.
    const ACCEPTED: usize = 100_000;
    println!("n  analytic  measured  tries");
    for n in 3..=12 {
        let hex = RegularPolygon::new(n, 0.0).unwrap();
        let sampler = RejectionSampler::new(hex.clone());
        let mut rng = keyed_rng(800 + u64::from(n), &[]);
        let mut next = || {
            use rand::RngExt;
            DVec2::new(rng.random(), rng.random())
        };
        let tries: u64 = (0..ACCEPTED)
            .map(|_| u64::from(sampler.sample_counting(&mut next).1))
            .sum();
        let measured = ACCEPTED as f64 / tries as f64;
        let analytic = RegularPolygon::rejection_acceptance_rate(n);
        assert!((sampler.acceptance_rate() - analytic).abs() < 1e-14);
        let sigma = (analytic * (1.0 - analytic) / tries as f64).sqrt();
        println!("{n:2} {analytic:.6} {measured:.6} {tries}");
        assert!(
            (measured - analytic).abs() < 5.0 * sigma,
            "n={n}: {measured} vs {analytic}"
        );
    }
}

// ---- near-threshold power twins ------------------------------------------------------------
//
// One per goodness-of-fit family. Every sample of each twin lies inside the true shape, so the
// harness's domain check passes and only the χ² statistic can reject. The error is set near the
// detection threshold at this file's N and α₁: the statistic must reject the twin at deviation
// `d`, and must *not* reject the same construction at `d/2` with the same seed, so the threshold
// of the test lies in (d/2, d]. The measured power over 16 seeds is in `papers/chi2-harness.md`.

/// A twin and its half-strength copy, run on one seed.
fn near_threshold_twin(
    family: &str,
    truth: &dyn ApertureShape,
    broken: impl Fn(f64) -> Box<dyn ApertureSampler>,
    deviation: f64,
    seed: u64,
) {
    let full = test_sampler(
        truth,
        broken(deviation).as_ref(),
        seed,
        &format!("near-{family}"),
    );
    let half = test_sampler(
        truth,
        broken(0.5 * deviation).as_ref(),
        seed,
        &format!("near-{family}-half"),
    );
    for (what, o) in [("d", &full), ("d/2", &half)] {
        println!(
            "near-threshold twin {family} at {what} = {}: X² = {:.1}, dof = {}, N = {}, p = {:.3e}, \
             α₁ = {:.3e}",
            if what == "d" {
                deviation
            } else {
                0.5 * deviation
            },
            o.statistic,
            o.dof,
            o.sample_count,
            o.p_value,
            o.alpha_per_test
        );
    }
    assert_rejected(&full);
    assert!(
        half.verdict == Chi2Verdict::Pass,
        "{family}: the half-strength twin is rejected too (p = {:e}): the twin is not near the \
         threshold",
        half.p_value
    );
}

// The deviations, with the noncentrality λ = N·Σ (q − p)²/p of the χ² statistic computed from
// the twins' exact densities on the 31 × 31 grid (dof ≈ 680–800; at α₁ ≈ 1.4e-6 the test has
// 50 % power at λ ≈ 210): the twins sit at λ ≈ 450–560 (power ≈ 1), their halves at λ ≈ 110–140
// (power ≤ 0.05). `u^0.53` and 3 % fan weights (the examples) are at λ ≈ 713 and 162.

/// Disk: the polar map with `r = u^(1/2 + d)`: λ ≈ 495 at d = 0.025, 124 at d/2.
const NEAR_DISK_EXPONENT_ERROR: f64 = 0.025;
/// Polygon and convex: fan triangle weights alternately `1 ± d` of their areas: λ ≈ 450 (hexagon)
/// and 425 (pentagon) at d = 0.05, 112 and 106 at d/2.
const NEAR_FAN_WEIGHT_ERROR: f64 = 0.05;
/// Rounded blades: the curved fan's radial uniform raised to `1 + d`, i.e. the sector's radius law
/// `u^(1/2 + d/2)`: the disk twin's error on a smaller shape.
const NEAR_ROUNDED_WARP: f64 = 0.05;
/// Squeeze: samples of squeeze `s·(1 + d)` (narrower, inside the true shape) tested as `s`; the
/// rim cells lose mass: λ ≈ 360 at d = 0.008, 90 at d/2. (At d = 0.01, λ ≈ 560, the half-strength
/// copy, λ ≈ 140, was rejected on this seed: p = 1.2e-6 against α₁ = 1.4e-6.)
const NEAR_SQUEEZE_ERROR: f64 = 0.008;

#[test]
fn near_threshold_twin_disk_radius_exponent() {
    near_threshold_twin(
        "disk",
        &Circle,
        |d| Box::new(PowerRadiusDisk { exponent: 0.5 + d }),
        NEAR_DISK_EXPONENT_ERROR,
        1200,
    );
}

#[test]
fn near_threshold_twin_polygon_fan_weights() {
    let hex = RegularPolygon::new(6, 0.0).unwrap();
    near_threshold_twin(
        "polygon",
        &hex,
        |d| Box::new(WeightedFan::new(hex.polygon(), d)),
        NEAR_FAN_WEIGHT_ERROR,
        1201,
    );
}

#[test]
fn near_threshold_twin_convex_fan_weights() {
    let a = aperture(irregular(), 1.0);
    let polygon = a.polygon().unwrap().clone();
    near_threshold_twin(
        "convex",
        &a,
        |d| Box::new(WeightedFan::new(&polygon, d)),
        NEAR_FAN_WEIGHT_ERROR,
        1202,
    );
}

#[test]
fn near_threshold_twin_squeezed_convex_fan_weights() {
    // validate's pentagon twin: squeeze 1.25, the fan on the unsqueezed polygon (built from the
    // squeezed vertices it was rescaled to unit circumradius and left the shape).
    let a = aperture(irregular(), 1.25);
    near_threshold_twin(
        "squeezed convex",
        &a,
        |d| Box::new(WeightedFan::for_aperture(&a, d).unwrap()),
        NEAR_FAN_WEIGHT_ERROR,
        1205,
    );
}

#[test]
fn near_threshold_twin_rounded_radial_warp() {
    let a = rounded(7, 10.0, 0.5, 1.0);
    near_threshold_twin(
        "rounded",
        &a,
        |d| {
            Box::new(RadialWarp {
                aperture: a.clone(),
                exponent: 1.0 + d,
            })
        },
        NEAR_ROUNDED_WARP,
        1203,
    );
}

#[test]
fn near_threshold_twin_squeeze_ratio() {
    let squeeze = 1.5;
    let a = aperture(ShapeSpec::Circle, squeeze);
    near_threshold_twin(
        "squeeze",
        &a,
        |d| {
            aperture(ShapeSpec::Circle, squeeze * (1.0 + d))
                .sampler(SamplerMethod::Concentric)
                .unwrap()
        },
        NEAR_SQUEEZE_ERROR,
        1204,
    );
}

// ---- two-level tests -----------------------------------------------------------------------
//
// Per sampler family, K = 64 seeds of N = 20 000 samples each; the K χ² p-values are tested
// against U(0, 1) by KS. A harness whose p-values are not uniform under a correct sampler (a
// wrong dof, a biased expected count) fails here even where every single test passes, and so
// does a sampler that is slightly wrong on every seed (the twin below).

const TWO_LEVEL_SEEDS: u64 = 64;
const TWO_LEVEL_N: usize = 20_000;

fn two_level_chi2(
    truth: &dyn ApertureShape,
    sampler: &dyn ApertureSampler,
    base: u64,
) -> KsOutcome {
    let seeds: Vec<u64> = (0..TWO_LEVEL_SEEDS).map(|k| base + k).collect();
    let quiet = Chi2Config {
        dump_dir: None,
        ..config("two-level")
    };
    let alpha1 = quiet_alpha1();
    two_level(
        &seeds,
        |seed| {
            let o = chi2_uniform_2d(truth, &draw(sampler, TWO_LEVEL_N, seed), &quiet)
                .expect("harness runs");
            assert!(
                matches!(o.verdict, Chi2Verdict::Pass | Chi2Verdict::Rejected),
                "two-level seed {seed}: {:?}",
                o.verdict
            );
            Ok(o.p_value)
        },
        alpha1,
    )
    .expect("KS runs")
}

/// The file's per-test level (Šidák over `FAMILY`).
fn quiet_alpha1() -> f64 {
    camsim::stats::sidak::sidak(1e-4, FAMILY)
}

#[test]
fn two_level_every_sampler_family() {
    let circle = Aperture::circle();
    let hex = polygon(6, 0.0, 1.0);
    let convex = aperture(irregular(), 1.25);
    let round = rounded(7, 10.0, 0.5, 1.0);
    let squeezed = aperture(ShapeSpec::Circle, 1.5);
    let families: [(&str, &Aperture, SamplerMethod); 9] = [
        ("disk/polar", &circle, SamplerMethod::Polar),
        ("disk/concentric", &circle, SamplerMethod::Concentric),
        ("polygon/rejection", &hex, SamplerMethod::Rejection),
        ("polygon/fan", &hex, SamplerMethod::Fan),
        ("convex/rejection", &convex, SamplerMethod::Rejection),
        ("convex/fan", &convex, SamplerMethod::Fan),
        ("rounded/rejection", &round, SamplerMethod::Rejection),
        ("rounded/fan", &round, SamplerMethod::Fan),
        ("squeeze/concentric", &squeezed, SamplerMethod::Concentric),
    ];
    for (k, (family, truth, method)) in families.into_iter().enumerate() {
        let sampler = truth.sampler(method).unwrap();
        let out = two_level_chi2(truth, sampler.as_ref(), 20_000 + 1000 * k as u64);
        println!(
            "two-level {family}: KS D = {:.4} over {} p-values, p = {:.3e}",
            out.statistic, out.n, out.p_value
        );
        assert!(out.passed, "two-level {family}: {out:?}");
    }
}

#[test]
fn two_level_twin_disk_exponent_caught_where_single_runs_pass() {
    // r = u^0.53 at N = 20 000 (λ ≈ 71, a 1.8σ shift of X²): single runs pass at α₁, their
    // p-values pile up near 0.
    let wrong = PowerRadiusDisk { exponent: 0.53 };
    let single_passes = (0..TWO_LEVEL_SEEDS)
        .filter(|k| {
            let o = chi2_uniform_2d(
                &Circle,
                &draw(&wrong, TWO_LEVEL_N, 30_000 + k),
                &Chi2Config {
                    dump_dir: None,
                    ..config("two-level-twin-single")
                },
            )
            .unwrap();
            o.verdict == Chi2Verdict::Pass
        })
        .count();
    let out = two_level_chi2(&Circle, &wrong, 30_000);
    println!(
        "two-level twin disk u^0.53: {single_passes} of {TWO_LEVEL_SEEDS} single runs pass; KS D \
         = {:.4}, p = {:.3e}",
        out.statistic, out.p_value
    );
    assert!(
        single_passes as u64 > TWO_LEVEL_SEEDS / 2,
        "{single_passes}"
    );
    assert!(!out.passed, "{out:?}");
}
