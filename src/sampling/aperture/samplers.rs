//! Samplers that map uniform `[0,1)²` onto an aperture shape.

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
#[derive(Debug, Clone, Copy, Default)]
pub struct PolarDisk;

impl ApertureSampler for PolarDisk {
    fn name(&self) -> &'static str {
        "polar"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next_uniform()).expect("polar map is total")
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let r = u.x.sqrt();
        let (s, c) = (TAU * u.y).sin_cos();
        Some(DVec2::new(r * c, r * s))
    }
    fn invert(&self, p: DVec2) -> Option<DVec2> {
        let phi = p.y.atan2(p.x).rem_euclid(TAU);
        Some(DVec2::new(p.length_squared(), phi / TAU))
    }
}

/// Uniform disk by Shirley & Chiu's (1997) concentric map, as Mitsuba 3, pbrt-v4 and Cycles use.
#[derive(Debug, Clone, Copy, Default)]
pub struct ConcentricDisk;

impl ApertureSampler for ConcentricDisk {
    fn name(&self) -> &'static str {
        "concentric"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next_uniform()).expect("concentric map is total")
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let a = 2.0 * u - DVec2::ONE;
        if a == DVec2::ZERO {
            return Some(DVec2::ZERO);
        }
        let (r, theta) = if a.x.abs() > a.y.abs() {
            (a.x, FRAC_PI_4 * (a.y / a.x))
        } else {
            (a.y, PI / 2.0 - FRAC_PI_4 * (a.x / a.y))
        };
        Some(r * DVec2::new(theta.cos(), theta.sin()))
    }
}
