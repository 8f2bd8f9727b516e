//! The f32 scene the hot path traces: a flat list of primitives with analytic intersection.
//!
//! Conventions: every surface is one-sided for shading (front = the side its normal faces);
//! a hit from behind is black but still occludes. Moving objects are intersected by moving the
//! ray instead: `o − velocity·t` against the shape at t = 0. Hits closer than `T_MIN_M` are
//! ignored (self-intersection guard for shadow rays).

use super::bvh::{Aabb, Bvh};
use super::sdf::{SDF_NORMAL_STEP_M, SdfNode, sphere_trace};
use crate::scene::{Light, Object, Scene, Shape, Texture};
use glam::{Vec2, Vec3A};

/// Smallest accepted hit distance, metres.
pub const T_MIN_M: f32 = 1e-4;

/// An f32 texture.
#[derive(Debug, Clone, Copy)]
pub enum Tex {
    /// Constant.
    Constant(Vec3A),
    /// Checkerboard with `1/size_m`.
    Checker {
        /// Even cells.
        c0: Vec3A,
        /// Odd cells.
        c1: Vec3A,
        /// Cells per metre.
        inv_size: f32,
    },
}

impl Tex {
    fn from_scene(t: &Texture) -> Self {
        match *t {
            Texture::Constant(c) => Tex::Constant(c.as_vec3().into()),
            Texture::Checkerboard {
                color0,
                color1,
                size_m,
            } => Tex::Checker {
                c0: color0.as_vec3().into(),
                c1: color1.as_vec3().into(),
                inv_size: (1.0 / size_m) as f32,
            },
        }
    }

    /// Value at surface coordinates `st` (metres from the centre).
    #[inline]
    #[must_use]
    pub fn eval(&self, st: Vec2) -> Vec3A {
        match *self {
            Tex::Constant(c) => c,
            Tex::Checker { c0, c1, inv_size } => {
                let i = fast_floor(st.x * inv_size);
                let j = fast_floor(st.y * inv_size);
                if i.wrapping_add(j) & 1 == 0 { c0 } else { c1 }
            }
        }
    }

    fn is_black(&self) -> bool {
        match *self {
            Tex::Constant(c) => c == Vec3A::ZERO,
            Tex::Checker { c0, c1, .. } => c0 == Vec3A::ZERO && c1 == Vec3A::ZERO,
        }
    }
}

/// `floor(x)` as an integer without a libm call (baseline x86-64 has no `roundss`). The input
/// is clamped to ±1e9 (NaN → −1e9: `f32::max` ignores NaN) so the truncating conversion needs
/// no saturation checks; cells that far out are beyond f32 resolution anyway.
#[inline]
// Not `clamp`: it would pass NaN through, and NaN must become −1e9 before the unchecked cast.
#[allow(clippy::manual_clamp)]
fn fast_floor(x: f32) -> i32 {
    let c = x.max(-1e9).min(1e9);
    // SAFETY: `c` is finite and within i32 range, as `to_int_unchecked` requires.
    let i: i32 = unsafe { c.to_int_unchecked() };
    i - i32::from((i as f32) > c)
}

/// Geometry at t = 0.
#[derive(Debug, Clone)]
pub enum Geom {
    /// Sphere.
    Sphere {
        /// Centre.
        c: Vec3A,
        /// Radius².
        r2: f32,
    },
    /// Parallelogram `c ± u ± v`.
    Rect {
        /// Centre.
        c: Vec3A,
        /// Unit normal.
        n: Vec3A,
        /// Dual of u: `a = p·du` gives the u-coordinate in [−1, 1].
        du: Vec3A,
        /// Dual of v.
        dv: Vec3A,
        /// u/|u| (texture axis).
        uh: Vec3A,
        /// v/|v|.
        vh: Vec3A,
    },
    /// Disk.
    Disk {
        /// Centre.
        c: Vec3A,
        /// Unit normal.
        n: Vec3A,
        /// Radius².
        r2: f32,
        /// Texture axes.
        b1: Vec3A,
        /// Texture axes.
        b2: Vec3A,
    },
    /// Infinite plane.
    Plane {
        /// Point.
        c: Vec3A,
        /// Unit normal.
        n: Vec3A,
        /// Texture axes.
        b1: Vec3A,
        /// Texture axes.
        b2: Vec3A,
    },
    /// Axis-aligned box.
    Box {
        /// Centre.
        c: Vec3A,
        /// Half-extents.
        h: Vec3A,
    },
    /// SDF with bounding sphere.
    Sdf {
        /// The field.
        node: Box<SdfNode>,
        /// Bounding-sphere centre.
        bc: Vec3A,
        /// Bounding-sphere radius².
        br2: f32,
    },
}

impl Geom {
    /// The box holding the shape at t = 0; `None` for the infinite plane.
    #[must_use]
    pub fn bounds(&self) -> Option<Aabb> {
        let around = |c: Vec3A, h: Vec3A| Aabb {
            min: c - h,
            max: c + h,
        };
        Some(match self {
            Geom::Sphere { c, r2 } => around(*c, Vec3A::splat(r2.sqrt())),
            Geom::Rect {
                c, du, dv, uh, vh, ..
            } => {
                // The half-extent vectors: `u·du = 1` with `u ∥ uh`.
                let u = *uh / uh.dot(*du);
                let v = *vh / vh.dot(*dv);
                around(*c, u.abs() + v.abs())
            }
            Geom::Disk { c, n, r2, .. } => {
                let s = (Vec3A::ONE - *n * *n).max(Vec3A::ZERO);
                let h = Vec3A::new(s.x.sqrt(), s.y.sqrt(), s.z.sqrt()) * r2.sqrt();
                around(*c, h)
            }
            Geom::Plane { .. } => return None,
            Geom::Box { c, h } => around(*c, *h),
            Geom::Sdf { bc, br2, .. } => around(*bc, Vec3A::splat(br2.sqrt())),
        })
    }
}

/// A primitive: geometry, material, motion.
#[derive(Debug, Clone)]
pub struct Prim {
    /// Geometry.
    pub geom: Geom,
    /// Emission (front side).
    pub emission: Tex,
    /// Albedo, if lit.
    pub albedo: Option<Tex>,
    /// Velocity, m/s.
    pub velocity: Vec3A,
    /// Whether the velocity is non-zero.
    pub moving: bool,
}

/// A hit: distance, primitive, and whether the front face was hit.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    /// Ray distance, metres.
    pub t: f32,
    /// Index into [`FastScene::prims`].
    pub prim: u32,
}

/// An f32 light.
#[derive(Debug, Clone, Copy)]
pub enum FastLight {
    /// Point light.
    Point {
        /// Position.
        p: Vec3A,
        /// Intensity, W/sr.
        i: Vec3A,
    },
    /// Directional light (`w` = unit direction toward the light).
    Directional {
        /// Toward the light.
        w: Vec3A,
        /// Irradiance.
        e: Vec3A,
    },
    /// Rectangle light.
    Rect(RectLight),
}

/// A rectangle light: centre `c`, half-extents `u` and `v`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RectLight {
    /// Centre.
    pub(crate) c: Vec3A,
    /// Half-extent.
    pub(crate) u: Vec3A,
    /// Half-extent.
    pub(crate) v: Vec3A,
    /// Unit normal.
    pub(crate) n: Vec3A,
    /// Area `4|u × v|`.
    pub(crate) area: f32,
    /// Radiance.
    pub(crate) l: Vec3A,
}

/// The compiled scene.
#[derive(Debug, Clone)]
pub struct FastScene {
    /// Primitives (objects, then rectangle lights as emitters).
    pub prims: Vec<Prim>,
    /// Lights.
    pub lights: Vec<FastLight>,
    /// Background radiance.
    pub background: Vec3A,
    /// Whether any primitive has an albedo (skip lighting otherwise).
    pub any_albedo: bool,
    /// The tree over bounded primitives, when there are at least [`BVH_MIN_PRIMS`] of them.
    pub(crate) bvh: Option<Bvh>,
    /// With a tree: the primitives outside it (infinite planes), tested on every ray.
    pub(crate) unbounded: Vec<u32>,
}

/// Bounded primitives from which a [`Bvh`] is built; below it the flat loop is faster (measured
/// with 8-lane packets on `spheres_disks`, 9 primitives: the tree from 2, 4 or 8 primitives costs
/// 659 M instructions against the flat loop's 490 M, callgrind, 16 spp, 1 thread).
pub const BVH_MIN_PRIMS: usize = 12;

/// Whether `(t, i)` is nearer than the best hit so far, by (distance, primitive index): the
/// flat loop's answer (first index wins a tie) whatever order a tree visits primitives in.
#[inline]
fn nearer(t: f32, i: u32, t_best: f32, best: Option<Hit>) -> bool {
    t < t_best || (t == t_best && best.is_some_and(|b| i < b.prim))
}

fn v3(d: glam::DVec3) -> Vec3A {
    d.as_vec3().into()
}

/// An orthonormal pair perpendicular to unit `n`: `b1 = normalize(n × e)` with `e` the world
/// axis least aligned with `n`, `b2 = n × b1`.
#[must_use]
pub fn tangent_basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let a = n.abs();
    let e = if a.x <= a.y && a.x <= a.z {
        Vec3A::X
    } else if a.y <= a.z {
        Vec3A::Y
    } else {
        Vec3A::Z
    };
    let b1 = n.cross(e).normalize();
    (b1, n.cross(b1))
}

fn rect_geom(c: Vec3A, u: Vec3A, v: Vec3A) -> Geom {
    let n = u.cross(v).normalize();
    let du = v.cross(n) / u.dot(v.cross(n));
    let dv = n.cross(u) / v.dot(n.cross(u));
    Geom::Rect {
        c,
        n,
        du,
        dv,
        uh: u.normalize(),
        vh: v.normalize(),
    }
}

impl Prim {
    fn from_object(o: &Object) -> Self {
        let geom = match &o.shape {
            Shape::Sphere { center, radius } => Geom::Sphere {
                c: v3(*center),
                r2: (radius * radius) as f32,
            },
            Shape::Rectangle { center, u, v } => rect_geom(v3(*center), v3(*u), v3(*v)),
            Shape::Disk {
                center,
                normal,
                radius,
            } => {
                let n = v3(*normal).normalize();
                let (b1, b2) = tangent_basis(n);
                Geom::Disk {
                    c: v3(*center),
                    n,
                    r2: (radius * radius) as f32,
                    b1,
                    b2,
                }
            }
            Shape::Plane { point, normal } => {
                let n = v3(*normal).normalize();
                let (b1, b2) = tangent_basis(n);
                Geom::Plane {
                    c: v3(*point),
                    n,
                    b1,
                    b2,
                }
            }
            Shape::Box {
                center,
                half_extents,
            } => Geom::Box {
                c: v3(*center),
                h: v3(*half_extents),
            },
            Shape::Sdf(s) => {
                let node = SdfNode::from_scene(s);
                let (bc, br) = node.bounding_sphere();
                Geom::Sdf {
                    node: Box::new(node),
                    bc,
                    br2: br * br,
                }
            }
        };
        let velocity = v3(o.velocity_m_per_s);
        Prim {
            geom,
            emission: Tex::from_scene(&o.emission),
            albedo: o.albedo.as_ref().map(Tex::from_scene),
            velocity,
            moving: velocity != Vec3A::ZERO,
        }
    }

    /// Ray origin in this primitive's t = 0 frame.
    #[inline]
    fn local_origin(&self, o: Vec3A, time_s: f32) -> Vec3A {
        if self.moving {
            o - self.velocity * time_s
        } else {
            o
        }
    }

    /// Nearest hit distance in `(T_MIN_M, t_max)`, front or back.
    #[inline]
    pub fn intersect(&self, o: Vec3A, d: Vec3A, time_s: f32, t_max: f32) -> Option<f32> {
        let o = self.local_origin(o, time_s);
        let t = match &self.geom {
            Geom::Sphere { c, r2 } => {
                let oc = *c - o;
                let b = oc.dot(d);
                // r² − |oc − b·d|² is better conditioned than b² − (|oc|² − r²).
                let perp = oc - d * b;
                let disc = r2 - perp.length_squared();
                if disc < 0.0 {
                    return None;
                }
                let q = disc.sqrt();
                let t0 = b - q;
                if t0 > T_MIN_M { t0 } else { b + q }
            }
            Geom::Rect { c, n, du, dv, .. } => {
                let t = plane_t(*c, *n, o, d)?;
                let p = o + d * t - *c;
                if p.dot(*du).abs() > 1.0 || p.dot(*dv).abs() > 1.0 {
                    return None;
                }
                t
            }
            Geom::Disk { c, n, r2, .. } => {
                let t = plane_t(*c, *n, o, d)?;
                if (o + d * t - *c).length_squared() > *r2 {
                    return None;
                }
                t
            }
            Geom::Plane { c, n, .. } => plane_t(*c, *n, o, d)?,
            Geom::Box { c, h } => {
                let inv = d.recip();
                let t0 = (*c - *h - o) * inv;
                let t1 = (*c + *h - o) * inv;
                let near = t0.min(t1).max_element();
                let far = t0.max(t1).min_element();
                if near > far || far <= T_MIN_M {
                    return None;
                }
                if near > T_MIN_M { near } else { far }
            }
            Geom::Sdf { node, bc, br2 } => {
                let oc = *bc - o;
                let b = oc.dot(d);
                let disc = br2 - (oc - d * b).length_squared();
                if disc < 0.0 {
                    return None;
                }
                let q = disc.sqrt();
                let t_far = (b + q).min(t_max);
                sphere_trace(node, o, d, (b - q).max(T_MIN_M), t_far)?
            }
        };
        (t > T_MIN_M && t < t_max).then_some(t)
    }

    /// Unit geometric normal and texture coordinates at the hit `o + t·d` (moved frame).
    #[inline]
    pub fn surface(&self, o: Vec3A, d: Vec3A, time_s: f32, t: f32) -> (Vec3A, Vec2) {
        let p = self.local_origin(o, time_s) + d * t;
        match &self.geom {
            Geom::Sphere { c, .. } => {
                let q = p - *c;
                (q.normalize(), Vec2::new(q.x, q.z))
            }
            Geom::Rect { c, n, uh, vh, .. } => {
                let q = p - *c;
                (*n, Vec2::new(q.dot(*uh), q.dot(*vh)))
            }
            Geom::Disk { c, n, b1, b2, .. } | Geom::Plane { c, n, b1, b2 } => {
                let q = p - *c;
                (*n, Vec2::new(q.dot(*b1), q.dot(*b2)))
            }
            Geom::Box { c, h } => {
                let q = (p - *c) / *h;
                let a = q.abs();
                let n = if a.x >= a.y && a.x >= a.z {
                    Vec3A::new(q.x.signum(), 0.0, 0.0)
                } else if a.y >= a.z {
                    Vec3A::new(0.0, q.y.signum(), 0.0)
                } else {
                    Vec3A::new(0.0, 0.0, q.z.signum())
                };
                let q = p - *c;
                (n, Vec2::new(q.x, q.z))
            }
            Geom::Sdf { node, bc, .. } => {
                let n = node.normal(p, SDF_NORMAL_STEP_M * t.max(1.0));
                let q = p - *bc;
                (n, Vec2::new(q.x, q.z))
            }
        }
    }
}

#[inline]
fn plane_t(c: Vec3A, n: Vec3A, o: Vec3A, d: Vec3A) -> Option<f32> {
    let denom = d.dot(n);
    if denom == 0.0 {
        return None;
    }
    Some((c - o).dot(n) / denom)
}

impl FastScene {
    /// Compile a validated scene.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        let mut prims: Vec<Prim> = scene.objects.iter().map(Prim::from_object).collect();
        let mut lights = Vec::new();
        for l in &scene.lights {
            match *l {
                Light::Point {
                    position,
                    intensity,
                } => lights.push(FastLight::Point {
                    p: v3(position),
                    i: v3(intensity),
                }),
                Light::Directional {
                    direction,
                    irradiance,
                } => lights.push(FastLight::Directional {
                    w: -v3(direction).normalize(),
                    e: v3(irradiance),
                }),
                Light::Rectangle {
                    center,
                    u,
                    v,
                    radiance,
                } => {
                    let (c, u, v, l) = (v3(center), v3(u), v3(v), v3(radiance));
                    lights.push(FastLight::Rect(RectLight {
                        c,
                        u,
                        v,
                        n: u.cross(v).normalize(),
                        area: 4.0 * u.cross(v).length(),
                        l,
                    }));
                    // Visible to camera rays as an emitter.
                    prims.push(Prim {
                        geom: rect_geom(c, u, v),
                        emission: Tex::Constant(l),
                        albedo: None,
                        velocity: Vec3A::ZERO,
                        moving: false,
                    });
                }
            }
        }
        let any_albedo = prims
            .iter()
            .any(|p| p.albedo.is_some_and(|a| !a.is_black()));
        // Every ray time: the shutter interval, widened by a rolling shutter's row delays (the
        // first and last rows carry the extremes), so the swept boxes hold every lane's time.
        let cam = &scene.camera;
        let (open_s, close_s) = cam.shutter_interval_s();
        let rows = [0, cam.height_px.saturating_sub(1)].map(|r| cam.row_time_offset_s(r));
        let (open_s, close_s) = (
            (open_s + rows[0].min(rows[1])) as f32,
            (close_s + rows[0].max(rows[1])) as f32,
        );
        let (bvh, unbounded) = Self::tree(&prims, open_s, close_s);
        Self {
            prims,
            lights,
            background: v3(scene.background),
            any_albedo,
            bvh,
            unbounded,
        }
    }

    /// Whether rays go through a [`Bvh`] (at least [`BVH_MIN_PRIMS`] bounded primitives).
    #[cfg(test)]
    pub fn has_tree(&self) -> bool {
        self.bvh.is_some()
    }

    /// Forget the tree: every ray then tests every primitive (the reference the tree is tested
    /// against).
    pub fn drop_tree(&mut self) {
        self.bvh = None;
        self.unbounded.clear();
    }

    /// The tree over the bounded primitives (each box covering its sweep over the shutter
    /// interval and padded against rounding) and the list of unbounded ones; no tree for
    /// fewer than [`BVH_MIN_PRIMS`] bounded primitives.
    fn tree(prims: &[Prim], open_s: f32, close_s: f32) -> (Option<Bvh>, Vec<u32>) {
        let mut items = Vec::new();
        let mut unbounded = Vec::new();
        for (i, p) in prims.iter().enumerate() {
            match p.geom.bounds() {
                Some(b) => {
                    let swept = b
                        .shifted(p.velocity * open_s)
                        .union(b.shifted(p.velocity * close_s));
                    let scale = swept.min.abs().max(swept.max.abs()).max_element().max(1.0);
                    items.push((i as u32, swept.padded(1e-4 * scale)));
                }
                None => unbounded.push(i as u32),
            }
        }
        if items.len() < BVH_MIN_PRIMS {
            return (None, Vec::new());
        }
        (Bvh::build(&items), unbounded)
    }

    /// The nearest hit along the ray within `(T_MIN_M, t_max)`.
    #[inline]
    #[must_use]
    pub fn intersect(&self, o: Vec3A, d: Vec3A, time_s: f32, t_max: f32) -> Option<Hit> {
        self.intersect_within(o, d, time_s, t_max, None)
    }

    /// [`FastScene::intersect`]; without a tree, only the primitives of `reach` are tested
    /// (ascending indices holding every primitive the ray can hit: `render::beam`), so the
    /// answer is the same.
    #[inline]
    #[must_use]
    pub(crate) fn intersect_within(
        &self,
        o: Vec3A,
        d: Vec3A,
        time_s: f32,
        t_max: f32,
        reach: Option<&[u32]>,
    ) -> Option<Hit> {
        let Some(bvh) = &self.bvh else {
            let mut best: Option<Hit> = None;
            let mut t_best = t_max;
            let mut test = |i: u32| {
                if let Some(t) = self.prims[i as usize].intersect(o, d, time_s, t_best) {
                    t_best = t;
                    best = Some(Hit { t, prim: i });
                }
            };
            match reach {
                Some(reach) => reach.iter().for_each(|&i| test(i)),
                None => (0..self.prims.len() as u32).for_each(test),
            }
            return best;
        };
        let mut state: (f32, Option<Hit>) = (t_max, None);
        let test = |state: &mut (f32, Option<Hit>), i: u32| {
            // One ulp past the bound, so a tie with the best hit is seen and broken by index.
            let p = &self.prims[i as usize];
            if let Some(t) = p.intersect(o, d, time_s, state.0.next_up())
                && nearer(t, i, state.0, state.1)
            {
                *state = (t, Some(Hit { t, prim: i }));
            }
        };
        for &i in &self.unbounded {
            test(&mut state, i);
        }
        bvh.traverse(o, d, &mut state, |s| s.0, test);
        state.1
    }

    /// Whether anything blocks the segment `o + s·d`, `s ∈ (T_MIN_M, t_max)`.
    #[inline]
    #[must_use]
    pub fn occluded(&self, o: Vec3A, d: Vec3A, time_s: f32, t_max: f32) -> bool {
        let Some(bvh) = &self.bvh else {
            return self
                .prims
                .iter()
                .any(|p| p.intersect(o, d, time_s, t_max).is_some());
        };
        let hits = |i: &u32| {
            self.prims[*i as usize]
                .intersect(o, d, time_s, t_max)
                .is_some()
        };
        if self.unbounded.iter().any(hits) {
            return true;
        }
        // Once blocked, a negative bound culls every remaining node.
        let mut blocked = false;
        bvh.traverse(
            o,
            d,
            &mut blocked,
            |&b| if b { -1.0 } else { t_max },
            |b, i| *b = *b || hits(&i),
        );
        blocked
    }

    /// Radiance along a ray: emission of the first hit's front face plus its direct lighting;
    /// `light_u(k)` gives the k-th area light's uniform pair.
    #[inline]
    pub fn radiance(
        &self,
        o: Vec3A,
        d: Vec3A,
        time_s: f32,
        light_u: impl Fn(u32) -> Vec2,
    ) -> Vec3A {
        let Some(hit) = self.intersect(o, d, time_s, f32::INFINITY) else {
            return self.background;
        };
        let prim = &self.prims[hit.prim as usize];
        let (n, st) = prim.surface(o, d, time_s, hit.t);
        if d.dot(n) >= 0.0 {
            return Vec3A::ZERO; // back face: black
        }
        let mut l = prim.emission.eval(st);
        if let Some(albedo) = &prim.albedo
            && self.any_albedo
        {
            let x = o + d * hit.t;
            let x = x + n * (T_MIN_M * x.abs().max_element().max(1.0));
            let e = self.irradiance(x, n, time_s, &light_u);
            l += albedo.eval(st) * e * std::f32::consts::FRAC_1_PI;
        }
        l
    }

    /// Irradiance at `x` with normal `n` from all lights (one sample per area light).
    fn irradiance(&self, x: Vec3A, n: Vec3A, time_s: f32, light_u: &impl Fn(u32) -> Vec2) -> Vec3A {
        let mut e = Vec3A::ZERO;
        let mut k = 0;
        for light in &self.lights {
            let u = match light {
                FastLight::Rect(_) => {
                    k += 1;
                    light_u(k - 1)
                }
                _ => Vec2::ZERO,
            };
            if let Some(q) = light.shadow_query(x, n, u)
                && !self.occluded(x, q.w, time_s, q.t_max)
            {
                e += q.irradiance;
            }
        }
        e
    }
}

/// One light's contribution to a shading point, before its shadow test.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ShadowQuery {
    /// Unit direction toward the light.
    pub w: Vec3A,
    /// The shadow ray's far end, metres along `w`.
    pub t_max: f32,
    /// The irradiance the light gives when nothing blocks it.
    pub irradiance: Vec3A,
}

impl FastLight {
    /// The shadow ray and unblocked irradiance of this light at `x` with normal `n` (`u`: the
    /// area light's uniform pair, unused by the others); `None` when the light is behind the
    /// surface (or the surface behind an area light).
    #[inline]
    pub(crate) fn shadow_query(&self, x: Vec3A, n: Vec3A, u: Vec2) -> Option<ShadowQuery> {
        match *self {
            FastLight::Point { p, i } => {
                let to = p - x;
                let d2 = to.length_squared();
                let dist = d2.sqrt();
                let w = to / dist;
                let cos = n.dot(w);
                (cos > 0.0).then(|| ShadowQuery {
                    w,
                    t_max: dist,
                    irradiance: i * (cos / d2),
                })
            }
            FastLight::Directional { w, e: irr } => {
                let cos = n.dot(w);
                (cos > 0.0).then(|| ShadowQuery {
                    w,
                    t_max: f32::INFINITY,
                    irradiance: irr * cos,
                })
            }
            FastLight::Rect(r) => {
                let s = u * 2.0 - Vec2::ONE;
                let y = r.c + r.u * s.x + r.v * s.y;
                let to = y - x;
                let d2 = to.length_squared();
                let dist = d2.sqrt();
                let w = to / dist;
                let cos_x = n.dot(w);
                let cos_y = -r.n.dot(w);
                // Shadow test stops just short of the light's own surface.
                (cos_x > 0.0 && cos_y > 0.0).then(|| ShadowQuery {
                    w,
                    t_max: dist * (1.0 - 1e-4),
                    irradiance: r.l * (cos_x * cos_y * r.area / d2),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_floor_matches_floor() {
        for x in [
            -2.5f32, -2.0, -1e-7, 0.0, 1e-7, 0.999_999, 1.0, 3.7, -1e6, 1e6,
        ] {
            assert_eq!(fast_floor(x), x.floor() as i32, "{x}");
        }
    }

    #[test]
    fn checkerboard_cell_parity_follows_the_spec() {
        let t = Tex::Checker {
            c0: Vec3A::ZERO,
            c1: Vec3A::ONE,
            inv_size: 4.0,
        };
        // Cell (0,0) even → color0; (−1,0) odd → color1; (−1,−1) even → color0.
        assert_eq!(t.eval(Vec2::new(0.1, 0.1)), Vec3A::ZERO);
        assert_eq!(t.eval(Vec2::new(-0.1, 0.1)), Vec3A::ONE);
        assert_eq!(t.eval(Vec2::new(-0.1, -0.1)), Vec3A::ZERO);
        assert_eq!(t.eval(Vec2::new(0.3, 0.1)), Vec3A::ONE);
    }

    // The bench-suite scenes (data/scenes/bench) are the BVH's real inputs.
    #[test]
    fn every_bench_suite_scene_loads_and_the_many_objects_scene_gets_a_tree() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/bench");
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        names.sort();
        assert_eq!(names.len(), 8, "{names:?}");
        for p in &names {
            let s = crate::scene::Scene::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            let fs = FastScene::new(&s);
            let many = p.ends_with("many_spheres.json");
            // Power twin in the same loop: the small scenes stay on the flat loop.
            assert_eq!(fs.has_tree(), many, "{}", p.display());
        }
    }
}
