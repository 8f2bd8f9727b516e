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
    let mut z = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    0.1 + 1.1 * (z >> 11) as f64 / (1u64 << 53) as f64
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

/// Every non-temp file in `left` is complete: a `lenient` one parses as JSON, any other is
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
            serde_json::from_slice::<serde_json::Value>(bytes)
                .map_err(|e| format!("{} is not valid JSON: {e}", rel.display()))?;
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
    kill_test(
        "render",
        &[
            "render",
            "data/scenes/oracle_occlusion.json",
            "--out",
            "OUT/r.exr",
            "--spp",
            "256",
            "--threads",
            "2",
            "--quiet",
        ],
        &["r.exr.json"],
    );
}

#[test]
fn a_killed_oracle_leaves_no_partial_image() {
    kill_test(
        "oracle",
        &[
            "oracle",
            "data/scenes/oracle_occlusion.json",
            "--out",
            "OUT/o.exr",
        ],
        &[],
    );
}

#[test]
fn a_killed_validate_leaves_no_partial_report_or_plot() {
    kill_test(
        "validate",
        &[
            "validate", "--group", "shutter", "--seeds", "1", "--out", "OUT",
        ],
        &[],
    );
}

#[test]
fn a_killed_dataset_build_leaves_only_complete_items_and_manifests() {
    kill_test(
        "dataset",
        &[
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
        ],
        &["manifest.json"],
    );
}
