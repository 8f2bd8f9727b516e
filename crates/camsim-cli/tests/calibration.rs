//! The reduced calibration suite (`camsim validate --suite calibration --quick`): check-image's
//! false-alarm rate on correct camsim renders must be consistent with α at low spp, where the old
//! normal-approximation judge rejected 44–77 % of them, and its power twin (aperture 5 % too
//! large) must be caught. The full suite and its tables: `docs/oracle.md`, `validation/calibration/`.
//! The command at a tiny size must write JSON and the Markdown made from it, and the committed
//! tables must be regenerable from their committed JSON, every false-alarm row consistent with α.

use crate::cli_common;
use camsim::stats::sidak::sidak;
use camsim_lab::validate::calibration::{
    self, CalibrationReport, Distortion, Provenance, binomial_upper_tail, quick_options,
};
use camsim_lab::validate::pit_study::{PitReport, RowKind};
use cli_common::{assert_rejects, camsim_text, tmp_in};
use std::path::{Path, PathBuf};

#[test]
fn quick_calibration_false_alarms_are_consistent_with_alpha_and_the_twin_is_caught() {
    let mut options = quick_options();
    options.scene_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/scenes").into();
    let report = calibration::run(
        &options,
        &Provenance::default(),
        calibration::JUDGE_LABEL,
        &calibration::rejects,
        &mut |line, _| eprintln!("{line}"),
    );
    eprintln!("{}", report.markdown());
    assert!(report.errors.is_empty(), "{:?}", report.errors);
    assert_eq!(report.rates.len(), 2 * 2 * 2);
    for r in &report.rates {
        assert!(
            r.consistent,
            "{} {} spp α={}: {}/{} rejected (binomial p {:.2e})",
            r.scene, r.spp, r.alpha, r.rejections, r.trials, r.p_binomial
        );
    }
    assert!(report.calibrated());
    // The twin: every seed of the broken aperture is rejected by the same judge.
    let d = Distortion::ApertureScale(0.05).label();
    assert_eq!(report.detection_spp("oracle_occlusion", &d), Some(1024));
}

#[test]
fn the_calibration_harness_flags_a_judge_that_cries_wolf() {
    // Twin of the harness itself: a judge that rejects a third of correct images is inconsistent.
    let mut options = quick_options();
    options.scene_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/scenes").into();
    options.scenes.truncate(1);
    options.spp = vec![1];
    options.power_scenes.clear();
    let count = std::sync::atomic::AtomicU32::new(0);
    let bad = |_: &camsim::oracle::image::ExpectedImage, _: &[[f64; 3]], _: u32, _: f64| {
        count
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            .is_multiple_of(3)
    };
    let report = calibration::run(
        &options,
        &Provenance::default(),
        "rejects every third image",
        &bad,
        &mut |_, _| {},
    );
    assert!(!report.calibrated());
    assert!(
        report.rates.iter().all(|r| !r.consistent),
        "{}",
        report.markdown()
    );
}

#[test]
fn calibration_and_false_alarm_flags_name_the_flag_and_exit_2() {
    let bad_scene = ["validate", "--suite", "calibration", "--scene", "no_such"];
    assert_rejects(&bad_scene, None, "--scene must be one of");
    assert_rejects(
        &["validate", "--false-alarm-seeds", "0"],
        None,
        "--false-alarm-seeds",
    );
}

fn committed(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../validation/calibration")
        .join(name)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The keys every `calibration.json` carries (schema `camsim-calibration/2`).
const CALIBRATION_KEYS: [&str; 20] = [
    "schema",
    "judge",
    "revision",
    "command",
    "accumulator",
    "tolerance",
    "seed",
    "trials",
    "power_trials",
    "alphas",
    "power_alpha",
    "power_target",
    "consistency_level",
    "rates",
    "power",
    "references",
    "errors",
    "wall_s",
    "cpu_s",
    "complete",
];

#[test]
fn the_calibration_command_writes_json_and_the_markdown_made_from_it() {
    let out = tmp_in("calibration_tiny", "out");
    let out_s = out.to_str().unwrap();
    let args = [
        "validate",
        "--suite",
        "calibration",
        "--scene",
        "oracle_motion_box",
        "--spp",
        "1,4",
        "--trials",
        "4",
        "--power-spp",
        "16",
        "--power-trials",
        "2",
        "--out",
        out_s,
    ];
    let (code, text) = camsim_text(&args);
    assert!(code == 0 || code == 1, "{text}");
    let json = read(&out.join("calibration.json"));
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in CALIBRATION_KEYS {
        assert!(value.get(key).is_some(), "no `{key}` in {json}");
    }
    assert_eq!(value["schema"], calibration::SCHEMA);
    assert_eq!(
        value["accumulator"], "f64",
        "camsim's renders are judged as f64 sums"
    );
    let report: CalibrationReport = serde_json::from_str(&json).unwrap();
    assert!(
        report
            .command
            .contains("--suite calibration --scene oracle_motion_box")
    );
    assert_eq!(report.rates.len(), 2 * 2, "two spp, two α");
    assert!(report.rates.iter().all(|r| r.trials == 4));
    assert_eq!(report.references.len(), 5, "one reference per distortion");
    assert_eq!(read(&out.join("calibration.md")), report.markdown());
    assert!(report.markdown().contains(&report.command));
    // --resume reuses every row of the same build's report: the same counts, no new renders.
    let mut again = args.to_vec();
    again.push("--resume");
    let (code, text) = camsim_text(&again);
    assert!(code == 0 || code == 1, "{text}");
    assert!(text.contains("reused"), "{text}");
    let resumed: CalibrationReport =
        serde_json::from_str(&read(&out.join("calibration.json"))).unwrap();
    assert_eq!((resumed.rates, resumed.power), (report.rates, report.power));
    // The PIT study at a tiny size: the same contract.
    let (code, text) = camsim_text(&[
        "validate",
        "--suite",
        "pit",
        "--scene",
        "oracle_motion_box",
        "--spp",
        "1",
        "--trials",
        "8",
        "--out",
        out_s,
    ]);
    assert!(code == 0 || code == 1, "{text}");
    let pit: PitReport = serde_json::from_str(&read(&out.join("pit.json"))).unwrap();
    assert_eq!(read(&out.join("pit.md")), pit.markdown());
    assert!(pit.rows.iter().all(|r| r.trials == 8));
    let _ = std::fs::remove_dir_all(out.parent().unwrap());
}

#[test]
fn the_committed_tables_are_regenerable_and_every_false_alarm_row_is_consistent_with_alpha() {
    let report: CalibrationReport =
        serde_json::from_str(&read(&committed("calibration.json"))).unwrap();
    assert_eq!(report.schema, calibration::SCHEMA);
    assert!(
        report.revision.is_some(),
        "the committed run names its revision"
    );
    assert_eq!(read(&committed("calibration.md")), report.markdown());
    assert!(report.errors.is_empty(), "{:?}", report.errors);
    // The claim is a rate ≤ α: one-sided binomial, Šidák over every row at 1e-4.
    let level = sidak(1e-4, report.rates.len());
    for r in &report.rates {
        let p = binomial_upper_tail(r.rejections, r.trials, r.alpha);
        assert!(
            p >= level,
            "{} {} spp α={}: {}/{} (P(X ≥ k) = {p:.2e} < {level:.2e})",
            r.scene,
            r.spp,
            r.alpha,
            r.rejections,
            r.trials
        );
    }
    // A run cut off would be committed as such (its Markdown says so); a complete one covers
    // 1…65536 spp and has a power table with its references.
    let spp: Vec<u32> = report.rates.iter().map(|r| r.spp).collect();
    if report.complete {
        assert!(
            spp.contains(&1) && spp.contains(&65536),
            "false alarms from 1 to 65536 spp"
        );
        assert!(!report.references.is_empty() && !report.power.is_empty());
    }
    let pit: PitReport = serde_json::from_str(&read(&committed("pit.json"))).unwrap();
    assert_eq!(read(&committed("pit.md")), pit.markdown());
    let correct: Vec<_> = pit
        .rows
        .iter()
        .filter(|r| r.kind == RowKind::Correct)
        .collect();
    assert!(correct.iter().map(|r| r.trials).sum::<u32>() >= 2000 && pit.alpha <= 1e-4);
    assert!(
        pit.passed(),
        "every correct row passes, every twin is caught"
    );
}
