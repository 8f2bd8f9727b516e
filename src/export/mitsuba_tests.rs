//! The Mitsuba, pbrt and Cycles exporters: the camera mapping, shape transforms, the checkerboard
//! uv transform, and the refusals. (The stored-render checks are in `mitsuba_conventions.rs`.)

use crate::export::camera::CameraMapping;
use crate::export::mitsuba::{
    self, Format, Value, checkerboard_to_uv, disk_to_world, rectangle_to_world, sensor_to_world,
};
use crate::export::{ExportError, ExportScene, cycles, pbrt};
use crate::optics::Framing;
use glam::{DMat4, DVec3, DVec4};
use rand::{Rng, SeedableRng};

const BASE: &str = r#"{
  "camera": { "resolution_px": [320, 240], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
    "f_number": 2.0, "focus_distance_m": 0.3, "framing": "physical",
    "aperture": { "shape": "circle" },
    "position_m": [0.5, 1, -2], "look_at_m": [0, 0.2, 1], "up": [0, 1, 0] },
  "background": [0.05, 0.05, 0.05],
  "objects": [
    { "type": "sphere", "center_m": [0.3, 0.1, 4.0], "radius_m": 0.05, "emission": [20, 18, 10] },
    { "type": "rectangle", "center_m": [0, 0, 6], "u_m": [-2, 0, 0], "v_m": [0, 1.5, 0],
      "emission": { "checkerboard": { "color0": [0.1, 0.1, 0.1], "color1": [1, 1, 1], "size_m": 0.3 } } },
    { "type": "disk", "center_m": [-0.4, 0, 3], "normal": [0, 0, -1], "radius_m": 0.2, "emission": [1, 0.2, 0.2] }
  ],
  "render": { "spp": 64, "seed": 7 }
}"#;

fn scene_with(patch: impl FnOnce(&mut serde_json::Value)) -> Result<ExportScene, ExportError> {
    let mut v: serde_json::Value = serde_json::from_str(BASE).unwrap();
    patch(&mut v);
    ExportScene::from_json_str(&v.to_string())
}

fn mat(m: [[f64; 4]; 4]) -> DMat4 {
    DMat4::from_cols_array_2d(&m).transpose()
}

#[test]
fn physical_framing_exports_the_fov_of_the_image_distance() {
    let s = scene_with(|_| {}).unwrap();
    let cam = CameraMapping::new(&s.camera);
    let (f, s1, w): (f64, f64, f64) = (0.05, 0.3, 0.036);
    let v = f * s1 / (s1 - f);
    assert!((cam.fov_x_deg - (2.0 * (w / (2.0 * v)).atan()).to_degrees()).abs() < 1e-12);
    let fl = scene_with(|j| j["camera"]["framing"] = "focal_length".into()).unwrap();
    let cam_f = CameraMapping::new(&fl.camera);
    assert!((cam_f.fov_x_deg - (2.0 * (w / (2.0 * f)).atan()).to_degrees()).abs() < 1e-12);
    // At S1 = 6f the two framings differ by ~17%: the test cannot pass with the wrong one.
    assert!(cam_f.fov_x_deg / cam.fov_x_deg > 1.1);
    assert_eq!(s.camera.framing, Framing::Physical);
}

#[test]
fn sensor_block_has_radius_focus_filter_and_sampler() {
    let s = scene_with(|_| {}).unwrap();
    let root = mitsuba::scene_plugin(&s).unwrap();
    let Some(Value::Plugin(sensor)) = root.get("sensor") else {
        panic!()
    };
    assert_eq!(sensor.plugin_type, "thinlens");
    assert_eq!(
        sensor.get("aperture_radius"),
        Some(&Value::Float(0.05 / 2.0 / 2.0))
    );
    assert_eq!(sensor.get("focus_distance"), Some(&Value::Float(0.3)));
    assert_eq!(sensor.get("fov_axis"), Some(&Value::Str("x".into())));
    let Some(Value::Plugin(film)) = sensor.get("film") else {
        panic!()
    };
    assert_eq!(
        film.get("component_format"),
        Some(&Value::Str("float32".into()))
    );
    let Some(Value::Plugin(rf)) = film.get("rfilter") else {
        panic!()
    };
    assert_eq!(rf.plugin_type, "box");
    let Some(Value::Plugin(sampler)) = sensor.get("sampler") else {
        panic!()
    };
    assert_eq!(sampler.plugin_type, "independent");
    assert_eq!(sampler.get("sample_count"), Some(&Value::Integer(64)));
    assert_eq!(sampler.get("seed"), Some(&Value::Integer(7)));
    let Some(Value::Plugin(integ)) = root.get("integrator") else {
        panic!()
    };
    assert_eq!(
        (integ.plugin_type, integ.get("max_depth")),
        ("path", Some(&Value::Integer(1)))
    );
    let Some(Value::Plugin(bg)) = root.get("background") else {
        panic!()
    };
    assert_eq!(bg.plugin_type, "constant");
}

#[test]
fn sensor_to_world_is_mitsubas_look_at() {
    let s = scene_with(|_| {}).unwrap();
    let cam = CameraMapping::new(&s.camera);
    let m = mat(sensor_to_world(&cam));
    // Mitsuba's look_at: dir = normalize(target − origin), left = normalize(up × dir),
    // new_up = dir × left; columns (left, new_up, dir, origin).
    let f = &s.camera.frame;
    let (o, t, up) = (f.position_m(), f.look_at_m(), f.up_hint());
    let dir = (t - o).normalize();
    let left = up.cross(dir).normalize();
    let new_up = dir.cross(left);
    for (col, want) in [(0, left), (1, new_up), (2, dir), (3, o)] {
        assert!(
            (m.col(col).truncate() - want).length() < 1e-12,
            "column {col}"
        );
    }
    // camsim's image right is camera −X.
    assert!((m.col(0).truncate() + cam.right).length() < 1e-12);
}

#[test]
fn shape_transforms_reproduce_corners_and_normals() {
    let (c, u, v) = (
        DVec3::new(0.1, -0.2, 3.0),
        DVec3::new(-0.7, 0.1, 0.05),
        DVec3::new(0.1, 0.5, 0.0),
    );
    let m = mat(rectangle_to_world(c, u, v));
    for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let p = m * DVec4::new(a, b, 0.0, 1.0);
        assert!((p.truncate() - (c + u * a + v * b)).length() < 1e-12);
    }
    // Normals transform by the inverse transpose; +z must map to normalize(u × v).
    let n = (m.inverse().transpose() * DVec4::Z).truncate().normalize();
    assert!((n - u.cross(v).normalize()).length() < 1e-12);
    let normal = DVec3::new(0.3, -0.2, -1.0).normalize();
    let m = mat(disk_to_world(c, normal, 0.25));
    let n = (m.inverse().transpose() * DVec4::Z).truncate().normalize();
    assert!((n - normal).length() < 1e-12);
    for phi in [0.0f64, 1.0, 2.5] {
        let p = (m * DVec4::new(phi.cos(), phi.sin(), 0.0, 1.0)).truncate() - c;
        assert!((p.length() - 0.25).abs() < 1e-12 && p.dot(normal).abs() < 1e-12);
    }
}

/// Mitsuba's checkerboard rule on its rectangle's uv (see the conventions table).
fn mitsuba_is_color0(to_uv: [[f64; 4]; 4], x: f64, y: f64) -> bool {
    let (u, v) = ((x + 1.0) / 2.0, (y + 1.0) / 2.0);
    let up = to_uv[0][0] * u + to_uv[0][1] * v + to_uv[0][3];
    let vp = to_uv[1][0] * u + to_uv[1][1] * v + to_uv[1][3];
    (up - up.floor() > 0.5) == (vp - vp.floor() > 0.5)
}

fn camsim_is_color0(hu: f64, hv: f64, size: f64, x: f64, y: f64) -> bool {
    let (i, j) = (
        (x * hu / size).floor() as i64,
        (y * hv / size).floor() as i64,
    );
    (i + j).rem_euclid(2) == 0
}

fn mismatches(to_uv: [[f64; 4]; 4], hu: f64, hv: f64, size: f64) -> usize {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
    (0..20_000)
        .filter(|_| {
            let x = 2.0 * (rng.next_u64() as f64 / u64::MAX as f64) - 1.0;
            let y = 2.0 * (rng.next_u64() as f64 / u64::MAX as f64) - 1.0;
            mitsuba_is_color0(to_uv, x, y) != camsim_is_color0(hu, hv, size, x, y)
        })
        .count()
}

#[test]
fn checkerboard_uv_transform_reproduces_camsims_cells() {
    let (u, v, size) = (DVec3::new(1.1, 0.0, 0.0), DVec3::new(0.0, 0.77, 0.0), 0.23);
    assert_eq!(
        mismatches(checkerboard_to_uv(u, v, size), 1.1, 0.77, size),
        0
    );
    // Power twin: without the centring translation the layout is wrong in a large fraction.
    let mut shifted = checkerboard_to_uv(u, v, size);
    shifted[0][3] = 0.0;
    shifted[1][3] = 0.0;
    assert!(mismatches(shifted, 1.1, 0.77, size) > 2_000);
}

#[test]
fn refuses_what_mitsuba_cannot_express() {
    let poly = scene_with(|j| {
        j["camera"]["aperture"] =
            serde_json::json!({"shape": "polygon", "blades": 6, "rotation_deg": 0.0});
    })
    .unwrap();
    let err = mitsuba::export(&poly, Format::Dict, "x").unwrap_err();
    assert!(
        matches!(&err, ExportError::Unsupported { path, .. } if path == "camera.aperture.shape"),
        "{err}"
    );
    assert!(err.to_string().contains("polygonal"));
    let moving =
        scene_with(|j| j["objects"][2]["velocity_m_per_s"] = serde_json::json!([5, 0, 0])).unwrap();
    let err = mitsuba::export(&moving, Format::Xml, "x").unwrap_err();
    assert!(
        matches!(&err, ExportError::Unsupported { path, .. } if path == "objects[2].velocity_m_per_s")
    );
    let sphere = scene_with(|j| j["camera"]["focus_surface"] = "sphere".into()).unwrap();
    assert!(mitsuba::export(&sphere, Format::Dict, "x").is_err());
    let plane = scene_with(|j| {
        let objs = j["objects"].as_array_mut().unwrap();
        objs.push(serde_json::json!({"type": "plane", "point_m": [0, 0, 9], "normal": [0, 0, -1], "emission": [1, 1, 1]}));
    })
    .unwrap_err();
    assert!(
        matches!(&plane, ExportError::Unsupported { path, .. } if path == "objects[3].type"),
        "{plane}"
    );
    let squeezed = scene_with(|j| {
        j["camera"]["aperture"] = serde_json::json!({"shape": "circle", "squeeze": 1.5})
    });
    assert!(
        matches!(&squeezed, Err(ExportError::Unsupported { path, .. }) if path == "camera.aperture.squeeze")
    );
    // Unknown types are the scene module's error, with its JSON path.
    let unknown = scene_with(|j| j["objects"][0]["type"] = "cone".into()).unwrap_err();
    assert!(unknown.to_string().starts_with("objects[0]"), "{unknown}");
    let neg = scene_with(|j| j["objects"][0]["radius_m"] = (-1.0).into()).unwrap_err();
    assert!(neg.to_string().starts_with("objects[0].radius_m"));
    let near = scene_with(|j| j["camera"]["focus_distance_m"] = 0.01.into()).unwrap_err();
    assert!(near.to_string().starts_with("camera.focus_distance_m"));
}

#[test]
fn every_exporter_refuses_the_apertures_its_target_cannot_express() {
    type Export = fn(&ExportScene) -> Result<(), ExportError>;
    let exporters: [(&str, Export); 3] = [
        ("mitsuba", |s| {
            mitsuba::export(s, Format::Dict, "x").map(drop)
        }),
        ("pbrt", |s| pbrt::export(s, "x").map(drop)),
        ("cycles", |s| cycles::camera(&s.camera).map(drop)),
    ];
    let rounded = serde_json::json!({"shape": "rounded", "blades": 7, "roundness": 0.5});
    let convex = serde_json::json!({"shape": "convex", "vertices": [[1, 0], [0, 1], [-1, -0.5]]});
    let hexagon = serde_json::json!({"shape": "polygon", "blades": 6, "squeeze": 1.5});
    for (name, export) in exporters {
        for aperture in [&rounded, &convex] {
            let s = scene_with(|j| j["camera"]["aperture"] = aperture.clone()).unwrap();
            let err = export(&s).unwrap_err();
            assert!(
                matches!(&err, ExportError::Unsupported { path, .. } if path == "camera.aperture.shape"),
                "{name}: {err}"
            );
        }
        // A squeezed hexagon: Cycles' blades and ratio express it; the circular lenses do not.
        let s = scene_with(|j| j["camera"]["aperture"] = hexagon.clone()).unwrap();
        assert_eq!(export(&s).is_ok(), name == "cycles", "{name}");
        let circle = scene_with(|_| {}).unwrap();
        assert!(export(&circle).is_ok(), "{name}");
        // No target's thin lens focuses on camsim's focal sphere.
        let sphere = scene_with(|j| j["camera"]["focus_surface"] = "sphere".into()).unwrap();
        let err = export(&sphere).unwrap_err();
        assert!(
            matches!(&err, ExportError::Unsupported { path, .. } if path == "camera.focus_surface"),
            "{name}: {err}"
        );
    }
    // What no exporter writes is refused when the scene is read, at its JSON path.
    for (patch, at) in [
        (
            &(|j: &mut serde_json::Value| j["camera"]["vignetting"] = true.into())
                as &dyn Fn(&mut serde_json::Value),
            "camera.vignetting",
        ),
        (
            &|j| j["objects"][0]["albedo"] = serde_json::json!([0.5, 0.5, 0.5]),
            "objects[0].albedo",
        ),
        (
            &|j| {
                j["lights"] = serde_json::json!([
                    {"type": "point", "position_m": [0, 1, 0], "intensity": [1, 1, 1]}
                ])
            },
            "lights",
        ),
    ] {
        let err = scene_with(patch).unwrap_err();
        assert!(
            matches!(&err, ExportError::Unsupported { path, .. } if path == at),
            "{at}: {err}"
        );
    }
}

#[test]
fn dict_and_xml_carry_the_same_numbers() {
    let s = scene_with(|_| {}).unwrap();
    let dict = mitsuba::export(&s, Format::Dict, "scene.json").unwrap();
    let xml = mitsuba::export(&s, Format::Xml, "scene.json").unwrap();
    let fov = format!("{:?}", CameraMapping::new(&s.camera).fov_x_deg);
    for text in [&dict, &xml] {
        for needle in [
            "thinlens",
            "hdrfilm",
            "float32",
            "box",
            "independent",
            "checkerboard",
            "rectangle",
            "disk",
            "sphere",
            "constant",
            "0.0125",
            &fov,
        ] {
            assert!(text.contains(needle), "missing {needle}");
        }
    }
    assert!(dict.contains("def scene_dict():") && dict.contains("EXPORTER_VERSION"));
    for tag in [
        "sensor",
        "film",
        "shape",
        "emitter",
        "texture",
        "transform",
        "scene",
    ] {
        let open =
            xml.matches(&format!("<{tag} ")).count() + xml.matches(&format!("<{tag}>")).count();
        assert_eq!(
            open,
            xml.matches(&format!("</{tag}>")).count(),
            "unbalanced <{tag}>"
        );
    }
}

#[test]
fn pbrt_camera_uses_the_shorter_axis_fov_and_mirrors() {
    let s = scene_with(|_| {}).unwrap();
    let cam = CameraMapping::new(&s.camera);
    let text = pbrt::export(&s, "x").unwrap();
    assert!(text.contains("Scale -1 1 1"));
    // 320×240: the shorter axis is y.
    assert!(text.contains(&format!("\"float fov\" [ {:?} ]", cam.fov_y_deg)));
    assert!(text.contains("\"float lensradius\" [ 0.0125 ]"));
    assert!(text.contains("\"float focaldistance\" [ 0.3 ]"));
    assert!(
        text.contains("\"float screenwindow\" [ -1.3333333333333333 1.3333333333333333 -1.0 1.0 ]")
    );
    // The 4 × 1.5 m board in 0.3 m cells: 14 × 10 clipped cells, one quad each.
    assert_eq!(text.matches("trianglemesh").count(), 14 * 10);
    let poly = scene_with(|j| {
        j["camera"]["aperture"] = serde_json::json!({"shape": "polygon", "blades": 5})
    })
    .unwrap();
    assert!(pbrt::export(&poly, "x").is_err());
}

/// The lit bench scene through `from_lit_scene`, with `patch` applied to its JSON.
fn lit_with(patch: impl FnOnce(&mut serde_json::Value)) -> Result<mitsuba::Plugin, ExportError> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/bench/lambert_spheres.json"
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    patch(&mut v);
    let scene = crate::Scene::from_json_str(&v.to_string()).unwrap();
    mitsuba::scene_plugin(&ExportScene::from_lit_scene(&scene)?)
}

fn plugin<'a>(root: &'a mitsuba::Plugin, name: &str) -> &'a mitsuba::Plugin {
    match root.get(name) {
        Some(Value::Plugin(p)) => p,
        other => panic!("{name}: {other:?}"),
    }
}

#[test]
fn lit_scenes_export_lights_diffuse_surfaces_and_the_direct_integrator() {
    let root = lit_with(|_| {}).unwrap();
    let integrator = plugin(&root, "integrator");
    assert_eq!(integrator.plugin_type, "direct");
    assert_eq!(integrator.get("emitter_samples"), Some(&Value::Integer(1)));
    assert_eq!(integrator.get("bsdf_samples"), Some(&Value::Integer(0)));
    // The floor: a checkerboard reflectance, no emitter; a sphere: an RGB reflectance.
    let floor = plugin(&root, "object_0");
    assert!(floor.get("emitter").is_none());
    let Value::Plugin(tex) = plugin(floor, "bsdf").get("reflectance").unwrap() else {
        panic!("the floor's reflectance is a texture")
    };
    assert_eq!(tex.plugin_type, "checkerboard");
    let sphere_bsdf = plugin(plugin(&root, "object_1"), "bsdf");
    assert_eq!(
        sphere_bsdf.get("reflectance"),
        Some(&Value::Rgb([0.8, 0.3, 0.2]))
    );
    let point = plugin(&root, "light_0");
    assert_eq!((point.category, point.plugin_type), ("emitter", "point"));
    assert_eq!(point.get("position"), Some(&Value::Point([1.5, 2.0, 1.0])));
    assert_eq!(point.get("intensity"), Some(&Value::Rgb([6.0, 6.0, 5.0])));
    // The rectangle light: a black one-sided rectangle facing −y (u × v), radiance 4.
    let rect = plugin(&root, "light_1");
    assert_eq!(rect.plugin_type, "rectangle");
    let Some(Value::Transform(m)) = rect.get("to_world") else {
        panic!()
    };
    let n = mat(*m).transform_vector3(DVec3::Z);
    assert!((n.normalize() - DVec3::NEG_Y).length() < 1e-12, "{n}");
    let area = plugin(rect, "emitter");
    assert_eq!(area.get("radiance"), Some(&Value::Rgb([4.0; 3])));
    // The emission-only reader still refuses the same scene at its first light.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/bench/lambert_spheres.json"
    );
    let scene = crate::Scene::load(std::path::Path::new(path)).unwrap();
    let err = ExportScene::from_scene(&scene).unwrap_err();
    assert!(matches!(&err, ExportError::Unsupported { path, .. } if path == "lights"));
    // pbrt's exporter refuses a lit view itself, not only through the CLI's emission-only read.
    let lit = ExportScene::from_lit_scene(&scene).unwrap();
    let err = crate::export::pbrt::export(&lit, "x").unwrap_err();
    assert!(matches!(&err, ExportError::Unsupported { path, .. } if path == "lights"));
}

#[test]
fn lit_scenes_refuse_what_mitsuba_would_light_differently() {
    let directional = serde_json::json!(
        {"type": "directional", "direction": [0, -1, 0], "irradiance": [1, 1, 1]});
    type Patch<'a> = &'a dyn Fn(&mut serde_json::Value);
    let cases: [(Patch, &str); 4] = [
        (
            &|j| j["background"] = serde_json::json!([0.1, 0.1, 0.1]),
            "background",
        ),
        (
            &|j| j["objects"][2]["emission"] = serde_json::json!([1, 1, 1]),
            "objects[2].emission",
        ),
        (&|j| j["lights"][0] = directional.clone(), "lights[0]"),
        (
            &|j| j["objects"][1]["albedo"] = serde_json::json!({"checkerboard": {"color0": [1, 1, 1], "color1": [0, 0, 0], "size_m": 0.1}}),
            "objects[1].albedo",
        ),
    ];
    for (patch, at) in cases {
        let err = lit_with(patch).unwrap_err();
        assert!(
            matches!(&err, ExportError::Unsupported { path, .. } if path == at),
            "{at}: {err}"
        );
    }
}

fn lens_scene_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/lens_dgauss.json")
}

/// (From `tests/lens_scene.rs`: `pbrt::realistic_camera` is crate-internal.)
#[test]
fn pbrt_gets_a_realistic_camera_and_mitsuba_and_cycles_refuse() {
    let scene = crate::scene::Scene::load(&lens_scene_path()).unwrap();
    let real = scene.camera.lens_system.as_ref().unwrap();
    let p = pbrt::realistic_camera(real, 3.0);
    // pbrt measures focus from the film: s + (z_H' − z_H) + s', s' = f·s/(s − f), in metres.
    let c = real.system().cardinal_points();
    let (f, s) = (c.efl_mm * 1e-3, 3.0);
    let expected = s + (c.rear_principal_z_mm - c.front_principal_z_mm) * 1e-3 + f * s / (s - f);
    assert!(
        (p.focus_distance_m - expected).abs() < 1e-12,
        "{} vs {expected}",
        p.focus_distance_m
    );
    // f/2.8 of a 50.36 mm lens: stop = 17.1 mm · (D/D_open) with D = f/2.8.
    let open = c.entrance_pupil_diameter_mm; // already stopped down in the scene
    assert!((open - 50.36 / 2.8).abs() < 1e-9, "{open}");
    let ex = ExportScene::from_scene(&scene).unwrap();
    let text = pbrt::export(&ex, "lens_dgauss.json").unwrap();
    assert!(
        text.contains("Camera \"realistic\" \"string lensfile\""),
        "{text}"
    );
    assert!(text.contains("dgauss.50mm.dat"), "{text}");
    assert!(
        text.contains(&format!(
            "\"float focusdistance\" [ {:?} ]",
            p.focus_distance_m
        )),
        "{text}"
    );
    let diag = 36.0f64.hypot(24.0);
    assert!(
        text.contains(&format!("\"float diagonal\" [ {diag:?} ]")),
        "{text}"
    );
    let e = mitsuba::export(&ex, Format::Xml, "x").unwrap_err();
    assert!(e.to_string().starts_with("camera.lens_system:"), "{e}");
    let e = cycles::export_json(&scene, "x").unwrap_err();
    assert!(e.to_string().starts_with("camera.lens_system:"), "{e}");
}
