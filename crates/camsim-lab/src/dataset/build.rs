//! `camsim dataset build`: build the items of one shard, resuming whatever a previous run left.
//!
//! Crash safety, step by step, for each item:
//! 1. the item's folder is emptied (a half-written attempt, temp files and all, is discarded);
//! 2. every output is written to a temp file, fsynced and renamed into place (`io::write_atomic`);
//! 3. the folder is fsynced, each file is hashed back from disk, and `item.json` (the entry with
//!    every file's sha256 and size) is written the same way, last; the folder is fsynced again.
//!
//! On a rerun, an item counts as finished only if its `item.json` parses, names this spec and
//! index, and every file it lists has the listed size and sha256. Anything else is rebuilt. So a
//! kill, a full disk or a power loss at any point costs at most the items in flight.

use super::manifest::{
    FAILURE_FILE, FailedItem, FileEntry, HEADER_FILE, Header, ITEM_FILE, ItemEntry, ItemState,
    Manifest, OracleInfo, check_item, item_dir, stray_files, sync_dir, write_json,
};
use super::outputs::write_item;
use super::plan::Planner;
use super::{DatasetError, DatasetSpec};
use camsim::io::sha256_file;
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

/// Which items a run builds: those with `index mod count == index_k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, `0..count`.
    pub index: u64,
    /// N, ≥ 1.
    pub count: u64,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

impl Shard {
    /// Parse `K/N` (`0 ≤ K < N`).
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("must be K/N with integers 0 ≤ K < N, got `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Shard { index: k, count: n })
    }

    /// Whether item `i` belongs to this shard.
    #[must_use]
    pub fn contains(&self, i: u64) -> bool {
        i % self.count == self.index
    }
}

/// What an injected fault does (testing resumability).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultAction {
    /// `std::process::abort()`: no destructor, no cleanup, like SIGKILL or a power cut.
    Abort,
    /// The item fails with an I/O error ("No space left on device").
    Fail,
}

/// A fault injected into item `item` after it has written `after_files` files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fault {
    /// Item index.
    pub item: u64,
    /// Files written before the fault (0 = before the first).
    pub after_files: usize,
    /// What happens.
    pub action: FaultAction,
}

impl Fault {
    /// Parse `abort:ITEM:FILES` or `fail:ITEM:FILES` (the `CAMSIM_DATASET_FAULT` variable).
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("must be abort:ITEM:FILES or fail:ITEM:FILES, got `{s}`");
        let mut it = s.split(':');
        let action = match it.next() {
            Some("abort") => FaultAction::Abort,
            Some("fail") => FaultAction::Fail,
            _ => return Err(bad()),
        };
        let item = it.next().and_then(|x| x.parse().ok()).ok_or_else(bad)?;
        let after_files = it.next().and_then(|x| x.parse().ok()).ok_or_else(bad)?;
        if it.next().is_some() {
            return Err(bad());
        }
        Ok(Fault {
            item,
            after_files,
            action,
        })
    }
}

/// How to build.
#[derive(Debug, Clone, Default)]
pub struct BuildOptions {
    /// Which items; default all.
    pub shard: Shard,
    /// Worker threads; `None` = rayon's default (all cores). Results do not depend on it.
    pub threads: Option<usize>,
    /// Stop starting new items after the first failure.
    pub fail_fast: bool,
    /// A fault to inject (tests).
    pub fault: Option<Fault>,
    /// Delete the stray files found in finished items (default: only report them in
    /// [`BuildReport::stray`]).
    pub remove_stray: bool,
    /// Lift the build budgets of [`Planner::check`] (item count, per-item render and
    /// oracle size, camera samples of the shard); default off.
    pub allow_large: bool,
}

/// Progress callbacks (the CLI draws a bar from them).
pub trait BuildProgress: Sync {
    /// The shard has `todo` items to build and `finished` already done.
    fn start(&self, _todo: u64, _finished: u64) {}
    /// An item is finished.
    fn item_done(&self, _index: u64) {}
    /// An item failed.
    fn item_failed(&self, _index: u64, _error: &str) {}
    /// All items are done or failed.
    fn finish(&self) {}
}

/// No progress output.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;
impl BuildProgress for NoProgress {}

/// What a build did.
#[derive(Debug, Clone)]
pub struct BuildReport {
    /// Items in the shard.
    pub shard_items: u64,
    /// Items found finished (checksums verified) and not redone.
    pub already_finished: u64,
    /// Items built by this run.
    pub built: u64,
    /// Items whose entry was present but broken (rebuilt): index and reason.
    pub rebuilt_broken: Vec<(u64, String)>,
    /// Files in finished items that their entries do not list (dataset-relative paths), which
    /// `verify` reports as extra; deleted when [`BuildOptions::remove_stray`] is set.
    pub stray: Vec<String>,
    /// Whether [`Self::stray`] were deleted.
    pub stray_removed: bool,
    /// Items that failed: index and error.
    pub failed: Vec<(u64, String)>,
    /// Items not started because of `fail_fast`.
    pub not_started: u64,
    /// The manifest written at the end (every finished item in the folder, any shard).
    pub manifest: Manifest,
    /// Wall-clock time of the building phase, seconds.
    pub build_time_s: f64,
}

impl BuildReport {
    /// Whether every item of the shard is finished.
    #[must_use]
    pub fn shard_complete(&self) -> bool {
        self.failed.is_empty() && self.not_started == 0
    }
}

/// Build `spec` into `out` (see the module docs).
pub fn build(
    spec: DatasetSpec,
    out: &Path,
    options: &BuildOptions,
    progress: &dyn BuildProgress,
) -> Result<BuildReport, DatasetError> {
    let planner = Planner::new(spec)?;
    let run = || -> Result<BuildReport, DatasetError> {
        planner.check(|i| options.shard.contains(i), options.allow_large)?;
        let header = Header::new(planner.spec(), planner.item_count());
        prepare_folder(out, &header)?;
        build_shard(&planner, &header, out, options, progress)
    };
    match options.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| DatasetError::io(out, e))?
            .install(run),
        None => run(),
    }
}

/// Create `out` with its header, or accept it if it already holds this spec's dataset.
pub fn prepare_folder(out: &Path, header: &Header) -> Result<(), DatasetError> {
    if out.exists() && !out.is_dir() {
        return Err(DatasetError::folder(out, "exists and is not a folder"));
    }
    std::fs::create_dir_all(out).map_err(|e| DatasetError::io(out, e))?;
    if out.join(HEADER_FILE).exists() {
        let have = Header::read(out)?;
        if have.spec_sha256 != header.spec_sha256 {
            return Err(DatasetError::folder(
                out,
                format!(
                    "holds another spec's dataset (name \"{}\", spec sha256 {}), not this one \
                     (name \"{}\", spec sha256 {}); use a new --out folder",
                    have.spec.name, have.spec_sha256, header.spec.name, header.spec_sha256
                ),
            ));
        }
        return Ok(());
    }
    let foreign = std::fs::read_dir(out)
        .map_err(|e| DatasetError::io(out, e))?
        .filter_map(Result::ok)
        .map(|d| d.file_name().to_string_lossy().into_owned())
        // Another shard's header being written right now is not foreign.
        .find(|n| !n.starts_with(&format!(".{HEADER_FILE}.tmp")));
    if let Some(name) = foreign {
        return Err(DatasetError::folder(
            out,
            format!(
                "is not empty (holds `{name}`) and holds no camsim dataset; refusing to write \
                 into it"
            ),
        ));
    }
    write_json(&out.join(HEADER_FILE), header)?;
    sync_dir(out)
}

fn build_shard(
    planner: &Planner,
    header: &Header,
    out: &Path,
    options: &BuildOptions,
    progress: &dyn BuildProgress,
) -> Result<BuildReport, DatasetError> {
    let shard = options.shard;
    let indices: Vec<u64> = (shard.index..planner.item_count())
        .step_by(shard.count as usize)
        .collect();
    let states: Vec<(u64, ItemState)> = indices
        .par_iter()
        .map(|&i| (i, check_item(out, &planner.id(i), i, &header.spec_sha256)))
        .collect();
    let mut todo = Vec::new();
    let mut rebuilt_broken = Vec::new();
    let mut already_finished = 0;
    let mut stray = Vec::new();
    for (i, s) in states {
        match s {
            ItemState::Finished(entry) => {
                already_finished += 1;
                stray.extend(stray_files(out, &entry)?);
            }
            ItemState::Absent => todo.push(i),
            ItemState::Broken(why) => {
                rebuilt_broken.push((i, why));
                todo.push(i);
            }
        }
    }
    if options.remove_stray {
        for f in &stray {
            let p = out.join(f);
            std::fs::remove_file(&p).map_err(|e| DatasetError::io(&p, e))?;
        }
    }
    progress.start(todo.len() as u64, already_finished);
    let git = camsim::io::git_revision();
    let stop = AtomicBool::new(false);
    let built = AtomicU64::new(0);
    let start = Instant::now();
    let results: Vec<(u64, Option<String>)> = todo
        .par_iter()
        .filter_map(|&i| {
            if stop.load(Ordering::SeqCst) {
                return None;
            }
            let r = build_item(planner, header, out, i, git.as_deref(), options.fault);
            match &r {
                Ok(()) => {
                    built.fetch_add(1, Ordering::Relaxed);
                    progress.item_done(i);
                }
                Err(e) => {
                    let msg = e.to_string();
                    record_failure(out, planner, header, i, &msg);
                    progress.item_failed(i, &msg);
                    if options.fail_fast {
                        stop.store(true, Ordering::SeqCst);
                    }
                }
            }
            Some((i, r.err().map(|e| e.to_string())))
        })
        .collect();
    progress.finish();
    let build_time_s = start.elapsed().as_secs_f64();
    let failed: Vec<(u64, String)> = results
        .iter()
        .filter_map(|(i, e)| e.clone().map(|e| (*i, e)))
        .collect();
    let not_started = (todo.len() - results.len()) as u64;
    let manifest = Manifest::rebuild(out, header)?;
    Ok(BuildReport {
        shard_items: indices.len() as u64,
        already_finished,
        built: built.into_inner(),
        rebuilt_broken,
        stray_removed: options.remove_stray && !stray.is_empty(),
        stray,
        failed,
        not_started,
        manifest,
        build_time_s,
    })
}

fn record_failure(out: &Path, planner: &Planner, header: &Header, index: u64, error: &str) {
    let id = planner.id(index);
    let dir = item_dir(out, &id);
    let rec = FailedItem {
        id,
        index,
        spec_sha256: header.spec_sha256.clone(),
        error: error.to_owned(),
    };
    // Best effort: on a full disk this may fail too; the error is still reported.
    if std::fs::create_dir_all(&dir).is_ok() {
        let _ = write_json(&dir.join(FAILURE_FILE), &rec);
    }
}

/// Build one item from scratch into `out/items/<id>/` (see the module docs).
pub(crate) fn build_item(
    planner: &Planner,
    header: &Header,
    out: &Path,
    index: u64,
    git_revision: Option<&str>,
    fault: Option<Fault>,
) -> Result<(), DatasetError> {
    let plan = planner.plan(index)?;
    let dir = item_dir(out, &plan.id);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| DatasetError::io(&dir, e))?;
    }
    std::fs::create_dir_all(&dir).map_err(|e| DatasetError::io(&dir, e))?;
    let mut hook = |n: usize| -> Result<(), DatasetError> {
        match fault {
            Some(f) if f.item == index && f.after_files == n => match f.action {
                FaultAction::Abort => {
                    eprintln!("camsim: injected fault: abort in item {index} after {n} files");
                    std::process::abort();
                }
                FaultAction::Fail => Err(DatasetError::io(
                    &dir,
                    format!("injected fault after {n} files: No space left on device"),
                )),
            },
            _ => Ok(()),
        }
    };
    hook(0)?;
    let outputs = &planner.spec().outputs;
    let written = write_item(&plan, outputs, &dir, &mut hook)?;
    sync_dir(&dir)?;
    let mut files = Vec::with_capacity(written.len());
    for w in written {
        let p = dir.join(w.name);
        let (sha256, size_bytes) = sha256_file(&p).map_err(|e| DatasetError::io(&p, e))?;
        files.push(FileEntry {
            path: format!("{}/{}/{}", super::manifest::ITEMS_DIR, plan.id, w.name),
            kind: w.kind.to_owned(),
            sha256,
            size_bytes,
            channels: w.channels,
        });
    }
    let entry = ItemEntry {
        id: plan.id.clone(),
        index,
        spec_sha256: header.spec_sha256.clone(),
        parameters: plan.parameters.clone(),
        seed: plan.seed,
        scene_sha256: camsim::io::scene_sha256(&plan.scene_file),
        spp: plan.scene.render.spp,
        sampler: plan.scene.render.sampler.name().to_owned(),
        camsim_version: env!("CARGO_PKG_VERSION").to_owned(),
        git_revision: git_revision.map(str::to_owned),
        oracle: outputs.oracle.then_some(OracleInfo {
            tolerance: outputs.oracle_tolerance,
        }),
        files,
    };
    write_json(&dir.join(ITEM_FILE), &entry)?;
    sync_dir(&dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_items() {
        assert_eq!(Shard::parse("1/4").unwrap(), Shard { index: 1, count: 4 });
        for bad in ["4/4", "1/0", "x/2", "1", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let n = 4;
        for i in 0..20u64 {
            let owners = (0..n)
                .filter(|&k| Shard { index: k, count: n }.contains(i))
                .count();
            assert_eq!(owners, 1);
        }
    }

    #[test]
    fn faults_parse() {
        assert_eq!(
            Fault::parse("abort:3:2").unwrap(),
            Fault {
                item: 3,
                after_files: 2,
                action: FaultAction::Abort
            }
        );
        assert!(Fault::parse("boom:1:1").is_err());
        assert!(Fault::parse("fail:1").is_err());
    }
}
