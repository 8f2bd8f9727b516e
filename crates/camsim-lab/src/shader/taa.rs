//! The seed's TAA-style hybrid motion blur: render one sharp frame per display frame, each at one
//! jittered time inside the shutter, and accumulate them in a history buffer
//! (`papers/motion-blur-post.md` §3). With times distributed as the shutter, the uniform
//! history's expectation is the motion-blurred image; its error falls with the frame count `F` at
//! a rate set by the jitter sequence. An exponential history `h ← (1 − α)h + α·x` never converges:
//! its variance settles at `α/(2 − α)` times one frame's.

use super::hash::functions::pcg3d;
use super::truth::raster::pinhole_rgb;
use camsim::oracle::layered::{LayeredScene, TimeDensity};
use glam::DVec2;

/// How frame times are jittered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Jitter {
    /// Independent uniform variates (the winning hash of the frame index and `seed`).
    Random {
        /// Sequence seed.
        seed: u32,
    },
    /// The golden-ratio (R1) additive recurrence `frac(½ + n/φ)`: stratified in every prefix.
    Golden,
}

/// How frames are accumulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum History {
    /// Running mean of all frames so far.
    Uniform,
    /// `h ← (1 − α)h + α·x` (a TAA resolve), `α ∈ (0, 1]`.
    Exponential {
        /// Weight of the new frame.
        alpha: f64,
    },
}

/// The `n`-th uniform variate of `jitter`, in `[0, 1)`.
#[must_use]
pub fn jitter_unit(jitter: Jitter, n: usize) -> f64 {
    match jitter {
        Jitter::Random { seed } => {
            f64::from(pcg3d([n as u32, seed, 0x7AA0])[0] >> 8) / 16_777_216.0
        }
        Jitter::Golden => (0.5 + n as f64 * 0.618_033_988_749_894_9).fract(),
    }
}

/// The time with shutter CDF value `u`: the inverse of the piecewise-quadratic CDF of the
/// piecewise-linear density.
#[must_use]
pub fn shutter_time(time: &TimeDensity, u: f64) -> f64 {
    let knots = time.knots();
    let mut acc = 0.0;
    for w in knots.windows(2) {
        let ((t0, p0), (t1, p1)) = (w[0], w[1]);
        let mass = 0.5 * (p0 + p1) * (t1 - t0);
        if acc + mass >= u && mass > 0.0 {
            // Solve p0·s + (p1 − p0)/(2Δ)·s² = u − acc for s ∈ [0, Δ].
            let (r, d) = (u - acc, t1 - t0);
            let a = (p1 - p0) / (2.0 * d);
            let s = if a.abs() < 1e-12 * p0.max(p1) {
                r / p0
            } else {
                (-p0 + (p0 * p0 + 4.0 * a * r).max(0.0).sqrt()) / (2.0 * a)
            };
            return t0 + s.clamp(0.0, d);
        }
        acc += mass;
    }
    knots[knots.len() - 1].0
}

/// Accumulate `frames` sharp pinhole frames (through the lens centre) of `scene` at jittered
/// shutter times; returns the history after each frame count in `counts` (ascending).
#[must_use]
pub fn temporal_accumulate(
    scene: &LayeredScene,
    jitter: Jitter,
    history: History,
    counts: &[usize],
) -> Vec<Vec<[f64; 3]>> {
    let time = scene.camera.time.clone();
    let n = (scene.camera.resolution_px[0] * scene.camera.resolution_px[1]) as usize;
    let mut h = vec![[0.0f64; 3]; n];
    let mut out = Vec::with_capacity(counts.len());
    let mut done = 0usize;
    for &f in counts {
        while done < f {
            // Without a shutter every frame is the instant t = 0.
            let t = time
                .as_ref()
                .map_or(0.0, |d| shutter_time(d, jitter_unit(jitter, done)));
            let x = pinhole_rgb(scene, DVec2::ZERO, t);
            let wgt = match history {
                History::Uniform => 1.0 / (done + 1) as f64,
                History::Exponential { alpha } => {
                    if done == 0 {
                        1.0
                    } else {
                        alpha
                    }
                }
            };
            for (hp, xp) in h.iter_mut().zip(&x) {
                for c in 0..3 {
                    hp[c] += wgt * (xp[c] - hp[c]);
                }
            }
            done += 1;
        }
        out.push(h.clone());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shutter_time_inverts_box_and_triangle() {
        let b = TimeDensity::from_knots(vec![(1.0, 1.0), (3.0, 1.0)]).unwrap();
        assert!((shutter_time(&b, 0.25) - 1.5).abs() < 1e-12);
        let t = TimeDensity::from_knots(vec![(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)]).unwrap();
        // CDF at 0.5 is 1/8 on the rising half.
        assert!((shutter_time(&t, 0.125) - 0.5).abs() < 1e-12);
        assert!((shutter_time(&t, 0.5) - 1.0).abs() < 1e-12);
        assert!((shutter_time(&t, 0.875) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn golden_jitter_is_stratified() {
        // Any 8 consecutive golden-ratio points leave no gap wider than 1/4 (three-distance theorem).
        let mut v: Vec<f64> = (0..8).map(|n| jitter_unit(Jitter::Golden, n)).collect();
        v.sort_by(f64::total_cmp);
        let gaps = v.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(gaps < 0.25);
    }
}
