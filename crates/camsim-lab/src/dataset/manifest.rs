//! Manifests: the per-item entry (`items/<id>/item.json`, written last, the commit marker of a
//! finished item), the dataset header (`dataset.json`) and the dataset manifest (`manifest.json`).
//!
//! Nothing here records a time, a host, a thread count or a shard: a dataset built in shards and
//! merged has byte-identical manifests to one built in one go.

use super::DatasetError;
use super::spec::DatasetSpec;
use camsim::io::sha256_file;
use camsim::io::write_bytes_atomic;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Format version of `dataset.json`, `item.json` and `manifest.json`.
pub const MANIFEST_FORMAT_VERSION: u32 = 1;

/// Name of the header file.
pub const HEADER_FILE: &str = "dataset.json";
/// Name of the manifest file.
pub const MANIFEST_FILE: &str = "manifest.json";
/// Folder of the items.
pub const ITEMS_DIR: &str = "items";
/// Name of an item's entry (its commit marker).
pub const ITEM_FILE: &str = "item.json";
/// Name of a failed item's record.
pub const FAILURE_FILE: &str = "failure.json";

/// `dataset.json`: what a folder holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Always `"camsim-dataset"`.
    pub format: String,
    /// [`MANIFEST_FORMAT_VERSION`].
    pub format_version: u32,
    /// SHA-256 of the resolved spec's canonical JSON.
    pub spec_sha256: String,
    /// Number of items the spec defines.
    pub item_count: u64,
    /// The resolved spec (base scene inline).
    pub spec: DatasetSpec,
}

/// One output file of an item.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileEntry {
    /// Path relative to the dataset folder, `/`-separated (`items/000042/render.exr`).
    pub path: String,
    /// Output kind: `scene`, `render`, `pinhole`, `defocus`, `oracle`, `preview`; a key of the
    /// manifest's `conventions` table, which gives each channel's meaning.
    pub kind: String,
    /// SHA-256 of the file's bytes, lower-case hex.
    pub sha256: String,
    /// File size, bytes.
    pub size_bytes: u64,
    /// Channel names in the file.
    pub channels: Vec<String>,
}

/// The oracle's settings and convergence for one item.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OracleInfo {
    /// Relative tolerance of the integrals.
    pub tolerance: f64,
}

/// An item's manifest entry (`item.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ItemEntry {
    /// Zero-padded index, the folder name.
    pub id: String,
    /// Item index.
    pub index: u64,
    /// The dataset's spec hash (an entry from another dataset is never taken for this one's).
    pub spec_sha256: String,
    /// Every parameter value of the item (sweeps, draws, `render.seed`).
    pub parameters: BTreeMap<String, Value>,
    /// Render seed.
    pub seed: u64,
    /// SHA-256 of the item's scene's canonical JSON (`camsim::io::scene_sha256`; not the bytes of
    /// `scene.json`).
    pub scene_sha256: String,
    /// Samples per pixel and sampler of the render.
    pub spp: u32,
    /// Sampler name.
    pub sampler: String,
    /// camsim version that built the item.
    pub camsim_version: String,
    /// Git revision of camsim's source tree, if known.
    pub git_revision: Option<String>,
    /// Oracle settings, when the item has oracle output.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oracle: Option<OracleInfo>,
    /// Every output file.
    pub files: Vec<FileEntry>,
}

/// A failed item (`items/<id>/failure.json`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailedItem {
    /// Zero-padded index.
    pub id: String,
    /// Item index.
    pub index: u64,
    /// Spec hash.
    pub spec_sha256: String,
    /// What went wrong.
    pub error: String,
}

/// `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Always `"camsim-dataset-manifest"`.
    pub format: String,
    /// [`MANIFEST_FORMAT_VERSION`].
    pub format_version: u32,
    /// The spec's `name`.
    pub name: String,
    /// SHA-256 of the resolved spec (equal to `dataset.json`'s).
    pub spec_sha256: String,
    /// Number of items the spec defines.
    pub item_count: u64,
    /// Number of finished items listed below.
    pub items_present: u64,
    /// Whether every item is present.
    pub complete: bool,
    /// Output kind → channel → convention.
    pub conventions: BTreeMap<String, BTreeMap<String, String>>,
    /// Finished items, by index.
    pub items: Vec<ItemEntry>,
    /// Items whose last attempt failed, by index.
    pub failed: Vec<FailedItem>,
}

/// Pretty JSON with a trailing newline, written atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), DatasetError> {
    let mut text = serde_json::to_string_pretty(value).expect("manifests serialize");
    text.push('\n');
    write_bytes_atomic(path, text.as_bytes()).map_err(|e| DatasetError::io(path, e))
}

/// Read and parse a JSON file; `Ok(None)` if it does not exist.
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Option<T>, DatasetError> {
    match std::fs::read_to_string(path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| DatasetError::io(path, format!("not a valid camsim file: {e}"))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(DatasetError::io(path, e)),
    }
}

/// fsync a folder, so that the renames inside it survive a power loss.
pub fn sync_dir(dir: &Path) -> Result<(), DatasetError> {
    std::fs::File::open(dir)
        .and_then(|f| f.sync_all())
        .map_err(|e| DatasetError::io(dir, e))
}

impl Header {
    /// The header of a spec.
    #[must_use]
    pub fn new(spec: &DatasetSpec, item_count: u64) -> Self {
        Header {
            format: "camsim-dataset".into(),
            format_version: MANIFEST_FORMAT_VERSION,
            spec_sha256: spec.sha256(),
            item_count,
            spec: spec.clone(),
        }
    }

    /// Read `DIR/dataset.json`; a folder error if it is missing or not a camsim header.
    pub fn read(dir: &Path) -> Result<Self, DatasetError> {
        let path = dir.join(HEADER_FILE);
        let h: Header = read_json(&path)
            .map_err(|e| DatasetError::folder(dir, e.to_string()))?
            .ok_or_else(|| {
                DatasetError::folder(dir, format!("not a camsim dataset (no {HEADER_FILE})"))
            })?;
        if h.format != "camsim-dataset" || h.format_version != MANIFEST_FORMAT_VERSION {
            return Err(DatasetError::folder(
                dir,
                format!(
                    "{HEADER_FILE} is format {} version {}, this camsim reads camsim-dataset \
                     version {MANIFEST_FORMAT_VERSION}",
                    h.format, h.format_version
                ),
            ));
        }
        if h.spec.sha256() != h.spec_sha256 {
            return Err(DatasetError::folder(
                dir,
                format!(
                    "{HEADER_FILE}: the stored spec does not hash to its spec_sha256 (edited or corrupt)"
                ),
            ));
        }
        Ok(h)
    }
}

/// Folder of item `id` inside `dir`.
#[must_use]
pub fn item_dir(dir: &Path, id: &str) -> PathBuf {
    dir.join(ITEMS_DIR).join(id)
}

/// Every file under `dir`, as `/`-separated paths after `rel`, sorted.
pub(crate) fn walk_files(dir: &Path, rel: &str, out: &mut Vec<String>) -> Result<(), DatasetError> {
    let mut list: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| DatasetError::io(dir, e))?
        .filter_map(Result::ok)
        .collect();
    list.sort_by_key(|d| d.file_name());
    for d in list {
        let name = d.file_name().to_string_lossy().into_owned();
        let r = if rel.is_empty() {
            name
        } else {
            format!("{rel}/{name}")
        };
        if d.file_type().is_ok_and(|t| t.is_dir()) {
            walk_files(&d.path(), &r, out)?;
        } else {
            out.push(r);
        }
    }
    Ok(())
}

/// Files in a finished item's folder that its entry does not list (dataset-relative,
/// `/`-separated): `verify` reports each as extra, and a resume, which rebuilds only broken
/// items, would leave them there for good.
pub fn stray_files(dir: &Path, entry: &ItemEntry) -> Result<Vec<String>, DatasetError> {
    let rel = format!("{ITEMS_DIR}/{}", entry.id);
    let mut all = Vec::new();
    walk_files(&item_dir(dir, &entry.id), &rel, &mut all)?;
    let entry_file = format!("{rel}/{ITEM_FILE}");
    Ok(all
        .into_iter()
        .filter(|f| *f != entry_file && !entry.files.iter().any(|e| e.path == *f))
        .collect())
}

/// Why an item on disk is not (or no longer) a finished one.
#[derive(Debug, Clone, PartialEq)]
pub enum ItemState {
    /// Finished: the entry parses, belongs to this spec and index, and every file matches.
    Finished(Box<ItemEntry>),
    /// Nothing there (or only a half-written attempt: no entry).
    Absent,
    /// An entry exists but does not hold: the reason.
    Broken(String),
}

/// Check item `index` of the dataset with spec hash `spec_sha256` in `dir`, re-hashing its files.
#[must_use]
pub fn check_item(dir: &Path, id: &str, index: u64, spec_sha256: &str) -> ItemState {
    let entry_path = item_dir(dir, id).join(ITEM_FILE);
    let entry: ItemEntry = match read_json(&entry_path) {
        Ok(Some(e)) => e,
        Ok(None) => return ItemState::Absent,
        Err(e) => return ItemState::Broken(e.to_string()),
    };
    if entry.spec_sha256 != spec_sha256 || entry.index != index || entry.id != id {
        return ItemState::Broken(format!(
            "{}: belongs to another dataset or item",
            entry_path.display()
        ));
    }
    match check_files(dir, &entry.files).into_iter().next() {
        Some(problem) => ItemState::Broken(problem),
        None => ItemState::Finished(Box::new(entry)),
    }
}

/// Every problem with the listed files: missing, truncated or grown, or different bytes.
#[must_use]
pub fn check_files(dir: &Path, files: &[FileEntry]) -> Vec<String> {
    let mut out = Vec::new();
    for f in files {
        let p = dir.join(&f.path);
        match sha256_file(&p) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                out.push(format!("{}: missing", f.path));
            }
            Err(e) => out.push(format!("{}: unreadable: {e}", f.path)),
            Ok((_, size)) if size != f.size_bytes => out.push(format!(
                "{}: {} bytes, manifest says {} ({})",
                f.path,
                size,
                f.size_bytes,
                if size < f.size_bytes {
                    "truncated"
                } else {
                    "grown"
                }
            )),
            Ok((sha, _)) if sha != f.sha256 => out.push(format!(
                "{}: corrupt: sha256 {sha}, manifest says {}",
                f.path, f.sha256
            )),
            Ok(_) => {}
        }
    }
    out
}

/// Every finished item entry and failure record in `dir` (not re-hashed), by index.
pub fn scan_items(
    dir: &Path,
    spec_sha256: &str,
) -> Result<(Vec<ItemEntry>, Vec<FailedItem>), DatasetError> {
    let items = dir.join(ITEMS_DIR);
    let mut entries = Vec::new();
    let mut failed = Vec::new();
    let list = match std::fs::read_dir(&items) {
        Ok(l) => l,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((entries, failed)),
        Err(e) => return Err(DatasetError::io(&items, e)),
    };
    for d in list {
        let d = d.map_err(|e| DatasetError::io(&items, e))?;
        let path = d.path();
        if let Ok(Some(e)) = read_json::<ItemEntry>(&path.join(ITEM_FILE)) {
            if e.spec_sha256 == spec_sha256 {
                entries.push(e);
            }
        } else if let Ok(Some(f)) = read_json::<FailedItem>(&path.join(FAILURE_FILE))
            && f.spec_sha256 == spec_sha256
        {
            failed.push(f);
        }
    }
    entries.sort_by_key(|e| e.index);
    failed.sort_by_key(|f| f.index);
    Ok((entries, failed))
}

impl Manifest {
    /// The manifest of the items present.
    #[must_use]
    pub fn new(header: &Header, items: Vec<ItemEntry>, failed: Vec<FailedItem>) -> Self {
        let n = items.len() as u64;
        Manifest {
            format: "camsim-dataset-manifest".into(),
            format_version: MANIFEST_FORMAT_VERSION,
            name: header.spec.name.clone(),
            spec_sha256: header.spec_sha256.clone(),
            item_count: header.item_count,
            items_present: n,
            complete: n == header.item_count,
            conventions: super::outputs::conventions(),
            items,
            failed,
        }
    }

    /// Scan `dir` and write its manifest.
    pub fn rebuild(dir: &Path, header: &Header) -> Result<Self, DatasetError> {
        let (items, failed) = scan_items(dir, &header.spec_sha256)?;
        let m = Manifest::new(header, items, failed);
        write_json(&dir.join(MANIFEST_FILE), &m)?;
        sync_dir(dir)?;
        Ok(m)
    }
}
