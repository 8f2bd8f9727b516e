//! The replicate judge (`papers/replicate-judge.md`) on real Blender 5.0.1 Cycles replicates,
//! read from `data/cycles/replicates/` (rendered by `validation/cycles/regenerate.sh`; no Python
//! here): K = 8 renders at 256 spp each, one seed per render, Blender's default sampling pattern.
//!
//! - `squeezed_polygon` (a pentagon turned 20°, squeeze 1.4, bokeh in front of and behind focus):
//!   the correct set passes at α = 1e-4; the aperture +3 % and blade rotation +5° twins (rendered
//!   by Cycles with the changed camera, judged against the scene) fail through their own
//!   direction. Measured (direction level α/2 over 3 directions, 1.67e-5 each, t on 7 dof):
//!   correct: every |S̄| within its slack (t = 0, p = 1); aperture +3 %: t = 16.8, p = 6.6e-7;
//!   rotation +5°: t = 33.5, p = 5.5e-9. At 64 spp both twins pass (p = 4.5e-5 and 2.5e-5),
//!   at 128 spp they fail narrowly (2.6e-6, 1.2e-5): near the threshold
//!   (`papers/cycles-conventions.md`, "Replicates").
//! - `motion_triangle` (`cycles_motion_triangle`, triangle shutter peak 0.3), exported by the
//!   Cycles exporter version 2, which compensates Cycles' 256-entry shutter table: the correct
//!   set passes (shutter curve S̄ = 0.0006, sd 0.046, t = 0). The twin `uncompensated` is the
//!   version-1 export (the curve as drawn over the open interval; Cycles' table then never
//!   samples the first 3.0 % and last 4.2 % of the shutter, variance −3.9 %): it fails through
//!   the shutter-curve direction only (S̄ = −0.291, t = 54.5, p = 1.8e-10; the previous helper's
//!   set of the same export, other seeds: t = 17.2, p = 5.6e-7), and already at 32 spp
//!   (`papers/cycles-conventions.md`, "The shutter table" and "Replicates").

use camsim::io::{read_exr, sha256_hex};
use camsim::oracle::judge::JudgeOptions;
use camsim::oracle::{
    convert::layered_from_scene,
    image::{ExpectedImage, integrate_image},
    replicates::{Direction, ReplicateVerdict, camera_directions, check_replicates},
};
use camsim::scene::Scene;
use serde_json::Value;
use std::path::{Path, PathBuf};

const ALPHA: f64 = 1e-4;
/// Oracle tolerance: its error enters the judge's slack, so a coarser oracle costs power, never
/// validity; 1e-4 keeps the test's run time to seconds (the CLI tightens it further).
const TOLERANCE: f64 = 1e-4;
/// The directions are fixed weights: their accuracy affects power only.
const DIRECTION_TOLERANCE: f64 = 1e-3;

fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn replicate_sets() -> Value {
    let text = std::fs::read_to_string(repo_path("data/cycles/manifest.json")).unwrap();
    let manifest: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(manifest["blender_version"], "5.0.1");
    manifest["replicates"].clone()
}

/// The K stored replicates of one variant, each checked against its manifest sha256.
fn read_variant(set: &Value, variant: &str) -> Vec<Vec<[f64; 3]>> {
    let files = set["variants"][variant]["files"].as_array().unwrap();
    assert_eq!(files.len(), 8, "{variant}: K = 8 replicates");
    let mut out = Vec::new();
    for f in files {
        let path = repo_path(f["exr"].as_str().unwrap());
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(
            sha256_hex(&bytes),
            f["exr_sha256"].as_str().unwrap(),
            "{} changed since it was rendered (regenerate.sh)",
            path.display()
        );
        let img = read_exr(&path).unwrap();
        let [r, g, b] = ["R", "G", "B"].map(|c| img.channel(c).unwrap());
        out.push(
            (0..img.width * img.height)
                .map(|i| [r[i], g[i], b[i]].map(f64::from))
                .collect(),
        );
    }
    out
}

/// A set's scene, its oracle and the judge's camera directions, computed once for its variants.
struct Judge {
    expected: ExpectedImage,
    directions: Vec<Direction>,
    options: JudgeOptions,
}

fn judge_for(set: &Value) -> Judge {
    let scene_path = repo_path(set["scene"].as_str().unwrap());
    let scene_bytes = std::fs::read(&scene_path).unwrap();
    assert_eq!(
        sha256_hex(&scene_bytes),
        set["scene_sha256"].as_str().unwrap(),
        "{} changed since the replicates were rendered",
        scene_path.display()
    );
    let scene = Scene::from_json_str(std::str::from_utf8(&scene_bytes).unwrap()).unwrap();
    let layered = layered_from_scene(&scene).unwrap();
    let expected = integrate_image(&layered, TOLERANCE);
    let directions = camera_directions(&layered, &expected, DIRECTION_TOLERANCE);
    let spp = set["spp"].as_u64().unwrap() as u32;
    Judge {
        expected,
        directions,
        options: JudgeOptions::new(spp, ALPHA),
    }
}

impl Judge {
    /// Judge one variant of the set against the set's (unchanged) scene.
    fn variant(&self, set: &Value, variant: &str) -> ReplicateVerdict {
        let reps = read_variant(set, variant);
        let v = check_replicates(&self.expected, &self.directions, &reps, &self.options).unwrap();
        eprintln!("{variant}: {}", summary(&v));
        v
    }
}

fn summary(v: &ReplicateVerdict) -> String {
    let dirs: Vec<String> = v
        .directions
        .iter()
        .map(|d| {
            format!(
                "{} S̄ {:.4} sd {:.4} slack {:.4} t {:.2} p {:.2e}",
                d.name, d.mean, d.sd, d.slack, d.t, d.p_value
            )
        })
        .collect();
    format!(
        "passed {}, failing entries {}, direction p {:.2e} (level {:.1e}); {}",
        v.passed,
        v.failing_entries,
        v.direction_p,
        v.direction_level,
        dirs.join(", ")
    )
}

fn direction_p(r: &ReplicateVerdict, name: &str) -> f64 {
    let d = r.directions.iter().find(|d| d.name == name);
    d.unwrap_or_else(|| panic!("no {name} direction: {}", summary(r)))
        .p_value
}

#[test]
fn squeezed_polygon_correct_passes_and_near_threshold_twins_fail() {
    let sets = replicate_sets();
    let set = &sets["squeezed_polygon"];
    assert_eq!(set["spp"], 256);
    let judge = judge_for(set);
    let correct = judge.variant(set, "correct");
    assert!(correct.passed, "{}", summary(&correct));
    let names: Vec<&str> = correct.directions.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(
        names,
        ["aperture radius", "focus distance", "blade rotation"]
    );
    // Each direction's level: α/2 shared by 3 directions.
    let level = ALPHA / 2.0 / 3.0;
    for (variant, direction) in [
        ("aperture_plus_3pct", "aperture radius"),
        ("rotation_plus_5deg", "blade rotation"),
    ] {
        let twin = judge.variant(set, variant);
        assert!(!twin.passed, "{variant}: {}", summary(&twin));
        let p = direction_p(&twin, direction);
        assert!(p < level, "{variant}: {direction} p = {p:.2e}");
        // Near the threshold: not by many orders of magnitude (measured 6.6e-7 and 5.5e-9).
        assert!(p > level * 1e-5, "{variant} is a gross twin: p = {p:.2e}");
    }
}

#[test]
fn motion_triangle_compensated_set_passes_and_the_uncompensated_twin_fails() {
    let sets = replicate_sets();
    let set = &sets["motion_triangle"];
    assert_eq!(set["spp"], 256);
    assert_eq!(set["exporter_version"], "2");
    let judge = judge_for(set);
    let correct = judge.variant(set, "correct");
    assert!(correct.passed, "{}", summary(&correct));
    let names: Vec<&str> = correct.directions.iter().map(|d| d.name.as_str()).collect();
    assert!(names.contains(&"shutter curve"), "{names:?}");
    // The twin: the curve drawn as is over the open interval (exporter version 1). Every entry
    // passes and only the shutter-curve direction rejects, with E S < 0: Cycles' table cuts the
    // ends of the triangle, away from the box.
    let twin = judge.variant(set, "uncompensated");
    assert!(!twin.passed, "{}", summary(&twin));
    assert_eq!(twin.failing_entries, 0, "{}", summary(&twin));
    let level = ALPHA / 2.0 / names.len() as f64;
    let shutter = twin
        .directions
        .iter()
        .find(|d| d.name == "shutter curve")
        .unwrap();
    assert!(
        shutter.p_value < level && shutter.mean < 0.0,
        "{}",
        summary(&twin)
    );
    // Near the threshold, like the polygon twins (not by many orders of magnitude). Measured
    // 1.6e-10 against the level 1.7e-5 since the oracle's pixels here are proven (oblique closed
    // form, `papers/layered-oracle.md` §4): its error no longer widens the slack.
    assert!(
        shutter.p_value > level * 1e-6,
        "a gross twin: {}",
        summary(&twin)
    );
    for d in twin.directions.iter().filter(|d| d.name != "shutter curve") {
        assert!(d.p_value > 0.01, "{}", summary(&twin));
    }
}
