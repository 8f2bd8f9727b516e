//! The stored Mitsuba references' manifest: each reference's EXR and scene file with its sha256.

use camsim::io::sha256_hex;
use std::path::Path;

/// The manifest's path under the data root.
pub const MANIFEST: &str = "data/mitsuba/manifest.json";

/// Verify every sha256 in [`MANIFEST`] under `data_root` (files named relative to it); returns
/// the number of files checked, or the first mismatch.
pub fn check_manifest(data_root: &Path) -> Result<usize, String> {
    let path = data_root.join(MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let m: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let refs = m["references"]
        .as_object()
        .ok_or("manifest has no references")?;
    let mut checked = 0;
    for (name, r) in refs {
        for (file, hash) in [("exr", "exr_sha256"), ("scene", "scene_sha256")] {
            let rel = r[file].as_str().ok_or(format!("{name}: no {file}"))?;
            let bytes = std::fs::read(data_root.join(rel)).map_err(|e| format!("{rel}: {e}"))?;
            if Some(sha256_hex(&bytes).as_str()) != r[hash].as_str() {
                return Err(format!(
                    "{name}: {rel} does not match its sha256 in the manifest"
                ));
            }
            checked += 1;
        }
    }
    Ok(checked)
}
