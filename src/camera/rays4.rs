//! Four thin-lens rays at a time (SSE lanes via `glam::Vec4`): the packet form of
//! [`Camera::generate_ray`], used by the renderer's packet path (`render::packet`).
//!
//! Same geometry and the same per-sample random numbers as the scalar ray; lanes agree with it
//! to f32 rounding (tested in `render::packet`), not bitwise.

use super::Camera;
use glam::{Vec3A, Vec4};

/// Lane-wise square root.
#[inline]
pub(crate) fn sqrt4(v: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::_mm_sqrt_ps;
        // SAFETY: SSE2 is part of the x86_64 baseline.
        #[allow(unused_unsafe)]
        unsafe {
            Vec4::from(_mm_sqrt_ps(v.into()))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Vec4::from_array(v.to_array().map(f32::sqrt))
    }
}

/// Four 3-vectors, one per lane.
#[derive(Debug, Clone, Copy)]
pub struct V3x4 {
    /// x of each lane.
    pub x: Vec4,
    /// y of each lane.
    pub y: Vec4,
    /// z of each lane.
    pub z: Vec4,
}

impl V3x4 {
    #[inline]
    pub(crate) fn splat(v: Vec3A) -> Self {
        Self {
            x: Vec4::splat(v.x),
            y: Vec4::splat(v.y),
            z: Vec4::splat(v.z),
        }
    }
    #[inline]
    pub(crate) fn dot(self, o: Self) -> Vec4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline]
    pub(crate) fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline]
    pub(crate) fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline]
    pub(crate) fn scale(self, s: Vec4) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// Lane `k` as a Vec3A.
    #[inline]
    #[must_use]
    pub fn lane(&self, k: usize) -> Vec3A {
        Vec3A::new(self.x[k], self.y[k], self.z[k])
    }
}

/// Four rays.
#[derive(Debug, Clone, Copy)]
pub struct Rays4 {
    /// Origins.
    pub o: V3x4,
    /// Unit directions.
    pub d: V3x4,
    /// Times, seconds.
    pub time_s: Vec4,
    /// Weights.
    pub weight: Vec4,
}

/// `(cos, sin)` of `(π/4)·t`, lane-wise (same polynomials as the scalar map).
#[inline]
fn cos_sin_quarter_pi4(t: Vec4) -> (Vec4, Vec4) {
    let x = t * std::f32::consts::FRAC_PI_4;
    let x2 = x * x;
    let one = Vec4::ONE;
    let cos = one
        + x2 * (Vec4::splat(-0.5)
            + x2 * (Vec4::splat(1.0 / 24.0)
                + x2 * (Vec4::splat(-1.0 / 720.0) + x2 * Vec4::splat(1.0 / 40320.0))));
    let sin = x
        * (one
            + x2 * (Vec4::splat(-1.0 / 6.0)
                + x2 * (Vec4::splat(1.0 / 120.0)
                    + x2 * (Vec4::splat(-1.0 / 5040.0) + x2 * Vec4::splat(1.0 / 362_880.0)))));
    (cos, sin)
}

/// The concentric disk map on four lanes.
#[inline]
fn concentric4(u: Vec4, v: Vec4) -> (Vec4, Vec4) {
    let a = u * 2.0 - Vec4::ONE;
    let b = v * 2.0 - Vec4::ONE;
    let first = a.abs().cmpgt(b.abs());
    let r = Vec4::select(first, a, b);
    let t = Vec4::select(first, b / a, a / b);
    let t = Vec4::select(r.cmpeq(Vec4::ZERO), Vec4::ZERO, t);
    let (c, s) = cos_sin_quarter_pi4(t);
    (r * Vec4::select(first, c, s), r * Vec4::select(first, s, c))
}

impl Camera {
    /// Four thin-lens rays; the same geometry as [`Camera::generate_ray`].
    #[must_use]
    #[inline]
    pub fn generate_rays4(
        &self,
        film_x: Vec4,
        film_y: Vec4,
        lens_u: Vec4,
        lens_v: Vec4,
        time_u: Vec4,
    ) -> Rays4 {
        let c = self.fast_constants();
        let (lx, ly) = if c.round_aperture {
            concentric4(lens_u, lens_v)
        } else {
            let mut x = [0.0; 4];
            let mut y = [0.0; 4];
            for k in 0..4 {
                let p = self
                    .aperture()
                    .map_uniform(glam::DVec2::new(f64::from(lens_u[k]), f64::from(lens_v[k])));
                x[k] = p.x as f32;
                y[k] = p.y as f32;
            }
            (Vec4::from_array(x), Vec4::from_array(y))
        };
        let (lx, ly) = (lx * c.lens_radius_m, ly * c.lens_radius_m);
        let x = film_x - Vec4::splat(c.half_w_px);
        let y = Vec4::splat(c.half_h_px) - film_y;
        let mut p = V3x4 {
            x: x * c.focus_pitch_m,
            y: y * c.focus_pitch_m,
            z: Vec4::splat(c.focus_m),
        };
        if c.sphere {
            let inv = Vec4::splat(c.focus_m) / sqrt4(p.dot(p));
            p = p.scale(inv);
        }
        let dc = V3x4 {
            x: p.x - lx,
            y: p.y - ly,
            z: p.z,
        };
        let (r, u, f) = (
            V3x4::splat(c.right),
            V3x4::splat(c.up),
            V3x4::splat(c.forward),
        );
        let d = r.scale(dc.x).add(u.scale(dc.y)).add(f.scale(dc.z));
        let d = d.scale(sqrt4(d.dot(d)).recip());
        let o = V3x4::splat(c.origin).add(r.scale(lx)).add(u.scale(ly));
        let weight = if c.vignetting {
            let t2 = (x * x + y * y) * (c.sensor_pitch_over_d * c.sensor_pitch_over_d);
            let cos2 = (Vec4::ONE + t2).recip();
            cos2 * cos2
        } else {
            Vec4::ONE
        };
        let time_s = match (self.shutter(), &self.desc().rolling) {
            (None, _) => Vec4::ZERO,
            (Some(s), None) => Vec4::from_array(
                time_u
                    .to_array()
                    .map(|t| s.inverse_cdf(f64::from(t)) as f32),
            ),
            // Each lane's row delay, as in `Camera::generate_ray`.
            (Some(_), Some(_)) => Vec4::from_array(std::array::from_fn(|k| {
                self.time_at_row_s(f64::from(time_u[k]), f64::from(film_y[k])) as f32
            })),
        };
        Rays4 {
            o,
            d,
            time_s,
            weight,
        }
    }
}
