//! Analytic 1D and 2D answers: the point-source PSF ("bokeh oracle"), defocused and motion-blurred
//! edge profiles, and their combination. All in the camera model of [`super::layered`].
//!
//! A point at camera-space `P = (X, Y, z)` reaches film point `q = (P_xy − L·k)·d/z` from lens point
//! `L` (`k = 1 − z/S1'`): its image is the aperture scaled by `−k·d/z` about `P_xy·d/z`, of diameter
//! the thin-lens CoC `A·f·|z − S1|/(z·(S1 − f))`. In the upright picture the spot is the aperture
//! point-reflected for `z < S1` (`k > 0`) and upright for `z > S1`; on the unflipped sensor it is the
//! other way round, as [`crate::optics::ThinLens::sensor_blur_offset_m`] says.

use super::layered::LayeredCamera;
#[cfg(test)]
use super::layered::TimeDensity;
use crate::geometry::Rect;
#[cfg(test)]
use crate::stats::quadrature::{Tolerance, integrate};
use glam::{DVec2, DVec3};

/// Fraction of a point source's light landing in each pixel (row-major, top-left first): exact
/// aperture ∩ (lens-space preimage of the pixel) areas. A point exactly in focus lands in one pixel.
#[must_use]
pub fn psf_image(camera: &LayeredCamera, point_cam_m: DVec3) -> Vec<f64> {
    let [w, h] = camera.resolution_px;
    let mut out = Vec::with_capacity((w * h) as usize);
    let area = camera.aperture_area_m2();
    let bounds = camera.aperture_bounds_m();
    let z = point_cam_m.z;
    let p = DVec2::new(point_cam_m.x, point_cam_m.y);
    for y in 0..h {
        for x in 0..w {
            let q0 = camera.film_point_m(f64::from(x), f64::from(y));
            let q1 = camera.film_point_m(f64::from(x + 1), f64::from(y + 1));
            let centre = camera.film_point_m(f64::from(x) + 0.5, f64::from(y) + 0.5);
            let k = 1.0 - z / camera.focal_depth_m(centre);
            let d = camera.sensor_distance_m;
            if k.abs() < 1e-13 {
                let img = p * (d / z);
                let inside = img.x >= q0.x.min(q1.x)
                    && img.x < q0.x.max(q1.x)
                    && img.y > q0.y.min(q1.y)
                    && img.y <= q0.y.max(q1.y);
                out.push(if inside { 1.0 } else { 0.0 });
                continue;
            }
            // L = (P − q·z/d)/k over the pixel's film rectangle.
            let lx = [(p.x - q0.x * z / d) / k, (p.x - q1.x * z / d) / k];
            let ly = [(p.y - q0.y * z / d) / k, (p.y - q1.y * z / d) / k];
            let r = Rect::from_corners(DVec2::new(lx[0], ly[0]), DVec2::new(lx[1], ly[1]));
            out.push(camera.aperture_area_in_rect_m2(&r.intersect(&bounds)) / area);
        }
    }
    out
}

/// Fraction of the aperture whose rays, through film point `film_m` (virtual-image metres), hit the
/// half-plane `X < edge_x_m` at depth `depth_m`: the defocused edge profile (any aperture).
#[must_use]
#[cfg(test)]
pub(crate) fn defocused_edge_fraction(
    camera: &LayeredCamera,
    depth_m: f64,
    edge_x_m: f64,
    film_m: DVec2,
) -> f64 {
    let k = 1.0 - depth_m / camera.focal_depth_m(film_m);
    let m = film_m.x * depth_m / camera.sensor_distance_m;
    let b = camera.aperture_bounds_m();
    if k.abs() < 1e-13 {
        return if m < edge_x_m { 1.0 } else { 0.0 };
    }
    // L·k + m < edge  ⇔  L < (edge − m)/k for k > 0, L > (edge − m)/k for k < 0.
    let c = (edge_x_m - m) / k;
    let mut r = b;
    if k > 0.0 {
        r.max.x = c.min(b.max.x);
    } else {
        r.min.x = c.max(b.min.x);
    }
    camera.aperture_area_in_rect_m2(&r) / camera.aperture_area_m2()
}

/// Fraction of the exposure during which the in-focus film point that images `scene_x_m` sees the
/// moving half-plane `X < edge_x_m + v·t` (at the focus depth `S1`): `P_t(X_film < edge + v·t)`,
/// exactly, from the piecewise-linear shutter density (the shutter curve's induced motion-blur
/// kernel).
#[must_use]
#[cfg(test)]
pub(crate) fn motion_edge_fraction(
    time: &TimeDensity,
    scene_x_m: f64,
    edge_x_m: f64,
    velocity_m_per_s: f64,
) -> f64 {
    if velocity_m_per_s == 0.0 {
        return if scene_x_m < edge_x_m { 1.0 } else { 0.0 };
    }
    let t_star = (scene_x_m - edge_x_m) / velocity_m_per_s;
    let c = time_cdf(time, t_star);
    if velocity_m_per_s > 0.0 { 1.0 - c } else { c }
}

/// Exact CDF of the piecewise-linear density at `t_s` ([`TimeDensity::cdf`]).
#[must_use]
#[cfg(test)]
pub(crate) fn time_cdf(time: &TimeDensity, t_s: f64) -> f64 {
    time.cdf(t_s)
}

/// Defocus + motion: the fraction of (lens × time) whose rays through `film_m` hit the half-plane
/// `X < edge_x_m + v·t` at `depth_m`, integrated over the shutter density by adaptive
/// Gauss–Kronrod to `tolerance`.
#[must_use]
#[cfg(test)]
pub(crate) fn defocused_motion_edge_fraction(
    camera: &LayeredCamera,
    time: &TimeDensity,
    depth_m: f64,
    edge_x_m: f64,
    velocity_m_per_s: f64,
    film_m: DVec2,
    tolerance: f64,
) -> f64 {
    let (t0, t1) = time.support_s();
    let knots: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
    integrate(
        |t| {
            [time.pdf(t)
                * defocused_edge_fraction(camera, depth_m, edge_x_m + velocity_m_per_s * t, film_m)]
        },
        t0,
        t1,
        &knots,
        Tolerance {
            abs: tolerance * 1e-2,
            rel: tolerance,
        },
    )
    .value[0]
}
