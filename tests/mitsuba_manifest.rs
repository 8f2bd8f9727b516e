//! The stored Mitsuba references and their manifest: every hash matches, the versions are pinned.

mod mitsuba_common;

use camsim::io::sha256_hex;
use camsim::validate::reference::check_manifest;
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
    assert_eq!(check_manifest(&repo_path("")), Ok(2 * refs.len()));
    for (name, r) in refs {
        for (file, hash) in [("exr", "exr_sha256"), ("scene", "scene_sha256")] {
            let path = r[file].as_str().unwrap();
            let bytes = std::fs::read(repo_path(path)).unwrap();
            assert_eq!(
                sha256_hex(&bytes),
                r[hash].as_str().unwrap(),
                "{name}: {path} changed"
            );
            // Power twin: one flipped bit must change the hash.
            let mut flipped = bytes.clone();
            flipped[bytes.len() / 2] ^= 1;
            assert_ne!(sha256_hex(&flipped), r[hash].as_str().unwrap());
        }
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
    let mut rows = Vec::new();
    camsim::validate::mitsuba::mitsuba(&mut rows, &repo_path(""));
    assert_eq!(rows.len(), 8);
    for r in &rows {
        assert!(r.passed, "{}: {} ({})", r.name, r.statistic, r.detail);
        eprintln!(
            "{}: {} ≤ {} — {}",
            r.name, r.statistic, r.threshold, r.detail
        );
    }
}
