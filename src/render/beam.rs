//! Which primitives a pixel's camera rays can reach: per-pixel culling for the flat (tree-less)
//! packet path, which otherwise tests every primitive on every packet.
//!
//! Every thin-lens ray of pixel `(x, y)` leaves a lens point `l` (camera frame, `z = 0`,
//! `|l| ≤ R`) toward a point `p` of the pixel's footprint on the focus plane `z = S1`
//! (`|p − p_c| ≤ h`: `p_c` the footprint's centre, `h` its half-diagonal). At depth `z` the ray
//! is at `l·(1 − z/S1) + p·z/S1`, within `ρ(z) = R·|1 − z/S1| + h·|z|/S1` of the chief line's
//! point `p_c·z/S1`. So a ball (camera-frame centre `c`, radius `r`) that some ray of the pixel
//! meets has `|c_xy − p_c,xy·c_z/S1| ≤ r·(1 + |p_c,xy|/S1) + max(ρ(c_z − r), ρ(c_z + r))`
//! (`ρ` is convex). A primitive whose bounding ball fails that test, widened by a margin far
//! above f32 rounding, is hit by no ray of the pixel: leaving it out of the nearest-hit loop
//! changes no lane's bits (`papers/renderer-conventions.md` §11).

use super::primitives::{FastScene, Geom, Prim};
use crate::camera::Camera;
use glam::DVec3;

/// Most primitives a flat scene may have for the per-pixel lists (a tree starts at 12 bounded
/// ones; the rest are infinite planes).
pub(crate) const MAX_REACH: usize = 32;

/// Relative margin on every ball: far above the f32 rounding of ray generation and of the
/// primitive tests (a few 1e-7 of the scene's scale), as the tree pads its boxes.
const MARGIN: f64 = 1e-4;

/// A primitive's bounding ball in the camera frame, with the pixel-independent part of its
/// reach.
#[derive(Debug, Clone, Copy)]
struct Ball {
    /// Camera-frame centre `x`, `y`.
    cx: f64,
    cy: f64,
    /// `c_z / S1`.
    kz: f64,
    /// `r + max ρ(c_z ± r) + margin`.
    reach: f64,
    /// `r / S1`.
    r_over_s1: f64,
}

/// The per-render data of the culling: every primitive's ball (`None`: tested on every ray).
#[derive(Debug, Clone)]
pub(crate) struct Beams {
    balls: Vec<Option<Ball>>,
    half_w_px: f64,
    half_h_px: f64,
    focus_pitch_m: f64,
}

/// The primitives (indices, ascending) some camera ray of one pixel may hit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reach {
    idx: [u32; MAX_REACH],
    n: usize,
}

impl Reach {
    /// The indices, ascending.
    pub(crate) fn as_slice(&self) -> &[u32] {
        &self.idx[..self.n]
    }
}

impl Beams {
    /// The culling for `cam` and `fs` with every reach times `scale` (1; < 1 only for the tests'
    /// deliberately broken twin), or `None` where it does not apply: a tree (it culls itself), a
    /// spherical focus surface, more than [`MAX_REACH`] primitives.
    #[must_use]
    pub(crate) fn new(cam: &Camera, fs: &FastScene, scale: f64) -> Option<Self> {
        let c = cam.fast_constants();
        if fs.bvh.is_some() || c.sphere || fs.prims.len() > MAX_REACH {
            return None;
        }
        let v = |a: glam::Vec3A| DVec3::new(f64::from(a.x), f64::from(a.y), f64::from(a.z));
        let (origin, right, up, fwd) = (v(c.origin), v(c.right), v(c.up), v(c.forward));
        let s1 = f64::from(c.focus_m);
        let pitch = f64::from(c.focus_pitch_m);
        // The aperture's map has unit circumradius before the squeeze `x/squeeze`.
        let lens_r = f64::from(c.lens_radius_m) * (1.0 / cam.aperture().squeeze()).max(1.0);
        let h = pitch * std::f64::consts::FRAC_1_SQRT_2;
        let rho = |z: f64| lens_r * (1.0 - z / s1).abs() + h * z.abs() / s1;
        let balls = fs
            .prims
            .iter()
            .map(|p| {
                let (cw, r) = bounding_ball(p)?;
                let q = cw - origin;
                let (cx, cy, cz) = (q.dot(right), q.dot(up), q.dot(fwd));
                let margin = MARGIN * (cw.length() + origin.length() + r + lens_r);
                Some(Ball {
                    cx,
                    cy,
                    kz: cz / s1,
                    reach: scale * (r + rho(cz - r).max(rho(cz + r)) + margin),
                    r_over_s1: scale * r / s1,
                })
            })
            .collect();
        Some(Self {
            balls,
            half_w_px: f64::from(c.half_w_px),
            half_h_px: f64::from(c.half_h_px),
            focus_pitch_m: pitch,
        })
    }

    /// The primitives some camera ray of pixel `(x, y)` may hit.
    #[must_use]
    pub(crate) fn pixel(&self, x: u32, y: u32) -> Reach {
        let px = (f64::from(x) + 0.5 - self.half_w_px) * self.focus_pitch_m;
        let py = (self.half_h_px - f64::from(y) - 0.5) * self.focus_pitch_m;
        // Conservative either way (`MARGIN`), and `hypot`'s care for overflow costs a sixth of
        // this function: |px|, |py| are a film's size on the focus plane.
        let off = (px * px + py * py).sqrt();
        let mut out = Reach {
            idx: [0; MAX_REACH],
            n: 0,
        };
        for (i, ball) in (0u32..).zip(&self.balls) {
            let keep = ball.is_none_or(|b| {
                let (ex, ey) = (b.cx - px * b.kz, b.cy - py * b.kz);
                let reach = b.reach + b.r_over_s1 * off;
                ex * ex + ey * ey <= reach * reach
            });
            if keep {
                out.idx[out.n] = i;
                out.n += 1;
            }
        }
        out
    }
}

/// World centre and radius of a ball holding primitive `p` at every time; `None` for an
/// infinite plane, a moving primitive and shapes the packet path does not take.
fn bounding_ball(p: &Prim) -> Option<(DVec3, f64)> {
    if p.moving {
        return None;
    }
    let v = |a: glam::Vec3A| DVec3::new(f64::from(a.x), f64::from(a.y), f64::from(a.z));
    match &p.geom {
        Geom::Sphere { c, r2 } | Geom::Disk { c, r2, .. } => Some((v(*c), f64::from(*r2).sqrt())),
        Geom::Rect {
            c, du, dv, uh, vh, ..
        } => {
            // The half-extent vectors (`u·du = 1`, `u ∥ uh`), as `Geom::bounds`: the
            // parallelogram's farthest corner is `|u ± v|`.
            let (du, dv, uh, vh) = (v(*du), v(*dv), v(*uh), v(*vh));
            let (u, w) = (uh / uh.dot(du), vh / vh.dot(dv));
            Some((v(*c), (u + w).length().max((u - w).length())))
        }
        Geom::Plane { .. } | Geom::Box { .. } | Geom::Sdf { .. } => None,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{RenderOptions, render_culled};
    use super::*;
    use crate::scene::{SamplerKind, Scene};

    /// Small shapes scattered in front of, across and behind the focus plane, one beside the
    /// lens straddling its plane, a moving sphere and a floor: most pixels reach few of them.
    fn sparse_scene(aperture: &str) -> Scene {
        let text = format!(
            r#"{{"camera": {{"resolution_px": [48, 32], "sensor_width_mm": 36, "focal_length_mm": 35,
                "f_number": 1.4, "focus_distance_m": 2.5, "aperture": {aperture},
                "position_m": [0.2, 0.3, -0.4], "look_at_m": [0, 0, 3], "up": [0.1, 1, 0],
                "shutter": {{"open_s": 0, "close_s": 0.02}}}},
              "background": [0.05, 0.1, 0.2],
              "objects": [
                {{"type": "sphere", "center_m": [-0.4, 0.1, 1.2], "radius_m": 0.1, "emission": [1, 0.5, 0.2]}},
                {{"type": "sphere", "center_m": [0.3, -0.2, 2.5], "radius_m": 0.15, "emission": [0.2, 1, 0.5]}},
                {{"type": "sphere", "center_m": [0.9, 0.5, 6], "radius_m": 0.3, "emission": [0.5, 0.2, 1]}},
                {{"type": "sphere", "center_m": [0.45, 0.3, -0.35], "radius_m": 0.1, "emission": [9, 9, 9]}},
                {{"type": "sphere", "center_m": [-0.2, 0.4, 3], "radius_m": 0.1, "emission": [3, 2, 1],
                  "velocity_m_per_s": [5, 0, 0]}},
                {{"type": "disk", "center_m": [-0.6, -0.3, 2], "normal": [0.3, 0.2, -1], "radius_m": 0.12,
                  "emission": [0.9, 0.4, 0.2]}},
                {{"type": "disk", "center_m": [0.5, 0.2, 0.8], "normal": [0, 0, -1], "radius_m": 0.05,
                  "emission": [0.4, 0.9, 0.2]}},
                {{"type": "rectangle", "center_m": [0, 0.6, 4], "u_m": [0.3, 0.1, 0], "v_m": [0, 0.2, 0.1],
                  "emission": {{"checkerboard": {{"color0": [0.1, 0.1, 0.1], "color1": [1, 1, 1], "size_m": 0.1}}}}}},
                {{"type": "plane", "point_m": [0, -0.5, 0], "normal": [0, 1, 0], "emission": [0.3, 0.3, 0.3]}}]}}"#
        );
        Scene::from_json_str(&text).unwrap()
    }

    fn bits(scene: &Scene, opts: &RenderOptions, scale: Option<f64>) -> Vec<u32> {
        let img = render_culled(scene, opts, scale);
        let aux = [
            &img.depth_z_m,
            &img.distance_m,
            &img.motion_u_px,
            &img.motion_v_px,
        ];
        img.rgb
            .iter()
            .chain(&img.variance_of_mean)
            .flatten()
            .chain(aux.into_iter().flatten())
            .map(|v| v.to_bits())
            .collect()
    }

    /// Culled renders are bitwise the unculled ones (16-, 8-, 4-lane packets and the scalar
    /// tail: 31 spp), for round, polygonal and squeezed apertures; power twin: reaches shrunk
    /// to 70 % drop hits and change the image.
    #[test]
    fn culling_changes_no_bit_and_a_shrunk_reach_is_caught() {
        for aperture in [
            r#"{"shape": "circle"}"#,
            r#"{"shape": "polygon", "blades": 5}"#,
            r#"{"shape": "circle", "squeeze": 0.5}"#,
        ] {
            let scene = sparse_scene(aperture);
            let (cam, fs) = (Camera::new(&scene.camera), FastScene::new(&scene));
            let beams = Beams::new(&cam, &fs, 1.0).expect("a flat scene with a focus plane");
            let reached: usize = (0..32)
                .flat_map(|y| (0..48).map(move |x| (x, y)))
                .map(|(x, y)| beams.pixel(x, y).as_slice().len())
                .sum();
            // The moving sphere and the floor are always in; most of the rest is culled.
            assert!(reached < 48 * 32 * 4, "{aperture}: {reached} reached");
            for sampler in [SamplerKind::Independent, SamplerKind::Sobol] {
                let opts = RenderOptions {
                    spp: Some(31),
                    seed: Some(5),
                    sampler: Some(sampler),
                    threads: Some(1),
                    ..RenderOptions::default()
                };
                let reference = bits(&scene, &opts, None);
                assert!(
                    bits(&scene, &opts, Some(1.0)) == reference,
                    "{aperture} {sampler:?}"
                );
                // 70 %: 96–132 of the 3 072 colour values differ in each case; 80 % (near the threshold of
                // this scene at 31 spp) changes 6–12 in 4 of the 6 cases, 90 % none.
                assert!(
                    bits(&scene, &opts, Some(0.7)) != reference,
                    "{aperture} {sampler:?}: a 70 % reach is not caught"
                );
            }
        }
    }
}
