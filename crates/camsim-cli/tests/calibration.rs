//! The reduced calibration suite (`camsim validate --suite calibration --quick`): check-image's
//! false-alarm rate on correct camsim renders must be consistent with α at low spp, where the old
//! normal-approximation judge rejected 44–77 % of them, and its power twin (aperture 5 % too
//! large) must be caught. The full suite and its tables: `docs/oracle.md`, `validation/calibration/`.

mod cli_common;
use camsim_lab::validate::calibration::{self, Distortion, quick_options};
use cli_common::assert_rejects;

#[test]
fn quick_calibration_false_alarms_are_consistent_with_alpha_and_the_twin_is_caught() {
    let mut options = quick_options();
    options.scene_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/scenes").into();
    let report = calibration::run(
        &options,
        calibration::JUDGE_LABEL,
        &calibration::rejects,
        &mut |line| eprintln!("{line}"),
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
    let bad = |_: &camsim::oracle::ExpectedImage, _: &[[f64; 3]], _: u32, _: f64| {
        count
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            .is_multiple_of(3)
    };
    let report = calibration::run(&options, "rejects every third image", &bad, &mut |_| {});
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
