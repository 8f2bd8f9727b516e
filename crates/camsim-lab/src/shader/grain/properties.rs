//! The grain property tests, as data: each property of the seed's grain and each moment of the
//! Boolean model is a z-test against its documented value, run on the model (must pass) and on
//! its power twins (must be rejected; one per family sits near the threshold). The unit tests
//! and `camsim validate --suite shader` both run [`seed_grain_checks`] and
//! [`boolean_grain_checks`]; the report tables quote their p-values.

use super::boolean::{BooleanGrain, BooleanTwin, RadiusLaw};
use super::seed::{LuminanceCurve, SeedGrain, SpatialKey, TimeKey};
use crate::shader::hash::quality::two_sided_normal_p;
use camsim::stats::sidak::sidak;
use serde::Serialize;

/// What a check asserts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The model: passes when `p ≥ α`.
    Model,
    /// A broken variant: passes when `p < α`.
    Twin,
    /// A broken variant whose expected z is within a few units of the threshold.
    NearThresholdTwin,
}

/// One z-test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PropertyCheck {
    /// Family (`seed-grain`, `boolean-grain`).
    pub family: &'static str,
    /// Property tested.
    pub property: String,
    /// Variant (`model`, or the twin's name).
    pub variant: String,
    /// Role of the variant.
    pub role: Role,
    /// The z statistic (the largest |z| when a variant is tested at several settings).
    pub z: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// Šidák per-test level of the family.
    pub alpha: f64,
    /// Whether the check did what its role asks.
    pub passed: bool,
}

impl PropertyCheck {
    fn new(
        family: &'static str,
        property: &str,
        variant: &str,
        role: Role,
        z: f64,
        alpha: f64,
    ) -> Self {
        let p_value = two_sided_normal_p(z);
        let rejected = p_value < alpha;
        Self {
            family,
            property: property.to_owned(),
            variant: variant.to_owned(),
            role,
            z,
            p_value,
            alpha,
            passed: if role == Role::Model {
                !rejected
            } else {
                rejected
            },
        }
    }
}

/// Sizes of the grain checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct GrainCheckSize {
    /// Side of the flat test images of the seed grain, px.
    pub side: u32,
    /// Lattice points of the Boolean coverage and covariance tests.
    pub points: u32,
    /// Pixels of the Boolean variance test.
    pub pixels: u32,
    /// Monte Carlo offsets per Boolean pixel.
    pub samples: u32,
}

impl GrainCheckSize {
    /// The size the unit tests and the suite run (the near-threshold twins are tuned for it).
    pub const STANDARD: GrainCheckSize = GrainCheckSize {
        side: 512,
        points: 100_000,
        pixels: 3000,
        samples: 400,
    };
}

/// Tests per model in the seed family: 6 spatial lags, 3 frame lags, 6 luminance levels,
/// 3 mean levels.
pub const SEED_FAMILY_TESTS: usize = 18;
/// Tests per model in the Boolean family: coverage 3 levels × 2 laws, covariance 3 distances
/// × 2 laws, variance 2 laws.
pub const BOOLEAN_FAMILY_TESTS: usize = 14;

/// Grain offsets `c' − c` of a flat grey image (luminance `y`) at frame `frame`.
fn offsets(g: &SeedGrain, y: f32, side: u32, frame: u32) -> Vec<f64> {
    (0..side * side)
        .map(|i| {
            let (px, py) = (i % side, i / side);
            f64::from(g.apply([y; 3], px, py, side, side, frame)[1] - y)
        })
        .collect()
}

/// Sample correlation of paired values and its z = r·√n.
fn corr_z(pairs: impl Iterator<Item = (f64, f64)>) -> f64 {
    let (mut n, mut sa, mut sb, mut saa, mut sbb, mut sab) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (a, b) in pairs {
        n += 1.0;
        sa += a;
        sb += b;
        saa += a * a;
        sbb += b * b;
        sab += a * b;
    }
    let cov = sab / n - sa * sb / (n * n);
    let va = saa / n - (sa / n).powi(2);
    let vb = sbb / n - (sb / n).powi(2);
    if va <= 0.0 || vb <= 0.0 {
        return f64::INFINITY;
    }
    cov / (va * vb).sqrt() * n.sqrt()
}

fn worst(zs: &[f64]) -> f64 {
    zs.iter()
        .copied()
        .fold(0.0, |m: f64, z| if z.abs() > m.abs() { z } else { m })
}

/// Spatial-lag z statistics on a flat image: lags (1,0) (0,1) (1,1) (1,−1) (2,0) (0,2).
#[must_use]
pub fn spatial_zs(g: &SeedGrain, side: u32) -> Vec<f64> {
    let n = offsets(g, 0.25, side, 3);
    let s = i64::from(side);
    [(1, 0), (0, 1), (1, 1), (1, -1), (2, 0), (0, 2)]
        .iter()
        .map(|&(dx, dy)| {
            corr_z((0..s * s).filter_map(|i| {
                let (x, y) = (i % s, i / s);
                let (x2, y2) = (x + dx, y + dy);
                ((0..s).contains(&x2) && (0..s).contains(&y2))
                    .then(|| (n[i as usize], n[(y2 * s + x2) as usize]))
            }))
        })
        .collect()
}

/// Frame-lag z statistics: frames (5, 6), (5, 7), (5, 12).
#[must_use]
pub fn temporal_zs(g: &SeedGrain, side: u32) -> Vec<f64> {
    let a = offsets(g, 0.25, side, 5);
    [6, 7, 12]
        .iter()
        .map(|&f| {
            let b = offsets(g, 0.25, side, f);
            corr_z(a.iter().copied().zip(b.iter().copied()))
        })
        .collect()
}

/// Luminance levels of the variance test.
pub const LEVELS: [f32; 6] = [0.0, 0.1, 0.3, 0.5, 0.7, 0.9];

/// z of the sample variance of the offsets at each level of [`LEVELS`] against
/// `I²(1 − Y)²/12`, with `Var(s²) = (μ₄ − σ⁴)/n`, `μ₄ = a⁴/80` for uniform noise of width `a`.
#[must_use]
pub fn variance_zs(g: &SeedGrain, side: u32) -> Vec<f64> {
    let intensity = f64::from(g.intensity());
    // A fresh frame per level: the levels are independent samples, not one noise field rescaled.
    LEVELS
        .iter()
        .zip(11..)
        .map(|(&y, frame)| {
            let n = offsets(g, y, side / 2, frame);
            let m = n.len() as f64;
            let mean = n.iter().sum::<f64>() / m;
            let s2 = n.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (m - 1.0);
            let var = SeedGrain::model_variance(intensity, f64::from(y));
            let a = intensity * (1.0 - f64::from(y));
            let mu4 = a.powi(4) / 80.0;
            (s2 - var) / ((mu4 - var * var) / m).sqrt()
        })
        .collect()
}

/// z of the mean offset at luminance `y` against the documented bias, over a `2·side` square of
/// frame `frame`.
#[must_use]
pub fn mean_z(g: &SeedGrain, y: f32, side: u32, frame: u32) -> f64 {
    let intensity = f64::from(g.intensity());
    let n = offsets(g, y, 2 * side, frame);
    let m = n.len() as f64;
    let mean = n.iter().sum::<f64>() / m;
    let expect = SeedGrain::model_bias(intensity, f64::from(y));
    (mean - expect) / (SeedGrain::model_variance(intensity, f64::from(y)) / m).sqrt()
}

/// Every seed-grain check at intensity 0.1: the model and its twins (see the module docs).
#[must_use]
pub fn seed_grain_checks(size: GrainCheckSize) -> Vec<PropertyCheck> {
    let side = size.side;
    let alpha = sidak(1e-4, SEED_FAMILY_TESTS);
    let model = SeedGrain::new(0.1).expect("0.1 is a valid intensity");
    [
        spatial_rows(&model, side),
        temporal_rows(&model, side),
        variance_rows(&model, side),
        mean_rows(&model, side),
    ]
    .into_iter()
    .flatten()
    .flat_map(|row| row.checks(alpha))
    .collect()
}

/// One property of the seed grain under one variant, with its z statistics.
struct SeedRow {
    property: &'static str,
    variant: &'static str,
    role: Role,
    zs: Vec<f64>,
}

impl SeedRow {
    fn new(property: &'static str, variant: &'static str, role: Role, zs: Vec<f64>) -> Self {
        Self {
            property,
            variant,
            role,
            zs,
        }
    }

    /// The model is judged on every statistic; a twin on its worst, as one check.
    fn checks(self, alpha: f64) -> Vec<PropertyCheck> {
        const F: &str = "seed-grain";
        match self.role {
            Role::Model => self
                .zs
                .iter()
                .enumerate()
                .map(|(i, z)| {
                    let name = format!("{}[{i}]", self.property);
                    PropertyCheck::new(F, &name, self.variant, self.role, *z, alpha)
                })
                .collect(),
            _ => vec![PropertyCheck::new(
                F,
                self.property,
                self.variant,
                self.role,
                worst(&self.zs),
                alpha,
            )],
        }
    }
}

fn spatial_rows(model: &SeedGrain, side: u32) -> Vec<SeedRow> {
    const P: &str = "spatial autocorrelation";
    let uv = |grid_px| {
        model
            .with_spatial(SpatialKey::Uv { grid_px })
            .expect("grid > 0")
    };
    vec![
        SeedRow::new(P, "model", Role::Model, spatial_zs(model, side)),
        SeedRow::new(
            P,
            "uv-keyed (grid W/2)",
            Role::Twin,
            spatial_zs(&uv(side / 2), side),
        ),
        SeedRow::new(
            P,
            "uv-keyed (grid W − 7)",
            Role::NearThresholdTwin,
            spatial_zs(&uv(side - 7), side),
        ),
    ]
}

fn temporal_rows(model: &SeedGrain, side: u32) -> Vec<SeedRow> {
    const P: &str = "frame-to-frame correlation";
    let time = |t| model.with_time(t).expect("valid time key");
    let frozen = TimeKey::PartlyStatic {
        fraction: (7.0 / f64::from(side)) as f32,
    };
    vec![
        SeedRow::new(P, "model", Role::Model, temporal_zs(model, side)),
        SeedRow::new(
            P,
            "frame-constant",
            Role::Twin,
            temporal_zs(&time(TimeKey::Constant), side),
        ),
        SeedRow::new(
            P,
            "7/W of pixels frozen",
            Role::NearThresholdTwin,
            temporal_zs(&time(frozen), side),
        ),
    ]
}

fn variance_rows(model: &SeedGrain, side: u32) -> Vec<SeedRow> {
    const P: &str = "variance vs luminance";
    vec![
        SeedRow::new(P, "model", Role::Model, variance_zs(model, side)),
        SeedRow::new(
            P,
            "no luminance dependence",
            Role::Twin,
            variance_zs(&model.with_curve(LuminanceCurve::Flat), side),
        ),
        SeedRow::new(
            P,
            "curve (1 − Y)^1.005",
            Role::NearThresholdTwin,
            variance_zs(&model.with_curve(LuminanceCurve::Power(1.005)), side),
        ),
    ]
}

fn mean_rows(model: &SeedGrain, side: u32) -> Vec<SeedRow> {
    const P: &str = "mean preserved";
    let means = [0.1, 0.5, 0.9]
        .iter()
        .zip(21..)
        .map(|(&y, frame)| mean_z(model, y, side, frame))
        .collect();
    vec![
        SeedRow::new(P, "model", Role::Model, means),
        SeedRow::new(
            P,
            "clamped to [0, 1] (Y = 0.01)",
            Role::Twin,
            vec![mean_z(&model.with_clamp(true), 0.01, side, 21)],
        ),
        SeedRow::new(
            P,
            "8-bit grain texture (Y = 0.5)",
            Role::NearThresholdTwin,
            vec![mean_z(&model.with_quantized_noise(Some(8)), 0.5, side, 22)],
        ),
    ]
}

/// Radius laws of the Boolean checks: constant 0.1 px, log-normal mean 0.1 std 0.04 px.
#[must_use]
pub fn boolean_laws() -> [RadiusLaw; 2] {
    [
        RadiusLaw::Constant { radius_px: 0.1 },
        RadiusLaw::LogNormal {
            mean_px: 0.1,
            std_px: 0.04,
        },
    ]
}

fn boolean_model(law: RadiusLaw, samples: u32, twin: BooleanTwin) -> BooleanGrain {
    let mut g = BooleanGrain::new(law, 0.8, samples, 1.0, 2017).expect("valid Boolean settings");
    g.twin = twin;
    g
}

/// Points on a lattice 1.7 px apart (farther than 2·r_max + d: independent coverages).
fn lattice(i: u32) -> (f64, f64) {
    (
        f64::from(i % 300) * 1.7 + 0.31,
        f64::from(i / 300) * 1.7 + 0.17,
    )
}

/// z of the covered fraction at `m` lattice points of a flat grey `u` against `u`.
#[must_use]
pub fn coverage_z(g: &BooleanGrain, u: f64, m: u32) -> f64 {
    let grey = move |_: i64, _: i64| u;
    let k = (0..m)
        .filter(|&i| {
            let (x, y) = lattice(i);
            g.covered(x, y, 0, &grey)
        })
        .count() as f64;
    let mf = f64::from(m);
    (k / mf - u) / (u * (1.0 - u) / mf).sqrt()
}

/// z of the fraction of pairs `(p, p + (d, 0))` both uncovered against `truth`'s
/// `(1 − u)²·exp(λ·E[A(d)])`.
#[must_use]
pub fn covariance_z(g: &BooleanGrain, truth: &BooleanGrain, u: f64, d: f64, m: u32) -> f64 {
    let grey = move |_: i64, _: i64| u;
    let k = (0..m)
        .filter(|&i| {
            let (x, y) = lattice(i);
            !g.covered(x, y, 0, &grey) && !g.covered(x + d, y, 0, &grey)
        })
        .count() as f64;
    let q = (1.0 - u).powi(2) * (truth.lambda(u) * truth.expected_lens_area(d)).exp();
    let mf = f64::from(m);
    (k / mf - q) / (q * (1.0 - q) / mf).sqrt()
}

/// z of the sample variance of `n` independent flat-grey pixels (9 px apart) against `truth`'s
/// exact shared-offset pixel variance.
#[must_use]
pub fn variance_z(g: &BooleanGrain, truth: &BooleanGrain, u: f64, n: u32) -> f64 {
    let grey = move |_: i64, _: i64| u;
    let v: Vec<f64> = (0..n)
        .map(|i| g.pixel((i % 64) * 9, (i / 64) * 9, 0, &grey))
        .collect();
    let nf = f64::from(n);
    let mean = v.iter().sum::<f64>() / nf;
    let s2 = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0);
    let m4 = v.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / nf;
    let var = truth.pixel_variance(u);
    (s2 - var) / ((m4 - var * var) / nf).sqrt()
}

/// Every Boolean-model check (σ = 0.8 px): the model and its twins.
#[must_use]
pub fn boolean_grain_checks(size: GrainCheckSize) -> Vec<PropertyCheck> {
    const F: &str = "boolean-grain";
    let alpha = sidak(1e-4, BOOLEAN_FAMILY_TESTS);
    let mut out = Vec::new();
    for law in boolean_laws() {
        let name = match law {
            RadiusLaw::Constant { .. } => "constant r",
            RadiusLaw::LogNormal { .. } => "log-normal r",
        };
        let g = boolean_model(law, 1, BooleanTwin::None);
        for u in [0.2, 0.5, 0.8] {
            let z = coverage_z(&g, u, size.points / 2);
            out.push(PropertyCheck::new(
                F,
                &format!("coverage = u ({name}, u = {u})"),
                "model",
                Role::Model,
                z,
                alpha,
            ));
        }
        for d in [0.05, 0.1, 0.15] {
            let z = covariance_z(&g, &g, 0.5, d, size.points);
            out.push(PropertyCheck::new(
                F,
                &format!("covariance ({name}, d = {d} px)"),
                "model",
                Role::Model,
                z,
                alpha,
            ));
        }
        let gv = boolean_model(law, size.samples, BooleanTwin::None);
        let z = variance_z(&gv, &gv, 0.5, size.pixels);
        out.push(PropertyCheck::new(
            F,
            &format!("filtered variance ({name})"),
            "model",
            Role::Model,
            z,
            alpha,
        ));
    }
    let law = boolean_laws()[0];
    let truth = boolean_model(law, 1, BooleanTwin::None);
    let wrong = boolean_model(law, 1, BooleanTwin::LinearLambda);
    out.push(PropertyCheck::new(
        F,
        "coverage = u (u = 0.5)",
        "λ = u/(πE[r²])",
        Role::Twin,
        coverage_z(&wrong, 0.5, size.points / 2),
        alpha,
    ));
    let square = boolean_model(law, 1, BooleanTwin::SquareGrains);
    out.push(PropertyCheck::new(
        F,
        "covariance (d = 0.1 px)",
        "square grains of equal area",
        Role::NearThresholdTwin,
        covariance_z(&square, &truth, 0.5, 0.1, size.points),
        alpha,
    ));
    let truth_v = boolean_model(law, size.samples, BooleanTwin::None);
    let twice = boolean_model(law, size.samples, BooleanTwin::SigmaTwice);
    out.push(PropertyCheck::new(
        F,
        "filtered variance",
        "σ applied twice (reference pixel-wise path)",
        Role::Twin,
        variance_z(&twice, &truth_v, 0.5, size.pixels),
        alpha,
    ));
    out
}

/// The checks as a Markdown table.
#[must_use]
pub fn markdown(checks: &[PropertyCheck]) -> String {
    let mut s = String::from(
        "| family | property | variant | role | z | p | α (Šidák) | ok |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in checks {
        s.push_str(&format!(
            "| {} | {} | {} | {:?} | {:.2} | {:.2e} | {:.2e} | {} |\n",
            c.family,
            c.property,
            c.variant,
            c.role,
            c.z,
            c.p_value,
            c.alpha,
            if c.passed { "yes" } else { "**NO**" }
        ));
    }
    s
}
