//! The CPU reference renderer: thin-lens camera rays, analytic and sphere-traced surfaces,
//! motion blur by time sampling, per-pixel mean and variance.
//!
//! Entry point: [`render`]`(scene, options) -> Image`.
//! - Box pixel filter: every sample of pixel `(i, j)` lands in `[i, i+1) × [j, j+1)` and
//!   counts only there (Mitsuba's `box` rfilter).
//! - Estimator: the pixel value is the mean of `spp` samples of `weight · L(ray)`; the variance
//!   image is the unbiased variance *of that mean*, `s²/spp` with
//!   `s² = Σ(x − x̄)²/(spp − 1)` (+∞ when `spp = 1`).
//! - Reproducible: each sample is a pure function of (seed, pixel, sample index, dimension)
//!   (`sampler`); rayon parallelises over tiles, so the image is bitwise identical whatever
//!   the thread count.
//! - Auxiliary channels come from the chief ray through the pixel centre at shutter mid-time
//!   (the row's mid-time under a rolling shutter).
//! - Rolling shutter: the camera delays each ray's time by its film row's readout offset
//!   (`crate::scene::CameraDesc::row_time_offset_s`) in every ray path (scalar, packet, f64),
//!   so every sampler gets it.

mod beam;
pub(crate) mod bvh;
mod lit;
pub(crate) mod packet;
pub(crate) mod primitives;
mod profile;
mod progress;
pub(crate) mod sampler;
pub(crate) mod sdf;

use crate::camera::{Camera, SampleRays};
pub(crate) use crate::image::{Image, ImageMeta};
use crate::lanes::Lanes;
#[cfg(target_arch = "x86_64")]
use crate::lanes::{F32x8, F32x16};
use crate::scene::{SamplerKind, Scene};
use beam::{Beams, Reach};
use glam::{DVec2, DVec3, Vec2, Vec3A, Vec4};
use primitives::{FastLight, FastScene};
use profile::Stopwatch;
pub use profile::{RenderProfile, process_cpu_s};
pub use progress::RenderProgress;
use rayon::prelude::*;
use sampler::PixelSampler;

/// Tile side, px.
const TILE_PX: u32 = 16;

/// How to render; `None` fields take the scene's `render` settings.
#[derive(Debug, Clone, Default)]
pub struct RenderOptions {
    /// Samples per pixel override (≥ 1).
    pub spp: Option<u32>,
    /// Seed override.
    pub seed: Option<u64>,
    /// Sampler override.
    pub sampler: Option<SamplerKind>,
    /// Worker threads; `None` = rayon's global pool.
    pub threads: Option<usize>,
    /// Told as tiles finish (the CLI draws a bar with it). Default `None`.
    pub progress: Option<std::sync::Arc<dyn RenderProgress>>,
    /// Packet width of the SIMD path; the image is bitwise the same at every width
    /// (`tests/render_simd.rs`). Default [`Simd::Auto`].
    pub simd: Simd,
}

/// Which packet width the renderer's SIMD path uses. Only speed depends on it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Simd {
    /// The widest this CPU runs (detected at run time): 16 AVX-512 lanes (AVX-512F and DQ), else
    /// 8 AVX2 lanes, else 4. The environment variable `CAMSIM_SIMD=avx2` caps it at 8 lanes and
    /// `CAMSIM_SIMD=baseline` at 4 (to measure the narrower paths from the CLI).
    #[default]
    Auto,
    /// At most 8 lanes: AVX2 when this CPU has it, else 4.
    Avx2,
    /// 4 lanes (SSE on x86-64), the portable baseline, on every CPU.
    Baseline,
}

impl Simd {
    /// Lanes per packet on this CPU: 16, 8 or 4.
    #[must_use]
    pub fn lanes(self) -> usize {
        #[cfg(target_arch = "x86_64")]
        {
            static CAP: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
            // A bad value is the front-end's to report ([`simd_env_cap`]); here it caps nothing.
            let cap = *CAP.get_or_init(|| simd_env_cap().ok().flatten().unwrap_or(16));
            let want = match self {
                Simd::Auto => 16,
                Simd::Avx2 => 8,
                Simd::Baseline => 4,
            };
            let cpu = if crate::lanes::avx512_available() {
                16
            } else if crate::lanes::avx2_available() {
                8
            } else {
                4
            };
            want.min(cap).min(cpu)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            4
        }
    }
}

/// The environment variable that caps [`Simd::Auto`]: `avx2` (8 lanes), `baseline` (4), or
/// `auto` / empty / unset (no cap).
pub(crate) const SIMD_ENV: &str = "CAMSIM_SIMD";

/// The lane cap `SIMD_ENV` sets: `Ok(None)` for no cap, an error naming the variable and its
/// allowed values for anything else (so that a misspelt `CAMSIM_SIMD=avx` is not silently the
/// widest path).
pub fn simd_env_cap() -> Result<Option<usize>, String> {
    match std::env::var(SIMD_ENV) {
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(v)) => Err(simd_env_error(&v.to_string_lossy())),
        Ok(v) => parse_simd_cap(&v),
    }
}

fn parse_simd_cap(value: &str) -> Result<Option<usize>, String> {
    match value {
        "" | "auto" => Ok(None),
        "avx2" => Ok(Some(8)),
        "baseline" => Ok(Some(4)),
        other => Err(simd_env_error(other)),
    }
}

fn simd_env_error(value: &str) -> String {
    format!("{SIMD_ENV} must be avx2, baseline or auto (or unset), got {value:?}")
}

struct PixelOut {
    mean: [f32; 3],
    var: [f32; 3],
}

/// What every pixel of a render shares.
struct PixelJob<'a> {
    cam: &'a Camera,
    fs: &'a FastScene,
    kind: SamplerKind,
    seed: u64,
    spp: u32,
    /// Whether the scene takes the packet path.
    packets: bool,
    /// Whether the scene takes the lit packet path (`lit`), bitwise the scalar one.
    lit: bool,
    /// Lanes per packet (16, 8 or 4); narrower packets take what is left (`render_pixel`).
    lanes: usize,
    /// The packets' per-pixel culling, where it applies (only with `packets`).
    beams: Option<Beams>,
}

/// Per-pixel sums of the samples and of their squares, in f64, in sample order (RGB and a
/// zero fourth channel, so one 4-wide f64 add does all three).
#[derive(Default)]
struct Acc {
    sum: [f64; 4],
    sum2: [f64; 4],
}

impl Acc {
    #[inline(always)]
    fn add(&mut self, l: [f32; 3]) {
        let v = [l[0], l[1], l[2], 0.0].map(f64::from);
        for (c, v) in v.into_iter().enumerate() {
            self.sum[c] += v;
            self.sum2[c] += v * v;
        }
    }
}

/// Whole packets of `L::N` samples from sample `*s` on, while they fit in `spp`.
#[inline(always)]
fn packets<L: Lanes>(
    job: &PixelJob,
    (ps, reach): (&PixelSampler, Option<&[u32]>),
    base: Vec2,
    s: &mut u32,
    acc: &mut Acc,
) {
    let n = L::N as u32;
    let has_shutter = job.cam.shutter().is_some();
    while *s + n <= job.spp {
        let first = *s;
        let [fx, fy, lu, lv] = ps.film_lens_n::<L>(first);
        let time = if has_shutter {
            L::from_fn(|k| ps.time(first + k as u32))
        } else {
            L::splat(0.0)
        };
        let (bx, by) = (L::splat(base.x), L::splat(base.y));
        let rays = job.cam.generate_rays(fx + bx, fy + by, lu, lv, time);
        let l = job.fs.radiance_n(&rays, reach);
        // Accumulate each lane in f64, like the scalar path: a constant pixel then has a
        // variance of exactly 0 (f32 partial sums would leave rounding residue).
        let lw = [l.x * rays.weight, l.y * rays.weight, l.z * rays.weight];
        L::accumulate(lw, &mut acc.sum, &mut acc.sum2);
        *s += n;
    }
}

/// [`packets`] on 8 AVX2 lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn packets_avx2(
    job: &PixelJob,
    ps: (&PixelSampler, Option<&[u32]>),
    base: Vec2,
    s: &mut u32,
    acc: &mut Acc,
) {
    packets::<F32x8>(job, ps, base, s, acc);
}

/// [`packets`] on 16 AVX-512 lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
fn packets_avx512(
    job: &PixelJob,
    ps: (&PixelSampler, Option<&[u32]>),
    base: Vec2,
    s: &mut u32,
    acc: &mut Acc,
) {
    packets::<F32x16>(job, ps, base, s, acc);
}

/// Whole packets of `L::N` samples of a lit scene from sample `*s` on, while they fit in `spp`:
/// the scalar rays and light samples, traced and shadow-tested `L::N` at a time (`lit`), so every
/// sample's value is bitwise the scalar loop's.
#[inline(always)]
fn lit_packets<L: Lanes>(
    job: &PixelJob,
    ps: &PixelSampler,
    base: Vec2,
    s: &mut u32,
    acc: &mut Acc,
) {
    let n = L::N as u32;
    let has_shutter = job.cam.shutter().is_some();
    let exact_lanes = job.cam.has_scalar_rays();
    // Each area light's pairs for the packet, one buffer per pixel.
    let areas = job
        .fs
        .lights
        .iter()
        .filter(|l| matches!(l, FastLight::Rect(_)));
    let mut light_u = vec![[[0.0f32; 16]; 2]; areas.count()];
    while *s + n <= job.spp {
        let first = *s;
        let [fx, fy, lu, lv] = ps.film_lens_n::<L>(first);
        let (fx, fy) = (fx + L::splat(base.x), fy + L::splat(base.y));
        let time = if has_shutter {
            L::from_fn(|k| ps.time(first + k as u32))
        } else {
            L::splat(0.0)
        };
        let rays = if exact_lanes {
            job.cam.scalar_rays([fx, fy, lu, lv, time])
        } else {
            scalar_ray_lanes(job.cam, [fx, fy, lu, lv, time])
        };
        for (j, [u, v]) in (0..).zip(&mut light_u) {
            ps.lights_into(first, j, &mut u[..L::N], &mut v[..L::N]);
        }
        let l = job.fs.radiance_lit_n::<L>(&rays, &light_u);
        // Blocked by a rim: the sample counts, with no light (as in the scalar loop).
        let (dark, zero) = (rays.weight.eq(L::splat(0.0)), L::splat(0.0));
        let lw = [
            L::select(dark, zero, l.x * rays.weight),
            L::select(dark, zero, l.y * rays.weight),
            L::select(dark, zero, l.z * rays.weight),
        ];
        L::accumulate(lw, &mut acc.sum, &mut acc.sum2);
        *s += n;
    }
}

/// `L::N` rays from [`Camera::generate_ray`], one per lane of `[film x, film y, lens u, lens v,
/// time u]`.
#[inline(always)]
fn scalar_ray_lanes<L: Lanes>(cam: &Camera, u: [L; 5]) -> crate::camera::Rays<L> {
    let rays: [crate::camera::Ray; 16] = std::array::from_fn(|k| {
        let k = k.min(L::N - 1);
        let [fx, fy, lu, lv, t] = u.map(|v| v.lane(k));
        cam.generate_ray(Vec2::new(fx, fy), Vec2::new(lu, lv), t)
    });
    let v3 = |f: fn(&crate::camera::Ray) -> Vec3A| crate::camera::V3 {
        x: L::from_fn(|k| f(&rays[k]).x),
        y: L::from_fn(|k| f(&rays[k]).y),
        z: L::from_fn(|k| f(&rays[k]).z),
    };
    crate::camera::Rays {
        o: v3(|r| r.origin),
        d: v3(|r| r.direction),
        time_s: L::from_fn(|k| rays[k].time_s),
        weight: L::from_fn(|k| rays[k].weight),
    }
}

/// [`lit_packets`] on 8 AVX2 lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn lit_packets_avx2(job: &PixelJob, ps: &PixelSampler, base: Vec2, s: &mut u32, acc: &mut Acc) {
    lit_packets::<F32x8>(job, ps, base, s, acc);
}

/// [`lit_packets`] on 16 AVX-512 lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
fn lit_packets_avx512(job: &PixelJob, ps: &PixelSampler, base: Vec2, s: &mut u32, acc: &mut Acc) {
    lit_packets::<F32x16>(job, ps, base, s, acc);
}

/// Render one pixel: `spp` samples, mean and variance of the mean. `reach`: the pixel's culling
/// (`PixelJob::beams`), shared with its chief ray.
#[inline]
fn render_pixel(job: &PixelJob, x: u32, y: u32, reach: Option<&Reach>) -> PixelOut {
    let (cam, fs, spp) = (job.cam, job.fs, job.spp);
    let ps = PixelSampler::new(job.kind, job.seed, x, y, cam.width_px(), spp);
    let base = Vec2::new(x as f32, y as f32);
    let has_shutter = cam.shutter().is_some();
    let remap = cam.has_film_remap();
    let mut acc = Acc::default();
    let mut s = 0;
    if job.packets {
        // Samples 0..4⌊spp/4⌋ through packets (16 lanes, then 8, then 4 while they fit), the
        // remainder below: the same split at every width.
        let ps = (&ps, reach.map(Reach::as_slice));
        #[cfg(target_arch = "x86_64")]
        {
            if job.lanes >= 16 {
                // SAFETY: 16 lanes only when this CPU has AVX-512F and DQ (`Simd::lanes`).
                unsafe { packets_avx512(job, ps, base, &mut s, &mut acc) };
            }
            if job.lanes >= 8 {
                // SAFETY: 8 or more lanes only when this CPU has AVX2 (`Simd::lanes`).
                unsafe { packets_avx2(job, ps, base, &mut s, &mut acc) };
            }
        }
        packets::<Vec4>(job, ps, base, &mut s, &mut acc);
    } else if job.lit {
        // The same split as above.
        #[cfg(target_arch = "x86_64")]
        {
            if job.lanes >= 16 {
                // SAFETY: 16 lanes only when this CPU has AVX-512F and DQ (`Simd::lanes`).
                unsafe { lit_packets_avx512(job, &ps, base, &mut s, &mut acc) };
            }
            if job.lanes >= 8 {
                // SAFETY: 8 or more lanes only when this CPU has AVX2 (`Simd::lanes`).
                unsafe { lit_packets_avx2(job, &ps, base, &mut s, &mut acc) };
            }
        }
        lit_packets::<Vec4>(job, &ps, base, &mut s, &mut acc);
    }
    for s in s..spp {
        let (film, lens) = ps.film_lens(s);
        let film = base + film;
        // Without a shutter every time is 0: skip the time dimension's hash.
        let time = if has_shutter { ps.time(s) } else { 0.0 };
        if remap {
            acc.add(remapped_sample(cam, fs, film, lens, time, |k| {
                ps.light(s, k)
            }));
            continue;
        }
        let ray = cam.generate_ray(film, lens, time);
        if ray.weight == 0.0 {
            // Blocked by a rim: the sample counts, with no light (never retried).
            acc.add([0.0; 3]);
            continue;
        }
        let l = fs.radiance(ray.origin, ray.direction, ray.time_s, |k| ps.light(s, k)) * ray.weight;
        acc.add(l.to_array());
    }
    let Acc { sum, sum2 } = acc;
    let n = f64::from(spp);
    let mut mean = [0.0f32; 3];
    let mut var = [f32::INFINITY; 3];
    for c in 0..3 {
        let m = sum[c] / n;
        mean[c] = m as f32;
        if spp > 1 {
            let s2 = ((sum2[c] - sum[c] * m) / (n - 1.0)).max(0.0);
            var[c] = (s2 / n) as f32;
        }
    }
    PixelOut { mean, var }
}

/// One sample's weighted radiance under distortion or chromatic aberration: one ray, or one per
/// channel (channel `c` of ray `c`), sharing the sample's film, lens, time and light samples.
fn remapped_sample(
    cam: &Camera,
    fs: &FastScene,
    film: Vec2,
    lens: Vec2,
    time: f32,
    light: impl Fn(u32) -> Vec2 + Copy,
) -> [f32; 3] {
    let trace = |r: &crate::camera::Ray| {
        if r.weight == 0.0 {
            return Vec3A::ZERO;
        }
        fs.radiance(r.origin, r.direction, r.time_s, light) * r.weight
    };
    match cam.remapped_sample_rays(film, lens, time) {
        SampleRays::Dark => [0.0; 3],
        SampleRays::One(r) => trace(&r).to_array(),
        SampleRays::PerChannel(rays) => [trace(&rays[0]).x, trace(&rays[1]).y, trace(&rays[2]).z],
    }
}

/// Auxiliary values of one pixel from its chief ray at shutter mid.
struct Aux {
    z: f32,
    dist: f32,
    mu: f32,
    mv: f32,
    coc: f32,
    /// Per channel, with chromatic aberration only.
    coc_rgb: Option<[f32; 3]>,
}

/// `reach`: the packets' culling of this pixel, if any (the chief ray is one of the pixel's
/// thin-lens rays).
fn aux_pixel(cam: &Camera, fs: &FastScene, reach: Option<&Reach>, x: u32, y: u32) -> Aux {
    let desc = cam.desc();
    let film = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
    let ray = cam.chief_ray_f64(film);
    let t_mid = ray.time_s as f32;
    let o: Vec3A = ray.origin.as_vec3().into();
    let d: Vec3A = ray.direction.as_vec3().into();
    let coc_at = |z: f64| {
        desc.framing
            .signed_coc_px(&desc.lens, z, desc.sensor_width_m, desc.width_px) as f32
    };
    // Weight 0: beyond the distortion's fold, no chief ray reaches this pixel.
    let hit = (ray.weight != 0.0)
        .then(|| fs.intersect_within(o, d, t_mid, f32::INFINITY, reach.map(Reach::as_slice)))
        .flatten();
    let Some(hit) = hit else {
        return Aux {
            z: f32::INFINITY,
            dist: f32::INFINITY,
            mu: 0.0,
            mv: 0.0,
            coc: coc_at(f64::INFINITY),
            coc_rgb: channel_coc_px(desc, f64::INFINITY),
        };
    };
    let t = f64::from(hit.t);
    let p = ray.origin + ray.direction * t;
    let z = cam.camera_from_world(p).z;
    let prim = &fs.prims[hit.prim as usize];
    let (mut mu, mut mv) = (0.0, 0.0);
    if let Some(sh) = cam.shutter() {
        let v: DVec3 = prim.velocity.as_dvec3();
        // This row's exposure (a rolling shutter delays it; the chief ray's time includes that).
        let delay_s = desc.row_time_offset_s(y);
        let p0 = p + v * (sh.open_s() + delay_s - ray.time_s);
        let p1 = p + v * (sh.close_s() + delay_s - ray.time_s);
        if let (Some(a), Some(b)) = (
            cam.film_from_camera(cam.camera_from_world(p0)),
            cam.film_from_camera(cam.camera_from_world(p1)),
        ) {
            mu = (b.x - a.x) as f32;
            mv = (b.y - a.y) as f32;
        }
    }
    Aux {
        z: z as f32,
        dist: t as f32,
        mu,
        mv,
        coc: coc_at(z),
        coc_rgb: channel_coc_px(desc, z),
    }
}

/// Each channel's signed CoC at depth `z`, px, with chromatic aberration
/// ([`crate::optics::Chromatic::signed_coc_m`]).
fn channel_coc_px(desc: &crate::camera::CameraDesc, z: f64) -> Option<[f32; 3]> {
    let ch = desc.chromatic.as_ref()?;
    let d = desc.framing.sensor_distance_m(&desc.lens);
    let px_per_m = f64::from(desc.width_px) / desc.sensor_width_m;
    let a = desc.lens.aperture_diameter_m();
    Some(std::array::from_fn(|c| {
        (ch.signed_coc_m(c, a, d, z) * px_per_m) as f32
    }))
}

struct TileOut {
    x0: u32,
    y0: u32,
    w: u32,
    h: u32,
    px: Vec<PixelOut>,
    aux: Vec<Aux>,
}

/// Render `scene` with `options`.
#[must_use]
pub fn render(scene: &Scene, options: &RenderOptions) -> Image {
    render_with_tree(scene, options, Paths::FAST).0
}

/// [`render`], and where its time went (the sample loop apart from set-up and the auxiliary
/// chief rays; `camsim bench`). The image is bitwise [`render`]'s.
#[must_use]
pub fn render_profiled(scene: &Scene, options: &RenderOptions) -> (Image, RenderProfile) {
    render_with_tree(scene, options, Paths::FAST)
}

/// [`render`] without the BVH: every primitive is tested on every ray. The image is bitwise the
/// same (`tests/render_bvh.rs`); for tests and benchmarks of the tree.
#[must_use]
pub fn render_flat(scene: &Scene, options: &RenderOptions) -> Image {
    let paths = Paths {
        tree: false,
        ..Paths::FAST
    };
    render_with_tree(scene, options, paths).0
}

/// [`render`] with every sample on the scalar loop (no packets): the reference the packet paths
/// are tested against.
#[cfg(test)]
fn render_scalar(scene: &Scene, options: &RenderOptions) -> Image {
    let paths = Paths {
        packets: false,
        ..Paths::FAST
    };
    render_with_tree(scene, options, paths).0
}

/// [`render`] with the per-pixel culling's reach ([`beam`]) times `scale` (`None`: no culling,
/// the reference the culling is tested against).
#[cfg(test)]
fn render_culled(scene: &Scene, options: &RenderOptions, scale: Option<f64>) -> Image {
    let paths = Paths {
        cull: scale,
        ..Paths::FAST
    };
    render_with_tree(scene, options, paths).0
}

/// Which of the speed-ups a render takes; the image is bitwise the same with any of them.
#[derive(Debug, Clone, Copy)]
struct Paths {
    /// The BVH, where the scene has one.
    tree: bool,
    /// The packet paths (else every sample on the scalar loop).
    packets: bool,
    /// The packets' per-pixel culling ([`beam`]), its reach times this (1: exact; `None`: no
    /// culling).
    cull: Option<f64>,
}

impl Paths {
    /// Every speed-up.
    const FAST: Self = Self {
        tree: true,
        packets: true,
        cull: Some(1.0),
    };
}

/// A render with the tree or without, and with the packet paths or the scalar loop alone.
fn render_with_tree(
    scene: &Scene,
    options: &RenderOptions,
    paths: Paths,
) -> (Image, RenderProfile) {
    let watch = Stopwatch::start();
    let (mut img, mut prof) = match options.threads {
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .expect("a rayon pool of n ≥ 1 threads builds");
            pool.install(|| render_in_pool(scene, options, paths, watch))
        }
        None => render_in_pool(scene, options, paths, watch),
    };
    (prof.total_wall_s, prof.total_cpu_s) = watch.lap();
    img.meta.render_time_s = prof.total_wall_s;
    (img, prof)
}

fn render_in_pool(
    scene: &Scene,
    options: &RenderOptions,
    Paths {
        tree,
        packets,
        cull,
    }: Paths,
    watch: Stopwatch,
) -> (Image, RenderProfile) {
    let mut prof = RenderProfile::default();
    let cam = Camera::new(&scene.camera);
    let mut fs = FastScene::new(scene);
    if !tree {
        fs.drop_tree();
    }
    let spp = options.spp.unwrap_or(scene.render.spp).max(1);
    let seed = options.seed.unwrap_or(scene.render.seed);
    let kind = options.sampler.unwrap_or(scene.render.sampler);
    let (w, h) = (cam.width_px(), cam.height_px());
    let flat_packets = packets
        && fs.packet_eligible()
        && !cam.has_film_remap()
        && scene.camera.lens_system.is_none()
        && scene.camera.vignetting_model.is_none();
    let job = PixelJob {
        cam: &cam,
        fs: &fs,
        kind,
        seed,
        spp,
        packets: flat_packets,
        // `generate_ray` covers real lenses and vignetting models itself; remapped samples
        // (distortion, chromatic aberration) stay on the scalar loop.
        lit: packets && fs.lit_packet_eligible() && !cam.has_film_remap(),
        lanes: options.simd.lanes(),
        // Only there are the thin-lens beams every camera and chief ray of a pixel.
        beams: cull
            .filter(|_| flat_packets)
            .and_then(|scale| Beams::new(&cam, &fs, scale)),
    };
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(TILE_PX))
        .flat_map(|ty| (0..w.div_ceil(TILE_PX)).map(move |tx| (tx * TILE_PX, ty * TILE_PX)))
        .collect();
    let total = u64::from(w) * u64::from(h) * u64::from(spp);
    let bar = options.progress.as_deref();
    if let Some(b) = bar {
        b.start(tiles.len() as u64, total);
    }
    (prof.setup_wall_s, prof.setup_cpu_s) = watch.lap();
    let phase = Stopwatch::start();
    let size = |x0: u32, y0: u32| (TILE_PX.min(w - x0), TILE_PX.min(h - y0));
    let pixels = |x0: u32, y0: u32| {
        let (tw, th) = size(x0, y0);
        (y0..y0 + th).flat_map(move |y| (x0..x0 + tw).map(move |x| (x, y)))
    };
    // Each pixel's culling is computed once, for its samples here and its chief ray below.
    let px: Vec<(Vec<PixelOut>, Vec<Reach>)> = tiles
        .par_iter()
        .map(|&(x0, y0)| {
            let reach: Vec<Reach> = job.beams.as_ref().map_or_else(Vec::new, |b| {
                pixels(x0, y0).map(|(x, y)| b.pixel(x, y)).collect()
            });
            let px = pixels(x0, y0)
                .enumerate()
                .map(|(k, (x, y))| render_pixel(&job, x, y, reach.get(k)))
                .collect();
            if let Some(b) = bar {
                b.tile_done();
            }
            (px, reach)
        })
        .collect();
    if let Some(b) = bar {
        b.finish();
    }
    (prof.samples_wall_s, prof.samples_cpu_s) = phase.lap();
    let phase = Stopwatch::start();
    let outs: Vec<TileOut> = tiles
        .par_iter()
        .zip(px)
        .map(|(&(x0, y0), (px, reach))| {
            let (tw, th) = size(x0, y0);
            let aux = pixels(x0, y0)
                .enumerate()
                .map(|(k, (x, y))| aux_pixel(&cam, &fs, reach.get(k), x, y))
                .collect();
            TileOut {
                x0,
                y0,
                w: tw,
                h: th,
                px,
                aux,
            }
        })
        .collect();
    (prof.aux_wall_s, prof.aux_cpu_s) = phase.lap();
    (assemble(scene, outs, [w, h], (spp, seed, kind)), prof)
}

/// The image from the tiles' pixel and auxiliary outputs.
fn assemble(
    scene: &Scene,
    outs: Vec<TileOut>,
    [w, h]: [u32; 2],
    (spp, seed, kind): (u32, u64, SamplerKind),
) -> Image {
    let n = (w * h) as usize;
    let mut img = Image {
        width: w,
        height: h,
        rgb: vec![[0.0; 3]; n],
        variance_of_mean: vec![[0.0; 3]; n],
        depth_z_m: vec![0.0; n],
        distance_m: vec![0.0; n],
        motion_u_px: vec![0.0; n],
        motion_v_px: vec![0.0; n],
        coc_px: vec![0.0; n],
        coc_rgb_px: scene.camera.chromatic.as_ref().map(|_| vec![[0.0; 3]; n]),
        meta: ImageMeta {
            spp,
            seed,
            sampler: kind,
            focus_distance_m: scene.camera.lens.focus_distance_m(),
            f_number: scene.camera.lens.f_number(),
            exposure_s: scene.camera.exposure_s(),
            focal_length_m: scene.camera.lens.focal_length_m(),
            render_time_s: 0.0,
        },
    };
    for t in outs {
        for j in 0..t.h {
            for i in 0..t.w {
                let k = (j * t.w + i) as usize;
                let idx = img.index(t.x0 + i, t.y0 + j);
                img.rgb[idx] = t.px[k].mean;
                img.variance_of_mean[idx] = t.px[k].var;
                let a = &t.aux[k];
                img.depth_z_m[idx] = a.z;
                img.distance_m[idx] = a.dist;
                img.motion_u_px[idx] = a.mu;
                img.motion_v_px[idx] = a.mv;
                img.coc_px[idx] = a.coc;
                if let (Some(coc), Some(c)) = (&mut img.coc_rgb_px, a.coc_rgb) {
                    coc[idx] = c;
                }
            }
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::packet::PACKET_CASES;
    use super::*;

    #[test]
    fn simd_env_values_are_parsed_and_a_bad_one_is_named() {
        assert_eq!(parse_simd_cap(""), Ok(None));
        assert_eq!(parse_simd_cap("auto"), Ok(None));
        assert_eq!(parse_simd_cap("avx2"), Ok(Some(8)));
        assert_eq!(parse_simd_cap("baseline"), Ok(Some(4)));
        let e = parse_simd_cap("bogus").unwrap_err();
        assert!(
            e.contains("CAMSIM_SIMD must be avx2, baseline or auto"),
            "{e}"
        );
        assert!(e.contains("\"bogus\""), "{e}");
    }

    fn bits(img: &Image) -> Vec<u32> {
        img.rgb
            .iter()
            .chain(&img.variance_of_mean)
            .flatten()
            .map(|v| v.to_bits())
            .collect()
    }

    /// Every shape and light the lit packets take, a moving sphere, a shutter and vignetting;
    /// `extra`: more objects (JSON, each with a leading comma).
    fn lit_scene(aperture: &str, focus_surface: &str, extra: &str) -> Scene {
        let text = format!(
            r#"{{"camera": {{"resolution_px": [12, 8], "sensor_width_mm": 36, "focal_length_mm": 35,
                "f_number": 2, "focus_distance_m": 3, "aperture": {aperture}, "vignetting": true,
                "focus_surface": "{focus_surface}",
                "position_m": [0, 0.5, -0.5], "look_at_m": [0, 0, 3],
                "shutter": {{"open_s": 0, "close_s": 0.02}}}},
              "background": [0.05, 0.1, 0.2],
              "objects": [
                {{"type": "plane", "point_m": [0, -0.4, 0], "normal": [0, 1, 0],
                  "albedo": {{"checkerboard": {{"color0": [0.7, 0.7, 0.7], "color1": [0.3, 0.3, 0.3], "size_m": 0.5}}}}}},
                {{"type": "sphere", "center_m": [-0.5, 0, 3], "radius_m": 0.4, "albedo": [0.8, 0.3, 0.2],
                  "velocity_m_per_s": [4, 0, 0]}},
                {{"type": "box", "center_m": [0.6, -0.1, 3.5], "half_extents_m": [0.3, 0.3, 0.3],
                  "albedo": [0.2, 0.5, 0.8]}},
                {{"type": "disk", "center_m": [0.1, 0.3, 2.5], "normal": [0, 0, -1], "radius_m": 0.2,
                  "albedo": [0.9, 0.9, 0.9], "emission": [0.2, 0, 0]}},
                {{"type": "rectangle", "center_m": [0, 0.2, 5], "u_m": [1, 0, 0], "v_m": [0, 1, 0],
                  "albedo": [0.5, 0.5, 0.5]}}{extra}],
              "lights": [
                {{"type": "point", "position_m": [1.5, 2, 1], "intensity": [6, 6, 5]}},
                {{"type": "directional", "direction": [0.3, -1, 0.2], "irradiance": [0.5, 0.5, 0.5]}},
                {{"type": "rectangle", "center_m": [-1, 1.5, 3], "u_m": [0.4, 0, 0], "v_m": [0, 0, 0.4],
                  "radiance": [4, 4, 4]}},
                {{"type": "rectangle", "center_m": [1, 1.2, 2.5], "u_m": [0.2, 0, 0], "v_m": [0, 0, 0.3],
                  "radiance": [2, 3, 4]}}]}}"#
        );
        Scene::from_json_str(&text).unwrap()
    }

    /// Six small spheres (one moving) that give [`lit_scene`] a tree (13 primitives with its
    /// two rectangle lights).
    fn tree_objects() -> String {
        (0..6)
            .map(|k| {
                let x = -0.9 + 0.35 * f64::from(k);
                let v = if k == 2 {
                    r#", "velocity_m_per_s": [0, 3, 0]"#
                } else {
                    ""
                };
                format!(
                    r#", {{"type": "sphere", "center_m": [{x}, 0.55, 2.2], "radius_m": 0.12,
                        "albedo": [0.6, 0.6, 0.3]{v}}}"#
                )
            })
            .collect()
    }

    /// Lit packets are bitwise the scalar loop at every width and sampler, with 16-, 8- and
    /// 4-lane packets and scalar samples (31 = 16 + 8 + 4 + 3), without a tree and with one
    /// (then also bitwise the flat lit packets). Power twin: another seed differs.
    #[test]
    fn lit_packets_are_bitwise_the_scalar_loop() {
        let cases = PACKET_CASES
            .iter()
            .map(|&(ap, surface)| (ap, surface, String::new()))
            .chain([(PACKET_CASES[0].0, PACKET_CASES[0].1, tree_objects())]);
        for (ap, surface, extra) in cases {
            let scene = lit_scene(ap, surface, &extra);
            let fs = FastScene::new(&scene);
            assert!(fs.lit_packet_eligible());
            assert_eq!(fs.has_tree(), !extra.is_empty());
            for sampler in [
                SamplerKind::Independent,
                SamplerKind::Stratified,
                SamplerKind::Sobol,
            ] {
                let opts = |simd, seed| RenderOptions {
                    spp: Some(31),
                    seed: Some(seed),
                    sampler: Some(sampler),
                    threads: Some(1),
                    simd,
                    ..RenderOptions::default()
                };
                let reference = bits(&render_scalar(&scene, &opts(Simd::Auto, 3)));
                for simd in [Simd::Auto, Simd::Avx2, Simd::Baseline] {
                    let img = bits(&render(&scene, &opts(simd, 3)));
                    assert!(img == reference, "{ap} {sampler:?} {simd:?}");
                }
                if !extra.is_empty() {
                    let flat = bits(&render_flat(&scene, &opts(Simd::Auto, 3)));
                    assert!(flat == reference, "{ap} {sampler:?}: flat lit packets");
                }
                let other = bits(&render(&scene, &opts(Simd::Auto, 4)));
                assert!(
                    other != reference,
                    "{ap} {sampler:?}: the seed changes nothing"
                );
            }
        }
    }
}
