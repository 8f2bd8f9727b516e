//! `camsim export cycles`: the numbers of the Blender description (its mapping is verified by
//! rendering in `crates/camsim-lab/tests/cycles_references.rs`; these tests pin the arithmetic
//! and the refusals).

use crate::export::ExportError;
use crate::export::cycles::{
    self, BlenderScene, DISK_RADIAL_ERROR, DISK_SEGMENTS, EmissionOut, GeometryOut, blender_scene,
    cycles_blade_rotation_rad, disk_polygon_radius, to_blender,
};
use crate::scene::Scene;
use glam::{DMat4, DVec3};
use std::f64::consts::{PI, TAU};

fn scene(patch: impl Fn(&mut serde_json::Value)) -> Scene {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/cycles_mixed.json"
    ))
    .unwrap();
    let mut j: serde_json::Value = serde_json::from_str(&text).unwrap();
    patch(&mut j);
    Scene::from_json_str(&j.to_string()).unwrap()
}

fn export(patch: impl Fn(&mut serde_json::Value)) -> Result<BlenderScene, ExportError> {
    blender_scene(&scene(patch), "test.json")
}

fn refused_at(patch: impl Fn(&mut serde_json::Value), path: &str) {
    match export(patch) {
        Err(ExportError::Unsupported { path: p, .. }) => assert_eq!(p, path),
        other => panic!("expected a refusal at {path}, got {other:?}"),
    }
}

#[test]
fn camera_matrix_is_a_rotation_looking_down_minus_z() {
    let s = scene(|_| {});
    let b = blender_scene(&s, "x").unwrap();
    let m = DMat4::from_cols_array_2d(&b.camera.matrix_world).transpose();
    assert!((m.determinant() - 1.0).abs() < 1e-12, "no mirror");
    let f = &s.camera.frame;
    let fwd = (f.look_at_m() - f.position_m()).normalize();
    assert!((-m.col(2).truncate() - to_blender(fwd)).length() < 1e-12);
    let right = fwd.cross(f.up_hint()).normalize();
    assert!((m.col(0).truncate() - to_blender(right)).length() < 1e-12);
    assert!((m.col(3).truncate() - to_blender(f.position_m())).length() < 1e-15);
    assert!(
        (DMat4::from_cols_array_2d(&[
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0]
        ])
        .determinant()
            - 1.0)
            .abs()
            < 1e-15,
        "(x, y, z) ↦ (x, −z, y) is proper"
    );
}

#[test]
fn lens_is_the_framing_distance_and_the_radius_is_half_the_aperture() {
    for framing in ["physical", "focal_length"] {
        let s = scene(|j| j["camera"]["framing"] = framing.into());
        let c = blender_scene(&s, "x").unwrap().camera;
        let d = s.camera.framing.sensor_distance_m(&s.camera.lens);
        assert!((c.lens_mm - d * 1e3).abs() < 1e-9);
        // Cycles: radius = lens·1e-3/(2·fstop).
        let radius = c.lens_mm * 1e-3 / (2.0 * c.aperture_fstop);
        assert!((radius - s.camera.lens.aperture_radius_m()).abs() < 1e-15);
        assert_eq!(c.sensor_fit, "HORIZONTAL");
        assert!((c.sensor_width_mm - 4.0).abs() < 1e-12);
        assert!((c.focus_distance_m - 1.0).abs() < 1e-15);
    }
}

#[test]
fn blade_rotation_puts_cycles_vertices_on_camsim_vertices() {
    for n in [3u32, 5, 6, 9] {
        for rot_deg in [0.0f64, 7.5, 20.0, -33.0, 400.0] {
            let beta = cycles_blade_rotation_rad(rot_deg.to_radians(), n);
            let step = TAU / f64::from(n);
            assert!((0.0..step).contains(&beta));
            // Cycles' polygon: triangles centred on beta + k·step, vertices at beta ± π/n.
            let cycles_vertex = beta + PI / f64::from(n);
            let k = ((cycles_vertex - rot_deg.to_radians()) / step).round();
            assert!(
                (cycles_vertex - rot_deg.to_radians() - k * step).abs() < 1e-12,
                "n={n} rot={rot_deg}"
            );
        }
    }
    let b = export(|_| {}).unwrap();
    assert_eq!(b.camera.aperture_blades, 7);
    assert!((b.camera.aperture_ratio - 1.0).abs() < 1e-15);
    let squeezed = export(|j| {
        j["camera"]["aperture"] = serde_json::json!({"shape": "circle", "squeeze": 1.8})
    })
    .unwrap();
    assert_eq!(
        (
            squeezed.camera.aperture_blades,
            squeezed.camera.aperture_ratio
        ),
        (0, 1.8)
    );
}

#[test]
fn disk_polygon_keeps_the_area_and_stays_within_the_stated_error() {
    let n = DISK_SEGMENTS;
    let rho = disk_polygon_radius(n);
    let area = 0.5 * f64::from(n) * rho * rho * (TAU / f64::from(n)).sin();
    assert!((area - PI).abs() < 1e-12);
    let err = (rho - 1.0).max(1.0 - rho * (PI / f64::from(n)).cos());
    assert!(
        err <= DISK_RADIAL_ERROR && err > 0.5 * DISK_RADIAL_ERROR,
        "{err}"
    );
}

#[test]
fn objects_keep_their_geometry_emission_and_motion() {
    let s = scene(|_| {});
    let b = blender_scene(&s, "x").unwrap();
    assert_eq!(b.objects.len(), 5);
    assert_eq!(b.world_rgb, [0.03, 0.05, 0.08]);
    let m = b.motion.as_ref().expect("a moving sphere and a shutter");
    assert_eq!(
        (m.position, m.shutter_frames, m.frame_start),
        ("START", 1.0, 1)
    );
    // The frame is widened so that camsim's [−0.01, 0.01] s is cells 4…250 of Cycles' table.
    let (t0, t1) = (-0.01 - 0.02 * 4.0 / 247.0, 0.02 * 256.0 / 247.0);
    assert!((m.time_start_s - t0).abs() < 1e-15 && (m.seconds_per_frame - t1).abs() < 1e-15);
    assert_eq!(
        m.shutter_table.drawn_curve_points,
        vec![[0.0, 0.0], [0.2, 1.0], [0.6, 1.0], [1.0, 0.0]]
    );
    assert_eq!(m.curve_points.len(), 256);
    assert!(m.shutter_table.realised.max_cdf_error < 1e-3);
    assert!(m.rolling.is_none());
    // The moving sphere: location at open and close, Blender axes.
    let o = &b.objects[1];
    assert!(matches!(o.geometry, GeometryOut::Sphere { radius_m } if radius_m == 0.004));
    let c = DVec3::new(-0.02, -0.01, 0.8);
    let v = DVec3::new(0.6, 0.2, 0.3);
    assert_eq!(o.location_m, to_blender(c + v * t0).to_array());
    assert_eq!(
        o.location_end_m,
        Some(to_blender(c + v * (t0 + t1)).to_array())
    );
    // Static objects have no end location.
    assert!(b.objects[0].location_end_m.is_none());
    // The tilted rectangle: vertices about its centre wind so the normal is u × v.
    let GeometryOut::Mesh { vertices_m, faces } = &b.objects[4].geometry else {
        panic!()
    };
    assert_eq!(faces, &vec![vec![0, 1, 2, 3]]);
    let p: Vec<DVec3> = vertices_m.iter().map(|a| DVec3::from_array(*a)).collect();
    let n = (p[1] - p[0]).cross(p[2] - p[1]).normalize();
    let (u, v) = (DVec3::new(-0.06, 0.01, 0.02), DVec3::new(0.0, 0.045, 0.0));
    assert!((n - to_blender(u.cross(v).normalize())).length() < 1e-12);
    // Checkerboard axes: the rectangle's unit u and v; the sphere's world x and z.
    let EmissionOut::Checkerboard {
        s_axis,
        t_axis,
        size_m,
        ..
    } = &b.objects[4].emission
    else {
        panic!()
    };
    assert_eq!(*size_m, 0.015);
    assert!((DVec3::from_array(*s_axis) - to_blender(u.normalize())).length() < 1e-15);
    assert!((DVec3::from_array(*t_axis) - to_blender(v.normalize())).length() < 1e-15);
    let EmissionOut::Checkerboard { s_axis, t_axis, .. } = &b.objects[0].emission else {
        panic!()
    };
    assert_eq!((*s_axis, *t_axis), ([1.0, -0.0, 0.0], [0.0, -1.0, 0.0]));
    // The tilted disk: an orthonormal basis of its plane.
    let GeometryOut::Disk {
        b1, b2, segments, ..
    } = &b.objects[2].geometry
    else {
        panic!()
    };
    let (b1, b2) = (DVec3::from_array(*b1), DVec3::from_array(*b2));
    let nb = to_blender(DVec3::new(0.3, -0.2, -1.0).normalize());
    assert_eq!(*segments, DISK_SEGMENTS);
    assert!(b1.dot(b2).abs() < 1e-15 && b1.dot(nb).abs() < 1e-15);
    assert!(
        (b1.cross(b2) - nb).length() < 1e-12,
        "b1 × b2 = n: the polygon faces n"
    );
    assert_eq!(b.render.samples, 4096);
    assert_eq!(
        (b.render.pixel_filter_type, b.render.filter_width_px),
        ("BOX", 1.0)
    );
}

#[test]
fn shutter_curves_become_piecewise_linear_points() {
    let pts = |curve: serde_json::Value| {
        export(move |j| j["camera"]["shutter"]["curve"] = curve.clone())
            .unwrap()
            .motion
            .unwrap()
            .shutter_table
            .drawn_curve_points
    };
    assert_eq!(
        pts(serde_json::json!({"type": "box"})),
        vec![[0.0, 1.0], [1.0, 1.0]]
    );
    assert_eq!(
        pts(serde_json::json!({"type": "triangle", "peak": 0.3})),
        vec![[0.0, 0.0], [0.3, 1.0], [1.0, 0.0]]
    );
    assert_eq!(
        pts(serde_json::json!({"type": "triangle", "peak": 0.0})),
        vec![[0.0, 1.0], [1.0, 0.0]]
    );
    assert_eq!(
        pts(serde_json::json!({"type": "trapezoid", "rise": 0.0, "fall": 0.5})),
        vec![[0.0, 1.0], [0.5, 1.0], [1.0, 0.0]]
    );
    assert_eq!(
        pts(serde_json::json!({"type": "tabulated", "values": [0.0, 2.0, 4.0, 1.0]})),
        vec![[0.0, 0.0], [1.0 / 3.0, 0.5], [2.0 / 3.0, 1.0], [1.0, 0.25]]
    );
}

#[test]
fn a_curve_the_shutter_table_cannot_resolve_is_refused() {
    // All of the shutter's mass within 2/1000 of it: finer than the table's cells.
    let mut values = vec![0.0; 1001];
    values[500] = 1.0;
    let err = export(|j| {
        j["camera"]["shutter"]["curve"] = serde_json::json!({"type": "tabulated", "values": values})
    })
    .unwrap_err();
    match err {
        ExportError::Unsupported { path, what } => {
            assert_eq!(path, "camera.shutter.curve");
            assert!(what.contains("256-entry shutter table"), "{what}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn a_static_scene_or_no_shutter_has_no_motion_blur() {
    assert!(
        export(|j| j["objects"][1]["velocity_m_per_s"] = serde_json::json!([0, 0, 0]))
            .unwrap()
            .motion
            .is_none()
    );
    let no_shutter = export(|j| {
        j["camera"].as_object_mut().unwrap().remove("shutter");
    })
    .unwrap();
    assert!(no_shutter.motion.is_none());
    // Without a shutter, t = 0: objects sit at their centres.
    assert_eq!(
        no_shutter.objects[1].location_m,
        to_blender(DVec3::new(-0.02, -0.01, 0.8)).to_array()
    );
}

#[test]
fn what_cycles_cannot_express_is_refused_with_its_path() {
    refused_at(
        |j| j["camera"]["focus_surface"] = "sphere".into(),
        "camera.focus_surface",
    );
    refused_at(
        |j| j["camera"]["vignetting"] = true.into(),
        "camera.vignetting",
    );
    refused_at(
        |j| j["objects"][0] = serde_json::json!({"type": "box", "center_m": [0, 0, 2], "half_extents_m": [0.1, 0.1, 0.1]}),
        "objects[0].type",
    );
    refused_at(
        |j| {
            j["objects"][2] =
                serde_json::json!({"type": "plane", "point_m": [0, 0, 3], "normal": [0, 0, -1]})
        },
        "objects[2].type",
    );
    refused_at(
        |j| j["objects"][3]["albedo"] = serde_json::json!([0.5, 0.5, 0.5]),
        "objects[3].albedo",
    );
    refused_at(
        |j| {
            j["lights"] = serde_json::json!([{"type": "point", "position_m": [0, 1, 0], "intensity": [1, 1, 1]}])
        },
        "lights",
    );
    for aperture in [
        serde_json::json!({"shape": "rounded", "blades": 7, "roundness": 0.5}),
        serde_json::json!({"shape": "convex", "vertices": [[1, 0], [0, 1], [-1, -0.5]]}),
    ] {
        refused_at(
            move |j| j["camera"]["aperture"] = aperture.clone(),
            "camera.aperture.shape",
        );
    }
    refused_at(
        |j| j["camera"]["aperture"] = serde_json::json!({"shape": "polygon", "blades": 17}),
        "camera.aperture.blades",
    );
    // A sphere around the camera (Cycles' points are seen from outside only).
    refused_at(
        |j| {
            j["objects"][0]["center_m"] = serde_json::json!([0.0, 0.0, 0.0]);
            j["objects"][0]["radius_m"] = 0.5.into();
        },
        "objects[0].radius_m",
    );
}

#[test]
fn the_bpy_script_embeds_the_description_and_the_builder() {
    let s = scene(|_| {});
    let py = cycles::export_bpy(&s, "it's.json").unwrap();
    assert!(py.contains("def build(d):") && py.trim_end().ends_with("build(SCENE)"));
    let json = py
        .split("r'''")
        .nth(1)
        .unwrap()
        .split("'''")
        .next()
        .unwrap();
    let parsed: serde_json::Value = serde_json::from_str(json).unwrap();
    assert_eq!(parsed["source"], "it's.json");
    assert_eq!(parsed["blender_version"], "5.0.1");
    let j: serde_json::Value =
        serde_json::from_str(&cycles::export_json(&s, "x").unwrap()).unwrap();
    assert_eq!(j["camera"]["aperture_blades"], 7);
    // The builder sets the 5.0 location of the shutter position (not scene.cycles).
    assert!(cycles::BUILDER_PY.contains("r.motion_blur_position = m[\"position\"]"));
}

#[test]
fn a_sensor_below_blenders_1_mm_minimum_is_scaled_with_the_lens() {
    let s = scene(|j| j["camera"]["sensor_width_mm"] = 0.25.into());
    let c = blender_scene(&s, "x").unwrap().camera;
    assert!((c.sensor_width_mm - 1.0).abs() < 1e-12);
    let d = s.camera.framing.sensor_distance_m(&s.camera.lens);
    // Same angle of view, same lens radius.
    assert!((c.sensor_width_mm / c.lens_mm - 0.25e-3 / d).abs() < 1e-12);
    let radius = c.lens_mm * 1e-3 / (2.0 * c.aperture_fstop);
    assert!((radius - s.camera.lens.aperture_radius_m()).abs() < 1e-15);
}
