//! The shutter and poisson command lines, run as a user would (the built binary).

use crate::cli_common;
use cli_common::{assert_rejects, run as camsim};

fn tmp(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

const TRAP: [&str; 9] = [
    "--curve",
    "trapezoid",
    "--rise",
    "0.2",
    "--fall",
    "0.3",
    "--open-s",
    "0",
    "--close-s",
];

#[test]
fn sampled_shutter_times_pass_their_own_check_and_fail_a_wrong_one() {
    let file = tmp("trap.csv");
    let path = file.to_str().unwrap();
    let mut args: Vec<&str> = vec!["sample", "shutter"];
    args.extend(TRAP);
    args.extend(["0.02", "--n", "20000", "--seed", "7", "--out", path]);
    let out = camsim(&args, None);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.starts_with("t\n"));
    assert_eq!(text.lines().count(), 20001);

    let mut check: Vec<&str> = vec!["check-samples", "shutter"];
    check.extend(TRAP);
    check.extend(["0.02", path]);
    let ok = camsim(&check, None);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stdout)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("PASS"));

    // Same times against the mirrored trapezoid, read from stdin: must fail with exit 1.
    let wrong = [
        "check-samples",
        "shutter",
        "--curve",
        "trapezoid",
        "--rise",
        "0.3",
        "--fall",
        "0.2",
        "--open-s",
        "0",
        "--close-s",
        "0.02",
        "-",
    ];
    let bad = camsim(&wrong, Some(&text));
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stdout).contains("FAIL"));
}

#[test]
fn box_centred_on_close_is_rejected_by_check_samples() {
    // An independent generator (a plain LCG) making the seed's formula with t_c = close.
    let (open, close) = (0.0, 1.0 / 48.0);
    let mut state: u64 = 12345;
    let mut text = String::from("t\n");
    for _ in 0..20_000 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let xi = (state >> 11) as f64 / (1u64 << 53) as f64;
        text.push_str(&format!("{}\n", close + (xi - 0.5) * (close - open)));
    }
    let close_s = format!("{close}");
    let check_box = [
        "check-samples",
        "shutter",
        "--curve",
        "box",
        "--open-s",
        "0",
        "--close-s",
        &close_s,
        "-",
    ];
    let out = camsim(&check_box, Some(&text));
    assert_eq!(out.status.code(), Some(1));
    let honest: String = std::iter::once("t\n".to_string())
        .chain((0..20_000).map(|i| format!("{}\n", (i as f64 + 0.5) / 20_000.0 * close)))
        .collect();
    let out = camsim(&check_box, Some(&honest));
    assert_eq!(out.status.code(), Some(0));
}

#[test]
fn bad_shutter_input_names_the_flag_and_exits_2() {
    let sample = ["sample", "shutter", "--n", "5"];
    let unit = ["--open-s", "0", "--close-s", "1"];
    let trapezoid = ["--curve", "trapezoid", "--rise", "0.7", "--fall", "0.5"];
    let tabulated = ["--curve", "tabulated", "--values", "1,-1"];
    assert_rejects(&[&sample[..], &trapezoid, &unit].concat(), None, "--rise");
    let reversed = ["--open-s", "1", "--close-s", "0"];
    assert_rejects(&[&sample[..], &reversed].concat(), None, "--close-s");
    assert_rejects(&[&sample[..], &tabulated, &unit].concat(), None, "--values");
    let check = ["check-samples", "shutter"];
    let missing = [&check[..], &unit, &["/no/such/file"]].concat();
    assert_rejects(&missing, None, "/no/such/file");
    let stdin = [&check[..], &unit, &["-"]].concat();
    assert_rejects(&stdin, Some("t\n0.1\nbanana\n"), "line 3");
}

#[test]
fn poisson_seed_set_and_generated_sets_report_metrics() {
    let out = camsim(&["poisson", "--seed-set", "--json"], None);
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["points"].as_array().unwrap().len(), 16);
    assert_eq!(v["metrics"]["outside_unit_disk"], 8);
    assert!((v["metrics"]["relative_radius"].as_f64().unwrap() - 0.853_780_3).abs() < 1e-6);

    let out = camsim(
        &[
            "poisson", "--n", "16", "--domain", "disk", "--seed", "3", "--json",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["points"].as_array().unwrap().len(), 16);
    assert_eq!(v["metrics"]["outside_unit_disk"], 0);

    let out = camsim(
        &[
            "poisson", "--radius", "0.1", "--domain", "square", "--seed", "1",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("x,y"));

    for bad in [
        &["poisson", "--radius", "0"][..],
        &["poisson", "--n", "0"],
        &["poisson"],
        &["poisson", "--n", "4", "--radius", "0.1"],
    ] {
        assert_eq!(camsim(bad, None).status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn rolling_shutter_rows_through_the_cli() {
    let base = [
        "--curve",
        "triangle",
        "--peak",
        "0.3",
        "--open-s",
        "0",
        "--close-s",
        "0.01",
        "--readout-s",
        "0.03",
        "--rows",
        "1080",
    ];
    let mut args: Vec<&str> = vec!["sample", "shutter"];
    args.extend(base);
    args.extend(["--row", "200", "--n", "5000", "--seed", "2"]);
    let out = camsim(&args, None);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    let offset = 0.03 * 200.0 / 1079.0;
    for t in text.lines().skip(1).map(|l| l.parse::<f64>().unwrap()) {
        assert!(t >= offset && t <= offset + 0.01, "t = {t}");
    }
    let check = |row: &str| {
        let mut a: Vec<&str> = vec!["check-samples", "shutter"];
        a.extend(base);
        a.extend(["--row", row, "-"]);
        camsim(&a, Some(&text)).status.code()
    };
    assert_eq!(check("200"), Some(0));
    assert_eq!(check("879"), Some(1), "the mirrored row must fail");
    assert_eq!(check("1080"), Some(2), "row out of range is bad input");
    let out = camsim(
        &[
            "sample",
            "shutter",
            "--open-s",
            "0",
            "--close-s",
            "1",
            "--rows",
            "10",
            "--n",
            "3",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
}
