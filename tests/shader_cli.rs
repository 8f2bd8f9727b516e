//! The shader subcommands end to end: `camsim hash`, `camsim grain` (and, as they land,
//! `camsim post`): outputs, channel copying, bad input naming the flag and exiting 2.

mod cli_common;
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
            "hash", "stream", "--hash", "wang", "--bytes", "30", "--width", "4", "--height", "2",
        ],
        None,
    );
    assert!(out.status.success());
    assert_eq!(out.stdout.len(), 30);
    let (code, text) = camsim(&["hash", "stream", "--hash", "wang", "--width", "0"]);
    assert_eq!(code, 2);
    assert!(text.contains("--width"), "{text}");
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
    let (code, text) = camsim(&[
        "grain",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--model",
        "boolean",
        "--radius",
        "0.2",
        "--samples",
        "16",
        "--zoom",
        "2",
    ]);
    assert_eq!(code, 0, "{text}");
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
        ("--radius", "-1"),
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
    // The output from the good run is untouched by the failed ones.
    assert_eq!(read_exr(&out).unwrap().width, 32);
}
