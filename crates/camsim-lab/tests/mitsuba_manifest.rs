//! The stored Mitsuba references and their manifest: every hash matches, the versions are pinned.

// One copy of the helpers, shared with the library's own Mitsuba tests (tests/ at the root).
use crate::mitsuba_common;

use camsim_lab::validate::reference::check_manifest;
use mitsuba_common::repo_path;
use serde_json::Value;

fn manifest() -> Value {
    let text = std::fs::read_to_string(repo_path("data/mitsuba/manifest.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn manifest_hashes_match_every_stored_file() {
    let m = manifest();
    let refs = m["references"].as_object().unwrap();
    assert!(refs.len() >= 4, "expected at least four references");
    // camsim's check: every EXR and scene file of every reference.
    assert_eq!(check_manifest(&repo_path("")), Ok(2 * refs.len()));
}

/// A copy of the manifest and every file it names under a fresh data root, so that a twin can
/// corrupt one file without touching the repository.
fn copy_of_references(tag: &str) -> std::path::PathBuf {
    let root = repo_path(&format!("target/tmp/manifest-twin-{tag}"));
    let _ = std::fs::remove_dir_all(&root);
    let copy = |rel: &str| {
        let dst = root.join(rel);
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        std::fs::copy(repo_path(rel), dst).unwrap();
    };
    copy("data/mitsuba/manifest.json");
    for r in manifest()["references"].as_object().unwrap().values() {
        copy(r["exr"].as_str().unwrap());
        copy(r["scene"].as_str().unwrap());
    }
    root
}

#[test]
fn twin_check_manifest_refuses_one_flipped_bit_in_each_kind_of_file() {
    let m = manifest();
    let (name, r) = m["references"].as_object().unwrap().iter().next().unwrap();
    for file in ["exr", "scene"] {
        let root = copy_of_references(file);
        assert_eq!(
            check_manifest(&root),
            Ok(2 * m["references"].as_object().unwrap().len()),
            "the untouched copy passes"
        );
        let rel = r[file].as_str().unwrap();
        let mut bytes = std::fs::read(root.join(rel)).unwrap();
        let middle = bytes.len() / 2;
        bytes[middle] ^= 1;
        std::fs::write(root.join(rel), bytes).unwrap();
        let err = check_manifest(&root).expect_err("one flipped bit must fail the manifest");
        assert!(err.contains(rel) && err.contains(name.as_str()), "{err}");
        // A missing file is refused too, naming it.
        std::fs::remove_file(root.join(rel)).unwrap();
        assert!(check_manifest(&root).unwrap_err().contains(rel));
        std::fs::remove_dir_all(&root).unwrap();
    }
}

#[test]
fn manifest_records_versions_and_sampling() {
    let m = manifest();
    assert_eq!(m["mitsuba_version"], "3.9.1");
    assert_eq!(m["variant"], "scalar_rgb");
    assert_eq!(m["exporter_version"], camsim::export::EXPORTER_VERSION);
    assert!(m["spp"].as_u64().unwrap() >= 1024);
    assert!(m["batches"].as_u64().unwrap() >= 16);
    // Stored data stays small (tens of MB at most).
    let total: u64 = std::fs::read_dir(repo_path("data/mitsuba"))
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    assert!(total < 20_000_000, "data/mitsuba is {total} bytes");
}

#[test]
fn validate_group_passes_on_the_stored_artefacts() {
    let report = camsim_lab::validate::run(&camsim_lab::validate::ValidateOptions {
        groups: vec!["mitsuba".into()],
        data_root: repo_path(""),
        ..Default::default()
    });
    assert_eq!(report.checks.len(), 10);
    for r in &report.checks {
        assert!(r.passed, "{}: {} ({})", r.name, r.statistic, r.detail);
        eprintln!(
            "{}: {} ≤ {} — {}",
            r.name, r.statistic, r.threshold, r.detail
        );
    }
}
