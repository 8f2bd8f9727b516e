//! Gather kernels for post-process depth of field: point sets in unit-radius lens coordinates
//! (`x` right, `y` up, as the aperture), scaled by the CoC radius at run time.
//!
//! - `seed16`: the seed's 16 points as given. They live in `[−1, 1]²`; 8 lie outside the unit
//!   circle (largest radius 1.234), so the kernel is squarish and over-reaches.
//! - `disk16`: camsim's 16-point disk kernel ([`crate::poisson::DISK_KERNEL_16`]).
//! - `poisson:N`: a Bridson set of exactly `N` points in the unit disk (seed 0).
//! - `polygon:N`: `N` points uniform over the scene's aperture (any shape): the R2 low-discrepancy
//!   sequence (Roberts 2018) mapped by the aperture's area-preserving map.

use crate::poisson::{DISK_KERNEL_16, Domain, SEED_POISSON_16, bridson_with_count};
use camsim::sampling::aperture::Aperture;
use glam::DVec2;

/// Which kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelKind {
    /// The seed's 16 points in `[−1, 1]²`.
    Seed16,
    /// camsim's 16-point unit-disk kernel.
    Disk16,
    /// Bridson Poisson-disk set of `N` points in the unit disk.
    Poisson(usize),
    /// `N` points over the aperture shape.
    Polygon(usize),
}

/// Why a kernel cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KernelError {
    /// Unparseable name.
    #[error("kernel must be seed16, disk16, poisson:N or polygon:N (N in [1, 4096]), got `{0}`")]
    BadName(String),
    /// Bridson could not reach the count.
    #[error("no Poisson-disk set of exactly {0} points found")]
    Poisson(usize),
}

/// Largest `N` of `poisson:N` and `polygon:N`.
pub const MAX_KERNEL_POINTS: usize = 4096;

impl KernelKind {
    /// Parse `seed16`, `disk16`, `poisson:N`, `polygon:N`.
    pub fn parse(s: &str) -> Result<Self, KernelError> {
        let bad = || KernelError::BadName(s.to_owned());
        let count = |n: &str| {
            n.parse::<usize>()
                .ok()
                .filter(|n| (1..=MAX_KERNEL_POINTS).contains(n))
                .ok_or_else(bad)
        };
        match s {
            "seed16" => Ok(KernelKind::Seed16),
            "disk16" => Ok(KernelKind::Disk16),
            _ => match s.split_once(':') {
                Some(("poisson", n)) => Ok(KernelKind::Poisson(count(n)?)),
                Some(("polygon", n)) => Ok(KernelKind::Polygon(count(n)?)),
                _ => Err(bad()),
            },
        }
    }

    /// Its name, as parsed.
    #[must_use]
    pub fn name(self) -> String {
        match self {
            KernelKind::Seed16 => "seed16".into(),
            KernelKind::Disk16 => "disk16".into(),
            KernelKind::Poisson(n) => format!("poisson:{n}"),
            KernelKind::Polygon(n) => format!("polygon:{n}"),
        }
    }

    /// The points, unit radius, lens orientation.
    pub fn points(self, aperture: &Aperture) -> Result<Vec<DVec2>, KernelError> {
        Ok(match self {
            KernelKind::Seed16 => SEED_POISSON_16
                .iter()
                .map(|&[x, y]| DVec2::new(x, y))
                .collect(),
            KernelKind::Disk16 => DISK_KERNEL_16
                .iter()
                .map(|&[x, y]| DVec2::new(x, y))
                .collect(),
            KernelKind::Poisson(n) => {
                bridson_with_count(Domain::Disk, n, 0)
                    .map_err(|_| KernelError::Poisson(n))?
                    .points
            }
            KernelKind::Polygon(n) => (0..n).map(|i| aperture.map_uniform(r2(i))).collect(),
        })
    }
}

/// The `i`-th point of the R2 sequence in `[0, 1)²` (Roberts 2018: additive recurrence on the
/// plastic number, offset ½).
#[must_use]
pub fn r2(i: usize) -> DVec2 {
    const G: f64 = 1.324_717_957_244_746;
    let a = DVec2::new(1.0 / G, 1.0 / (G * G));
    let p = DVec2::splat(0.5) + a * (i as f64);
    DVec2::new(p.x.fract(), p.y.fract())
}

/// Second moment `E|k|²` of a kernel (1/2 for a uniform unit disk): the kernel's blur "size".
#[must_use]
pub fn second_moment(points: &[DVec2]) -> f64 {
    points.iter().map(|p| p.length_squared()).sum::<f64>() / points.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_round_trip() {
        for s in ["seed16", "disk16", "poisson:32", "polygon:64"] {
            assert_eq!(KernelKind::parse(s).unwrap().name(), s);
        }
        for s in ["seed", "poisson:0", "polygon:x", "poisson:99999"] {
            assert!(KernelKind::parse(s).is_err(), "{s}");
        }
    }

    #[test]
    fn seed16_over_reaches_and_disk16_does_not() {
        let ap = Aperture::circle();
        let seed = KernelKind::Seed16.points(&ap).unwrap();
        let disk = KernelKind::Disk16.points(&ap).unwrap();
        assert_eq!(seed.iter().filter(|p| p.length() > 1.0).count(), 8);
        assert!(disk.iter().all(|p| p.length() <= 1.0));
        // A uniform disk has E|k|² = ½; the seed set's is 0.854, 1.71× (its RMS radius 1.31×).
        assert!(second_moment(&seed) > 0.8);
        let poly = KernelKind::Polygon(64)
            .points(&Aperture::regular_polygon(6, 0.0, 1.0).unwrap())
            .unwrap();
        assert_eq!(poly.len(), 64);
    }
}
