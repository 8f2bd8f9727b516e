//! Exact pinhole frames of layered scenes rasterised in pixel space: the oracle's own special case
//! (its lens-space integral collapses to a point when the aperture does), evaluated once per pixel
//! instead of once per quadrature node. Checked against the oracle in `tests/shader_truth.rs`.
//!
//! Through lens point `L` with the plane of focus at `S1`, a camera-space point `X` at depth `z`
//! lands on the film at `q = (X − L·k)·d/z`, `k = 1 − z/S1` (`camsim::oracle::layered`). In pixel
//! coordinates (`s` px per metre, `y` down): `px = a·X + (W/2 − a·L.x·k)`,
//! `py = −a·Y + (H/2 + a·L.y·k)`, `a = s·d/z`. So every layer and every checker cell is an
//! axis-aligned pixel-space rectangle, and a box-filtered pixel is a sum of exact rectangle
//! areas, near to far, with nearer pieces subtracted (`geometry::subtract_rect_into`).
//!
//! Motion: layers translate linearly, so a pixel's value is piecewise quadratic in time between
//! the instants where two edge lines (layer edges, checker lines, pixel edges) cross; the time
//! integral is Gauss–Kronrod on those pieces (`stats::quadrature`), exact up to rounding.

use camsim::geometry::{Rect, subtract_rect_into};
use camsim::optics::FocusSurface;
use camsim::oracle::layered::{Layer, LayerEmission, LayeredScene};
use camsim::stats::quadrature::{Tolerance, integrate};
use glam::DVec2;
use rayon::prelude::*;

/// Whether the fast raster applies (plane of focus; the sphere makes `k` vary over the film).
#[must_use]
pub fn applies(scene: &LayeredScene) -> bool {
    scene.camera.focus_surface == FocusSurface::Plane
}

/// The affine camera-space → pixel-space map of layers at depth `z` through lens point `lens`:
/// `px = a·X + bx`, `py = −a·Y + by`.
#[derive(Debug, Clone, Copy)]
struct PixelMap {
    a: f64,
    bx: f64,
    by: f64,
}

impl PixelMap {
    fn new(scene: &LayeredScene, lens: DVec2, z: f64) -> Self {
        let cam = &scene.camera;
        let [w, h] = cam.resolution_px;
        let s = f64::from(w) / cam.sensor_width_m;
        let k = 1.0 - z / cam.focus_distance_m;
        let a = s * cam.sensor_distance_m / z;
        Self {
            a,
            bx: 0.5 * f64::from(w) - a * lens.x * k,
            by: 0.5 * f64::from(h) + a * lens.y * k,
        }
    }
    fn rect(&self, r: &Rect) -> Rect {
        Rect::from_corners(
            DVec2::new(self.a * r.min.x + self.bx, -self.a * r.min.y + self.by),
            DVec2::new(self.a * r.max.x + self.bx, -self.a * r.max.y + self.by),
        )
    }
    fn camera(&self, p: DVec2) -> DVec2 {
        DVec2::new((p.x - self.bx) / self.a, (self.by - p.y) / self.a)
    }
}

/// Box-filtered value of pixel `(i, j)` for layers frozen in place (near to far).
fn pixel_value(
    scene: &LayeredScene,
    layers: &[Layer],
    maps: &[PixelMap],
    i: u32,
    j: u32,
    covered: &mut Vec<Rect>,
    scratch: &mut (Vec<Rect>, Vec<Rect>),
) -> [f64; 3] {
    let pixel = Rect::new(
        DVec2::new(f64::from(i), f64::from(j)),
        DVec2::new(f64::from(i) + 1.0, f64::from(j) + 1.0),
    );
    covered.clear();
    let mut acc = [0.0; 3];
    let mut covered_area = 0.0;
    for (layer, map) in layers.iter().zip(maps) {
        let piece = pixel.intersect(&map.rect(&layer.rect_m));
        if piece.is_empty() {
            continue;
        }
        let (pieces, next) = scratch;
        pieces.clear();
        pieces.push(piece);
        for c in covered.iter() {
            next.clear();
            for p in pieces.iter() {
                subtract_rect_into(p, c, next);
            }
            std::mem::swap(pieces, next);
            if pieces.is_empty() {
                break;
            }
        }
        for p in pieces.iter() {
            covered_area += add_piece(layer, map, p, &mut acc);
        }
        covered.extend_from_slice(pieces);
    }
    let bg = (1.0 - covered_area).max(0.0);
    for (a, b) in acc.iter_mut().zip(scene.background) {
        *a += bg * b;
    }
    acc
}

/// Add the radiance of a visible pixel-space piece of `layer`; returns its area.
fn add_piece(layer: &Layer, map: &PixelMap, p: &Rect, acc: &mut [f64; 3]) -> f64 {
    let area = p.area();
    match &layer.emission {
        LayerEmission::Uniform(c) => {
            for k in 0..3 {
                acc[k] += area * c[k];
            }
        }
        LayerEmission::Checkerboard { size_m, .. } => {
            let centre = layer.rect_m.center();
            let (c0, c1) = (map.camera(p.min), map.camera(p.max));
            let lo = c0.min(c1);
            let hi = c0.max(c1);
            let cell = |v: f64, o: f64| ((v - o) / size_m).floor() as i64;
            for a in cell(lo.x, centre.x)..=cell(hi.x, centre.x) {
                for b in cell(lo.y, centre.y)..=cell(hi.y, centre.y) {
                    let cam = Rect::new(
                        DVec2::new(centre.x + a as f64 * size_m, centre.y + b as f64 * size_m),
                        DVec2::new(
                            centre.x + (a + 1) as f64 * size_m,
                            centre.y + (b + 1) as f64 * size_m,
                        ),
                    );
                    let part = map.rect(&cam).intersect(p);
                    if part.is_empty() {
                        continue;
                    }
                    let colour = layer.radiance_at(cam.center(), 0.0);
                    let pa = part.area();
                    for k in 0..3 {
                        acc[k] += pa * colour[k];
                    }
                }
            }
        }
    }
    area
}

/// The exact pinhole frame through `lens_m` at time `t_s` (plane focus; see [`applies`]).
#[must_use]
pub fn pinhole_rgb(scene: &LayeredScene, lens_m: DVec2, t_s: f64) -> Vec<[f64; 3]> {
    let layers: Vec<Layer> = scene.layers.iter().map(|l| l.at_time(t_s)).collect();
    let maps: Vec<PixelMap> = layers
        .iter()
        .map(|l| PixelMap::new(scene, lens_m, l.depth_m))
        .collect();
    let [w, h] = scene.camera.resolution_px;
    (0..h)
        .into_par_iter()
        .flat_map_iter(|j| {
            let (layers, maps) = (&layers, &maps);
            let mut covered = Vec::new();
            let mut scratch = (Vec::new(), Vec::new());
            (0..w)
                .map(move |i| pixel_value(scene, layers, maps, i, j, &mut covered, &mut scratch))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Edge lines of `layer` along `axis` (camera metres at t = 0): its two edges and, for a
/// checkerboard, the cell lines between them within `[lo, hi]`.
fn edge_lines(layer: &Layer, axis: usize, lo: f64, hi: f64, out: &mut Vec<f64>) {
    let [a, b] = layer.rect_m.edges(axis);
    out.push(a);
    out.push(b);
    if let LayerEmission::Checkerboard { size_m, .. } = layer.emission {
        let c = layer.rect_m.center()[axis];
        let (from, to) = (lo.max(a), hi.min(b));
        if from < to {
            let n0 = ((from - c) / size_m).ceil() as i64;
            let n1 = ((to - c) / size_m).floor() as i64;
            if n1 - n0 < 10_000 {
                out.extend((n0..=n1).map(|n| c + n as f64 * size_m));
            }
        }
    }
}

/// Times in `(t0, t1)` at which two of the pixel-space lines that can pass over pixel `(i, j)`
/// coincide (along x or y): the kinks of the pixel's value as a function of time.
fn time_breaks(
    scene: &LayeredScene,
    maps: &[PixelMap],
    i: u32,
    j: u32,
    t0: f64,
    t1: f64,
) -> Vec<f64> {
    let mut out = Vec::new();
    for axis in 0..2 {
        let (p_lo, p_hi) = if axis == 0 {
            (f64::from(i), f64::from(i) + 1.0)
        } else {
            (f64::from(j), f64::from(j) + 1.0)
        };
        // (position at t = 0, speed) in pixels along this axis; pixel edges are static.
        let mut lines: Vec<(f64, f64)> = vec![(p_lo, 0.0), (p_hi, 0.0)];
        for (layer, map) in scene.layers.iter().zip(maps) {
            let sign = if axis == 0 { 1.0 } else { -1.0 };
            let offset = if axis == 0 { map.bx } else { map.by };
            let v = sign * map.a * layer.velocity_m_per_s[axis];
            // Camera-space window swept over [t0, t1] that maps onto [p_lo − 1, p_hi + 1].
            let to_cam = |p: f64| (p - offset) / (sign * map.a);
            let (wa, wb) = (to_cam(p_lo - 1.0), to_cam(p_hi + 1.0));
            let (wlo, whi) = (wa.min(wb), wa.max(wb));
            let vx = layer.velocity_m_per_s[axis];
            let (lo, hi) = (wlo - (vx * t0).max(vx * t1), whi - (vx * t0).min(vx * t1));
            let mut cam = Vec::new();
            edge_lines(layer, axis, lo, hi, &mut cam);
            for e in cam.into_iter().filter(|e| *e >= lo && *e <= hi) {
                lines.push((sign * map.a * e + offset, v));
            }
        }
        for (m, &(pa, va)) in lines.iter().enumerate() {
            for &(pb, vb) in &lines[m + 1..] {
                if va != vb {
                    let t = (pb - pa) / (va - vb);
                    if t > t0 && t < t1 {
                        out.push(t);
                    }
                }
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// The exact motion-blurred pinhole frame through `lens_m`: `∫ w(t)·pinhole(t) dt` with the
/// scene's shutter density `w` (its knots are breakpoints too), each pixel's time integral
/// split at the crossings of `time_breaks`. Without a shutter, the frame at t = 0.
#[must_use]
pub fn motion_blurred_rgb(scene: &LayeredScene, lens_m: DVec2) -> Vec<[f64; 3]> {
    let Some(time) = scene.camera.time.clone() else {
        return pinhole_rgb(scene, lens_m, 0.0);
    };
    let (t0, t1) = time.support_s();
    let knots: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
    let maps0: Vec<PixelMap> = scene
        .layers
        .iter()
        .map(|l| PixelMap::new(scene, lens_m, l.depth_m))
        .collect();
    let [w, h] = scene.camera.resolution_px;
    (0..h)
        .into_par_iter()
        .flat_map_iter(|j| {
            let (maps0, knots, time) = (&maps0, &knots, &time);
            let mut covered = Vec::new();
            let mut scratch = (Vec::new(), Vec::new());
            (0..w)
                .map(move |i| {
                    let mut breaks = time_breaks(scene, maps0, i, j, t0, t1);
                    breaks.extend_from_slice(knots);
                    let est = integrate(
                        |t| {
                            let layers: Vec<Layer> =
                                scene.layers.iter().map(|l| l.at_time(t)).collect();
                            let v = pixel_value(
                                scene,
                                &layers,
                                maps0,
                                i,
                                j,
                                &mut covered,
                                &mut scratch,
                            );
                            let p = time.pdf(t);
                            v.map(|c| c * p)
                        },
                        t0,
                        t1,
                        &breaks,
                        Tolerance {
                            abs: 1e-12,
                            rel: 1e-10,
                        },
                    );
                    est.value
                })
                .collect::<Vec<_>>()
        })
        .collect()
}
