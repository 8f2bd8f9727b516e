//! The shader subcommands end to end: `camsim hash`, `camsim grain` and `camsim post`: outputs,
//! channel copying, bad input naming the flag and exiting 2.

use crate::cli_common;
use camsim::io::{ExrHeader, read_exr, write_exr_channels};
use std::path::PathBuf;

use cli_common::camsim_text as camsim;

fn tmp(name: &str) -> PathBuf {
    cli_common::tmp_in("shader_cli", name)
}

/// A 16 × 8 grey ramp with a `Z` channel.
fn write_ramp(path: &std::path::Path) {
    let (w, h) = (16usize, 8usize);
    let ramp: Vec<f32> = (0..w * h).map(|i| (i % w) as f32 / w as f32).collect();
    let z = vec![2.5f32; w * h];
    write_exr_channels(
        path,
        w,
        h,
        vec![
            ("R", ramp.clone()),
            ("G", ramp.clone()),
            ("B", ramp),
            ("Z", z),
        ],
        &ExrHeader::default(),
    )
    .unwrap();
}

#[test]
fn hash_eval_prints_the_float_and_integer() {
    let (code, text) = camsim(&[
        "hash", "eval", "--hash", "pcg3d", "--x", "1", "--y", "2", "--frame", "3",
    ]);
    assert_eq!(code, 0, "{text}");
    assert_eq!(text.trim(), "0.978995860 4204755366");
    let (code, text) = camsim(&["hash", "eval", "--hash", "md5", "--x", "1", "--y", "2"]);
    assert_eq!(code, 2);
    assert!(text.contains("unknown hash `md5`"), "{text}");
}

#[test]
fn hash_stream_writes_three_bytes_per_key() {
    let out = cli_common::run(
        &[
            "hash",
            "stream",
            "--hash",
            "wang",
            "--bytes",
            "30",
            "--width-px",
            "4",
            "--height-px",
            "2",
        ],
        None,
    );
    assert!(out.status.success());
    assert_eq!(out.stdout.len(), 30);
    let stream = ["hash", "stream", "--hash", "wang"];
    cli_common::assert_rejects(
        &[&stream[..], &["--width-px", "0"]].concat(),
        None,
        "--width-px",
    );
    // The old spelling is refused, naming the new flag.
    cli_common::assert_rejects(
        &[&stream[..], &["--width", "4"]].concat(),
        None,
        "--width-px",
    );
}

#[test]
fn grain_seed_model_keeps_other_channels_and_changes_with_the_frame() {
    let input = tmp("ramp.exr");
    write_ramp(&input);
    let a = tmp("grain_a.exr");
    let b = tmp("grain_b.exr");
    for (out, frame) in [(&a, "0"), (&b, "1")] {
        let (code, text) = camsim(&[
            "grain",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--model",
            "seed",
            "--intensity",
            "0.1",
            "--frame",
            frame,
        ]);
        assert_eq!(code, 0, "{text}");
    }
    let ia = read_exr(&a).unwrap();
    let ib = read_exr(&b).unwrap();
    assert_eq!(ia.channel("Z").unwrap(), &[2.5f32; 128][..]);
    let ra = ia.channel("R").unwrap();
    let rb = ib.channel("R").unwrap();
    assert_ne!(ra, rb);
    let src = read_exr(&input).unwrap();
    let r0 = src.channel("R").unwrap();
    // Offsets within ±I·(1 − Y)/2, monochrome.
    for i in 0..128 {
        assert!((ra[i] - r0[i]).abs() <= 0.05 * (1.0 - r0[i]) + 1e-6);
        assert_eq!(ra[i] - r0[i], ia.channel("G").unwrap()[i] - r0[i]);
    }
}

#[test]
fn grain_boolean_model_zooms_and_rejects_bad_flags() {
    let input = tmp("ramp2.exr");
    write_ramp(&input);
    let out = tmp("grain_bool.exr");
    let boolean = |flags: &[&str]| {
        let mut args = vec![
            "grain",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--model",
            "boolean",
        ];
        args.extend_from_slice(flags);
        camsim(&args)
    };
    let (code, text) = boolean(&["--radius-px", "0.2", "--samples", "16", "--zoom", "2"]);
    assert_eq!(code, 0, "{text}");
    // Slow at its defaults, so it says what it is doing (a bar on a terminal), and --help says
    // what it costs.
    assert!(
        text.contains("grain: Boolean model, 3 channels of 32x16 px at 16 samples"),
        "{text}"
    );
    let (_, help) = camsim(&["grain", "--help"]);
    assert!(
        help.contains("samples × output pixels × channels"),
        "{help}"
    );
    let img = read_exr(&out).unwrap();
    assert_eq!((img.width, img.height), (32, 16));
    assert!(
        img.channel("R")
            .unwrap()
            .iter()
            .all(|v| (0.0..=1.0).contains(v))
    );
    for (flag, value) in [
        ("--intensity", "2"),
        ("--radius-px", "-1"),
        ("--radius-std-px", "-1"),
        ("--samples", "0"),
        ("--zoom", "100"),
    ] {
        let model = if flag == "--intensity" {
            "seed"
        } else {
            "boolean"
        };
        let (code, text) = camsim(&[
            "grain",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--model",
            model,
            &format!("{flag}={value}"),
        ]);
        assert_eq!(code, 2, "{flag} {value}: {text}");
        assert!(
            text.contains(flag.trim_start_matches("--")),
            "{flag}: {text}"
        );
    }
    // The old spelling is refused, naming the new flag.
    let (code, text) = boolean(&["--radius", "0.2"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--radius-px"), "{text}");
    // The output from the good run is untouched by the failed ones.
    assert_eq!(read_exr(&out).unwrap().width, 32);
}

fn scene(name: &str) -> String {
    format!(
        "{}/data/scenes/shader_{name}.json",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
    )
}

#[test]
fn post_dof_blurs_with_the_lens_flags_and_keeps_z() {
    let input = tmp("dof_in.exr");
    write_ramp(&input);
    let out = tmp("dof_out.exr");
    let (code, text) = camsim(&[
        "post",
        "dof",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--kernel",
        "poisson:32",
        "--method",
        "scatter-gather",
        "--focal-length-mm",
        "50",
        "--f-number",
        "2",
        "--focus-distance-m",
        "1",
        "--sensor-width-mm",
        "2",
    ]);
    assert_eq!(code, 0, "{text}");
    let img = read_exr(&out).unwrap();
    assert_eq!(img.channel("Z").unwrap(), &[2.5f32; 128][..]);
    let (r, r0) = (
        img.channel("R").unwrap(),
        read_exr(&input).unwrap().channel("R").unwrap().to_vec(),
    );
    // CoC at 2.5 m: 25 mm · 50 mm · 1.5 m / (2.5 m · 0.95 m) = 0.79 mm = 6.3 px; the ramp's
    // left edge (0) is lifted by its neighbours (steps of 1/16 per px).
    assert!(r[0] > r0[0] + 0.02, "{} vs {}", r[0], r0[0]);
    assert!(r.iter().all(|v| v.is_finite() && (-1e-6..=1.0).contains(v)));
    // The CoC it applied is written, and a blurring lens gives no no-op warning.
    let coc = img.channel("coc.px").unwrap();
    assert!(
        coc.iter().all(|c| (c - coc[0]).abs() < 1e-6 && *c > 6.0),
        "{}",
        coc[0]
    );
    assert!(!text.contains("warning"), "{text}");
}

#[test]
fn post_dof_warns_when_nothing_blurs_and_drops_stale_variances() {
    // A pinhole render's channels: coc.px 0 everywhere, and R.var of its own noise.
    let input = tmp("dof_pinhole.exr");
    let n = 16 * 8;
    let ramp: Vec<f32> = (0..n).map(|i| (i % 16) as f32 / 16.0).collect();
    let channels = vec![
        ("R", ramp.clone()),
        ("G", ramp.clone()),
        ("B", ramp),
        ("Z", vec![2.5; n]),
        ("R.var", vec![1e-3; n]),
        ("G.var", vec![1e-3; n]),
        ("B.var", vec![1e-3; n]),
        ("coc.px", vec![0.0; n]),
        ("forward.u", vec![0.0; n]),
    ];
    write_exr_channels(&input, 16, 8, channels, &ExrHeader::default()).unwrap();
    let out = tmp("dof_pinhole_out.exr");
    let (code, text) = camsim(&[
        "post",
        "dof",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(
        text.contains("warning") && text.contains("coc.px (0 for a pinhole render)"),
        "{text}"
    );
    let img = read_exr(&out).unwrap();
    for stale in ["R.var", "G.var", "B.var"] {
        assert!(
            img.channel(stale).is_err(),
            "{stale} copied into the output"
        );
    }
    assert_eq!(img.channel("forward.u").unwrap(), &vec![0.0f32; n][..]);
}

#[test]
fn post_dof_names_the_missing_lens_and_bad_flags() {
    let input = tmp("dof_bad.exr");
    write_ramp(&input);
    let out = tmp("dof_bad_out.exr");
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    let (code, text) = camsim(&["post", "dof", i, "--out", o]);
    assert_eq!(code, 2);
    assert!(text.contains("--scene"), "{text}");
    for (flag, value) in [
        ("--kernel", "poisson:0"),
        ("--tile-px", "0"),
        ("--foreground-scale", "50"),
    ] {
        let (code, text) = camsim(&[
            "post",
            "dof",
            i,
            "--out",
            o,
            "--scene",
            &scene("depth_edge"),
            flag,
            value,
        ]);
        assert_eq!(code, 2, "{flag}: {text}");
        assert!(text.contains(flag), "{flag}: {text}");
    }
    // The scene's resolution must match the input's.
    let (code, text) = camsim(&[
        "post",
        "dof",
        i,
        "--out",
        o,
        "--scene",
        &scene("depth_edge"),
    ]);
    assert_eq!(code, 2);
    assert!(text.contains("resolution_px"), "{text}");
    assert!(!out.exists());
}

#[test]
fn post_motion_needs_the_velocity_and_leaves_a_still_frame_still() {
    let input = tmp("mb_in.exr");
    write_ramp(&input);
    let out = tmp("mb_out.exr");
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    let (code, text) = camsim(&["post", "motion", i, "--out", o, "--method", "mcguire"]);
    assert_eq!(code, 2);
    assert!(text.contains("forward.u"), "{text}");
    let src = read_exr(&input).unwrap();
    let mut channels: Vec<(&str, Vec<f32>)> = src
        .channels
        .iter()
        .map(|(n, d)| (n.as_str(), d.clone()))
        .collect();
    channels.push(("forward.u", vec![0.0; 128]));
    channels.push(("forward.v", vec![0.0; 128]));
    write_exr_channels(&input, 16, 8, channels, &ExrHeader::default()).unwrap();
    for method in ["seed", "box", "mcguire"] {
        let (code, text) = camsim(&["post", "motion", i, "--out", o, "--method", method]);
        assert_eq!(code, 0, "{method}: {text}");
        // A zero velocity leaves the frame still up to the tap weights' rounding.
        let got = read_exr(&out).unwrap().channel("R").unwrap().to_vec();
        for (g, w) in got.iter().zip(src.channel("R").unwrap()) {
            assert!(
                (g - w).abs() <= 4.0 * f32::EPSILON * w.abs(),
                "{method}: {g} vs {w}"
            );
        }
    }
    let (code, text) = camsim(&[
        "post", "motion", i, "--out", o, "--method", "seed", "--taps", "0",
    ]);
    assert_eq!(code, 2);
    assert!(text.contains("--taps"), "{text}");
}

#[test]
fn post_taa_and_accumulate_render_layered_scenes_and_name_bad_flags() {
    let out = tmp("taa.exr");
    let o = out.to_str().unwrap();
    let (code, text) = camsim(&[
        "post",
        "taa",
        "--scene",
        &scene("moving_edge"),
        "--out",
        o,
        "--frames",
        "3",
        "--history",
        "exponential:0.5",
        "--jitter",
        "random:7",
    ]);
    assert_eq!(code, 0, "{text}");
    assert_eq!(read_exr(&out).unwrap().width, 96);
    for (flag, value) in [
        ("--history", "exponential:2"),
        ("--jitter", "sobol"),
        ("--frames", "0"),
    ] {
        let (code, text) = camsim(&[
            "post",
            "taa",
            "--scene",
            &scene("moving_edge"),
            "--out",
            o,
            "--frames",
            "2",
            flag,
            value,
        ]);
        assert_eq!(code, 2, "{flag}: {text}");
        assert!(text.contains(flag), "{flag}: {text}");
    }
    // A scene without a shutter has no time to jitter.
    let (code, text) = camsim(&[
        "post",
        "taa",
        "--scene",
        &scene("depth_edge"),
        "--out",
        o,
        "--frames",
        "2",
    ]);
    assert_eq!(code, 2);
    assert!(text.contains("shutter"), "{text}");
    let out = tmp("acc.exr");
    let o = out.to_str().unwrap();
    let (code, text) = camsim(&[
        "post",
        "accumulate",
        "--scene",
        &scene("depth_edge"),
        "--out",
        o,
        "--passes",
        "2",
        "--sequence",
        "seed16",
    ]);
    assert_eq!(code, 0, "{text}");
    let (code, text) = camsim(&[
        "post",
        "accumulate",
        "--scene",
        &scene("depth_edge"),
        "--out",
        o,
        "--passes",
        "2",
        "--sequence",
        "halton",
    ]);
    assert_eq!(code, 2);
    assert!(text.contains("--sequence"), "{text}");
}

#[test]
fn render_sharp_makes_the_frame_post_motion_blurs() {
    let (sharp, blurred, post) = (tmp("sharp.exr"), tmp("blurred.exr"), tmp("sharp_mb.exr"));
    let s = scene("moving_edge");
    let render = |out: &PathBuf, extra: &[&str]| {
        let mut args = vec!["render", &s, "--out", out.to_str().unwrap(), "--quiet"];
        args.extend_from_slice(extra);
        let (code, text) = camsim(&args);
        assert_eq!(code, 0, "{text}");
        read_exr(out).unwrap()
    };
    let frame = render(
        &sharp,
        &["--sharp", "--spp", "256", "--sampler", "stratified"],
    );
    let truth = render(&blurred, &["--spp", "1024", "--sampler", "stratified"]);
    // The moving rectangle's motion vectors survive: world −x (image right) at 0.5 m/s for 20 ms
    // at 1 m is 10 mm, 0.53 mm on the sensor 52.6 mm behind the lens, 8.4 px of 62.5 µm.
    let u = frame.channel("forward.u").unwrap();
    let fastest = u.iter().fold(0.0f32, |m, v| m.max(*v));
    assert!((fastest - 8.4).abs() < 0.1, "forward.u {fastest}");
    assert_eq!(u, truth.channel("forward.u").unwrap());
    let (code, text) = camsim(&[
        "post",
        "motion",
        sharp.to_str().unwrap(),
        "--out",
        post.to_str().unwrap(),
        "--method",
        "mcguire",
    ]);
    assert_eq!(code, 0, "{text}");
    // Over the rows the rectangle crosses (elsewhere only the renders' noise differs), blurring
    // the sharp frame brings it closer to the motion-blurred render (measured: the summed |error|
    // falls from 72.4 to 48.3; the rest is what no single frame knows, the background the
    // rectangle hides at mid-shutter). Power twin: the sharp frame itself.
    let w = frame.width;
    let moving_rows: Vec<bool> = u.chunks(w).map(|r| r.iter().any(|v| *v != 0.0)).collect();
    let err = |img: &camsim::io::ExrImage| -> f64 {
        let (a, b) = (img.channel("R").unwrap(), truth.channel("R").unwrap());
        let rows = a.chunks(w).zip(b.chunks(w)).zip(&moving_rows);
        rows.filter(|(_, m)| **m)
            .flat_map(|((ra, rb), _)| ra.iter().zip(rb))
            .map(|(x, y)| f64::from((x - y).abs()))
            .sum()
    };
    let (before, after) = (err(&frame), err(&read_exr(&post).unwrap()));
    assert!(
        after < 0.8 * before,
        "|sharp − blurred| {before:.2}, after post motion {after:.2}"
    );
    println!("|sharp − blurred| {before:.2}, after post motion {after:.2}");
    // A rolling shutter has no one instant: refused, naming the flag.
    let rolling = tmp("rolling.json");
    let text = std::fs::read_to_string(&s).unwrap().replace(
        "\"close_s\": 0.02,",
        "\"close_s\": 0.02, \"rolling\": {\"readout_s\": 0.01},",
    );
    std::fs::write(&rolling, text).unwrap();
    let (code, text) = camsim(&[
        "render",
        rolling.to_str().unwrap(),
        "--out",
        tmp("rolling.exr").to_str().unwrap(),
        "--sharp",
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("--sharp") && text.contains("rolling"),
        "{text}"
    );
}
