//! Lit scenes (albedo surfaces under point, directional and rectangle lights) a packet of camera
//! samples at a time, **bitwise** the scalar path ([`FastScene::radiance`]):
//! - camera rays and light samples are the scalar ones, one lane each;
//! - the nearest hit and every shadow ray are tested against all primitives at once on `L::N`
//!   lanes, with each shape's test written as the scalar [`Prim::intersect`] (the same f32
//!   operations in the same order, and the same rejections, NaN included), so every lane's hit
//!   and every occlusion verdict is the scalar one;
//! - shading runs per lane through the scalar code ([`Prim::surface`], `Tex::eval`,
//!   [`FastLight::shadow_query`]), accumulating each lane's irradiance in light order.
//!
//! Scenes with a tree or a signed-distance shape stay on the scalar path
//! ([`FastScene::lit_packet_eligible`]).

use super::primitives::{FastLight, FastScene, Geom, Prim, T_MIN_M};
use crate::camera::{Rays, V3};
use crate::lanes::{Lanes, Mask};
use glam::{Vec2, Vec3A};

/// The widest packet (AVX-512).
const MAX_LANES: usize = 16;

/// The shape test of `prim` on a packet, as [`Prim::intersect`] computes it lane by lane: the
/// hit distance and the lanes the shape accepts (before the `(T_MIN_M, t_max)` window).
#[inline(always)]
fn shape_hit<L: Lanes>(prim: &Prim, o: &V3<L>, d: &V3<L>, time_s: L) -> (L, L::M) {
    let o = if prim.moving {
        o.sub(V3::splat(prim.velocity).scale(time_s))
    } else {
        *o
    };
    let (zero, one) = (L::splat(0.0), L::splat(1.0));
    match &prim.geom {
        Geom::Sphere { c, r2 } => {
            let oc = V3::splat(*c).sub(o);
            let b = oc.dot(*d);
            let perp = oc.sub(d.scale(b));
            let disc = L::splat(*r2) - perp.dot(perp);
            let q = disc.sqrt();
            let t0 = b - q;
            let t = L::select(t0.gt(L::splat(T_MIN_M)), t0, b + q);
            (t, !disc.lt(zero))
        }
        Geom::Rect { c, n, du, dv, .. } => {
            let (t, ok) = plane_hit(*c, *n, &o, d);
            let p = o.add(d.scale(t)).sub(V3::splat(*c));
            let a = p.dot(V3::splat(*du)).abs();
            let b = p.dot(V3::splat(*dv)).abs();
            (t, ok & !a.gt(one) & !b.gt(one))
        }
        Geom::Disk { c, n, r2, .. } => {
            let (t, ok) = plane_hit(*c, *n, &o, d);
            let p = o.add(d.scale(t)).sub(V3::splat(*c));
            (t, ok & !p.dot(p).gt(L::splat(*r2)))
        }
        Geom::Plane { c, n, .. } => plane_hit(*c, *n, &o, d),
        Geom::Box { c, h } => {
            let (lo, hi) = (V3::splat(*c - *h), V3::splat(*c + *h));
            let inv = V3 {
                x: d.x.recip(),
                y: d.y.recip(),
                z: d.z.recip(),
            };
            let t0 = lo.sub(o);
            let t1 = hi.sub(o);
            let t0 = V3 {
                x: t0.x * inv.x,
                y: t0.y * inv.y,
                z: t0.z * inv.z,
            };
            let t1 = V3 {
                x: t1.x * inv.x,
                y: t1.y * inv.y,
                z: t1.z * inv.z,
            };
            // glam's `max_element` / `min_element` on SSE: op(op(x, z), op(y, z)).
            let (ax, ay, az) = (t0.x.min(t1.x), t0.y.min(t1.y), t0.z.min(t1.z));
            let near = ax.max(az).max(ay.max(az));
            let (bx, by, bz) = (t0.x.max(t1.x), t0.y.max(t1.y), t0.z.max(t1.z));
            let far = bx.min(bz).min(by.min(bz));
            let tmin = L::splat(T_MIN_M);
            let t = L::select(near.gt(tmin), near, far);
            (t, !near.gt(far) & !far.le(tmin))
        }
        Geom::Sdf { .. } => unreachable!("not lit-packet eligible"),
    }
}

/// `plane_t` of the scalar path on a packet: the distance, and the lanes not parallel.
#[inline(always)]
fn plane_hit<L: Lanes>(c: Vec3A, n: Vec3A, o: &V3<L>, d: &V3<L>) -> (L, L::M) {
    let n = V3::splat(n);
    let denom = d.dot(n);
    let t = V3::splat(c).sub(*o).dot(n) / denom;
    (t, !denom.eq(L::splat(0.0)))
}

/// Lane-transposed vectors.
#[inline(always)]
fn gather<L: Lanes>(v: &[Vec3A; MAX_LANES]) -> V3<L> {
    V3 {
        x: L::from_fn(|k| v[k].x),
        y: L::from_fn(|k| v[k].y),
        z: L::from_fn(|k| v[k].z),
    }
}

impl FastScene {
    /// Whether [`FastScene::radiance_lit_n`] applies: a lit scene without a tree, of analytic
    /// shapes.
    #[must_use]
    pub(crate) fn lit_packet_eligible(&self) -> bool {
        self.any_albedo
            && self.bvh.is_none()
            && self
                .prims
                .iter()
                .all(|p| !matches!(p.geom, Geom::Sdf { .. }))
    }

    /// The flat loop's nearest hit of each lane: (distance, primitive index or −1).
    #[inline(always)]
    fn nearest_lit<L: Lanes>(&self, o: &V3<L>, d: &V3<L>, time_s: L) -> (L, L) {
        let tmin = L::splat(T_MIN_M);
        let mut t_best = L::splat(f32::INFINITY);
        let mut id = L::splat(-1.0);
        for (i, prim) in self.prims.iter().enumerate() {
            let (t, ok) = shape_hit(prim, o, d, time_s);
            let hit = ok & t.gt(tmin) & t.lt(t_best);
            t_best = L::select(hit, t, t_best);
            id = L::select(hit, L::splat(i as f32), id);
        }
        (t_best, id)
    }

    /// Lanes (bits of `todo`) whose segment `o + s·d`, `s ∈ (T_MIN_M, t_max)`, something
    /// blocks: [`FastScene::occluded`] lane by lane (stopping once every lane is blocked).
    #[inline(always)]
    fn occluded_lit<L: Lanes>(&self, o: &V3<L>, d: &V3<L>, time_s: L, t_max: L, todo: u32) -> u32 {
        let tmin = L::splat(T_MIN_M);
        let mut blocked = !L::M::all();
        for prim in &self.prims {
            let (t, ok) = shape_hit(prim, o, d, time_s);
            blocked = blocked | (ok & t.gt(tmin) & t.lt(t_max));
            if todo & !blocked.bits() == 0 {
                break;
            }
        }
        blocked.bits() & todo
    }

    /// Radiance of `L::N` camera rays of a lit scene (see [`FastScene::lit_packet_eligible`]),
    /// lane `k` bitwise `self.radiance` of lane `k`'s ray with `light_u(k, ·)`; `light_u(k, j)` is lane `k`'s
    /// pair for the `j`-th area light.
    #[inline(always)]
    pub(crate) fn radiance_lit_n<L: Lanes>(
        &self,
        rays: &Rays<L>,
        light_u: impl Fn(usize, u32) -> Vec2,
    ) -> [Vec3A; MAX_LANES] {
        let n = L::N;
        let time_s = rays.time_s;
        let (t, id) = self.nearest_lit(&rays.o, &rays.d, time_s);
        let mut out = [Vec3A::ZERO; MAX_LANES];
        // Shading points of the lit lanes: point, normal, albedo.
        let mut x = [Vec3A::ZERO; MAX_LANES];
        let mut nrm = [Vec3A::ZERO; MAX_LANES];
        let mut albedo = [Vec3A::ZERO; MAX_LANES];
        let mut lit = 0u32;
        for k in 0..n {
            let lane = |v: &V3<L>| Vec3A::new(v.x.lane(k), v.y.lane(k), v.z.lane(k));
            let (o, d, ts) = (lane(&rays.o), lane(&rays.d), time_s.lane(k));
            let i = id.lane(k);
            if i < 0.0 {
                out[k] = self.background;
                continue;
            }
            let prim = &self.prims[i as usize];
            let tk = t.lane(k);
            let (nk, st) = prim.surface(o, d, ts, tk);
            if d.dot(nk) >= 0.0 {
                continue; // back face: black
            }
            out[k] = prim.emission.eval(st);
            if let Some(a) = &prim.albedo {
                let p = o + d * tk;
                x[k] = p + nk * (T_MIN_M * p.abs().max_element().max(1.0));
                nrm[k] = nk;
                albedo[k] = a.eval(st);
                lit |= 1 << k;
            }
        }
        if lit == 0 {
            return out;
        }
        let mut e = [Vec3A::ZERO; MAX_LANES];
        let xo = gather::<L>(&x);
        let mut area = 0;
        for light in &self.lights {
            let j = area;
            if matches!(light, FastLight::Rect { .. }) {
                area += 1;
            }
            let mut w = [Vec3A::Z; MAX_LANES];
            let mut t_max = [-1.0f32; MAX_LANES];
            let mut gain = [Vec3A::ZERO; MAX_LANES];
            let mut todo = 0u32;
            for k in 0..n {
                if lit & (1 << k) == 0 {
                    continue;
                }
                let u = if j < area { light_u(k, j) } else { Vec2::ZERO };
                if let Some(q) = light.shadow_query(x[k], nrm[k], u) {
                    (w[k], t_max[k], gain[k]) = (q.w, q.t_max, q.irradiance);
                    todo |= 1 << k;
                }
            }
            if todo == 0 {
                continue;
            }
            let blocked = self.occluded_lit(
                &xo,
                &gather::<L>(&w),
                time_s,
                L::from_fn(|k| t_max[k]),
                todo,
            );
            let mut open = todo & !blocked;
            while open != 0 {
                let k = open.trailing_zeros() as usize;
                open &= open - 1;
                e[k] += gain[k];
            }
        }
        let mut rest = lit;
        while rest != 0 {
            let k = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            out[k] += albedo[k] * e[k] * std::f32::consts::FRAC_1_PI;
        }
        out
    }
}
