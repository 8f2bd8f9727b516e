//! Camera conventions and thin-lens ray geometry (deterministic, f64).

use crate::camera::{Camera, RayD};
use crate::scene::Scene;
use glam::{DVec2, DVec3};
use serde_json::json;

fn camera_with(edit: impl FnOnce(&mut serde_json::Value)) -> Camera {
    let mut v = json!({
        "camera": {
            "resolution_px": [64, 48], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
            "f_number": 2.0, "focus_distance_m": 2.0
        }
    });
    edit(&mut v);
    let s = Scene::from_json_str(&v.to_string()).unwrap();
    Camera::new(&s.camera)
}

/// Point on a ray at camera-space depth `z`.
fn at_depth(cam: &Camera, r: &RayD, z: f64) -> DVec3 {
    let (_, _, fwd) = cam.basis();
    let o = cam.frame().position_m();
    let s = (z - (r.origin - o).dot(fwd)) / r.direction.dot(fwd);
    r.origin + r.direction * s
}

/// The convention table: (pose, world point, expected image quadrant as (right?, top?)).
#[test]
fn image_axes_follow_the_convention_table() {
    // position, look_at, up, world point, point lands on image right half?, top half?
    type Row = ([f64; 3], [f64; 3], [f64; 3], [f64; 3], bool, bool);
    let table: [Row; 6] = [
        (
            [0., 0., 0.],
            [0., 0., 1.],
            [0., 1., 0.],
            [1., 0., 5.],
            false,
            false,
        ), // +x → left (Mitsuba)
        (
            [0., 0., 0.],
            [0., 0., 1.],
            [0., 1., 0.],
            [-1., 0., 5.],
            true,
            false,
        ),
        (
            [0., 0., 0.],
            [0., 0., 1.],
            [0., 1., 0.],
            [0., 1., 5.],
            false,
            true,
        ), // +y → top
        (
            [0., 0., 0.],
            [0., 0., -1.],
            [0., 1., 0.],
            [1., 0., -5.],
            true,
            false,
        ), // looking −z: +x right
        (
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 0., 1.],
            [5., 1., 0.],
            false,
            false,
        ), // z-up, look +x: right = x × z = −y, so +y is left
        (
            [0., 0., 0.],
            [0., 0., 1.],
            [0., -1., 0.],
            [0., 1., 5.],
            false,
            false,
        ), // upside-down camera
    ];
    for (i, (pos, look, up, p, right, top)) in table.iter().enumerate() {
        let cam = camera_with(|v| {
            v["camera"]["position_m"] = json!(pos);
            v["camera"]["look_at_m"] = json!(look);
            v["camera"]["up"] = json!(up);
        });
        let film = cam
            .film_from_camera(cam.camera_from_world(DVec3::from_array(*p)))
            .unwrap();
        let (w, h) = (64.0, 48.0);
        let is_right = film.x > w / 2.0;
        let is_top = film.y < h / 2.0;
        let on_axis_x = (film.x - w / 2.0).abs() < 1e-9;
        let on_axis_y = (film.y - h / 2.0).abs() < 1e-9;
        assert!(on_axis_x || is_right == *right, "row {i}: film {film}");
        assert!(on_axis_y || is_top == *top, "row {i}: film {film}");
    }
    // Row 4 explicitly: right = forward × up = x × z = −y, so world +y is on the left.
    let cam = camera_with(|v| {
        v["camera"]["look_at_m"] = json!([1, 0, 0]);
        v["camera"]["up"] = json!([0, 0, 1]);
    });
    let (r, u, f) = cam.basis();
    assert!((r - DVec3::NEG_Y).length() < 1e-12 && (u - DVec3::Z).length() < 1e-12);
    assert!((f - DVec3::X).length() < 1e-12);
}

#[test]
fn rays_of_one_film_point_meet_on_the_focal_plane() {
    for framing in ["physical", "focal_length"] {
        let cam = camera_with(|v| {
            v["camera"]["framing"] = json!(framing);
            v["camera"]["aperture"] = json!({"shape": "polygon", "blades": 5});
        });
        let film = DVec2::new(7.3, 40.1);
        let s1 = cam.lens().focus_distance_m();
        let target = at_depth(&cam, &cam.chief_ray_f64(film), s1);
        for k in 0..50 {
            let u = DVec2::new((k as f64 * 0.618_034) % 1.0, (k as f64 * 0.414_214) % 1.0);
            let r = cam.generate_ray_f64(film, u, 0.5);
            assert!((r.direction.length() - 1.0).abs() < 1e-12);
            let p = at_depth(&cam, &r, s1);
            assert!((p - target).length() < 1e-12, "{framing}: {p} vs {target}");
            // The lens point is on the lens plane, inside the aperture radius.
            let lens = cam.camera_from_world(r.origin);
            assert!(lens.z.abs() < 1e-15);
            assert!(lens.truncate().length() <= cam.lens().aperture_radius_m() * (1.0 + 1e-12));
        }
    }
}

#[test]
fn chief_ray_is_the_pinhole_ray() {
    let cam = camera_with(|v| v["camera"]["position_m"] = json!([0.1, -0.2, 0.3]));
    for film in [
        DVec2::new(0.0, 0.0),
        DVec2::new(31.5, 12.25),
        DVec2::new(64.0, 48.0),
    ] {
        // Lens sample (0.5, 0.5) maps to the lens centre for both concentric and fan maps.
        let r = cam.generate_ray_f64(film, DVec2::splat(0.5), 0.0);
        let c = cam.chief_ray_f64(film);
        assert!((r.origin - c.origin).length() < 1e-15);
        assert!((r.direction - c.direction).length() < 1e-12);
        // Pinhole: the ray through the lens centre and the (virtual) sensor point.
        let q = cam.film_point_camera(film);
        let pinhole = cam.world_from_camera_dir(q).normalize();
        assert!((c.direction - pinhole).length() < 1e-15);
        // And projecting a point on it lands back on the film point.
        let back = cam
            .film_from_camera(cam.camera_from_world(c.origin + c.direction * 3.0))
            .unwrap();
        assert!((back - film).length() < 1e-9, "{back} vs {film}");
    }
}

#[test]
fn focal_sphere_misses_the_plane_by_the_predicted_amount() {
    let plane = camera_with(|_| {});
    let sphere = camera_with(|v| v["camera"]["focus_surface"] = json!("sphere"));
    let s1 = 2.0;
    let a = plane.lens().aperture_diameter_m();
    for film in [
        DVec2::new(32.0, 24.0),
        DVec2::new(0.0, 0.0),
        DVec2::new(60.0, 10.0),
    ] {
        let q = plane.film_point_camera(film);
        let cos = q.z / q.length();
        // Sphere: the rays meet on the chief ray at distance S1, axial depth S1·cosθ.
        let chief = sphere.chief_ray_f64(film);
        let meet = sphere.camera_from_world(chief.origin + chief.direction * s1);
        assert!((meet.z - s1 * cos).abs() < 1e-12);
        let r = sphere.generate_ray_f64(film, DVec2::new(0.9, 0.3), 0.0);
        assert!(
            (at_depth(&sphere, &r, s1 * cos) - at_depth(&sphere, &chief, s1 * cos)).length()
                < 1e-12
        );
        // On the plane z = S1 the sphere-focused rays spread by A·(1/cosθ − 1) across the
        // aperture (opposite edge points), while plane-focused rays converge.
        let left = sphere.generate_ray_f64(film, DVec2::new(0.0, 0.5), 0.0);
        let right = sphere.generate_ray_f64(film, DVec2::new(1.0 - 1e-15, 0.5), 0.0);
        let spread = (at_depth(&sphere, &left, s1) - at_depth(&sphere, &right, s1)).length();
        let predicted = a * (1.0 / cos - 1.0);
        assert!(
            (spread - predicted).abs() < 1e-9 * a + 1e-12,
            "{spread} vs {predicted}"
        );
        let pl = plane.generate_ray_f64(film, DVec2::new(0.0, 0.5), 0.0);
        let pr = plane.generate_ray_f64(film, DVec2::new(1.0 - 1e-15, 0.5), 0.0);
        assert!((at_depth(&plane, &pl, s1) - at_depth(&plane, &pr, s1)).length() < 1e-12);
        if film != DVec2::new(32.0, 24.0) {
            assert!(predicted > 1e-6, "off-axis must differ");
        }
    }
}

#[test]
fn f32_hot_path_matches_f64_rays() {
    let cam = camera_with(|v| v["camera"]["vignetting"] = json!(true));
    for (film, u) in [
        (DVec2::new(3.3, 4.4), DVec2::new(0.2, 0.7)),
        (DVec2::new(60.1, 40.9), DVec2::new(0.9, 0.1)),
    ] {
        let d = cam.generate_ray_f64(film, u, 0.0);
        let f = cam.generate_ray(film.as_vec2(), u.as_vec2(), 0.0);
        assert!((f.direction.as_dvec3() - d.direction).length() < 1e-6);
        assert!((f.origin.as_dvec3() - d.origin).length() < 1e-7);
        assert!((f64::from(f.weight) - d.weight).abs() < 1e-6);
        assert!(d.weight < 1.0 && d.weight > 0.7, "{}", d.weight);
    }
}

#[test]
fn shutter_time_comes_from_the_inverse_cdf() {
    let cam = camera_with(|v| {
        v["camera"]["shutter"] = json!({"open_s": 0.01, "close_s": 0.03});
    });
    let r = cam.generate_ray_f64(DVec2::new(1.0, 1.0), DVec2::splat(0.5), 0.25);
    assert!((r.time_s - 0.015).abs() < 1e-15);
    let no_shutter = camera_with(|_| {});
    assert_eq!(no_shutter.time_s(0.7), 0.0);
}

#[test]
fn f32_concentric_map_equals_the_sampling_module_map() {
    use crate::camera::concentric_disk_f32;
    use crate::sampling::aperture::{ApertureSampler, ConcentricDisk};
    let n = 257;
    for i in 0..n {
        for j in 0..n {
            let u = DVec2::new(i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64) * 0.999_999;
            let exact = ConcentricDisk.map(u).unwrap();
            let fast = concentric_disk_f32(u.as_vec2()).as_dvec2();
            assert!((exact - fast).length() < 1e-6, "{u}: {exact} vs {fast}");
        }
    }
}
