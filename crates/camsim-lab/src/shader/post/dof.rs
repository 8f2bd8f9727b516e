//! Post-process depth of field: gather over a kernel scaled to the per-pixel circle of confusion
//! (`papers/post-process-dof.md`).
//!
//! Input: a sharp frame ([`super::Frame`]) and its signed CoC diameter per pixel in pixels
//! (`c`, + behind focus, from the crate's thin lens: [`coc_px_from_depth`]). A scene point's blur
//! spot is the aperture scaled by `c/2`, upright behind focus and point-reflected in front
//! (in pixel coordinates, `y` down: lens point `a` lands at `(c/2)·(a.x, −a.y)`).
//!
//! Methods ([`DofMethod`]):
//! - `naive`: `out(x) = (1/N) Σ_i C(x − (c(x)/2)·(a_i.x, −a_i.y))`, the centre pixel's CoC for
//!   every tap, no depth test (what the seed's kernel is used for);
//! - `depth-aware`: a scatter estimate written as a gather. Taps cover a search radius `R` = the
//!   3 × 3-tile neighbourhood's largest CoC radius (so a blurred foreground reaches over a sharp
//!   background: foreground bleeding). A tap at `y` stands for `πR²/N` pixels of source and spreads
//!   each over its own spot of area `π·max(r_y², ½)`; it reaches `x` by its coverage
//!   `clamp(r − D(x − y) + 1, 0, 1)` (`D` the aperture's gauge). The centre pixel stands for one
//!   pixel. A tap *behind* the centre uses `min(r_y, r_x)` (the background cannot spread over a
//!   nearer, sharper centre). Weight `area · coverage / (π·max(r², ½))`, normalised by the sum;
//! - `scatter-gather`, after Jimenez 2014 (SIGGRAPH course "Next generation post processing in
//!   Call of Duty: Advanced Warfare"): the same taps and weights (his sample alpha `1/(π·r²)`,
//!   floored at a single pixel's radius √½), split into background and foreground by
//!   `smoothstep((z − z_tile_min)/range)` against the neighbourhood's closest depth; the
//!   foreground's opacity is `clamp(F·Σ fg weights, 0, 1)` (the talk's `F = 2`; `F = 1` is the
//!   area-exact value) and the result `lerp(bg, fg, opacity)`. Where no background tap covers
//!   `x` (inside a blurred foreground) the background is the plain mean of the background taps:
//!   the nearest visible stand-in for the background the foreground hides in a pinhole frame.

use super::frame::Frame;
use super::tiles::{tile_neighbour_reduce, tile_of};
use camsim::optics::{Framing, ThinLens};
use camsim::sampling::aperture::{Aperture, ApertureShape};
use glam::DVec2;
use rayon::prelude::*;

/// Which gather.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofMethod {
    /// The centre's CoC for every tap, no depth test.
    Naive,
    /// Coverage- and depth-tested gather with foreground bleeding.
    DepthAware,
    /// Jimenez 2014 scatter-as-gather with a foreground/background split.
    ScatterGather,
}

impl DofMethod {
    /// Every method.
    pub const ALL: [DofMethod; 3] = [
        DofMethod::Naive,
        DofMethod::DepthAware,
        DofMethod::ScatterGather,
    ];

    /// Name as on the command line.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            DofMethod::Naive => "naive",
            DofMethod::DepthAware => "depth-aware",
            DofMethod::ScatterGather => "scatter-gather",
        }
    }
}

/// Settings of a gather.
#[derive(Debug, Clone)]
pub struct DofSettings {
    /// Kernel points, unit radius, lens orientation (`y` up).
    pub kernel: Vec<DVec2>,
    /// The method.
    pub method: DofMethod,
    /// Tile side of the neighbourhood reductions, px. Default 16.
    pub tile_px: u32,
    /// Scatter-gather: depth range over which a tap fades from foreground to background, metres.
    pub background_range_m: f32,
    /// Scatter-gather: the foreground opacity factor `F` (the talk's 2; 1 is the area-exact value).
    pub foreground_scale: f32,
    /// The aperture's outline (unit circumradius), for the coverage test.
    pub aperture: Aperture,
}

impl DofSettings {
    /// Defaults: 16 px tiles, background range 5 cm, `F = 2`.
    #[must_use]
    pub fn new(kernel: Vec<DVec2>, method: DofMethod, aperture: Aperture) -> Self {
        Self {
            kernel,
            method,
            tile_px: 16,
            background_range_m: 0.05,
            foreground_scale: 2.0,
            aperture,
        }
    }
}

/// The signed CoC diameter in pixels at each depth, from the thin lens and framing
/// ([`Framing::signed_coc_px`]); +∞ depth gives the limit at infinity.
#[must_use]
pub fn coc_px_from_depth(
    depth_m: &[f32],
    lens: &ThinLens,
    framing: Framing,
    sensor_width_m: f64,
    width_px: u32,
) -> Vec<f32> {
    depth_m
        .iter()
        .map(|&z| {
            let z = if z.is_finite() {
                f64::from(z)
            } else {
                f64::INFINITY
            };
            framing.signed_coc_px(lens, z, sensor_width_m, width_px) as f32
        })
        .collect()
}

/// The aperture's gauge `g(v)` (1 on the outline, homogeneous of degree 1) from a 1024-entry
/// table of the outline radius by angle.
#[derive(Debug, Clone)]
pub struct Gauge {
    radius: Vec<f32>,
}

impl Gauge {
    const ANGLES: usize = 1024;

    /// The gauge of `aperture` (which must contain the origin).
    #[must_use]
    pub fn new(aperture: &Aperture) -> Self {
        let radius = (0..Self::ANGLES)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / Self::ANGLES as f64;
                let dir = DVec2::new(t.cos(), t.sin());
                let (mut lo, mut hi) = (0.0, 2.0);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if aperture.contains(dir * mid) {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                lo as f32
            })
            .collect();
        Self { radius }
    }

    /// `g(v) = |v| / ρ(θ(v))`.
    #[must_use]
    #[inline]
    pub fn eval(&self, v: [f32; 2]) -> f32 {
        let len = v[0].hypot(v[1]);
        if len == 0.0 {
            return 0.0;
        }
        let t = v[1].atan2(v[0]).rem_euclid(std::f32::consts::TAU);
        let k = ((t / std::f32::consts::TAU) * Self::ANGLES as f32) as usize % Self::ANGLES;
        len / self.radius[k]
    }
}

/// How much the spot of a tap with signed CoC `c` (diameter px) covers a pixel displaced by
/// `v = x − y` from it: `clamp(r − D + 1, 0, 1)` (Jimenez's `SpreadCmp`: full inside the spot,
/// fading over one pixel outside), `D` the oriented gauge distance.
#[inline]
fn coverage(gauge: &Gauge, v: [f32; 2], c: f32, radius: f32) -> f32 {
    // Spot: (c/2)·(a.x, −a.y) ⇒ a = sign(c)·(v.x, −v.y)/(|c|/2).
    let s = if c >= 0.0 { 1.0 } else { -1.0 };
    let d = gauge.eval([s * v[0], -s * v[1]]);
    (radius - d + 1.0).clamp(0.0, 1.0)
}

/// Apply depth of field to `frame` with per-pixel signed CoC `coc_px` (diameter, px).
#[must_use]
pub fn depth_of_field(frame: &Frame, coc_px: &[f32], s: &DofSettings) -> Vec<[f32; 3]> {
    let (w, h) = (frame.width, frame.height);
    let radius: Vec<f32> = coc_px.iter().map(|c| 0.5 * c.abs()).collect();
    let (max_r, tw) = tile_neighbour_reduce(&radius, w, h, s.tile_px, f32::max);
    let (min_z, _) = tile_neighbour_reduce(&frame.depth_m, w, h, s.tile_px, f32::min);
    let gauge = Gauge::new(&s.aperture);
    let kernel: Vec<[f32; 2]> = s.kernel.iter().map(|p| [p.x as f32, p.y as f32]).collect();
    (0..h)
        .into_par_iter()
        .flat_map_iter(|j| {
            let (max_r, min_z, gauge, kernel) = (&max_r, &min_z, &gauge, &kernel);
            let radius = &radius;
            (0..w).map(move |i| {
                let t = tile_of(i, j, s.tile_px, tw);
                let ctx = Pixel {
                    frame,
                    coc_px,
                    radius,
                    gauge,
                    kernel,
                    x: [i as f32 + 0.5, j as f32 + 0.5],
                    idx: (j * w + i) as usize,
                    search_r: max_r[t],
                    tile_min_z: min_z[t],
                };
                match s.method {
                    DofMethod::Naive => ctx.naive(),
                    DofMethod::DepthAware => ctx.depth_aware(),
                    DofMethod::ScatterGather => ctx.scatter_gather(s),
                }
            })
        })
        .collect()
}

/// Area of a spot of radius `r` px, floored at one pixel's (`π·½`, radius √½).
#[inline]
fn spot_area_px(r: f32) -> f32 {
    std::f32::consts::PI * (r * r).max(0.5)
}

/// One gather tap: the source's colour (bilinear), depth, CoC and radius (nearest), its offset
/// `x − y` and the source area it stands for.
struct Tap {
    rgb: [f32; 3],
    depth_m: f32,
    coc_px: f32,
    radius_px: f32,
    offset_px: [f32; 2],
    area_px: f32,
}

struct Pixel<'a> {
    frame: &'a Frame,
    coc_px: &'a [f32],
    radius: &'a [f32],
    gauge: &'a Gauge,
    kernel: &'a [[f32; 2]],
    x: [f32; 2],
    idx: usize,
    search_r: f32,
    tile_min_z: f32,
}

impl Pixel<'_> {
    /// Tap positions for a search radius `r`: `x − sign·r·(a.x, −a.y)` (the sources whose spots,
    /// of the centre's orientation, cover `x`).
    fn tap(&self, a: [f32; 2], r: f32) -> [f32; 2] {
        let s = if self.coc_px[self.idx] >= 0.0 {
            1.0
        } else {
            -1.0
        };
        [self.x[0] - s * r * a[0], self.x[1] + s * r * a[1]]
    }

    fn naive(&self) -> [f32; 3] {
        let r = self.radius[self.idx];
        let mut sum = [0.0f32; 3];
        for a in self.kernel {
            let p = self.tap(*a, r);
            let c = self.frame.bilinear(p[0], p[1]);
            for k in 0..3 {
                sum[k] += c[k];
            }
        }
        sum.map(|v| v / self.kernel.len() as f32)
    }

    /// The centre and every tap.
    fn taps(&self) -> impl Iterator<Item = Tap> + '_ {
        let centre = Tap {
            rgb: self.frame.rgb[self.idx],
            depth_m: self.frame.depth_m[self.idx],
            coc_px: self.coc_px[self.idx],
            radius_px: self.radius[self.idx],
            offset_px: [0.0, 0.0],
            area_px: 1.0,
        };
        let r = self.search_r.max(self.radius[self.idx]);
        let area_px = std::f32::consts::PI * r * r / self.kernel.len() as f32;
        std::iter::once(centre).chain(self.kernel.iter().map(move |a| {
            let p = self.tap(*a, r);
            let n = self.frame.nearest(p[0], p[1]);
            Tap {
                rgb: self.frame.bilinear(p[0], p[1]),
                depth_m: self.frame.depth_m[n],
                coc_px: self.coc_px[n],
                radius_px: self.radius[n],
                offset_px: [self.x[0] - p[0], self.x[1] - p[1]],
                area_px,
            }
        }))
    }

    /// A tap's scatter weight at `x` with spot radius `r`: `area · coverage / (π·max(r², ½))`.
    fn weight(&self, t: &Tap, r: f32) -> f32 {
        t.area_px * coverage(self.gauge, t.offset_px, t.coc_px, r) / spot_area_px(r)
    }

    fn depth_aware(&self) -> [f32; 3] {
        let (zx, rx) = (self.frame.depth_m[self.idx], self.radius[self.idx]);
        let mut sum = [0.0f32; 3];
        let mut wsum = 0.0f32;
        for t in self.taps() {
            let r_eff = if t.depth_m > zx {
                t.radius_px.min(rx)
            } else {
                t.radius_px
            };
            let w = self.weight(&t, r_eff);
            for (s, c) in sum.iter_mut().zip(t.rgb) {
                *s += w * c;
            }
            wsum += w;
        }
        if wsum > 0.0 {
            sum.map(|v| v / wsum)
        } else {
            self.frame.rgb[self.idx]
        }
    }

    fn scatter_gather(&self, s: &DofSettings) -> [f32; 3] {
        // bg, fg: [weighted rgb, weight]; hidden: background taps by their blend weight alone,
        // the stand-in for background hidden behind a blurred foreground (no bg tap covers x).
        let (mut bg, mut fg, mut hidden) = ([0.0f32; 4], [0.0f32; 4], [0.0f32; 4]);
        for t in self.taps() {
            // A tap as near as the tile's nearest is foreground; written out so that a background
            // tile (every Z = +∞ on a miss) does not compute inf − inf = NaN.
            let dz = if t.depth_m == self.tile_min_z {
                0.0
            } else {
                t.depth_m - self.tile_min_z
            };
            let d = (dz / s.background_range_m).clamp(0.0, 1.0);
            let wb = d * d * (3.0 - 2.0 * d);
            let a = self.weight(&t, t.radius_px);
            for (acc, wt) in [
                (&mut bg, wb * a),
                (&mut fg, (1.0 - wb) * a),
                (&mut hidden, wb),
            ] {
                for (s, c) in acc.iter_mut().zip(t.rgb) {
                    *s += wt * c;
                }
                acc[3] += wt;
            }
        }
        let opacity = (s.foreground_scale * fg[3]).clamp(0.0, 1.0);
        let norm = |acc: [f32; 4]| [acc[0] / acc[3], acc[1] / acc[3], acc[2] / acc[3]];
        let back = if bg[3] > 0.0 {
            norm(bg)
        } else if hidden[3] > 0.0 {
            norm(hidden)
        } else {
            self.frame.rgb[self.idx]
        };
        if fg[3] > 0.0 {
            let f = norm(fg);
            std::array::from_fn(|k| back[k] + (f[k] - back[k]) * opacity)
        } else {
            back
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(w: u32, h: u32, c: f32) -> Frame {
        Frame {
            width: w,
            height: h,
            rgb: vec![[c; 3]; (w * h) as usize],
            depth_m: vec![2.0; (w * h) as usize],
        }
    }

    #[test]
    fn every_method_keeps_a_flat_image_flat() {
        let f = flat(32, 24, 0.7);
        let coc = vec![6.0f32; 32 * 24];
        let k = super::super::kernel::KernelKind::Disk16
            .points(&Aperture::circle())
            .unwrap();
        for m in DofMethod::ALL {
            let out = depth_of_field(
                &f,
                &coc,
                &DofSettings::new(k.clone(), m, Aperture::circle()),
            );
            assert!(
                out.iter().all(|c| (c[0] - 0.7).abs() < 1e-5),
                "{}",
                m.name()
            );
        }
    }

    /// A defocused disk over the background (Z = +∞) with zero CoC in focus and the limit CoC at
    /// infinity: every method's output is finite (scatter-gather computed inf − inf against the
    /// tile's minimum depth, issue 22).
    #[test]
    fn a_background_at_infinite_depth_and_zero_coc_stay_finite() {
        let (w, h) = (48u32, 32u32);
        let n = (w * h) as usize;
        let inside = |i: usize| {
            let (x, y) = ((i % 48) as f32 - 24.0, (i / 48) as f32 - 16.0);
            x * x + y * y < 64.0
        };
        let f = Frame {
            width: w,
            height: h,
            rgb: (0..n)
                .map(|i| if inside(i) { [1.0; 3] } else { [0.2; 3] })
                .collect(),
            depth_m: (0..n)
                .map(|i| if inside(i) { 2.0 } else { f32::INFINITY })
                .collect(),
        };
        let k = super::super::kernel::KernelKind::Disk16
            .points(&Aperture::circle())
            .unwrap();
        for coc_in_focus in [0.0f32, -8.0] {
            let coc: Vec<f32> = (0..n)
                .map(|i| if inside(i) { coc_in_focus } else { 3.0 })
                .collect();
            for m in DofMethod::ALL {
                let out = depth_of_field(
                    &f,
                    &coc,
                    &DofSettings::new(k.clone(), m, Aperture::circle()),
                );
                let bad = out
                    .iter()
                    .filter(|c| !c.iter().all(|v| v.is_finite()))
                    .count();
                assert_eq!(
                    bad,
                    0,
                    "{} (CoC {coc_in_focus}): {bad} of {n} pixels not finite",
                    m.name()
                );
            }
        }
        // A frame all background at +∞ is blurred as one at a finite far depth: without the
        // inf − inf guard scatter-gather's weights were NaN, which left every pixel unblurred.
        let checker = |i: usize| {
            if (i % 48 / 2 + i / 48 / 2).is_multiple_of(2) {
                [0.2; 3]
            } else {
                [0.6; 3]
            }
        };
        let textured = Frame {
            rgb: (0..n).map(checker).collect(),
            depth_m: vec![f32::INFINITY; n],
            ..f.clone()
        };
        let far = Frame {
            depth_m: vec![1e9; n],
            ..textured.clone()
        };
        let coc = vec![3.0f32; n];
        let settings = DofSettings::new(k.clone(), DofMethod::ScatterGather, Aperture::circle());
        let (at_inf, at_far) = (
            depth_of_field(&textured, &coc, &settings),
            depth_of_field(&far, &coc, &settings),
        );
        let worst = at_inf
            .iter()
            .zip(&at_far)
            .map(|(a, b)| (a[0] - b[0]).abs())
            .fold(0.0f32, f32::max);
        assert!(
            worst < 1e-5,
            "background at +inf vs 1e9 m differs by {worst}"
        );
        // Zero CoC everywhere is the identity.
        let zero = vec![0.0f32; n];
        for m in DofMethod::ALL {
            let out = depth_of_field(
                &f,
                &zero,
                &DofSettings::new(k.clone(), m, Aperture::circle()),
            );
            assert!(
                out.iter()
                    .zip(&f.rgb)
                    .all(|(o, c)| (o[0] - c[0]).abs() < 1e-5),
                "{}",
                m.name()
            );
        }
    }

    #[test]
    fn disk_gauge_is_the_length_and_hexagon_gauge_is_one_on_its_vertices() {
        let g = Gauge::new(&Aperture::circle());
        assert!((g.eval([3.0, 4.0]) - 5.0).abs() < 1e-3);
        let hex = Gauge::new(&Aperture::regular_polygon(6, 0.0, 1.0).unwrap());
        assert!((hex.eval([1.0, 0.0]) - 1.0).abs() < 1e-2);
        // Edge midpoint at distance cos 30° from the centre.
        let m = (30f32).to_radians();
        assert!((hex.eval([m.cos() * m.cos(), m.sin() * m.cos()]) - 1.0).abs() < 1e-2);
    }
}
