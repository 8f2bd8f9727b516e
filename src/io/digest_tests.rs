//! The scene hash is named for what it is: the SHA-256 of the scene's canonical JSON, which never
//! matches `sha256sum` of the file (issue 26).

use crate::io::{SCENE_HASH_NAME, scene_sha256, sha256_hex};
use crate::scene::SceneFile;
use std::path::Path;

#[test]
fn scene_hash_is_of_the_canonical_json_not_the_file() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/example.json");
    let bytes = std::fs::read(&path).unwrap();
    let file = SceneFile::from_json_str(std::str::from_utf8(&bytes).unwrap()).unwrap();
    let canonical = serde_json::to_string(&file).unwrap();
    assert_eq!(scene_sha256(&file), sha256_hex(canonical.as_bytes()));
    assert_ne!(
        scene_sha256(&file),
        sha256_hex(&bytes),
        "the hash is not sha256sum's"
    );
}

#[test]
fn no_doc_or_message_calls_it_the_hash_of_the_scene_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    for dir in [
        "docs",
        "src/io",
        "src/oracle",
        "crates/camsim-cli/src/cli",
        "crates/camsim-lab/src/dataset",
    ] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            files.push(e.unwrap().path());
        }
    }
    // This file names the wrong phrases to look for them.
    for path in files
        .iter()
        .filter(|p| p.is_file() && !p.ends_with(file!()))
    {
        let text = std::fs::read_to_string(path).unwrap().to_lowercase();
        for wrong in ["sha-256 of the scene file", "sha256 of the scene file"] {
            assert!(!text.contains(wrong), "{}: says {wrong:?}", path.display());
        }
    }
    let oracle_doc = std::fs::read_to_string(root.join("docs/oracle.md")).unwrap();
    assert!(oracle_doc.contains(SCENE_HASH_NAME));
}
