//! Samplers that map uniform `[0,1)²` onto an aperture shape.
//!
//! One trait, one test suite (`tests/aperture_gof.rs`, `src/sampling/aperture/props_tests.rs`). Derivations:
//! `papers/shirley-chiu-1997-concentric.md`, `papers/aperture-polygons.md`.

use super::polygon::ConvexPolygon;
use super::shape::ApertureShape;
use glam::DVec2;
use rand::{Rng, RngExt};
use std::f64::consts::{FRAC_PI_4, PI, TAU};

/// A sampler of points uniformly distributed over an aperture shape (unit circumradius).
///
/// All samplers share this trait and one test suite. Bijective samplers implement
/// [`ApertureSampler::map`] for a single uniform pair; rejection samplers draw as many pairs as
/// they need from `next_uniform`.
pub trait ApertureSampler: Send + Sync + std::fmt::Debug {
    /// Short name used in reports and the CLI (`polar`, `concentric`, `rejection`, `fan`).
    fn name(&self) -> &'static str;

    /// Draw one point, pulling uniform pairs in `[0,1)²` from `next_uniform` as needed.
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2;

    /// Map one uniform pair to a point, or `None` if this sampler cannot (rejection).
    fn map(&self, u: DVec2) -> Option<DVec2>;

    /// Inverse of [`ApertureSampler::map`] where it exists: `invert(map(u)) ≈ u`.
    fn invert(&self, _p: DVec2) -> Option<DVec2> {
        None
    }

    /// Draw one point from a seeded generator.
    fn sample(&self, rng: &mut dyn Rng) -> DVec2 {
        self.sample_with(&mut || DVec2::new(rng.random(), rng.random()))
    }
}

/// Uniform disk by the polar map `r = sqrt(u1)`, `φ = 2π u2` (the seed's method).
///
/// Density: the radial cdf is `P(r ≤ ρ) = ρ²` = area fraction, so `p(x) = 1/π`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PolarDisk;

impl ApertureSampler for PolarDisk {
    fn name(&self) -> &'static str {
        "polar"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        let u = next_uniform();
        polar(u.x.sqrt(), u.y)
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        Some(polar(u.x.sqrt(), u.y))
    }
    fn invert(&self, p: DVec2) -> Option<DVec2> {
        Some(DVec2::new(p.length_squared(), unit_angle(p)))
    }
}

/// **Deliberately wrong** disk sampler `r = u1`, `φ = 2π u2`, kept for power twins.
///
/// Its density is `p(x) = 1/(2π|x|)`: it piles samples up at the centre. The χ² harness must
/// reject it; if it ever passes, the harness has lost its power.
#[derive(Debug, Clone, Copy, Default)]
pub struct PolarLinearDisk;

impl ApertureSampler for PolarLinearDisk {
    fn name(&self) -> &'static str {
        "polar-linear"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        let u = next_uniform();
        polar(u.x, u.y)
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        Some(polar(u.x, u.y))
    }
    fn invert(&self, p: DVec2) -> Option<DVec2> {
        Some(DVec2::new(p.length(), unit_angle(p)))
    }
}

#[inline]
fn polar(r: f64, u_angle: f64) -> DVec2 {
    let (s, c) = (TAU * u_angle).sin_cos();
    DVec2::new(r * c, r * s)
}

/// Angle of `p` as a fraction of a turn in `[0, 1)`.
#[inline]
fn unit_angle(p: DVec2) -> f64 {
    let t = p.y.atan2(p.x).rem_euclid(TAU) / TAU;
    if t >= 1.0 { 0.0 } else { t }
}

/// Uniform disk by Shirley & Chiu's (1997) concentric map, as Mitsuba 3, pbrt-v4 and Cycles use.
///
/// `a = 2u − 1`; if `|a.x| > |a.y|`: `r = a.x`, `θ = (π/4)·a.y/a.x`, else `r = a.y`,
/// `θ = π/2 − (π/4)·a.x/a.y`; point `r(cos θ, sin θ)`. Area-preserving, so `p(x) = 1/π`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ConcentricDisk;

impl ApertureSampler for ConcentricDisk {
    fn name(&self) -> &'static str {
        "concentric"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        concentric(next_uniform())
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        Some(concentric(u))
    }
    fn invert(&self, p: DVec2) -> Option<DVec2> {
        Some(concentric_inverse(p))
    }
}

fn concentric(u: DVec2) -> DVec2 {
    let a = 2.0 * u - DVec2::ONE;
    if a == DVec2::ZERO {
        return DVec2::ZERO;
    }
    let (r, theta) = if a.x.abs() > a.y.abs() {
        (a.x, FRAC_PI_4 * (a.y / a.x))
    } else {
        (a.y, PI / 2.0 - FRAC_PI_4 * (a.x / a.y))
    };
    r * DVec2::new(theta.cos(), theta.sin())
}

/// Inverse of the concentric map: in the left/right wedges `a.x = ±|p|`, `θ = atan(y/x)`,
/// `a.y = a.x·θ/(π/4)`; in the top/bottom wedges `a.y = ±|p|`, `a.x = a.y·atan(x/y)/(π/4)`.
fn concentric_inverse(p: DVec2) -> DVec2 {
    let r = p.length();
    if r == 0.0 {
        return DVec2::splat(0.5);
    }
    let a = if p.x.abs() > p.y.abs() {
        let ax = r.copysign(p.x);
        DVec2::new(ax, ax * (p.y / p.x).atan() / FRAC_PI_4)
    } else {
        let ay = r.copysign(p.y);
        DVec2::new(ay * (p.x / p.y).atan() / FRAC_PI_4, ay)
    };
    (a + DVec2::ONE) * 0.5
}

/// Uniform over any shape inside the unit disk by rejection from the disk (the seed's method):
/// draw `x = sqrt(u1)(cos 2πu2, sin 2πu2)`, accept if `x ∈ shape`.
///
/// Accepted points are uniform over the shape, `p(x) = 1/A`. Acceptance rate `A/π`; for a regular
/// `n`-gon `(n/2π)·sin(2π/n)` (`RegularPolygon::rejection_acceptance_rate`). It loops until a
/// pair is accepted, so the uniform source must keep producing fresh pairs (any RNG or
/// low-discrepancy sequence does); use [`FanSampler`] where one pair must give one point.
#[derive(Debug, Clone)]
pub struct RejectionSampler<S: ApertureShape> {
    shape: S,
}

impl<S: ApertureShape> RejectionSampler<S> {
    /// Rejection sampler for `shape`, which must lie inside the unit disk (unit circumradius).
    #[must_use]
    pub fn new(shape: S) -> Self {
        Self { shape }
    }

    /// Analytic acceptance rate `A/π`.
    #[must_use]
    pub fn acceptance_rate(&self) -> f64 {
        self.shape.area() / PI
    }

    /// Draw one point and report how many uniform pairs it took (≥ 1).
    pub fn sample_counting(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> (DVec2, u32) {
        let mut tries = 0u32;
        loop {
            tries = tries.saturating_add(1);
            let u = next_uniform();
            let p = polar(u.x.sqrt(), u.y);
            if self.shape.contains(p) {
                return (p, tries);
            }
        }
    }

    /// The shape.
    #[must_use]
    pub fn shape(&self) -> &S {
        &self.shape
    }
}

impl<S: ApertureShape> ApertureSampler for RejectionSampler<S> {
    fn name(&self) -> &'static str {
        "rejection"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.sample_counting(next_uniform).0
    }
    fn map(&self, _u: DVec2) -> Option<DVec2> {
        None
    }
}

/// Exact uniform sampling of a convex polygon by a triangle fan: one pair in, one point out.
///
/// The fan is centred at the vertex mean `c` (inside any convex polygon). Triangle `k` is
/// `(c, v_k, v_{k+1})` with area `A_k` and cumulative fraction `F_k`. `u1 ∈ [F_k, F_{k+1})`
/// selects triangle `k` and is rescaled to `u' = (u1 − F_k)/(A_k/A)`; then with `s = sqrt(u')`
/// and `t = u2`, `x = c + s·(v_k − c) + s·t·(v_{k+1} − v_k)`. The Jacobian of `(u', t) ↦ x` is
/// `2A_k` (constant), so `x` is uniform on the triangle and the mixture is uniform on the polygon.
/// Inverse: solve `x − c = s·e1 + w·e2` (`w = s·t`) by Cramer's rule.
#[derive(Debug, Clone, PartialEq)]
pub struct FanSampler {
    polygon: ConvexPolygon,
    center: DVec2,
    /// `cdf[k] = F_k`, with `cdf[n] = 1`.
    cdf: Vec<f64>,
}

impl FanSampler {
    /// Fan sampler over `polygon`.
    #[must_use]
    pub fn new(polygon: ConvexPolygon) -> Self {
        let v = polygon.vertices();
        let n = v.len();
        let center = v.iter().copied().sum::<DVec2>() / n as f64;
        let areas: Vec<f64> = (0..n)
            .map(|k| 0.5 * (v[k] - center).perp_dot(v[(k + 1) % n] - center))
            .collect();
        let total: f64 = areas.iter().sum();
        let mut cdf = Vec::with_capacity(n + 1);
        let mut acc = 0.0;
        cdf.push(0.0);
        for a in &areas {
            acc += a / total;
            cdf.push(acc);
        }
        cdf[n] = 1.0;
        Self {
            polygon,
            center,
            cdf,
        }
    }

    /// The polygon.
    #[must_use]
    pub fn polygon(&self) -> &ConvexPolygon {
        &self.polygon
    }

    fn triangle(&self, k: usize) -> (DVec2, DVec2) {
        let (a, b) = self.polygon.edge(k);
        (a - self.center, b - a)
    }

    fn fan_map(&self, u: DVec2) -> DVec2 {
        let n = self.polygon.len();
        // Last k with cdf[k] ≤ u.x (partition_point over the strictly increasing cdf).
        let k = (self.cdf.partition_point(|&f| f <= u.x) - 1).min(n - 1);
        let width = self.cdf[k + 1] - self.cdf[k];
        let u_prime = ((u.x - self.cdf[k]) / width).clamp(0.0, 1.0);
        let s = u_prime.sqrt();
        let (e1, e2) = self.triangle(k);
        self.center + s * e1 + (s * u.y) * e2
    }

    /// Inverse map: the triangle whose local coordinates `(s, t)` violate `[0,1]²` least (points
    /// on a shared ray are ambiguous only on a null set), then `u = (F_k + s²·A_k/A, t)`.
    fn fan_inverse(&self, p: DVec2) -> Option<DVec2> {
        let d = p - self.center;
        let mut best: Option<(f64, usize, f64, f64)> = None;
        for k in 0..self.polygon.len() {
            let (e1, e2) = self.triangle(k);
            let det = e1.perp_dot(e2);
            let s = d.perp_dot(e2) / det;
            let w = e1.perp_dot(d) / det;
            let t = if s > 0.0 { w / s } else { 0.5 };
            let violation = (-s).max(s - 1.0).max(-t).max(t - 1.0).max(0.0);
            if best.is_none_or(|b| violation < b.0) {
                best = Some((violation, k, s, t));
            }
        }
        let (violation, k, s, t) = best?;
        (violation <= 1e-9).then(|| {
            let (s, t) = (s.clamp(0.0, 1.0), t.clamp(0.0, 1.0));
            let width = self.cdf[k + 1] - self.cdf[k];
            DVec2::new(self.cdf[k] + s * s * width, t)
        })
    }
}

impl ApertureSampler for FanSampler {
    fn name(&self) -> &'static str {
        "fan"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.fan_map(next_uniform())
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        Some(self.fan_map(u))
    }
    fn invert(&self, p: DVec2) -> Option<DVec2> {
        self.fan_inverse(p)
    }
}

/// An anamorphic squeeze applied after any sampler: `x ↦ (x/squeeze, y)`, as Cycles'
/// `bokeh.x *= 1/aperture_ratio`. A linear map with constant Jacobian `1/squeeze`, so uniform
/// stays uniform. `squeeze` is validated by the caller (`Aperture::new`).
#[derive(Debug)]
pub(crate) struct SqueezedSampler {
    inner: Box<dyn ApertureSampler>,
    squeeze: f64,
}

impl SqueezedSampler {
    /// Wrap `inner` with a horizontal squeeze `x/squeeze` (`squeeze > 0`, finite).
    #[must_use]
    pub(crate) fn new(inner: Box<dyn ApertureSampler>, squeeze: f64) -> Self {
        Self { inner, squeeze }
    }

    fn squeeze(&self, p: DVec2) -> DVec2 {
        DVec2::new(p.x / self.squeeze, p.y)
    }
}

impl ApertureSampler for SqueezedSampler {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.squeeze(self.inner.sample_with(next_uniform))
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        self.inner.map(u).map(|p| self.squeeze(p))
    }
    fn invert(&self, p: DVec2) -> Option<DVec2> {
        self.inner.invert(DVec2::new(p.x * self.squeeze, p.y))
    }
}
