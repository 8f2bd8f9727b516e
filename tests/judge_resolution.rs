//! The judge controls the oracle's error (`papers/rounding-model.md` §4): whatever tolerance the
//! integration starts from (1e-2, 1e-5, 1e-8), [`integrate_resolved`] tightens it until the error is
//! 1e-3 of every entry's standard error, so the verdicts and p-values agree.
//!
//! Cases: the 5 %-aperture twin of `oracle_occlusion` (rendered with a 5 % wider aperture, judged
//! against the nominal scene) at 256 spp, seeds 1–6, and at 1024 spp, seed 1: at main b1d50f3
//! two of seeds 1–3 passed at 1e-2 and failed at 1e-5 (issue 19). And the stored Mitsuba 3
//! reference `mitsuba_dof_layers` (4096 spp, f32 sums), which must pass at every tolerance.

use camsim::io::read_exr;
use camsim::oracle::{convert::layered_from_scene, image::ExpectedImage};
use camsim::oracle::{
    judge::{JudgeOptions, Verdict, check_image_with, integrate_resolved},
    rounding::Accumulator,
};
use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use std::path::Path;

const STARTS: [f64; 3] = [1e-2, 1e-5, 1e-8];

fn repo(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The oracle of `scene` for judging at `spp`, integrated from each starting tolerance.
fn oracles(scene: &Scene, spp: u32) -> Vec<ExpectedImage> {
    let layered = layered_from_scene(scene).unwrap();
    STARTS
        .iter()
        .map(|&t| integrate_resolved(&layered, t, spp).unwrap())
        .collect()
}

/// Verdicts of one image against each of the oracles.
fn verdicts(
    oracles: &[ExpectedImage],
    rgb: &[[f64; 3]],
    spp: u32,
    acc: Accumulator,
) -> Vec<Verdict> {
    oracles
        .iter()
        .map(|e| {
            let o = JudgeOptions {
                accumulator: acc,
                pit_seed: Some(7),
                ..JudgeOptions::new(spp, 1e-4)
            };
            check_image_with(e, rgb, &o)
        })
        .collect()
}

/// `scene` rendered at `spp` with `seed` (f64 sums), judged against the oracles for that spp.
fn judged_render(
    scene: &Scene,
    spp: u32,
    seed: u64,
    at: &[(u32, Vec<ExpectedImage>)],
) -> Vec<Verdict> {
    let img = render(
        scene,
        &RenderOptions {
            spp: Some(spp),
            seed: Some(seed),
            ..RenderOptions::default()
        },
    );
    let rgb: Vec<[f64; 3]> = img.rgb.iter().map(|p| p.map(f64::from)).collect();
    let e = &at.iter().find(|(s, _)| *s == spp).unwrap().1;
    verdicts(e, &rgb, spp, Accumulator::F64)
}

fn assert_agree(name: &str, v: &[Verdict]) {
    for (t, w) in STARTS.iter().zip(v) {
        println!(
            "{name} from {t:e}: passed {}, worst pixel p {:.4e}, global p {:.4e}",
            w.passed, w.min_pixel_p, w.p_value
        );
    }
    for w in &v[1..] {
        assert_eq!(w.passed, v[0].passed, "{name}: verdicts differ");
        for (a, b) in [(w.p_value, v[0].p_value), (w.min_pixel_p, v[0].min_pixel_p)] {
            assert!((a - b).abs() <= 0.01 * a.max(b), "{name}: {a} vs {b}");
        }
    }
}

#[test]
fn the_aperture_twin_gets_one_verdict_at_every_starting_tolerance() {
    let nominal = Scene::load(&repo("data/scenes/oracle_occlusion.json")).unwrap();
    let text = std::fs::read_to_string(repo("data/scenes/oracle_occlusion.json")).unwrap();
    let wider = Scene::from_json_str(
        &text.replace("\"f_number\": 1.4", "\"f_number\": 1.3333333333333333"),
    )
    .unwrap();
    let at = [
        (256, oracles(&nominal, 256)),
        (1024, oracles(&nominal, 1024)),
    ];
    let mut failed = 0;
    for (spp, seed) in [
        (256, 1),
        (256, 2),
        (256, 3),
        (256, 4),
        (256, 5),
        (256, 6),
        (1024, 1),
    ] {
        let v = judged_render(&wider, spp, seed, &at);
        assert_agree(&format!("twin {spp} spp seed {seed}"), &v);
        failed += usize::from(!v[0].passed);
    }
    // Power: the twin is caught (5 of 7 at the time of writing: seed 4 at 256 spp passes).
    assert!(failed >= 5, "only {failed} of 7 twins rejected");
}

#[test]
fn the_mitsuba_reference_gets_one_verdict_at_every_starting_tolerance() {
    let scene = Scene::load(&repo("data/scenes/mitsuba_dof_layers.json")).unwrap();
    let rgb = read_exr(&repo("data/mitsuba/mitsuba_dof_layers.exr"))
        .unwrap()
        .rgb(["R", "G", "B"])
        .unwrap();
    let v = verdicts(&oracles(&scene, 4096), &rgb, 4096, Accumulator::F32);
    assert_agree("mitsuba_dof_layers", &v);
    assert!(v[0].passed);
}

/// The moving scene `oracle_motion_box` (its moving pixels in closed form with proven bounds,
/// `papers/layered-oracle.md` §4): a twin whose card moves 5 % faster at 256 spp (seeds 1–3) and
/// 1024 spp (seed 1), and a correct render, get one verdict from every starting tolerance. (An
/// aperture twin, even 20 % wider, is not caught on this 24×16 scene at these spp.)
#[test]
fn a_moving_scene_gets_one_verdict_at_every_starting_tolerance() {
    let text = std::fs::read_to_string(repo("data/scenes/oracle_motion_box.json")).unwrap();
    let nominal = Scene::from_json_str(&text).unwrap();
    let wider =
        Scene::from_json_str(&text.replace("[1.5, 0.0, 0.0]", "[1.575, 0.0, 0.0]")).unwrap();
    let at = [
        (256, oracles(&nominal, 256)),
        (1024, oracles(&nominal, 1024)),
    ];
    for (_, e) in &at {
        assert!(e.iter().all(|e| e.estimated_error_pixels == 0));
    }
    let mut failed = 0;
    for (scene, spp, seed, twin) in [
        (&wider, 256, 1, true),
        (&wider, 256, 2, true),
        (&wider, 256, 3, true),
        (&wider, 1024, 1, true),
        (&nominal, 256, 1, false),
    ] {
        let v = judged_render(scene, spp, seed, &at);
        assert_agree(
            &format!("oracle_motion_box twin {twin} {spp} spp seed {seed}"),
            &v,
        );
        failed += usize::from(twin && !v[0].passed);
        assert!(twin || v[0].passed, "the correct render fails");
    }
    assert!(failed >= 2, "only {failed} of 4 moving twins rejected");
}
