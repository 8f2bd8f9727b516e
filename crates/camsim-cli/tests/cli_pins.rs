//! The binary prints the library's pinned sample streams: the values are pinned in the library's
//! tests (`tests/aperture_values.rs`, `src/sampling/shutter/shutter_tests.rs`); these check that `camsim sample` prints
//! exactly those values, so a change in either place is caught.

use std::process::Command;

#[test]
fn aperture_stream_is_pinned() {
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args([
            "sample", "aperture", "--shape", "polygon", "--blades", "6", "--method", "fan", "--n",
            "3", "--seed", "1",
        ])
        .output()
        .unwrap();
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "x,y\n0.4571886979021322,0.404045968949817\n0.02447772947042237,-0.48034699941868114\n0.24150696629674173,-0.5808621715133432\n"
    );
}

#[test]
fn shutter_stream_is_pinned() {
    // `Shutter::stream_sample_s(42, i)` for the trapezoid (0.2, 0.2) over [0, 1] s, i = 0, 1, 2.
    let got = [0.5152637425452133, 0.6992860087367557, 0.12690101737666712];
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args([
            "sample",
            "shutter",
            "--curve",
            "trapezoid",
            "--rise",
            "0.2",
            "--fall",
            "0.2",
            "--open-s",
            "0",
            "--close-s",
            "1",
            "--seed",
            "42",
            "--n",
            "3",
        ])
        .output()
        .expect("camsim runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed: Vec<f64> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().parse().ok())
        .collect();
    assert_eq!(printed, got);
}
