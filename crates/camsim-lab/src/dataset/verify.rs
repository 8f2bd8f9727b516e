//! `camsim dataset verify`: re-hash every file against the manifest, report missing, corrupt
//! (changed or truncated) and extra files, and optionally re-render sampled items to check that
//! they come out bitwise identical.

use super::DatasetError;
use super::build::{BuildProgress, NoProgress, build_item, prepare_folder};
use super::manifest::{
    FAILURE_FILE, HEADER_FILE, Header, ITEM_FILE, ITEMS_DIR, ItemEntry, MANIFEST_FILE, Manifest,
    check_files, read_json, scan_items, walk_files,
};
use super::plan::Planner;
use camsim::sampling::rng::hash_keys;
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// How to verify.
#[derive(Debug, Clone, Default)]
pub struct VerifyOptions {
    /// Re-render this many items (sampled by a fixed hash of their index) and compare bitwise.
    pub rerender: u64,
    /// Do not count missing items as a problem (a shard's folder).
    pub allow_partial: bool,
}

/// One thing wrong with a dataset.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Problem {
    /// A listed file (or an item's entry) is not there.
    Missing(String),
    /// A listed file's size or bytes differ from the manifest.
    Corrupt(String),
    /// A file no manifest lists.
    Extra(String),
    /// Items of the spec are not in the dataset.
    Incomplete(String),
    /// The manifest is missing, unreadable or inconsistent.
    Manifest(String),
    /// An item whose last build attempt failed.
    Failed(String),
    /// A re-rendered item differs from the stored one.
    Rerender(String),
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (kind, m) = match self {
            Problem::Missing(m) => ("missing", m),
            Problem::Corrupt(m) => ("corrupt", m),
            Problem::Extra(m) => ("extra", m),
            Problem::Incomplete(m) => ("incomplete", m),
            Problem::Manifest(m) => ("manifest", m),
            Problem::Failed(m) => ("failed", m),
            Problem::Rerender(m) => ("rerender", m),
        };
        write!(f, "{kind}: {m}")
    }
}

/// What verification found.
#[derive(Debug, Clone, Default)]
pub struct VerifyReport {
    /// Items listed.
    pub items: u64,
    /// Files re-hashed.
    pub files_checked: u64,
    /// Items re-rendered.
    pub rerendered: Vec<u64>,
    /// Every problem, in a stable order.
    pub problems: Vec<Problem>,
    /// The manifest's items as listed (for a report's per-item rows and previews).
    pub entries: Vec<ItemEntry>,
}

impl VerifyReport {
    /// Whether nothing is wrong.
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.problems.is_empty()
    }
}

/// Verify the dataset in `dir`. `Err` only for bad input (no such folder, not a dataset).
pub fn verify(dir: &Path, options: &VerifyOptions) -> Result<VerifyReport, DatasetError> {
    verify_with_progress(dir, options, &NoProgress)
}

/// [`verify`], reporting to `progress`: `start(items + re-renders, 0)`, then `item_done` once
/// per item re-hashed and once per item re-rendered. The report does not depend on it.
pub fn verify_with_progress(
    dir: &Path,
    options: &VerifyOptions,
    progress: &dyn BuildProgress,
) -> Result<VerifyReport, DatasetError> {
    if !dir.is_dir() {
        return Err(DatasetError::folder(dir, "no such folder"));
    }
    let header = Header::read(dir)?;
    let mut report = VerifyReport::default();
    let items = manifest_items(dir, &header, &mut report.problems)?;
    report.items = items.len() as u64;
    report.entries.clone_from(&items);
    let rerenders = if items.is_empty() {
        0
    } else {
        options.rerender.min(items.len() as u64)
    };
    progress.start(items.len() as u64 + rerenders, 0);

    let per_item: Vec<(u64, Vec<Problem>)> = items
        .par_iter()
        .map(|e| {
            let problems = item_problems(dir, e);
            progress.item_done(e.index);
            (e.files.len() as u64, problems)
        })
        .collect();
    for (n, p) in per_item {
        report.files_checked += n;
        report.problems.extend(p);
    }

    let (_, failed) = scan_items(dir, &header.spec_sha256)?;
    let failed_ids: BTreeSet<String> = failed.iter().map(|f| f.id.clone()).collect();
    for f in &failed {
        report
            .problems
            .push(Problem::Failed(format!("item {}: {}", f.id, f.error)));
    }
    extra_files(dir, &items, &failed_ids, &mut report.problems)?;

    if !options.allow_partial && (items.len() as u64) < header.item_count {
        let have: BTreeSet<u64> = items.iter().map(|e| e.index).collect();
        let missing: Vec<u64> = (0..header.item_count)
            .filter(|i| !have.contains(i))
            .take(8)
            .collect();
        report.problems.push(Problem::Incomplete(format!(
            "{} of {} items present; missing items include {:?}",
            items.len(),
            header.item_count,
            missing
        )));
    }

    if options.rerender > 0 && !items.is_empty() {
        let (rerendered, problems) = rerender(dir, &header, &items, options.rerender, progress)?;
        report.rerendered = rerendered;
        report.problems.extend(problems);
    }
    Ok(report)
}

/// The manifest's items, or (if it is missing or broken, which is a problem) the items found on disk.
fn manifest_items(
    dir: &Path,
    header: &Header,
    problems: &mut Vec<Problem>,
) -> Result<Vec<ItemEntry>, DatasetError> {
    let fallback =
        |problems: &mut Vec<Problem>, why: String| -> Result<Vec<ItemEntry>, DatasetError> {
            problems.push(Problem::Manifest(why));
            Ok(scan_items(dir, &header.spec_sha256)?.0)
        };
    let m: Manifest = match read_json(&dir.join(MANIFEST_FILE)) {
        Ok(Some(m)) => m,
        Ok(None) => {
            return fallback(
                problems,
                format!(
                    "no {MANIFEST_FILE} (an unfinished build?); checked the item entries instead"
                ),
            );
        }
        Err(e) => return fallback(problems, format!("{e}; checked the item entries instead")),
    };
    if m.spec_sha256 != header.spec_sha256 || m.item_count != header.item_count {
        problems.push(Problem::Manifest(format!(
            "{MANIFEST_FILE} belongs to another spec (sha256 {}, {} items) than {HEADER_FILE} \
             (sha256 {}, {} items)",
            m.spec_sha256, m.item_count, header.spec_sha256, header.item_count
        )));
    }
    let sorted = m.items.windows(2).all(|w| w[0].index < w[1].index);
    if !sorted
        || m.items_present != m.items.len() as u64
        || m.complete != (m.items_present == m.item_count)
    {
        problems.push(Problem::Manifest(format!(
            "{MANIFEST_FILE} is inconsistent (items unsorted or duplicated, or counts wrong)"
        )));
    }
    if let Some(e) = m.items.iter().find(|e| e.spec_sha256 != header.spec_sha256) {
        problems.push(Problem::Manifest(format!(
            "item {} belongs to another spec",
            e.id
        )));
    }
    Ok(m.items)
}

fn item_problems(dir: &Path, e: &ItemEntry) -> Vec<Problem> {
    let mut out: Vec<Problem> = check_files(dir, &e.files)
        .into_iter()
        .map(|p| {
            if p.ends_with(": missing") {
                Problem::Missing(p)
            } else {
                Problem::Corrupt(p)
            }
        })
        .collect();
    let entry_path = format!("{ITEMS_DIR}/{}/{ITEM_FILE}", e.id);
    match read_json::<ItemEntry>(&dir.join(&entry_path)) {
        Ok(Some(on_disk)) if on_disk == *e => {}
        Ok(Some(_)) => out.push(Problem::Corrupt(format!(
            "{entry_path}: differs from the manifest's entry"
        ))),
        Ok(None) => out.push(Problem::Missing(format!("{entry_path}: missing"))),
        Err(err) => out.push(Problem::Corrupt(format!("{err}"))),
    }
    out
}

fn extra_files(
    dir: &Path,
    items: &[ItemEntry],
    failed_ids: &BTreeSet<String>,
    problems: &mut Vec<Problem>,
) -> Result<(), DatasetError> {
    let mut expected: BTreeSet<String> = [HEADER_FILE, MANIFEST_FILE]
        .iter()
        .map(|s| (*s).to_owned())
        .collect();
    for e in items {
        expected.insert(format!("{ITEMS_DIR}/{}/{ITEM_FILE}", e.id));
        expected.extend(e.files.iter().map(|f| f.path.clone()));
    }
    let mut all = Vec::new();
    walk_files(dir, "", &mut all)?;
    for f in all {
        let in_failed = f
            .strip_prefix(&format!("{ITEMS_DIR}/"))
            .and_then(|r| r.split_once('/'))
            .is_some_and(|(id, _)| failed_ids.contains(id));
        if !expected.contains(&f) && !in_failed {
            let hint = if f.contains(".tmp-") {
                " (a temp file of an interrupted write)"
            } else if f.ends_with(FAILURE_FILE) {
                " (a failure record)"
            } else {
                ""
            };
            problems.push(Problem::Extra(format!("{f}: not in the manifest{hint}")));
        }
    }
    Ok(())
}

/// Re-render `k` items into a temp folder and compare every file's sha256.
fn rerender(
    dir: &Path,
    header: &Header,
    items: &[ItemEntry],
    k: u64,
    progress: &dyn BuildProgress,
) -> Result<(Vec<u64>, Vec<Problem>), DatasetError> {
    let planner = Planner::new(header.spec.clone()).map_err(|e| {
        DatasetError::folder(
            dir,
            format!("{HEADER_FILE}: the stored spec is invalid: {e}"),
        )
    })?;
    // A fixed, spread-out sample: items sorted by a hash of their index.
    let mut picks: Vec<&ItemEntry> = items.iter().collect();
    picks.sort_by_key(|e| hash_keys(0x7665_7269_6679, &[e.index]));
    picks.truncate(k as usize);
    picks.sort_by_key(|e| e.index);
    let tmp = temp_dir();
    prepare_folder(&tmp, header)?;
    let git = camsim::io::git_revision();
    let problems: Vec<Problem> = picks
        .par_iter()
        .flat_map_iter(|e| {
            let out = rerender_one(&planner, header, &tmp, e, git.as_deref());
            progress.item_done(e.index);
            out
        })
        .collect();
    let _ = std::fs::remove_dir_all(&tmp);
    Ok((picks.iter().map(|e| e.index).collect(), problems))
}

/// Re-render item `e` into `tmp` and compare its files with the stored entry's.
fn rerender_one(
    planner: &Planner,
    header: &Header,
    tmp: &Path,
    e: &ItemEntry,
    git: Option<&str>,
) -> Vec<Problem> {
    let version = env!("CARGO_PKG_VERSION");
    let mut out = Vec::new();
    if let Err(err) = build_item(planner, header, tmp, e.index, git, None) {
        out.push(Problem::Rerender(format!("item {}: {err}", e.id)));
        return out;
    }
    let fresh: Option<ItemEntry> =
        read_json(&super::manifest::item_dir(tmp, &e.id).join(ITEM_FILE))
            .ok()
            .flatten();
    let Some(fresh) = fresh else {
        out.push(Problem::Rerender(format!(
            "item {}: no entry written",
            e.id
        )));
        return out;
    };
    let built_by_other = e.camsim_version != version || e.git_revision.as_deref() != git;
    let note = if built_by_other {
        format!(
            " (stored item built by camsim {} at {}, this is {version} at {})",
            e.camsim_version,
            e.git_revision.as_deref().unwrap_or("?"),
            git.unwrap_or("?")
        )
    } else {
        String::new()
    };
    for f in &e.files {
        match fresh.files.iter().find(|g| g.path == f.path) {
            Some(g) if g.sha256 == f.sha256 && g.size_bytes == f.size_bytes => {}
            Some(g) => out.push(Problem::Rerender(format!(
                "{}: re-rendered sha256 {} differs from stored {}{note}",
                f.path, g.sha256, f.sha256
            ))),
            None => out.push(Problem::Rerender(format!(
                "{}: not produced by the re-render{note}",
                f.path
            ))),
        }
    }
    out
}

fn temp_dir() -> PathBuf {
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    std::env::temp_dir().join(format!("camsim-verify-{}-{n}", std::process::id()))
}
