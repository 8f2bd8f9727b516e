//! No command writes into the working directory or over a committed result unless told to
//! (issue 26): `render` and `hash table` need `--out`; `validate`'s default output is
//! `validation/out/` (git-ignored) of its data root, not of the working directory.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-defaults-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Exit code and stderr of `camsim args` run in `cwd`.
fn camsim_in(cwd: &Path, args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn is_empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().next().is_none()
}

#[test]
fn render_and_hash_table_need_out_and_write_nothing_without_it() {
    let cwd = tempdir("out");
    for args in [
        &["render", "--quiet"][..],
        &["hash", "table", "--size", "reduced"],
    ] {
        let (code, err) = camsim_in(&cwd, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("--out"), "{args:?}: {err}");
    }
    assert!(
        is_empty(&cwd),
        "something was written into the working directory"
    );
    std::fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn validate_writes_under_its_data_root_not_the_working_directory() {
    let (cwd, root) = (tempdir("cwd"), tempdir("root"));
    // The optics group reads no stored data, so any folder serves as its root.
    let (code, err) = camsim_in(
        &cwd,
        &[
            "validate",
            "--group",
            "optics",
            "--data-root",
            root.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(is_empty(&cwd), "validate wrote into the working directory");
    assert!(root.join("validation/out/report.json").is_file());
    // Nothing beside `validation/out/` (the folder the checkout's .gitignore names).
    let names = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&root), ["validation"]);
    assert_eq!(names(&root.join("validation")), ["out"]);
    std::fs::remove_dir_all(&cwd).unwrap();
    std::fs::remove_dir_all(&root).unwrap();
}

/// After `cargo run --release -- validate` and the README's benchmark command, `git status` is
/// clean (issue 26): validate's default output (`validation/out/`, the test above) and every file
/// the benchmark writes are git-ignored. Checked with `git check-ignore` where the source is a
/// git checkout (skipped, saying so, in a packaged crate).
#[test]
fn the_readme_benchmark_and_validate_write_only_git_ignored_paths() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let in_git = Command::new("git")
        .args(["rev-parse", "--is-inside-work-tree"])
        .current_dir(&root)
        .output()
        .is_ok_and(|o| o.status.success());
    if !in_git {
        println!("not a git checkout: skipped");
        return;
    }
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let bench = readme
        .lines()
        .find(|l| l.contains("-- render data/scenes/bench_dof.json"))
        .expect("the README's benchmark command");
    let out = bench
        .split("--out ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .expect("the benchmark names --out");
    let sidecar = format!("{out}.json");
    let png = out.replace(".exr", ".png");
    for path in [out, &sidecar, &png, "validation/out/report.json"] {
        let ignored = Command::new("git")
            .args(["check-ignore", "-q", "--no-index", path])
            .current_dir(&root)
            .status()
            .unwrap();
        assert!(ignored.success(), "{path} is not git-ignored");
    }
    // Power twin: a committed result is not ignored.
    let committed = Command::new("git")
        .args([
            "check-ignore",
            "-q",
            "--no-index",
            "validation/shader/summary.md",
        ])
        .current_dir(&root)
        .status()
        .unwrap();
    assert!(!committed.success());
}
