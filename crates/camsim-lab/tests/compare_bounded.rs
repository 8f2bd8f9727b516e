//! `camsim compare`'s bounded statistic on camsim renders: the reduced false-alarm run (correct
//! pairs at 1 and 4 spp, where the normal z false-alarms almost always) and lens twins that the
//! statistic itself catches (the pixel means stay inside the per-sample bound).

use camsim::oracle::convert::layered_from_scene;
use camsim::oracle::pair::{BoundedOptions, PairVerdict, RenderPair};
use camsim::scene::Scene;
use camsim_lab::validate::calibration::Distortion;
use camsim_lab::validate::compare_study::{CompareStudyOptions, render_plane, run};
use std::path::Path;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

#[test]
fn reduced_false_alarm_run_is_calibrated_and_the_normal_z_is_not() {
    let report = run(
        &CompareStudyOptions::quick(Path::new(ROOT)),
        "tests/compare_bounded.rs",
        &mut |_| {},
    );
    assert!(report.errors.is_empty(), "{:?}", report.errors);
    assert!(report.bounded_calibrated(), "{}", report.markdown());
    for r in &report.rates {
        if r.statistic == "bounded" {
            assert_eq!(r.rejections, 0, "{}", report.markdown());
        }
    }
    // The harness's own twin: the approximate statistic false-alarms at 4 spp (measured 39/40).
    let normal4 = report
        .rates
        .iter()
        .find(|r| r.statistic == "normal" && r.spp_a == 4 && r.alpha == 0.05)
        .unwrap();
    assert!(!normal4.consistent, "{}", report.markdown());
}

fn scene(name: &str) -> Scene {
    Scene::load(&Path::new(ROOT).join(format!("data/scenes/{name}.json"))).unwrap()
}

/// The bounded verdict at α = 0.01 on a correct render against a distorted one, both at `spp`.
fn twin(name: &str, d: Distortion, spp: u32, seeds: [u64; 2]) -> PairVerdict {
    let good = scene(name);
    let m = layered_from_scene(&good).unwrap().max_radiance_rgb();
    let a = render_plane(&good, spp, seeds[0]);
    let b = render_plane(&d.apply(&good).unwrap(), spp, seeds[1]);
    RenderPair::new(a.width, &a.rgb, &a.var, &b.rgb, &b.var)
        .unwrap()
        .judge_bounded(0.01, &BoundedOptions::new([spp, spp], m))
        .expect("the distorted render stays inside the per-sample bound")
}

#[test]
fn lens_twins_are_caught_by_the_statistic() {
    // Clear: aperture +5 % at 4096 spp (measured power 19/20).
    let v = twin(
        "oracle_circle_far",
        Distortion::ApertureScale(0.05),
        4096,
        [1, 2],
    );
    assert!(!v.verdict.passed, "min pixel p {}", v.verdict.min_pixel_p);
    // Near the threshold: focus +3 % on oracle_occlusion at 4096 spp (measured power 13/20);
    // the worst pixel is within three decades of the per-pixel level.
    let v = twin(
        "oracle_occlusion",
        Distortion::FocusDistance(0.03),
        4096,
        [1, 2],
    );
    let (p, level) = (v.verdict.min_pixel_p, v.verdict.pixel_level);
    assert!(
        !v.verdict.passed && p > 1e-3 * level,
        "p {p}, level {level}"
    );
    // The same pair correct on both sides passes.
    let v = twin(
        "oracle_occlusion",
        Distortion::FocusDistance(0.0),
        4096,
        [1, 2],
    );
    assert!(v.verdict.passed, "min pixel p {}", v.verdict.min_pixel_p);
}
