//! camsim's renderer against the stored Mitsuba 3.9.1 references of the same scenes (exported by
//! `camsim export mitsuba`): per-pixel, per-channel z = (camsim − Mitsuba)/√(var_camsim + var_Mitsuba)
//! with both variances of the mean (camsim's estimator; Mitsuba's from 32 independent batches)
//! plus an f32-rounding floor of 4e-6 relative.
//! Verdict as in Mitsuba's own render tests: pass when ≥ 99.75 % of pixels are within the
//! Šidák-corrected threshold (family α = 1e-4 over all pixel-channels); globally, the mean z² over
//! pixel-channels with sampling noise is ≈ 1 (the more powerful check).
//! Framings: `mitsuba_conventions` and `mitsuba_dof_layers` physical (exported fov from v);
//! `mitsuba_checker` and `mitsuba_dof_mixed` focal_length (fov from f).
//! Power twins: camsim's render with the aperture doubled (radius taken for diameter), with the
//! framing swapped, or turned upside down fails the per-pixel rule. A 5 % aperture error passes the
//! per-pixel rule at these spp but is caught by the global mean z² over noisy pixel-channels
//! (≈ 1.03–1.06 when right, 1.35–2.06 with the error, ceiling 1.2). The conventions scene is left
//! out of the global check: its tiny emitters make z far from Gaussian (mean z² ≈ 1.7).

// One copy of the helpers, shared with the library's own Mitsuba tests (tests/ at the root).
use crate::mitsuba_common;

use camsim::oracle::pair::PairVerdict;
use camsim_lab::validate::mitsuba::REQUIRED_PASS_FRACTION;
use camsim_lab::validate::reference::{COMPARE_SEED, COMPARE_SPP, compare_with_reference};
use mitsuba_common::repo_path;

/// Scale the scene's aperture diameter.
fn widen(json: &mut serde_json::Value, scale: f64) {
    mitsuba_common::widen_aperture(json, scale);
}

fn compare(name: &str, patch: impl Fn(&mut serde_json::Value)) -> PairVerdict {
    let text = std::fs::read_to_string(repo_path(&format!("data/scenes/{name}.json"))).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    patch(&mut json);
    let exr = repo_path(&format!("data/mitsuba/{name}.exr"));
    compare_with_reference(&json.to_string(), &exr, COMPARE_SPP, COMPARE_SEED, 1e-4).unwrap()
}

fn assert_passes(name: &str) {
    let v = compare(name, |_| {});
    eprintln!(
        "{name}: pass fraction {:.5}, mean z² {:.4}",
        v.verdict.pass_fraction, v.mean_z2_noisy
    );
    assert!(
        v.verdict.pass_fraction >= REQUIRED_PASS_FRACTION,
        "{name}: {:.4} of pixels within |z| ≤ {:.2}, mean z² {:.3}",
        v.verdict.pass_fraction,
        v.verdict.z_threshold,
        v.mean_z2_noisy
    );
}

#[test]
fn camsim_matches_mitsuba_on_the_conventions_scene() {
    assert_passes("mitsuba_conventions");
}

#[test]
fn camsim_matches_mitsuba_on_the_checkerboard_scene() {
    assert_passes("mitsuba_checker");
}

#[test]
fn camsim_matches_mitsuba_on_the_layered_dof_scene() {
    assert_passes("mitsuba_dof_layers");
}

#[test]
fn camsim_matches_mitsuba_on_the_mixed_dof_scene() {
    assert_passes("mitsuba_dof_mixed");
}

/// The pixel verdict fails a render with `patch` applied to camsim's scene.
fn assert_rejects(name: &str, what: &str, patch: impl Fn(&mut serde_json::Value)) {
    let v = compare(name, patch);
    assert!(
        v.verdict.pass_fraction < REQUIRED_PASS_FRACTION,
        "{name}: {what} passed ({:.4} of pixels, mean z² {:.3})",
        v.verdict.pass_fraction,
        v.mean_z2_noisy
    );
}

/// Ceiling on the mean z² of scenes without rare-hit emitters: Mitsuba's variance comes from 32
/// batches, so E[z²] ≤ 31/29 ≈ 1.07, and the mean over ≥ 10³ noisy channels scatters by ≲ 0.04.
const MAX_MEAN_Z2: f64 = 1.2;

#[test]
fn global_mean_z2_is_one_and_catches_a_five_percent_aperture_error() {
    for name in ["mitsuba_checker", "mitsuba_dof_layers", "mitsuba_dof_mixed"] {
        let v = compare(name, |_| {});
        assert!(
            v.mean_z2_noisy < MAX_MEAN_Z2 && v.mean_z2_noisy > 0.8,
            "{name}: {}",
            v.mean_z2_noisy
        );
    }
    for name in ["mitsuba_dof_layers", "mitsuba_dof_mixed"] {
        let v = compare(name, |j| widen(j, 1.05));
        eprintln!(
            "{name} with a 5% wider aperture: mean z² {:.3}",
            v.mean_z2_noisy
        );
        assert!(
            v.mean_z2_noisy >= MAX_MEAN_Z2,
            "{name}: 5% aperture error, mean z² {}",
            v.mean_z2_noisy
        );
    }
}

#[test]
fn power_twin_radius_for_diameter_fails() {
    for name in ["mitsuba_dof_layers", "mitsuba_dof_mixed"] {
        assert_rejects(name, "a doubled aperture", |j| widen(j, 2.0));
    }
}

#[test]
fn power_twin_swapped_framing_fails() {
    assert_rejects("mitsuba_dof_layers", "focal_length framing", |j| {
        j["camera"]["framing"] = "focal_length".into()
    });
    assert_rejects("mitsuba_dof_mixed", "physical framing", |j| {
        j["camera"]["framing"] = "physical".into()
    });
}

#[test]
fn power_twin_mirrored_image_fails() {
    // up = −y turns the picture by 180°, a stand-in for a mirrored axis convention.
    assert_rejects("mitsuba_dof_mixed", "a flipped camera", |j| {
        j["camera"]["up"] = serde_json::json!([0, -1, 0])
    });
}
