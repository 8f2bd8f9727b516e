//! The `camsim sample aperture` and `camsim check-samples aperture` binaries, end to end.
//! check-samples must accept uniform samples from an independent generator and reject the broken
//! ones of issue 2 §6.

use crate::cli_common;

use std::f64::consts::{PI, TAU};
use std::process::Output;

/// Upper bound on the χ² checks in this file, for the Šidák correction (family α = 1e-4).
const FAMILY: &str = "20";

fn camsim(args: &[&str], stdin: Option<&str>) -> Output {
    let mut args = args.to_vec();
    if args[0] == "check-samples" && !args.contains(&"--tests") {
        args.extend(["--tests", FAMILY]);
    }
    cli_common::run(&args, stdin)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// An independent generator (SplitMix64, not camsim's PCG streams) for the test-side samplers.
struct SplitMix(u64);
impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Test-side rejection sampler of a regular `n`-gon (vertex 0 at `rotation`), from the bounding
/// square rather than the disk, so it shares no code path with camsim's samplers.
fn independent_polygon_csv(n: u32, rotation: f64, squeeze: f64, count: usize, seed: u64) -> String {
    let mut rng = SplitMix(seed);
    let apothem = (PI / f64::from(n)).cos();
    let inside = |x: f64, y: f64| {
        (0..n).all(|k| {
            let mid = rotation + (2.0 * f64::from(k) + 1.0) * PI / f64::from(n);
            x * mid.cos() + y * mid.sin() <= apothem
        })
    };
    let mut csv = String::from("x,y\n");
    let mut made = 0;
    while made < count {
        let (x, y) = (2.0 * rng.next_f64() - 1.0, 2.0 * rng.next_f64() - 1.0);
        if inside(x, y) {
            csv.push_str(&format!("{},{}\n", x / squeeze, y));
            made += 1;
        }
    }
    csv
}

fn disk_csv(count: usize, seed: u64, radius_law: fn(f64) -> f64) -> String {
    let mut rng = SplitMix(seed);
    let mut csv = String::from("x,y\n");
    for _ in 0..count {
        let (r, phi) = (radius_law(rng.next_f64()), TAU * rng.next_f64());
        csv.push_str(&format!("{},{}\n", r * phi.cos(), r * phi.sin()));
    }
    csv
}

const COUNT: usize = 60_000;

#[test]
fn accepts_independent_uniform_hexagon_and_disk() {
    let hex = independent_polygon_csv(6, 0.3, 1.4, COUNT, 42);
    let out = camsim(
        &[
            "check-samples",
            "aperture",
            "--shape",
            "polygon",
            "--blades",
            "6",
            "--rotation-deg",
            "17.188733853924695",
            "--squeeze",
            "1.4",
            "-",
        ],
        Some(&hex),
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    assert!(text(&out.stdout).contains("PASS"));
    let disk = disk_csv(COUNT, 7, f64::sqrt);
    let out = camsim(
        &["check-samples", "aperture", "--shape", "circle", "-"],
        Some(&disk),
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
}

#[test]
fn rejects_linear_radius_half_step_rotation_and_wrong_blade_count() {
    let linear = disk_csv(COUNT, 8, |u| u);
    let out = camsim(
        &["check-samples", "aperture", "--shape", "circle", "-"],
        Some(&linear),
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    assert!(text(&out.stdout).contains("uniformity rejected"));

    let hex_half_step = independent_polygon_csv(6, PI / 6.0, 1.0, COUNT, 9);
    let out = camsim(
        &[
            "check-samples",
            "aperture",
            "--shape",
            "polygon",
            "--blades",
            "6",
            "-",
        ],
        Some(&hex_half_step),
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));

    let hex = independent_polygon_csv(6, 0.0, 1.0, COUNT, 10);
    let out = camsim(
        &[
            "check-samples",
            "aperture",
            "--shape",
            "polygon",
            "--blades",
            "7",
            "-",
        ],
        Some(&hex),
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    assert!(text(&out.stdout).contains("outside the aperture"));
}

#[test]
fn sample_output_round_trips_through_check_samples_and_is_reproducible() {
    for (shape, extra, method) in [
        ("circle", vec![], "concentric"),
        ("circle", vec![], "polar"),
        ("polygon", vec!["--blades", "5", "--squeeze", "0.7"], "fan"),
        (
            "polygon",
            vec!["--blades", "9", "--rotation-deg", "-12"],
            "rejection",
        ),
        (
            "convex",
            vec!["--vertices", "1,0;0.2,0.9;-0.8,0.3;-0.5,-0.6"],
            "fan",
        ),
    ] {
        let mut args = vec!["sample", "aperture", "--shape", shape];
        args.extend(&extra);
        args.extend(["--method", method, "--n", "40000", "--seed", "5"]);
        let a = camsim(&args, None);
        assert_eq!(a.status.code(), Some(0), "{}", text(&a.stderr));
        let b = camsim(&args, None);
        assert_eq!(a.stdout, b.stdout, "same seed, same bytes");
        assert!(text(&a.stdout).starts_with("x,y\n"));
        let mut check = vec!["check-samples", "aperture", "--shape", shape];
        check.extend(&extra);
        check.push("-");
        let out = camsim(&check, Some(&text(&a.stdout)));
        assert_eq!(
            out.status.code(),
            Some(0),
            "{shape} {method}: {}",
            text(&out.stdout)
        );
    }
}

#[test]
fn wrong_method_through_the_cli_is_rejected() {
    let a = camsim(
        &[
            "sample",
            "aperture",
            "--shape",
            "circle",
            "--method",
            "polar-linear",
            "--n",
            "40000",
            "--seed",
            "3",
        ],
        None,
    );
    assert_eq!(a.status.code(), Some(0));
    let out = camsim(
        &["check-samples", "aperture", "--shape", "circle", "-"],
        Some(&text(&a.stdout)),
    );
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn bad_input_exits_2_and_names_the_problem() {
    let cases: [(&[&str], &str); 7] = [
        (
            &[
                "sample",
                "aperture",
                "--shape",
                "polygon",
                "--roundness",
                "2",
                "--method",
                "fan",
                "--n",
                "3",
                "--seed",
                "1",
            ],
            "--roundness",
        ),
        (
            &[
                "sample", "aperture", "--shape", "polygon", "--blades", "2", "--method", "fan",
                "--n", "3", "--seed", "1",
            ],
            "--blades",
        ),
        (
            &[
                "sample", "aperture", "--shape", "circle", "--method", "fan", "--n", "3", "--seed",
                "1",
            ],
            "--method",
        ),
        (
            &[
                "sample",
                "aperture",
                "--shape",
                "circle",
                "--squeeze",
                "0",
                "--method",
                "polar",
                "--n",
                "3",
                "--seed",
                "1",
            ],
            "--squeeze",
        ),
        (
            &[
                "sample", "aperture", "--shape", "circle", "--method", "polar", "--n", "0",
                "--seed", "1",
            ],
            "--n",
        ),
        (
            &[
                "sample",
                "aperture",
                "--shape",
                "convex",
                "--vertices",
                "0,0;1,0;2,0",
                "--method",
                "fan",
                "--n",
                "3",
                "--seed",
                "1",
            ],
            "zero area",
        ),
        (
            &[
                "check-samples",
                "aperture",
                "--shape",
                "circle",
                "--resolution",
                "30",
                "-",
            ],
            "--resolution",
        ),
    ];
    for (args, needle) in cases {
        let out = camsim(args, Some("x,y\n0,0\n"));
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            text(&out.stderr).contains(needle),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(!text(&out.stderr).contains("panicked"));
    }
    let out = camsim(
        &["check-samples", "aperture", "--shape", "circle", "-"],
        Some("x,y\n0.1,0.2\n0.3,abc\n"),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("line 3"),
        "{}",
        text(&out.stderr)
    );
    let out = camsim(
        &[
            "check-samples",
            "aperture",
            "--shape",
            "circle",
            "/nonexistent/file.csv",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn few_points_warn_of_low_power_and_points_in_mm_get_a_hint() {
    // 49 uniform points on the disk: most of 31×31 cells are pooled; the PASS must say so.
    let few = disk_csv(49, 11, f64::sqrt);
    let out = camsim(
        &["check-samples", "aperture", "--shape", "circle", "-"],
        Some(&few),
    );
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("warning") && stdout.contains("little power"),
        "{stdout}"
    );
    // Power twin: enough points, no warning.
    let many = disk_csv(COUNT, 12, f64::sqrt);
    let out = camsim(
        &["check-samples", "aperture", "--shape", "circle", "-"],
        Some(&many),
    );
    assert!(
        !text(&out.stdout).contains("little power"),
        "{}",
        text(&out.stdout)
    );
    // The same points in mm of a 12.5 mm radius: outside, with the hint to divide.
    let mm: String = many
        .lines()
        .map(|l| match l.split_once(',') {
            Some((x, y)) if l != "x,y" => {
                let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
                format!("{},{}\n", 12.5 * x, 12.5 * y)
            }
            _ => format!("{l}\n"),
        })
        .collect();
    let out = camsim(
        &["check-samples", "aperture", "--shape", "circle", "-"],
        Some(&mm),
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).contains("divide by the aperture's radius"),
        "{}",
        text(&out.stdout)
    );
    // --json: the verdict is a string at the top, as Python's check_samples gives it.
    let out = camsim(
        &[
            "check-samples",
            "aperture",
            "--shape",
            "circle",
            "--json",
            "-",
        ],
        Some(&few),
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["verdict"], "pass");
    assert_eq!(v["low_power"], true);
}
