//! A packet of camera samples at a time (4 SSE lanes via `glam::Vec4`, or 8 AVX2 lanes; see
//! [`crate::lanes`]) for emission-only scenes of spheres, rectangles, disks and planes: the
//! benchmark's hot path. The rays come from `Camera::generate_rays`.
//!
//! Same geometry and the same per-sample random numbers as the scalar path
//! ([`super::primitives`]); results agree with it to f32 rounding (tested), not bitwise. Every
//! operation is lane-wise, so a lane's value is bitwise the same at any packet width.
//! Shading (texture lookup, one-sided test) runs per distinct primitive hit.

use super::bvh::PacketVisitor;
use super::primitives::{FastScene, Geom, Prim, T_MIN_M, Tex};
use crate::camera::{Rays, V3};
use crate::lanes::{Lanes, Mask};
use glam::Vec3A;

impl FastScene {
    /// Whether [`FastScene::radiance4`] applies: emission only, analytic planar shapes and spheres.
    #[must_use]
    pub fn packet_eligible(&self) -> bool {
        !self.any_albedo
            && self.prims.iter().all(|p| {
                matches!(
                    p.geom,
                    Geom::Sphere { .. }
                        | Geom::Rect { .. }
                        | Geom::Disk { .. }
                        | Geom::Plane { .. }
                )
            })
    }

    /// Hit distances of a packet of rays with primitive `prim` (moved to each lane's time) and
    /// the lanes whose hit lies on the shape (any distance).
    #[inline(always)]
    fn hit_n<L: Lanes>(prim: &Prim, r: &Rays<L>) -> (L, L::M) {
        let tmin = L::splat(T_MIN_M);
        let o = if prim.moving {
            r.o.sub(V3::splat(prim.velocity).scale(r.time_s))
        } else {
            r.o
        };
        let d = r.d;
        match &prim.geom {
            Geom::Sphere { c, r2 } => {
                let oc = V3::splat(*c).sub(o);
                let b = oc.dot(d);
                let perp = oc.sub(d.scale(b));
                let disc = L::splat(*r2) - perp.dot(perp);
                let q = disc.max(L::splat(0.0)).sqrt();
                let t0 = b - q;
                let t = L::select(t0.gt(tmin), t0, b + q);
                (t, disc.ge(L::splat(0.0)))
            }
            Geom::Rect { c, n, du, dv, .. } => {
                let (t, p) = plane_n(*c, *n, o, d);
                let a = p.dot(V3::splat(*du)).abs();
                let b = p.dot(V3::splat(*dv)).abs();
                let one = L::splat(1.0);
                (t, a.le(one) & b.le(one))
            }
            Geom::Disk { c, n, r2, .. } => {
                let (t, p) = plane_n(*c, *n, o, d);
                (t, p.dot(p).le(L::splat(*r2)))
            }
            Geom::Plane { c, n, .. } => {
                let (t, _) = plane_n(*c, *n, o, d);
                (t, L::M::all())
            }
            Geom::Box { .. } | Geom::Sdf { .. } => unreachable!("not packet eligible"),
        }
    }

    /// Nearest hits of a packet: (distance, primitive index as f32 or −1). With a tree, ties
    /// are broken by index, so the answer is the flat loop's. Without one, only the primitives
    /// of `reach` are tested (ascending indices, every primitive some lane can hit:
    /// [`super::beam`]), or every primitive when it is `None`: the same answer bitwise, since a
    /// primitive no lane hits changes no lane.
    #[inline(always)]
    fn intersect_n<L: Lanes>(&self, r: &Rays<L>, reach: Option<&[u32]>) -> (L, L) {
        let Some(bvh) = &self.bvh else {
            let mut best = (L::splat(f32::INFINITY), L::splat(-1.0));
            match reach {
                Some(reach) => {
                    for &i in reach {
                        self.flat_step(i, r, &mut best);
                    }
                }
                None => {
                    for i in 0..self.prims.len() as u32 {
                        self.flat_step(i, r, &mut best);
                    }
                }
            }
            return best;
        };
        let mut best = NearestHit {
            prims: &self.prims,
            r,
            t: L::splat(f32::INFINITY),
            id: L::splat(-1.0),
        };
        for &i in &self.unbounded {
            best.leaf(i);
        }
        bvh.traverse_n(&r.o, &r.d, &mut best);
        (best.t, best.id)
    }

    /// One step of the flat nearest-hit loop: primitive `i` against the best `(t, id)` so far.
    #[inline(always)]
    fn flat_step<L: Lanes>(&self, i: u32, r: &Rays<L>, (t_best, id): &mut (L, L)) {
        let (t, ok) = Self::hit_n(&self.prims[i as usize], r);
        let hit = ok & t.gt(L::splat(T_MIN_M)) & t.lt(*t_best);
        *t_best = L::select(hit, t, *t_best);
        *id = L::select(hit, L::splat(i as f32), *id);
    }

    /// Radiance of four rays (emission only; see [`FastScene::packet_eligible`]), one lane per
    /// ray: the packet radiance (`radiance_n`) on 4 lanes.
    #[cfg(test)]
    pub fn radiance4(&self, r: &crate::camera::Rays4) -> crate::camera::V3x4 {
        self.radiance_n(r, None)
    }

    /// Radiance of a packet (emission only; see [`FastScene::packet_eligible`]), one lane per
    /// ray. Shading runs on all lanes once per distinct primitive that some lane hit; the same
    /// arithmetic as [`super::primitives::Prim::surface`] and `Tex::eval`, so lanes agree with
    /// the scalar path. `reach`: as for `intersect_n`.
    #[inline(always)]
    pub(crate) fn radiance_n<L: Lanes>(&self, r: &Rays<L>, reach: Option<&[u32]>) -> V3<L> {
        let (t, id) = self.intersect_n(r, reach);
        let mut out = V3::splat(self.background);
        let zero = L::splat(0.0);
        // Each distinct primitive hit by some lane, once: the first lane left, then every lane
        // with its primitive (lanes have one primitive each, so the masks are disjoint and the
        // order does not matter).
        let mut todo = id.ge(zero);
        while todo.any() {
            let i = id.lane(todo.bits().trailing_zeros() as usize);
            let prim = &self.prims[i as usize];
            let mask = id.eq(L::splat(i));
            todo = todo & !mask;
            let o = if prim.moving {
                r.o.sub(V3::splat(prim.velocity).scale(r.time_s))
            } else {
                r.o
            };
            let p = o.add(r.d.scale(t));
            // Front face: d·n < 0 (the sphere's outward normal is along p − c).
            let (front, s, tt) = match &prim.geom {
                Geom::Sphere { c, .. } => {
                    let q = p.sub(V3::splat(*c));
                    (r.d.dot(q).lt(zero), q.x, q.z)
                }
                Geom::Rect { c, n, uh, vh, .. } => {
                    let q = p.sub(V3::splat(*c));
                    let front = r.d.dot(V3::splat(*n)).lt(zero);
                    (front, q.dot(V3::splat(*uh)), q.dot(V3::splat(*vh)))
                }
                Geom::Disk { c, n, b1, b2, .. } | Geom::Plane { c, n, b1, b2 } => {
                    let q = p.sub(V3::splat(*c));
                    let front = r.d.dot(V3::splat(*n)).lt(zero);
                    (front, q.dot(V3::splat(*b1)), q.dot(V3::splat(*b2)))
                }
                Geom::Box { .. } | Geom::Sdf { .. } => unreachable!("not packet eligible"),
            };
            let e = eval_n(&prim.emission, s, tt);
            let lit = mask & front;
            let black = mask & !front;
            out = V3 {
                x: L::select(black, zero, L::select(lit, e.x, out.x)),
                y: L::select(black, zero, L::select(lit, e.y, out.y)),
                z: L::select(black, zero, L::select(lit, e.z, out.z)),
            };
        }
        out
    }
}

/// The nearest hit so far of each lane, by (distance, primitive index).
struct NearestHit<'a, L> {
    prims: &'a [Prim],
    r: &'a Rays<L>,
    t: L,
    id: L,
}

impl<L: Lanes> PacketVisitor<L> for NearestHit<'_, L> {
    #[inline(always)]
    fn bound(&self) -> L {
        self.t
    }
    #[inline(always)]
    fn leaf(&mut self, i: u32) {
        let (t, ok) = FastScene::hit_n(&self.prims[i as usize], self.r);
        let fi = L::splat(i as f32);
        let nearer = t.lt(self.t) | (t.eq(self.t) & fi.lt(self.id));
        let hit = ok & t.gt(L::splat(T_MIN_M)) & nearer;
        self.t = L::select(hit, t, self.t);
        self.id = L::select(hit, fi, self.id);
    }
}

/// A texture at points `(s, t)`, lane-wise; the same cells as `Tex::eval`.
#[inline(always)]
pub(super) fn eval_n<L: Lanes>(tex: &Tex, s: L, t: L) -> V3<L> {
    match *tex {
        Tex::Constant(c) => V3::splat(c),
        Tex::Checker { c0, c1, inv_size } => {
            let k = L::splat(inv_size);
            let even = L::checker_even(s * k, t * k);
            V3 {
                x: L::select(even, L::splat(c0.x), L::splat(c1.x)),
                y: L::select(even, L::splat(c0.y), L::splat(c1.y)),
                z: L::select(even, L::splat(c0.z), L::splat(c1.z)),
            }
        }
    }
}

/// Plane hit distance and hit point relative to `c`.
#[inline(always)]
fn plane_n<L: Lanes>(c: Vec3A, n: Vec3A, o: V3<L>, d: V3<L>) -> (L, V3<L>) {
    let n4 = V3::splat(n);
    let c4 = V3::splat(c);
    let t = c4.sub(o).dot(n4) / d.dot(n4);
    let p = o.add(d.scale(t)).sub(c4);
    (t, p)
}

/// The packet tests' (aperture, focus surface) pairs: the concentric map on a plane, and an
/// aperture's own map on a sphere.
#[cfg(test)]
pub(super) const PACKET_CASES: [(&str, &str); 2] = [
    (r#"{"shape": "circle"}"#, "plane"),
    (r#"{"shape": "polygon", "blades": 5}"#, "sphere"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::scene::Scene;
    use glam::{Vec2, Vec4};

    fn scene(aperture: &str, focus_surface: &str) -> Scene {
        let text = format!(
            r#"{{"camera": {{"resolution_px": [40, 30], "sensor_width_mm": 36, "focal_length_mm": 50,
                "f_number": 2, "focus_distance_m": 3, "aperture": {aperture},
                "focus_surface": "{focus_surface}", "vignetting": true,
                "shutter": {{"open_s": 0, "close_s": 0.02, "curve": {{"type": "triangle"}}}}}},
              "background": [0.1, 0.2, 0.3],
              "objects": [
                {{"type": "rectangle", "center_m": [0, 0, 6], "u_m": [-2, 0, 0], "v_m": [0, 2, 0],
                  "emission": {{"checkerboard": {{"color0": [0.1, 0.1, 0.1], "color1": [1, 1, 1], "size_m": 0.25}}}}}},
                {{"type": "sphere", "center_m": [0.3, 0.1, 2], "radius_m": 0.2, "emission": [5, 4, 3],
                  "velocity_m_per_s": [3, 0, 0]}},
                {{"type": "disk", "center_m": [-0.3, 0, 2.5], "normal": [0, 0, -1], "radius_m": 0.2,
                  "emission": [1, 0.2, 0.2]}},
                {{"type": "plane", "point_m": [0, -0.6, 0], "normal": [0, 1, 0], "emission": [0.3, 0.3, 0.3]}}]}}"#
        );
        Scene::from_json_str(&text).unwrap()
    }

    #[test]
    fn packet_rays_and_radiance_match_the_scalar_path() {
        for (ap, fsurf) in PACKET_CASES {
            let s = scene(ap, fsurf);
            let cam = Camera::new(&s.camera);
            let fs = FastScene::new(&s);
            assert!(fs.packet_eligible());
            let mut mismatches = 0;
            for g in 0..300u32 {
                let h = |k: u32| {
                    (crate::sampling::rng::mix64(u64::from(g * 16 + k)) >> 40) as f32
                        / (1 << 24) as f32
                };
                let film: [Vec2; 4] =
                    std::array::from_fn(|k| Vec2::new(h(k as u32) * 40.0, h(4 + k as u32) * 30.0));
                let lens: [Vec2; 4] =
                    std::array::from_fn(|k| Vec2::new(h(8 + k as u32), h(12 + k as u32)));
                let time = Vec4::splat(h(3));
                let rays = cam.generate_rays4(
                    Vec4::from_array(film.map(|f| f.x)),
                    Vec4::from_array(film.map(|f| f.y)),
                    Vec4::from_array(lens.map(|l| l.x)),
                    Vec4::from_array(lens.map(|l| l.y)),
                    time,
                );
                let l4 = fs.radiance4(&rays);
                for k in 0..4 {
                    let r = cam.generate_ray(film[k], lens[k], time[k]);
                    assert!((r.direction - rays.d.lane(k)).length() < 1e-5);
                    assert!((r.origin - rays.o.lane(k)).length() < 1e-6);
                    assert!((r.weight - rays.weight[k]).abs() < 1e-5);
                    assert!((r.time_s - rays.time_s[k]).abs() < 1e-9);
                    let l = fs.radiance(r.origin, r.direction, r.time_s, |_| Vec2::ZERO);
                    if (l - l4.lane(k)).abs().max_element() > 1e-5 {
                        mismatches += 1; // only rays grazing an edge may differ by rounding
                    }
                }
            }
            assert!(mismatches <= 3, "{ap}: {mismatches} of 1200 samples differ");
        }
    }
}
