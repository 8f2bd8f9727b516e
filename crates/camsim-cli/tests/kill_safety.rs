//! Crash safety of every writer (issue 22 E): each long command is killed (SIGKILL) at 20
//! pseudo-random points of its run, and every file left where an output belongs must be
//! complete: byte-identical to the same file of an uninterrupted run (camsim's outputs are
//! deterministic), or, for a dataset's manifest, a valid manifest of the items finished so far.
//! Temp files (`.NAME.tmp-PID-N`, the atomic writer's) are the only partial files allowed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const KILLS: u64 = 20;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fresh(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-kill-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file under `dir`, by path relative to it, with its bytes.
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn is_temp(rel: &Path) -> bool {
    let name = rel.file_name().unwrap().to_string_lossy();
    name.starts_with('.') && name.contains(".tmp-")
}

/// `args` with `OUT` replaced by `out`.
fn with_out(args: &[&str], out: &Path) -> Vec<String> {
    args.iter()
        .map(|a| a.replace("OUT", out.to_str().unwrap()))
        .collect()
}

fn spawn(args: &[String]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(args)
        .current_dir(repo())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("camsim runs")
}

/// The kill points: a fixed pseudo-random sequence (SplitMix64) over [0.1, 1.2] of the run time,
/// so kills land in set-up, in the work, during the writes and after the end.
fn kill_fraction(k: u64) -> f64 {
    0.1 + 1.1 * unit(k)
}

/// A point in [0, 1) for index `k` (SplitMix64).
fn unit(k: u64) -> f64 {
    let mut z = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

fn replace_bytes(hay: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(hay.len());
    let mut i = 0;
    while i < hay.len() {
        if hay[i..].starts_with(from) {
            out.extend_from_slice(to);
            i += from.len();
        } else {
            out.push(hay[i]);
            i += 1;
        }
    }
    out
}

/// How the calibration report says it is partial.
const PARTIAL_RUN: &[u8] = b"**Partial run** (in progress or cut off)";

/// A text file that records its run (a report's "Run: 1 s wall") is whole if it has the
/// complete file's line count and last line, which a write cut short would not. A report
/// rewritten after every row (calibration's, for `--resume`) may instead say it is partial.
fn same_lines_and_tail(
    rel: &Path,
    bytes: &[u8],
    complete: &BTreeMap<PathBuf, Vec<u8>>,
) -> Result<(), String> {
    let want = complete
        .get(rel)
        .ok_or_else(|| format!("unexpected file {}", rel.display()))?;
    let shape = |b: &[u8]| {
        let lines: Vec<&[u8]> = b.split(|&c| c == b'\n').collect();
        let last_text = lines
            .iter()
            .rev()
            .find(|l| !l.is_empty())
            .map(|l| l.to_vec());
        (lines.len(), last_text, b.ends_with(b"\n"))
    };
    let declared_partial =
        bytes.windows(PARTIAL_RUN.len()).any(|w| w == PARTIAL_RUN) && bytes.ends_with(b"\n");
    if shape(bytes) == shape(want) || declared_partial {
        Ok(())
    } else {
        Err(format!(
            "{} is partial (its last line or line count)",
            rel.display()
        ))
    }
}

/// Every non-temp file in `left` is complete: a `lenient` JSON file parses, a `lenient` text
/// file passes [`same_lines_and_tail`], any other is
/// byte-identical to its namesake in `complete` (with the folder path `folders[0]` written as
/// `folders[1]`, since a sidecar names its output by path).
fn check_left(
    left: &BTreeMap<PathBuf, Vec<u8>>,
    complete: &BTreeMap<PathBuf, Vec<u8>>,
    lenient: &[&str],
    folders: [&Path; 2],
) -> Result<(), String> {
    for (rel, bytes) in left.iter().filter(|(rel, _)| !is_temp(rel)) {
        let name = rel.file_name().unwrap().to_string_lossy();
        if lenient.iter().any(|l| name == *l) {
            if name.ends_with(".json") {
                serde_json::from_slice::<serde_json::Value>(bytes)
                    .map_err(|e| format!("{} is not valid JSON: {e}", rel.display()))?;
            } else {
                same_lines_and_tail(rel, bytes, complete)?;
            }
            continue;
        }
        // An HTML report records its run's time, so it differs between runs: it must be whole,
        // which a partial write (cut before the closing tag) would not be.
        if name.ends_with(".html") {
            if !bytes.ends_with(b"</html>\n") {
                return Err(format!("{} is partial (no closing </html>)", rel.display()));
            }
            continue;
        }
        let want = complete
            .get(rel)
            .ok_or_else(|| format!("unexpected file {}", rel.display()))?;
        let [out, reference] = folders.map(|f| f.as_os_str().as_encoded_bytes());
        let got = replace_bytes(bytes, out, reference);
        if *want != got {
            return Err(format!(
                "{} is partial ({} of {} bytes)",
                rel.display(),
                got.len(),
                want.len()
            ));
        }
    }
    Ok(())
}

/// Run `args` once to completion, then [`KILLS`] times killed; check every file left. `lenient`
/// names files whose complete content legitimately differs between runs (a dataset's manifest
/// lists the items finished so far; a render's sidecar records its render time); those must
/// parse as JSON, which a partial write would not. Returns (kills that left outputs,
/// kills before any output).
fn kill_test(tag: &str, args: &[&str], lenient: &[&str]) -> (u64, u64) {
    let reference = fresh(&format!("{tag}-ref"));
    let start = Instant::now();
    let status = spawn(&with_out(args, &reference)).wait().unwrap();
    let run_time = start.elapsed();
    assert!(status.success(), "{tag}: the uninterrupted run failed");
    let complete = tree(&reference);
    assert!(!complete.is_empty(), "{tag}: wrote nothing");
    let (mut with_files, mut empty) = (0, 0);
    for k in 0..KILLS {
        let out = fresh(&format!("{tag}-{k}"));
        let mut child = spawn(&with_out(args, &out));
        std::thread::sleep(run_time.mul_f64(kill_fraction(k)));
        let _ = child.kill();
        let _ = child.wait();
        let left = tree(&out);
        let folders = [out.as_path(), reference.as_path()];
        if let Err(e) = check_left(&left, &complete, lenient, folders) {
            panic!(
                "{tag}, kill {k} at {:.0} % of the run: {e}",
                100.0 * kill_fraction(k)
            );
        }
        if left.keys().any(|r| !is_temp(r)) {
            with_files += 1;
        } else {
            empty += 1;
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    let _ = std::fs::remove_dir_all(&reference);
    eprintln!(
        "{tag}: run {:.0} ms; {with_files} kills left outputs, {empty} left none",
        run_time.as_secs_f64() * 1e3
    );
    (with_files, empty)
}

/// The power twin of the whole file: a writer that is not atomic (plain `cp` of a big file in
/// small writes, killed mid-way) leaves a partial file that the same check calls partial.
#[test]
fn a_non_atomic_writer_is_caught_by_the_same_check() {
    let src = fresh("twin-src").join("big.bin");
    std::fs::write(&src, vec![7u8; 64 << 20]).unwrap();
    let out = fresh("twin-out");
    let mut child = Command::new("dd")
        .args([
            &format!("if={}", src.display()),
            &format!("of={}", out.join("big.bin").display()),
            "bs=4k",
            "oflag=sync",
        ])
        .stderr(Stdio::null())
        .spawn()
        .expect("dd runs");
    std::thread::sleep(Duration::from_millis(100));
    let _ = child.kill();
    let _ = child.wait();
    let left = tree(&out);
    let complete = BTreeMap::from([(PathBuf::from("big.bin"), vec![7u8; 64 << 20])]);
    let verdict = check_left(&left, &complete, &[], [&out, &out]);
    assert!(
        verdict.as_ref().is_err_and(|e| e.contains("partial")),
        "dd finished before the kill, or the check missed it: {verdict:?}"
    );
    let _ = std::fs::remove_dir_all(src.parent().unwrap());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_killed_render_leaves_no_partial_exr_png_or_sidecar() {
    let c = case("render");
    kill_test(c.tag, &c.argv(), c.lenient);
}

#[test]
fn a_killed_oracle_leaves_no_partial_image() {
    let c = case("oracle");
    kill_test(c.tag, &c.argv(), c.lenient);
}

#[test]
fn a_killed_validate_leaves_no_partial_report_or_plot() {
    let c = case("validate");
    kill_test(c.tag, &c.argv(), c.lenient);
}

#[test]
fn a_killed_dataset_build_leaves_only_complete_items_and_manifests() {
    let c = case("dataset");
    kill_test(c.tag, &c.argv(), c.lenient);
}

// ---------------------------------------------------------------------------------------------
// Interrupted runs of the other long commands (issue 22 E): each is interrupted a few times in
// one output folder (SIGKILL as soon as its first file appears, i.e. once it has started
// writing; SIGKILL and SIGINT at fixed fractions of its run), then rerun there. After every
// interruption no file under a final name may be partial, and no input may have changed; the
// rerun over the leftovers must end as the uninterrupted run did, with the same files.

/// How a run is interrupted.
#[derive(Clone, Copy, Debug)]
enum Interrupt {
    /// SIGKILL as soon as any file exists in the output folder (polled every 0.2 ms).
    KillOnFirstWrite,
    /// SIGINT at the same moment.
    SigintOnFirstWrite,
    /// SIGKILL at this fraction of the uninterrupted run's time.
    KillAt(f64),
    /// SIGINT (Ctrl-C) at this fraction of the uninterrupted run's time.
    SigintAt(f64),
}

const INTERRUPTS: [Interrupt; 4] = [
    Interrupt::KillOnFirstWrite,
    Interrupt::KillAt(0.35),
    Interrupt::SigintAt(0.6),
    Interrupt::KillAt(0.85),
];

/// The bytes of every input (a file, or every file under a folder).
fn snapshot(inputs: &[PathBuf]) -> Vec<BTreeMap<PathBuf, Vec<u8>>> {
    inputs
        .iter()
        .map(|p| {
            let full = repo().join(p);
            if full.is_dir() {
                tree(&full)
            } else {
                BTreeMap::from([(p.clone(), std::fs::read(&full).unwrap())])
            }
        })
        .collect()
}

fn any_file(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.flatten().any(|e| {
            let p = e.path();
            if p.is_dir() { any_file(&p) } else { true }
        })
    })
}

fn sigint(child: &std::process::Child) {
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill -INT failed");
}

/// Interrupt one run of `args` in `out`; true if the run was still going when interrupted.
fn interrupt(args: &[String], out: &Path, how: Interrupt, run_time: Duration) -> bool {
    let mut child = spawn(args);
    match how {
        Interrupt::KillOnFirstWrite | Interrupt::SigintOnFirstWrite => {
            while !any_file(out) && child.try_wait().unwrap().is_none() {
                std::thread::sleep(Duration::from_micros(200));
            }
        }
        Interrupt::KillAt(f) | Interrupt::SigintAt(f) => {
            std::thread::sleep(run_time.mul_f64(f));
        }
    }
    // (try_wait reaps a finished child, whose pid must then not be signalled.)
    let running = child.try_wait().unwrap().is_none();
    match how {
        _ if !running => {}
        Interrupt::SigintAt(_) | Interrupt::SigintOnFirstWrite => sigint(&child),
        _ => {
            let _ = child.kill();
        }
    }
    let _ = child.wait();
    running
}

/// The interrupt protocol above for `args` (`OUT` is the output folder), whose inputs are
/// `inputs` (paths relative to the repository or absolute). `lenient` as for [`kill_test`].
fn interrupt_test(
    tag: &str,
    args: &[&str],
    inputs: &[PathBuf],
    lenient: &[&str],
    interrupts: &[Interrupt],
) {
    let before = snapshot(inputs);
    let reference = fresh(&format!("{tag}-ref"));
    let start = Instant::now();
    let want = spawn(&with_out(args, &reference)).wait().unwrap();
    let run_time = start.elapsed();
    assert!(want.code().is_some(), "{tag}: the uninterrupted run died");
    let complete = tree(&reference);
    assert!(!complete.is_empty(), "{tag}: wrote nothing");
    let out = fresh(&format!("{tag}-int"));
    let args = with_out(args, &out);
    let (mut mid_run, mut temps_left) = (0, 0);
    for &how in interrupts {
        let temps = |t: &BTreeMap<PathBuf, Vec<u8>>| t.keys().filter(|r| is_temp(r)).count();
        let temps_before = temps(&tree(&out));
        mid_run += u32::from(interrupt(&args, &out, how, run_time));
        let left = tree(&out);
        temps_left += u32::from(temps(&left) > temps_before);
        if let Err(e) = check_left(&left, &complete, lenient, [&out, &reference]) {
            panic!("{tag}, {how:?}: {e}");
        }
        assert!(
            snapshot(inputs) == before,
            "{tag}, {how:?}: an input changed"
        );
    }
    assert!(
        mid_run > 0,
        "{tag}: every run ended before its interruption"
    );
    let rerun = spawn(&args).wait().unwrap();
    assert_eq!(
        rerun.code(),
        want.code(),
        "{tag}: the rerun ended otherwise"
    );
    let left = tree(&out);
    check_left(&left, &complete, lenient, [&out, &reference])
        .unwrap_or_else(|e| panic!("{tag}, rerun: {e}"));
    let finals = |t: &BTreeMap<PathBuf, Vec<u8>>| -> Vec<PathBuf> {
        t.keys().filter(|r| !is_temp(r)).cloned().collect()
    };
    assert_eq!(finals(&left), finals(&complete), "{tag}: the rerun's files");
    assert!(snapshot(inputs) == before, "{tag}, rerun: an input changed");
    assert_no_temps_after_rerun(tag, &left);
    eprintln!(
        "{tag}: run {:.0} ms, {mid_run} of {} interruptions mid-run, {temps_left} left a temp \
         file (cut mid-write), rerun {:?}",
        run_time.as_secs_f64() * 1e3,
        interrupts.len(),
        rerun.code()
    );
    let _ = std::fs::remove_dir_all(&reference);
    let _ = std::fs::remove_dir_all(&out);
}

/// A rerun writes every output whole and removes the temp files the interrupted runs left for
/// them (their processes are dead), so none may remain.
fn assert_no_temps_after_rerun(tag: &str, left: &BTreeMap<PathBuf, Vec<u8>>) {
    let temps: Vec<&PathBuf> = left.keys().filter(|r| is_temp(r)).collect();
    assert!(
        temps.is_empty(),
        "{tag}: temp files left after the rerun: {temps:?}"
    );
}

fn rel(p: &str) -> PathBuf {
    PathBuf::from(p)
}

/// One long command of the kill tests: its arguments (`OUT` is the output folder), its inputs
/// and its lenient files (as for [`kill_test`]).
struct Case {
    tag: &'static str,
    args: Vec<String>,
    inputs: Vec<PathBuf>,
    lenient: &'static [&'static str],
}

impl Case {
    fn argv(&self) -> Vec<&str> {
        self.args.iter().map(String::as_str).collect()
    }
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| a.to_string()).collect()
}

/// Every long command, by tag.
fn case(tag: &'static str) -> Case {
    let occlusion = "data/scenes/oracle_occlusion.json";
    let (args, inputs, lenient): (Vec<String>, Vec<PathBuf>, &'static [&'static str]) = match tag {
        "render" => (
            strings(&[
                "render",
                occlusion,
                "--out",
                "OUT/r.exr",
                "--spp",
                "256",
                "--threads",
                "2",
                "--quiet",
            ]),
            vec![rel(occlusion)],
            &["r.exr.json"],
        ),
        "oracle" => (
            strings(&["oracle", occlusion, "--out", "OUT/o.exr"]),
            vec![rel(occlusion)],
            &[],
        ),
        "validate" => (
            strings(&[
                "validate", "--group", "shutter", "--seeds", "1", "--out", "OUT",
            ]),
            vec![],
            &[],
        ),
        "dataset" => (
            strings(&[
                "dataset",
                "build",
                "data/datasets/tiny.json",
                "--shard",
                "0/8",
                "--out",
                "OUT/ds",
                "--threads",
                "2",
                "--quiet",
            ]),
            vec![rel("data/datasets/tiny.json")],
            &["manifest.json"],
        ),
        "accumulate" => {
            let scene = "data/scenes/shader_occluder.json";
            (
                strings(&[
                    "post",
                    "accumulate",
                    "--scene",
                    scene,
                    "--out",
                    "OUT/a.exr",
                    "--passes",
                    "48",
                ]),
                vec![rel(scene)],
                &[],
            )
        }
        "taa" => {
            let scene = "data/scenes/shader_moving_edge.json";
            (
                strings(&[
                    "post",
                    "taa",
                    "--scene",
                    scene,
                    "--out",
                    "OUT/t.exr",
                    "--frames",
                    "32",
                ]),
                vec![rel(scene)],
                &[],
            )
        }
        "merge" => {
            let shards = tiny_shards();
            let [a, b] = shards.each_ref().map(|p| p.to_str().unwrap());
            (
                strings(&["dataset", "merge", a, b, "--out", "OUT/merged"]),
                shards.to_vec(),
                &["manifest.json"],
            )
        }
        "verify-html" => {
            let shards = tiny_shards();
            (
                strings(&[
                    "dataset",
                    "verify",
                    shards[0].to_str().unwrap(),
                    "--allow-partial",
                    "--rerender",
                    "2",
                    "--threads",
                    "1",
                    "--html",
                    "OUT/report",
                    "--quiet",
                ]),
                shards[..1].to_vec(),
                &[],
            )
        }
        // calibration.json is rewritten after every row (for --resume), so it must parse.
        "calibration" => (
            strings(&[
                "validate",
                "--suite",
                "calibration",
                "--scene",
                "oracle_occlusion",
                "--spp",
                "1,4",
                "--trials",
                "4",
                "--min-trials",
                "4",
                "--power-spp",
                "16",
                "--power-trials",
                "2",
                "--out",
                "OUT",
                "--quiet",
            ]),
            vec![rel(occlusion)],
            &["calibration.json", "calibration.md"],
        ),
        // (At 4 trials the suite's twins are not caught and it exits 1; the rerun must exit 1.)
        "pit" => (
            strings(&[
                "validate", "--suite", "pit", "--spp", "1", "--trials", "4", "--out", "OUT",
                "--quiet",
            ]),
            vec![rel(occlusion)],
            &["pit.json", "pit.md"],
        ),
        "compare" => (
            strings(&[
                "validate",
                "--suite",
                "compare",
                "--quick",
                "--study",
                "false-alarm",
                "--out",
                "OUT",
                "--quiet",
            ]),
            vec![rel("data/scenes/oracle_circle_far.json")],
            &["compare.json", "compare.md"],
        ),
        "hash-table" => (strings(&HASH_TABLE), vec![], &[]),
        "shader" => (strings(&SHADER_SUITE), shader_inputs(), &[]),
        _ => panic!("no long command {tag}"),
    };
    Case {
        tag,
        args,
        inputs,
        lenient,
    }
}

fn interrupt_case(tag: &'static str, interrupts: &[Interrupt]) {
    let c = case(tag);
    interrupt_test(c.tag, &c.argv(), &c.inputs, c.lenient, interrupts);
}

#[test]
fn an_interrupted_post_accumulate_leaves_no_partial_image() {
    interrupt_case("accumulate", &INTERRUPTS);
}

#[test]
fn an_interrupted_post_taa_leaves_no_partial_image() {
    interrupt_case("taa", &INTERRUPTS);
}

/// Two shards (even and odd items) of `dataset_build`'s 8-item spec of 10 × 6 px at 4 spp, built
/// once.
fn tiny_shards() -> &'static [PathBuf; 2] {
    static SHARDS: std::sync::OnceLock<[PathBuf; 2]> = std::sync::OnceLock::new();
    SHARDS.get_or_init(|| {
        let d = fresh("shards");
        let spec = d.join("spec.json");
        std::fs::write(&spec, crate::dataset_build::SPEC).unwrap();
        [0, 1].map(|k| {
            let s = d.join(format!("shard-{k}"));
            let args = [
                "dataset",
                "build",
                spec.to_str().unwrap(),
                "--shard",
                &format!("{k}/2"),
                "--out",
                s.to_str().unwrap(),
                "--quiet",
            ]
            .map(String::from);
            assert!(spawn(&args).wait().unwrap().success(), "shard {k} builds");
            s
        })
    })
}

#[test]
fn an_interrupted_dataset_merge_leaves_only_complete_items_and_inputs_untouched() {
    interrupt_case("merge", &INTERRUPTS);
}

#[test]
fn an_interrupted_dataset_verify_html_leaves_no_partial_report_and_no_trace_in_the_dataset() {
    interrupt_case("verify-html", &INTERRUPTS);
}

#[test]
fn an_interrupted_calibration_suite_leaves_complete_tables_and_figures() {
    interrupt_case("calibration", &INTERRUPTS);
}

#[test]
fn an_interrupted_pit_suite_leaves_no_partial_report() {
    interrupt_case("pit", &INTERRUPTS);
}

#[test]
fn an_interrupted_compare_suite_leaves_no_partial_report_or_figure() {
    interrupt_case(
        "compare",
        &[Interrupt::KillOnFirstWrite, Interrupt::SigintAt(0.5)],
    );
}

/// For commands too slow to rerun in `cargo test` (seconds to minutes even at their smallest
/// size): SIGKILL and SIGINT at the given wall times into the computation, before any output
/// is due. Nothing may be left under a final name and no input may change. The whole protocol
/// (a kill once writing has started, and the rerun) is the `#[ignore]`d twin of each test.
fn early_interrupt_test(tag: &str, args: &[&str], inputs: &[PathBuf], at_ms: &[(u64, bool)]) {
    let before = snapshot(inputs);
    for &(ms, use_sigint) in at_ms {
        let out = fresh(&format!("{tag}-early-{ms}"));
        let mut child = spawn(&with_out(args, &out));
        std::thread::sleep(Duration::from_millis(ms));
        let running = child.try_wait().unwrap().is_none();
        assert!(
            running,
            "{tag}: ended within {ms} ms; the test assumes a longer run"
        );
        if use_sigint {
            sigint(&child);
        } else {
            let _ = child.kill();
        }
        let status = child.wait().unwrap();
        assert!(
            !status.success(),
            "{tag}: exited 0 after the interrupt at {ms} ms"
        );
        let finals: Vec<PathBuf> = tree(&out).into_keys().filter(|r| !is_temp(r)).collect();
        assert!(
            finals.is_empty(),
            "{tag}, {ms} ms: {finals:?} under final names"
        );
        assert!(
            snapshot(inputs) == before,
            "{tag}, {ms} ms: an input changed"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

const HASH_TABLE: [&str; 6] = ["hash", "table", "--size", "reduced", "--out", "OUT"];

#[test]
fn a_hash_table_interrupted_while_computing_leaves_nothing() {
    early_interrupt_test("hash-table", &HASH_TABLE, &[], &[(300, false), (600, true)]);
}

/// 30–80 s (the reduced battery runs 7–18 s, depending on load, about 4.5 times in all).
#[test]
#[ignore = "30–80 s: about 4.5 runs of the reduced hash battery"]
fn an_interrupted_hash_table_leaves_complete_tables_and_reruns() {
    interrupt_case("hash-table", &INTERRUPTS);
}

const SHADER_SUITE: [&str; 8] = [
    "validate", "--suite", "shader", "--size", "reduced", "--out", "OUT", "--quiet",
];

fn shader_inputs() -> Vec<PathBuf> {
    [
        "depth_edge",
        "highlights",
        "moving_edge",
        "moving_occluder",
        "occluder",
    ]
    .map(|s| rel(&format!("data/scenes/shader_{s}.json")))
    .to_vec()
}

/// Interrupt `args` as soon as its first output file (or temp file) appears, once by SIGKILL and
/// once by SIGINT: for a command that writes as it goes (the shader suite writes each study's
/// figures when it is done), so that no fixed wall time is "before any output". Whatever is left
/// under a final name must be whole by its format; no input may change.
fn first_write_interrupt_test(tag: &str, args: &[&str], inputs: &[PathBuf]) {
    let before = snapshot(inputs);
    for use_sigint in [false, true] {
        let out = fresh(&format!("{tag}-first-write-{use_sigint}"));
        let mut child = spawn(&with_out(args, &out));
        while !any_file(&out) && child.try_wait().unwrap().is_none() {
            std::thread::sleep(Duration::from_micros(200));
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "{tag}: ended before it was interrupted; the test assumes a longer run"
        );
        if use_sigint {
            sigint(&child);
        } else {
            let _ = child.kill();
        }
        assert!(
            !child.wait().unwrap().success(),
            "{tag}: exited 0 after the interrupt"
        );
        for (rel, bytes) in tree(&out).iter().filter(|(rel, _)| !is_temp(rel)) {
            if let Err(e) = whole_by_format(rel, bytes) {
                panic!("{tag} (SIGINT: {use_sigint}): {e}");
            }
        }
        assert!(snapshot(inputs) == before, "{tag}: an input changed");
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// Whether a file is whole by its own format (no reference run to compare with): a PNG ends
/// with its IEND chunk, an SVG with `</svg>`, an HTML report with `</html>`, JSON parses, other
/// text ends with a complete line.
fn whole_by_format(rel: &Path, bytes: &[u8]) -> Result<(), String> {
    let name = rel.to_string_lossy();
    let text_tail = || String::from_utf8_lossy(bytes).trim_end().to_owned();
    let whole = match rel.extension().and_then(|e| e.to_str()) {
        Some("png") => bytes.ends_with(b"IEND\xae\x42\x60\x82"),
        Some("svg") => text_tail().ends_with("</svg>"),
        Some("html") => text_tail().ends_with("</html>"),
        Some("json") => serde_json::from_slice::<serde_json::Value>(bytes).is_ok(),
        _ => bytes.ends_with(b"\n"),
    };
    if whole {
        Ok(())
    } else {
        Err(format!("{name} is partial ({} bytes)", bytes.len()))
    }
}

#[test]
fn a_shader_suite_interrupted_at_its_first_write_leaves_only_whole_files() {
    first_write_interrupt_test("shader", &SHADER_SUITE, &shader_inputs());
}

/// 1.5–4 min (the reduced suite runs ~18 s or more, about 4.5 times in all).
#[test]
#[ignore = "1.5–4 min: about 4.5 runs of the reduced shader suite"]
fn an_interrupted_shader_suite_leaves_complete_tables_and_reruns() {
    interrupt_case("shader", &INTERRUPTS);
}

/// The format check catches a cut file of each kind (its power twin).
#[test]
fn a_cut_file_is_not_whole_by_its_format() {
    let png = std::fs::read(repo().join("docs/reports/report-validate.png")).unwrap();
    let svg = b"<svg>\n<rect/>\n</svg>".to_vec();
    let json = br#"{"a": [1, 2]}"#.to_vec();
    for (name, bytes) in [("f.png", png), ("f.svg", svg), ("f.json", json)] {
        let rel = Path::new(name);
        assert!(whole_by_format(rel, &bytes).is_ok(), "{name} whole");
        let cut = &bytes[..bytes.len() - 3];
        assert!(whole_by_format(rel, cut).is_err(), "{name} cut");
    }
}

// ---------------------------------------------------------------------------------------------
// The long kill campaign (issue 22 E), outside CI: `validation/kill/run.sh` runs these ignored
// tests. Every long command is interrupted `CAMSIM_KILL_CAMPAIGN` times (default 20) at points
// spread over its run, SIGKILL and SIGINT alternating, plus once by each at its first write.
// Each interruption is in a fresh folder, and is followed by a rerun there that must end as the
// uninterrupted run did: the same exit code and files (byte-identical but for the lenient ones),
// no temp file left, no input changed.

/// The campaign's interruptions: both signals at the first write, then `n` times one in each of
/// `n` equal strata of [0.02, 1.1] of the run time (the last ones land after its end), SIGKILL
/// on even and SIGINT on odd strata.
fn campaign_interrupts(n: u64) -> Vec<Interrupt> {
    let mut plan = vec![Interrupt::KillOnFirstWrite, Interrupt::SigintOnFirstWrite];
    for k in 0..n {
        let f = 0.02 + 1.08 * (k as f64 + unit(1000 + k)) / n as f64;
        plan.push(if k % 2 == 0 {
            Interrupt::KillAt(f)
        } else {
            Interrupt::SigintAt(f)
        });
    }
    plan
}

fn final_names(t: &BTreeMap<PathBuf, Vec<u8>>) -> Vec<PathBuf> {
    t.keys().filter(|r| !is_temp(r)).cloned().collect()
}

/// What a campaign saw, for its record line.
#[derive(Default)]
struct CampaignTally {
    interruptions: u32,
    mid_run: u32,
    left_finals: u32,
    left_temps: u32,
    rerun_s: f64,
}

/// One interruption of `c` in a fresh folder, then its rerun there (see above).
fn campaign_cycle(
    c: &Case,
    k: usize,
    how: Interrupt,
    reference: (&Path, &BTreeMap<PathBuf, Vec<u8>>, Option<i32>, Duration),
    tally: &mut CampaignTally,
) {
    let (ref_dir, complete, want_code, run_time) = reference;
    let before = snapshot(&c.inputs);
    let out = fresh(&format!("{}-c{k}", c.tag));
    let args = with_out(&c.argv(), &out);
    tally.interruptions += 1;
    tally.mid_run += u32::from(interrupt(&args, &out, how, run_time));
    let left = tree(&out);
    check_left(&left, complete, c.lenient, [&out, ref_dir])
        .unwrap_or_else(|e| panic!("{}, {how:?}: {e}", c.tag));
    tally.left_finals += u32::from(!final_names(&left).is_empty());
    tally.left_temps += u32::from(left.keys().any(|r| is_temp(r)));
    let start = Instant::now();
    let rerun = spawn(&args).wait().unwrap();
    tally.rerun_s += start.elapsed().as_secs_f64();
    assert_eq!(rerun.code(), want_code, "{}, rerun after {how:?}", c.tag);
    let left = tree(&out);
    check_left(&left, complete, c.lenient, [&out, ref_dir])
        .unwrap_or_else(|e| panic!("{}, rerun after {how:?}: {e}", c.tag));
    assert_eq!(
        final_names(&left),
        final_names(complete),
        "{}: rerun files",
        c.tag
    );
    assert_no_temps_after_rerun(c.tag, &left);
    assert!(
        snapshot(&c.inputs) == before,
        "{}, {how:?}: an input changed",
        c.tag
    );
    // One line per cycle, so a campaign cut short still records the cycles it passed.
    eprintln!(
        "campaign {} cycle {k}: {how:?} passed, rerun exit {:?}",
        c.tag,
        rerun.code()
    );
    let _ = std::fs::remove_dir_all(&out);
}

fn campaign(tag: &'static str) {
    let n = std::env::var("CAMSIM_KILL_CAMPAIGN")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let c = case(tag);
    let reference = fresh(&format!("{tag}-cref"));
    let start = Instant::now();
    let want = spawn(&with_out(&c.argv(), &reference)).wait().unwrap();
    let run_time = start.elapsed();
    assert!(want.code().is_some(), "{tag}: the uninterrupted run died");
    let complete = tree(&reference);
    assert!(!complete.is_empty(), "{tag}: wrote nothing");
    let mut tally = CampaignTally::default();
    let plan = campaign_interrupts(n);
    for (k, &how) in plan.iter().enumerate() {
        let r = (reference.as_path(), &complete, want.code(), run_time);
        campaign_cycle(&c, k, how, r, &mut tally);
    }
    let _ = std::fs::remove_dir_all(&reference);
    eprintln!(
        "campaign {tag}: run {:.2} s, exit {:?}, {} files; {} interruptions ({} SIGKILL, {} SIGINT), \
         {} mid-run, {} left final files, {} left temp files; {} reruns, each exit {:?} with the \
         same files and no temp file left (mean {:.2} s)",
        run_time.as_secs_f64(),
        want.code(),
        complete.len(),
        tally.interruptions,
        plan.iter()
            .filter(|h| matches!(h, Interrupt::KillAt(_) | Interrupt::KillOnFirstWrite))
            .count(),
        plan.iter()
            .filter(|h| matches!(h, Interrupt::SigintAt(_) | Interrupt::SigintOnFirstWrite))
            .count(),
        tally.mid_run,
        tally.left_finals,
        tally.left_temps,
        tally.interruptions,
        want.code(),
        tally.rerun_s / f64::from(tally.interruptions.max(1)),
    );
}

/// The campaign's plan: `n` + 2 interruptions, both signals, spread over the whole run.
#[test]
fn the_campaign_spreads_both_signals_over_the_whole_run() {
    let plan = campaign_interrupts(20);
    assert_eq!(plan.len(), 22);
    let at: Vec<f64> = plan
        .iter()
        .filter_map(|h| match h {
            Interrupt::KillAt(f) | Interrupt::SigintAt(f) => Some(*f),
            _ => None,
        })
        .collect();
    for (k, f) in at.iter().enumerate() {
        let lo = 0.02 + 1.08 * k as f64 / 20.0;
        assert!((lo..lo + 1.08 / 20.0).contains(f), "stratum {k}: {f}");
    }
}

macro_rules! campaign_tests {
    ($($name:ident => $tag:literal),* $(,)?) => {$(
        #[test]
        #[ignore = "the long kill campaign: validation/kill/run.sh"]
        fn $name() {
            campaign($tag);
        }
    )*};
}

campaign_tests! {
    campaign_render => "render",
    campaign_oracle => "oracle",
    campaign_validate => "validate",
    campaign_dataset_build => "dataset",
    campaign_post_accumulate => "accumulate",
    campaign_post_taa => "taa",
    campaign_dataset_merge => "merge",
    campaign_dataset_verify_html => "verify-html",
    campaign_calibration => "calibration",
    campaign_pit => "pit",
    campaign_compare => "compare",
    campaign_hash_table => "hash-table",
    campaign_shader_suite => "shader",
}
