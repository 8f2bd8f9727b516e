//! `camsim dataset build | verify | merge | plan`: reference datasets from a JSON spec
//! (`docs/datasets.md`).

use super::{CliError, EXIT_FAIL, EXIT_OK};
use camsim_lab::dataset::{
    self, BuildOptions, BuildProgress, DatasetError, DatasetSpec, Fault, Planner, Shard,
    VerifyOptions,
};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Environment variable that injects a fault into a build (tests of resumability):
/// `abort:ITEM:FILES` aborts the process after item ITEM has written FILES files,
/// `fail:ITEM:FILES` makes that item fail with a "No space left on device" error.
pub const FAULT_ENV: &str = "CAMSIM_DATASET_FAULT";

/// Arguments of `camsim dataset`.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    #[command(subcommand)]
    command: DatasetCommand,
}

#[derive(Debug, Subcommand)]
enum DatasetCommand {
    /// Build a dataset from SPEC into --out, resuming what a previous run left (exit 0 all items
    /// of the shard finished, 1 some failed, 2 bad spec or folder).
    Build(BuildArgs),
    /// Re-hash every file against the manifest; report missing, corrupt and extra files (exit 0
    /// clean, 1 problems, 2 bad input).
    Verify(VerifyArgs),
    /// Join shard folders of one spec into --out (exit 0 complete, 1 problems or incomplete, 2 bad input).
    Merge(MergeArgs),
    /// Check SPEC and print its item count and the first items' parameters, building nothing.
    Plan(PlanArgs),
}

#[derive(Debug, Args)]
struct BuildArgs {
    /// Dataset spec (JSON).
    spec: PathBuf,
    /// Output folder: created if absent; refused if it holds another spec's dataset or other files.
    #[arg(long)]
    out: PathBuf,
    /// Build only the items with index ≡ K (mod N), `K/N` with 0 ≤ K < N; default all (`0/1`).
    #[arg(long)]
    shard: Option<String>,
    /// Worker threads, 1..=1024; default all cores. The output does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Stop starting new items after the first failure (default: record it and go on).
    #[arg(long)]
    fail_fast: bool,
    /// No progress bar or progress lines.
    #[arg(long)]
    quiet: bool,
    /// Delete files in finished items that their `item.json` does not list (default: name them
    /// on stderr and keep them; `dataset verify` reports each as extra).
    #[arg(long)]
    remove_stray: bool,
    /// Lift the build budgets: at most 2²⁰ items, each within render's and oracle's size
    /// budgets, and at most 2⁴⁰ camera samples in the shard (default: refuse above them).
    #[arg(long)]
    allow_large: bool,
}

#[derive(Debug, Args)]
struct VerifyArgs {
    /// Dataset folder.
    dir: PathBuf,
    /// Also re-render this many items (a fixed spread-out sample) and check them bitwise; default 0.
    #[arg(long, default_value_t = 0)]
    rerender: u64,
    /// Do not count missing items as a problem (a shard's folder).
    #[arg(long)]
    allow_partial: bool,
    /// Worker threads, 1..=1024; default all cores.
    #[arg(long)]
    threads: Option<usize>,
    /// Print the report as one JSON object (`dir`, `items`, `files_checked`, `rerendered`,
    /// `problems` as sentences, `clean`) instead of the text lines.
    #[arg(long)]
    json: bool,
    /// Also write an HTML report (failures first, per-item checksums and previews embedded) to
    /// `DIR/index.html`; DIR must be outside the dataset folder.
    #[arg(long, value_name = "DIR")]
    html: Option<PathBuf>,
    /// No progress bar (it is drawn only on a terminal anyway).
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct MergeArgs {
    /// Shard folders of one spec.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output folder (may be one of the inputs).
    #[arg(long)]
    out: PathBuf,
    /// Exit 0 even if the merged dataset lacks items.
    #[arg(long)]
    allow_partial: bool,
}

#[derive(Debug, Args)]
struct PlanArgs {
    /// Dataset spec (JSON).
    spec: PathBuf,
    /// How many items to print, from item 0; default 5.
    #[arg(long, default_value_t = 5)]
    show: u64,
    /// Plan more than 2²⁰ items (MAX_CHECKED_ITEMS; every item is planned; default: refuse).
    #[arg(long)]
    allow_large: bool,
}

fn dataset_error(e: DatasetError) -> CliError {
    if e.is_bad_input() {
        CliError::BadInput(e.to_string())
    } else {
        CliError::Runtime(e.to_string())
    }
}

fn load_spec(path: &std::path::Path) -> Result<DatasetSpec, CliError> {
    DatasetSpec::load(path).map_err(|e| match e {
        DatasetError::Io { .. } => CliError::BadInput(format!("SPEC {e}")),
        e => CliError::BadInput(format!("{}: {e}", path.display())),
    })
}

fn check_threads(t: Option<usize>) -> Result<(), CliError> {
    match t {
        Some(t) if !(1..=1024).contains(&t) => Err(CliError::BadInput(format!(
            "--threads must be an integer in [1, 1024], got {t}"
        ))),
        _ => Ok(()),
    }
}

fn in_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> T {
    match threads.and_then(|n| rayon::ThreadPoolBuilder::new().num_threads(n).build().ok()) {
        Some(pool) => pool.install(f),
        None => f(),
    }
}

/// Name the stray files of finished items, and what was (or can be) done about them.
fn report_stray(report: &dataset::BuildReport) {
    for f in &report.stray {
        if report.stray_removed {
            eprintln!("camsim: removed {f}: not a file of its finished item (--remove-stray)");
        } else {
            eprintln!(
                "camsim: warning: {f} is not a file of its finished item, so `dataset verify` \
                 reports it as extra; rerun with --remove-stray to delete it"
            );
        }
    }
}

/// Run `camsim dataset`.
pub fn run(args: &DatasetArgs) -> Result<i32, CliError> {
    match &args.command {
        DatasetCommand::Build(a) => run_build(a),
        DatasetCommand::Verify(a) => run_verify(a),
        DatasetCommand::Merge(a) => run_merge(a),
        DatasetCommand::Plan(a) => run_plan(a),
    }
}

fn run_build(a: &BuildArgs) -> Result<i32, CliError> {
    check_threads(a.threads)?;
    let shard = match &a.shard {
        None => Shard::default(),
        Some(s) => Shard::parse(s).map_err(|m| CliError::BadInput(format!("--shard {m}")))?,
    };
    let fault = match std::env::var(FAULT_ENV) {
        Ok(v) if !v.is_empty() => {
            Some(Fault::parse(&v).map_err(|m| CliError::BadInput(format!("{FAULT_ENV} {m}")))?)
        }
        _ => None,
    };
    // Item files go into fresh item folders; only the folder's header and manifest could be SPEC.
    let header = a.out.join(dataset::manifest::HEADER_FILE);
    let manifest = a.out.join(dataset::manifest::MANIFEST_FILE);
    super::refuse_overwriting_inputs(&[("--out", &header), ("--out", &manifest)], &[&a.spec])?;
    let spec = load_spec(&a.spec)?;
    let options = BuildOptions {
        shard,
        threads: a.threads,
        fail_fast: a.fail_fast,
        fault,
        remove_stray: a.remove_stray,
        allow_large: a.allow_large,
    };
    let progress = Progress::new(a.quiet);
    let report = dataset::build(spec, &a.out, &options, &progress).map_err(|e| match e {
        DatasetError::Spec { .. } => CliError::BadInput(format!("{}: {e}", a.spec.display())),
        e => dataset_error(e),
    })?;
    for (i, why) in &report.rebuilt_broken {
        eprintln!("camsim: item {i} was broken and has been rebuilt: {why}");
    }
    report_stray(&report);
    let rate = report.built as f64 / report.build_time_s.max(1e-9);
    println!(
        "shard {}/{}: {} items: {} already finished, {} built, {} failed{} in {:.2} s ({:.2} items/s)",
        shard.index,
        shard.count,
        report.shard_items,
        report.already_finished,
        report.built,
        report.failed.len(),
        if report.not_started > 0 {
            format!(", {} not started (--fail-fast)", report.not_started)
        } else {
            String::new()
        },
        report.build_time_s,
        rate
    );
    let m = &report.manifest;
    println!(
        "{}: {} of {} items{}",
        a.out.join(dataset::manifest::MANIFEST_FILE).display(),
        m.items_present,
        m.item_count,
        if m.complete { " (complete)" } else { "" }
    );
    for (i, e) in &report.failed {
        eprintln!("camsim: item {i} failed: {e}");
    }
    Ok(if report.shard_complete() {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

fn run_verify(a: &VerifyArgs) -> Result<i32, CliError> {
    check_threads(a.threads)?;
    let options = VerifyOptions {
        rerender: a.rerender,
        allow_partial: a.allow_partial,
    };
    if let Some(h) = &a.html
        && h.starts_with(&a.dir)
    {
        return Err(CliError::BadInput(format!(
            "--html {} is inside the dataset folder (it would be an extra file there)",
            h.display()
        )));
    }
    let progress = VerifyBar {
        bar: std::sync::OnceLock::new(),
        quiet: a.quiet,
    };
    let report = in_pool(a.threads, || {
        dataset::verify_with_progress(&a.dir, &options, &progress)
    })
    .map_err(dataset_error)?;
    drop(progress);
    if let Some(h) = &a.html {
        let path = super::html::verify_report(h, &a.dir, &report)?;
        eprintln!("report: {}", path.display());
    }
    if a.json {
        let problems: Vec<String> = report.problems.iter().map(ToString::to_string).collect();
        let json = serde_json::json!({
            "dir": a.dir.display().to_string(),
            "items": report.items,
            "files_checked": report.files_checked,
            "rerendered": report.rerendered,
            "problems": problems,
            "clean": report.is_clean(),
        });
        println!("{json}");
        return Ok(if report.is_clean() {
            EXIT_OK
        } else {
            EXIT_FAIL
        });
    }
    for p in &report.problems {
        println!("{p}");
    }
    println!(
        "{}: {} items, {} files re-hashed, {} re-rendered: {}",
        a.dir.display(),
        report.items,
        report.files_checked,
        report.rerendered.len(),
        if report.is_clean() {
            "clean".to_owned()
        } else {
            format!("{} problems", report.problems.len())
        }
    );
    Ok(if report.is_clean() {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

fn run_merge(a: &MergeArgs) -> Result<i32, CliError> {
    let report = dataset::merge(&a.inputs, &a.out).map_err(dataset_error)?;
    for p in &report.problems {
        eprintln!("camsim: {p}");
    }
    let m = &report.manifest;
    println!(
        "{}: {} copied, {} already there; {} of {} items{}",
        a.out.display(),
        report.copied,
        report.already_present,
        m.items_present,
        m.item_count,
        if m.complete { " (complete)" } else { "" }
    );
    let incomplete = !m.complete && !a.allow_partial;
    if incomplete {
        eprintln!(
            "camsim: the merged dataset lacks {} items (pass --allow-partial to accept)",
            m.item_count - m.items_present
        );
    }
    Ok(if report.problems.is_empty() && !incomplete {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

fn run_plan(a: &PlanArgs) -> Result<i32, CliError> {
    let spec = load_spec(&a.spec)?;
    let bad = |e: DatasetError| CliError::BadInput(format!("{}: {e}", a.spec.display()));
    let planner = Planner::new(spec).map_err(bad)?;
    planner.check(|_| false, a.allow_large).map_err(bad)?;
    println!(
        "{}: {} items ({} sweep combinations), spec sha256 {}",
        a.spec.display(),
        planner.item_count(),
        planner.combinations(),
        planner.spec_sha256()
    );
    for i in 0..a.show.min(planner.item_count()) {
        let p = planner.plan(i).map_err(bad)?;
        let line = serde_json::json!({
            "id": p.id,
            "parameters": p.parameters,
            "objects": p.scene_file.objects.len(),
            "scene_sha256": camsim::io::scene_sha256(&p.scene_file),
        });
        println!("{line}");
    }
    Ok(EXIT_OK)
}

/// Progress on stderr: an indicatif bar on a terminal, otherwise a line every ~5 % or 30 s (batch logs).
/// verify's bar over the items it re-hashes and re-renders (terminal only, unlike the build's
/// progress, which also prints lines to a log).
struct VerifyBar {
    bar: std::sync::OnceLock<super::progress::Bar>,
    quiet: bool,
}

impl BuildProgress for VerifyBar {
    fn start(&self, todo: u64, _finished: u64) {
        let _ = self
            .bar
            .set(super::progress::Bar::new(todo, "items checked", self.quiet));
    }
    fn item_done(&self, _index: u64) {
        if let Some(bar) = self.bar.get() {
            bar.step("");
        }
    }
}

struct Progress {
    quiet: bool,
    bar: Mutex<Option<ProgressBar>>,
    total: AtomicU64,
    done: AtomicU64,
    failed: AtomicU64,
    start: Mutex<Instant>,
    last_line: Mutex<Instant>,
}

impl Progress {
    fn new(quiet: bool) -> Self {
        Progress {
            quiet,
            bar: Mutex::new(None),
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            failed: AtomicU64::new(0),
            start: Mutex::new(Instant::now()),
            last_line: Mutex::new(Instant::now()),
        }
    }

    fn tick(&self) {
        let (done, failed, total) = (
            self.done.load(Ordering::SeqCst),
            self.failed.load(Ordering::SeqCst),
            self.total.load(Ordering::SeqCst),
        );
        if let Some(bar) = self.bar.lock().expect("progress lock").as_ref() {
            bar.set_position(done + failed);
            bar.set_message(format!("failed {failed}"));
            return;
        }
        if self.quiet {
            return;
        }
        let n = done + failed;
        let step = (total / 20).max(1);
        let mut last = self.last_line.lock().expect("progress lock");
        if n % step == 0 || n == total || last.elapsed() > Duration::from_secs(30) {
            *last = Instant::now();
            let el = self
                .start
                .lock()
                .expect("progress lock")
                .elapsed()
                .as_secs_f64();
            let rate = n as f64 / el.max(1e-9);
            let eta = if rate > 0.0 {
                (total - n) as f64 / rate
            } else {
                f64::NAN
            };
            eprintln!(
                "camsim dataset: {n}/{total} items, {rate:.2} items/s, eta {eta:.0} s, {failed} failed"
            );
        }
    }
}

impl BuildProgress for Progress {
    fn start(&self, todo: u64, finished: u64) {
        self.total.store(todo, Ordering::SeqCst);
        *self.start.lock().expect("progress lock") = Instant::now();
        if !self.quiet {
            eprintln!("camsim dataset: {finished} items already finished, {todo} to build");
        }
        if self.quiet || !std::io::stderr().is_terminal() || todo == 0 {
            return;
        }
        let bar = ProgressBar::with_draw_target(Some(todo), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} items  {per_sec}  eta {eta}  {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message("failed 0");
        bar.enable_steady_tick(Duration::from_millis(250));
        *self.bar.lock().expect("progress lock") = Some(bar);
    }
    fn item_done(&self, _index: u64) {
        self.done.fetch_add(1, Ordering::SeqCst);
        self.tick();
    }
    fn item_failed(&self, index: u64, error: &str) {
        self.failed.fetch_add(1, Ordering::SeqCst);
        let line = format!("camsim: item {index} failed: {error}");
        match self.bar.lock().expect("progress lock").as_ref() {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
        self.tick();
    }
    fn finish(&self) {
        if let Some(bar) = self.bar.lock().expect("progress lock").take() {
            bar.finish_and_clear();
        }
    }
}
