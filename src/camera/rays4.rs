//! Thin-lens rays a packet at a time (4 SSE lanes via `glam::Vec4`, or 8 AVX2 lanes, see
//! [`crate::lanes`]): the packet form of [`Camera::generate_ray`], used by the renderer's packet
//! path (`render::packet`).
//!
//! Same geometry and the same per-sample random numbers as the scalar ray; lanes agree with it
//! to f32 rounding (tested in `render::packet`), not bitwise; a lane's value does not depend on
//! the packet width (bitwise, `tests/render_simd.rs`).

use super::Camera;
use crate::lanes::Lanes;
use glam::Vec3A;
#[cfg(test)]
use glam::Vec4;

/// 3-vectors, one per lane of `L`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct V3<L> {
    /// x of each lane.
    pub(crate) x: L,
    /// y of each lane.
    pub(crate) y: L,
    /// z of each lane.
    pub(crate) z: L,
}

/// Four 3-vectors, one per lane.
#[cfg(test)]
pub(crate) type V3x4 = V3<Vec4>;

impl<L: Lanes> V3<L> {
    #[inline(always)]
    pub(crate) fn splat(v: Vec3A) -> Self {
        Self {
            x: L::splat(v.x),
            y: L::splat(v.y),
            z: L::splat(v.z),
        }
    }
    #[inline(always)]
    pub(crate) fn dot(self, o: Self) -> L {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub(crate) fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline(always)]
    pub(crate) fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    pub(crate) fn scale(self, s: L) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

#[cfg(test)]
impl V3x4 {
    /// Lane `k` as a Vec3A.
    #[inline]
    #[must_use]
    pub(crate) fn lane(&self, k: usize) -> Vec3A {
        Vec3A::new(self.x[k], self.y[k], self.z[k])
    }
}

/// A packet of rays, one per lane of `L`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rays<L> {
    /// Origins.
    pub(crate) o: V3<L>,
    /// Unit directions.
    pub(crate) d: V3<L>,
    /// Times, seconds.
    pub(crate) time_s: L,
    /// Weights.
    pub(crate) weight: L,
}

/// Four rays.
#[cfg(test)]
pub(crate) type Rays4 = Rays<Vec4>;

/// `(cos, sin)` of `(π/4)·t`, lane-wise (same polynomials as the scalar map).
#[inline(always)]
fn cos_sin_quarter_pi<L: Lanes>(t: L) -> (L, L) {
    let c = L::splat;
    let x = t * c(std::f32::consts::FRAC_PI_4);
    let x2 = x * x;
    let one = c(1.0);
    let cos = one
        + x2 * (c(-0.5) + x2 * (c(1.0 / 24.0) + x2 * (c(-1.0 / 720.0) + x2 * c(1.0 / 40320.0))));
    let sin = x
        * (one
            + x2 * (c(-1.0 / 6.0)
                + x2 * (c(1.0 / 120.0) + x2 * (c(-1.0 / 5040.0) + x2 * c(1.0 / 362_880.0)))));
    (cos, sin)
}

/// The concentric disk map, lane-wise.
#[inline(always)]
fn concentric<L: Lanes>(u: L, v: L) -> (L, L) {
    let (one, zero) = (L::splat(1.0), L::splat(0.0));
    let a = u * L::splat(2.0) - one;
    let b = v * L::splat(2.0) - one;
    let first = a.abs().gt(b.abs());
    let r = L::select(first, a, b);
    let t = L::select(first, b / a, a / b);
    let t = L::select(r.eq(zero), zero, t);
    let (c, s) = cos_sin_quarter_pi(t);
    (r * L::select(first, c, s), r * L::select(first, s, c))
}

impl Camera {
    /// Four thin-lens rays; the same geometry as [`Camera::generate_ray`].
    #[cfg(test)]
    #[must_use]
    #[inline]
    pub(crate) fn generate_rays4(
        &self,
        film_x: Vec4,
        film_y: Vec4,
        lens_u: Vec4,
        lens_v: Vec4,
        time_u: Vec4,
    ) -> Rays4 {
        self.generate_rays(film_x, film_y, lens_u, lens_v, time_u)
    }

    /// Each lane's point on the unit aperture for its lens sample: the concentric map for a
    /// round aperture, else the aperture's own map in f64, rounded to f32 (bitwise the scalar
    /// path's lens point).
    #[inline(always)]
    fn unit_lens_points<L: Lanes>(&self, round_aperture: bool, lens_u: L, lens_v: L) -> (L, L) {
        if round_aperture {
            return concentric(lens_u, lens_v);
        }
        let p: [glam::Vec2; 16] = std::array::from_fn(|k| {
            if k < L::N {
                let u = glam::DVec2::new(f64::from(lens_u.lane(k)), f64::from(lens_v.lane(k)));
                self.aperture().map_uniform(u).as_vec2()
            } else {
                glam::Vec2::ZERO
            }
        });
        (L::from_fn(|k| p[k].x), L::from_fn(|k| p[k].y))
    }

    /// Each lane's lens point (metres, camera frame), film offset from the centre (pixels, y up)
    /// and point on the focus plane (metres), the start that both packet ray generators share.
    #[inline(always)]
    fn lens_and_focus_points<L: Lanes>(
        &self,
        film_x: L,
        film_y: L,
        lens_u: L,
        lens_v: L,
    ) -> ([L; 2], [L; 2], V3<L>) {
        let c = self.fast_constants();
        let s = L::splat;
        let (ux, uy) = self.unit_lens_points(c.round_aperture, lens_u, lens_v);
        let (lx, ly) = (ux * s(c.lens_radius_m), uy * s(c.lens_radius_m));
        let x = film_x - s(c.half_w_px);
        let y = s(c.half_h_px) - film_y;
        let p = V3 {
            x: x * s(c.focus_pitch_m),
            y: y * s(c.focus_pitch_m),
            z: s(c.focus_m),
        };
        ([lx, ly], [x, y], p)
    }

    /// A packet of thin-lens rays, one per lane; the same geometry as [`Camera::generate_ray`].
    #[inline(always)]
    pub(crate) fn generate_rays<L: Lanes>(
        &self,
        film_x: L,
        film_y: L,
        lens_u: L,
        lens_v: L,
        time_u: L,
    ) -> Rays<L> {
        let c = self.fast_constants();
        let s = L::splat;
        let ([lx, ly], [x, y], mut p) = self.lens_and_focus_points(film_x, film_y, lens_u, lens_v);
        if c.sphere {
            let inv = s(c.focus_m) / p.dot(p).sqrt();
            p = p.scale(inv);
        }
        let dc = V3 {
            x: p.x - lx,
            y: p.y - ly,
            z: p.z,
        };
        let (r, u, f) = (V3::splat(c.right), V3::splat(c.up), V3::splat(c.forward));
        let d = r.scale(dc.x).add(u.scale(dc.y)).add(f.scale(dc.z));
        let d = d.scale(d.dot(d).sqrt().recip());
        let o = V3::splat(c.origin).add(r.scale(lx)).add(u.scale(ly));
        let weight = if c.vignetting {
            let t2 = (x * x + y * y) * s(c.sensor_pitch_over_d * c.sensor_pitch_over_d);
            let cos2 = (s(1.0) + t2).recip();
            cos2 * cos2
        } else {
            s(1.0)
        };
        let time_s = match (self.shutter(), &self.desc().rolling) {
            (None, _) => s(0.0),
            (Some(sh), None) => L::from_fn(|k| sh.inverse_cdf(f64::from(time_u.lane(k))) as f32),
            // Each lane's row delay, as in `Camera::generate_ray`.
            (Some(_), Some(_)) => L::from_fn(|k| {
                self.time_at_row_s(f64::from(time_u.lane(k)), f64::from(film_y.lane(k))) as f32
            }),
        };
        Rays {
            o,
            d,
            time_s,
            weight,
        }
    }
}

impl Camera {
    /// Whether [`Camera::scalar_rays`] applies: the thin lens without a vignetting model
    /// (a real lens and a vignetting model take [`Camera::generate_ray`]'s f64 path).
    #[must_use]
    pub(crate) fn has_scalar_rays(&self) -> bool {
        self.desc().lens_system.is_none() && !self.has_vignetting_model()
    }

    /// A packet of thin-lens rays whose lane `k` is **bitwise** [`Camera::generate_ray`] of that
    /// lane's sample: its operations in its order (directions divided by their length, not
    /// multiplied by its reciprocal; the sphere's focus point likewise; vignetting from the
    /// scaled film offsets). Only where [`Camera::has_scalar_rays`]. The sample comes as
    /// `[film_x, film_y, lens_u, lens_v, time_u]`, as for `render::scalar_ray_lanes`, the
    /// per-lane fallback where this does not apply.
    #[inline(always)]
    pub(crate) fn scalar_rays<L: Lanes>(
        &self,
        [film_x, film_y, lens_u, lens_v, time_u]: [L; 5],
    ) -> Rays<L> {
        let c = self.fast_constants();
        let s = L::splat;
        let ([lx, ly], [x, y], mut p) = self.lens_and_focus_points(film_x, film_y, lens_u, lens_v);
        if c.sphere {
            let len = p.dot(p).sqrt();
            let f = s(c.focus_m);
            p = V3 {
                x: p.x / len * f,
                y: p.y / len * f,
                z: p.z / len * f,
            };
        }
        let dc = V3 {
            x: p.x - lx,
            y: p.y - ly,
            z: p.z - s(0.0),
        };
        let (r, u, f) = (V3::splat(c.right), V3::splat(c.up), V3::splat(c.forward));
        let v = r.scale(dc.x).add(u.scale(dc.y)).add(f.scale(dc.z));
        let len = v.dot(v).sqrt();
        let d = V3 {
            x: v.x / len,
            y: v.y / len,
            z: v.z / len,
        };
        let weight = if c.vignetting {
            let (tx, ty) = (x * s(c.sensor_pitch_over_d), y * s(c.sensor_pitch_over_d));
            let cos2 = s(1.0) / (s(1.0) + (tx * tx + ty * ty));
            cos2 * cos2
        } else {
            s(1.0)
        };
        let time_s = match self.shutter() {
            None => s(0.0),
            Some(_) => L::from_fn(|k| {
                self.time_at_row_s(f64::from(time_u.lane(k)), f64::from(film_y.lane(k))) as f32
            }),
        };
        Rays {
            o: V3::splat(c.origin).add(r.scale(lx)).add(u.scale(ly)),
            d,
            time_s,
            weight,
        }
    }
}
