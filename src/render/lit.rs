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
//! With a tree (12 or more bounded primitives, rectangle lights among them) the nearest hit and
//! the shadow rays go through the packet traversal (`Bvh::traverse_n`): the nearest hit as the
//! lexicographic minimum of (distance, index), a shadow verdict as the OR of the blocking tests,
//! both independent of the visiting order, so every lane is still the flat loop's. Scenes with a
//! signed-distance shape stay on the scalar path ([`FastScene::lit_packet_eligible`]).

use super::bvh::PacketVisitor;
use super::packet::eval_n;
use super::primitives::{FastLight, FastScene, Geom, Prim, T_MIN_M};
use crate::camera::{Rays, V3};
use crate::lanes::{Lanes, Mask};
use glam::Vec3A;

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
            let near = max_element(t0.x.min(t1.x), t0.y.min(t1.y), t0.z.min(t1.z));
            let far = min_element(t0.x.max(t1.x), t0.y.max(t1.y), t0.z.max(t1.z));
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

impl FastScene {
    /// Whether [`FastScene::radiance_lit_n`] applies: a lit scene of analytic shapes.
    #[must_use]
    pub(crate) fn lit_packet_eligible(&self) -> bool {
        self.any_albedo
            && self
                .prims
                .iter()
                .all(|p| !matches!(p.geom, Geom::Sdf { .. }))
    }

    /// The flat loop's nearest hit of each lane: (distance, primitive index or −1).
    #[inline(always)]
    fn nearest_lit<L: Lanes>(&self, o: &V3<L>, d: &V3<L>, time_s: L) -> (L, L) {
        if let Some(bvh) = &self.bvh {
            let mut best = NearestLit {
                ray: LitRay {
                    prims: &self.prims,
                    o,
                    d,
                    time_s,
                },
                t: L::splat(f32::INFINITY),
                id: L::splat(-1.0),
            };
            for &i in &self.unbounded {
                best.leaf(i);
            }
            bvh.traverse_n(o, d, &mut best);
            return (best.t, best.id);
        }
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

    /// Lanes (of `todo`) whose segment `o + s·d`, `s ∈ (T_MIN_M, t_max)`, something blocks:
    /// [`FastScene::occluded`] lane by lane (stopping once every lane is blocked).
    #[inline(always)]
    fn occluded_lit<L: Lanes>(
        &self,
        o: &V3<L>,
        d: &V3<L>,
        time_s: L,
        t_max: L,
        todo: L::M,
    ) -> L::M {
        if let Some(bvh) = &self.bvh {
            let mut shadow = Blocked {
                ray: LitRay {
                    prims: &self.prims,
                    o,
                    d,
                    time_s,
                },
                t_max,
                todo,
                blocked: !L::M::all(),
            };
            for &i in &self.unbounded {
                shadow.leaf(i);
            }
            bvh.traverse_n(o, d, &mut shadow);
            return shadow.blocked & todo;
        }
        let tmin = L::splat(T_MIN_M);
        let mut blocked = !L::M::all();
        for prim in &self.prims {
            let (t, ok) = shape_hit(prim, o, d, time_s);
            blocked = blocked | (ok & t.gt(tmin) & t.lt(t_max));
            if !(todo & !blocked).any() {
                break;
            }
        }
        blocked & todo
    }

    /// Radiance of `L::N` camera rays of a lit scene (see [`FastScene::lit_packet_eligible`]),
    /// lane `k` bitwise `self.radiance` of lane `k`'s ray; `light_u[j]` holds each lane's pair
    /// (`u` lanes, `v` lanes) for the `j`-th area light.
    #[inline(always)]
    pub(crate) fn radiance_lit_n<L: Lanes>(
        &self,
        rays: &Rays<L>,
        light_u: &[[[f32; MAX_LANES]; 2]],
    ) -> V3<L> {
        let (t, id) = self.nearest_lit(&rays.o, &rays.d, rays.time_s);
        let zero = L::splat(0.0);
        let mut sh = Shading {
            out: V3::splat(self.background),
            x: V3::splat(Vec3A::ZERO),
            n: V3::splat(Vec3A::ZERO),
            albedo: V3::splat(Vec3A::ZERO),
            lit: !L::M::all(),
        };
        // Each distinct primitive some lane hit, once (the masks are disjoint).
        let mut todo = id.ge(zero);
        while todo.any() {
            let i = id.lane(todo.bits().trailing_zeros() as usize);
            let mask = id.eq(L::splat(i));
            todo = todo & !mask;
            self.shade_prim(&self.prims[i as usize], rays, t, mask, &mut sh);
        }
        if !sh.lit.any() {
            return sh.out;
        }
        let mut e = V3::splat(Vec3A::ZERO);
        let mut area = 0;
        for light in &self.lights {
            let u = match light {
                FastLight::Rect(_) => {
                    area += 1;
                    let [u, v] = &light_u[area - 1];
                    (L::load(u), L::load(v))
                }
                _ => (zero, zero),
            };
            let q = shadow_query_n(light, &sh.x, &sh.n, u);
            let todo = q.ok & sh.lit;
            if !todo.any() {
                continue;
            }
            let blocked = self.occluded_lit(&sh.x, &q.w, rays.time_s, q.t_max, todo);
            let open = todo & !blocked;
            e = select3(open, e.add(q.gain), e);
        }
        let pi = L::splat(std::f32::consts::FRAC_1_PI);
        let a = V3 {
            x: sh.albedo.x * e.x * pi,
            y: sh.albedo.y * e.y * pi,
            z: sh.albedo.z * e.z * pi,
        };
        select3(sh.lit, sh.out.add(a), sh.out)
    }

    /// Shade the lanes of `mask` (which hit `prim` at `t`) as [`FastScene::radiance`] does up to
    /// the lights: black from behind, else the emission, and for an albedo surface its
    /// shading point, normal and albedo.
    #[inline(always)]
    fn shade_prim<L: Lanes>(
        &self,
        prim: &Prim,
        rays: &Rays<L>,
        t: L,
        mask: L::M,
        sh: &mut Shading<L>,
    ) {
        let (n, st) = surface_n(prim, rays, t);
        let back = rays.d.dot(n).ge(L::splat(0.0));
        let e = eval_n(&prim.emission, st.0, st.1);
        let front = mask & !back;
        let zero = L::splat(0.0);
        // No closures over lanes: they would not inherit the caller's target features.
        let black = V3 {
            x: zero,
            y: zero,
            z: zero,
        };
        sh.out = select3(front, e, select3(mask, black, sh.out));
        let Some(albedo) = &prim.albedo else {
            return;
        };
        let p = rays.o.add(rays.d.scale(t));
        let m = max_element(p.x.abs(), p.y.abs(), p.z.abs()).max(L::splat(1.0));
        let x = p.add(n.scale(L::splat(T_MIN_M) * m));
        sh.x = select3(front, x, sh.x);
        sh.n = select3(front, n, sh.n);
        sh.albedo = select3(front, eval_n(albedo, st.0, st.1), sh.albedo);
        sh.lit = sh.lit | front;
    }
}

/// A packet of rays against the scene's primitives, for the tree's visitors.
struct LitRay<'a, L> {
    prims: &'a [Prim],
    o: &'a V3<L>,
    d: &'a V3<L>,
    time_s: L,
}

impl<L: Lanes> LitRay<'_, L> {
    /// Primitive `i`'s accepted hits past `T_MIN_M`, and their distances.
    #[inline(always)]
    fn hit(&self, i: u32) -> (L, L::M) {
        let (t, ok) = shape_hit(&self.prims[i as usize], self.o, self.d, self.time_s);
        (t, ok & t.gt(L::splat(T_MIN_M)))
    }
}

/// The nearest hit so far of each lane, by (distance, primitive index): the flat loop's answer
/// (first index wins a tie) in any visiting order.
struct NearestLit<'a, L> {
    ray: LitRay<'a, L>,
    t: L,
    id: L,
}

impl<L: Lanes> PacketVisitor<L> for NearestLit<'_, L> {
    #[inline(always)]
    fn bound(&self) -> L {
        self.t
    }
    #[inline(always)]
    fn leaf(&mut self, i: u32) {
        let (t, ok) = self.ray.hit(i);
        let fi = L::splat(i as f32);
        let nearer = t.lt(self.t) | (t.eq(self.t) & fi.lt(self.id));
        let hit = ok & nearer;
        self.t = L::select(hit, t, self.t);
        self.id = L::select(hit, fi, self.id);
    }
}

/// The lanes of `todo` some primitive blocks before `t_max`; lanes done (blocked, or not in
/// `todo`) bound the traversal at −∞, so it stops entering boxes once every lane is done.
struct Blocked<'a, L: Lanes> {
    ray: LitRay<'a, L>,
    t_max: L,
    todo: L::M,
    blocked: L::M,
}

impl<L: Lanes> PacketVisitor<L> for Blocked<'_, L> {
    #[inline(always)]
    fn bound(&self) -> L {
        L::select(
            self.todo & !self.blocked,
            self.t_max,
            L::splat(f32::NEG_INFINITY),
        )
    }
    #[inline(always)]
    fn leaf(&mut self, i: u32) {
        let (t, ok) = self.ray.hit(i);
        self.blocked = self.blocked | (ok & t.lt(self.t_max));
    }
}

/// What shading leaves for the lights, per lane.
struct Shading<L: Lanes> {
    /// Radiance so far: background, black (back faces) or emission.
    out: V3<L>,
    /// Shading point, pushed off the surface as the scalar path does.
    x: V3<L>,
    /// Unit normal.
    n: V3<L>,
    /// Albedo at the hit.
    albedo: V3<L>,
    /// Lanes on the front of an albedo surface.
    lit: L::M,
}

/// glam's `Vec3A::max_element` on SSE, lane-wise: `max(max(x, z), max(y, z))`.
#[inline(always)]
fn max_element<L: Lanes>(x: L, y: L, z: L) -> L {
    x.max(z).max(y.max(z))
}

/// glam's `Vec3A::min_element` on SSE, lane-wise: `min(min(x, z), min(y, z))`.
#[inline(always)]
fn min_element<L: Lanes>(x: L, y: L, z: L) -> L {
    x.min(z).min(y.min(z))
}

/// `m ? a : b`, lane-wise.
#[inline(always)]
fn select3<L: Lanes>(m: L::M, a: V3<L>, b: V3<L>) -> V3<L> {
    V3 {
        x: L::select(m, a.x, b.x),
        y: L::select(m, a.y, b.y),
        z: L::select(m, a.z, b.z),
    }
}

/// `v / s`, component-wise.
#[inline(always)]
fn div<L: Lanes>(v: V3<L>, s: L) -> V3<L> {
    V3 {
        x: v.x / s,
        y: v.y / s,
        z: v.z / s,
    }
}

/// [`Prim::surface`] lane-wise, bitwise: the unit normal and texture coordinates at `o + t·d`.
#[inline(always)]
fn surface_n<L: Lanes>(prim: &Prim, r: &Rays<L>, t: L) -> (V3<L>, (L, L)) {
    let o = if prim.moving {
        r.o.sub(V3::splat(prim.velocity).scale(r.time_s))
    } else {
        r.o
    };
    let p = o.add(r.d.scale(t));
    match &prim.geom {
        Geom::Sphere { c, .. } => {
            let q = p.sub(V3::splat(*c));
            (div(q, q.dot(q).sqrt()), (q.x, q.z))
        }
        Geom::Rect { c, n, uh, vh, .. } => {
            let q = p.sub(V3::splat(*c));
            (
                V3::splat(*n),
                (q.dot(V3::splat(*uh)), q.dot(V3::splat(*vh))),
            )
        }
        Geom::Disk { c, n, b1, b2, .. } | Geom::Plane { c, n, b1, b2 } => {
            let q = p.sub(V3::splat(*c));
            (
                V3::splat(*n),
                (q.dot(V3::splat(*b1)), q.dot(V3::splat(*b2))),
            )
        }
        Geom::Box { c, h } => {
            let q = p.sub(V3::splat(*c));
            let s = V3 {
                x: q.x / L::splat(h.x),
                y: q.y / L::splat(h.y),
                z: q.z / L::splat(h.z),
            };
            let (ax, ay, az) = (s.x.abs(), s.y.abs(), s.z.abs());
            let on_x = ax.ge(ay) & ax.ge(az);
            let on_y = !on_x & ay.ge(az);
            let on_z = !on_x & !on_y;
            let zero = L::splat(0.0);
            let n = V3 {
                x: L::select(on_x, signum(s.x), zero),
                y: L::select(on_y, signum(s.y), zero),
                z: L::select(on_z, signum(s.z), zero),
            };
            (n, (q.x, q.z))
        }
        Geom::Sdf { .. } => unreachable!("not lit-packet eligible"),
    }
}

/// `f32::signum` lane-wise: ±1 by the sign bit, NaN stays NaN.
#[inline(always)]
fn signum<L: Lanes>(x: L) -> L {
    L::select(x.eq(x), L::splat(1.0).copysign(x), x)
}

/// [`FastLight::shadow_query`] lane-wise, bitwise: the lanes it gives a query for, the shadow
/// ray's direction and far end, and the unblocked irradiance.
struct ShadowQueryN<L: Lanes> {
    ok: L::M,
    w: V3<L>,
    t_max: L,
    gain: V3<L>,
}

#[inline(always)]
fn shadow_query_n<L: Lanes>(light: &FastLight, x: &V3<L>, n: &V3<L>, u: (L, L)) -> ShadowQueryN<L> {
    let zero = L::splat(0.0);
    match *light {
        FastLight::Point { p, i } => {
            let to = V3::splat(p).sub(*x);
            let d2 = to.dot(to);
            let dist = d2.sqrt();
            let w = div(to, dist);
            let cos = n.dot(w);
            ShadowQueryN {
                ok: cos.gt(zero),
                w,
                t_max: dist,
                gain: V3::splat(i).scale(cos / d2),
            }
        }
        FastLight::Directional { w, e } => {
            let w = V3::splat(w);
            let cos = n.dot(w);
            ShadowQueryN {
                ok: cos.gt(zero),
                w,
                t_max: L::splat(f32::INFINITY),
                gain: V3::splat(e).scale(cos),
            }
        }
        FastLight::Rect(r) => {
            let one = L::splat(1.0);
            let (sx, sy) = (u.0 * L::splat(2.0) - one, u.1 * L::splat(2.0) - one);
            let y = V3::splat(r.c)
                .add(V3::splat(r.u).scale(sx))
                .add(V3::splat(r.v).scale(sy));
            let to = y.sub(*x);
            let d2 = to.dot(to);
            let dist = d2.sqrt();
            let w = div(to, dist);
            let cos_x = n.dot(w);
            // `-(nl · w)`; where it is ±0 the query is refused either way.
            let cos_y = zero - V3::splat(r.n).dot(w);
            ShadowQueryN {
                ok: cos_x.gt(zero) & cos_y.gt(zero),
                w,
                t_max: dist * L::splat(1.0 - 1e-4),
                gain: V3::splat(r.l).scale(cos_x * cos_y * L::splat(r.area) / d2),
            }
        }
    }
}
