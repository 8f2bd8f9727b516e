//! Poisson-disk point sets: the seed's 16-point constant, a Bridson (2007) generator for the
//! square `[−1, 1]²` and the unit disk, a better 16-point disk kernel, and the quality metrics of
//! Lagae & Dutré (2008).
//!
//! Conventions:
//! - **Spacing** `d_min` is the minimum pairwise distance; a Poisson-disk set with radius `r`
//!   (Bridson's `r`) has `d_min ≥ r`.
//! - **Relative radius** `ρ = d_min/d_max`, where `d_max = √(2A/(√3·N))` is the spacing of a
//!   hexagonal lattice with `N` points per area `A` (each point owns a hexagon of area
//!   `(√3/2)·d²`). Lagae & Dutré state it with disk radii, `r = d/2`, `r_max = √(A/(2√3·N))`;
//!   the ratio is the same. `A = 4` for the square, `π` for the disk. In a bounded (non-periodic)
//!   domain points may sit on the boundary, so small sets can reach `ρ > 1`.
//! - Domains: [`Domain::Square`] is `[−1, 1]²` (the seed set's domain), [`Domain::Disk`] the unit
//!   disk `x² + y² ≤ 1`.

mod bridson;
mod kernel;
mod metrics;
mod seed_set;

pub use bridson::{PoissonError, PoissonSet, annulus_offset, bridson, bridson_with_count};
pub use kernel::{DISK_KERNEL_16, DISK_KERNEL_16_RHO};
pub use metrics::{
    CoverageDecision, PoissonMetrics, SpectrumBin, decide_coverage, hexagonal_spacing,
    min_distance, radial_power_spectrum, relative_radius,
};
pub use seed_set::SEED_POISSON_16;

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The domain a point set lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    /// The square `[−1, 1]²`, area 4.
    Square,
    /// The unit disk `x² + y² ≤ 1`, area π.
    Disk,
}

impl Domain {
    /// Area of the domain.
    #[must_use]
    pub fn area(self) -> f64 {
        match self {
            Domain::Square => 4.0,
            Domain::Disk => std::f64::consts::PI,
        }
    }
    /// Whether `p` lies in the (closed) domain.
    #[must_use]
    pub fn contains(self, p: DVec2) -> bool {
        match self {
            Domain::Square => p.x.abs() <= 1.0 && p.y.abs() <= 1.0,
            Domain::Disk => p.length_squared() <= 1.0,
        }
    }
    /// The nearest point of the domain to `p` (Euclidean projection; non-expansive, since both
    /// domains are convex).
    #[must_use]
    pub fn project(self, p: DVec2) -> DVec2 {
        match self {
            Domain::Square => p.clamp(DVec2::NEG_ONE, DVec2::ONE),
            Domain::Disk => {
                let len = p.length();
                if len <= 1.0 {
                    return p;
                }
                let q = p / len;
                // Rounding can leave |q| a hair above 1; pull it inside.
                if q.length_squared() > 1.0 {
                    q * (1.0 - f64::EPSILON)
                } else {
                    q
                }
            }
        }
    }
    /// Short name (`square`, `disk`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Domain::Square => "square",
            Domain::Disk => "disk",
        }
    }
    fn key(self) -> u64 {
        match self {
            Domain::Square => 0x5351,
            Domain::Disk => 0xD15C,
        }
    }
}
