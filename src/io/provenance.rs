//! Whether an existing file may be replaced by an output: the guard behind "no command ever
//! overwrites a file it did not create". camsim marks the binary files it writes (the EXR
//! `software` attribute and `camsim/` text attributes; a PNG `Software` text chunk). Text files
//! carry no mark, so a text output replaces only a file of its own kind: a JSON object with the
//! same top-level keys, or any other text with the same first line.
//!
//! The library replaces by default ([`ReplacePolicy::Always`]); the `camsim` command line sets
//! [`ReplacePolicy::OnlyCamsimFiles`] unless it is given `--force`.

use std::io::Read;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// What [`super::write_atomic`] does when its target already exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplacePolicy {
    /// Replace any existing file (the library default).
    Always,
    /// Replace only a file camsim wrote (module docs); refuse any other with
    /// [`super::IoError::WouldReplace`].
    OnlyCamsimFiles,
}

static ONLY_CAMSIM: AtomicBool = AtomicBool::new(false);

/// Set the process-wide [`ReplacePolicy`] of every atomic write.
pub fn set_replace_policy(policy: ReplacePolicy) {
    ONLY_CAMSIM.store(policy == ReplacePolicy::OnlyCamsimFiles, Ordering::Relaxed);
}

/// The process-wide [`ReplacePolicy`].
#[must_use]
pub(crate) fn replace_policy() -> ReplacePolicy {
    if ONLY_CAMSIM.load(Ordering::Relaxed) {
        ReplacePolicy::OnlyCamsimFiles
    } else {
        ReplacePolicy::Always
    }
}

/// Why `existing` may not be replaced by `new` (a finished temp file of the output), or `None`
/// when it may: it does not exist, or camsim wrote it (module docs).
pub(crate) fn why_not_replaceable(existing: &Path, new: &Path) -> Option<String> {
    let old_head = head(existing, 8)?;
    let new_head = head(new, 8).unwrap_or_default();
    if old_head.starts_with(&super::exr_io::EXR_MAGIC) {
        return (!camsim_exr(existing)).then(|| "an OpenEXR file camsim did not write".into());
    }
    if old_head.starts_with(PNG_MAGIC) {
        return (!camsim_png(existing)).then(|| "a PNG image camsim did not write".into());
    }
    if new_head.starts_with(&super::exr_io::EXR_MAGIC) || new_head.starts_with(PNG_MAGIC) {
        return Some("not an image camsim wrote".into());
    }
    same_text_kind(existing, new)
}

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

/// The PNG `Software` text chunk camsim writes.
pub(crate) const PNG_SOFTWARE: &str = "camsim";

fn head(path: &Path, n: u64) -> Option<Vec<u8>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(n).read_to_end(&mut bytes))
        .ok()?;
    Some(bytes)
}

fn camsim_exr(path: &Path) -> bool {
    let Ok(meta) = exr::meta::MetaData::read_from_file(path, false) else {
        return false;
    };
    meta.headers.iter().any(|h| {
        let a = &h.own_attributes;
        let software = a.software_name.as_ref().map(ToString::to_string);
        software.is_some_and(|s| s.starts_with("camsim"))
            || a.other.keys().any(|k| k.to_string().starts_with("camsim/"))
    })
}

fn camsim_png(path: &Path) -> bool {
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let Ok(reader) = png::Decoder::new(std::io::BufReader::new(file)).read_info() else {
        return false;
    };
    reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .any(|t| t.keyword == "Software" && t.text.starts_with(PNG_SOFTWARE))
}

/// Text files: JSON objects with the same top-level keys, or the same first line.
fn same_text_kind(existing: &Path, new: &Path) -> Option<String> {
    let (Ok(old), Ok(new)) = (
        std::fs::read_to_string(existing),
        std::fs::read_to_string(new),
    ) else {
        return Some("not a text file of the kind camsim writes here".into());
    };
    if let (Some(a), Some(b)) = (json_keys(&old), json_keys(&new)) {
        return (a != b).then(|| "a JSON file with other keys than camsim writes here".into());
    }
    let first = |s: &str| s.lines().next().unwrap_or("").to_owned();
    (first(&old) != first(&new))
        .then(|| "a text file whose first line is not the one camsim writes here".into())
}

fn json_keys(text: &str) -> Option<Vec<String>> {
    let value: serde_json::Value = serde_json::from_str(text).ok()?;
    let mut keys: Vec<String> = value.as_object()?.keys().cloned().collect();
    keys.sort();
    Some(keys)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("camsim-provenance-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn text_is_replaced_only_by_its_own_kind() {
        let d = dir();
        let (old, new) = (d.join("old.json"), d.join("new.json"));
        std::fs::write(&old, r#"{"a": 1, "b": [2]}"#).unwrap();
        std::fs::write(&new, r#"{"b": 3, "a": 0}"#).unwrap();
        assert_eq!(why_not_replaceable(&old, &new), None);
        // Power twin: a scene (other keys) and a CSV with another header are refused.
        std::fs::write(&old, r#"{"format": 2, "camera": {}}"#).unwrap();
        assert!(why_not_replaceable(&old, &new).is_some());
        std::fs::write(&old, "notes\nkeep me\n").unwrap();
        std::fs::write(&new, "t\n0.5\n").unwrap();
        assert!(why_not_replaceable(&old, &new).is_some());
        std::fs::write(&old, "t\n0.25\n").unwrap();
        assert_eq!(why_not_replaceable(&old, &new), None);
        assert_eq!(why_not_replaceable(&d.join("absent"), &new), None);
        let _ = std::fs::remove_dir_all(&d);
    }
}
