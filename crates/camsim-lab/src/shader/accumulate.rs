//! Accumulation depth of field, the seed's "multipass buffers": average `K` pinhole frames, each
//! through one lens point, `I_K = (1/K)·Σ_k pinhole(a_k·A/2)` (`papers/post-process-dof.md` §3).
//!
//! With lens points uniform over the aperture this is a `K`-sample quadrature of the exact
//! defocus integral the oracle evaluates, so its error converges to 0 with `K`. A fixed 16-point
//! set stops at `K = 16`: repeating it adds nothing, and what is left is the set's own bias (for
//! the seed's set, which lives in `[−1, 1]²`, half its points lie outside the aperture).

use super::hash::functions::pcg3d;
use super::post::kernel::r2;
use super::truth::raster::pinhole_rgb;
use crate::poisson::{DISK_KERNEL_16, SEED_POISSON_16};
use camsim::oracle::layered::LayeredScene;
use camsim::sampling::aperture::Aperture;
use glam::DVec2;

/// Where the `k`-th pass puts its pinhole.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LensSequence {
    /// The seed's 16 points as given (cycled), scaled by the aperture radius.
    Seed16,
    /// camsim's 16-point disk kernel (cycled).
    Disk16,
    /// Independent uniform points on the aperture (the winning hash, keyed by pass and `seed`).
    Random {
        /// Seed of the sequence.
        seed: u32,
    },
    /// The R2 low-discrepancy sequence mapped onto the aperture.
    R2,
}

impl LensSequence {
    /// Name in tables.
    #[must_use]
    pub fn name(self) -> String {
        match self {
            LensSequence::Seed16 => "seed16".into(),
            LensSequence::Disk16 => "disk16".into(),
            LensSequence::Random { seed } => format!("random(seed {seed})"),
            LensSequence::R2 => "r2".into(),
        }
    }

    /// Lens point of pass `k`, unit circumradius, squeeze applied.
    #[must_use]
    pub fn point(self, aperture: &Aperture, k: usize) -> DVec2 {
        let squeeze = |p: [f64; 2]| DVec2::new(p[0] / aperture.squeeze(), p[1]);
        match self {
            LensSequence::Seed16 => squeeze(SEED_POISSON_16[k % 16]),
            LensSequence::Disk16 => squeeze(DISK_KERNEL_16[k % 16]),
            LensSequence::Random { seed } => {
                let h = pcg3d([k as u32, seed, 0xACC0]);
                let u = DVec2::new(
                    f64::from(h[0] >> 8) / 16_777_216.0,
                    f64::from(h[1] >> 8) / 16_777_216.0,
                );
                aperture.map_uniform(u)
            }
            LensSequence::R2 => aperture.map_uniform(r2(k)),
        }
    }
}

/// Running accumulation: the mean of the first `K` passes for every `K` in `counts` (ascending),
/// each pinhole frame exact ([`pinhole_rgb`]). Returns one image per count.
#[must_use]
pub fn accumulate(scene: &LayeredScene, seq: LensSequence, counts: &[usize]) -> Vec<Vec<[f64; 3]>> {
    let n = (scene.camera.resolution_px[0] * scene.camera.resolution_px[1]) as usize;
    let radius = scene.camera.aperture_radius_m;
    let mut sum = vec![[0.0f64; 3]; n];
    let mut out = Vec::with_capacity(counts.len());
    let mut done = 0;
    for &k in counts {
        while done < k {
            let lens = seq.point(&scene.camera.aperture, done) * radius;
            for (s, p) in sum.iter_mut().zip(pinhole_rgb(scene, lens, 0.0)) {
                for c in 0..3 {
                    s[c] += p[c];
                }
            }
            done += 1;
        }
        out.push(sum.iter().map(|s| s.map(|v| v / k as f64)).collect());
    }
    out
}
