//! Velocity-buffer motion blur on a sharp mid-shutter frame with depth and per-pixel screen
//! motion `D` (`forward.u/v`: displacement in px over the whole open shutter, +u right, +v down).
//! `papers/motion-blur-post.md`.
//!
//! - [`MotionMethod::Seed`]: the seed's "sample along the velocity direction, weight by distance
//!   from the centre (triangle filter)": `S` taps at `x + D·t_s`, `t_s = (s + ½)/S − ½`, weights
//!   `1 − 2|t_s|`, bilinear colour, the centre pixel's own `D`.
//! - [`MotionMethod::Box`]: the same taps with equal weights: the kernel a box shutter and a
//!   constant velocity actually induce (`sampling::shutter::blur`; seed claim #9).
//! - [`MotionMethod::McGuire`]: McGuire, Hennessy, Bukowski & Osman, "A reconstruction filter for
//!   plausible motion blur", I3D 2012: half-velocity `V = D/2` clamped to `k` px; TileMax over
//!   `k × k` tiles and NeighborMax over 3 × 3 tiles; `S` taps along the neighbourhood's dominant
//!   velocity at `t = −1 + 2(i + j + 1)/(S + 1)` with a per-pixel jitter `j ∈ [−½, ½)` (the winning
//!   hash), rounded to pixels, the centre tap skipped; weights
//!   `f·cone(Y, X, V_Y) + b·cone(X, Y, V_X) + 2·cyl(Y, X, V_Y)·cyl(X, Y, V_X)` with the soft depth
//!   comparisons `f` (Y in front of X) and `b` (Y behind X); the centre weighs `1/|V_X|`.

use super::frame::Frame;
use super::tiles::{tile_neighbour_reduce, tile_of};
use crate::shader::hash::WINNER;
use rayon::prelude::*;

/// Which velocity-buffer method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionMethod {
    /// The seed's triangle-weighted taps.
    Seed,
    /// Equal-weight taps (the box-shutter kernel).
    Box,
    /// McGuire et al. 2012.
    McGuire,
}

impl MotionMethod {
    /// Every method.
    pub const ALL: [MotionMethod; 3] =
        [MotionMethod::Seed, MotionMethod::Box, MotionMethod::McGuire];

    /// Name as on the command line.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            MotionMethod::Seed => "seed",
            MotionMethod::Box => "box",
            MotionMethod::McGuire => "mcguire",
        }
    }
}

/// Settings of the motion blur.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionSettings {
    /// The method.
    pub method: MotionMethod,
    /// Taps per pixel `S`, ≥ 1 (McGuire: odd; the centre tap is skipped). Default 15.
    pub taps: u32,
    /// McGuire: tile size `k` and the half-velocity clamp, px. Default 20.
    pub tile_px: u32,
    /// McGuire: soft depth-comparison extent, metres. Default 0.01 (1 cm).
    pub soft_z_m: f32,
    /// McGuire: swap the foreground/background roles of the soft depth tests (power twin).
    pub swap_depth_roles: bool,
}

impl MotionSettings {
    /// The paper's defaults (`k = 20`, `S = 15`) with a 1 cm soft-depth extent.
    #[must_use]
    pub fn new(method: MotionMethod) -> Self {
        Self {
            method,
            taps: 15,
            tile_px: 20,
            soft_z_m: 0.01,
            swap_depth_roles: false,
        }
    }
}

/// Blur `frame` with screen motion `motion_px` (per pixel, over the shutter).
#[must_use]
pub fn motion_blur(frame: &Frame, motion_px: &[[f32; 2]], s: &MotionSettings) -> Vec<[f32; 3]> {
    match s.method {
        MotionMethod::Seed | MotionMethod::Box => along_own_velocity(frame, motion_px, s),
        MotionMethod::McGuire => mcguire(frame, motion_px, s),
    }
}

fn along_own_velocity(frame: &Frame, motion_px: &[[f32; 2]], s: &MotionSettings) -> Vec<[f32; 3]> {
    let (w, h) = (frame.width, frame.height);
    let n = s.taps.max(1);
    (0..h)
        .into_par_iter()
        .flat_map_iter(|j| {
            (0..w).map(move |i| {
                let idx = (j * w + i) as usize;
                let d = motion_px[idx];
                let x = [i as f32 + 0.5, j as f32 + 0.5];
                let mut sum = [0.0f32; 3];
                let mut wsum = 0.0f32;
                for k in 0..n {
                    let t = (k as f32 + 0.5) / n as f32 - 0.5;
                    let wt = match s.method {
                        MotionMethod::Seed => 1.0 - 2.0 * t.abs(),
                        _ => 1.0,
                    };
                    let c = frame.bilinear(x[0] + d[0] * t, x[1] + d[1] * t);
                    for q in 0..3 {
                        sum[q] += wt * c[q];
                    }
                    wsum += wt;
                }
                sum.map(|v| v / wsum)
            })
        })
        .collect()
}

#[inline]
fn len(v: [f32; 2]) -> f32 {
    v[0].hypot(v[1])
}

#[inline]
fn cone(dist: f32, v: f32) -> f32 {
    (1.0 - dist / v).clamp(0.0, 1.0)
}

#[inline]
fn cylinder(dist: f32, v: f32) -> f32 {
    let (a, b) = (0.95 * v, 1.05 * v);
    let t = ((dist - a) / (b - a)).clamp(0.0, 1.0);
    1.0 - t * t * (3.0 - 2.0 * t)
}

/// `clamp(1 − (z_a − z_b)/extent, 0, 1)`: 1 when `a` is nearer than (or as near as) `b`.
#[inline]
fn nearer(z_a: f32, z_b: f32, extent: f32) -> f32 {
    // Two background pixels (Z = +∞ on a miss) are as near as each other; inf − inf would be NaN
    // and blacken every background pixel the blur touches (issue 22).
    if z_a == z_b {
        return 1.0;
    }
    (1.0 - (z_a - z_b) / extent).clamp(0.0, 1.0)
}

fn mcguire(frame: &Frame, motion_px: &[[f32; 2]], s: &MotionSettings) -> Vec<[f32; 3]> {
    let (w, h) = (frame.width, frame.height);
    let k = s.tile_px.max(1);
    let kf = k as f32;
    // Half-velocity, clamped to k px.
    let v: Vec<[f32; 2]> = motion_px
        .iter()
        .map(|d| {
            let hv = [0.5 * d[0], 0.5 * d[1]];
            let l = len(hv);
            if l > kf {
                [hv[0] * kf / l, hv[1] * kf / l]
            } else {
                hv
            }
        })
        .collect();
    let longer = |a: [f32; 2], b: [f32; 2]| if len(b) > len(a) { b } else { a };
    let (neighbour, tw) = tile_neighbour_reduce(&v, w, h, k, longer);
    let taps = s.taps.max(1);
    (0..h)
        .into_par_iter()
        .flat_map_iter(|j| {
            let (v, neighbour) = (&v, &neighbour);
            (0..w).map(move |i| {
                let idx = (j * w + i) as usize;
                let vmax = neighbour[tile_of(i, j, k, tw)];
                let cx = frame.rgb[idx];
                if len(vmax) <= 0.5 {
                    return cx;
                }
                let x = [i as f32 + 0.5, j as f32 + 0.5];
                let (zx, vx) = (frame.depth_m[idx], len(v[idx]).max(0.5));
                let mut wsum = 1.0 / vx;
                let mut sum = cx.map(|c| c * wsum);
                let jitter = WINNER.unit([i, j, 0x0B1E]) - 0.5;
                for t_i in 0..taps {
                    if t_i == (taps - 1) / 2 {
                        continue;
                    }
                    let t = -1.0 + 2.0 * (t_i as f32 + jitter + 1.0) / (taps as f32 + 1.0);
                    let y = [
                        (x[0] + vmax[0] * t - 0.5).round() + 0.5,
                        (x[1] + vmax[1] * t - 0.5).round() + 0.5,
                    ];
                    let yi = frame.nearest(y[0], y[1]);
                    let dist = len([x[0] - y[0], x[1] - y[1]]);
                    let (zy, vy) = (frame.depth_m[yi], len(v[yi]).max(0.5));
                    let (mut f, mut b) = (nearer(zy, zx, s.soft_z_m), nearer(zx, zy, s.soft_z_m));
                    if s.swap_depth_roles {
                        std::mem::swap(&mut f, &mut b);
                    }
                    let a = f * cone(dist, vy)
                        + b * cone(dist, vx)
                        + 2.0 * cylinder(dist, vy) * cylinder(dist, vx);
                    let cy = frame.rgb[yi];
                    for q in 0..3 {
                        sum[q] += a * cy[q];
                    }
                    wsum += a;
                }
                sum.map(|c| c / wsum)
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_still_frame_stays_still() {
        let f = Frame {
            width: 8,
            height: 4,
            rgb: (0..32).map(|i| [i as f32; 3]).collect(),
            depth_m: vec![1.0; 32],
        };
        let m = vec![[0.0f32; 2]; 32];
        for method in MotionMethod::ALL {
            let out = motion_blur(&f, &m, &MotionSettings::new(method));
            // Σ w·c / Σ w rounds in the last bit; anything larger is a blur.
            for (o, c) in out.iter().zip(&f.rgb) {
                assert!(
                    (o[0] - c[0]).abs() <= 1e-5 * c[0].max(1.0),
                    "{}: {o:?} vs {c:?}",
                    method.name()
                );
            }
        }
    }

    #[test]
    fn weights_are_the_documented_shapes() {
        assert_eq!(cone(0.0, 2.0), 1.0);
        assert_eq!(cone(3.0, 2.0), 0.0);
        assert_eq!(cylinder(0.5, 2.0), 1.0);
        assert_eq!(cylinder(2.2, 2.0), 0.0);
        assert_eq!(nearer(1.0, 2.0, 0.01), 1.0);
        assert_eq!(nearer(2.0, 1.0, 0.01), 0.0);
        assert_eq!(nearer(f32::INFINITY, f32::INFINITY, 0.01), 1.0);
        assert_eq!(nearer(f32::INFINITY, 1.0, 0.01), 0.0);
        assert_eq!(nearer(1.0, f32::INFINITY, 0.01), 1.0);
    }

    /// A moving disk over the background (Z = +∞), as `camsim render` writes it: every method's
    /// output is finite (McGuire's soft depth test computed inf − inf, issue 22).
    #[test]
    fn a_background_at_infinite_depth_stays_finite() {
        let (w, h) = (48u32, 32u32);
        let n = (w * h) as usize;
        let inside = |i: usize| {
            let (x, y) = ((i % 48) as f32 - 24.0, (i / 48) as f32 - 16.0);
            x * x + y * y < 64.0
        };
        let f = Frame {
            width: w,
            height: h,
            rgb: (0..n)
                .map(|i| if inside(i) { [1.0; 3] } else { [0.2; 3] })
                .collect(),
            depth_m: (0..n)
                .map(|i| if inside(i) { 2.0 } else { f32::INFINITY })
                .collect(),
        };
        let m: Vec<[f32; 2]> = (0..n)
            .map(|i| if inside(i) { [12.0, 0.0] } else { [0.0; 2] })
            .collect();
        for method in MotionMethod::ALL {
            let out = motion_blur(&f, &m, &MotionSettings::new(method));
            let bad = out
                .iter()
                .filter(|c| !c.iter().all(|v| v.is_finite()))
                .count();
            assert_eq!(bad, 0, "{}: {bad} of {n} pixels not finite", method.name());
            // Power: the disk really is blurred (a no-op would also be finite).
            assert!(
                out.iter()
                    .zip(&f.rgb)
                    .any(|(o, c)| (o[0] - c[0]).abs() > 0.1)
            );
        }
    }
}
