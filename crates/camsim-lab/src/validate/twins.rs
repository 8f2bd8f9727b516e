//! Deliberately broken aperture samplers: the inputs of power twins and domain twins.
//!
//! A *power twin* keeps every sample inside the shape, so the harness's domain check passes and
//! only the χ² statistic can reject it; its error is a parameter, set near the detection threshold
//! at the test's sample size. A *domain twin* puts
//! samples outside the shape, which the harness rejects before any statistic is computed.
//!
//! Each broken sampler is written out here rather than by patching a correct one, so that a bug
//! in a correct sampler cannot silently repair its twin.

use camsim::sampling::aperture::{Aperture, ApertureSampler, ConvexPolygon};
use glam::DVec2;
use std::f64::consts::TAU;

/// Disk by the polar map with radius `r = u1^exponent` (`exponent = ½` is the correct
/// `sqrt(u1)`; `1` is the seed's `r = u1`). Every sample is inside the unit disk.
///
/// Density: `P(r ≤ ρ) = ρ^(1/exponent)`, so `p(x) = |x|^(1/exponent − 2)/(2π·exponent)`.
#[derive(Debug, Clone, Copy)]
pub struct PowerRadiusDisk {
    /// Radial exponent; ½ is uniform.
    pub exponent: f64,
}

impl ApertureSampler for PowerRadiusDisk {
    fn name(&self) -> &'static str {
        "polar-power-radius"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next_uniform()).expect("total map")
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let r = u.x.powf(self.exponent);
        Some(r * DVec2::from_angle(TAU * u.y))
    }
}

/// Fan sampling of a convex polygon with wrong triangle weights: triangle `k` (centre = vertex
/// mean, `v_k`, `v_{k+1}`) is picked with probability `∝ A_k·(1 + (−1)^k·deviation)` instead of
/// `∝ A_k`. Points within a triangle are exactly uniform, so every sample is inside.
///
/// Density: `(1 + (−1)^k·deviation)/(A·(1 + deviation·Σ(−1)^k A_k/A))` on triangle `k`.
///
/// A squeezed aperture's twin ([`WeightedFan::for_aperture`]) runs the fan on the unsqueezed
/// polygon and divides x by the squeeze afterwards. It cannot be built from the squeezed
/// vertices: [`ConvexPolygon::new`] rescales them to unit circumradius, which enlarged the
/// squeeze-1.25 pentagon by 0.8 % and put 1.5 % of the samples outside it.
#[derive(Debug, Clone)]
pub struct WeightedFan {
    vertices: Vec<DVec2>,
    centre: DVec2,
    /// Cumulative pick probabilities, `cdf[n] = 1`.
    cdf: Vec<f64>,
    /// Anamorphic squeeze applied to the output (x divided by it); 1 for none.
    squeeze: f64,
}

impl WeightedFan {
    /// The fan over `polygon` with alternating weight errors of relative size `deviation`
    /// (|deviation| < 1).
    #[must_use]
    pub fn new(polygon: &ConvexPolygon, deviation: f64) -> Self {
        let vertices = polygon.vertices().to_vec();
        let n = vertices.len();
        let centre = vertices.iter().copied().sum::<DVec2>() / n as f64;
        let weights: Vec<f64> = (0..n)
            .map(|k| {
                let area = 0.5 * (vertices[k] - centre).perp_dot(vertices[(k + 1) % n] - centre);
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                area * (1.0 + sign * deviation)
            })
            .collect();
        let total: f64 = weights.iter().sum();
        let mut cdf = vec![0.0];
        for w in &weights {
            cdf.push(cdf.last().expect("non-empty") + w / total);
        }
        cdf[n] = 1.0;
        Self {
            vertices,
            centre,
            cdf,
            squeeze: 1.0,
        }
    }

    /// The twin of a polygonal `aperture` in its lens-plane coordinates (squeeze applied, the
    /// affine map keeps every triangle's share and its uniformity); `None` for a circle or rounded
    /// blades.
    #[must_use]
    pub fn for_aperture(aperture: &Aperture, deviation: f64) -> Option<Self> {
        let mut fan = Self::new(aperture.polygon()?, deviation);
        fan.squeeze = aperture.squeeze();
        Some(fan)
    }
}

impl ApertureSampler for WeightedFan {
    fn name(&self) -> &'static str {
        "weighted-fan"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next_uniform()).expect("total map")
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let n = self.vertices.len();
        let k = (0..n).find(|&k| u.x < self.cdf[k + 1]).unwrap_or(n - 1);
        let local = ((u.x - self.cdf[k]) / (self.cdf[k + 1] - self.cdf[k])).clamp(0.0, 1.0);
        let s = local.sqrt();
        let (a, b) = (self.vertices[k], self.vertices[(k + 1) % n]);
        let p = self.centre + s * (a - self.centre) + s * u.y * (b - a);
        Some(DVec2::new(p.x / self.squeeze, p.y))
    }
}

/// An aperture's exact bijective map fed `(u1, u2^exponent)` instead of `(u1, u2)`. For the
/// curved-sector fan of rounded blades `u2` is the radial coordinate (`p = sqrt(u2)·q`), so the
/// radius law becomes `u2^(exponent/2)`: every sample stays inside, the density piles up towards
/// the centre for `exponent > 1`.
#[derive(Debug, Clone)]
pub struct RadialWarp {
    /// The correct aperture.
    pub aperture: Aperture,
    /// Exponent on `u2`; 1 is correct.
    pub exponent: f64,
}

impl ApertureSampler for RadialWarp {
    fn name(&self) -> &'static str {
        "radially-warped"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next_uniform()).expect("total map")
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        Some(
            self.aperture
                .map_uniform(DVec2::new(u.x, u.y.powf(self.exponent))),
        )
    }
}

/// A squeezed aperture sampled correctly and then transposed (squeeze applied to y, not x): a
/// domain twin, since the transposed points leave the shape.
#[derive(Debug, Clone)]
pub struct SwapAxes(pub Aperture);

impl ApertureSampler for SwapAxes {
    fn name(&self) -> &'static str {
        "swapped-axes"
    }
    fn sample_with(&self, next_uniform: &mut dyn FnMut() -> DVec2) -> DVec2 {
        self.map(next_uniform()).expect("total map")
    }
    fn map(&self, u: DVec2) -> Option<DVec2> {
        let p = self.0.map_uniform(u);
        Some(DVec2::new(p.y, p.x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use camsim::sampling::aperture::{ApertureShape, RegularPolygon};

    #[test]
    fn power_twins_stay_inside_their_shapes() {
        let hex = RegularPolygon::new(6, 0.0).expect("valid");
        let fan = WeightedFan::new(hex.polygon(), 0.1);
        let disk = PowerRadiusDisk { exponent: 0.53 };
        for i in 0..64 {
            for j in 0..64 {
                let u = DVec2::new(f64::from(i) / 64.0, f64::from(j) / 64.0);
                assert!(hex.contains(fan.map(u).unwrap()));
                assert!(disk.map(u).unwrap().length() <= 1.0);
            }
        }
        // A squeezed irregular polygon (validate's pentagon at squeeze 1.25): built from the
        // squeezed vertices, 1.5 % of the samples fell outside.
        let spec = camsim::sampling::aperture::ApertureSpec {
            shape: camsim::sampling::aperture::ShapeSpec::Convex {
                vertices: super::super::aperture::PENTAGON.to_vec(),
            },
            squeeze: 1.25,
        };
        let pentagon = Aperture::new(&spec).expect("valid");
        let squeezed = WeightedFan::for_aperture(&pentagon, 0.1).expect("a polygon");
        for i in 0..4096 {
            for v in [0.0, 0.5, 1.0] {
                let u = DVec2::new((f64::from(i) + 0.5) / 4096.0, v);
                assert!(pentagon.contains(squeezed.map(u).unwrap()), "{u}");
            }
        }
        let rescaled =
            ConvexPolygon::new(&pentagon.vertices().expect("a polygon")).expect("convex");
        let old = WeightedFan::new(&rescaled, 0.1);
        let outside = (0..4096)
            .filter(|&i| {
                let u = DVec2::new((f64::from(i) + 0.5) / 4096.0, 0.5);
                !pentagon.contains(old.map(u).unwrap())
            })
            .count();
        assert!(outside > 0, "the rescaled fan stays inside");
        assert!(WeightedFan::for_aperture(&Aperture::circle(), 0.1).is_none());
        // Zero deviation is the exact fan: triangle k takes exactly A_k/A.
        let exact = WeightedFan::new(hex.polygon(), 0.0);
        for k in 0..=6 {
            assert!((exact.cdf[k] - k as f64 / 6.0).abs() < 1e-15);
        }
    }
}
