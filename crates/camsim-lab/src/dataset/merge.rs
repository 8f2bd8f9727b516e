//! `camsim dataset merge DIR... --out DIR`: join shard folders of one spec into one dataset.
//!
//! Every input must hold the same spec (by hash). Each finished item is checked against its own
//! entry (sha256 and size of every file) before it is copied; a corrupt input item is reported
//! and not copied. The same item in two inputs must be byte-identical (it always is when both
//! were built from the same spec by the same camsim). Copies are atomic and the item's entry is
//! written last, as in a build, so an interrupted merge resumes like a build. `--out` may be one
//! of the inputs (refresh a folder that several shards wrote into).

use super::DatasetError;
use super::build::prepare_folder;
use super::manifest::{
    Header, ITEM_FILE, ItemEntry, ItemState, Manifest, check_files, check_item, item_dir,
    scan_items, sync_dir,
};
use camsim::io::sha256_file;
use camsim::io::{write_atomic, write_bytes_atomic};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a merge did.
#[derive(Debug, Clone)]
pub struct MergeReport {
    /// Items copied into the output.
    pub copied: u64,
    /// Items already in the output (identical), not copied.
    pub already_present: u64,
    /// Problems: conflicting duplicates, corrupt input items, failed copies.
    pub problems: Vec<String>,
    /// The output's manifest.
    pub manifest: Manifest,
}

/// Merge `inputs` into `out`. `Err` for bad input (a folder that is not a dataset, or holds
/// another spec); item-level problems are in the report.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeReport, DatasetError> {
    let Some(first) = inputs.first() else {
        return Err(DatasetError::folder(
            out,
            "merge needs at least one input folder",
        ));
    };
    let header = Header::read(first)?;
    for d in &inputs[1..] {
        let h = Header::read(d)?;
        if h.spec_sha256 != header.spec_sha256 {
            return Err(DatasetError::folder(
                d,
                format!(
                    "holds another spec's dataset (spec sha256 {}) than {} (spec sha256 {})",
                    h.spec_sha256,
                    first.display(),
                    header.spec_sha256
                ),
            ));
        }
    }
    prepare_folder(out, &header)?;
    let out_canon = out.canonicalize().map_err(|e| DatasetError::io(out, e))?;

    // index → (entry, source folder); the first input that has an item provides it.
    let mut chosen: BTreeMap<u64, (ItemEntry, PathBuf)> = BTreeMap::new();
    let mut problems = Vec::new();
    for d in inputs {
        let (entries, _) = scan_items(d, &header.spec_sha256)?;
        for e in entries {
            match chosen.get(&e.index) {
                None => {
                    chosen.insert(e.index, (e, d.clone()));
                }
                Some((have, src)) if !same_files(have, &e) => problems.push(format!(
                    "item {}: {} and {} hold different files; kept the first",
                    e.id,
                    src.display(),
                    d.display()
                )),
                Some(_) => {}
            }
        }
    }

    let results: Vec<Result<bool, String>> = chosen
        .par_iter()
        .map(|(&index, (entry, src))| {
            let src_is_out = src.canonicalize().is_ok_and(|c| c == out_canon);
            match check_item(out, &entry.id, index, &header.spec_sha256) {
                ItemState::Finished(have) if same_files(&have, entry) => return Ok(false),
                ItemState::Finished(_) | ItemState::Broken(_) if src_is_out => {
                    return Err(format!("item {}: broken in the output folder", entry.id));
                }
                _ => {}
            }
            copy_item(src, out, entry).map(|()| true)
        })
        .collect();
    let mut copied = 0;
    let mut already_present = 0;
    for r in results {
        match r {
            Ok(true) => copied += 1,
            Ok(false) => already_present += 1,
            Err(m) => problems.push(m),
        }
    }
    let manifest = Manifest::rebuild(out, &header)?;
    Ok(MergeReport {
        copied,
        already_present,
        problems,
        manifest,
    })
}

fn same_files(a: &ItemEntry, b: &ItemEntry) -> bool {
    a.files == b.files && a.scene_sha256 == b.scene_sha256
}

/// Check an input item, copy its files atomically, check the copies, then write its entry.
fn copy_item(src: &Path, out: &Path, entry: &ItemEntry) -> Result<(), String> {
    if let Some(p) = check_files(src, &entry.files).into_iter().next() {
        return Err(format!(
            "item {} in {}: {p}; not copied",
            entry.id,
            src.display()
        ));
    }
    let dir = item_dir(out, &entry.id);
    let io = |p: &Path, e: &dyn std::fmt::Display| format!("{}: {e}", p.display());
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| io(&dir, &e))?;
    }
    std::fs::create_dir_all(&dir).map_err(|e| io(&dir, &e))?;
    for f in &entry.files {
        let (from, to) = (src.join(&f.path), out.join(&f.path));
        write_atomic(&to, |w| {
            let mut r = std::fs::File::open(&from).map_err(|source| camsim::io::IoError::Io {
                path: from.display().to_string(),
                source,
            })?;
            std::io::copy(&mut r, w)
                .map(|_| ())
                .map_err(|source| camsim::io::IoError::Io {
                    path: to.display().to_string(),
                    source,
                })
        })
        .map_err(|e| e.to_string())?;
        let (sha, size) = sha256_file(&to).map_err(|e| io(&to, &e))?;
        if sha != f.sha256 || size != f.size_bytes {
            return Err(format!(
                "{}: the copy differs from its source",
                to.display()
            ));
        }
    }
    sync_dir(&dir).map_err(|e| e.to_string())?;
    // The entry is copied byte for byte (re-serialising could change float digits), last.
    let from = item_dir(src, &entry.id).join(ITEM_FILE);
    let bytes = std::fs::read(&from).map_err(|e| io(&from, &e))?;
    let to = dir.join(ITEM_FILE);
    write_bytes_atomic(&to, &bytes).map_err(|e| e.to_string())?;
    sync_dir(&dir).map_err(|e| e.to_string())
}
