//! The minimal hand-written kernel for a flat emission-only scene such as the `layers` bench
//! scene (issue 24 C): the renderer's per-sample work in its simplest 8-lane AVX2 form, to set
//! the renderer's per-sample budget (`validation/bench/sample_budget.py`) beside what the
//! hardware allows, counted the same way (callgrind instructions, TSC cycles).
//!
//! ```text
//! cargo run --release --example layers_kernel -- [SCENE] [--spp N] [--threads T]
//!     [--gen table|hash] [--fronto] [--repeat R]
//! ```
//!
//! Per packet of 8 samples: the sample (`table`: four precomputed values in [0, 1) loaded from
//! an L1-resident table; `hash`: a 32-bit integer hash per dimension), the concentric disk map
//! and the thin-lens ray (the renderer's formulas: film point on the focus plane, world frame,
//! normalised direction), every rectangle tested (plane distance, two dual-axis bounds,
//! nearest), shading once per rectangle some lane hit (front face, checkerboard or constant)
//! and the sum and sum of squares in f32 lanes, reduced to f64 once per pixel. `--fronto`
//! specialises the rectangle test to fronto-parallel rectangles (the layered scenes' shape). What it leaves
//! out of the renderer's work, on purpose: the Owen-scrambled Sobol or hashed sampler
//! (`--gen table`), the in-order f64 accumulation per sample, a tree, motion, vignetting.
//!
//! The camera constants are read back from `Camera::generate_ray` and checked against it on
//! random samples before anything is timed; only rectangles (the layered scenes' shapes) are
//! taken.

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    /// One rectangle, as the renderer compiles it (`render::primitives::Geom::Rect`).
    #[derive(Clone, Copy, Debug)]
    pub struct Rect {
        pub c: [f32; 3],
        pub n: [f32; 3],
        pub du: [f32; 3],
        pub dv: [f32; 3],
        pub uh: [f32; 3],
        pub vh: [f32; 3],
        /// Even-cell and odd-cell radiance (equal for a constant emission).
        pub c0: [f32; 3],
        pub c1: [f32; 3],
        /// 1 / cell size, m⁻¹ (0 for a constant emission).
        pub inv_size: f32,
    }

    /// The thin-lens camera's constants (`camera::FastCamera` for a plane of focus).
    #[derive(Clone, Copy, Debug)]
    pub struct Cam {
        pub origin: [f32; 3],
        pub right: [f32; 3],
        pub up: [f32; 3],
        pub forward: [f32; 3],
        pub half_w_px: f32,
        pub half_h_px: f32,
        pub focus_pitch_m: f32,
        pub focus_m: f32,
        pub lens_radius_m: f32,
    }

    #[derive(Clone, Copy)]
    struct V3 {
        x: __m256,
        y: __m256,
        z: __m256,
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn splat3(v: [f32; 3]) -> V3 {
        V3 {
            x: _mm256_set1_ps(v[0]),
            y: _mm256_set1_ps(v[1]),
            z: _mm256_set1_ps(v[2]),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn dot(a: V3, b: V3) -> __m256 {
        _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(a.x, b.x), _mm256_mul_ps(a.y, b.y)),
            _mm256_mul_ps(a.z, b.z),
        )
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn sub(a: V3, b: V3) -> V3 {
        V3 {
            x: _mm256_sub_ps(a.x, b.x),
            y: _mm256_sub_ps(a.y, b.y),
            z: _mm256_sub_ps(a.z, b.z),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn madd(a: V3, b: V3, s: __m256) -> V3 {
        V3 {
            x: _mm256_add_ps(a.x, _mm256_mul_ps(b.x, s)),
            y: _mm256_add_ps(a.y, _mm256_mul_ps(b.y, s)),
            z: _mm256_add_ps(a.z, _mm256_mul_ps(b.z, s)),
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn abs(v: __m256) -> __m256 {
        _mm256_andnot_ps(_mm256_set1_ps(-0.0), v)
    }

    /// Lanes where `floor(s) + floor(t)` is even (the renderer's clamped checkerboard).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn checker_even(s: __m256, t: __m256) -> __m256 {
        let odd = _mm256_and_si256(_mm256_add_epi32(floor(s), floor(t)), _mm256_set1_epi32(1));
        _mm256_castsi256_ps(_mm256_cmpeq_epi32(odd, _mm256_setzero_si256()))
    }

    /// `floor(v)` clamped to ±1e9, as an integer.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn floor(v: __m256) -> __m256i {
        let c = _mm256_min_ps(_mm256_max_ps(v, _mm256_set1_ps(-1e9)), _mm256_set1_ps(1e9));
        _mm256_cvtps_epi32(_mm256_floor_ps(c))
    }

    /// Four values in [0, 1) of 8 consecutive samples from a 32-bit hash of (key, index, dim).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn hashed(key: u32, first: u32) -> [__m256; 4] {
        let idx = _mm256_add_epi32(
            _mm256_set1_epi32(first as i32),
            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        );
        let mut out = [_mm256_setzero_ps(); 4];
        for (d, v) in (0u32..).zip(&mut out) {
            let k = key.wrapping_add(d.wrapping_mul(0x9e37_79b9)) as i32;
            let mut h = _mm256_xor_si256(idx, _mm256_set1_epi32(k));
            h = _mm256_mullo_epi32(h, _mm256_set1_epi32(0x85eb_ca6b_u32 as i32));
            h = _mm256_xor_si256(h, _mm256_srli_epi32(h, 13));
            h = _mm256_mullo_epi32(h, _mm256_set1_epi32(0xc2b2_ae35_u32 as i32));
            let one = _mm256_or_si256(_mm256_srli_epi32(h, 9), _mm256_set1_epi32(0x3f80_0000));
            *v = _mm256_sub_ps(_mm256_castsi256_ps(one), _mm256_set1_ps(1.0));
        }
        out
    }

    /// `1 + x2·(k0 + x2·(k1 + x2·(k2 + x2·k3)))`, the renderer's Horner order.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn poly(x2: __m256, k: [f32; 4]) -> __m256 {
        let c = _mm256_set1_ps;
        let p = _mm256_add_ps(c(k[2]), _mm256_mul_ps(x2, c(k[3])));
        let p = _mm256_add_ps(c(k[1]), _mm256_mul_ps(x2, p));
        let p = _mm256_add_ps(c(k[0]), _mm256_mul_ps(x2, p));
        _mm256_add_ps(c(1.0), _mm256_mul_ps(x2, p))
    }

    /// `black ? 0 : lit ? e : o`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn pick(o: __m256, e: __m256, lit: __m256, black: __m256) -> __m256 {
        _mm256_blendv_ps(_mm256_blendv_ps(o, e, lit), _mm256_setzero_ps(), black)
    }

    /// `o + d·t − c`, one coordinate.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn along(o: __m256, d: __m256, t: __m256, c: f32) -> __m256 {
        _mm256_sub_ps(_mm256_add_ps(o, _mm256_mul_ps(d, t)), _mm256_set1_ps(c))
    }

    /// The sum of a vector's lanes in f64.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn total(v: __m256) -> f64 {
        // SAFETY: __m256 and [f32; 8] have the same size; every bit pattern is valid.
        let a: [f32; 8] = unsafe { std::mem::transmute(v) };
        a.iter().map(|&x| f64::from(x)).sum()
    }

    /// The concentric disk map of `(u, v)` in [0, 1)², the renderer's polynomial.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn concentric(u: __m256, v: __m256) -> (__m256, __m256) {
        let (one, zero, two) = (
            _mm256_set1_ps(1.0),
            _mm256_setzero_ps(),
            _mm256_set1_ps(2.0),
        );
        let a = _mm256_sub_ps(_mm256_mul_ps(u, two), one);
        let b = _mm256_sub_ps(_mm256_mul_ps(v, two), one);
        let first = _mm256_cmp_ps::<_CMP_GT_OQ>(abs(a), abs(b));
        let r = _mm256_blendv_ps(b, a, first);
        let t = _mm256_div_ps(_mm256_blendv_ps(a, b, first), r);
        let t = _mm256_blendv_ps(t, zero, _mm256_cmp_ps::<_CMP_EQ_OQ>(r, zero));
        let x = _mm256_mul_ps(t, _mm256_set1_ps(std::f32::consts::FRAC_PI_4));
        let x2 = _mm256_mul_ps(x, x);
        let cos = poly(x2, [-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0]);
        let sin = _mm256_mul_ps(
            x,
            poly(
                x2,
                [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0],
            ),
        );
        (
            _mm256_mul_ps(r, _mm256_blendv_ps(sin, cos, first)),
            _mm256_mul_ps(r, _mm256_blendv_ps(cos, sin, first)),
        )
    }

    /// Per-pixel sums of 8-lane packets: `[sum r, g, b, sum² r, g, b]`.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub fn pixel(
        cam: &Cam,
        rects: &[Rect],
        background: [f32; 3],
        table: &[Vec<f32>; 4],
        hash: bool,
        fronto: bool,
        key: u32,
        base: (f32, f32),
        spp: u32,
    ) -> [f64; 6] {
        let zero = _mm256_setzero_ps();
        let tmin = _mm256_set1_ps(1e-4);
        let mut sum = [zero; 3];
        let mut sum2 = [zero; 3];
        let mut first = 0u32;
        while first + 8 <= spp {
            // 1. The sample.
            let [fx, fy, lu, lv] = if hash {
                hashed(key, first)
            } else {
                // Dimension-major: one unaligned load per dimension.
                let at = (key as usize + first as usize) % (table[0].len() - 7);
                let mut v = [zero; 4];
                for (v, dim) in v.iter_mut().zip(table) {
                    let lanes = &dim[at..at + 8];
                    // SAFETY: `lanes` holds the eight f32 the unaligned load reads.
                    *v = unsafe { _mm256_loadu_ps(lanes.as_ptr()) };
                }
                v
            };
            // 2. The thin-lens ray.
            let (lx, ly) = concentric(lu, lv);
            let (lx, ly) = (
                _mm256_mul_ps(lx, _mm256_set1_ps(cam.lens_radius_m)),
                _mm256_mul_ps(ly, _mm256_set1_ps(cam.lens_radius_m)),
            );
            let x = _mm256_sub_ps(
                _mm256_add_ps(fx, _mm256_set1_ps(base.0)),
                _mm256_set1_ps(cam.half_w_px),
            );
            let y = _mm256_sub_ps(
                _mm256_set1_ps(cam.half_h_px),
                _mm256_add_ps(fy, _mm256_set1_ps(base.1)),
            );
            let pitch = _mm256_set1_ps(cam.focus_pitch_m);
            let dcx = _mm256_sub_ps(_mm256_mul_ps(x, pitch), lx);
            let dcy = _mm256_sub_ps(_mm256_mul_ps(y, pitch), ly);
            let (r, u, f) = (splat3(cam.right), splat3(cam.up), splat3(cam.forward));
            let d = madd(
                madd(
                    V3 {
                        x: _mm256_mul_ps(r.x, dcx),
                        y: _mm256_mul_ps(r.y, dcx),
                        z: _mm256_mul_ps(r.z, dcx),
                    },
                    u,
                    dcy,
                ),
                f,
                _mm256_set1_ps(cam.focus_m),
            );
            let inv = _mm256_div_ps(_mm256_set1_ps(1.0), _mm256_sqrt_ps(dot(d, d)));
            let d = V3 {
                x: _mm256_mul_ps(d.x, inv),
                y: _mm256_mul_ps(d.y, inv),
                z: _mm256_mul_ps(d.z, inv),
            };
            let o = madd(madd(splat3(cam.origin), r, lx), u, ly);
            // 3. Traversal and hit: every rectangle, nearest.
            let mut t_best = _mm256_set1_ps(f32::INFINITY);
            let mut id = _mm256_set1_ps(-1.0);
            let one = _mm256_set1_ps(1.0);
            let inv_dz = _mm256_div_ps(one, d.z);
            for (i, rc) in rects.iter().enumerate() {
                let (t, a, b) = if fronto {
                    // Normal ±z, u along x, v along y: one product gives the distance.
                    let t = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(rc.c[2]), o.z), inv_dz);
                    let px = along(o.x, d.x, t, rc.c[0]);
                    let py = along(o.y, d.y, t, rc.c[1]);
                    (
                        t,
                        abs(_mm256_mul_ps(px, _mm256_set1_ps(rc.du[0]))),
                        abs(_mm256_mul_ps(py, _mm256_set1_ps(rc.dv[1]))),
                    )
                } else {
                    let n = splat3(rc.n);
                    let c = splat3(rc.c);
                    let t = _mm256_div_ps(dot(sub(c, o), n), dot(d, n));
                    let p = sub(madd(o, d, t), c);
                    (t, abs(dot(p, splat3(rc.du))), abs(dot(p, splat3(rc.dv))))
                };
                let ok = _mm256_and_ps(
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_LE_OQ>(a, one),
                        _mm256_cmp_ps::<_CMP_LE_OQ>(b, one),
                    ),
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(t, tmin),
                        _mm256_cmp_ps::<_CMP_LT_OQ>(t, t_best),
                    ),
                );
                t_best = _mm256_blendv_ps(t_best, t, ok);
                id = _mm256_blendv_ps(id, _mm256_set1_ps(i as f32), ok);
            }
            // 4. Shading, once per rectangle some lane hit.
            let mut out = splat3(background);
            let mut todo = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(id, zero)) as u32;
            while todo != 0 {
                let lane = todo.trailing_zeros() as usize;
                // SAFETY: as in `total`.
                let ids: [f32; 8] = unsafe { std::mem::transmute(id) };
                let i = ids[lane];
                let rc = &rects[i as usize];
                let mask = _mm256_cmp_ps::<_CMP_EQ_OQ>(id, _mm256_set1_ps(i));
                todo &= !(_mm256_movemask_ps(mask) as u32);
                let q = sub(madd(o, d, t_best), splat3(rc.c));
                let front = _mm256_cmp_ps::<_CMP_LT_OQ>(dot(d, splat3(rc.n)), zero);
                let (c0, c1) = (splat3(rc.c0), splat3(rc.c1));
                let e = if rc.inv_size > 0.0 {
                    let k = _mm256_set1_ps(rc.inv_size);
                    let even = checker_even(
                        _mm256_mul_ps(dot(q, splat3(rc.uh)), k),
                        _mm256_mul_ps(dot(q, splat3(rc.vh)), k),
                    );
                    V3 {
                        x: _mm256_blendv_ps(c1.x, c0.x, even),
                        y: _mm256_blendv_ps(c1.y, c0.y, even),
                        z: _mm256_blendv_ps(c1.z, c0.z, even),
                    }
                } else {
                    c0
                };
                let lit = _mm256_and_ps(mask, front);
                let black = _mm256_andnot_ps(front, mask);
                out = V3 {
                    x: pick(out.x, e.x, lit, black),
                    y: pick(out.y, e.y, lit, black),
                    z: pick(out.z, e.z, lit, black),
                };
            }
            // 5. Accumulation in f32 lanes.
            for (c, v) in [out.x, out.y, out.z].into_iter().enumerate() {
                sum[c] = _mm256_add_ps(sum[c], v);
                sum2[c] = _mm256_add_ps(sum2[c], _mm256_mul_ps(v, v));
            }
            first += 8;
        }
        [
            total(sum[0]),
            total(sum[1]),
            total(sum[2]),
            total(sum2[0]),
            total(sum2[1]),
            total(sum2[2]),
        ]
    }
}

#[cfg(target_arch = "x86_64")]
mod run {
    use super::avx2::{Cam, Rect, pixel};
    use camsim::camera::Camera;
    use camsim::scene::{Scene, Shape, Texture};
    use glam::{DVec3, Vec2};
    use std::time::Instant;

    pub struct Args {
        pub scene: String,
        pub spp: u32,
        pub threads: usize,
        pub hash: bool,
        /// Every rectangle fronto-parallel (normal ±z, u along x, v along y): the distance from
        /// one product instead of two dot products and a division.
        pub fronto: bool,
        pub repeat: usize,
    }

    fn f3(v: DVec3) -> [f32; 3] {
        v.as_vec3().to_array()
    }

    /// The scene's rectangles with the renderer's constants; an error names any other object.
    fn rects(scene: &Scene) -> Result<Vec<Rect>, String> {
        let mut out = Vec::new();
        for (i, o) in scene.objects.iter().enumerate() {
            let Shape::Rectangle { center, u, v } = o.shape else {
                return Err(format!("objects[{i}]: the kernel takes rectangles only"));
            };
            let n = u.cross(v).normalize();
            // The dual basis: p·du = 1 at p = u, 0 at p = v.
            let du = v.cross(n) / u.dot(v.cross(n));
            let dv = n.cross(u) / v.dot(n.cross(u));
            let (c0, c1, inv_size) = match o.emission {
                Texture::Constant(c) => (c, c, 0.0),
                Texture::Checkerboard {
                    color0,
                    color1,
                    size_m,
                } => (color0, color1, (1.0 / size_m) as f32),
            };
            out.push(Rect {
                c: f3(center),
                n: f3(n),
                du: f3(du),
                dv: f3(dv),
                uh: f3(u.normalize()),
                vh: f3(v.normalize()),
                c0: f3(c0),
                c1: f3(c1),
                inv_size,
            });
        }
        Ok(out)
    }

    /// The camera constants, read back from `generate_ray` (see the module comment).
    fn cam(camera: &Camera) -> Cam {
        let (w, h) = (camera.width_px() as f32, camera.height_px() as f32);
        let centre = Vec2::new(w / 2.0, h / 2.0);
        let o = camera.generate_ray(centre, Vec2::splat(0.5), 0.0);
        let side = camera.generate_ray(centre, Vec2::new(1.0, 0.5), 0.0);
        let (right, up, forward) = camera.basis();
        let lens_radius_m = (side.origin - o.origin).length();
        // Lens at +R·right, film centre: d ∝ (−R, 0, F) in the camera frame.
        let d = side.direction.as_dvec3();
        let focus_m = -f64::from(lens_radius_m) * d.dot(forward) / d.dot(right);
        let one = camera.generate_ray(centre + Vec2::X, Vec2::splat(0.5), 0.0);
        let d = one.direction.as_dvec3();
        let focus_pitch_m = focus_m * d.dot(right) / d.dot(forward);
        Cam {
            origin: o.origin.to_array(),
            right: f3(right),
            up: f3(up),
            forward: f3(forward),
            half_w_px: w / 2.0,
            half_h_px: h / 2.0,
            focus_pitch_m: focus_pitch_m as f32,
            focus_m: focus_m as f32,
            lens_radius_m,
        }
    }

    /// The kernel's ray formula, one sample at a time, against `generate_ray`.
    fn check_rays(camera: &Camera, c: &Cam, table: &[Vec<f32>; 4]) -> Result<(), String> {
        let columns = table[0].iter().zip(&table[1]).zip(&table[2]).zip(&table[3]);
        for (((&fx, &fy), &lu), &lv) in columns.take(256) {
            let s = [fx, fy, lu, lv];
            let film = Vec2::new(
                s[0] * camera.width_px() as f32,
                s[1] * camera.height_px() as f32,
            );
            let want = camera.generate_ray(film, Vec2::new(s[2], s[3]), 0.0);
            let (a, b) = (2.0 * s[2] - 1.0, 2.0 * s[3] - 1.0);
            let (r, phi) = if a.abs() > b.abs() {
                (a, std::f32::consts::FRAC_PI_4 * b / a)
            } else if b != 0.0 {
                (
                    b,
                    std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * a / b,
                )
            } else {
                (0.0, 0.0)
            };
            let (lx, ly) = (
                r * phi.cos() * c.lens_radius_m,
                r * phi.sin() * c.lens_radius_m,
            );
            let x = (film.x - c.half_w_px) * c.focus_pitch_m - lx;
            let y = (c.half_h_px - film.y) * c.focus_pitch_m - ly;
            let v = |k: [f32; 3]| glam::Vec3A::from_array(k);
            let d = (v(c.right) * x + v(c.up) * y + v(c.forward) * c.focus_m).normalize();
            let o = v(c.origin) + v(c.right) * lx + v(c.up) * ly;
            if (d - want.direction).length() > 1e-4 || (o - want.origin).length() > 1e-5 {
                return Err(format!(
                    "the kernel's ray differs from generate_ray at {s:?}: {d} {o} against {} {}",
                    want.direction, want.origin
                ));
            }
        }
        Ok(())
    }

    /// 1024 samples in [0, 1)⁴ from camsim's portable hash, dimension-major (16 KiB:
    /// L1-resident).
    fn table() -> [Vec<f32>; 4] {
        std::array::from_fn(|d| {
            (0..1024u64)
                .map(|i| {
                    let h = camsim::sampling::rng::mix64(i * 4 + d as u64);
                    (h >> 40) as f32 / (1u64 << 24) as f32
                })
                .collect()
        })
    }

    #[allow(clippy::cast_precision_loss, clippy::too_many_lines)]
    pub fn main(args: &Args) -> Result<(), String> {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return Err("this CPU has no AVX2".into());
        }
        let scene = Scene::load(std::path::Path::new(&args.scene)).map_err(|e| e.to_string())?;
        let camera = Camera::new(&scene.camera);
        let rects = rects(&scene)?;
        let fronto = |r: &Rect| {
            r.n[0] == 0.0 && r.n[1] == 0.0 && [r.du[1], r.du[2], r.dv[0], r.dv[2]] == [0.0; 4]
        };
        if args.fronto && !rects.iter().all(fronto) {
            return Err(
                "--fronto: every rectangle must face ±z with u along x and v along y".into(),
            );
        }
        let c = cam(&camera);
        let table = table();
        check_rays(&camera, &c, &table)?;
        let bg = f3(scene.background);
        let (w, h) = (camera.width_px(), camera.height_px());
        let spp = args.spp / 8 * 8;
        let rows_per_thread = h.div_ceil(args.threads as u32);
        // Best of `repeat`, by wall time and by process CPU time (the robust one when the
        // machine is shared: TSC cycles per sample = TSC rate / CPU-based rate per thread).
        let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
        let mut mean = [0.0f64; 3];
        for _ in 0..args.repeat.max(1) {
            let t0 = Instant::now();
            let cpu0 = camsim::render::process_cpu_s();
            let sums: Vec<[f64; 3]> = std::thread::scope(|sc| {
                let jobs: Vec<_> = (0..args.threads as u32)
                    .map(|k| {
                        let (rects, table, c) = (&rects, &table, &c);
                        sc.spawn(move || {
                            let mut acc = [0.0f64; 3];
                            let rows = k * rows_per_thread..((k + 1) * rows_per_thread).min(h);
                            for y in rows {
                                for x in 0..w {
                                    let key = (y * w + x).wrapping_mul(8 * 37);
                                    let base = (x as f32, y as f32);
                                    // SAFETY: AVX2 was detected above.
                                    let s = unsafe {
                                        pixel(
                                            c,
                                            rects,
                                            bg,
                                            table,
                                            args.hash,
                                            args.fronto,
                                            key,
                                            base,
                                            spp,
                                        )
                                    };
                                    for ch in 0..3 {
                                        acc[ch] += s[ch] / f64::from(spp);
                                    }
                                }
                            }
                            acc
                        })
                    })
                    .collect();
                jobs.into_iter().map(|j| j.join().unwrap()).collect()
            });
            best = best.min(t0.elapsed().as_secs_f64());
            best_cpu = best_cpu.min(camsim::render::process_cpu_s() - cpu0);
            for ch in 0..3 {
                mean[ch] = sums.iter().map(|s| s[ch]).sum::<f64>() / f64::from(w * h);
            }
        }
        let samples = f64::from(w) * f64::from(h) * f64::from(spp);
        println!(
            "{{\"scene\": \"{}\", \"spp\": {spp}, \"threads\": {}, \"gen\": \"{}\", \"fronto\": {}, \"rectangles\": {}, \
             \"best_wall_s\": {best:.6}, \"samples_per_s\": {:.0}, \"best_cpu_s\": {best_cpu:.6}, \
             \"samples_per_cpu_s_x_threads\": {:.0}, \"mean_rgb\": [{:.6}, {:.6}, {:.6}]}}",
            args.scene,
            args.threads,
            if args.hash { "hash" } else { "table" },
            args.fronto,
            rects.len(),
            samples / best,
            samples / best_cpu * args.threads as f64,
            mean[0],
            mean[1],
            mean[2],
        );
        Ok(())
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    #[cfg(target_arch = "x86_64")]
    {
        let mut a = run::Args {
            scene: "data/scenes/bench/layers.json".into(),
            spp: 256,
            threads: 2,
            hash: false,
            fronto: false,
            repeat: 3,
        };
        while let Some(flag) = args.next() {
            let mut value = |name: &str| {
                args.next()
                    .ok_or_else(|| format!("{name} needs a value"))
                    .unwrap_or_else(|e| exit(&e))
            };
            let num = |name: &str, v: String| -> usize {
                v.parse()
                    .ok()
                    .filter(|&n| n >= 1)
                    .unwrap_or_else(|| exit(&format!("{name}: a whole number ≥ 1, got {v}")))
            };
            match flag.as_str() {
                "--spp" => a.spp = num("--spp", value("--spp")) as u32,
                "--threads" => a.threads = num("--threads", value("--threads")),
                "--repeat" => a.repeat = num("--repeat", value("--repeat")),
                "--fronto" => a.fronto = true,
                "--gen" => {
                    a.hash = match value("--gen").as_str() {
                        "hash" => true,
                        "table" => false,
                        other => exit(&format!("--gen: table or hash, got {other}")),
                    }
                }
                _ if !flag.starts_with("--") => a.scene = flag,
                _ => exit(&format!("unknown flag {flag}")),
            }
        }
        if a.spp < 8 {
            exit("--spp: at least 8 (one packet)");
        }
        if let Err(e) = run::main(&a) {
            exit(&e);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = args.next();
        exit("the kernel is written for x86_64 AVX2");
    }
}

fn exit(message: &str) -> ! {
    eprintln!("layers_kernel: {message}");
    std::process::exit(2);
}
