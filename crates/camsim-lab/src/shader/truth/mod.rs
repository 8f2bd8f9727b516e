//! Exact inputs and exact answers for the post-process studies, from camsim's layered oracle.
//!
//! A shader pipeline starts from a sharp (pinhole) frame with depth and velocity buffers; its
//! answer should be the defocused or motion-blurred image. For a layered scene both are exact:
//! - [`pinhole_buffers`]: the pinhole image through one lens point `L` at one instant `t`
//!   (box-filtered pixels: [`raster`], or the oracle with the aperture shrunk to a tiny square
//!   about `L`), with `Z`, the screen motion over the shutter and the layer index of the chief ray
//!   through each pixel centre;
//! - [`raster::motion_blurred_rgb`]: the exact motion-blurred pinhole frame;
//! - [`expected`]: the oracle's exact image of the full aperture and shutter.
//!
//! Conventions are the renderer's (`camsim::io` channel table): `Z` is axial depth in metres (+∞ on
//! a miss), the motion `forward.u/v` is the displacement in pixels over the whole open shutter,
//! `+u` right, `+v` down.

pub mod raster;

use camsim::oracle::{image::integrate_image, layered::LayeredScene};
use camsim::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
use glam::DVec2;

/// Buffers of one pinhole frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PinholeBuffers {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Box-filtered radiance, RGB, row-major from the top-left.
    pub rgb: Vec<[f64; 3]>,
    /// Axial depth of the chief ray's hit at the pixel centre, metres; +∞ on a miss.
    pub depth_m: Vec<f64>,
    /// Screen motion over the shutter `[u, v]`, px (+u right, +v down); 0 without a shutter.
    pub motion_px: Vec<[f64; 2]>,
    /// Index (near to far) of the layer the chief ray hits, `None` on a miss.
    pub layer: Vec<Option<usize>>,
}

/// Half-width of the tiny square aperture, as a fraction of `|L| + A/2`: small enough that its
/// (symmetric, so first-order-cancelling) blur is ~1e-4 px, large enough that the normalised
/// square keeps an area above the convex-polygon validator's 1e-12.
const PINHOLE_FRACTION: f64 = 2e-6;

/// The scene seen through a pinhole at lens point `lens_m` (metres, camera `x` right, `y` up) at
/// time `t_s`: the aperture becomes a square of half-width `2·10⁻⁶·(|L| + A/2)` about `lens_m`, the layers
/// are frozen at `t_s`, and the shutter is removed.
#[must_use]
pub fn pinhole_scene(scene: &LayeredScene, lens_m: DVec2, t_s: f64) -> LayeredScene {
    let eps = PINHOLE_FRACTION * (lens_m.length() + scene.camera.aperture_radius_m);
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let vertices: Vec<[f64; 2]> = corners
        .iter()
        .map(|&(sx, sy)| [lens_m.x + sx * eps, lens_m.y + sy * eps])
        .collect();
    let radius = vertices
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0, f64::max);
    let aperture = Aperture::new(&ApertureSpec {
        shape: ShapeSpec::Convex { vertices },
        squeeze: 1.0,
    })
    .expect("a non-degenerate square is a valid convex aperture");
    let mut s = scene.clone();
    s.camera.aperture = aperture;
    s.camera.aperture_radius_m = radius;
    s.camera.time = None;
    s.layers = scene.layers.iter().map(|l| l.at_time(t_s)).collect();
    s
}

/// The pinhole frame through `lens_m` at `t_s` with its buffers: rasterised exactly
/// ([`raster::pinhole_rgb`]) under a plane of focus, else integrated by the oracle to relative
/// `tolerance`.
#[must_use]
pub fn pinhole_buffers(
    scene: &LayeredScene,
    lens_m: DVec2,
    t_s: f64,
    tolerance: f64,
) -> PinholeBuffers {
    let rgb = if raster::applies(scene) {
        raster::pinhole_rgb(scene, lens_m, t_s)
    } else {
        integrate_image(&pinhole_scene(scene, lens_m, t_s), tolerance).mean
    };
    let [w, h] = scene.camera.resolution_px;
    let cam = &scene.camera;
    let d = cam.sensor_distance_m;
    let px_per_m = f64::from(w) / cam.sensor_width_m;
    let exposure_s = cam.time.as_ref().map_or(0.0, |t| {
        let (a, b) = t.support_s();
        b - a
    });
    let n = (w * h) as usize;
    let mut out = PinholeBuffers {
        width: w,
        height: h,
        rgb,
        depth_m: vec![f64::INFINITY; n],
        motion_px: vec![[0.0; 2]; n],
        layer: vec![None; n],
    };
    for j in 0..h {
        for i in 0..w {
            let idx = (j * w + i) as usize;
            let q = cam.film_point_m(f64::from(i) + 0.5, f64::from(j) + 0.5);
            let s1 = cam.focal_depth_m(q);
            let hit = scene.layers.iter().enumerate().find(|(_, l)| {
                let z = l.depth_m;
                let x = lens_m * (1.0 - z / s1) + q * (z / d);
                l.at_time(t_s).rect_m.contains(x)
            });
            if let Some((k, l)) = hit {
                out.depth_m[idx] = l.depth_m;
                out.layer[idx] = Some(k);
                // q = (p − L·k)·d/z ⇒ dq/dt = v·d/z on the film (y up); pixels y down.
                let v = l.velocity_m_per_s * (d / l.depth_m) * px_per_m * exposure_s;
                out.motion_px[idx] = [v.x, -v.y];
            }
        }
    }
    out
}

/// The oracle's exact expected image of the scene (full aperture, full shutter).
#[must_use]
pub fn expected(scene: &LayeredScene, tolerance: f64) -> Vec<[f64; 3]> {
    integrate_image(scene, tolerance).mean
}

/// The exact instantaneous image at `t_s` through the full aperture (no motion blur).
#[must_use]
pub fn expected_at(scene: &LayeredScene, t_s: f64, tolerance: f64) -> Vec<[f64; 3]> {
    let mut s = scene.clone();
    s.camera.time = None;
    s.layers = scene.layers.iter().map(|l| l.at_time(t_s)).collect();
    integrate_image(&s, tolerance).mean
}
