//! Four camera samples at a time (SSE lanes via `glam::Vec4`) for emission-only scenes of
//! spheres, rectangles, disks and planes: the benchmark's hot path. The four rays come from
//! [`Camera::generate_rays4`](crate::camera::Camera::generate_rays4).
//!
//! Same geometry and the same per-sample random numbers as the scalar path
//! ([`super::primitives`]); results agree with it to f32 rounding (tested), not bitwise.
//! Shading (texture lookup, one-sided test) stays per lane.

use super::primitives::{FastScene, Geom, Prim, T_MIN_M, Tex};
use crate::camera::{Rays4, V3x4, sqrt4};
use glam::{BVec4A, Vec3A, Vec4};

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

    /// Hit distances of four rays with primitive `prim` (moved to each lane's time) and the
    /// lanes whose hit lies on the shape (any distance).
    #[inline(always)]
    fn hit4(prim: &Prim, r: &Rays4) -> (Vec4, BVec4A) {
        let tmin = Vec4::splat(T_MIN_M);
        let o = if prim.moving {
            r.o.sub(V3x4::splat(prim.velocity).scale(r.time_s))
        } else {
            r.o
        };
        let d = r.d;
        match &prim.geom {
            Geom::Sphere { c, r2 } => {
                let oc = V3x4::splat(*c).sub(o);
                let b = oc.dot(d);
                let perp = oc.sub(d.scale(b));
                let disc = Vec4::splat(*r2) - perp.dot(perp);
                let q = sqrt4(disc.max(Vec4::ZERO));
                let t0 = b - q;
                let t = Vec4::select(t0.cmpgt(tmin), t0, b + q);
                (t, disc.cmpge(Vec4::ZERO))
            }
            Geom::Rect { c, n, du, dv, .. } => {
                let (t, p) = plane4(*c, *n, o, d);
                let a = p.dot(V3x4::splat(*du)).abs();
                let b = p.dot(V3x4::splat(*dv)).abs();
                (t, a.cmple(Vec4::ONE) & b.cmple(Vec4::ONE))
            }
            Geom::Disk { c, n, r2, .. } => {
                let (t, p) = plane4(*c, *n, o, d);
                (t, p.dot(p).cmple(Vec4::splat(*r2)))
            }
            Geom::Plane { c, n, .. } => {
                let (t, _) = plane4(*c, *n, o, d);
                (t, BVec4A::splat(true))
            }
            Geom::Box { .. } | Geom::Sdf { .. } => unreachable!("not packet eligible"),
        }
    }

    /// Nearest hits of four rays: (distance, primitive index as f32 or −1). With a tree, ties
    /// are broken by index, so the answer is the flat loop's.
    #[inline]
    fn intersect4(&self, r: &Rays4) -> (Vec4, Vec4) {
        let tmin = Vec4::splat(T_MIN_M);
        let Some(bvh) = &self.bvh else {
            let mut t_best = Vec4::INFINITY;
            let mut id = Vec4::splat(-1.0);
            for (i, prim) in self.prims.iter().enumerate() {
                let (t, ok) = Self::hit4(prim, r);
                let hit = ok & t.cmpgt(tmin) & t.cmplt(t_best);
                t_best = Vec4::select(hit, t, t_best);
                id = Vec4::select(hit, Vec4::splat(i as f32), id);
            }
            return (t_best, id);
        };
        let test = |best: &mut (Vec4, Vec4), i: u32| {
            let (t, ok) = Self::hit4(&self.prims[i as usize], r);
            let fi = Vec4::splat(i as f32);
            let nearer = t.cmplt(best.0) | (t.cmpeq(best.0) & fi.cmplt(best.1));
            let hit = ok & t.cmpgt(tmin) & nearer;
            *best = (Vec4::select(hit, t, best.0), Vec4::select(hit, fi, best.1));
        };
        let mut best = (Vec4::INFINITY, Vec4::splat(-1.0));
        for &i in &self.unbounded {
            test(&mut best, i);
        }
        bvh.traverse4(&r.o, &r.d, &mut best, |b| b.0, test);
        best
    }

    /// Radiance of four rays (emission only; see [`FastScene::packet_eligible`]), one lane per
    /// ray. Shading runs on four lanes per distinct primitive that some lane hit; the same arithmetic as
    /// [`super::primitives::Prim::surface`] and `Tex::eval`, so lanes agree with the scalar path.
    #[inline]
    #[must_use]
    pub fn radiance4(&self, r: &Rays4) -> V3x4 {
        let (t, id) = self.intersect4(r);
        let mut out = V3x4::splat(self.background);
        // Each distinct primitive hit by some lane, once (lanes have one primitive each, so the
        // masks are disjoint and the order does not matter).
        for k in 0..4 {
            let i = id[k];
            if i < 0.0 || (0..k).any(|j| id[j] == i) {
                continue;
            }
            let prim = &self.prims[i as usize];
            let mask = id.cmpeq(Vec4::splat(i));
            let o = if prim.moving {
                r.o.sub(V3x4::splat(prim.velocity).scale(r.time_s))
            } else {
                r.o
            };
            let p = o.add(r.d.scale(t));
            // Front face: d·n < 0 (the sphere's outward normal is along p − c).
            let (front, s, tt) = match &prim.geom {
                Geom::Sphere { c, .. } => {
                    let q = p.sub(V3x4::splat(*c));
                    (r.d.dot(q).cmplt(Vec4::ZERO), q.x, q.z)
                }
                Geom::Rect { c, n, uh, vh, .. } => {
                    let q = p.sub(V3x4::splat(*c));
                    let front = r.d.dot(V3x4::splat(*n)).cmplt(Vec4::ZERO);
                    (front, q.dot(V3x4::splat(*uh)), q.dot(V3x4::splat(*vh)))
                }
                Geom::Disk { c, n, b1, b2, .. } | Geom::Plane { c, n, b1, b2 } => {
                    let q = p.sub(V3x4::splat(*c));
                    let front = r.d.dot(V3x4::splat(*n)).cmplt(Vec4::ZERO);
                    (front, q.dot(V3x4::splat(*b1)), q.dot(V3x4::splat(*b2)))
                }
                Geom::Box { .. } | Geom::Sdf { .. } => unreachable!("not packet eligible"),
            };
            let e = eval4(&prim.emission, s, tt);
            let lit = mask & front;
            let black = mask & !front;
            out = V3x4 {
                x: Vec4::select(black, Vec4::ZERO, Vec4::select(lit, e.x, out.x)),
                y: Vec4::select(black, Vec4::ZERO, Vec4::select(lit, e.y, out.y)),
                z: Vec4::select(black, Vec4::ZERO, Vec4::select(lit, e.z, out.z)),
            };
        }
        out
    }
}

/// A texture at four points `(s, t)`, lane-wise; the same cells as `Tex::eval`.
#[inline]
fn eval4(tex: &Tex, s: Vec4, t: Vec4) -> V3x4 {
    match *tex {
        Tex::Constant(c) => V3x4::splat(c),
        Tex::Checker { c0, c1, inv_size } => {
            let even = checker_even4(s * inv_size, t * inv_size);
            V3x4 {
                x: Vec4::select(even, Vec4::splat(c0.x), Vec4::splat(c1.x)),
                y: Vec4::select(even, Vec4::splat(c0.y), Vec4::splat(c1.y)),
                z: Vec4::select(even, Vec4::splat(c0.z), Vec4::splat(c1.z)),
            }
        }
    }
}

/// Lanes where `floor(x) + floor(y)` is even, with the scalar `fast_floor`'s clamp to ±1e9
/// (NaN → −1e9) and wrapping integer sum.
#[inline]
fn checker_even4(x: Vec4, y: Vec4) -> BVec4A {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            __m128, __m128i, _mm_add_epi32, _mm_and_si128, _mm_castps_si128, _mm_cmpgt_ps,
            _mm_cvtepi32_ps, _mm_cvttps_epi32, _mm_set1_epi32,
        };
        // SAFETY: SSE2 is part of the x86_64 baseline; inputs are clamped to the i32 range.
        #[allow(unused_unsafe)]
        unsafe {
            let floor = |v: Vec4| -> __m128i {
                let c: __m128 = v.max(Vec4::splat(-1e9)).min(Vec4::splat(1e9)).into();
                let i = _mm_cvttps_epi32(c);
                // Truncation rounded up (negative non-integers): subtract 1 (mask = −1).
                _mm_add_epi32(i, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(i), c)))
            };
            let odd = _mm_and_si128(_mm_add_epi32(floor(x), floor(y)), _mm_set1_epi32(1));
            Vec4::from(_mm_cvtepi32_ps(odd)).cmpeq(Vec4::ZERO)
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let f = |v: f32| v.max(-1e9).min(1e9).floor() as i32;
        let e: [bool; 4] = std::array::from_fn(|k| f(x[k]).wrapping_add(f(y[k])) & 1 == 0);
        BVec4A::new(e[0], e[1], e[2], e[3])
    }
}

/// Plane hit distance and hit point relative to `c`.
#[inline]
fn plane4(c: Vec3A, n: Vec3A, o: V3x4, d: V3x4) -> (Vec4, V3x4) {
    let n4 = V3x4::splat(n);
    let c4 = V3x4::splat(c);
    let t = c4.sub(o).dot(n4) / d.dot(n4);
    let p = o.add(d.scale(t)).sub(c4);
    (t, p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::scene::Scene;
    use glam::Vec2;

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
        for (ap, fsurf) in [
            (r#"{"shape": "circle"}"#, "plane"),
            (r#"{"shape": "polygon", "blades": 5}"#, "sphere"),
        ] {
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
