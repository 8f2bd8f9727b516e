//! The random layered-scene generator: fronto-parallel layers at distinct depths around the focus
//! distance, sized and placed relative to the field of view at their depth, constant or
//! checkerboard emission, optional in-plane motion given in pixels per exposure.
//!
//! Each layer `k` of item `i` draws from its own stream `keyed_rng(seed, [GENERATOR, i, k])`, so
//! changing one range never reshuffles the other layers' draws. The layer count comes from
//! `keyed_rng(seed, [GENERATOR, i, u64::MAX])`.
//!
//! Camera-space placement (`camera` module conventions: `right`, `image_up`, `forward`): a layer at
//! depth `z` sees a field of view `z·w/d × z·h/d` (sensor `w × h` at distance `d`); a motion of
//! `m` px over an exposure `T` is a speed `m·(w/W)·(z/d)/T` m/s in the sensor plane.

use super::params::{below, log_uniform, uniform, unit};
use super::spec::{GeneratedShape, GeneratorSpec};
use camsim::camera::Camera;
use camsim::sampling::rng::keyed_rng;
use camsim::scene::{CheckerboardSpec, ObjectShapeSpec, ObjectSpec, RgbSpec, Scene, TextureSpec};
use glam::DVec3;

/// Stream domain of the generator's draws (first key after the seed).
pub const GENERATOR_DOMAIN: u64 = 0x6765_6e65_7261_746f; // "generato"

/// Upper bound on layers per scene.
pub const MAX_LAYERS: u32 = 64;

/// Check the generator's ranges; `Err((field, message))` with the field's name.
pub fn check(g: &GeneratorSpec) -> Result<(), (String, String)> {
    let bad = |f: &str, m: String| Err((f.to_owned(), m));
    let range = |f: &str, r: [f64; 2], lo: f64, hi: f64, open_lo: bool| {
        let ok_lo = if open_lo { r[0] > lo } else { r[0] >= lo };
        if r.iter().all(|x| x.is_finite()) && ok_lo && r[0] <= r[1] && r[1] <= hi {
            Ok(())
        } else {
            let bracket = if open_lo { "(" } else { "[" };
            Err((
                f.to_owned(),
                format!(
                    "needs {bracket}{lo}, {hi}] with lo ≤ hi, got [{}, {}]",
                    r[0], r[1]
                ),
            ))
        }
    };
    let [n0, n1] = g.layers;
    if n0 < 1 || n0 > n1 || n1 > MAX_LAYERS {
        return bad(
            "layers",
            format!("needs integers 1 ≤ lo ≤ hi ≤ {MAX_LAYERS}, got [{n0}, {n1}]"),
        );
    }
    range("depth_over_focus", g.depth_over_focus, 0.0, 1e6, true)?;
    range("size_over_view", g.size_over_view, 0.0, 10.0, true)?;
    range("center_over_view", g.center_over_view, -5.0, 5.0, false)?;
    range("radiance", g.radiance, 0.0, f64::MAX, false)?;
    range(
        "checker_cell_over_size",
        g.checker_cell_over_size,
        0.0,
        1.0,
        true,
    )?;
    range("motion_px", g.motion_px, 0.0, 1e6, false)?;
    range("rotation_deg", g.rotation_deg, -180.0, 180.0, false)?;
    for (f, p) in [
        ("checker_probability", g.checker_probability),
        ("moving_probability", g.moving_probability),
    ] {
        if !(0.0..=1.0).contains(&p) {
            return bad(f, format!("must be a probability in [0, 1], got {p}"));
        }
    }
    if g.shapes.is_empty() {
        return bad("shapes", "needs at least one shape".into());
    }
    Ok(())
}

/// Whether the generator may draw moving layers.
#[must_use]
pub fn may_move(g: &GeneratorSpec) -> bool {
    g.motion_px[1] > 0.0 && g.moving_probability > 0.0
}

/// The camera-space frame and field of view the generator places layers in.
struct View {
    position: DVec3,
    right: DVec3,
    up: DVec3,
    forward: DVec3,
    /// Sensor width and height over sensor distance: the field of view per metre of depth.
    w_over_d: f64,
    h_over_d: f64,
    /// Metres per pixel per metre of depth.
    pixel_over_d: f64,
    focus_m: f64,
    exposure_s: f64,
}

impl View {
    fn of(scene: &Scene) -> Self {
        let cam = Camera::new(&scene.camera);
        let (right, up, forward) = cam.basis();
        let c = &scene.camera;
        let d = c.framing.sensor_distance_m(&c.lens);
        View {
            position: c.frame.position_m(),
            right,
            up,
            forward,
            w_over_d: c.sensor_width_m / d,
            h_over_d: c.sensor_height_m() / d,
            pixel_over_d: c.sensor_width_m / f64::from(c.width_px) / d,
            focus_m: c.lens.focus_distance_m(),
            exposure_s: c.exposure_s(),
        }
    }
}

/// The layer depths of one item (distinct), in draw order.
fn draw_depths(g: &GeneratorSpec, seed: u64, item: u64, focus_m: f64) -> Vec<f64> {
    let mut count_rng = keyed_rng(seed, &[GENERATOR_DOMAIN, item, u64::MAX]);
    let [n0, n1] = g.layers;
    let n = n0 + below(&mut count_rng, u64::from(n1 - n0 + 1)) as u32;
    let mut depths: Vec<f64> = Vec::with_capacity(n as usize);
    for k in 0..u64::from(n) {
        // A layer's depth is its stream's first draw; redraw (same stream) on a collision, which
        // the oracle's distinct-depth rule would refuse.
        let mut rng = keyed_rng(seed, &[GENERATOR_DOMAIN, item, k, 0]);
        let [lo, hi] = g.depth_over_focus;
        let mut z = log_uniform(&mut rng, lo, hi) * focus_m;
        let mut tries = 0;
        while depths.iter().any(|&o| (o - z).abs() <= 1e-6 * z) && tries < 64 {
            z = log_uniform(&mut rng, lo, hi) * focus_m;
            tries += 1;
        }
        depths.push(z);
    }
    depths
}

fn rgb(rng: &mut camsim::sampling::rng::CamsimRng, r: [f64; 2]) -> RgbSpec {
    std::array::from_fn(|_| uniform(rng, r[0], r[1]))
}

/// Draw the generated objects of item `item` for the (validated) scene `scene`.
#[must_use]
pub fn generate(g: &GeneratorSpec, seed: u64, item: u64, scene: &Scene) -> Vec<ObjectSpec> {
    let view = View::of(scene);
    let depths = draw_depths(g, seed, item, view.focus_m);
    depths
        .iter()
        .enumerate()
        .map(|(k, &z)| {
            let mut rng = keyed_rng(seed, &[GENERATOR_DOMAIN, item, k as u64, 1]);
            layer(g, &view, z, &mut rng)
        })
        .collect()
}

fn layer(
    g: &GeneratorSpec,
    view: &View,
    z: f64,
    rng: &mut camsim::sampling::rng::CamsimRng,
) -> ObjectSpec {
    // Every draw happens whatever the branch, so the stream layout is fixed.
    let (view_w, view_h) = (z * view.w_over_d, z * view.h_over_d);
    let width = uniform(rng, g.size_over_view[0], g.size_over_view[1]) * view_w;
    let height = uniform(rng, g.size_over_view[0], g.size_over_view[1]) * view_h;
    let cx = uniform(rng, g.center_over_view[0], g.center_over_view[1]) * view_w;
    let cy = uniform(rng, g.center_over_view[0], g.center_over_view[1]) * view_h;
    let shape = g.shapes[below(rng, g.shapes.len() as u64) as usize];
    let rotation = uniform(rng, g.rotation_deg[0], g.rotation_deg[1]).to_radians();
    let checker = unit(rng) < g.checker_probability;
    let color0 = rgb(rng, g.radiance);
    let color1 = rgb(rng, g.radiance);
    let cell = uniform(
        rng,
        g.checker_cell_over_size[0],
        g.checker_cell_over_size[1],
    );
    let moving = unit(rng) < g.moving_probability && may_move(g) && (g.moving_checkers || !checker);
    let motion_px = uniform(rng, g.motion_px[0], g.motion_px[1]);
    let direction = uniform(rng, 0.0, std::f64::consts::TAU);

    let center = view.position + view.right * cx + view.up * cy + view.forward * z;
    let emission = Some(if checker {
        TextureSpec::Checkerboard {
            checkerboard: CheckerboardSpec {
                color0,
                color1,
                size_m: cell * width.min(height),
            },
        }
    } else {
        TextureSpec::Constant(color0)
    });
    let velocity_m_per_s = (moving && view.exposure_s > 0.0).then(|| {
        let speed = motion_px * view.pixel_over_d * z / view.exposure_s;
        let v = (view.right * direction.cos() + view.up * direction.sin()) * speed;
        v.to_array()
    });
    let center = center.to_array();
    let shape = match shape {
        GeneratedShape::Rectangle => {
            // u along (rotated) image right, v along image up: u × v points at the camera.
            let (s, c) = rotation.sin_cos();
            let u = (view.right * c + view.up * s) * (0.5 * width);
            let v = (view.up * c - view.right * s) * (0.5 * height);
            ObjectShapeSpec::Rectangle {
                center_m: center,
                u_m: u.to_array(),
                v_m: v.to_array(),
            }
        }
        GeneratedShape::Disk => ObjectShapeSpec::Disk {
            center_m: center,
            normal: (-view.forward).to_array(),
            radius_m: 0.5 * width,
        },
        // Keep the whole sphere in front of the lens.
        GeneratedShape::Sphere => ObjectShapeSpec::Sphere {
            center_m: center,
            radius_m: (0.5 * width).min(0.5 * z),
        },
    };
    ObjectSpec {
        shape,
        emission,
        albedo: None,
        velocity_m_per_s,
    }
}

/// One object of each shape the generator can draw (at the extremes of its rotation range), for
/// checking a spec against the oracle's exact class before building anything:
/// `(field, object)` with `field` the generator field that produced it.
#[must_use]
pub fn probes(g: &GeneratorSpec, scene: &Scene) -> Vec<(String, ObjectSpec)> {
    let view = View::of(scene);
    let z = view.focus_m * g.depth_over_focus[1];
    let mut out = Vec::new();
    for (i, &shape) in g.shapes.iter().enumerate() {
        for &rot in &g.rotation_deg {
            let mut probe = g.clone();
            probe.shapes = vec![shape];
            probe.rotation_deg = [rot, rot];
            probe.checker_probability = 0.0;
            let mut rng = keyed_rng(0, &[GENERATOR_DOMAIN]);
            let field = if shape != GeneratedShape::Rectangle || rot == 0.0 {
                format!("shapes[{i}]")
            } else {
                "rotation_deg".to_owned()
            };
            out.push((field, layer(&probe, &view, z, &mut rng)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::dataset::{DatasetSpec, Planner};
    use camsim::render::{RenderOptions, render};
    use std::path::Path;

    fn planner(generator: &str) -> Planner {
        let text = format!(
            r#"{{"format_version": 1, "seed": 3, "items": 6, "base_scene": {{"camera": {{
            "resolution_px": [16, 12], "sensor_width_mm": 24, "focal_length_mm": 50, "f_number": 2,
            "focus_distance_m": 2, "shutter": {{"open_s": 0, "close_s": 0.01}}}},
            "render": {{"spp": 1}}}}, "generator": {generator}}}"#
        );
        Planner::new(DatasetSpec::from_json_str(&text, Path::new(".")).unwrap()).unwrap()
    }

    #[test]
    fn a_moving_layer_moves_the_drawn_pixels_per_exposure() {
        let p = planner(
            r#"{"layers": [1, 1], "depth_over_focus": [0.5, 2], "size_over_view": [0.8, 0.9],
            "center_over_view": [-0.02, 0.02], "radiance": [1, 1], "checker_probability": 0,
            "motion_px": [3, 3]}"#,
        );
        for i in 0..6 {
            let item = p.plan(i).unwrap();
            let img = render(&item.scene, &RenderOptions::default());
            let k = img.index(8, 6);
            let (u, v) = (img.motion_u_px[k], img.motion_v_px[k]);
            assert!(
                ((u * u + v * v).sqrt() - 3.0).abs() < 1e-4,
                "item {i}: ({u}, {v})"
            );
            // Depth within the drawn range of the focus distance.
            let z = f64::from(img.depth_z_m[k]);
            assert!((1.0 - 1e-6..=4.0 + 1e-6).contains(&z), "item {i}: z = {z}");
        }
    }

    #[test]
    fn layers_fall_on_both_sides_of_focus_and_checkers_can_stay_still() {
        let p = planner(
            r#"{"layers": [3, 3], "depth_over_focus": [0.5, 2], "size_over_view": [0.1, 0.3],
            "radiance": [0, 1], "checker_probability": 0.5, "motion_px": [1, 2],
            "moving_checkers": false}"#,
        );
        let (mut near, mut far) = (0, 0);
        for i in 0..6 {
            for o in &p.plan(i).unwrap().scene_file.objects {
                let camsim::scene::ObjectShapeSpec::Rectangle {
                    center_m: center, ..
                } = &o.shape
                else {
                    panic!("rectangles only by default")
                };
                let r = o;
                if center[2] < 2.0 {
                    near += 1
                } else {
                    far += 1
                }
                let checker = matches!(
                    r.emission,
                    Some(camsim::scene::TextureSpec::Checkerboard { .. })
                );
                assert!(
                    !(checker && r.velocity_m_per_s.is_some()),
                    "a checker moved"
                );
            }
        }
        assert!(near > 0 && far > 0, "near {near}, far {far}");
    }
}
