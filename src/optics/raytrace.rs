//! Brute-force thin-lens ray tracing, used to settle the CoC formula by measurement.
//!
//! Camera frame: lens centre at the origin, optical axis `+z` into the scene, sensor at
//! `z = −d` (`d` = sensor distance). A thin lens maps sensor point `x_s` to the focus-plane point
//! where the chief ray (through the lens centre) meets `z = S1`; every ray from that sensor point
//! leaves the lens aimed at it.

use super::{Framing, ThinLens};
use glam::{DVec2, DVec3};

/// Where the chief ray from sensor point `sensor_xy_m` (at `z = −v`) meets the plane `z = depth_m`.
#[must_use]
pub(crate) fn chief_ray_hit(sensor_xy_m: DVec2, sensor_distance_m: f64, depth_m: f64) -> DVec3 {
    let dir = DVec3::new(-sensor_xy_m.x, -sensor_xy_m.y, sensor_distance_m);
    dir * (depth_m / sensor_distance_m)
}

/// Trace a thin-lens ray: from lens point `lens_xy_m` (on `z = 0`) towards the focus-plane point of
/// sensor point `sensor_xy_m` (sensor at `sensor_distance_m`), and return where it meets the plane
/// `z = depth_m`.
#[must_use]
pub(crate) fn trace_to_depth(
    lens: &ThinLens,
    sensor_distance_m: f64,
    sensor_xy_m: DVec2,
    lens_xy_m: DVec2,
    depth_m: f64,
) -> DVec3 {
    let focus_point = chief_ray_hit(sensor_xy_m, sensor_distance_m, lens.focus_distance_m());
    let origin = DVec3::new(lens_xy_m.x, lens_xy_m.y, 0.0);
    let dir = focus_point - origin;
    origin + dir * (depth_m / dir.z)
}

/// Project a scene point back to the sensor position whose chief ray passes through it.
#[must_use]
pub(crate) fn project_to_sensor(point: DVec3, sensor_distance_m: f64) -> DVec2 {
    DVec2::new(-point.x, -point.y) * (sensor_distance_m / point.z)
}

/// Measure the blur diameter on the sensor: trace rays from `lens_points_m` through the
/// focus-plane point of `sensor_xy_m`, intersect them with the plane at `depth_m`, project the hits
/// back to the sensor (placed by `framing`), and return the largest pairwise distance (the spot's
/// diameter when the lens points cover the aperture's rim).
#[must_use]
pub fn measured_spread_m(
    lens: &ThinLens,
    framing: Framing,
    sensor_xy_m: DVec2,
    lens_points_m: &[DVec2],
    depth_m: f64,
) -> f64 {
    let d = framing.sensor_distance_m(lens);
    let hits: Vec<DVec2> = lens_points_m
        .iter()
        .map(|&p| project_to_sensor(trace_to_depth(lens, d, sensor_xy_m, p, depth_m), d))
        .collect();
    let mut diameter: f64 = 0.0;
    for (i, a) in hits.iter().enumerate() {
        for b in &hits[i + 1..] {
            diameter = diameter.max(a.distance(*b));
        }
    }
    diameter
}

/// The forward view of the same blur: a point source at `object` (camera frame, metres) sends rays
/// through `lens_points_m`; each refracts by the thin-lens rule (towards the source's image point)
/// and lands on the sensor at `z = −v`. Returns the landing points.
#[must_use]
#[cfg(test)]
pub(crate) fn point_source_footprint(
    lens: &ThinLens,
    object: DVec3,
    lens_points_m: &[DVec2],
) -> Vec<DVec2> {
    let v = lens.image_distance_m();
    let v2 = lens.image_distance_of_m(object.z);
    // The Gaussian image of `object`, behind the lens at z = −v2 (inverted through the centre).
    let image = DVec3::new(-object.x, -object.y, 0.0) * (v2 / object.z) - DVec3::new(0.0, 0.0, v2);
    lens_points_m
        .iter()
        .map(|&p| {
            let origin = DVec3::new(p.x, p.y, 0.0);
            let dir = image - origin;
            let hit = origin + dir * (-v / dir.z);
            DVec2::new(hit.x, hit.y)
        })
        .collect()
}
