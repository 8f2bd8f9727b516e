//! Reproducibility across thread counts, EXR round trip, atomic writes, PNG and sidecar.

use camsim::image::{Image, SamplerKind};
use camsim::io::{
    CHANNEL_CONVENTIONS, ExrHeader, IoError, Sidecar, read_exr, write_atomic, write_exr,
    write_exr_channels, write_heat_png, write_png_preview, write_sidecar,
};
use camsim::render::{RenderOptions, render};
use camsim::scene::{Scene, SceneFile};
use serde_json::json;
use std::io::Write;

/// A small scene exercising every path: defocus, polygon aperture, motion, SDF, lights.
fn busy_scene_json() -> String {
    json!({
        "camera": {
            "resolution_px": [37, 23], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
            "f_number": 2.0, "focus_distance_m": 3.0,
            "aperture": {"shape": "polygon", "blades": 6, "rotation_deg": 10.0},
            "shutter": {"open_s": 0.0, "close_s": 0.02}, "vignetting": true
        },
        "background": [0.05, 0.05, 0.05],
        "objects": [
            {"type": "rectangle", "center_m": [0, 0, 6], "u_m": [-3, 0, 0], "v_m": [0, 2, 0],
             "emission": {"checkerboard": {"color0": [0.1, 0.1, 0.1], "color1": [1, 1, 1], "size_m": 0.3}}},
            {"type": "sphere", "center_m": [0.3, 0.1, 2.0], "radius_m": 0.1, "emission": [5, 4, 3],
             "velocity_m_per_s": [5, 0, 0]},
            {"type": "sdf", "albedo": [0.8, 0.7, 0.6], "sdf": {"type": "smooth_union", "blend_m": 0.05,
              "children": [{"type": "sphere", "center_m": [-0.4, 0, 3.5], "radius_m": 0.2},
                           {"type": "box", "center_m": [-0.4, -0.25, 3.5], "half_extents_m": [0.3, 0.05, 0.3]}]}},
            {"type": "plane", "point_m": [0, -0.5, 0], "normal": [0, 1, 0], "albedo": [0.5, 0.5, 0.5]},
            {"type": "box", "center_m": [0.6, -0.4, 4.0], "half_extents_m": [0.1, 0.1, 0.1], "albedo": [0.2, 0.8, 0.2]}
        ],
        "lights": [
            {"type": "point", "position_m": [1, 2, 1], "intensity": [5, 5, 5]},
            {"type": "directional", "direction": [0, -1, 0.2], "irradiance": [0.5, 0.5, 0.5]},
            {"type": "rectangle", "center_m": [0, 1.5, 3], "u_m": [0.3, 0, 0], "v_m": [0, 0, 0.3], "radiance": [3, 3, 3]}
        ],
        "render": {"spp": 9, "seed": 7}
    })
    .to_string()
}

fn same_pixels(a: &Image, b: &Image) -> bool {
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let flat = |v: &[[f32; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    flat(&a.rgb) == flat(&b.rgb)
        && flat(&a.variance_of_mean) == flat(&b.variance_of_mean)
        && bits(&a.depth_z_m) == bits(&b.depth_z_m)
        && bits(&a.distance_m) == bits(&b.distance_m)
        && bits(&a.motion_u_px) == bits(&b.motion_u_px)
        && bits(&a.motion_v_px) == bits(&b.motion_v_px)
        && bits(&a.coc_px) == bits(&b.coc_px)
}

#[test]
fn output_is_bitwise_identical_across_1_2_4_threads() {
    let scene = Scene::from_json_str(&busy_scene_json()).unwrap();
    for sampler in [
        SamplerKind::Independent,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ] {
        let run = |threads| {
            render(
                &scene,
                &RenderOptions {
                    threads: Some(threads),
                    sampler: Some(sampler),
                    ..Default::default()
                },
            )
        };
        let one = run(1);
        assert!(one.rgb.iter().flatten().all(|c| c.is_finite()));
        assert!(
            one.rgb.iter().flatten().any(|&c| c > 0.2),
            "scene is not black"
        );
        for t in [2, 4] {
            assert!(
                same_pixels(&one, &run(t)),
                "{sampler:?}: {t} threads differ"
            );
        }
        // Power twin: a different seed must change the image (the comparison can fail).
        let other = render(
            &scene,
            &RenderOptions {
                seed: Some(8),
                sampler: Some(sampler),
                ..Default::default()
            },
        );
        assert!(!same_pixels(&one, &other));
    }
}

#[test]
fn exr_round_trips_every_channel_and_attribute() {
    let scene = Scene::from_json_str(&busy_scene_json()).unwrap();
    let img = render(&scene, &RenderOptions::default());
    let dir = tempdir("exr");
    let path = dir.join("out.exr");
    write_exr(&path, &img).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!((back.width, back.height), (37, 23));
    let plane = |f: &dyn Fn(usize) -> f32| (0..img.rgb.len()).map(f).collect::<Vec<f32>>();
    let expect: Vec<(&str, Vec<f32>)> = vec![
        ("R", plane(&|i| img.rgb[i][0])),
        ("G", plane(&|i| img.rgb[i][1])),
        ("B", plane(&|i| img.rgb[i][2])),
        ("R.var", plane(&|i| img.variance_of_mean[i][0])),
        ("G.var", plane(&|i| img.variance_of_mean[i][1])),
        ("B.var", plane(&|i| img.variance_of_mean[i][2])),
        ("Z", img.depth_z_m.clone()),
        ("distance.T", img.distance_m.clone()),
        ("forward.u", img.motion_u_px.clone()),
        ("forward.v", img.motion_v_px.clone()),
        ("coc.px", img.coc_px.clone()),
    ];
    assert_eq!(back.channels.len(), expect.len());
    for (name, want) in &expect {
        let got = back.channel(name).unwrap();
        let eq = got
            .iter()
            .zip(want)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(eq, "channel {name} changed");
    }
    // The aux channels carry information: some motion, both CoC signs.
    assert!(
        img.motion_u_px.iter().any(|&u| u.abs() > 1.0),
        "the sphere moves"
    );
    assert!(img.coc_px.iter().any(|&c| c > 0.0) && img.coc_px.iter().any(|&c| c < 0.0));
    assert_eq!(back.focus, Some(3.0));
    assert_eq!(back.aperture, Some(2.0));
    assert_eq!(back.exp_time_s, Some(0.02));
    assert!(back.software.as_deref().unwrap().starts_with("camsim "));
    for (ch, conv) in CHANNEL_CONVENTIONS {
        assert_eq!(back.text_attributes[&format!("camsim/{ch}")], conv);
    }
    assert_eq!(back.text_attributes["camsim/spp"], "9");
    assert_eq!(back.text_attributes["camsim/seed"], "7");
    assert_eq!(back.text_attributes["camsim/sampler"], "independent");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn png_preview_and_sidecar_are_written() {
    let text = busy_scene_json();
    let file = SceneFile::from_json_str(&text).unwrap();
    let img = render(&file.validate().unwrap(), &RenderOptions::default());
    let dir = tempdir("png");
    write_png_preview(&dir.join("a.png"), &img).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("a.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (37, 23));
    let sc = Sidecar::new(&file, &img);
    write_sidecar(&dir.join("a.json"), &sc).unwrap();
    let back: Sidecar =
        serde_json::from_str(&std::fs::read_to_string(dir.join("a.json")).unwrap()).unwrap();
    assert_eq!(back, sc);
    assert_eq!(back.scene_sha256.len(), 64);
    // Reformatting the scene file does not change its hash.
    let pretty = SceneFile::from_json_str(&file.to_json_string()).unwrap();
    assert_eq!(camsim::io::scene_sha256(&pretty), back.scene_sha256);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn failed_writes_leave_no_file_under_the_final_name() {
    let dir = tempdir("atomic");
    let path = dir.join("out.exr");
    let failing = |w: &mut std::io::BufWriter<std::fs::File>| -> Result<(), IoError> {
        w.write_all(&[0u8; 100_000]).unwrap();
        Err(IoError::Format {
            path: "out.exr".into(),
            message: "render interrupted".into(),
        })
    };
    assert!(write_atomic(&path, failing).is_err());
    assert!(!path.exists(), "no truncated file under the final name");
    // An existing file survives a failed overwrite untouched.
    std::fs::write(&path, b"previous").unwrap();
    assert!(write_atomic(&path, failing).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), b"previous");
    // And no temp files are left behind.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    // A successful write replaces it.
    write_atomic(&path, |w| {
        w.write_all(b"new").map_err(|source| IoError::Io {
            path: String::new(),
            source,
        })
    })
    .unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"new");
    // A write into a missing directory fails cleanly.
    assert!(write_exr(&dir.join("missing/x.exr"), &tiny_image()).is_err());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn reads_a_plain_rgb_float_exr_from_another_renderer() {
    // Mitsuba's hdrfilm writes float32 R, G, B (no camsim channels or attributes).
    use exr::prelude::*;
    let dir = tempdir("foreign");
    let path = dir.join("mitsuba.exr");
    let (w, h) = (5usize, 3usize);
    let img = exr::image::Image::from_channels(
        (w, h),
        SpecificChannels::rgb(|p: Vec2<usize>| (p.0 as f32, p.1 as f32, 0.5f32)),
    );
    img.write().to_file(&path).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!((back.width, back.height), (w, h));
    assert_eq!(back.channel("R").unwrap()[w + 3], 3.0); // x = 3, y = 1: row-major from the top
    assert_eq!(back.channel("G").unwrap()[w + 3], 1.0);
    assert!(back.channel("B").unwrap().iter().all(|&b| b == 0.5));
    assert!(back.channel("Z").is_err());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn named_channels_round_trip_with_their_header_and_layer_prefixes_resolve() {
    let dir = tempdir("channels");
    let path = dir.join("named.exr");
    let header = ExrHeader {
        focus_m: Some(1.5),
        software: Some("other renderer".into()),
        text: [("note".to_owned(), "hello".to_owned())].into(),
        ..ExrHeader::default()
    };
    let planes = vec![
        ("view.R", vec![1.0, 2.0]),
        ("view.G", vec![3.0, 4.0]),
        ("view.B", vec![5.0, f32::NAN]),
    ];
    write_exr_channels(&path, 2, 1, planes, &header).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!((back.width, back.height), (2, 1));
    assert_eq!((back.focus, back.aperture), (Some(1.5), None));
    assert_eq!(back.software.as_deref(), Some("other renderer"));
    assert_eq!(back.text_attributes["note"], "hello");
    // `R` finds the one `<prefix>.R`; the triples are f64, NaN preserved.
    let rgb = back.rgb(["R", "G", "B"]).unwrap();
    assert_eq!(rgb[0], [1.0, 3.0, 5.0]);
    assert!(rgb[1][2].is_nan());
    let missing = back.channel("A").unwrap_err().to_string();
    assert!(
        missing.contains("named.exr") && missing.contains("view.R"),
        "{missing}"
    );
    // A plane of the wrong length is a typed error, and nothing is written.
    let short = dir.join("short.exr");
    let bad = write_exr_channels(&short, 2, 2, vec![("R", vec![0.0; 3])], &header);
    assert!(bad.unwrap_err().to_string().contains("`R` has 3 samples"));
    assert!(!short.exists());
    // The heat map is a PNG of the same size.
    write_heat_png(&dir.join("heat.png"), 2, 1, &[-1.0, 4.0], 3.0).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("heat.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (2, 1));
    std::fs::remove_dir_all(dir).unwrap();
}

fn tiny_image() -> Image {
    let s = Scene::from_json_str(
        &json!({"camera": {"resolution_px": [2, 2], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
                           "f_number": 2.0, "focus_distance_m": 2.0}, "render": {"spp": 2}})
        .to_string(),
    )
    .unwrap();
    render(&s, &RenderOptions::default())
}

fn tempdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn variance_is_zero_exactly_where_every_sample_agrees() {
    // Background-only pixels are constant: variance of the mean exactly 0. Pixels on a blurred
    // edge vary: variance > 0. (Both the packet path, spp = 16, and the scalar path, spp = 3.)
    for spp in [16, 3] {
        let s = Scene::from_json_str(
            &json!({
                "camera": {"resolution_px": [16, 4], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
                           "f_number": 1.4, "focus_distance_m": 2.0},
                "background": [0.2, 0.3, 0.7],
                "objects": [{"type": "disk", "center_m": [0.5, 0, 4], "normal": [0, 0, -1], "radius_m": 1.0,
                             "emission": [1, 1, 1]}],
                "render": {"spp": spp}
            })
            .to_string(),
        )
        .unwrap();
        let img = render(&s, &RenderOptions::default());
        let mut zero = 0;
        let mut positive = 0;
        for (m, v) in img.rgb.iter().zip(&img.variance_of_mean) {
            if *m == [1.0, 1.0, 1.0] || *m == [0.2, 0.3, 0.7] {
                assert_eq!(*v, [0.0; 3], "constant pixel {m:?} has variance {v:?}");
                zero += 1;
            } else {
                assert!(v.iter().all(|&x| x > 0.0), "{m:?} {v:?}");
                positive += 1;
            }
        }
        assert!(
            zero > 0 && positive > 0,
            "spp {spp}: {zero} constant, {positive} varying"
        );
    }
}

/// Value stability: pinned outputs for fixed seeds. A change here is a value-breaking change for
/// every stored reference render and must be called so in the changelog.
#[test]
fn renders_are_value_stable() {
    let scene = Scene::from_json_str(&busy_scene_json()).unwrap();
    let mut pins = Vec::new();
    for sampler in [
        SamplerKind::Independent,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ] {
        let img = render(
            &scene,
            &RenderOptions {
                sampler: Some(sampler),
                ..Default::default()
            },
        );
        let i = img.index(20, 11);
        pins.push((img.rgb[i][0].to_bits(), img.rgb[i][2].to_bits()));
    }
    assert_eq!(pins, PINNED);
}

const PINNED: [(u32, u32); 3] = [
    (1_056_908_113, 1_056_908_113),
    (1_056_914_006, 1_056_914_006),
    // Sobol re-pinned 2026-12-14 (value-breaking): film × lens became one 4-D Sobol point and
    // time an Owen-scrambled van der Corput sequence (was 1_056_915_878).
    (1_058_614_120, 1_058_614_120),
];
