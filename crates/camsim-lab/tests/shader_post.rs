//! Post-process depth of field, accumulation DoF, velocity-buffer motion blur and the TAA hybrid
//! against exact answers on the layered study scenes (`data/scenes/shader_*.json`), at reduced
//! resolution. Each claim the study tables make is asserted here with a twin that must fail it.
//! The full study: `camsim validate --suite shader` (`validation/shader/`).

use camsim::oracle::image::integrate_image;
use camsim_lab::shader::post::kernel::KernelKind;
use camsim_lab::shader::post::{DofMethod, MotionMethod, MotionSettings};
use camsim_lab::shader::study::dof::{DofCase, accumulation_rows, bokeh_rows};
use camsim_lab::shader::study::metrics::split_error;
use camsim_lab::shader::study::motion::{EXPONENTIAL_NAME, MotionCase, taa_rows};
use camsim_lab::shader::study::scenes::{default_data_dir, load};
use camsim_lab::shader::truth::{pinhole_scene, raster};
use glam::DVec2;

fn max_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| (0..3).map(move |c| (x[c] - y[c]).abs()))
        .fold(0.0, f64::max)
}

fn case(name: &str, downscale: u32) -> DofCase {
    DofCase::new(load(&default_data_dir(), name, downscale).expect("study scene loads"))
}

/// The fast pixel-space raster is the oracle's own pinhole limit: it must agree with the oracle
/// integrating a tiny aperture about the same lens point, and disagree with another lens point.
#[test]
fn pinhole_raster_is_the_oracle_pinhole_and_moving_the_lens_is_caught() {
    let s = load(&default_data_dir(), "depth_edge", 4).unwrap();
    let lens = DVec2::new(0.004, -0.003);
    let fast = raster::pinhole_rgb(&s.layered, lens, 0.0);
    let slow = integrate_image(&pinhole_scene(&s.layered, lens, 0.0), 1e-6).mean;
    let d = max_diff(&fast, &slow);
    assert!(d < 1e-4, "raster vs oracle pinhole: {d:e}");
    // Twin: the centre pinhole is a different image (parallax of the 1 m layer over the 2 m one).
    let centre = raster::pinhole_rgb(&s.layered, DVec2::ZERO, 0.0);
    assert!(max_diff(&centre, &slow) > 1e-2);
}

/// The exact motion-blurred pinhole frame (time integral split at edge crossings) matches the
/// oracle's image of the same scene; the unblurred mid-shutter frame does not.
#[test]
fn motion_blurred_raster_matches_the_oracle_and_the_sharp_frame_does_not() {
    let s = load(&default_data_dir(), "moving_edge", 4).unwrap();
    let fast = raster::motion_blurred_rgb(&s.layered, DVec2::ZERO);
    let slow = integrate_image(&s.layered, 1e-5).mean;
    let d = max_diff(&fast, &slow);
    assert!(d < 1e-3, "motion raster vs oracle: {d:e}");
    let sharp = raster::pinhole_rgb(&s.layered, DVec2::ZERO, 0.01);
    assert!(max_diff(&sharp, &slow) > 5e-2);
}

/// Every gather is closer to the exact defocused image than the sharp input it starts from on
/// the depth discontinuity. On the thin blurred occluder this is not so (measured: the sharp
/// input's all-pixel RMSE is 0.044, the gathers' 0.046–0.08 at F = 2), so there the claim is
/// only the narrower one of the next test.
#[test]
fn every_gather_beats_the_sharp_input() {
    let c = case("depth_edge", 2);
    let sharp = split_error(&c.frame.rgb, &c.truth, &c.edge).all.rmse;
    for m in DofMethod::ALL {
        for k in [KernelKind::Seed16, KernelKind::Disk16] {
            let (_, e) = c.gather(k, m, 2.0);
            assert!(
                e.all.rmse < sharp,
                "depth_edge {} {}: {} vs sharp {sharp}",
                m.name(),
                k.name(),
                e.all.rmse
            );
        }
    }
    let occ = case("occluder", 2);
    let sharp = split_error(&occ.frame.rgb, &occ.truth, &occ.edge).all.rmse;
    let (_, naive) = occ.gather(KernelKind::Seed16, DofMethod::Naive, 2.0);
    assert!(
        naive.all.rmse > sharp,
        "the measured finding changed: {naive:?}"
    );
}

/// The blurred-foreground occluder. Scatter-gather with the area-exact foreground opacity
/// (`F = 1`) beats the naive gather at the edge; the talk's `F = 2` over-bleeds. The depth-aware
/// gather bleeds too: on the background side of the edge (sharp pixels the blurred occluder
/// spreads over) it beats the naive gather, which has no bleeding at all (the twin).
#[test]
fn foreground_bleeding_lowers_the_occluder_edge_error() {
    let c = case("occluder", 2);
    let (naive_img, naive) = c.gather(KernelKind::Disk16, DofMethod::Naive, 1.0);
    let (aware_img, _) = c.gather(KernelKind::Disk16, DofMethod::DepthAware, 1.0);
    let (_, sg1) = c.gather(KernelKind::Disk16, DofMethod::ScatterGather, 1.0);
    let (_, sg2) = c.gather(KernelKind::Disk16, DofMethod::ScatterGather, 2.0);
    assert!(sg1.edge.rmse < naive.edge.rmse, "{sg1:?} vs {naive:?}");
    assert!(sg2.edge.rmse > sg1.edge.rmse, "{sg2:?} vs {sg1:?}");
    // Background side: edge pixels whose chief ray hits the background layer (index 1).
    let bg_side: Vec<bool> = c
        .edge
        .iter()
        .zip(&c.pinhole.layer)
        .map(|(&e, &l)| e && l == Some(1))
        .collect();
    let aware_bg = split_error(&aware_img, &c.truth, &bg_side).edge.rmse;
    let naive_bg = split_error(&naive_img, &c.truth, &bg_side).edge.rmse;
    assert!(
        aware_bg < naive_bg,
        "background side: depth-aware {aware_bg} vs naive {naive_bg}"
    );
}

/// The seed's 16 points over-reach: its bokeh is the widest. A uniform disk has `E|k|² = ½`; the
/// seed set's is 0.854, camsim's rim-heavy `disk16` 0.748, a 64-point Poisson set 0.552, so the
/// bokeh RMS radius orders the same way and only the 64-point set is within 10% of the exact one.
#[test]
fn seed16_bokeh_over_reaches_most_and_poisson64_is_near_exact() {
    let c = case("highlights", 1);
    let rows = bokeh_rows(
        &c,
        &[
            KernelKind::Seed16,
            KernelKind::Disk16,
            KernelKind::Poisson(64),
        ],
    );
    let (seed, disk, p64) = (&rows[0], &rows[1], &rows[2]);
    assert!(
        (p64.rms_radius_ratio - 1.0).abs() < 0.1,
        "poisson:64: {p64:?}"
    );
    assert!(seed.rms_radius_ratio > 1.2, "seed16: {seed:?}");
    assert!(
        seed.rms_radius_ratio > disk.rms_radius_ratio
            && disk.rms_radius_ratio > p64.rms_radius_ratio
    );
    assert!(seed.shape_l1 > p64.shape_l1);
    // Energy is conserved by every normalised gather.
    assert!(
        rows.iter().all(|r| (r.energy_ratio - 1.0).abs() < 0.02),
        "{rows:?}"
    );
}

/// Accumulation DoF: a cycled 16-point set stops converging at K = 16 (what is left is its own
/// bias: seed16's is the largest), a low-discrepancy sequence keeps converging.
#[test]
fn accumulation_stops_at_sixteen_for_fixed_sets_and_r2_keeps_converging() {
    let c = case("depth_edge", 2);
    let rows = accumulation_rows(&c, &[4, 16, 32, 64], 2);
    let at = |seq: &str, k: usize| {
        rows.iter()
            .find(|r| r.sequence.starts_with(seq) && r.passes == k)
            .unwrap()
            .error
            .all
            .rmse
    };
    for seq in ["seed16", "disk16"] {
        assert!((at(seq, 64) - at(seq, 16)).abs() < 1e-9, "{seq}");
        assert!((at(seq, 32) - at(seq, 16)).abs() < 1e-9, "{seq}");
    }
    assert!(at("seed16", 64) > at("disk16", 64));
    assert!(at("r2", 64) < 0.5 * at("r2", 16));
    assert!(at("r2", 64) < at("disk16", 64));
    assert!(at("random", 64) < at("random", 4));
}

fn motion_case(name: &str) -> MotionCase {
    MotionCase::new(load(&default_data_dir(), name, 2).unwrap())
}

/// McGuire's reconstruction beats the seed's taps on the moving occluder (it blurs the occluder
/// over the static background); with the soft depth roles swapped (the twin) it does not.
#[test]
fn mcguire_beats_the_seed_on_the_moving_occluder_and_its_twin_does_not() {
    let c = motion_case("moving_occluder");
    let (_, seed) = c.blur(&MotionSettings::new(MotionMethod::Seed));
    let (_, mcguire) = c.blur(&MotionSettings::new(MotionMethod::McGuire));
    let mut twin = MotionSettings::new(MotionMethod::McGuire);
    twin.swap_depth_roles = true;
    let (_, swapped) = c.blur(&twin);
    assert!(
        mcguire.edge.rmse < seed.edge.rmse,
        "{mcguire:?} vs {seed:?}"
    );
    assert!(swapped.edge.rmse > mcguire.edge.rmse);
    // Nothing moves away from the edges: interior pixels are exact for every method.
    assert!(seed.interior.max < 1e-5 && mcguire.interior.max < 1e-5);
}

/// TAA: the uniform history converges (golden-ratio jitter faster than random), the exponential
/// history stops at a floor.
#[test]
fn taa_uniform_history_converges_and_exponential_history_stalls() {
    let c = motion_case("moving_edge");
    let counts = [1, 2, 4, 8, 16, 32, 64];
    let (rows, rates) = taa_rows(&c, &counts, 8, 8);
    let rate = |jitter: &str, history: &str| {
        rates
            .iter()
            .find(|r| r.jitter.starts_with(jitter) && r.history == history)
            .unwrap()
            .slope
    };
    let (random, golden) = (rate("random", "uniform"), rate("golden", "uniform"));
    assert!(
        random < -0.3 && random > -0.9,
        "random-jitter slope {random}"
    );
    assert!(golden < random, "golden {golden} vs random {random}");
    let err = |history: &str, f: usize| {
        rows.iter()
            .find(|r| r.jitter.starts_with("random") && r.history == history && r.frames == f)
            .unwrap()
            .error
            .all
            .rmse
    };
    // Uniform: the last doubling shrinks the error; exponential (α = 0.1): it barely moves.
    assert!(err("uniform", 64) / err("uniform", 32) < 0.85);
    assert!(err(EXPONENTIAL_NAME, 64) / err(EXPONENTIAL_NAME, 32) > 0.85);
}
